"""End-stop contacts and the soft sensor's uncertainty."""

import pytest

from faultmanager.after_switch import N_ARM, AfterSwitch, models_armed, second_armed
from faultmanager.drift_bound import (
    D_PIN,
    GATE,
    EndStops,
    Pin,
    Uncertainty,
    accept,
    advance,
    contact,
    pinned,
    spread,
    start_sigma,
    unknown_sigma,
)
from faultmanager.params import Params
from faultmanager.velocity_models import ALL


@pytest.mark.parametrize(
    "y_V, p_A, p_B, okA, okB, expect",
    [
        (3e-4, 79.5e5, 0.3e5, True, True, 1),  # pushing out: A at supply, B at tank
        (-3e-4, 0.2e5, 79.8e5, True, True, -1),  # pushing in
        (3e-4, 60e5, 0.3e5, True, True, 0),  # A far below supply: moving, not at the stop
        (3e-4, 79.5e5, 20e5, True, True, 0),
        (3e-4, 10e5, 0.3e5, False, True, 1),  # p_A faulty: B's condition alone
        (3e-4, 79.5e5, 0.3e5, False, False, 0),  # neither usable
        (2e-5, 79.5e5, 0.3e5, True, True, 0),  # spool not open
    ],
)
def test_contact(y_V, p_A, p_B, okA, okB, expect):
    assert contact(y_V, 80e5, p_A, p_B, 5e-5, 2e5, okA, okB) == expect


def test_accept_only_near_the_stop():
    assert accept(1, 0.2995, 1e-4, 0.3) == 0.3
    assert accept(-1, 0.0004, 1e-4, 0.3) == 0.0
    assert accept(-1, 0.05, 1e-4, 0.3) is None  # a blocked piston mid-stroke
    assert accept(1, 0.3 - GATE - 3e-3 + 1e-6, 1e-3, 0.3) == 0.3


def test_end_stops_need_the_contact_held():
    es = EndStops(5e-5, 2e5, n_hold=3)
    out = [es.update(3e-4, 80e5, 79.9e5, 0.1e5) for _ in range(4)]
    assert out == [0, 0, 1, 1] and es.since == 0
    assert es.update(0.0, 80e5, 50e5, 30e5) == 0 and es.since == 1


def test_uncertainty_grows_with_travel_and_time_and_resets():
    u = Uncertainty(c_D=1e-3, c_t=1e-4, c_Y=0.0)
    u.reset(1e-5)
    s = 0.0
    for _ in range(1000):
        s = u.step(1e-4, 1e-3, 0.0)  # 0.1 m travel in 1 s
    assert s == pytest.approx((1e-10 + (1e-4 + 1e-4) ** 2) ** 0.5)
    assert u.step(0.0, 1e-3, 3e-3) > 3e-3  # the models' spread enters
    u.reset(5e-5)
    assert u.step(0.0, 0.0, 0.0) == pytest.approx(5e-5)
    u.add(1.2e-4)
    assert u.step(0.0, 0.0, 0.0) == pytest.approx(1.3e-4)


def test_the_gain_term_follows_the_net_displacement():
    # eps Y: 0.1 m out gives 1e-3 at c_Y = 1e-2, the way back takes it back; travel and time do not
    u = Uncertainty(c_D=0.0, c_t=0.0, c_Y=1e-2)
    u.reset(0.0)
    out = [u.step(1e-4, 1e-3, 0.0) for _ in range(1000)]
    back = [u.step(-1e-4, 1e-3, 0.0) for _ in range(1000)]
    assert out[-1] == pytest.approx(1e-3) and back[-1] == pytest.approx(0.0, abs=1e-12)
    assert max(back) <= out[-1]


def test_start_sigma_and_spread():
    assert start_sigma(0.0, 1e-3) == pytest.approx(3e-6)
    assert start_sigma(2.0, 1e-3) > 3e-6  # 20 samples at 0.1 m/s: 40 um of velocity error
    assert spread([1.0]) == 0.0
    assert spread([1.0, 3.0]) == pytest.approx(1.0)


