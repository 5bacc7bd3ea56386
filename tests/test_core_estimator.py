"""Estimation of eqs. (10)/(11): recovers a known valve characteristic from model-generated data."""

import numpy as np
import pytest

from faultmanager.estimator import ValveEstimator, svf_design
from faultmanager.model import b_V, flow_A, velocity_A
from faultmanager.params import Params

A_POS = [2e-9, 5.6e-4, -60.0, -8e4]
A_NEG = [-1e-9, 5.0e-4, 40.0, 6e4]
G_TRUE, KAPPA_TRUE = 4e-12, 1.0 / 1.25e9


def synthetic(T=8.0, T0=1e-3, sub=10, seed=0):
    """Chamber-A data that satisfy eq. (4) exactly (fine Euler integration of y)."""
    p = Params()
    rng = np.random.default_rng(seed)
    ph = rng.uniform(0, 2 * np.pi, 6)
    h = T0 / sub
    n = int(T / h)
    t = np.arange(n) * h
    y_V = 4e-4 * np.sin(2 * np.pi * 0.9 * t + ph[0]) + 2e-4 * np.sin(2 * np.pi * 2.7 * t + ph[1])
    p_S = 80e5 + 0.5e5 * np.sin(2 * np.pi * 5.0 * t + ph[2])
    p_A = 35e5 + 12e5 * np.sin(2 * np.pi * 1.3 * t + ph[3])
    pdot_A = 12e5 * 2 * np.pi * 1.3 * np.cos(2 * np.pi * 1.3 * t + ph[3])
    p_B = 25e5 + 8e5 * np.sin(2 * np.pi * 0.7 * t + ph[4])
    y = np.empty(n)
    y[0] = 0.15
    for k in range(n - 1):
        q = flow_A(y_V[k], p_S[k], p_A[k], A_POS, A_NEG)
        y[k + 1] = y[k] + h * velocity_A(q, p_A[k], p_B[k], pdot_A[k], y[k], G_TRUE, KAPPA_TRUE, p.A_A, p.V_0A)
    s = slice(0, n, sub)
    return p_S[s], p_A[s], p_B[s], y_V[s], y[s]


def test_svf_design_is_unit_gain_and_derivative():
    (Phi, Gam) = svf_design(40.0, 1e-3)
    # steady state of x(k+1) = Phi x + Gam u for u = 1 is (1, 0)
    a = np.array(Phi)
    g = np.array(Gam)
    xs = np.linalg.solve(np.eye(2) - a, g)
    assert xs == pytest.approx([1.0, 0.0], abs=1e-12)
    # a sampled ramp u = k T0 gives a filtered derivative of 1 (up to the ZOH staircase ripple)
    x = np.zeros(2)
    for k in range(2000):
        x = a @ x + g * (k * 1e-3)
    assert x[1] == pytest.approx(1.0, rel=1e-2)


@pytest.fixture(scope="module")
def estimated():
    p = Params(d=5, lambda_=0.9995, n_min=200)
    est = ValveEstimator(p)
    data = synthetic()
    for k in range(len(data[0])):
        est.push(*(float(a[k]) for a in data))
    est.refresh()
    return est, p


def test_valve_characteristic_recovered(estimated):
    est, p = estimated
    assert est.ready_pos and est.ready_neg
    for a_hat, a_true, sign in ((est.a_pos, A_POS, 1.0), (est.a_neg, A_NEG, -1.0)):
        yv = sign * np.linspace(0.1e-3, 0.55e-3, 20)
        b_hat = np.array([b_V(a_hat, v) for v in yv])
        b_true = np.array([b_V(a_true, v) for v in yv])
        assert np.max(np.abs(b_hat - b_true) / np.abs(b_true)) < 0.01


def test_leakage_and_compressibility_estimated(estimated):
    est, p = estimated
    assert est.kappa_A == pytest.approx(KAPPA_TRUE, rel=0.1)
    assert est.G_AB == pytest.approx(G_TRUE, rel=0.5)


def test_zeros_before_enough_data_and_delay():
    p = Params(d=7, n_min=200)
    est = ValveEstimator(p)
    data = synthetic(T=0.3)
    for k in range(150):
        est.push(*(float(a[k]) for a in data))
    est.refresh()
    assert est.a_pos == [0.0] * 4 and est.a_neg == [0.0] * 4
    assert est.G_AB == 0.0 and est.kappa_A == 0.0
    # the sample pushed at k is processed at k + d
    e2 = ValveEstimator(p)
    for _k in range(7):
        e2.push(80e5, 30e5, 20e5, 1e-4, 0.1)
        assert not e2.started
    e2.push(80e5, 30e5, 20e5, 1e-4, 0.1)
    assert e2.started


def test_stop_freezes():
    p = Params(d=3, n_min=50)
    est = ValveEstimator(p)
    data = synthetic(T=2.0)
    N = len(data[0])
    for k in range(N // 2):
        est.push(*(float(a[k]) for a in data))
    est.stop()
    S = [row[:] for row in est.pos.S]
    for k in range(N // 2, N):
        est.push(*(float(a[k]) for a in data))
    assert est.pos.S == S


def test_data_at_rest_enter_without_forgetting():
    """Spool near null (|y_V| <= y_V_min, the axis at rest): the samples update the branch (the rest
    point is where the soft sensor's loop parks the spool) but discount nothing, so the information
    the motions gave about the open valve stays (M_after - M_before positive semi-definite)."""
    p = Params(d=3, n_min=50)
    est = ValveEstimator(p)
    data = synthetic(T=2.0)
    for k in range(len(data[0])):
        est.push(*(float(a[k]) for a in data))
    M0 = np.array(est.neg.information())
    c0 = est.neg.count
    y = 0.15
    for _k in range(3000):  # 3 s at rest on the negative side, just beyond null
        est.push(80e5, 30e5, 50e5, -0.9 * p.y_V_min, y)
    assert est.neg.count > c0 + 2500  # they entered
    dM = np.array(est.neg.information()) - M0
    assert np.min(np.linalg.eigvalsh(dM)) >= -1e-9 * np.max(np.abs(M0))


def _plain_filter_step(est, p_S, p_A, p_B, y_V, y, xs):
    """The eleven state-variable filter channels of ValveEstimator._process as the plain loop."""
    from math import sqrt

    ym = est.y_V_max
    x = 1.0 if y_V > ym else (-1.0 if y_V < -ym else y_V / ym)
    u = [0.0] * 11
    if y_V != 0.0:
        dp = (p_S - p_A) if y_V > 0.0 else (p_A - est.p_T)
        g = (sqrt(dp) if dp >= 0.0 else -sqrt(-dp)) * est._k_valve
        off = 0 if y_V > 0.0 else 4
        for j in range(4):
            u[off + j] = g
            g *= x
    u[8] = -(p_A - p_B) * est.G_ref / est.Q_ref
    u[9] = p_A
    u[10] = y
    for c in range(11):
        a, b = xs[2 * c], xs[2 * c + 1]
        xs[2 * c] = est._p11 * a + est._p12 * b + est._g1 * u[c]
        xs[2 * c + 1] = est._p21 * a + est._p22 * b + est._g2 * u[c]


def test_written_out_filter_equals_the_plain_loop():
    est = ValveEstimator(Params(d=0))
    data = synthetic(T=0.5)
    est._process(*(float(a[0]) for a in data))  # starts the filters in steady state
    xs = list(est.x)
    for k in range(1, len(data[0])):
        sample = [float(a[k]) for a in data]
        _plain_filter_step(est, *sample, xs)
        est._process(*sample)
        assert est.x == xs, k
