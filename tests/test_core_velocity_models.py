"""The models after the switch: hat basis, ridge least squares, healthy sets, substitution, correction."""

import random

import pytest

from faultmanager.velocity_models import (
    ALL,
    N_LEARNED,
    HatBasis,
    RidgeLS,
    VelocityCorrection,
    fuse,
    healthy,
    leak_substitution,
    solve_spd,
)


def test_hat_weights_partition_unity_and_interpolate():
    b = HatBasis([-1.0, 0.0, 0.5, 2.0])
    for x in (-3.0, -1.0, -0.2, 0.0, 0.3, 0.5, 1.9, 5.0):
        j, a, c = b.weights(x)
        assert a + c == pytest.approx(1.0)
        assert 0.0 <= a <= 1.0 and 0.0 <= c <= 1.0
    for j, x in enumerate(b.knots[1:-1], start=1):  # on an inner knot: its own hat alone
        assert b.weights(x) == (j, 1.0, 0.0)
    coef = [1.0, 3.0, -1.0, 2.0]
    assert b.value(coef, 0.25) == pytest.approx(1.0)  # halfway between 3 and -1
    assert b.value(coef, -5.0) == 1.0 and b.value(coef, 9.0) == 2.0  # clamped at the outer knots
    with pytest.raises(ValueError):
        HatBasis([0.0, 0.0, 1.0])


def test_hat_information_weighs_the_diagonal_of_P():
    b = HatBasis([-1.0, 0.0, 0.5, 2.0])
    P = [[float(10 * i + j) for j in range(6)] for i in range(6)]  # diagonal 0, 11, 22, 33, 44, 55
    assert b.information(P, 0.25) == pytest.approx(0.5 * 11.0 + 0.5 * 22.0)  # knots 1, 2
    assert b.information(P, 0.25, offset=2) == pytest.approx(0.5 * 33.0 + 0.5 * 44.0)
    assert b.information(P, 0.0) == 11.0 and b.information(P, 9.0, offset=2) == 55.0


def test_solve_spd():
    A = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]]
    x = [1.0, -2.0, 0.5]
    b = [sum(A[i][j] * x[j] for j in range(3)) for i in range(3)]
    assert solve_spd(A, b) == pytest.approx(x)
    with pytest.raises(ValueError):
        solve_spd([[1.0, 2.0], [2.0, 1.0]], [1.0, 1.0])


def test_ridge_recovers_excited_and_keeps_prior_where_unexcited():
    rng = random.Random(1)
    ls = RidgeLS(3, 2, rho=1e-6, rho_abs=1e-6)
    w_true = ([1.0, -2.0, 0.0], [0.5, 0.5, 0.0])
    for _ in range(200):
        psi = [rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0]  # the third direction never excited
        ls.update(psi, [sum(p * w for p, w in zip(psi, wt)) for wt in w_true])
    w = ls.solve(prior=[0.0, 0.0, 7.0])
    assert w[0][:2] == pytest.approx(w_true[0][:2], rel=1e-4)
    assert w[1][:2] == pytest.approx(w_true[1][:2], rel=1e-4)
    assert w[0][2] == pytest.approx(7.0) and w[1][2] == pytest.approx(7.0)  # the prior holds there
    assert RidgeLS(2, 1).solve(prior=[3.0, 4.0]) == [[3.0, 4.0]]  # no data: the prior


def test_ridge_absolute_part_per_group():
    """The absolute part of the ridge is relative to the largest information of the column's own
    group: a column of another physical scale is not flattened by it."""

    def fit(groups):
        ls = RidgeLS(2, 1, rho=0.0, rho_abs=0.1, groups=groups)
        for _ in range(100):
            ls.update([1e6, 0.0], [2e6])
            ls.update([0.0, 1e-3], [3e-3])
        return ls.solve()[0]

    w = fit(((0, 1), (1, 2)))
    assert w == pytest.approx([2.0 / 1.1, 3.0 / 1.1])
    assert fit(None)[1] < 1e-6  # one group: the small column's penalty is the large one's


