"""servoaxis.sim.trajectories: the reference trajectories y_ref(t), each against its closed form or
an independent computation (slopes by finite differences, hold times by counting samples)."""

import math

import numpy as np
import pytest

from servoaxis.sim import trajectories as tr

DT = 1e-3


def _grid(stop, dt=DT):
    return np.arange(int(round(stop / dt)) + 1) * dt


def _slopes(y, dt=DT):
    return np.diff(y) / dt


def _run_lengths(mask):
    """Lengths of the runs of True in a boolean array."""
    edges = np.diff(np.concatenate(([0], mask.astype(int), [0])))
    return np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)


# --------------------------------------------------------------------------- sine


def test_sine_matches_its_closed_form_at_chosen_times():
    """offset + A sin(2 pi f t + phase), evaluated with math.sin at a few instants."""
    offset, A, f, phase = 0.12, 0.03, 0.8, 0.4
    t = np.array([0.0, 0.1, 0.3125, 1.7, 12.25])
    expected = [offset + A * math.sin(2 * math.pi * f * x + phase) for x in t]
    np.testing.assert_allclose(tr.sine(t, offset, A, f, phase), expected, rtol=0, atol=1e-15)


def test_sine_defaults_peak_at_a_quarter_period():
    """The defaults (0.15 m, 37.5 mm, 0.5 Hz, phase 0): offset at t = 0, offset + A at t = 0.5 s."""
    y = tr.sine(np.array([0.0, 0.5, 1.5]))
    np.testing.assert_allclose(y, [0.15, 0.15 + 0.0375, 0.15 - 0.0375], atol=1e-15)


# --------------------------------------------------------------------------- triangle


def test_triangle_moves_at_constant_speed_4_A_f():
    """Away from the turning points every sample-to-sample slope is +/- 4 A f."""
    A, f = 0.05, 0.25
    y = tr.triangle(_grid(12.0), amplitude=A, frequency=f)
    speed = np.abs(_slopes(y))
    turning = np.abs(speed - 4 * A * f) > 1e-9
    assert np.count_nonzero(turning) <= 2 * 12.0 * f + 1, "only the samples around a turn may differ"
    np.testing.assert_allclose(speed[~turning], 4 * A * f, rtol=1e-9)


def test_triangle_turns_at_offset_minus_and_plus_amplitude():
    """Starts at the bottom (offset - A), top at half a period, bottom again after a period."""
    offset, A, f = 0.15, 0.05, 0.25
    t = np.array([0.0, 1.0 / (2 * f), 1.0 / f, 1.5 / f])
    np.testing.assert_allclose(
        tr.triangle(t, offset, A, f), [offset - A, offset + A, offset - A, offset + A], atol=1e-15
    )
    y = tr.triangle(_grid(20.0), offset, A, f)
    assert y.min() == pytest.approx(offset - A, abs=1e-15)
    assert y.max() == pytest.approx(offset + A, abs=1e-15)


# --------------------------------------------------------------------------- steps


def test_steps_holds_each_level_for_one_period():
    """Level i on [i period, (i + 1) period)."""
    levels, period = (0.1, 0.3, 0.2), 2.0
    t = np.array([0.0, 1.999, 2.0, 3.5, 4.0, 5.999])
    np.testing.assert_array_equal(tr.steps(t, levels, period), [0.1, 0.1, 0.3, 0.3, 0.2, 0.2])


def test_steps_cycle_through_the_levels_again():
    """After the last level the first comes back: period len(levels) * period."""
    levels, period = (0.1, 0.3, 0.2), 2.0
    t = np.array([6.0, 8.5, 10.0, 12.0, 6.0 * 7 + 2.5])
    np.testing.assert_array_equal(tr.steps(t, levels, period), [0.1, 0.3, 0.2, 0.1, 0.3])


def test_steps_hold_times_counted_on_a_grid():
    """On a 1 ms grid every level run is period / dt samples long (the last one cut by the grid end)."""
    y = tr.steps(_grid(10.0 - DT), levels=(0.1, 0.2), period=1.0)
    runs = _run_lengths(np.diff(y, prepend=np.nan) == 0.0)
    assert set((runs + 1).tolist()) == {1000}


# --------------------------------------------------------------------------- multisine


def test_multisine_peak_equals_the_amplitude_on_a_long_grid():
    """The shape is scaled so that max |y - offset| over 0-100 s (1 ms) is the amplitude."""
    offset, A = 0.15, 0.05
    for seed in (0, 3):
        y = tr.multisine(np.linspace(0.0, 100.0, 100001), offset, A, seed=seed)
        assert np.abs(y - offset).max() == pytest.approx(A, rel=1e-12)


