"""The re-referenced reading after a switch on a step of y (faultmanager.compensation)."""

import math
import random

import pytest

from faultmanager.compensation import (
    D_FROZEN,
    N_FROZEN,
    N_REF,
    S_TRIP,
    Z_GATE,
    Z_HARD,
    OffsetCompensation,
    compensable,
    cusum,
    frozen,
    stepped,
)
from faultmanager.drift_bound import SIGMA_Y

T_0 = 1e-3
STROKE = 0.3
BOUND = 1.2e-3  # the size of the first level's pulse bound on the project's plant
SIGMA_0 = 4e-5
MARGIN = 0.02


def test_only_a_live_step_diagnosed_as_an_offset_is_compensable():
    assert compensable("step", "y_offset_pos", 0) and compensable("step", "y_offset_neg", 0)
    for evidence in ("gross", "drift", "scale", None):
        assert not compensable(evidence, "y_offset_pos", 0)
    assert not compensable("step", "y_invalid", 0)
    assert not compensable("step", "y_offset_pos", 1)  # the reading repeated: stuck


def test_cusum_accumulates_the_excess_over_the_gate_and_never_goes_below_zero():
    S = 0.0
    for n in range(1, 11):
        S = cusum(S, Z_GATE + 1.5)
        assert S == pytest.approx(1.5 * n)
    assert cusum(2.0, Z_GATE - 5.0) == 0.0
    assert cusum(2.0, Z_GATE - 0.5) == pytest.approx(1.5)


def test_frozen_needs_the_repeats_and_the_models_travel():
    assert not frozen(N_FROZEN - 1, 1.0)
    assert not frozen(N_FROZEN, 0.99 * D_FROZEN)
    assert frozen(N_FROZEN, -1.01 * D_FROZEN)


def test_stepped_compares_the_reading_with_the_models_increment():
    assert not stepped(1.0e-3, 0.1e-3, BOUND)
    assert stepped(1.5e-3, 0.1e-3, BOUND)
    assert stepped(-1.5e-3, 0.1e-3, BOUND)
    assert not stepped(1.5e-3, 1.0e-3, BOUND)


def _stream(n, delta=0.02, noise=3e-6, model_drift=0.0, seed=1, y_change=None):
    """(y, y_true, y_model, d_model) per sample of a 0.5 Hz sine; the reading offset by ``delta``, the
    models drifting at ``model_drift`` [m/s]; ``y_change(k, y)`` alters the reading."""
    rng = random.Random(seed)
    out = []
    y_model_prev = None
    for k in range(n):
        t = k * T_0
        y_true = 0.15 + 0.05 * math.sin(math.pi * t)
        y_model = y_true + model_drift * t
        y = y_true + delta + rng.gauss(0.0, noise)
        if y_change is not None:
            y = y_change(k, y)
        d_model = 0.0 if y_model_prev is None else y_model - y_model_prev
        y_model_prev = y_model
        out.append((y, y_true, y_model, d_model))
    return out


def _run(stream, sigma_model=lambda k: 1e-4 + 2e-5 * k * T_0, vouched=lambda k: True):
    c = OffsetCompensation(BOUND, STROKE, SIGMA_0, MARGIN)
    for k, (y, _yt, y_model, d_model) in enumerate(stream):
        if not c.step(y, False, True, y_model, d_model, sigma_model(k), vouched(k)):
            return c, k
    return c, None


def test_a_pure_offset_is_removed_and_kept_for_a_minute():
    stream = _stream(60000, model_drift=1e-5)
    c, given_up = _run(stream)
    assert given_up is None and c.on
    assert c.delta == pytest.approx(0.02, abs=5e-6)
    y, y_true, _ym, _d = stream[-1]
    # the reading's noise remains: the re-referenced reading is within a few sigma of it
    assert abs(c.y_R - y_true) < 6 * 3e-6 + 5e-6
    # the reported sigma: the reading's own and the disagreement over Z_GATE
    e = y - stream[-1][2] - c.delta
    assert c.sigma == pytest.approx(math.sqrt(c.sigma_R**2 + (e / Z_GATE) ** 2))
    assert c.sigma_R >= math.hypot(SIGMA_0, SIGMA_Y)


def test_the_reference_is_the_mean_over_the_first_samples():
    stream = _stream(N_REF + 5, noise=1e-5, seed=3)
    c, _ = _run(stream)
    expected = sum(y - ym for y, _yt, ym, _d in stream[:N_REF]) / N_REF
    assert c.delta == pytest.approx(expected, abs=1e-15)