@pytest.mark.parametrize(
    "sensor, ext_out, ret_out",
    [("p_S", {1}, {3}), ("p_P", {0}, {2}), ("p_A", {0, 1}, {0, 1, 4}), ("p_B", {2, 3, 4}, {2, 3})],
)
def test_healthy_models_leave_out_the_faulty_sensor(sensor, ext_out, ret_out):
    assert healthy(sensor, 0) == ALL - ext_out
    assert healthy(sensor, 1) == ALL - ret_out
    assert healthy(sensor, -1) == ALL  # at null no valve term reads a sensor
    assert healthy(None, 0) == ALL


def test_healthy_models_of_a_faulty_spool_sensor():
    assert healthy("y_V", 0) == frozenset() and healthy("y_V", -1) == frozenset()
    assert healthy("y_V", 1, substitute_y_V=True) == ALL  # the valve command's spool model
    assert healthy("T_P", 0) == ALL


def test_leak_substitution_is_the_leakage_column():
    theta = [[0.0] * 14 for _ in range(5)]
    for i in range(5):
        theta[i][4] = 1e-9 * (i + 1)  # extending branch
        theta[i][11] = -2e-9 * (i + 1)  # retracting branch
    out = [0.0] * 5
    leak_substitution(theta, 1e-4, 1e-3, 3e5, -1e5, out)
    assert out == pytest.approx([1e-9 * (i + 1) * 1e-3 * 4e5 for i in range(5)])
    leak_substitution(theta, -1e-4, 1e-3, 0.0, 2e5, out)
    assert out == pytest.approx([-2e-9 * (i + 1) * 1e-3 * (-2e5) for i in range(5)])


def test_fuse():
    assert fuse([1.0, 2.0, 3.0, 4.0, 5.0], ALL) == 3.0
    assert fuse([1.0, 2.0, 3.0, 4.0, 5.0], {0, 4}) == 3.0
    assert fuse([1.0, 2.0, 3.0, 4.0, 5.0], frozenset()) == 0.0


def test_correction_learns_an_additive_error_and_drops_the_window_of_the_fault():
    """The models lag the measured position by c(y_V) = 2 mm/s + 5 (y_V / y_V_max) mm/s outside the
    overlap: the fitted correction reproduces it; the window of the detection never enters."""
    T0, ym, x0 = 1e-3, 1e-3, 2e-5
    corr = VelocityCorrection(T0, ym, W_c=50, memory=1e9, x0=x0)

    def c(yv):
        return 0.0 if abs(yv) <= x0 else 2e-3 + 5e-3 * yv / ym

    rng = random.Random(3)
    y = 0.1
    for _k in range(60000):
        yv = ym * (0.9 * (2 * rng.random() - 1))
        d = [rng.uniform(-1e-4, 1e-4)] * 5
        y += d[0] + T0 * c(yv)
        corr.learn(y, yv, d, False)
    corr.learn(y + 0.5, 3e-4, [0.0] * 5, True)  # the fault: frozen, its window dropped
    assert corr.frozen
    out = [0.0] * 5
    for yv in (-4e-4, -2e-4, 2e-4, 4e-4):
        corr.correct(yv, [0.0] * 5, out)
        assert out[2] / T0 == pytest.approx(c(yv), abs=3e-4)
    corr.correct(1e-5, [1e-6] * 5, out)  # inside the overlap: no correction
    assert out == [1e-6] * 5


def test_learned_only_where_the_spool_has_been():
    """A correction fed only extending samples at 40-80 um has no data at y_V < 0 nor at 0.5 mm."""
    T0, ym, x0 = 1e-3, 1e-3, 2e-5
    corr = VelocityCorrection(T0, ym, W_c=50, memory=1e9, x0=x0)
    assert not corr.learned(6e-5)  # nothing yet
    rng = random.Random(5)
    y = 0.1
    for _k in range(N_LEARNED * 50 * 4):
        yv = rng.uniform(4e-5, 8e-5)
        y += 1e-5
        corr.learn(y, yv, [1e-5] * 5, False)
    assert corr.learned(6e-5)
    assert not corr.learned(-6e-5) and not corr.learned(5e-4)
    assert corr.learned(1e-5) and corr.learned(-1e-5)  # inside the overlap: no correction to learn
