"""The soft sensor after the switch on short closed-loop runs (plant and controller FMUs, the core).

A +2 cm offset of y at 10 s switches y_C to the soft sensor; a second sensor fault, injected by the
harness at 20 s (servoaxis.sim.second_fault), must be detected and isolated, and y_C kept.
"""

import numpy as np
import pytest

from faultmanager.classes import CODE

pytestmark = pytest.mark.slow


def _run(fmu_paths, second=None, stop=26.0, trajectory=None, fm=None, y_start=None):
    from servoaxis.sim.master import Scenario, simulate

    plant = {"fault_sensor": 7, "fault_kind": 1, "fault_magnitude": 0.02, "fault_time": 10.0, "noise_seed": 7}
    if y_start is not None:
        plant["y_start"] = y_start
    sc = Scenario(
        stop_time=stop,
        trajectory=trajectory or {"kind": "sine", "amplitude": 0.06},
        plant=plant,
        use_fault_manager="core",
        second_fault=second,
        fault_manager=fm or {},
    )
    return simulate(sc, fmu_dir=fmu_paths["HydraulicServoAxis"].parent)


def _first(t, mask, after):
    idx = np.flatnonzero(mask & (t >= after))
    return float(t[idx[0]] - after) if idx.size else None


@pytest.mark.parametrize(
    "sensor, magnitude, code",
    [
        ("p_A", 3.2e5, CODE["p_A_offset_pos"]),
        ("p_B", -3.2e5, CODE["p_B_offset_neg"]),
        ("p_S", 3.2e5, CODE["p_S_offset_pos"]),
    ],
)
def test_second_offset_detected_isolated_and_y_C_kept(fmu_paths, sensor, magnitude, code):
    r = _run(fmu_paths, {"sensor": sensor, "kind": "offset", "magnitude": magnitude, "time": 20.0})
    t, c = r["time"], r["second_fault_class"]
    assert _first(t, c != 0, 0.0) >= 20.0  # nothing before the second fault
    assert _first(t, c != 0, 20.0) < 0.2
    assert c[-1] == code
    after = t >= 20.0
    assert np.max(np.abs(r["y_C"] - r["y_true"])[after]) < 5e-3
    assert r["soft_sensor_healthy"][-1] > 0.5
    assert r["fault_class"][-1] == CODE["y_offset_pos"]  # the first diagnosis stays readable


def test_a_sensor_stuck_while_the_piston_rests_at_a_stop_is_diagnosed_there(fmu_paths):
    """Full-stroke trapezoid: the piston rests at the extended stop from 22.0 to 24.9 s. A frozen p_B
    at 23 s is a dead reading the models' quarantine at the stops must not hide (it did, until
    0.4 s after the piston left the stop)."""
    trapezoid = {"kind": "trapezoid", "offset": 0.15, "amplitude": 0.154, "speed": 0.05, "dwell": 3.0}
    second = {"sensor": "p_B", "kind": "stuck", "time": 23.0}
    r = _run(fmu_paths, second, stop=23.5, trajectory=trapezoid, y_start=0.15)
    t, c = r["time"], r["second_fault_class"]
    assert r["y_true"][np.searchsorted(t, 23.0)] > 0.2995  # at the stop
    assert not np.any(c[t < 23.0])
    d = _first(t, c != 0, 23.0)
    assert d is not None and d < 0.05
    assert c[-1] == CODE["p_B_invalid"]


def test_stuck_spool_sensor_without_u_leaves_no_healthy_model(fmu_paths):
    r = _run(fmu_paths, {"sensor": "y_V", "kind": "stuck", "time": 20.0}, stop=21.0, fm={"u_available": False})
    t = r["time"]
    assert _first(t, r["soft_sensor_healthy"] < 0.5, 20.0) < 0.2
    assert r["second_fault_class"][-1] == CODE["y_V_invalid"]


def test_before_the_switch_the_new_outputs_are_their_start_values(fmu_paths):
    r = _run(fmu_paths, stop=12.0)
    before = r["time"] < 10.0
    assert np.all(r["second_fault_class"][before] == 0)
    assert np.all(r["soft_sensor_healthy"][before] == 1)
    assert np.all((r["y_hat_sigma"][before] > 0.0) & (r["y_hat_sigma"][before] < 1e-4))


@pytest.mark.parametrize("kind", [4, 5])  # y stuck, y lost
def test_after_a_stuck_or_lost_y_the_models_do_not_read_it(fmu_paths, kind):
    """The parity bank's chamber volumes take y_hat after the switch, not the frozen reading:
    10 s after the switch 0.18 / 0.16 mm (as ported, with the frozen y: 1.27 / 1.29 mm; main's
    eq. (4) soft sensor 0.42 mm)."""
    from servoaxis.sim.master import Scenario, simulate

    plant = {"fault_sensor": 7, "fault_kind": kind, "fault_magnitude": 0.0, "fault_time": 10.0, "noise_seed": 7}
    sc = Scenario(stop_time=20.0, trajectory={"kind": "sine", "amplitude": 0.06}, plant=plant, use_fault_manager="core")
    r = simulate(sc, fmu_dir=fmu_paths["HydraulicServoAxis"].parent)
    k = int(np.flatnonzero(r["soft_sensor_active"] > 0.5)[0])
    assert np.max(np.abs(r["y_C"] - r["y_true"])[k:]) < 0.5e-3


