#!/usr/bin/env python3
"""Build every FMU of the project into build/fmus/ (or --out DIR).

Each FMU's sources are in fmus/<Model>/ (model code, authored modelDescription.xml,
reference result). The native FMUs (the plant, the controller) are compiled with
fmpy's source-FMU build; FaultManager.fmu packages the core (src/faultmanager) with
its facade. Same as ``servoaxis build``.
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "src"))

from servoaxis.fmubuild import build_all  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="build/fmus", help="output folder (default build/fmus)")
    args = parser.parse_args(argv)
    for path in build_all(Path(args.out)):
        print(path)


if __name__ == "__main__":
    main()
