"""Recordings (servoaxis.design.recording): each bad input is refused with its message; CSV and Parquet round trip."""

import numpy as np
import pytest

from servoaxis.design import recording as R


def _rec(n=31000, T_0=1e-3, **change):
    t = np.arange(n) * T_0
    y_V = 6e-4 * np.sin(2 * np.pi * 0.7 * t) + 2e-4 * np.sin(2 * np.pi * 1.9 * t)
    y = 0.15 + 0.05 * np.sin(2 * np.pi * 0.7 * t - 1.5)
    sig = {
        "p_S": np.full(n, 80e5),
        "p_P": np.full(n, 79.5e5),
        "p_A": 35e5 + 5e5 * np.sin(t),
        "p_B": 50e5 + 5e5 * np.cos(t),
        "T_P": np.full(n, 313.15),
        "y_V": y_V,
        "y": y,
        "u": y_V / 1e-3,
    }
    sig.update(change)
    return R.Recording("rec.csv", change.pop("time", t), sig)


def test_a_good_recording_passes():
    r = _rec()
    R.check(r)
    R.check_excitation([r, _rec()])


@pytest.mark.parametrize(
    "change, message",
    [
        ({"p_S": np.full(31000, 80.0)}, "p_S looks like bar"),
        ({"T_P": np.full(31000, 40.0)}, "T_P looks like degC"),
        ({"y": np.full(31000, 150.0)}, "y looks like mm"),
        ({"y": np.full(31000, 0.45)}, "y leaves the stroke"),
        ({"y_V": np.full(31000, 0.02)}, "y_V reaches"),
    ],
)
def test_units_and_ranges(change, message):
    with pytest.raises(R.RecordingError, match=message):
        R.check(_rec(**change))


def test_a_pressure_beyond_the_plausible_readings_is_refused():
    """A chamber reading the FaultManager would diagnose as a sensor fault (above p_max_factor x
    the range) is no fault-free data: a 160-bar sensor on a rod side that intensifies to 190 bar."""
    p_B = 50e5 + 5e5 * np.cos(np.arange(31000) * 1e-3)
    p_B[20000] = 177e5
    with pytest.raises(R.RecordingError, match=r"p_B reaches 177.0 bar at t = 20 s.*larger range"):
        R.check(_rec(p_B=p_B))
    R.check(_rec(p_B=p_B), p_sensor_range=250e5)  # the same axis with 250-bar sensors
    p_B[20000] = 175e5  # within 1.1 x 160 bar
    R.check(_rec(p_B=p_B))


def test_time_must_increase_uniformly_at_T_0():
    r = _rec()
    r.time[100] = r.time[99]
    with pytest.raises(R.RecordingError, match="time does not increase at row 101"):
        R.check(r)
    r = _rec()
    r.time[5000:] += 0.05
    with pytest.raises(R.RecordingError, match="not uniform"):
        R.check(r)
    with pytest.raises(R.RecordingError, match="sampled every 2 ms"):
        R.check(_rec(T_0=2e-3))


def test_non_finite_values_are_refused_with_where():
    y = _rec()["y"].copy()
    y[2500] = np.nan
    with pytest.raises(R.RecordingError, match=r"column y has 1 non-finite value.*t = 2\.5 s"):
        R.check(_rec(y=y))


def test_too_short():
    with pytest.raises(R.RecordingError, match="each recording needs at least"):
        R.check(_rec(n=5000))
    with pytest.raises(R.RecordingError, match="commissioning needs at least 60 s"):
        R.check_excitation([_rec()])


def test_motion_in_both_directions_and_enough_excitation():
    one_way = _rec()
    one_way.signals["y_V"] = np.abs(one_way["y_V"])
    with pytest.raises(R.RecordingError, match="hardly ever retracted"):
        R.check_excitation([one_way, one_way])
    narrow = _rec()
    narrow.signals["y_V"] = 5e-5 * np.sign(np.sin(narrow.time * 3.0)) + 1e-6 * np.sin(narrow.time * 50)
    with pytest.raises(R.RecordingError, match="too little excitation"):
        R.check_excitation([narrow, narrow])


def test_missing_columns_are_named(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("time,p_S,p_A\n0,1,2\n")
    with pytest.raises(R.RecordingError, match="missing column.*p_P.*p_B"):
        R.read(p)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_round_trip(tmp_path, suffix):
    r = _rec(n=2000)
    path = R.write(tmp_path / f"r{suffix}", r)
    back = R.read(path)
    assert np.allclose(back.time, r.time) and np.allclose(back["p_A"], r["p_A"], rtol=1e-9)
    assert set(back.signals) == set(r.signals)
    assert not list(tmp_path.glob(".*tmp"))


def _longest_run(mask):
    best = run = 0
    for m in mask:
        run = run + 1 if m else 0
        best = max(best, run)
    return best


@pytest.mark.parametrize("stroke", [0.2, 0.3, 0.4, 0.5])
def test_the_program_fits_three_temperatures_in_five_minutes_and_moves_at_every_slow_speed(stroke):
    """Issue 10 allows 5 minutes of recording over 3 start temperatures; every slow speed gets a
    steady stretch of at least two long windows (0.4 s each) in both directions (the first move of a
    segment is partly blended in: 0.83 s of 1.67 s at 24 mm/s on a 0.2-m stroke)."""
    from servoaxis.design.record import EDGE_SPEEDS, SLOW_SPEEDS, commissioning_program
    from servoaxis.sim.trajectories import make

    traj, _, duration = commissioning_program(stroke)
    assert 3 * duration <= 300.0
    t = np.arange(0.0, duration, 1e-3)
    v = np.gradient(make(traj, t), t)
    for speed in SLOW_SPEEDS + EDGE_SPEEDS:
        for sign in (1, -1):
            steady = np.abs(sign * v - speed) < 0.01 * speed
            assert _longest_run(steady) * 1e-3 >= 0.8, (speed, sign)


def test_the_edge_moves_leave_the_program_before_them_as_it_was():
    """Appended, the edge moves keep every earlier sample of the program (and so its 3-s fit and
    held-out chunks) as the shipped recordings' program had it."""
    from servoaxis.design.record import commissioning_program
    from servoaxis.sim.trajectories import make

    old, _, d_old = commissioning_program(0.3, seed=7, edge_speeds=())
    new, _, d_new = commissioning_program(0.3, seed=7)
    assert d_new > d_old
    t = np.arange(0.0, d_old - 1e-3, 1e-3)
    assert np.array_equal(make(old, t), make(new, t))
