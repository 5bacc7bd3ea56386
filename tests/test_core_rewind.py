"""The rewind at a second isolation: the ring's exact replay, and the sums that reach beyond it."""

import random

import pytest

from faultmanager.after_switch import N_HISTORY, REWOUND, History, Rewind
from faultmanager.velocity_models import healthy


def _samples(n, seed=3):
    rnd = random.Random(seed)
    out = []
    for k in range(n):
        d = (k // 700) % 2  # strokes out and in
        v = 2e-5 if d == 0 else -2e-5
        dc = [v * (1.0 + 0.05 * rnd.gauss(0.0, 1.0)) for _ in range(5)]
        dc[0] += 3e-6 if d == 0 else 1e-6  # a chamber-A model reading a faulty p_A
        dc[1] += 3e-6 if d == 0 else 1e-6
        out.append((dc, d))
    return out


@pytest.mark.parametrize("sensor", REWOUND)
def test_the_sums_give_the_ring_s_replay_where_both_reach(sensor):
    """Within the stroke (no clipping) the additive sums equal History.replay to round-off."""
    hist, rw = History(), Rewind()
    y = 0.15
    for dc, d in _samples(1500):
        used = sum(dc) / 5.0  # y_hat took every model before the isolation
        hist.push(y, dc, d)
        rw.add(dc, d, used)
        y += used
    replayed = hist.replay(1500, lambda d: healthy(sensor, d), 0.0, 0.3)
    assert y + rw.correction(sensor) == pytest.approx(replayed, abs=1e-12)


def test_the_sums_reach_beyond_the_ring():
    hist, rw = History(), Rewind()
    y = y0 = 0.05
    n = 3 * N_HISTORY
    true = y0
    for dc, d in _samples(n):
        used = sum(dc) / 5.0
        hist.push(y, dc, d)
        rw.add(dc, d, used)
        y += used
        true += sum(dc[i] for i in healthy("p_A", d)) / len(healthy("p_A", d))
    partial = hist.replay(n, lambda d: healthy("p_A", d), 0.0, 0.3)  # the ring holds the last 2048
    assert abs(y + rw.correction("p_A") - true) < 1e-12
    assert abs(partial - true) > 100 * abs(y + rw.correction("p_A") - true)
    rw.reset()
    assert rw.correction("p_A") == 0.0 and rw.n == 0
