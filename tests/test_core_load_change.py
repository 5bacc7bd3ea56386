"""A chamber-pressure offset or a load change: sensitivities against the orifice law, the verdicts,
the force balance's relearning, and the second level's use of them."""

import math

import pytest

from faultmanager.classes import CODE
from faultmanager.force import V_0, ForceBalance
from faultmanager.load_change import (
    CONFIRMED,
    CONTRADICTED,
    DP_MIN,
    TRAVEL_TOL,
    UNDECIDED,
    OffsetTest,
    sensitivities,
    verdict,
)
from faultmanager.second_level import PHYSICS_TABLE, UNKNOWN, SecondLevel, confirmed
from faultmanager.velocity_models import RidgeLS

P_SUP, P_T = 100e5, 0.0


def _edge(dp):
    """An increment by the turbulent orifice law (any constant: the sensitivity is relative)."""
    return 2e-5 * math.sqrt(dp / 50e5)


def test_sensitivities_are_the_orifice_law_derivative():
    p_A, p_B, delta = 50e5, 20e5, 1e3
    # extending: chamber A fed through P (models 0, 1), chamber B to tank (2, 3, 4)
    dc = [_edge(P_SUP - p_A)] * 2 + [_edge(p_B - P_T)] * 3
    g_A, g_B = sensitivities(dc, 0, P_SUP, p_A, p_B, P_T)
    assert g_A * delta == pytest.approx(_edge(P_SUP - p_A - delta) - _edge(P_SUP - p_A), rel=1e-3)
    assert g_B * delta == pytest.approx(_edge(p_B + delta - P_T) - _edge(p_B - P_T), rel=1e-3)
    assert g_A < 0.0 < g_B  # a p_A read too high slows the fed chamber; a p_B too high speeds the drain
    # retracting: the signed increments are negative, chamber A drains (0, 1, 4), B is fed (2, 3)
    dA, dB = -_edge(p_A - P_T), -_edge(P_SUP - p_B)
    dc = [dA, dA, dB, dB, dA]
    g_A, g_B = sensitivities(dc, 1, P_SUP, p_A, p_B, P_T)
    assert g_A * delta == pytest.approx(-_edge(p_A + delta - P_T) + _edge(p_A - P_T), rel=1e-3)
    assert g_B * delta == pytest.approx(-_edge(P_SUP - p_B - delta) + _edge(P_SUP - p_B), rel=1e-3)
    assert sensitivities(dc, -1, P_SUP, p_A, p_B, P_T) == (0.0, 0.0)


def test_a_vanishing_pressure_drop_reads_as_dp_min():
    dc = [1e-5] * 5
    g_A, g_B = sensitivities(dc, 0, P_SUP, P_SUP, 0.0, P_T)  # no drop at all at either edge
    assert g_A == pytest.approx(-1e-5 / (2 * DP_MIN)) and g_B == pytest.approx(1e-5 / (2 * DP_MIN))


def test_verdicts():
    base = 2e-4
    assert verdict(0.0, 2e-3, base) == CONTRADICTED  # a load change: the offset's effect is missing
    assert verdict(1.9e-3, 2e-3, base) == CONFIRMED  # seen what the offset predicts
    assert verdict(-1.9e-3, 2e-3, base) == CONTRADICTED  # the other sign
    assert verdict(5e-5, 1e-4, base) == UNDECIDED  # too little travel to tell
    # seen near zero and a prediction at the tolerance's edge: not a confirmation (the force
    # balance's low-speed error latched p_A on a healthy axis so, end_stop_departures at 55 degC)
    assert verdict(-5e-5, -2.8e-4, base) == UNDECIDED
    # what was seen lies nearer zero than the prediction: not confirmed, even within the tolerance
    assert verdict(2.5e-4, 6e-4, base) == UNDECIDED


def test_offset_test_sums_and_tolerance_with_travel():
    t = OffsetTest(c0=1e-4)
    for _ in range(100):
        t.add(-1e-5, -1e-5, 4e-5, 1e-4)  # r_AB seen as the p_A hypothesis predicts
    assert t.seen == pytest.approx(-1e-3) and t.travel == pytest.approx(1e-2)
    assert t.verdicts() == (CONFIRMED, CONTRADICTED)
    t.reset()
    assert (t.seen, t.pred_A, t.pred_B, t.travel) == (0.0, 0.0, 0.0, 0.0)
    # the models' own disagreement grows with the travel: a small miss over a long way is none
    for _ in range(1000):
        t.add(0.0, -1e-7, 1e-7, 1e-3)
    assert t.travel * TRAVEL_TOL > abs(t.pred_A) and t.verdicts() == (UNDECIDED, UNDECIDED)