@pytest.mark.parametrize("y_hat, healthy", [(0.2995, True), (0.0, False), (0.15, False)])
def test_a_held_contact_the_estimate_contradicts_leaves_the_soft_sensor_unhealthy(y_hat, healthy):
    # the pressures hold the piston at the extended stop (at_stop = +1): an estimate within its
    # 3 sigma + GATE is re-referenced there; one far from it (a wrong second diagnosis ran y_hat to
    # the other end) cannot steer the axis: soft_sensor_healthy false, and it stays false
    a = AfterSwitch(Params(stroke=0.3))
    a.stops, a.sigma = EndStops(4e-5), Uncertainty()
    a.y_hat, a.y_hat_sigma = y_hat, 1e-4
    y = a._integrate([0.0] * 5, 0.0, ALL, +1)
    assert a.soft_sensor_healthy is healthy
    assert (y == 0.3) is healthy
    a._integrate([0.0] * 5, 0.0, ALL, 0)  # the contact ends: a contradiction is not forgotten
    assert a.soft_sensor_healthy is healthy
    # an unhealthy soft sensor knows the position only within the stroke: 3 sigma spans it
    assert (a.y_hat_sigma >= 0.3 / 3.0) is not healthy
    assert a.sigma_model < 0.01  # the models' own sigma, which judges the next contact
    if not healthy:
        y_before = a.y_hat
        assert a._integrate([0.0] * 5, 0.0, ALL, +1) == y_before  # still no contact y_hat believes in
        assert abs(a.y_hat - 0.3) <= 3.0 * a.y_hat_sigma


def test_unknown_sigma_covers_the_stroke():
    assert 3.0 * unknown_sigma(0.3) == pytest.approx(0.3)


@pytest.mark.parametrize(
    "stop, F, F_load, F_C, expect",
    [
        (1, 15e3, 0.0, 150.0, True),  # A at supply against the extended stop
        (1, 100.0, 0.0, 150.0, False),  # the force has turned: friction cannot hold it any more
        (1, 100.0, 0.0, -150.0, False),  # the friction's sign as fitted does not matter
        (1, 2e3, 2.5e3, 150.0, False),  # a load pushing in by more than the pressures press out
        (-1, -15e3, 0.0, 150.0, True),  # B pressing it into the retracted stop
        (-1, 15e3, 0.0, 150.0, False),
        (-1, -1e3, -2e3, 150.0, False),  # a load pulling out by more than the pressures press in
    ],
)
def test_pinned(stop, F, F_load, F_C, expect):
    assert pinned(stop, F, F_load, F_C) is expect


def test_a_pin_holds_while_pressed_and_gives_back_the_travel_it_outgrows():
    p = Pin(d_max=2e-4)
    p.start(1)
    assert [p.hold(-2e-5, True) for _ in range(4)] == [None] * 4  # 80 um of compressibility, no motion
    assert p.hold(-3e-5, False) == -3e-5 and p.stop == 0  # released: this sample's increment only
    p.start(-1)
    out = [p.hold(1e-5, True) for _ in range(21)]
    # still "pressed" while the models run on: beyond d_max the piston was moving, all of it counts
    assert out[:20] == [None] * 20 and out[20] == pytest.approx(2.1e-4) and p.stop == 0


def _after_contact(load, coulomb):
    """An AfterSwitch just re-referenced at the extended stop, with a fitted force balance."""
    a = AfterSwitch(Params(stroke=0.3))
    a.stops, a.sigma = EndStops(4e-5), Uncertainty()
    theta = [load + coulomb, load - coulomb, 0.0, 0.0]  # the levels moving out and in
    a.force.ready, a.force._theta, a.force._solved = True, theta, True
    assert (a.force.load, a.force.coulomb) == (load, coulomb)
    a.y_hat, a.y_hat_sigma = 0.2996, 1e-4
    assert a._integrate([0.0] * 5, 0.0, ALL, +1) == 0.3
    return a


