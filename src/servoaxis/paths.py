"""Where the project's files are: the one module that knows the repository's layout.

Every other module asks here instead of counting ``parents[N]`` from its own
file. The root is the checkout this package was installed from (editable
install, ``src/servoaxis/paths.py`` -> two levels up), or ``$SERVOAXIS_ROOT``.
"""

import importlib.util
import os
from pathlib import Path

ROOT = Path(os.environ.get("SERVOAXIS_ROOT") or Path(__file__).resolve().parents[2])

#: the native and Python-backed FMUs' sources, one folder per FMU (model code, authored
#: modelDescription.xml, reference result), plus the generic C glue and the Python bridge
FMUS_SRC = ROOT / "fmus"
COMMON_C = FMUS_SRC / "common"
PYRUNTIME = FMUS_SRC / "pyruntime"

#: where the FMUs are built to (``python build_fmu.py``); $SERVOAXIS_FMU_DIR overrides it
BUILD_DIR = ROOT / "build"
FMU_DIR = Path(os.environ.get("SERVOAXIS_FMU_DIR") or BUILD_DIR / "fmus")

#: the fault-management core and the data it ships (commissioning, symptom table)
# found, not imported: a campaign worker running the FMU never loads the core of this checkout
# (~60 ms of every worker's start)
CORE_DIR = Path(importlib.util.find_spec("faultmanager").origin).resolve().parent
CORE_DATA = CORE_DIR / "data"

SCENARIOS = ROOT / "scenarios"
REGRESSION_SCENARIOS = SCENARIOS / "regression"
REFERENCES = ROOT / "tests" / "references"
CAMPAIGNS = ROOT / "campaigns"
DOCS = ROOT / "docs"
RESULTS = DOCS / "results"
OUT = ROOT / "out"


def model_dir(model: str) -> Path:
    """The source folder of one FMU (``fmus/<Model>``)."""
    return FMUS_SRC / model


def model_description(model: str) -> Path:
    """The authored modelDescription of one FMU: the single source of its interface."""
    return model_dir(model) / "modelDescription.xml"