def test_ridge_shift_moves_the_solution_by_delta():
    ls = RidgeLS(3, 1, lambda_=0.999)
    for k in range(200):
        psi = [1.0, math.sin(0.1 * k), math.cos(0.37 * k)]
        ls.update(psi, [5.0 + 2.0 * psi[1] - psi[2]])
    before = ls.solve()[0]
    ls.shift(0, 300.0)
    after = ls.solve()[0]
    assert after[0] - before[0] == pytest.approx(300.0, rel=1e-3)
    assert after[1:] == pytest.approx(before[1:], abs=0.3)


AA, AB, T0 = 1.96e-3, 1.16e-3, 1e-3


def _run(fb, n, load=0.0, learn=True, k0=0):
    r = 0.0
    for k in range(k0, k0 + n):
        v = 0.1 * math.sin(2 * math.pi * 0.5 * k * T0)
        a = 0.1 * 2 * math.pi * 0.5 * math.cos(2 * math.pi * 0.5 * k * T0)
        F = 50.0 * a + 100.0 * math.tanh(v / V_0) + 900.0 * v + 20.0 + load
        p_B = 30e5
        r = fb.step((F + p_B * AB) / AA, p_B, v * T0, False, learn and not fb.frozen)
    return r


def test_relearn_takes_a_load_step_into_the_balance_and_learns_on():
    fb = ForceBalance(AA, AB, T0)
    _run(fb, 8000)
    fb.freeze()
    assert _run(fb, 200, load=3000.0, k0=8000) == pytest.approx(3000.0, rel=0.05)  # a load step
    plain = ForceBalance(AA, AB, T0)  # the same, only unfrozen: its 30-s memory forgets the old load
    _run(plain, 8000)
    plain.freeze()
    _run(plain, 200, load=3000.0, k0=8000)
    plain.frozen = False
    fb.relearn()
    assert not fb.frozen
    assert abs(_run(fb, 200, load=3000.0, k0=8200)) < 1.0  # the step taken over at once
    # and learned on: what is left is the ridge's own pull on a load of 3 kN (< 1 %)
    assert abs(_run(fb, 10000, load=3000.0, k0=8400)) < 30.0
    assert abs(_run(plain, 10200, load=3000.0, k0=8200)) > 1000.0


THR = {"r_PS": (1e-4, 0.0), "r_AB": (1e-4, 0.0), "r_F": (100.0, 0.0)}


def _second(dc, hyp, n=80):
    """From sample 30 on the p_A pattern's force (r_F = 300 N), increments ``dc`` and hypotheses ``hyp``."""
    sl = SecondLevel(THR, PHYSICS_TABLE, W=10, dwell=5)
    values = [float(i) for i in range(7)]
    codes, changes = [], 0
    for k in range(n):
        values = [v + 1.0 for v in values]
        bad = k >= 30
        inc, f, h = (dc, 300.0, hyp) if bad else ([1e-5] * 5, 0.0, (0.0, 0.0))
        codes.append(sl.step(inc, 1e-5, 1e-4, f, 0.1, True, [False] * 7, values, 0, True, h))
        changes += sl.load_change
    return sl, codes, changes


def test_a_p_A_offset_the_flow_balances_confirm_is_diagnosed():
    dc = [1e-5 - 3e-5] * 2 + [1e-5] * 3  # chamber A's models slower: r_AB -3e-5 per sample
    sl, codes, changes = _second(dc, (-3e-5, 3e-5))
    assert codes[-1] == CODE["p_A_offset_pos"] and sl.latched and changes == 0


def test_a_force_change_the_flow_balances_contradict_is_withdrawn_as_a_load_change():
    dc = [1e-5] * 5  # the models agree: nothing in r_AB
    sl, codes, changes = _second(dc, (-3e-5, 3e-5))
    assert changes >= 1 and not sl.latched
    assert CODE["p_A_offset_pos"] not in codes and UNKNOWN in codes


def test_unconfirmed_it_stays_unknown():
    dc = [1e-5 - 3e-5] * 2 + [1e-5] * 3  # the pattern of p_A, but no flow to test it with
    sl, codes, changes = _second(dc, (0.0, 0.0))
    assert codes[-1] == UNKNOWN and not sl.latched and changes == 0
    # without the test (hyp None) the table's pattern alone is diagnosed, as before it
    sl, codes, changes = _second(dc, None)
    assert codes[-1] == CODE["p_A_offset_pos"]


