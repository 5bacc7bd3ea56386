"""The manager: contract of DEVELOPERS.md, pickle round trip, bad input, cost per sample."""

import math
import pickle
import time
import warnings

import pytest

from faultmanager import CLASSES, Manager, Params
from faultmanager.classes import CODE


def _inputs(N, seed=0, y_offset=0.0, k_fault=None):
    """A motion consistent with the nominal models of both chambers (linear valve, p_T = 0)."""
    import random

    from faultmanager.parity import nominal_theta

    p = Params()
    a1 = nominal_theta(p)[1][1] * p.A_A  # b_V = a1 y_V
    rng = random.Random(seed)
    out = []
    y = 0.15
    k_AB = (p.A_B / p.A_A) ** 2
    for k in range(N):
        t = k * 1e-3
        yv = 3e-4 * math.sin(2 * math.pi * 0.5 * t)
        if yv >= 0:
            pA = 30e5
            pB = k_AB * (80e5 - pA)
            v = a1 * yv * math.sqrt(80e5 - pA) / p.A_A
        else:
            pB = 70e5
            pA = (80e5 - pB) / k_AB
            v = a1 * yv * math.sqrt(pA) / p.A_A
        yy = y + 3e-6 * rng.gauss(0, 1) + (y_offset if k_fault is not None and k >= k_fault else 0.0)
        out.append((80e5 + 1e3 * rng.gauss(0, 1), 80e5 + 1e3 * rng.gauss(0, 1), pA, pB, 313.15, yv, yy))
        y += v * 1e-3
    return out


# The synthetic inputs here are not a consistent hydraulic motion, so the logic is tested
# with wide thresholds (5 mm); the residuals' thresholds proper come from commissioning and
# are tested with the plant FMU (test_core_plant.py). The model vouches for itself after 0.5 s
# without a symptom here (the synthetic motion is slow; FitMonitor has tests of its own).
WIDE = dict(thresholds=(5e-3,) * 5, t_fit=0.5, fit_travel=0.0, use_envelope=False)


@pytest.fixture
def manager():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Manager(Params(**WIDE))


def test_contract_attributes(manager):
    m = manager
    m.step(80e5, 79e5, 30e5, 20e5, 313.15, 1e-4, 0.15)
    assert isinstance(m.y_C, float) and isinstance(m.y_hat, float)
    assert isinstance(m.soft_sensor_active, bool) and isinstance(m.fault_detected, bool)
    assert isinstance(m.fault_class, int)
    assert len(m.r) == 5 and len(m.symptoms) == 5 and all(s in (-1, 0, 1) for s in m.symptoms)
    assert len(m.degrees) == len(CLASSES)
    assert len(m.theta_pos) == 4 and len(m.theta_neg) == 4
    assert isinstance(m.G_AB_hat, float) and isinstance(m.kappa_A_hat, float)
    assert Params().lambda_ < 1.0


def test_pickle_round_trip_is_bit_identical(manager):
    m = manager
    data = _inputs(3000)
    for s in data[:2000]:
        m.step(*s)
    m2 = pickle.loads(pickle.dumps(m))
    for s in data[2000:]:
        m.step(*s)
        m2.step(*s)
        assert (m.y_C, m.y_hat, m.r, m.degrees, m.theta_pos, m.fault_class) == (
            m2.y_C,
            m2.y_hat,
            m2.r,
            m2.degrees,
            m2.theta_pos,
            m2.fault_class,
        )
    # the same state, byte for byte (each through one more round trip: pickle's memo shares equal
    # strings only where they were one object, which a live manager and a loaded one differ in)
    assert pickle.dumps(pickle.loads(pickle.dumps(m))) == pickle.dumps(pickle.loads(pickle.dumps(m2)))


