"""The models at rest: viscosity, compressibility increments, the closed-valve fit and its prior."""

import random

import pytest

from faultmanager.parity import N_THETA
from faultmanager.rest import K_PRIOR, KNOTS, RestModel, chambers_of, rest_increments, viscosity


def test_viscosity_is_the_oils():
    assert viscosity(313.15) == pytest.approx(41.0, rel=0.05)  # DOMAIN.md: 41 cSt at 40 degC
    assert viscosity(293.15) == pytest.approx(116.0, rel=0.08)
    assert viscosity(333.15) == pytest.approx(19.0, rel=0.08)


def test_rest_increments_read_each_models_chamber():
    theta = [[0.0] * N_THETA for _ in range(5)]
    for i in range(5):
        theta[i][5] = theta[i][12] = 1.0  # kappa columns, both branches
    out = [0.0] * 5
    rest_increments(theta, 1e-6, 2.0, 3.0, 0.5, 0.25, 0.0, 0.0, out)
    assert chambers_of(1e-6) == ("A", "A", "B", "B", "B")
    assert out == [-1.0, -1.0, 0.75, 0.75, 0.75]
    rest_increments(theta, -1e-6, 2.0, 3.0, 0.5, 0.25, 0.0, 0.0, out)
    assert out == [-1.0, -1.0, 0.75, 0.75, -1.0]


def test_rest_model_fits_leakage_and_keeps_its_slope_where_the_spool_never_was():
    """Synthetic rest data: the piston creeps as chamber A's null leakage says (G_V = 2.7e-13) while
    the spool stays between -15 and -5 um; the fit recovers the creep there, and at +20 um, never
    visited, the model keeps the restoring slope of its prior."""
    x0, AA, AB, T0 = 25e-6, 1.96e-3, 1.16e-3, 1e-3
    rm = RestModel(x0, AA, AB, T0, W=20, memory=1e9)
    rng = random.Random(2)
    y = 0.1
    for _k in range(40000):
        yv = rng.uniform(-15e-6, -5e-6)
        p_A, p_B = 30e5 + 5e5 * rng.random(), 50e5
        v = 2.7e-13 * (80e5 - 2 * p_A) / AA  # chamber A's balance, no compressibility
        y += T0 * v
        rm.learn(y, True, yv, 80e5, p_A, p_B, 313.15, 0.0, 0.0, False)
    rm.freeze()
    vA, _ = rm.velocities(-10e-6, 80e5, 32e5, 50e5, 313.15)
    assert vA == pytest.approx(2.7e-13 * (80e5 - 64e5) / AA, rel=0.1)
    vA20, _ = rm.velocities(20e-6, 80e5, 32e5, 50e5, 313.15)
    assert vA20 > 0.5 * K_PRIOR * 20e-6
    assert len(rm.prior()) == 2 + len(KNOTS)


def test_rest_model_is_learned_only_where_its_windows_were():
    """learned(y_V): a spool position counts once the hat-weighted windows there are worth
    N_REST_LEARNED windows at one knot; a window is counted only after the next has passed without
    a detection, and a knot never visited stays unlearned however many windows the others got."""
    x0, W = 25e-6, 5
    rm = RestModel(x0, 1.96e-3, 1.16e-3, 1e-3, W=W, memory=1e9)
    at = -0.4 * x0  # a knot
    assert not rm.learned(at)
    for _k in range(2 * W):  # the first window, still pending (its first sample starts it)
        rm.learn(0.1, True, at, 80e5, 30e5, 50e5)
    assert rm.ls[0].count == 0 and not rm.learned(at)
    for _k in range(2 * W):
        rm.learn(0.1, True, at, 80e5, 30e5, 50e5)
    assert rm.ls[0].count == 2
    assert rm.learned(at) and rm.learned(at + 0.02 * x0)  # 2 windows there, weighted 0.8
    assert not rm.learned(at + 0.1 * x0) and not rm.learned(0.8 * x0)  # the next knot: none
    assert not RestModel(0.0, 1.96e-3, 1.16e-3, 1e-3).learned(0.0)  # no overlap: no models of rest


def test_rest_model_windows_restart_outside_rest():
    rm = RestModel(25e-6, 1.96e-3, 1.16e-3, 1e-3, W=5)
    for _k in range(4):
        rm.learn(0.1, True, 0.0, 80e5, 30e5, 50e5)
    rm.learn(0.1, False)
    assert rm.k == 0 and rm.y_start is None


@pytest.mark.parametrize("faulty, idx, other", [("p_A", 2, "B"), ("p_B", 3, "A")])
def test_at_rest_a_faulty_chamber_pressure_does_not_reach_the_other_chambers_models(faulty, idx, other):
    """After a second fault on p_A (p_B) the closed-valve models of chamber B (A) read the force
    balance's value for it in their internal-leakage term, as the parity models' leakage column
    does outside the band: an offset of the faulty sensor must not move them."""
    from faultmanager import Manager, Params
    from faultmanager.after_switch import N_REST

    m = Manager(Params(u_available=True))
    row = [80e5, 80e5, 30e5, 45e5, 313.15, 0.0, 0.1]  # p_S p_P p_A p_B T_P y_V y: at rest, spool at null
    for _ in range(N_REST + 5):
        m.step(*row, 0.0)
    a, bank = m.after, m.parity
    assert a.band_run >= N_REST
    a.faulty = faulty
    a.force.ready, a.force._theta, a.force._solved = True, [200.0, 0.0, 0.0, 0.0], True
    a.rest.frozen = True
    a.rest.theta = tuple([1e-12, 3e-12] + [0.0] * len(KNOTS) for _ in range(2))  # G_V, G_AB of each chamber
    base = list(bank.prev)

    def increments(offset):
        prev = list(base)
        prev[idx - 2] += offset
        bank.prev = a._prev = tuple(prev)
        values = list(m.plausibility.last)
        values[idx] += offset
        return list(a._increments(bank, values, 0.0, 0.1, True))

    lo, hi = increments(0.0), increments(5e5)
    models = [i for i, c in enumerate(chambers_of(0.0)) if c == other]
    assert [lo[i] for i in models] == pytest.approx([hi[i] for i in models], rel=0, abs=1e-15)
    a.faulty = None  # the same offset read as healthy moves them: the test can tell
    assert [increments(5e5)[i] for i in models] != pytest.approx([lo[i] for i in models], rel=0, abs=1e-12)
