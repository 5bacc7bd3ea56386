"""Never harm (faultmanager.position): what the equal deflections show, and when the switch is allowed."""

import pytest

from faultmanager.position import (
    D_GROSS,
    DRIFT,
    GROSS,
    SCALE,
    STEP,
    FitMonitor,
    PositionEvidence,
    dead_reading,
    kind,
    may_switch,
)


def _evidence(*samples):
    ev = PositionEvidence()
    for r_mean, D in samples:
        ev.update(r_mean, D, 1e-4, False)
    return kind(ev.sign, ev.rho_max, ev.step)


@pytest.mark.parametrize(
    "samples, expect",
    [
        ([(3e-4, 0.02), (3e-4, -0.02)], DRIFT),  # same sign both ways: a drift of y (or y_V offset)
        ([(3e-4, 5e-5)], DRIFT),  # deflected at standstill
        ([(-3e-4, 0.02), (3e-4, -0.02)], SCALE),  # the sign follows the motion: a gain or a flow model off
        ([(-0.02, 0.02)], GROSS),  # rho = -1: stuck y
        ([(-1e-3, 1e-3)], None),  # rho = -1 over 1 mm only: a creep of that size is no proof
        ([(3e-4, 0.02)], None),  # one direction only: undetermined
    ],
)
def test_kind(samples, expect):
    assert _evidence(*samples) == expect


def test_a_step_is_kept():
    ev = PositionEvidence()
    ev.update(3e-3, 0.0, 1e-4, True)
    assert kind(ev.sign, ev.rho_max, ev.step) == STEP


@pytest.mark.parametrize(
    "evidence, invalid_y, fits, valid, u, inputs_ok, ok",
    [
        (STEP, False, True, True, False, True, True),
        (STEP, False, True, False, False, True, True),  # a step needs no model: outside the envelope too
        (STEP, False, False, True, False, True, False),  # but the model must have fitted this axis
        (GROSS, False, True, True, True, True, True),  # the spool residual vouches for y_V
        (GROSS, False, True, True, False, True, False),  # without u a y_V offset makes the model travel too
        (GROSS, False, True, False, True, True, False),  # outside the envelope a gross deflection proves nothing
        (DRIFT, False, True, True, True, True, False),  # with u still a leakage deflects like a drift
        (DRIFT, False, True, True, False, True, False),  # without u a y_V offset looks the same
        (SCALE, False, True, True, True, True, False),  # a valve flow off looks the same
        (None, False, True, True, True, True, False),
        (DRIFT, False, True, True, True, False, False),  # the soft sensor's own inputs in doubt
        (None, True, False, False, False, False, True),  # y gone: the soft sensor is all that is left
    ],
)
def test_may_switch(evidence, invalid_y, fits, valid, u, inputs_ok, ok):
    assert may_switch(evidence, invalid_y, fits, valid, u, inputs_ok) == ok


@pytest.mark.parametrize(
    "evidence, valid, frozen, ok",
    [
        (GROSS, True, True, True),  # a reading repeated exactly while the model travelled: stuck
        (GROSS, False, True, False),  # still only inside the envelope
        (DRIFT, True, True, False),  # a frozen reading proves no drift
    ],
)
def test_without_u_a_gross_deflection_switches_only_on_a_frozen_reading(evidence, valid, frozen, ok):
    assert may_switch(evidence, False, True, valid, False, True, frozen) == ok


def test_fit_needs_a_quiet_stretch_with_motion():
    f = FitMonitor(3, 0.01)
    assert not any(f.update(True, True, 0.001) for _ in range(5))  # quiet but hardly moving
    f = FitMonitor(3, 0.01)
    assert [f.update(True, True, 0.004) for _ in range(3)] == [False, False, True]
    f = FitMonitor(3, 0.01)
    f.update(True, True, 0.004)
    f.update(True, False, 0.004)  # a symptom starts it again
    assert [f.update(True, True, 0.004) for _ in range(3)] == [False, False, True]
    f = FitMonitor(2, 0.0)
    assert not f.update(False, True, 0.1) and not f.update(False, True, 0.1)  # outside: no evidence


