"""Fixtures shared by the test modules."""
from pathlib import Path

import pytest

FMU_DIR = Path(__file__).resolve().parents[1] / "build" / "fmus"


@pytest.fixture(scope="session")
def fmu_paths(tmp_path_factory):
    paths = {m: FMU_DIR / f"{m}.fmu" for m in ("HydraulicServoAxis", "PositionController")}
    if not all(p.exists() for p in paths.values()):
        from harness.fmubuild import native

        out = tmp_path_factory.mktemp("fmus")
        native.build(out)
        paths = {m: out / f"{m}.fmu" for m in paths}
    return paths
