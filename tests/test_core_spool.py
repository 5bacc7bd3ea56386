"""Spool residual: the exact discretisation of the valve drive, zero on its own response, an
offset of y_V seen at its size after one window, and the Manager's direct diagnosis."""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from faultmanager import Manager, Params
from faultmanager.classes import CODE, INDEX
from faultmanager.spool import SpoolResidual, discretise


def test_discretisation_equals_the_matrix_exponential_and_the_step_response():
    f_V, zeta, T_0 = 80.0, 0.7, 1e-3
    ad, bd = discretise(f_V, zeta, T_0)
    w = 2 * math.pi * f_V
    A = np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])
    assert np.allclose(ad, expm(A * T_0), rtol=1e-12, atol=1e-12)
    # unit step of the target from rest: y(t) = 1 - exp(-zeta w t) (cos(wd t) + zeta w / wd sin(wd t))
    wd = w * math.sqrt(1 - zeta**2)
    x = np.zeros(2)
    for k in range(1, 21):
        x = np.array(ad) @ x + np.array(bd)
        t = k * T_0
        ref = 1 - math.exp(-zeta * w * t) * (math.cos(wd * t) + zeta * w / wd * math.sin(wd * t))
        assert x[0] == pytest.approx(ref, abs=1e-12)


def _drive(p, u):
    """The spool's response to the commands u (what a healthy sensor reads, noise-free)."""
    ad, bd = discretise(p.f_V, p.zeta_V, p.T_0)
    x = np.zeros(2)
    y = []
    for k in range(len(u)):
        y.append(x[0])
        x = np.array(ad) @ x + np.array(bd) * p.y_V_max * max(-1.0, min(1.0, u[k]))
    return np.array(y)


def test_zero_on_the_drives_response_and_an_offset_at_its_size():
    p = Params()
    rng = np.random.default_rng(4)
    u = np.repeat(rng.uniform(-1.2, 1.2, size=40), 50)  # steps, some beyond saturation
    y_V = _drive(p, u)
    sp = SpoolResidual(p)
    for k in range(len(u)):
        assert sp.update(y_V[k], u[k - 1] if k else 0.0) == 0
        assert abs(sp.r) < 1e-12
    delta = 1e-5  # 1 % of y_V_max
    for _k in range(p.W):
        sp.update(y_V[-1] + delta, u[-1])
    assert sp.r == pytest.approx(delta, rel=1e-3) and sp.symptom == 1


def test_manager_diagnoses_a_spool_sensor_offset_directly_and_keeps_y():
    """The axis at rest, valve closed (u = 0); from sample 300 the spool sensor reads 20 um (still
    inside the overlap, so the flow models see nothing): y_V_offset_pos within the window."""
    m = Manager(Params(u_available=True))
    for k in range(400):
        m.step(80e5, 79e5, 40e5, 30e5, 313.15, 2e-5 if k >= 300 else 0.0, 0.15, 0.0)
        if k == 299:
            assert not m.fault_detected
    assert m.fault_class == CODE["y_V_offset_pos"] and not m.soft_sensor_active and m.y_C == 0.15
    assert m.degrees[INDEX["y_V_offset_pos"]] == 1.0 and m.symptom_V == 1 and m.r_V > 3e-6
    assert Manager(Params()).spool is None  # without u from the host: not evaluated