def test_a_further_step_of_the_reading_gives_it_up_in_its_sample():
    stream = _stream(5000, y_change=lambda k, y: y + (2e-3 if k >= 3000 else 0.0))
    c, k = _run(stream)
    assert k == 3000 and c.reason == "step"


def test_a_lost_reading_gives_it_up():
    c, k = _run(_stream(3000, y_change=lambda k, y: math.nan if k == 2000 else y))
    assert k == 2000 and c.reason == "lost"


def test_the_reading_is_judged_plausible_once_re_referenced():
    """At the extended stop a reading offset by +2 cm lies beyond the stroke's margin: as y_R it is
    at the stop. An impossible y_R is lost."""
    at_stop = [(STROKE + 0.02 + 1e-6 * (k % 3), STROKE, STROKE, 0.0) for k in range(200)]
    c, k = _run(at_stop)
    assert k is None and c.y_R == STROKE
    # (the models moving with it: no step against them)
    beyond = at_stop + [(STROKE + 0.02 + MARGIN + 1e-3, STROKE, STROKE + MARGIN + 1e-3, MARGIN + 1e-3)]
    c, k = _run(beyond, vouched=lambda k: False)
    assert k == 200 and c.reason == "lost"


def test_a_stuck_reading_gives_it_up_once_the_models_moved_however_long_after_the_switch():
    """A reading that sticks while the axis creeps at 2 mm/s, minutes after the switch (the models'
    sigma 12 mm, their disagreement test not running): given up once the models travelled D_FROZEN."""
    rate = 2e-3
    stream = []
    for k in range(3000):
        y_true = 0.1 + rate * k * T_0
        y = (y_true if k < 2000 else 0.1 + rate * 1999 * T_0) + 0.02
        stream.append((y, y_true, y_true, rate * T_0 if k else 0.0))
    c, k = _run(stream, sigma_model=lambda k: 12e-3, vouched=lambda k: False)
    assert c.reason == "frozen"
    # the first sample with N_FROZEN repeats and more than D_FROZEN of travel since the reading stuck
    n = max(N_FROZEN, math.floor(D_FROZEN / (rate * T_0)) + 1)
    assert k == 2000 + n - 1 or k == 2000 + n
    # with the spool sensor in doubt the frozen test does not judge
    c = OffsetCompensation(BOUND, STROKE, SIGMA_0, MARGIN)
    assert all(c.step(y, False, False, ym, d, 12e-3, False) for y, _yt, ym, d in stream)


def test_a_drift_of_the_reading_trips_where_the_cusum_says():
    """A noise-free drift of the reading after the reference, the models exact: z grows by a = rate
    T_0 / sigma per sample, and the CUSUM is the arithmetic series of z - Z_GATE from the sample where
    z passed Z_GATE; the trip against that closed form, and the error at it below Z_HARD sigma."""
    rate = 2e-3  # m/s from sample 2000
    k0 = 2000
    stream = _stream(20000, noise=0.0, y_change=lambda k, y: y + (rate * (k - k0) * T_0 if k > k0 else 0.0))
    sigma_model = 3e-4
    c, k = _run(stream, sigma_model=lambda k: sigma_model)
    assert c.reason == "disagrees with the models"
    sigma = math.hypot(c.sigma_R, sigma_model)
    a = rate * T_0 / sigma
    n3 = math.floor(Z_GATE / a)  # z(n) = a n <= Z_GATE up to n3

    def S(n):  # sum_{j = n3 + 1}^{n} (a j - Z_GATE)
        return a * (n * (n + 1) - n3 * (n3 + 1)) / 2 - Z_GATE * (n - n3)

    n_cusum = next(n for n in range(n3 + 1, 10**6) if S(n) > S_TRIP)
    n_hard = math.floor(Z_HARD / a) + 1
    assert k - k0 == min(n_cusum, n_hard)
    assert rate * (k - k0) * T_0 < Z_HARD * sigma


def test_without_the_models_vouching_only_the_readings_own_tests_run():
    """(A known limit, docs/core.md: a slow change of the reading while the models cannot vouch, e.g.
    after a latched second fault, is not caught; what the user sees is y_hat_sigma growing with it.)"""
    stream = _stream(8000, noise=0.0, y_change=lambda k, y: y + (5e-3 * (k - 2000) * T_0 if k > 2000 else 0.0))
    c, k = _run(stream, vouched=lambda k: False)
    assert k is None and c.on and c.S == 0.0
    # the reported sigma still grows with the disagreement
    assert c.sigma > 5e-3 * 6 / Z_GATE * 0.99
