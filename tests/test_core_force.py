"""The force balance: learned friction and load, its residual, the substituted chamber pressures."""

import math

import pytest

from faultmanager.force import N_WAY, V_0, ForceBalance

AA, AB, T0 = 1.96e-3, 1.16e-3, 1e-3


def _run(fb, n, offset_A=0.0, offset_B=0.0, at_stop=False, learn=True):
    r = 0.0
    for k in range(n):
        v = 0.1 * math.sin(2 * math.pi * 0.5 * k * T0)
        a = 0.1 * 2 * math.pi * 0.5 * math.cos(2 * math.pi * 0.5 * k * T0)
        F = 50.0 * a + 100.0 * math.tanh(v / V_0) + 900.0 * v + 20.0
        p_B = 30e5
        p_A = (F + p_B * AB) / AA
        r = fb.step(p_A + offset_A, p_B + offset_B, v * T0, at_stop, learn)
    return r


def test_learns_the_balance_and_the_residual_stays_small():
    fb = ForceBalance(AA, AB, T0)
    _run(fb, 8000)
    assert fb.ready
    assert abs(_run(fb, 2000)) < 5.0


def test_an_offset_of_p_A_shows_with_its_force_and_p_B_with_the_opposite_sign():
    fb = ForceBalance(AA, AB, T0)
    _run(fb, 8000)
    fb.freeze()
    assert _run(fb, 100, offset_A=1.6e5, learn=False) == pytest.approx(AA * 1.6e5, rel=0.05)
    fb2 = ForceBalance(AA, AB, T0)
    _run(fb2, 8000)
    fb2.freeze()
    assert _run(fb2, 100, offset_B=1.6e5, learn=False) == pytest.approx(-AB * 1.6e5, rel=0.05)


def test_no_residual_at_an_end_stop_and_substitutes():
    fb = ForceBalance(AA, AB, T0)
    _run(fb, 8000)
    assert _run(fb, 10, at_stop=True) == 0.0
    F = fb.predict()
    assert fb.p_A_substitute(30e5) == pytest.approx((30e5 * AB + F) / AA)
    assert fb.p_B_substitute(40e5) == pytest.approx((40e5 * AA - F) / AB)


def test_theta_solved_when_read_is_the_solve_of_every_window_bit_for_bit():
    # theta is solved lazily (nothing reads it before the switch); reading it after every sample
    # forces the old eager solve: the two must agree exactly, before and after a freeze
    lazy, eager = ForceBalance(AA, AB, T0), ForceBalance(AA, AB, T0)
    for k in range(3000):
        v = 0.1 * math.sin(2 * math.pi * 0.7 * k * T0)
        p_A = 40e5 + 2e5 * math.sin(2 * math.pi * 0.3 * k * T0)
        lazy.step(p_A, 30e5, v * T0, False, True, residual=False)
        eager.step(p_A, 30e5, v * T0, False, True, residual=False)
        th = eager.theta
    assert lazy.ready and lazy.theta == th
    lazy.freeze()
    eager.freeze()
    assert lazy.predict() == eager.predict()


def test_no_residual_before_both_directions_are_learned():
    """Learned moving out only, the load and the Coulomb term are one number: moving in, the model
    would read the friction's change of sign as a force offset; no residual until it has learned in."""
    fb = ForceBalance(AA, AB, T0)
    F = lambda v: 100.0 * math.tanh(v / V_0) + 900.0 * v + 20.0  # noqa: E731
    for _ in range(4000):  # 20 mm/s out
        fb.step((F(0.02) + 30e5 * AB) / AA, 30e5, 0.02 * T0, False, True)
    assert fb.ready and fb.n_out >= N_WAY and fb.n_in == 0 and not fb.both_ways
    rs = [fb.step((F(-0.02) + 30e5 * AB) / AA, 30e5, -0.02 * T0, False, True) for _ in range(N_WAY * 20)]
    assert rs == [0.0] * (N_WAY * 20)  # moving in, not yet judged
    for _ in range(1000):
        r = fb.step((F(-0.02) + 30e5 * AB) / AA, 30e5, -0.02 * T0, False, True)
    assert fb.both_ways and abs(r) < 100.0


def test_a_detection_that_clears_undiagnosed_resumes_learning():
    fb = ForceBalance(AA, AB, T0)
    _run(fb, 8000)
    fb.freeze()
    count = fb.ls.count
    _run(fb, 500)
    assert fb.ls.count == count  # frozen: no window enters
    fb.resume()
    assert not fb.frozen
    _run(fb, 500)
    assert fb.ls.count == count + 500 // fb.W - 1  # (the first window after the resume is pending)