def test_a_step_of_y_is_compensated_and_the_reading_drives_the_axis(fmu_paths):
    """The paper's +2 cm: y_C is the reading less the step (faultmanager.compensation), within the
    sensor's noise of the truth (the models alone: 0.08 mm over these 6 s, their sigma 0.3 mm)."""
    r = _run(fmu_paths, stop=16.0)
    t = r["time"]
    after = t >= 10.0
    assert np.all(r["offset_compensated"][after] > 0.5) and not np.any(r["offset_compensated"][~after])
    assert np.max(np.abs(r["y_offset_hat"][after] - 0.02)) < 0.05e-3
    assert np.all(r["y_offset_hat"][~after] == 0.0)
    err = np.abs(r["y_C"] - r["y_true"])[after]
    assert np.max(err) < 0.05e-3
    assert np.all(err <= 3 * r["y_hat_sigma"][after])


@pytest.mark.parametrize(
    "second, within",
    [
        ({"sensor": "y", "kind": "stuck"}, 0.1),
        ({"sensor": "y", "kind": "loss"}, 0.002),
        ({"sensor": "y", "kind": "offset", "magnitude": 5e-3}, 0.002),
        ({"sensor": "y", "kind": "drift", "magnitude": 1e-3}, 3.0),
        ({"sensor": "y", "kind": "gain", "magnitude": 1.05}, 1.0),
        ({"sensor": "y", "kind": "noise", "magnitude": 1e-3}, 0.1),
    ],
)
def test_a_further_change_of_the_compensated_reading_hands_y_C_to_the_models(fmu_paths, second, within):
    """After the +2 cm step the reading changes again at 20 s: the compensation is given up within
    ``within`` seconds and y_C comes from the models (max |y_C - y_true| after it 0.33-1.97 mm)."""
    r = _run(fmu_paths, {**second, "time": 20.0}, stop=26.0)
    t = r["time"]
    assert np.all(r["offset_compensated"][(t >= 10.0) & (t < 20.0)] > 0.5)
    d = _first(t, r["offset_compensated"] < 0.5, 20.0)
    assert d is not None and d < within
    assert np.max(np.abs(r["y_C"] - r["y_true"])[t >= 20.0]) < 3e-3
    assert r["soft_sensor_healthy"][-1] > 0.5


def test_a_second_pressure_fault_leaves_the_compensated_reading(fmu_paths):
    """No pressure enters y_R: a p_A offset after the step is diagnosed, and y_C stays the reading."""
    r = _run(fmu_paths, {"sensor": "p_A", "kind": "offset", "magnitude": -3.2e5, "time": 20.0})
    after = r["time"] >= 10.0
    assert np.all(r["offset_compensated"][after] > 0.5)
    assert r["second_fault_class"][-1] == CODE["p_A_offset_neg"]
    assert np.max(np.abs(r["y_C"] - r["y_true"])[after]) < 0.05e-3


def test_a_stuck_y_is_not_compensated(fmu_paths):
    from servoaxis.sim.master import Scenario, simulate

    plant = {"fault_sensor": 7, "fault_kind": 4, "fault_magnitude": 0.0, "fault_time": 10.0, "noise_seed": 7}
    sc = Scenario(stop_time=12.0, trajectory={"kind": "sine", "amplitude": 0.06}, plant=plant, use_fault_manager="core")
    r = simulate(sc, fmu_dir=fmu_paths["HydraulicServoAxis"].parent)
    assert r["soft_sensor_active"][-1] > 0.5
    assert not np.any(r["offset_compensated"] > 0.5)


def test_a_compensated_manager_pickles_bit_identically(fmu_paths):
    """The FMU's get/set state is a pickle of the Manager: one taken while the reading is
    re-referenced continues sample for sample as the original."""
    import pickle

    from faultmanager import Manager, Params
    from faultmanager.classes import SENSORS
    from servoaxis.sim.master import Scenario, simulate

    plant = {"fault_sensor": 7, "fault_kind": 1, "fault_magnitude": 0.02, "fault_time": 5.0, "noise_seed": 7}
    sc = Scenario(stop_time=9.0, trajectory={"kind": "sine", "amplitude": 0.06}, plant=plant, use_fault_manager="none")
    r = simulate(sc, fmu_dir=fmu_paths["HydraulicServoAxis"].parent, record=list(SENSORS))
    rows = [tuple(float(r[s][k]) for s in SENSORS) for k in range(len(r))]
    m = Manager(Params())
    for row in rows[:4000]:
        m.step(*row)
    # a state pickled before the re-referenced reading existed (without its attributes) still switches
    old = pickle.loads(pickle.dumps(m))
    for name in ("_y_raw", "offset_compensated", "y_offset_hat"):
        del old.__dict__[name]
    del old.after.__dict__["d_F"]
    old = pickle.loads(pickle.dumps(old))
    for row in rows[4000:7000]:
        m.step(*row)
        old.step(*row)
    assert m.offset_compensated and old.offset_compensated and old.y_C == m.y_C
    m2 = pickle.loads(pickle.dumps(m))
    for row in rows[7000:]:
        m.step(*row)
        m2.step(*row)
        assert (m.y_C, m.y_hat_sigma, m.offset_compensated, m.y_offset_hat) == (
            m2.y_C,
            m2.y_hat_sigma,
            m2.offset_compensated,
            m2.y_offset_hat,
        )