@pytest.mark.parametrize(
    "index,name", [(0, "p_S"), (1, "p_P"), (2, "p_A"), (3, "p_B"), (4, "T_P"), (5, "y_V"), (6, "y")]
)
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -1e9, 1e12])
def test_bad_input_is_a_symptom_of_its_sensor_never_nan(index, name, bad):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = Manager(Params(**WIDE))
    data = _inputs(500)
    for k, s in enumerate(data):
        s = list(s)
        if k >= 300:
            s[index] = bad
        m.step(*s)
        outs = [m.y_C, m.y_hat, m.G_AB_hat, m.kappa_A_hat] + m.r + m.degrees + m.theta_pos + m.theta_neg
        assert all(math.isfinite(v) for v in outs)
    assert m.fault_detected and m.fault_class == CODE[name + "_invalid"]
    assert m.soft_sensor_active == (name == "y")


def test_y_offset_switches_to_the_soft_sensor(manager):
    m = manager
    k0 = 2000
    data = _inputs(2600, y_offset=0.02, k_fault=k0)
    for k, s in enumerate(data):
        m.step(*s)
        if k == k0 - 1:
            assert not m.fault_detected and m.y_C == s[6]
        if k == k0:
            assert m.fault_detected and m.fault_class == CODE["y_offset_pos"] and m.soft_sensor_active
    # the soft sensor has not taken the offset over (the synthetic motion fits the nominal
    # model only, so the commissioned soft-sensor model drifts somewhat here)
    assert abs(m.y_C - (data[-1][6] - 0.02)) < abs(m.y_C - data[-1][6])


def test_cost_per_sample(manager):
    """Measured, reported; the aim is < 40 us (the assertion leaves room for slow CI machines)."""
    m = manager
    data = _inputs(5000)
    t0 = time.perf_counter()
    for s in data:
        m.step(*s)
    dt = (time.perf_counter() - t0) / len(data)
    print(f"\nManager.step: {dt * 1e6:.1f} us per sample")
    assert dt < 200e-6


def test_long_window_from_the_commissioning_file_and_off_without_it():
    from faultmanager import Manager, Params

    m = Manager(Params())
    assert m.long is not None and m.long["W"] == Params().W_long
    rows = m.long["thresholds"]
    assert len(rows) == len(m.regimes.edges) + 1 and all(len(r) == 5 for r in rows) and m.diagnoser.long is not None
    assert Manager(Params(W_long=0)).long is None  # W_long differs from the file's: unused
    assert Manager(Params(W_long=0)).diagnoser.long is None


