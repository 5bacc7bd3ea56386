"""The physical model: signs of eqs. (1), (2), (4) and the chamber-B analogue."""

import math
import random

import pytest

from faultmanager import model
from faultmanager.params import Params

P = Params()
A_POS = [1e-8, 5.3e-4, 20.0, -1e4]
A_NEG = [-1e-8, 5.0e-4, -15.0, -1e4]


def test_ssqrt():
    assert model.ssqrt(4.0) == 2.0
    assert model.ssqrt(-9.0) == -3.0
    assert model.ssqrt(0.0) == 0.0


def test_valve_flow_signs():
    # extending: P->A inflow and B->T outflow; retracting: A->T outflow and P->B inflow
    assert model.flow_A(5e-4, 80e5, 30e5, A_POS, A_NEG) > 0.0
    assert model.flow_A(-5e-4, 80e5, 30e5, A_POS, A_NEG) < 0.0
    assert model.flow_B(5e-4, 80e5, 20e5, A_POS, A_NEG) < 0.0
    assert model.flow_B(-5e-4, 80e5, 20e5, A_POS, A_NEG) > 0.0
    # back flow if the chamber pressure exceeds the supply (eq. 1 keeps the sign)
    assert model.flow_A(5e-4, 80e5, 90e5, A_POS, A_NEG) < 0.0
    assert model.flow_A(0.0, 80e5, 30e5, A_POS, A_NEG) == 0.0
    # eq. 1: b_V sqrt(|dp|) sign(dp)
    q = model.flow_A(5e-4, 80e5, 30e5, A_POS, A_NEG)
    assert q == pytest.approx(model.b_V(A_POS, 5e-4) * math.sqrt(50e5))


def test_balance_recomposes_eq4():
    """eq. (4) inverts the flow balance Vdot_A = A_A ydot + G_AB dp + kappa V_A pdot_A."""
    rng = random.Random(0)
    for _ in range(100):
        ydot = rng.uniform(-0.3, 0.3)
        p_A, p_B = rng.uniform(0, 80e5), rng.uniform(0, 80e5)
        pdot = rng.uniform(-1e8, 1e8)
        y = rng.uniform(0, 0.3)
        G, kap = 3e-12, 1 / 1.2e9
        Vdot = P.A_A * ydot + G * (p_A - p_B) + kap * (P.V_0A + P.A_A * y) * pdot
        assert model.velocity_A(Vdot, p_A, p_B, pdot, y, G, kap, P.A_A, P.V_0A) == pytest.approx(ydot, abs=1e-12)
        VdotB = -P.A_B * ydot - G * (p_A - p_B) + kap * (P.V_0B + P.A_B * (P.stroke - y)) * pdot
        assert model.velocity_B(VdotB, p_A, p_B, pdot, y, G, kap, P.A_B, P.V_0B, P.stroke) == pytest.approx(
            ydot, abs=1e-12
        )


def test_regressor_is_eq10_and_eq11():
    for y_V, a in ((4e-4, A_POS), (-4e-4, A_NEG)):
        p_S, p_A, p_B, pdot, y = 80e5, 35e5, 25e5, 2e7, 0.1
        G, kap = 2e-12, 1 / 1.3e9
        psi = model.regressor_A(y_V, p_S, p_A, p_B, pdot, y, P.V_0A, P.A_A)
        theta = list(a) + [G, kap]
        lhs = sum(u * v for u, v in zip(psi, theta))
        Vdot = model.flow_A(y_V, p_S, p_A, A_POS, A_NEG)
        ydot = model.velocity_A(Vdot, p_A, p_B, pdot, y, G, kap, P.A_A, P.V_0A)
        assert lhs == pytest.approx(P.A_A * ydot, rel=1e-12)


def test_tank_edge_model_uses_the_open_tank_edge():
    ch, q = model.flow_tank_edge(5e-4, 30e5, 20e5, A_POS, A_NEG)
    assert ch == "B" and q == pytest.approx(-model.b_V(A_POS, 5e-4) * math.sqrt(20e5))
    ch, q = model.flow_tank_edge(-5e-4, 30e5, 20e5, A_POS, A_NEG)
    assert ch == "A" and q == pytest.approx(model.b_V(A_NEG, -5e-4) * math.sqrt(30e5)) and q < 0
    # Table 1, r_5: +dp_A (retracting) -> model retracts faster -> y - yhat > 0
    v0 = model.velocity_A(
        model.flow_tank_edge(-5e-4, 30e5, 20e5, A_POS, A_NEG)[1], 30e5, 20e5, 0, 0.1, 0, 0, P.A_A, P.V_0A
    )
    v1 = model.velocity_A(
        model.flow_tank_edge(-5e-4, 31.6e5, 20e5, A_POS, A_NEG)[1], 31.6e5, 20e5, 0, 0.1, 0, 0, P.A_A, P.V_0A
    )
    assert v1 < v0 < 0
    # +dp_B (extending) -> model extends faster -> y - yhat < 0
    w0 = model.velocity_B(
        model.flow_tank_edge(5e-4, 30e5, 20e5, A_POS, A_NEG)[1], 30e5, 20e5, 0, 0.1, 0, 0, P.A_B, P.V_0B, P.stroke
    )
    w1 = model.velocity_B(
        model.flow_tank_edge(5e-4, 30e5, 21.6e5, A_POS, A_NEG)[1], 30e5, 21.6e5, 0, 0.1, 0, 0, P.A_B, P.V_0B, P.stroke
    )
    assert w1 > w0 > 0