@pytest.mark.parametrize(
    "n_frozen, travel, vouched, dead",
    [
        (50, [3e-3] * 5, True, True),  # frozen over the window while every model moved 3 mm
        (50, [-2.5e-3] * 5, True, True),  # either way
        (49, [3e-3] * 5, True, False),  # not yet the whole window
        (50, [3e-3, 3e-3, 3e-3, 3e-3, 1e-3], True, False),  # one model saw too little travel
        (50, [3e-3, 3e-3, -3e-3, 3e-3, 3e-3], True, False),  # the models disagree on the direction
        (50, [1e-4] * 5, True, False),  # at rest (a quantized healthy y repeats there)
        (500, [3e-3] * 5, False, False),  # the spool sensor not vouched for: a y_V offset moves the models
    ],
)
def test_a_reading_is_dead_when_it_froze_while_every_model_travelled(n_frozen, travel, vouched, dead):
    assert dead_reading(n_frozen, 50, travel, vouched) is dead


def test_dead_reading_needs_the_gross_travel():
    assert dead_reading(50, 50, [D_GROSS] * 5, True)
    assert not dead_reading(50, 50, [0.99 * D_GROSS] * 5, True)


@pytest.mark.slow
@pytest.mark.parametrize("offset", [-3e-3, 0.0])
def test_a_y_offset_under_a_cavitating_load_is_reported_and_not_switched(fmu_paths, offset):
    """A pulling load of 3.9 kN (8-12 s of a 4-s cycle of steps 0 / 7.85 / -3.9 kN, multisine, 40 degC)
    cavitates a chamber, where the residuals' step test of y cannot run; a -1 %-of-FS offset of y
    starting as the load lets go is seen by the reading's own pulse (symptoms.ReadingPulse) four
    samples later and reported as y_suspect_neg: the soft sensor, which integrates the same broken
    chamber models, does not take over (y_C stays y). Fault-free, the same run diagnoses nothing.
    (The envelope campaign's y_offset_in_every_state, on another noise seed.)"""
    import numpy as np

    from faultmanager.classes import CODE
    from servoaxis.sim.master import Scenario, simulate

    plant = {"T_P_start": 313.15, "noise_seed": 211, "y_start": 0.15}
    if offset:
        plant.update(fault_kind=1, fault_magnitude=offset, fault_sensor=7, fault_time=12.0)
    sc = Scenario.from_dict(
        {
            "stop_time": 12.5,
            "T_0": 1e-3,
            "load": {"kind": "steps", "levels": [0.0, 7850.0, -3900.0], "period": 4.0},
            "trajectory": {"kind": "multisine", "amplitude": 0.05, "frequencies": [0.17, 0.41, 0.83, 1.3], "seed": 31},
            "use_fault_manager": "core",
            "plant": plant,
        }
    )
    r = simulate(sc, fmu_dir=fmu_paths["HydraulicServoAxis"].parent)
    t, detected = np.asarray(r["time"]), np.asarray(r["fault_detected"]) > 0.5
    assert (np.asarray(r["p_A"])[(t > 8.0) & (t < 12.0)].min() < 1e5) or (
        np.asarray(r["p_B"])[(t > 8.0) & (t < 12.0)].min() < 1e5
    )  # a chamber did cavitate
    assert not (np.asarray(r["soft_sensor_active"]) > 0.5).any()
    np.testing.assert_array_equal(np.asarray(r["y_C"]), np.asarray(r["y"]))
    if not offset:
        assert not detected.any()
        return
    assert not detected[t < 12.0].any()
    first = t[detected][0]
    assert first - 12.0 <= 0.010
    assert int(np.asarray(r["fault_class"])[-1]) == CODE["y_suspect_neg"]
