"""build/ClosedLoop.ssp in two SSP importers, fmpy and ecospy: the closed loop runs with the
spool residual active (u_available true inside the SSP's FaultManager, the controller's u on
its input u), the axis follows the set point, no false diagnosis.

ecospy 0.7.2 needs Intel TBB (Debian: libtbb12); the test installs it when it is missing and it
can (root with apt-get, as CI), else it is skipped with the reason.
"""

import ctypes.util
import os
import shutil
import subprocess
import zipfile
from types import SimpleNamespace

import numpy as np
import pytest

from servoaxis import paths
from servoaxis.fmubuild import ssp

FMUS = paths.ROOT / "build" / "fmus"
T0 = 1e-3
Y_REF = 0.2  # the controller's set point (the plant starts at 0.15 m)


@pytest.fixture(scope="module")
def closed_loop_ssp(tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp") / "fmus"
    out.mkdir()
    for name in ("HydraulicServoAxis.fmu", "PositionController.fmu"):
        src = FMUS / name
        if not src.is_file():
            pytest.skip(f"{src} not built (python build_fmu.py)")
        shutil.copyfile(src, out / name)
    return ssp.build_ssp(out)


def test_the_ssps_faultmanager_starts_with_u_available_true(closed_loop_ssp):
    import io

    with zipfile.ZipFile(closed_loop_ssp) as z:
        ssd = z.read("SystemStructure.ssd").decode()
        fm = zipfile.ZipFile(io.BytesIO(z.read("resources/FaultManager.fmu")))
    md = fm.read("modelDescription.xml").decode()
    i = md.index('name="u_available"')
    assert '<Boolean start="true"/>' in md[i : i + 400]
    assert "<ssd:Connectors>" in ssd and 'startElement=""' not in ssd
    head = ssd[: ssd.index("<ssd:Elements>")]
    assert "<ssd:Connector " not in head  # no system-level connectors (ecospy cannot resolve them)


def test_fmpy_simulates_the_closed_loop_with_the_spool_residual(closed_loop_ssp):
    from fmpy.ssp.simulation import simulate_ssp

    ps = SimpleNamespace(parameters=[SimpleNamespace(name="controller.y_ref", value=Y_REF)])
    res = simulate_ssp(str(closed_loop_ssp), stop_time=2.0, step_size=T0, parameter_set=ps)
    # (fmpy records its 0.0 placeholder for the parameter connector u_available: r_V tells)
    r_V = res["faultmanager.r_V"]
    assert np.count_nonzero(r_V) > 0.9 * len(r_V)  # computed every sample (0 without u)
    assert np.all(np.isfinite(res["faultmanager.y_C"]))
    assert abs(res["faultmanager.y_C"][-1] - Y_REF) < 1e-3 and abs(res["plant.y_true"][-1] - Y_REF) < 1e-3
    # fmpy hands every connector 0.0 at t = 0; that placeholder must not latch a diagnosis (class 98,
    # model_not_valid, is no diagnosis: at rest the model cannot show yet that it fits the axis)
    assert set(np.unique(res["faultmanager.fault_class"])) <= {0, 98}


def _tbb():
    if ctypes.util.find_library("tbb"):
        return None
    if os.geteuid() == 0 and shutil.which("apt-get"):
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        subprocess.run(["apt-get", "update", "-qq"], capture_output=True, env=env)
        r = subprocess.run(["apt-get", "install", "-y", "-qq", "libtbb12"], capture_output=True, text=True, env=env)
        if r.returncode == 0:
            return None
        return f"apt-get install libtbb12 failed: {r.stderr[-300:]}"
    return "ecospy needs libtbb.so.12 (Debian: libtbb12), not installed, and this is no root with apt-get"


def test_ecospy_simulates_the_closed_loop_with_the_spool_residual(closed_loop_ssp):
    why = _tbb()
    if why:
        pytest.skip(why)
    pytest.importorskip("ecospy")
    from ecospy import EcosSimulation

    sim = EcosSimulation(step_size=T0, ssp_path=str(closed_loop_ssp))
    try:
        sim.set_real("controller::y_ref", Y_REF)
        sim.init()
        assert sim.get_bool("faultmanager::u_available")
        y0 = sim.get_real("plant::y")
        sim.step(1)
        # y_C is y from the start: the controller's first command is no full-scale jump
        assert abs(sim.get_real("faultmanager::y_C") - y0) < 1e-4
        r_V, y_C, cls = [], [], set()
        for _ in range(2000):
            sim.step(1)
            r_V.append(sim.get_real("faultmanager::r_V"))
            y_C.append(sim.get_real("faultmanager::y_C"))
            cls.add(sim.get_integer("faultmanager::fault_class"))
        assert np.count_nonzero(r_V) > 0.9 * len(r_V)
        assert np.all(np.isfinite(y_C)) and abs(y_C[-1] - Y_REF) < 1e-3
        assert cls <= {0, 98}
        sim.terminate()
    finally:
        sim.free()
