"""Fixtures shared by the test modules."""

import shutil
from pathlib import Path

import pytest

FMU_DIR = Path(__file__).resolve().parents[1] / "build" / "fmus"


@pytest.fixture(scope="session")
def fmu_paths(tmp_path_factory):
    paths = {m: FMU_DIR / f"{m}.fmu" for m in ("HydraulicServoAxis", "PositionController")}
    if not all(p.exists() for p in paths.values()):
        from servoaxis.fmubuild import native

        out = tmp_path_factory.mktemp("fmus")
        native.build(out)
        paths = {m: out / f"{m}.fmu" for m in paths}
    return paths


class Unzipped:
    def __init__(self, path: Path):
        from fmpy import extract, read_model_description

        self.path = path
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}

    def slave(self, name="inst", **start_values):
        from fmpy.fmi2 import FMU2Slave

        s = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        self.set(s, start_values)
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    def set(self, inst, values):
        for k, v in values.items():
            if self.var[k].type == "Integer":
                inst.setInteger([self.vr[k]], [int(v)])
            else:
                inst.setReal([self.vr[k]], [float(v)])


@pytest.fixture(scope="session")
def plant(fmu_paths):
    u = Unzipped(fmu_paths["HydraulicServoAxis"])
    yield u
    shutil.rmtree(u.dir, ignore_errors=True)


@pytest.fixture(scope="session")
def controller(fmu_paths):
    u = Unzipped(fmu_paths["PositionController"])
    yield u
    shutil.rmtree(u.dir, ignore_errors=True)


#: modules whose tests build FMUs, run closed loops over tens of seconds, campaigns, installs or other
#: Python processes (each test module's durations: `pytest --durations=0`, docs/performance.md): marked
#: ``slow`` here in one place, so `make test-fast` (-m "not slow") stays under a minute
SLOW_MODULES = {
    "test_bench",
    "test_campaign",
    "test_commissioning",
    "test_core_plant",
    "test_fmu_build",
    "test_fmu_c_host",
    "test_fmu_closed_loop",
    "test_fmu_commissioning",
    "test_fmu_importers",
    "test_fmu_jupyter",
    "test_fmu_pythons",
    "test_fmu_runtime",
    "test_fmu_selfcontained",
    "test_fmu_ssp",
}
#: single slow tests in otherwise quick modules
SLOW_TESTS = {"test_xml_holds_the_designed_gains_and_margins"}


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.module.__name__.rsplit(".", 1)[-1] in SLOW_MODULES or item.originalname in SLOW_TESTS:
            item.add_marker(pytest.mark.slow)