def _pressing(a, F):
    """``a`` after its force balance's step of a sample with p_A A_A - p_B A_B = F."""
    a.force.F_now = F
    return a


def test_the_soft_sensor_stays_at_the_stop_until_the_force_turns():
    a = _after_contact(0.0, 150.0)
    for F in (15e3, 10e3, 5e3, 1e3):  # the pressures swing, the models integrate their error
        assert _pressing(a, F)._integrate([-3e-5] * 5, -3e-5, ALL, 0) == 0.3
        assert a.y_hat_sigma == pytest.approx(5e-5, rel=1e-3)
    assert _pressing(a, -200.0)._integrate([-3e-5] * 5, -3e-5, ALL, 0) == pytest.approx(0.3 - 3e-5)
    assert _pressing(a, 15e3)._integrate([-3e-5] * 5, -3e-5, ALL, 0) == pytest.approx(0.3 - 6e-5)  # no second pin


def test_a_wrong_load_estimate_costs_no_motion_beyond_d_pin():
    # the balance thinks a load of -5 kN pulls out; the real piston leaves at F = 0 and moves
    a = _after_contact(-5e3, 150.0)
    n = int(D_PIN / 1e-4) + 1
    ys = [_pressing(a, -100.0)._integrate([-1e-4] * 5, -1e-4, ALL, 0) for _ in range(n + 3)]
    assert ys[n - 2] == 0.3 and ys[n - 1] == pytest.approx(0.3 - n * 1e-4)  # every increment counted
    assert ys[-1] == pytest.approx(0.3 - (n + 3) * 1e-4)


def test_no_pin_without_the_force_balance():
    a = _after_contact(0.0, 150.0)
    a.force.ready = False
    assert _pressing(a, 15e3)._integrate([-3e-5] * 5, -3e-5, ALL, 0) == pytest.approx(0.3 - 3e-5)


@pytest.mark.parametrize(
    "since_switch, ready, since_contact, since_end, armed",
    [
        (N_ARM + 1, True, 401, 401, True),
        (N_ARM, True, 401, 401, False),  # windows not yet filled after the switch
        (N_ARM + 1, False, 401, 401, False),  # no force balance to judge r_F by
        (N_ARM + 1, True, 400, 401, False),  # a held contact within two windows
        (N_ARM + 1, True, 401, 400, False),  # y_hat near a stop within two windows: an impact
    ],
)
def test_second_level_armed_clear_of_the_stops(since_switch, ready, since_contact, since_end, armed):
    assert models_armed(since_switch, ready, since_contact, since_end, 200) is armed
    # a dead or frozen reading is diagnosed at a stop too, as soon as the windows are filled
    assert second_armed(since_switch) is (since_switch > N_ARM)


def test_a_model_follows_the_fusion_where_it_is_not_healthy():
    # r_5 reads p_A only while retracting: after a p_A fault it counts while extending and must not
    # bring the retractions' (faulty) travel with it
    pos = [0.0] * 5
    advance(pos, [1.0, 2.0, 3.0, 4.0, 5.0], 3.5, frozenset({2, 3}))  # retracting: models 2, 3
    assert pos == [3.5, 3.5, 3.0, 4.0, 3.5]
    advance(pos, [0.0, 0.0, 1.0, 1.0, 1.0], 1.0, frozenset({2, 3, 4}))  # extending: 2, 3, 4
    assert pos == [4.5, 4.5, 4.0, 5.0, 4.5]
    # all healthy: each its own increment (the fused one unused)
    advance(pos, [1.0] * 5, 99.0, ALL)
    assert pos == [5.5, 5.5, 5.0, 6.0, 5.5]