def test_confirmed_gates_only_chamber_classes():
    assert confirmed(CODE["p_S_offset_pos"], (CONTRADICTED, CONTRADICTED))
    assert not confirmed(CODE["p_A_offset_neg"], (UNDECIDED, CONFIRMED))
    assert confirmed(CODE["p_B_offset_neg"], (UNDECIDED, CONFIRMED))


def test_no_comparison_where_the_correction_has_no_data():
    """``compare`` false: the models' differences raise nothing and the offset test skips the sample."""
    sl = SecondLevel(THR, PHYSICS_TABLE, W=10, dwell=5)
    values = [float(i) for i in range(7)]
    dc = [1e-5 - 3e-5] * 2 + [1e-5] * 3  # r_AB -3e-5 per sample: z = -3 over the window
    for _ in range(40):
        values = [v + 1.0 for v in values]
        code = sl.step(dc, 1e-5, 1e-4, 0.0, 0.1, True, [False] * 7, values, 0, False, (0.0, 0.0), False)
    assert code == 0 and not sl.detected and sl.z[1] == 0.0
    # the samples without data stay out of the window: it fills only from the first with data on
    values = [v + 1.0 for v in values]
    sl.step(dc, 1e-5, 1e-4, 0.0, 0.1, True, [False] * 7, values, 0, True, (0.0, 0.0), True)
    assert not sl.detected and sl.z[1] == pytest.approx(-0.3)  # one sample of -3e-5 against 1e-4
    for _ in range(9):
        values = [v + 1.0 for v in values]
        sl.step(dc, 1e-5, 1e-4, 0.0, 0.1, True, [False] * 7, values, 0, True, (0.0, 0.0), True)
    assert sl.detected and sl.z[1] < -1.0  # a full window where the correction has data


def test_offset_estimate_is_the_ratio_of_the_sums_and_waits_for_its_travel():
    """delta_hat = sum q_AB / sum g_A (p_A), -sum q_AB / sum g_B (p_B): closed form."""
    from faultmanager.load_change import TRAVEL_OFFSET, OffsetEstimate

    g = [-(1.0 + 0.5 * math.sin(0.1 * k)) * 1e-9 for k in range(300)]  # g_A < 0 both ways
    noise = [2e-7 * math.sin(1.3 * k) for k in range(300)]
    delta = 4.8e5
    oa, ob = OffsetEstimate("p_A"), OffsetEstimate("p_B")
    step = TRAVEL_OFFSET / 199.5
    for k in range(300):
        assert oa.ready == (k >= 200)  # the travel of the samples so far
        oa.update(g[k] * delta + noise[k], g[k], step)
        ob.update(g[k] * delta + noise[k], g[k], step)
    assert oa.delta == pytest.approx((sum(g) * delta + sum(noise)) / sum(g), rel=1e-12)
    assert oa.delta == pytest.approx(delta, rel=0.01)
    assert ob.delta == pytest.approx(-oa.delta, rel=1e-12)
    assert oa.value(60e5) == 60e5 - oa.delta
    assert OffsetEstimate("p_A").delta == 0.0
    with pytest.raises(ValueError):
        OffsetEstimate("p_S")


def test_the_faulty_chamber_reads_the_corrected_sensor_only_when_valid_and_ready():
    from faultmanager.after_switch import AfterSwitch
    from faultmanager.load_change import TRAVEL_OFFSET, OffsetEstimate
    from faultmanager.params import Params

    a = AfterSwitch(Params())
    balance = a.force.p_A_substitute(30e5)  # (an unfitted balance: p_B A_B / A_A)
    a._invalid = [False] * 7
    assert a._chamber("p_A", 55e5, 30e5) == balance  # no offset diagnosed
    a.offset = OffsetEstimate("p_A")
    a.offset.update(-4.8e5 * 1e-9, -1e-9, 0.5 * TRAVEL_OFFSET)
    assert a._chamber("p_A", 55e5, 30e5) == balance  # not yet its travel
    a.offset.update(-4.8e5 * 1e-9, -1e-9, 0.5 * TRAVEL_OFFSET)
    assert a._chamber("p_A", 55e5, 30e5) == pytest.approx(55e5 - 4.8e5)
    a._invalid = [False, False, True, False, False, False, False]  # p_A implausible
    assert a._chamber("p_A", 55e5, 30e5) == balance
