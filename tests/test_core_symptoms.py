"""The pieces of the diagnosis below the decision: symptoms (fuzzification, fusion, step and equality
tests), the direction memory, the rule degrees."""

import math
import pickle

import numpy as np
import pytest

from faultmanager.fuzzy import Diagnoser, physics_table
from faultmanager.memory import DirectionMemory
from faultmanager.rules import (
    DEC,
    INC,
    NORM,
    NOT_DEC,
    NOT_INC,
    compile_pattern,
    fit,
    memory_degree,
    relaxed,
    rule_degree,
    strong,
)
from faultmanager.symptoms import (
    PULSE_HALF_WIDTH,
    ReadingPulse,
    adaptive_thresholds,
    all_stepped,
    chambers_vouch,
    direction_of,
    equality_degree,
    fuzzify,
    memberships5,
    pulse_of_y,
    spool_run,
)

THR = [1e-4] * 5


def test_adaptive_thresholds_are_floor_plus_slope_times_travel():
    out = [0.0] * 5
    assert adaptive_thresholds(out, [1, 2, 3, 4, 5], [0.5] * 5, 2.0) == [2, 3, 4, 5, 6] and out == [2, 3, 4, 5, 6]


@pytest.mark.parametrize(
    "r, stepped",
    [
        ([3e-4] * 5, True),  # a step of y: all five, one sign
        ([3e-4, 3e-4, 3e-4, 3e-4, -3e-4], False),  # one against the others
        ([3e-4, 3e-4, 3e-4, 3e-4, 0.5e-4], False),  # one below its threshold
        ([-3e-4] * 5, True),
        ([float("nan")] * 5, False),
        ([3e-4, 3.5e-4, 2.5e-4, 3.9e-4, 2.1e-4], True),  # the same step within each threshold
        ([65e-4, 65e-4, 3e-4, 3e-4, 2.4e-4], False),  # together, one sign, unrelated sizes: no step of y
    ],
)
def test_all_stepped(r, stepped):
    assert all_stepped(r, [0.0] * 5, THR) == stepped


def test_no_step_test_while_a_chamber_was_below_the_fit_over_the_window():
    """Chamber A cavitating: r_1, r_2 step by unrelated amounts, no step of y; the step test runs only
    once both chambers were physical for more than the window (W samples)."""
    r = [278e-4, 277e-4, 200.2e-4, 200.2e-4, 200.2e-4]
    assert not all_stepped(r, [0.0] * 5, THR)
    assert all_stepped([200.2e-4] * 5, [0.0] * 5, THR)
    assert not chambers_vouch(0, 50) and not chambers_vouch(50, 50)
    assert chambers_vouch(51, 50)


B = 1.2e-3  # [m] the pulse bound (2 x the fastest commissioned travel per sample)
V = 0.5e-3  # [m] travel per sample at 0.5 m/s


@pytest.mark.parametrize(
    "dy, expected",
    [
        ([V] * 4 + [V + 3e-3] + [V] * 4, 1),  # a +3 mm offset at 0.5 m/s: the pulse is the offset
        ([V] * 4 + [V - 3e-3] + [V] * 4, -1),
        ([-V] * 4 + [-V + 1.3e-3] + [-V] * 4, 1),  # 1.3 mm: just beyond the bound
        ([-V] * 4 + [-V + 1.1e-3] + [-V] * 4, 0),  # 1.1 mm: within it
        ([0.1e-3 * i + (3e-3 if i == 4 else 0.0) for i in range(9)], 1),  # accelerating at 100 m/s^2
        ([-1.1e-3] * 4 + [-0.1e-3] + [0.9e-3] * 4, 0),  # -1.1 -> +0.9 m/s in two samples (cavitating)
        ([-1.1e-3] * 4 + [1.3e-3] + [0.9e-3] * 4, 0),  # reversed within one sample (a bounce)
        ([0.0] * 4 + [2.5e-3] * 5, 0),  # from rest to 2.5 m/s in one sample: one way
        ([0.3e-3] * 4 + [0.0] * 5, 0),  # the reading stuck in motion
        ([0.0, 0.8e-3, 0.0, -0.8e-3, 1.5e-3, -0.8e-3, 0.0, 0.8e-3, 0.0], 0),  # a pulse within ringing at f_s / 4
        ([0.8e-3 * (-1) ** i + (1.5e-3 if i == 4 else 0.0) for i in range(9)], 0),  # ... at f_s / 2
        ([V + 1e-3] + [V] * 3 + [V + 3e-3] + [V] * 4, 0),  # rough at the window's first increment only
        ([V] * 4 + [V + 3e-3] + [V] * 3 + [V + 1e-3], 0),  # ... at its last only
        ([0.0] * 9, 0),
        ([0.0] * 4 + [float("nan")] + [0.0] * 4, 0),
    ],
)
def test_pulse_of_y_is_an_isolated_out_and_back_of_the_velocity_beyond_the_bound(dy, expected):
    """Increments of the reading [m per sample]: only an out-and-back beyond the bound within two
    samples in a smooth neighbourhood, which an offset of y gives and no motion of the piston, is a
    step (closed form: e = dy[4] - (dy[3] + dy[5]) / 2, every velocity change beside it < |e| / 4)."""
    assert pulse_of_y(dy, B) == expected


