"""FaultManager.fmu in fmpy on Python 3.10, 3.12 and 3.13: outputs == those on 3.11.

In a Python host the FMU runs on the host's interpreter (the facade and the core are pure
Python 3.10+, with no version-dependent arithmetic: plain-loop sums, no float sum()). Each
Python of /root/.pyenv/versions gets a venv with fmpy (cached in build/pyvenvs/, so reruns are
fast) and replays the paper scenario's recorded sensor inputs (tests/fmu_replay.py); every
output of every step must equal the replay on this process's 3.11.
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from servoaxis import paths

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fmu_replay  # noqa: E402
from test_fmu_selfcontained import fmu, paper_inputs, reference  # noqa: E402,F401 - shared fixtures

pytestmark = pytest.mark.slow

PYENV = Path("/root/.pyenv/versions")
FMPY = "fmpy==0.3.32"
VENVS = paths.BUILD_DIR / "pyvenvs"


def python_of(minor):
    found = sorted(PYENV.glob(f"3.{minor}.*/bin/python3"))
    return found[-1] if found else None


def venv(minor):
    base = python_of(minor)
    if base is None:
        pytest.skip(f"no Python 3.{minor} under {PYENV}")
    d = VENVS / f"py3{minor}"
    py = d / "bin" / "python"
    stamp = d / f".{FMPY}"
    if not stamp.is_file():
        subprocess.run([str(base), "-m", "venv", "--clear", str(d)], check=True)
        r = subprocess.run([str(py), "-m", "pip", "install", "-q", FMPY], capture_output=True, text=True)
        if r.returncode != 0:
            raise AssertionError(f"pip install {FMPY} on 3.{minor} failed: {r.stderr[-2000:]}")
        stamp.write_text("")
    return py


@pytest.mark.parametrize("minor", [10, 12, 13])
def test_outputs_equal_those_on_311(minor, fmu, paper_inputs, reference, tmp_path):  # noqa: F811
    py = venv(minor)
    out = tmp_path / f"py3{minor}.csv"
    r = subprocess.run(
        [str(py), str(Path(fmu_replay.__file__)), str(fmu), str(paper_inputs[0]), str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    ver = subprocess.run([str(py), "-c", "import sys; print(sys.version_info[:2])"], capture_output=True, text=True)
    assert ver.stdout.strip() == f"(3, {minor})"
    names, rows = fmu_replay.read_outputs(out)
    assert names == reference[0]
    got = np.array([[float(x) for x in row] for row in rows])
    want = np.array([[float(x) for x in row] for row in reference[1]])
    assert got.shape == want.shape
    assert np.array_equal(got, want)
