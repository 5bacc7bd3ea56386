"""DSFI equals exponentially weighted batch least squares."""

import random

import numpy as np
import pytest

from faultmanager.dsfi import DSFI


def _batch(Psi, Y, lam):
    N = len(Y)
    w = lam ** np.arange(N - 1, -1, -1.0)
    M = (Psi * w[:, None]).T @ Psi
    v = (Psi * w[:, None]).T @ Y
    return np.linalg.solve(M, v), M


@pytest.mark.parametrize("n,lam,N", [(4, 0.995, 2000), (6, 0.9995, 3000), (3, 1.0, 500)])
def test_equals_weighted_batch_ls(n, lam, N):
    rng = np.random.default_rng(n)
    Psi = rng.normal(size=(N, n)) * rng.uniform(0.1, 10.0, size=n)
    theta0 = rng.normal(size=n)
    Y = Psi @ theta0 + 0.1 * rng.normal(size=N)
    f = DSFI(n, lam)
    for psi, y in zip(Psi.tolist(), Y.tolist()):
        f.update(psi, y)
    th_ref, M_ref = _batch(Psi, Y, lam)
    th = np.array(f.theta)
    M = np.array(f.information())
    assert np.max(np.abs(th - th_ref)) <= 1e-9 * np.max(np.abs(th_ref))
    assert np.max(np.abs(M - M_ref)) <= 1e-9 * np.max(np.abs(M_ref))
    # the loss is the weighted sum of squared residuals at the estimate
    w = lam ** np.arange(N - 1, -1, -1.0)
    V_ref = float(np.sum(w * (Y - Psi @ th_ref) ** 2))
    assert f.loss == pytest.approx(V_ref, rel=1e-8)


def test_S_upper_triangular_with_nonnegative_diagonal():
    rng = random.Random(1)
    f = DSFI(5, 0.99)
    for _ in range(50):
        f.update([rng.gauss(0, 1) for _ in range(5)], rng.gauss(0, 1))
    for i in range(5):
        assert f.S[i][i] >= 0.0
        for j in range(i):
            assert f.S[i][j] == 0.0


def test_zeros_until_enough_data_and_full_rank():
    f = DSFI(3, 0.99, n_min=10)
    assert f.theta == [0.0, 0.0, 0.0]
    for k in range(9):
        f.update([1.0, float(k), float(k * k)], 1.0)
        assert f.theta == [0.0, 0.0, 0.0]
    f.update([1.0, 9.0, 81.0], 1.0)
    assert f.ready
    assert f.theta[0] == pytest.approx(1.0)
    # rank deficient data never give an estimate
    g = DSFI(2, 0.99, n_min=1)
    for _ in range(20):
        g.update([1.0, 2.0], 3.0)
    assert not g.ready and g.theta == [0.0, 0.0]


def test_no_information_freezes():
    f = DSFI(2, 0.9, min_info=1e-12)
    for k in range(20):
        f.update([1.0, k / 10.0], 2.0)
    S = [row[:] for row in f.S]
    b = f.b[:]
    assert f.update([0.0, 0.0], 5.0) is False
    assert f.update([float("nan"), 1.0], 5.0) is False
    assert f.S == S and f.b == b  # no decay by forgetting while no information arrives


def test_tracks_a_parameter_change_with_forgetting():
    rng = np.random.default_rng(3)
    f = DSFI(2, 0.98)
    for k in range(3000):
        psi = rng.normal(size=2)
        th = (1.0, 2.0) if k < 1500 else (1.5, 2.0)
        f.update(psi.tolist(), float(psi @ th))
    assert f.theta == pytest.approx([1.5, 2.0], rel=1e-9)


def test_update6_is_bit_identical_to_update():
    """The unrolled n = 6 update (the estimator's hot path) does the same arithmetic as update."""
    rng = random.Random(3)
    f, g = DSFI(6, 0.9995, n_min=10), DSFI(6, 0.9995, n_min=10)
    for k in range(3000):
        psi = [rng.gauss(0, 1) for _ in range(6)]
        if k % 7 == 0:
            psi[k % 6] = 0.0  # the no-rotation branch of a row
        if k % 501 == 0:
            psi = [0.0] * 6  # no information: skipped by both
        y = rng.gauss(0, 1)
        forget = k % 3 != 0  # both with and without forgetting
        assert f.update(psi, y, forget) == g.update6(*psi, y, forget)
        assert f.S == g.S and f.b == g.b and f.loss == g.loss and f.count == g.count
    assert f.theta == g.theta and f.ready and g.ready
    with pytest.raises(ValueError):
        DSFI(5).update6(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 1.0)


