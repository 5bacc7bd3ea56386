"""The commissioned envelope (faultmanager.envelope) and the regimes of the thresholds (faultmanager.regimes)."""

import numpy as np
import pytest

from faultmanager.envelope import (
    END_ZONE,
    N_BINS,
    P_MARGIN,
    Envelope,
    Validity,
    at_end,
    edge_drops,
    opening_bin,
    record,
    widen,
)
from faultmanager.regimes import RegimeTracker, opening_class, window_regimes

A_A, A_B, YMAX, YMIN = 1.9635e-3, 1.1592e-3, 1e-3, 2e-5


def _samples():
    """Extending at 40 % opening, retracting at 20 %, standstill; 40 degC; moderate loads."""
    out = []
    for k in range(200):
        out.append((80e5, 30e5 + 1e3 * k, 50e5, 313.15, 4e-4, 0.01))
        out.append((80e5, 35e5, 60e5 - 1e3 * k, 313.15 + 0.01 * k, -2e-4, 0.008))
        out.append((80e5, 32e5, 55e5, 313.15, 0.0, 0.0))
    return out


@pytest.fixture
def env():
    return Envelope(record(_samples(), A_A, A_B, YMAX, YMIN), A_A, A_B, YMAX, YMIN)


def test_record_keeps_the_ranges_per_direction_and_opening():
    data = record(_samples(), A_A, A_B, YMAX, YMIN)
    j = opening_bin(0.4)
    assert data["cells"]["pos"][j][:2] == [80e5 - 30e5 - 199e3, 50e5] and data["cells"]["pos"][j][2:4] == [50e5, 50e5]
    assert sum(c is not None for c in data["cells"]["pos"]) == 1 and len(data["cells"]["pos"]) == N_BINS
    assert data["T_P"] == [313.15, pytest.approx(313.15 + 1.99)] and data["travel_max"] == 0.01
    assert data["p_chamber_min"] == 30e5


def test_inside_where_recorded_outside_elsewhere(env):
    assert env.inside(80e5, 31e5, 50e5, 313.15, 4e-4, 0.009)  # recorded
    assert env.inside(80e5, 32e5, 55e5, 313.15, 0.0, 0.0)  # at rest
    assert not env.inside(80e5, 31e5, 50e5, 283.15, 4e-4, 0.009)  # a cold start
    assert not env.inside(80e5, 31e5, 50e5, 313.15, 9e-4, 0.009)  # an opening never recorded
    assert not env.inside(80e5, 31e5, 50e5, 313.15, 4e-4, 0.02)  # faster than recorded
    assert not env.inside(80e5, 31e5, 70e5, 313.15, 4e-4, 0.009)  # outlet drop beyond its range
    assert not env.inside(80e5, 1e5, 50e5, 313.15, 4e-4, 0.009)  # near cavitation
    assert not env.inside(80e5, 75e5, 10e5, 313.15, 0.0, 0.0)  # a load pressure never recorded


def test_ranges_widen_by_their_span_and_at_least_the_margin():
    assert widen(10e5, 20e5, P_MARGIN) == (8e5, 22e5)
    assert widen(10e5, 100e5, P_MARGIN) == (1e5, 109e5)
    assert edge_drops(80e5, 30e5, 50e5, 1e-4) == (50e5, 50e5) and edge_drops(80e5, 30e5, 50e5, -1e-4) == (30e5, 30e5)


def test_validity_holds_a_window_after_the_last_sample_outside():
    v = Validity(3)
    assert v.update(True)
    assert [v.update(x) for x in (False, True, True, True, True)] == [False, False, False, True, True]


def test_regime_tracker_equals_the_windowed_maximum():
    rng = np.random.default_rng(1)
    yv = np.clip(np.cumsum(rng.normal(0, 4e-5, 5000)), -1.05e-3, 1.05e-3)
    tr = RegimeTracker(50, 400, 1e-3)
    got = np.array([tr.update(v) for v in yv])
    assert (got[:, 0] == window_regimes(yv, 50, 1e-3)).all() and (got[:, 1] == window_regimes(yv, 400, 1e-3)).all()
    assert [opening_class(a) for a in (0.0, 0.1, 0.2, 0.35, 0.95)] == [0, 1, 1, 2, 3]
    assert RegimeTracker(50, 400, 1e-3, edges=()).update(1e-3) == (0, 0)  # one regime


def test_no_colder_than_recorded_and_only_the_margin_warmer(env):
    """Recorded 40.00-41.99 degC: valid from T_COLD_MARGIN (0.1 K: a start at the coldest) below the
    coldest sample up to T_MARGIN (2 K) above the warmest (cold oil: the parity sets do not
    extrapolate there)."""
    at = dict(p_S=80e5, p_A=32e5, p_B=55e5, y_V=0.0, D=0.0)
    assert env.inside(T_f=313.15 - 0.09, **at)
    assert not env.inside(T_f=313.15 - 0.11, **at)
    assert env.inside(T_f=313.15 + 1.99 + 1.95, **at)
    assert not env.inside(T_f=313.15 + 1.99 + 2.05, **at)


def test_the_manager_holds_validity_over_every_sample_a_window_reads():
    """The long window's W_long increments read W_long + 1 samples (each its own and the one before:
    pressure change, 1/p_abs), so a sample outside must keep model_valid false until it has left
    the earliest of them: one sample longer than the window."""
    from faultmanager import Manager, Params

    p = Params()
    m = Manager(p)
    hold = max(p.W, p.W_long) + 1
    v = m.validity
    v.update(False)
    assert [v.update(True) for _ in range(hold)] == [False] * (hold - 1) + [True]


def test_no_model_holds_at_an_end_stop():
    assert at_end(0.0, 0.3) and at_end(END_ZONE, 0.3) and at_end(0.3 - END_ZONE, 0.3) and at_end(0.31, 0.3)
    assert not at_end(END_ZONE + 1e-6, 0.3) and not at_end(0.3 - END_ZONE - 1e-6, 0.3) and not at_end(0.15, 0.3)


@pytest.mark.slow
def test_an_impact_at_the_extended_stop_is_no_fault(fmu_paths):
    """A full-stroke cycle into both stops, fault-free (20 degC, 30 mm/s, seed 501): the impact at
    the extended stop at 5.5 s bounced the piston, r_1 showed a symptom for 2 samples before the
    envelope's pressures fell out of range, and the detection latched for the rest of the run
    (docs/results/envelope.md, "End-stop impacts")."""
    from servoaxis.sim.master import Scenario, simulate

    sc = Scenario.from_dict(
        {
            "stop_time": 7.0,
            "T_0": 1e-3,
            "trajectory": {"kind": "trapezoid", "offset": 0.15, "amplitude": 0.156, "speed": 0.03, "dwell": 2.0},
            "use_fault_manager": "core",
            "plant": {"noise_seed": 501, "T_P_start": 273.15 + 20.0},
        }
    )
    r = simulate(sc, fmu_dir=fmu_paths["HydraulicServoAxis"].parent)
    assert r["y_true"].max() > 0.2999  # the piston did reach the stop
    assert not (r["fault_detected"] > 0.5).any()
    assert not (r["model_valid"][r["y_true"] > 0.3 - 1e-4] > 0.5).any()