def test_pulse_of_y_on_a_ringing_oil_column_is_no_step():
    """Sampled oscillations of the velocity are no step however large their pulses get: one at every
    period of 2-40 samples and phase, and sums of up to three damped ones with a ramp (random draws;
    PULSE_HALF_WIDTH says why 4 increments on each side)."""
    m = PULSE_HALF_WIDTH
    k = np.arange(2 * m + 1)
    for n in np.arange(2.0, 40.0, 0.05):
        for phase in np.arange(0.0, 2 * math.pi, math.pi / 18):
            assert pulse_of_y(list(0.8e-3 * np.cos(2 * math.pi * k / n + phase)), 0.1e-3) == 0
    rng = np.random.default_rng(7)
    for _ in range(20000):
        dy = rng.uniform(-1, 1) * k / len(k)
        for _ in range(rng.integers(1, 4)):
            n, phase, amp, decay = (
                rng.uniform(2, 40),
                rng.uniform(0, 2 * math.pi),
                rng.uniform(0, 1),
                rng.uniform(0, 0.5),
            )
            dy = dy + amp * np.exp(-decay * k) * np.cos(2 * math.pi * k / n + phase)
        assert pulse_of_y(list(1e-3 * dy), 0.1e-3) == 0


def test_four_increments_on_each_side_where_three_let_a_ringing_pass():
    """A sum of three damped oscillations on a ramp (periods 2.5, 21 and 4.5 samples; a random draw):
    its seven central increments pass as a step of -1.1 mm with three on each side, the nine with
    four do not (PULSE_HALF_WIDTH)."""
    dy = [1e-3 * v for v in (0.0159, 0.7313, 0.6743, 0.8493, -0.667, 0.3557, 0.1569, -0.0211, 0.3084)]
    assert pulse_of_y(dy[1:8], 0.1e-3) == -1
    assert len(dy) == 2 * PULSE_HALF_WIDTH + 1 and pulse_of_y(dy, 0.1e-3) == 0


def test_the_reading_pulse_judges_the_sample_four_back_where_the_residuals_could_not():
    stroke, zone = 0.3, 2e-3

    def run(readings, step_ok):
        pt = ReadingPulse(B, stroke, zone)
        return [pt.update(y, ok) for y, ok in zip(readings, step_ok)]

    ys = [0.1 + k * V for k in range(14)]
    stepped = [y + (3e-3 if k >= 5 else 0.0) for k, y in enumerate(ys)]
    # the step at sample 5 is judged at sample 9, only if sample 5's step test could not run
    assert run(stepped, [False] * 14) == [0] * 9 + [1] + [0] * 4
    assert run(stepped, [True] * 14) == [0] * 14
    assert run(stepped, [False] * 5 + [True] + [False] * 8) == [0] * 14
    assert run(stepped, [True] * 5 + [False] + [True] * 8) == [0] * 9 + [1] + [0] * 4
    assert run(ys, [False] * 14) == [0] * 14  # no step, no pulse
    # five readings before the jump are needed: a step in the fifth sample is not judged
    early = [y + (3e-3 if k >= 4 else 0.0) for k, y in enumerate(ys)]
    assert run(early, [False] * 14) == [0] * 14
    # within the end zone a stop's contact could ring at the sampling rate: no judgement
    near_end = [stroke - 1.5e-3 - k * 1e-5 - (3e-3 if k >= 5 else 0.0) for k in range(14)]
    assert run(near_end, [False] * 14) == [0] * 14


def test_spool_run_counts_each_direction_and_stops_near_null():
    run = 0
    for _ in range(3):
        run = spool_run(run, 1e-4, 2e-5)
    assert run == 3
    assert spool_run(run, -1e-4, 2e-5) == -1
    assert spool_run(run, 1e-5, 2e-5) == 0
    assert [direction_of(r, 3) for r in (3, 2, -3, -2, 0)] == [0, -1, 1, -1, -1]


