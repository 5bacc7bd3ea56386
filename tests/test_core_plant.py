"""The core in closed loop with the plant FMU: the acceptance figures of issue 3.

Runs the lead's master (servoaxis.sim.master.simulate, FaultManager as the core).
Skipped when build/fmus has not been built yet.
"""

import numpy as np
import pytest

from faultmanager.classes import CODE
from faultmanager.model import b_V

master = pytest.importorskip("servoaxis.sim.master")
FMU_DIR = master.FMU_DIR
pytestmark = pytest.mark.skipif(
    not ((FMU_DIR / "HydraulicServoAxis.fmu").exists() and (FMU_DIR / "PositionController.fmu").exists()),
    reason="build/fmus not built yet (make test builds them)",
)

MS = {"kind": "multisine", "offset": 0.15, "amplitude": 0.06, "frequencies": [0.13, 0.31, 0.57, 1.1]}


def run(plant, stop_time, trajectory=MS):
    sc = master.Scenario(stop_time=stop_time, trajectory=trajectory, plant=plant, use_fault_manager="core")
    return sc, master.simulate(sc)


@pytest.fixture(scope="module")
def paper():
    return run(
        {"fault_sensor": 7, "fault_kind": 1, "fault_magnitude": 0.02, "fault_time": 10.0, "noise_seed": 1}, 20.0
    )[1]


def test_paper_experiment(paper):
    t = paper["time"]
    det = paper["fault_detected"] > 0.5
    assert not det[t < 10.0 - 1e-9].any()
    t_det = t[np.argmax(det)]
    assert t_det - 10.0 <= 0.010 + 1e-9
    k = np.argmax(det)
    assert paper["fault_class"][k + 10] == CODE["y_offset_pos"]
    assert paper["soft_sensor_active"][-1] == 1
    sel = (t >= t_det) & (t < t_det + 10.0)
    err = paper["y_C"][sel] - paper["y_true"][sel]
    rms = float(np.sqrt(np.mean(err**2)))
    print(f"\npaper: detected after {1e3 * (t_det - 10.0):.0f} ms, y_C - y_true rms {1e3 * rms:.3f} mm")
    assert rms < 1e-3


def test_valve_characteristic_within_3_percent_in_5_s(paper):
    """Estimated b_V of each branch against the plant's effective characteristic at 5 s."""
    t = paper["time"]
    k5 = np.searchsorted(t, 5.0)
    for branch, sign in (("pos", 1.0), ("neg", -1.0)):
        a = [paper[f"theta_{branch}_{i}"][k5] for i in range(4)]
        assert any(a), f"no estimate of the {branch} branch at 5 s"
        yv = paper["y_V"][:k5]
        used = yv[sign * yv > 2e-5]
        lo, hi = np.percentile(sign * used, [5, 95])
        # the plant's true flow coefficient with respect to the pressures eq. 10/11 use
        sel = (sign * paper["y_V_true"] > lo) & (sign * paper["y_V_true"] < hi)
        q = paper["Q_A_true"][sel]
        dp = (paper["p_S_true"] - paper["p_A_true"])[sel] if sign > 0 else paper["p_A_true"][sel]
        b_true = q / np.sqrt(np.abs(dp)) * np.sign(dp)
        b_hat = np.array([b_V(a, v) for v in paper["y_V_true"][sel]])
        err = np.median(np.abs(b_hat - b_true) / np.abs(b_true))
        print(f"\n{branch}: spool range {1e3 * lo:.3f}..{1e3 * hi:.3f} mm, median |error| {100 * err:.2f} %")
        assert err < 0.03


@pytest.mark.parametrize("T_C", [20, 40, 60])
def test_no_symptom_in_60_s_fault_free(T_C):
    _, res = run({"T_P_start": T_C + 273.15, "noise_seed": 3}, 60.0)
    assert not (res["fault_detected"] > 0.5).any()
    assert not any(np.any(res[f"symptom_{i}"] != 0) for i in range(1, 6))


CASES = [(3, "p_A"), (4, "p_B"), (2, "p_P"), (1, "p_S"), (7, "y")]


@pytest.mark.parametrize("sensor,name", CASES)
@pytest.mark.parametrize("sign", [1, -1])
def test_one_percent_offsets_detected_and_diagnosed(sensor, name, sign):
    mag = sign * (0.01 * 160e5 if name != "y" else 0.01 * 0.3)
    _, res = run(
        {"fault_sensor": sensor, "fault_kind": 1, "fault_magnitude": mag, "fault_time": 10.0, "noise_seed": 2}, 30.0
    )
    t = res["time"]
    det = res["fault_detected"] > 0.5
    assert not det[t < 10.0 - 1e-9].any()
    assert det[-1]
    expect = f"{name}_offset_{'pos' if sign > 0 else 'neg'}"
    assert res["fault_class"][-1] == CODE[expect]