def test_placeholder_inputs_at_start_are_held_not_diagnosed():
    """fmpy's SSP master hands every connector 0.0 at t = 0: no <sensor>_invalid may latch."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = Manager(Params(**WIDE))
    data = _inputs(800)
    m.step(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # T_P = 0 K is impossible
    for s in data:
        m.step(*s)
        assert math.isfinite(m.y_C)
    assert not m.fault_detected and m.fault_class == CODE["fault_free"] and m.model_valid
    m = Manager(Params(thresholds=(5e-3,) * 5, use_envelope=False))
    for s in data[:400]:
        m.step(*s)
    # the model has not run long enough without a symptom to vouch for itself: not valid yet
    assert not m.fault_detected and m.fault_class == CODE["model_not_valid"] and not m.model_valid


def test_sensor_invalid_from_the_start_is_diagnosed_after_start_up():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = Params(**WIDE)
        m = Manager(p)
    n_startup = int(round(p.t_startup / p.T_0))
    for k, s in enumerate(_inputs(n_startup + 5)):
        s = list(s)
        s[4] = float("nan")
        m.step(*s)
        assert (m.fault_class == CODE["T_P_invalid"]) == (k >= n_startup)


def test_fallback_velocity_evaluates_the_parity_curve_in_the_opening_beyond_the_overlap():
    """Before the estimator is ready, eq. (4) takes the commissioned r_2 model, whose valve polynomial
    is in the opening x = sign(y_V) max(|y_V| - x0, 0) (parity.py): inside the overlap x = 0 (what
    is left is the constant a0 and the leakage, as in ParityBank), beyond it the polynomial at x,
    not at y_V (which gave 4.4 against 0.70 mm/s at half the overlap, 101 against 90 mm/s at x0 + 0.2 mm)."""
    from faultmanager.parity import opening

    m = Manager(Params())
    m.step(100e5, 99e5, 40e5, 35e5, 313.15, 0.0, 0.1)  # selects the parity set at T_P
    assert not (m.estimator.ready_pos or m.estimator.ready_neg)
    x0, ym = m.parity.x0, m.params.y_V_max
    assert x0 > 0.0
    th = m.parity.theta[1]
    p_S, p_A, p_B, y = 100e5, 40e5, 35e5, 0.1
    leak = -th[4] * (p_A - p_B)
    g = math.sqrt(p_S - p_A)
    assert m._velocity(p_S, p_A, p_B, 0.5 * x0, y, 0.0) == pytest.approx(th[0] * g + leak, rel=1e-12)
    g_neg = math.sqrt(p_A - m.params.p_T)
    want_neg = th[7] * g_neg - th[11] * (p_A - p_B)
    assert m._velocity(p_S, p_A, p_B, -0.5 * x0, y, 0.0) == pytest.approx(want_neg, rel=1e-12)
    yv = x0 + 2e-4
    x = opening(yv, x0, ym)
    assert x == pytest.approx(2e-4)
    want = (th[0] + x * (th[1] + x * (th[2] + x * th[3]))) * g + leak
    assert m._velocity(p_S, p_A, p_B, yv, y, 0.0) == pytest.approx(want, rel=1e-12)
    assert opening(2 * ym, x0, ym) == ym - x0 and opening(-2 * ym, x0, ym) == -(ym - x0)


def test_the_pulse_of_y_gives_a_position_class_only_before_a_detection_and_where_the_model_is_not_valid():
    """Manager._pulse_class on a reading that steps +3 mm at sample j of a 0.2 m/s move, with the
    chambers' step test off: the class (sign of the step) comes m samples later, and only after the
    start-up, before a detection, with the model not valid and the soft sensor inactive. Its window
    survives a pickle."""
    m = Manager(Params())
    pt = m.pulse
    assert pt is not None and pt.bound > 1e-3  # twice the shipped envelope's fastest travel per sample

    def run(mgr, j, sign=1.0, k0=None, valid=False, detected=False, n=40):
        k0 = mgr._n_startup if k0 is None else k0
        out = {}
        for i in range(n):
            y = 0.1 + 0.2e-3 * i + (sign * 3e-3 if i >= j else 0.0)
            c = mgr._pulse_class(y, False, k0 + i, detected, valid)
            if c is not None:
                out[i] = c
        return out

    half = pt.m
    assert run(Manager(Params()), 20) == {20 + half: "y_offset_pos"}
    assert run(Manager(Params()), 20, sign=-1.0) == {20 + half: "y_offset_neg"}
    assert run(Manager(Params()), 20, valid=True) == {}
    assert run(Manager(Params()), 20, detected=True) == {}
    # a step within the start-up is not judged, though the sample that would judge it lies after it
    assert run(Manager(Params()), 20, k0=Manager(Params())._n_startup - 20 - half + 1) == {}
    assert run(Manager(Params()), 20, k0=Manager(Params())._n_startup - 20) == {20 + half: "y_offset_pos"}
    # mid-window through a pickle
    a = Manager(Params())
    run(a, 99, n=22)
    b = pickle.loads(pickle.dumps(a))
    k0 = a._n_startup + 22
    ys = [0.1 + 0.2e-3 * (22 + i) + (3e-3 if i >= 2 else 0.0) for i in range(10)]
    got_a = [a._pulse_class(y, False, k0 + i, False, False) for i, y in enumerate(ys)]
    got_b = [b._pulse_class(y, False, k0 + i, False, False) for i, y in enumerate(ys)]
    assert got_a == got_b and got_a.count("y_offset_pos") == 1
