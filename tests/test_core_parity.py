"""Parity equations: hot path equals the vectorised regression, bounded, y offsets show at once."""

import numpy as np
import pytest

from faultmanager.params import Params
from faultmanager.parity import N_RES, ParityBank, ParitySet, nominal_theta, opening
from servoaxis.design.parity_fit import edge_factor, openings, regressors, window_sums


def _data(N=3000, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(N) * 1e-3
    y_V = 4e-4 * np.sin(2 * np.pi * 1.1 * t) + 1e-5 * rng.normal(size=N)
    p_S = 80e5 + 1e4 * rng.normal(size=N)
    p_P = p_S - 1e5 - 1e4 * rng.normal(size=N)
    p_A = 35e5 + 10e5 * np.sin(2 * np.pi * 0.8 * t) + 1e4 * rng.normal(size=N)
    p_B = 25e5 + 5e5 * np.sin(2 * np.pi * 0.6 * t) + 1e4 * rng.normal(size=N)
    y = 0.15 + 0.05 * np.sin(2 * np.pi * 0.5 * t) + 2e-6 * rng.normal(size=N)
    T = np.full(N, 313.15)
    return y_V, p_S, p_P, p_A, p_B, T, y


@pytest.mark.parametrize("dp_lam, x0", [(0.0, 0.0), (1e5, 0.0), (4e5, 0.0), (1e5, 20e-6)])
def test_hot_path_equals_vectorised_window(dp_lam, x0):
    """The hot path pinned against the array form, for the pure square root and the laminar edge law,
    and with a commissioned overlap x0 (the opening beyond it, clamped at full opening: the spool
    here passes the overlap and saturates)."""
    p = Params(W=50)
    th = np.array(nominal_theta(p))
    th *= np.random.default_rng(1).uniform(0.8, 1.2, size=th.shape)
    bank = ParityBank(p, ParitySet([313.15], [th.tolist()]), overlap=x0, dp_lam=dp_lam)
    y_V, p_S, p_P, p_A, p_B, T, y = _data()
    if x0:
        y_V = 3.0 * y_V  # +-1.2 mm: beyond y_V_max
    p_B = p_B + 52e5 * (y_V < 0)  # the inlet edge P->B near and through zero drop retracting
    r_hot = np.array([list(bank.step(p_S[k], p_P[k], p_A[k], p_B[k], T[k], y_V[k], y[k])) for k in range(len(y))])
    R = regressors(y_V, p_S, p_P, p_A, p_B, y, p, x0=x0, dp_lam=dp_lam)
    Rw = window_sums(R, p.W)
    dy = y - np.concatenate([np.full(p.W, y[0]), y[: -p.W]])
    r_vec = dy[:, None] - np.einsum("nij,ij->ni", Rw, th)
    assert np.max(np.abs(r_hot - r_vec)) < 1e-12


def test_opening_is_the_hot_paths_and_the_array_forms():
    """parity.opening (the fallback velocity's and the estimator prior's) equals the opening the array
    form uses (itself pinned to ParityBank.step above): zero inside the overlap, clamped at full opening."""
    ym, x0 = 1e-3, 20e-6
    y_V = np.array([-2e-3, -1e-3, -5e-4, -20e-6, -1e-5, 0.0, 1e-5, 20e-6, 3e-5, 5e-4, 1e-3, 2e-3])
    assert [opening(v, x0, ym) for v in y_V] == openings(y_V, x0, ym).tolist()


def test_zero_for_data_the_model_generates_and_bounded_for_a_wrong_model():
    p = Params(W=40)
    th = np.array(nominal_theta(p))
    y_V, p_S, p_P, p_A, p_B, T, _ = _data()
    R = regressors(y_V, p_S, p_P, p_A, p_B, np.full(len(T), 0.15), p)
    # positions that follow model 2 exactly (V_A fixed at y = 0.15 for the regressors)
    y = 0.15 + np.cumsum(R[:, 1, :] @ th[1])
    pp = Params(W=40)
    bank = ParityBank(pp, ParitySet([313.15], [th.tolist()]))
    # the regressors used y = 0.15; recompute with the bank on the generated y: V_A differs slightly
    r = np.array([list(bank.step(p_S[k], p_P[k], p_A[k], p_B[k], T[k], y_V[k], y[k])) for k in range(len(y))])
    assert np.max(np.abs(r[:, 1])) < 3e-5  # only the V_A(y) of the compressibility term differs
    # the other residuals have model errors, but a windowed residual cannot drift
    first, last = np.abs(r[:1000]).max(axis=0), np.abs(r[-1000:]).max(axis=0)
    assert np.all(last < 3 * first + 1e-4)


def test_y_offset_shows_at_once_in_all_residuals_for_W_samples():
    p = Params(W=30)
    bank = ParityBank(p, ParitySet([313.15], [nominal_theta(p)]))
    y_V, p_S, p_P, p_A, p_B, T, y = _data(N=1000)
    y = y.copy()
    k0 = 600
    ref = ParityBank(p, ParitySet([313.15], [nominal_theta(p)]))
    for k in range(1000):
        yk = y[k] + (0.02 if k >= k0 else 0.0)
        r = list(bank.step(p_S[k], p_P[k], p_A[k], p_B[k], T[k], y_V[k], yk))
        r0 = list(ref.step(p_S[k], p_P[k], p_A[k], p_B[k], T[k], y_V[k], y[k]))
        diff = np.array(r) - np.array(r0)
        if k0 <= k < k0 + p.W:
            assert diff == pytest.approx([0.02] * N_RES, abs=2e-5)  # V_A changes the compressibility term a little
        elif k >= k0 + p.W + 1:
            assert np.max(np.abs(diff)) < 1e-4


def test_temperature_interpolation():
    p = Params()
    a = np.array(nominal_theta(p))
    s = ParitySet([333.15, 293.15], [(2 * a).tolist(), a.tolist()])
    assert np.allclose(s.at(313.15), 1.5 * a)
    assert np.allclose(s.at(250.0), a)  # clamped
    assert np.allclose(s.at(400.0), 2 * a)


def test_three_sets_or_more_interpolate_a_quadratic_exactly():
    """Sets sampled from theta(T) = a (1 + c1 (T - 293.15) + c2 (T - 293.15)^2): the Lagrange quadratic
    through the three nearest reproduces it everywhere between the sets (with three sets and with five,
    unevenly spaced), the sets themselves at their temperatures, and holds the end sets outside."""
    a = np.array(nominal_theta(Params()))

    def theta(T):
        x = T - 293.15
        return a * (1.0 + 0.03 * x + 4e-4 * x * x)

    for temps in ([293.15, 313.15, 333.15], [293.15, 300.15, 313.15, 330.15, 343.15]):
        s = ParitySet(temps[::-1], [theta(T).tolist() for T in temps[::-1]])
        for T in np.linspace(temps[0], temps[-1], 57):
            assert np.allclose(s.at(float(T)), theta(T), rtol=1e-12, atol=0.0)
        for T in temps:
            assert s.at(T) == theta(T).tolist() or np.allclose(s.at(T), theta(T), rtol=1e-15, atol=0.0)
        assert np.allclose(s.at(temps[0] - 5.0), theta(temps[0])) and np.allclose(
            s.at(temps[-1] + 5.0), theta(temps[-1])
        )
    # continuous where the triple changes (at the sets' own temperatures), on sets that no quadratic fits
    s = ParitySet(temps, [(theta(T) * (1.0 + 0.01 * ((i % 2) - 0.5))).tolist() for i, T in enumerate(temps)])
    sweep = np.array([s.at(float(T)) for T in np.linspace(temps[0], temps[-1], 50001)])
    step = np.max(np.abs(np.diff(sweep, axis=0)) / (np.abs(sweep[:-1]) + 1e-300))
    assert step < 1e-4  # a jump of the 1 % alternation would be ~1e-2


def test_long_window_equals_vectorised_window_and_travel():
    """The long window (O(1): rings of cumulative sums) is the same bounded form over W_long."""
    p = Params(W=50, W_long=400)
    th = np.array(nominal_theta(p))
    th *= np.random.default_rng(2).uniform(0.8, 1.2, size=th.shape)
    bank = ParityBank(p, ParitySet([313.15], [th.tolist()]))
    y_V, p_S, p_P, p_A, p_B, T, y = _data()
    rL, DL = [], []
    for k in range(len(y)):
        bank.step(p_S[k], p_P[k], p_A[k], p_B[k], T[k], y_V[k], y[k])
        rL.append(list(bank.rL))
        DL.append(bank.DL)
    R = regressors(y_V, p_S, p_P, p_A, p_B, y, p)
    WL = p.W_long
    Rw = window_sums(R, WL)
    dy = y - np.concatenate([np.full(WL, y[0]), y[:-WL]])
    r_vec = dy[:, None] - np.einsum("nij,ij->ni", Rw, th)
    assert np.max(np.abs(np.array(rL) - r_vec)) < 1e-12
    D_vec = window_sums(np.abs(R[:, 1, :] @ th[1]), WL)
    assert np.max(np.abs(np.array(DL) - D_vec)) < 1e-12
    assert not hasattr(ParityBank(Params(W_long=0), ParitySet([313.15], [th.tolist()])), "cumring")


class _CountingSet(ParitySet):
    calls = 0

    def at(self, T_P):
        _CountingSet.calls += 1
        self.last_T = T_P
        return super().at(T_P)


@pytest.mark.parametrize("tau_T", [0.0, 1.0])
def test_temperature_low_pass_selects_the_parameters(tau_T):
    """The parameter set follows T_P through the low-pass of tau_T: 0.1 K of sensor noise re-selects
    it in most samples unfiltered, almost never filtered; a 10 K step is followed with the time
    constant tau_T (63 % after tau_T)."""
    p = Params(tau_T=tau_T)
    th = nominal_theta(p)
    pset = _CountingSet([293.15, 333.15], [th, th])
    bank = ParityBank(p, pset)
    rng = np.random.default_rng(3)
    y_V, p_S, p_P, p_A, p_B, _T, y = _data(N=2000)
    _CountingSet.calls = 0
    for k in range(2000):
        bank.step(p_S[k], p_P[k], p_A[k], p_B[k], 313.15 + 0.1 * rng.normal(), y_V[k], y[k])
    if tau_T == 0.0:
        assert _CountingSet.calls > 1000
        return
    assert _CountingSet.calls <= 10  # the start value (one noisy sample) settling
    n = int(round(tau_T / p.T_0))
    for k in range(n):
        bank.step(p_S[k], p_P[k], p_A[k], p_B[k], 323.15, y_V[k], y[k])
    assert bank.T_f - 313.15 == pytest.approx(10.0 * (1 - np.exp(-1.0)), abs=0.05)
    assert abs(pset.last_T - bank.T_f) <= bank.T_step


def test_edge_law_is_the_square_root_far_from_the_transition_and_laminar_near_zero():
    """dp / (dp^2 + dp_lam^2)^(1/4): sign(dp) sqrt|dp| for dp >> dp_lam, dp / sqrt(dp_lam) at dp -> 0,
    the pure square root for dp_lam = 0 (the paper's law)."""
    dp = np.array([-80e5, -3e5, -1e3, 0.0, 1e3, 3e5, 80e5])
    assert np.array_equal(edge_factor(dp, 0.0), np.sign(dp) * np.sqrt(np.abs(dp)))
    lam = 1e5
    g = edge_factor(dp, lam)
    assert np.allclose(g[[0, -1]], np.sign(dp[[0, -1]]) * np.sqrt(80e5), rtol=2e-4)
    assert np.allclose(g[[2, 4]], dp[[2, 4]] / np.sqrt(lam), rtol=1e-4)  # (1 + 1e-4)^(-1/4) at dp = lam / 100
    assert g[3] == 0.0 and np.all(np.diff(g) > 0)  # monotone through zero
    assert abs(g[5] / np.sqrt(3e5) - (1 + (lam / 3e5) ** 2) ** -0.25) < 1e-12  # 2.6 % below sqrt at 3 dp_lam
