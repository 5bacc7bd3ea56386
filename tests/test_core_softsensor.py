"""Soft sensor: eq. (13) shift register against a direct integration, eq. (12) integrator."""

import random

import pytest

from faultmanager.softsensor import SoftSensor


@pytest.mark.parametrize("d", [1, 5, 20, 37])
def test_initial_condition_matches_direct_integration(d):
    T0 = 1e-3
    rng = random.Random(d)
    s = SoftSensor(T0, d)
    ys, vs = [], []
    for k in range(500):
        y = 0.1 + 0.01 * rng.random()
        v = rng.uniform(-0.2, 0.2)
        out = s.step(y, v)
        ys.append(y)
        vs.append(v)
        if k >= d:
            direct = ys[k - d]
            for m in range(k - d, k):  # G_I(z) = T0/(z-1) started at y(k-d)
                direct = direct + T0 * vs[m]
            assert out == pytest.approx(direct, abs=1e-15)
            assert s.initial_condition() == pytest.approx(direct, abs=1e-15)


def test_integrates_after_switch_and_ignores_y():
    T0, d = 1e-3, 10
    s = SoftSensor(T0, d, stroke=0.3)
    for k in range(100):
        s.step(0.1 + 1e-4 * k, 0.1)
    y0 = s.y_hat
    s.switch()
    assert s.active
    outs = [s.step(99.0, 0.05) for _ in range(100)]  # faulty y is ignored
    assert outs[0] == pytest.approx(y0 + T0 * 0.1)
    assert outs[-1] == pytest.approx(y0 + T0 * 0.1 + 99 * T0 * 0.05)
    s.switch()  # permanent, idempotent
    assert s.active


def test_clipped_to_stroke():
    s = SoftSensor(1e-3, 2, stroke=0.3)
    for _ in range(5):
        s.step(0.299, 1.0)
    s.switch()
    for _ in range(100):
        s.step(0.0, 1.0)
    assert s.y_hat == 0.3


def test_hold_after_detection_takes_no_new_position():
    """From the sample after a detection, y_0 = y(k_det - d) + T_0 sum v(k_det - d .. k-1)."""
    T0, d, k_det = 1e-3, 5, 100
    s = SoftSensor(T0, d)
    ys, vs = [], []
    for k in range(200):
        y = 0.1 + 0.05 * k * T0 if k < k_det + 2 else 0.777  # y stuck (wrong) after the detection
        v = 0.05
        out = s.step(y, v, hold=k >= k_det)
        ys.append(y)
        vs.append(v)
        if k >= d:
            direct = ys[min(k, k_det) - d] + T0 * sum(vs[min(k, k_det) - d : k])
            assert out == pytest.approx(direct, abs=1e-12)