def test_multisine_peak_stays_at_the_amplitude_on_another_grid():
    """The scale does not depend on the grid asked for: on a different, longer grid the peak is
    still the amplitude (to the sampling of the 1 ms reference grid)."""
    offset, A = 0.15, 0.05
    y = tr.multisine(np.arange(0.0, 300.0, 0.00037), offset, A, seed=0)
    assert np.abs(y - offset).max() == pytest.approx(A, rel=1e-4)


def test_multisine_value_does_not_depend_on_the_grid_it_is_evaluated_on():
    """The same instants give the same set point on a short coarse grid and on the long fine one
    (a run's y_ref does not depend on its stop time)."""
    y_short = tr.multisine(np.linspace(0.0, 2.0, 11), seed=0)
    y_long = tr.multisine(np.linspace(0.0, 100.0, 100001), seed=0)[:2001:200]
    np.testing.assert_allclose(y_short, y_long, rtol=0, atol=1e-15)


def test_multisine_is_a_sum_of_equal_sines_at_the_given_frequencies():
    """A least-squares fit of sin/cos at the given frequencies explains y - offset entirely and gives
    every component the same amplitude: random phases, equal weights (independent of the code's
    construction)."""
    freqs = (0.13, 0.31, 0.57, 1.1)
    t = _grid(100.0, dt=0.01)
    y = tr.multisine(t, offset=0.15, amplitude=0.05, frequencies=freqs, seed=2) - 0.15
    basis = np.column_stack([g(2 * np.pi * f * t) for f in freqs for g in (np.sin, np.cos)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    np.testing.assert_allclose(basis @ coef, y, atol=1e-12)
    amplitudes = np.hypot(coef[0::2], coef[1::2])
    np.testing.assert_allclose(amplitudes, amplitudes[0], rtol=1e-9)


def test_multisine_is_the_same_for_the_same_seed():
    """Deterministic: a campaign's run is reproducible from its seed."""
    t = _grid(5.0)
    np.testing.assert_array_equal(tr.multisine(t, seed=5), tr.multisine(t, seed=5))


def test_multisine_differs_for_another_seed():
    """Another seed draws other phases: another signal, with the same peak."""
    t = np.linspace(0.0, 100.0, 100001)
    a, b = tr.multisine(t, seed=0), tr.multisine(t, seed=1)
    assert np.abs(a - b).max() > 0.01
    assert np.abs(a - 0.15).max() == pytest.approx(np.abs(b - 0.15).max(), rel=1e-12)


# --------------------------------------------------------------------------- constant


def test_constant_is_the_offset_everywhere_in_the_shape_of_t():
    """Same shape as t (also for a scalar), every value the offset."""
    t = _grid(3.0)
    y = tr.constant(t, offset=0.21)
    assert y.shape == t.shape
    assert np.all(y == 0.21)
    assert tr.constant(2.0, offset=0.07).shape == ()
    assert float(tr.constant(2.0, offset=0.07)) == 0.07


# --------------------------------------------------------------------------- trapezoid


TRAP = {"offset": 0.15, "amplitude": 0.08, "speed": 0.05, "dwell": 1.0, "start": 0.5}


def test_trapezoid_holds_the_offset_until_start():
    """Before ``start`` the set point rests at the offset."""
    t = _grid(0.5 - DT)
    np.testing.assert_array_equal(tr.trapezoid(t, **TRAP), 0.15)


def test_trapezoid_moves_only_at_the_given_speed():
    """Every slope is 0 (dwell) or +/- speed (a move), apart from the samples where a move starts or
    ends inside a sample interval."""
    y = tr.trapezoid(_grid(30.0), **TRAP)
    s = _slopes(y)
    moving = np.abs(np.abs(s) - TRAP["speed"]) < 1e-9
    resting = np.abs(s) < 1e-12
    assert np.count_nonzero(~(moving | resting)) <= 4 * 30.0 / 8.4 + 2


def test_trapezoid_ends_and_dwell_durations():
    """The ends are offset +/- amplitude; each end is held for ``dwell`` seconds."""
    y = tr.trapezoid(_grid(30.0), **TRAP)
    top, bottom = 0.15 + 0.08, 0.15 - 0.08
    assert y.max() == pytest.approx(top, abs=1e-12)
    assert y.min() == pytest.approx(bottom, abs=1e-12)
    for end in (top, bottom):
        runs = _run_lengths(np.abs(y - end) < 1e-12)
        assert runs.size >= 2
        # a run of n equal samples spans n - 1 intervals: the dwell to within one sample either side
        assert np.all(np.abs((runs - 1) * DT - TRAP["dwell"]) <= 1.5 * DT)


def test_trapezoid_first_move_goes_up_from_the_offset():
    """From the offset at ``start`` upward at ``speed``: the top at start + amplitude / speed."""
    t = np.array([0.5, 0.5 + 0.4, 0.5 + 0.08 / 0.05])
    np.testing.assert_allclose(tr.trapezoid(t, **TRAP), [0.15, 0.15 + 0.05 * 0.4, 0.23], atol=1e-12)


def test_trapezoid_period_is_two_moves_and_two_dwells():
    """The cycle repeats after 2 (2 A / speed + dwell) seconds."""
    period = 2 * (2 * 0.08 / 0.05 + 1.0)
    t = 0.5 + np.linspace(0.0, period, 257)
    np.testing.assert_allclose(tr.trapezoid(t + period, **TRAP), tr.trapezoid(t, **TRAP), atol=1e-12)


# --------------------------------------------------------------------------- ramp


@pytest.mark.parametrize("a, b", [(0.05, 0.25), (0.25, 0.05)], ids=["extending", "retracting"])
def test_ramp_moves_at_speed_from_start_to_end_then_holds(a, b):
    """Holds ``start_position`` until ``start``, moves at ``speed`` towards ``end_position`` (either
    direction), arrives at start + |b - a| / speed and holds there."""
    speed, start = 0.01, 0.5
    t_end = start + abs(b - a) / speed
    t = np.array([0.0, start, start + 5.0, t_end, t_end + 3.0])
    sign = math.copysign(1.0, b - a)
    np.testing.assert_allclose(tr.ramp(t, a, b, speed, start), [a, a, a + sign * 0.05, b, b], atol=1e-12)


def test_ramp_slope_on_a_grid_is_the_speed():
    """Finite differences during the move are the speed, with the direction's sign."""
    t = _grid(30.0)
    up = _slopes(tr.ramp(t, 0.05, 0.25, 0.01, 0.5))
    down = _slopes(tr.ramp(t, 0.25, 0.05, 0.01, 0.5))
    move = (t[:-1] >= 0.5) & (t[1:] <= 0.5 + 20.0)
    np.testing.assert_allclose(up[move], 0.01, rtol=1e-6)
    np.testing.assert_allclose(down[move], -0.01, rtol=1e-6)


# --------------------------------------------------------------------------- sequence


def test_sequence_runs_the_segments_one_after_the_other():
    """Segment i covers [sum of the earlier durations, + its own duration)."""
    segs = [
        {"kind": "constant", "offset": 0.1, "duration": 1.0},
        {"kind": "constant", "offset": 0.2, "duration": 2.0},
        {"kind": "constant", "offset": 0.3, "duration": 1.0},
    ]
    t = np.array([0.0, 0.999, 1.0, 2.999, 3.0, 3.999])
    np.testing.assert_array_equal(tr.sequence(t, segs), [0.1, 0.1, 0.2, 0.2, 0.3, 0.3])


def test_sequence_segments_run_on_their_own_time_axis():
    """A segment starts at its local t = 0: a ramp with start 0 in the second segment begins to move
    where that segment begins."""
    segs = [
        {"kind": "constant", "offset": 0.05, "duration": 2.0},
        {"kind": "ramp", "start_position": 0.05, "end_position": 0.25, "speed": 0.01, "start": 0.0, "duration": 30.0},
    ]
    t = np.array([2.0, 3.0, 12.0])
    np.testing.assert_allclose(tr.sequence(t, segs), [0.05, 0.06, 0.15], atol=1e-12)


def test_sequence_last_segment_goes_on_past_its_duration():
    """After the last segment's duration the last segment continues on its own time axis."""
    sine = {"kind": "sine", "offset": 0.1, "amplitude": 0.02, "frequency": 0.5}
    segs = [{"kind": "constant", "offset": 0.1, "duration": 1.0}, dict(sine, duration=1.0)]
    t = np.array([2.5, 7.3, 40.0])
    np.testing.assert_allclose(tr.sequence(t, segs), tr.sine(t - 1.0, 0.1, 0.02, 0.5), atol=1e-15)


def test_sequence_before_time_zero_takes_the_first_value():
    """t < 0 holds the value at the first t >= 0."""
    segs = [{"kind": "ramp", "start_position": 0.07, "end_position": 0.2, "speed": 0.1, "start": 0.0, "duration": 5.0}]
    np.testing.assert_allclose(tr.sequence(np.array([-1.0, 0.0, 0.5]), segs), [0.07, 0.07, 0.12], atol=1e-12)


def test_sequence_blend_fades_linearly_from_the_previous_end():
    """Between two constants a blend of 0.5 s is a straight line from one to the other over 0.5 s."""
    segs = [{"kind": "constant", "offset": 0.1, "duration": 1.0}, {"kind": "constant", "offset": 0.2, "duration": 2.0}]
    t = np.array([0.999, 1.0, 1.125, 1.25, 1.5, 2.0])
    np.testing.assert_allclose(tr.sequence(t, segs, blend=0.5), [0.1, 0.1, 0.125, 0.15, 0.2, 0.2], atol=1e-12)


def _largest_step(y):
    return float(np.abs(np.diff(y)).max())


@pytest.mark.parametrize(
    "segments",
    [
        [
            {"kind": "sine", "duration": 1.3},
            {"kind": "triangle", "duration": 2.0},
            {"kind": "constant", "offset": 0.2, "duration": 1.0},
        ],
        [
            {"kind": "multisine", "duration": 2.0},
            {"kind": "ramp", "start": 0.0, "duration": 1.0},
            {"kind": "trapezoid", "start": 0.0, "duration": 3.0},
        ],
    ],
    ids=["sine-triangle-constant", "multisine-ramp-trapezoid"],
)
def test_sequence_blend_has_no_jump_larger_than_the_segments_own_steps(segments):
    """With a blend the set point is continuous: no sample-to-sample step is larger than the
    largest step of a segment on its own plus the blend's share (difference at the joint / blend
    time per sample)."""
    blend = 0.5
    t = _grid(8.0)
    y = tr.sequence(t, segments, blend=blend)
    own = max(_largest_step(tr.make({k: v for k, v in s.items() if k != "duration"}, t)) for s in segments)
    spread = float(np.ptp(y))
    assert _largest_step(y) <= own + spread * DT / blend + 1e-12


def test_sequence_blend_starts_where_a_steps_segment_ended():
    """A steps segment whose duration is a whole number of periods ends on its last level; the blend
    into the next segment must start from that level, not from the first level of the steps' next
    cycle (which would add a step of the set point at the joint that neither segment has)."""
    segs = [
        {"kind": "steps", "levels": [0.1, 0.2], "period": 1.0, "duration": 2.0},
        {"kind": "constant", "offset": 0.15, "duration": 2.0},
    ]
    t = _grid(4.0)
    y = tr.sequence(t, segs, blend=0.5)
    joint = np.searchsorted(t, 2.0)
    assert abs(y[joint] - y[joint - 1]) <= 0.05 * DT / 0.5 + 1e-12
    assert y[joint] == pytest.approx(0.2, abs=1e-12)


def test_sequence_of_no_segments_is_refused():
    """An empty sequence has no value to give: an error, not uninitialised memory."""
    with pytest.raises(ValueError, match="segment"):
        tr.sequence(_grid(1.0), [])


# --------------------------------------------------------------------------- make


def test_make_unknown_kind_names_it_and_the_known_kinds():
    """The scenario author sees which kind was wrong and what exists."""
    with pytest.raises(ValueError) as err:
        tr.make({"kind": "zigzag"}, _grid(1.0))
    message = str(err.value)
    assert "'zigzag'" in message
    for kind in ("sine", "triangle", "steps", "multisine", "constant", "trapezoid", "ramp", "sequence"):
        assert kind in message


def test_make_passes_the_arguments_and_leaves_the_spec_alone():
    """The keys other than ``kind`` are the function's arguments; the caller's dict is not changed
    (a scenario's trajectory dict is evaluated again in every run)."""
    spec = {"kind": "sine", "offset": 0.1, "amplitude": 0.01, "frequency": 2.0}
    t = _grid(1.0)
    np.testing.assert_array_equal(tr.make(spec, t), tr.sine(t, 0.1, 0.01, 2.0))
    assert spec == {"kind": "sine", "offset": 0.1, "amplitude": 0.01, "frequency": 2.0}


def test_make_without_a_spec_is_the_default_sine():
    """No trajectory in a scenario: the default sine."""
    t = _grid(2.0)
    np.testing.assert_array_equal(tr.make(None, t), tr.sine(t))
    np.testing.assert_array_equal(tr.make({"amplitude": 0.01}, t), tr.sine(t, amplitude=0.01))