def test_fuzzify_takes_the_stronger_window_only_within_one_direction():
    z, zm, sym = [0.0] * 5, [0.0] * 5, [0] * 5
    mus = [[0.0] * 5 for _ in range(5)]
    r = [0.5e-4, 2e-4, 0.0, 0.0, -2e-4]
    zL = [3.0, 1.0, 0.0, 0.0, 0.0]
    any_sym, ff, fused = fuzzify(r, THR, zL, False, 0.15, z, zm, mus, sym)
    assert not fused and z == zm == [0.5, 2.0, 0.0, 0.0, -2.0] and sym == [0, 1, 0, 0, -1] and any_sym
    assert ff == pytest.approx(min(m[NORM] for m in mus))
    any_sym, ff, fused = fuzzify(r, THR, zL, True, 0.15, z, zm, mus, sym)
    assert fused and z[0] == 3.0 and zm[0] == 0.5 and sym[0] == 1
    assert mus[0] == list(memberships5(3.0, 0.15))


def test_equality_degree_falls_with_the_spread_and_takes_the_worse_window():
    assert equality_degree([1e-3] * 5, 1e-4, 1 / 0.15) > 0.99
    assert equality_degree([1e-3, 1e-3, 1.2e-3, 1.2e-3, 1.2e-3], 1e-4, 1 / 0.15) < 0.01
    assert equality_degree([1e-3] * 5, 1e-4, 1 / 0.15, [0, 0, 5e-4, 5e-4, 5e-4], 1e-4) < 0.01


def test_memory_keeps_the_extremes_per_direction_and_counts_its_changes():
    mem = DirectionMemory(0.15)
    v0 = mem.version
    assert mem.update(0, [0.5, -2.0, 0.0, 0.0, 0.1], None, False)
    assert mem.seen == [True, False] and mem.hit == [True, False] and mem.mus[1] is None
    v1 = mem.version
    assert v1 > v0
    assert not mem.update(0, [0.4, -1.0, 0.0, 0.0, 0.0], None, False)  # nothing more deflected
    assert mem.version == v1 and mem.mem[0] == [0.5, -2.0, 0.0, 0.0, 0.1]
    assert mem.update(1, [0.2, 0.1, 0.0, 0.0, 0.0], None, False)  # retracting seen, no symptom
    assert mem.hit == [True, False] and mem.mus[1] is not None
    assert not mem.update(-1, [9.0] * 5, None, False)  # no direction: nothing memorised
    mem.update(0, [0.0] * 5, [1.5, 0, 0, 0, 0], True)  # the long window
    assert mem.seenL == [True, False] and mem.hitL == [True, False] and mem.musL[0] is not None
    mem.reset()
    assert not mem.any_seen and mem.mus is None and mem.version > v1


def test_patterns_relax_and_give_their_strong_entries():
    p = compile_pattern((1, 0, -1, 0.5, None))
    assert p == ((0, INC), (1, NORM), (2, DEC), (3, NOT_DEC))
    assert relaxed(p) == ((0, NOT_DEC), (1, NORM), (2, NOT_INC), (3, NOT_DEC))
    assert strong(p) == ((0, INC), (2, DEC))


def test_rule_degree_is_the_minimum_and_memory_degree_needs_positive_evidence():
    mus = [list(memberships5(z, 0.15)) for z in (2.0, 0.0, 0.0, 0.0, 0.0)]
    p = compile_pattern((1, 0, 0, 0, 0))
    assert rule_degree(p, mus) == pytest.approx(min(mus[0][INC], *(m[NORM] for m in mus[1:])))
    # the memory: the extending direction raised r_1; a rule asking only for '0' has no evidence
    only_zero = compile_pattern((0, 0, 0, 0, 0))
    d_zero = memory_degree(
        only_zero, only_zero, (relaxed(only_zero),) * 2, (strong(only_zero),) * 2, (mus, None), (True, False)
    )
    d_p = memory_degree(p, p, (relaxed(p),) * 2, (strong(p),) * 2, (mus, None), (True, False))
    assert d_zero == 0.0 and d_p > 0.9


def test_fit_prefers_a_normal_residual_for_a_zero_entry():
    mus = [list(memberships5(z, 0.15)) for z in (0.0,) * 5]
    zero = compile_pattern((0, 0, 0, 0, 0))
    weak = compile_pattern((0.5, 0.5, 0, 0, 0))
    assert fit(zero, mus)[0] > fit(weak, mus)[0] and fit(zero, None) == (0.0, 0)


def test_the_memory_degree_cache_is_not_part_of_the_state():
    dg = Diagnoser(THR, physics_table(), settle=5)
    for k in range(40):
        dg.step([2e-4, 0.0, 0.0, 0.0, 0.0] if k > 10 else [0.0] * 5, 1e-4)
    assert dg._mem_cache is not None
    state = pickle.dumps(dg)
    dg2 = pickle.loads(state)
    assert dg2._mem_cache is None and pickle.dumps(dg2) == state
    for k in range(40):
        r = [2e-4, 0.0, 0.0, 3e-4 if k > 20 else 0.0, 0.0]
        dg.step(r, -1e-4)
        dg2.step(r, -1e-4)
        assert dg.degrees == dg2.degrees and dg.fault_class == dg2.fault_class