def test_update_without_forgetting_keeps_the_past():
    """forget=False enters a pair with weight 1 and discounts nothing: the batch LS with the
    weights lambda^(number of later forgetting updates)."""
    rng = np.random.default_rng(7)
    n, lam, N = 4, 0.995, 1500
    Psi = rng.normal(size=(N, n))
    Y = Psi @ rng.normal(size=n) + 0.1 * rng.normal(size=N)
    forget = rng.uniform(size=N) < 0.5
    f = DSFI(n, lam)
    for psi, y, fg in zip(Psi.tolist(), Y.tolist(), forget.tolist()):
        f.update(psi, y, fg)
    later = np.concatenate((np.cumsum(forget[::-1])[::-1][1:], [0]))  # forgetting updates after k
    w = lam**later
    M = (Psi * w[:, None]).T @ Psi
    th_ref = np.linalg.solve(M, (Psi * w[:, None]).T @ Y)
    assert np.max(np.abs(np.array(f.theta) - th_ref)) <= 1e-9 * np.max(np.abs(th_ref))
    assert np.max(np.abs(np.array(f.information()) - M)) <= 1e-9 * np.max(np.abs(M))


def test_prior_equals_regularised_forgetting_and_batch():
    """theta with a prior (R_0, c_0) = the recursion P^-1 <- lambda P^-1 + psi psi^T + (1 - lambda) P_0
    started at P_0 (pairs without forgetting: + psi psi^T only), and = the batch solution of the
    forgotten data plus the prior rows."""
    rng = np.random.default_rng(7)
    n, lam, N = 6, 0.995, 1500
    theta0 = rng.normal(size=n)
    # data that excite three directions well and three hardly (wind-up): columns 3..5 are
    # nearly combinations of 0..2 (full rank, so the DSFI is ready, but ill-conditioned)
    base = rng.normal(size=(N, 3))
    Psi = np.hstack([base, base @ rng.normal(size=(3, 3)) + 1e-4 * rng.normal(size=(N, 3))])
    Y = Psi @ rng.normal(size=n) + 0.01 * rng.normal(size=N)
    forget = rng.uniform(size=N) > 0.2
    R0 = np.triu(rng.normal(size=(n, n))) + 3.0 * np.eye(n)
    P0 = R0.T @ R0
    c0 = R0 @ theta0
    f = DSFI(n, lam)
    f.set_prior(R0.tolist(), c0.tolist())
    I, v = P0.copy(), P0 @ theta0
    w = np.ones(N)
    for k, (psi, y, fg) in enumerate(zip(Psi, Y, forget)):
        f.update(psi.tolist(), float(y), forget=bool(fg))
        if fg:
            I = lam * I + np.outer(psi, psi) + (1 - lam) * P0
            v = lam * v + psi * y + (1 - lam) * P0 @ theta0
            w[:k] *= lam
        else:
            I = I + np.outer(psi, psi)
            v = v + psi * y
    th = np.array(f.theta)
    th_rec = np.linalg.solve(I, v)
    th_batch = np.linalg.solve((Psi * w[:, None]).T @ Psi + P0, (Psi * w[:, None]).T @ Y + P0 @ theta0)
    assert np.max(np.abs(th - th_rec)) <= 1e-8 * np.max(np.abs(th_rec))
    assert np.max(np.abs(th - th_batch)) <= 1e-8 * np.max(np.abs(th_batch))
    # the running S, b are the data's alone: without the prior the same DSFI gives the data-only LS,
    # which winds up (noise amplified 1e4 in the weak directions); with it the prior holds there
    f.set_prior(None, None)
    th_data = np.linalg.solve((Psi * w[:, None]).T @ Psi, (Psi * w[:, None]).T @ Y)
    assert np.max(np.abs(np.array(f.theta) - th_data)) <= 1e-6 * np.max(np.abs(th_data))
    assert np.linalg.norm(th - theta0) < 0.1 * np.linalg.norm(th_data - theta0)
