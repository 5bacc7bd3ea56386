"""Physical model of the hydraulic servo axis (paper, section 2).

Plain-float functions, one per equation; the estimator and the parity
equations build their regressors from :func:`valve_regressor` and
:func:`ssqrt`. Sign conventions (all flows in m3/s, positive *into* the
chamber; pressures in Pa, gauge, tank pressure ``p_T`` = 0 unless given):

* Valve flow coefficient ``b_V(y_V)`` (eq. 2): a cubic in ``y_V`` with one
  branch per spool direction; ``b_V`` has the sign of ``y_V`` (about
  ``a_1 y_V``), so the same polynomial form serves both edges of a chamber.
* Chamber A (eq. 1): ``y_V > 0`` opens P->A, ``Vdot_A = b_V ssqrt(p_sup - p_A)``;
  ``y_V < 0`` opens A->T, ``Vdot_A = b_V ssqrt(p_A - p_T)`` (``b_V < 0``:
  an outflow). ``ssqrt(x) = sqrt(|x|) sign(x)`` as in the paper.
* Chamber B (the analogous model): ``y_V > 0`` opens B->T,
  ``Vdot_B = -b_V ssqrt(p_B - p_T)``; ``y_V < 0`` opens P->B,
  ``Vdot_B = -b_V ssqrt(p_sup - p_B)``.

Chamber A flow balance. Conservation of the oil volume of chamber A, with the
piston moving at ``ydot`` (positive: extending, chamber A grows), the laminar
leakage ``G_AB (p_A - p_B)`` leaving A towards B, and the compressibility of
the oil in ``V_A = V_0A + A_A y``:

    Vdot_A = A_A ydot + G_AB (p_A - p_B) + kappa_A V_A pdot_A,   kappa_A = 1/E_0A

The paper's eq. (3) prints the two last terms with a minus sign; its eq. (4)
(solved for ydot) and eq. (10) (the estimation equation) carry the signs of
the balance above, which is the physically right one (an inflow that is not
displacing the piston either leaks to B or compresses the oil). So eq. (4) is

    ydot = (Vdot_A - G_AB (p_A - p_B) - kappa_A V_A pdot_A) / A_A

and for chamber B (``V_B = V_0B + A_B (stroke - y)``, leakage entering B):

    Vdot_B + G_AB (p_A - p_B) = -A_B ydot + kappa_B V_B pdot_B
    ydot = (-Vdot_B - G_AB (p_A - p_B) + kappa_B V_B pdot_B) / A_B
"""

from collections.abc import Sequence
from math import sqrt


def ssqrt(x: float) -> float:
    """Signed square root sqrt(|x|) sign(x) of eq. (1)."""
    return sqrt(x) if x >= 0.0 else -sqrt(-x)


def b_V(a: Sequence[float], y_V: float) -> float:
    """Valve flow coefficient, eq. (2): a[0] + a[1] y_V + a[2] y_V^2 + a[3] y_V^3 (one branch)."""
    return a[0] + y_V * (a[1] + y_V * (a[2] + y_V * a[3]))


def flow_A(
    y_V: float, p_sup: float, p_A: float, a_pos: Sequence[float], a_neg: Sequence[float], p_T: float = 0.0
) -> float:
    """Valve flow into chamber A, eq. (1) with eq. (2); ``p_sup`` is p_S (or p_P)."""
    if y_V > 0.0:
        return b_V(a_pos, y_V) * ssqrt(p_sup - p_A)
    if y_V < 0.0:
        return b_V(a_neg, y_V) * ssqrt(p_A - p_T)
    return 0.0


def flow_B(
    y_V: float, p_sup: float, p_B: float, a_pos: Sequence[float], a_neg: Sequence[float], p_T: float = 0.0
) -> float:
    """Valve flow into chamber B (B->T for y_V > 0, P->B for y_V < 0)."""
    if y_V > 0.0:
        return -b_V(a_pos, y_V) * ssqrt(p_B - p_T)
    if y_V < 0.0:
        return -b_V(a_neg, y_V) * ssqrt(p_sup - p_B)
    return 0.0


def velocity_A(
    Vdot_A: float, p_A: float, p_B: float, pdot_A: float, y: float, G_AB: float, kappa_A: float, A_A: float, V_0A: float
) -> float:
    """Piston velocity from the chamber A flow balance, eq. (4)."""
    return (Vdot_A - G_AB * (p_A - p_B) - kappa_A * (V_0A + A_A * y) * pdot_A) / A_A


def velocity_B(
    Vdot_B: float,
    p_A: float,
    p_B: float,
    pdot_B: float,
    y: float,
    G_AB: float,
    kappa_B: float,
    A_B: float,
    V_0B: float,
    stroke: float,
) -> float:
    """Piston velocity from the chamber B flow balance (the analogue of eq. 4)."""
    return (-Vdot_B - G_AB * (p_A - p_B) + kappa_B * (V_0B + A_B * (stroke - y)) * pdot_B) / A_B


def flow_tank_edge(
    y_V: float, p_A: float, p_B: float, a_pos: Sequence[float], a_neg: Sequence[float], p_T: float = 0.0
) -> tuple[str, float]:
    """The valve flow of the model of r_5, which needs no supply pressure.

    It uses the tank edge that is open: for ``y_V > 0`` the flow B->T
    (``b_V sqrt(p_B - p_T)``, returned as the flow *into B*, negative), for
    ``y_V < 0`` the flow A->T (``b_V sqrt(p_A - p_T)`` with ``b_V < 0``, the
    flow into A, negative). Returns ``(chamber, Vdot)`` with chamber "B" or "A".

    Check against Table 1 (column r_5): +dp_A raises the modelled A->T outflow
    while retracting, the model retracts faster, y - yhat_5 > 0: "+"; +dp_B
    raises the modelled B->T outflow while extending, the model extends faster:
    "-"; p_P, p_S and a supply congestion do not enter: "0"; a return-line
    congestion (tank pressure above the assumed p_T) makes both tank edges pass
    less than modelled: "+" while retracting (and "-" while extending). These
    are the paper's r_5 signs, so this is the paper's fifth model.
    """
    if y_V > 0.0:
        return "B", -b_V(a_pos, y_V) * ssqrt(p_B - p_T)
    if y_V < 0.0:
        return "A", b_V(a_neg, y_V) * ssqrt(p_A - p_T)
    return "A", 0.0


def valve_regressor(g: float, x: float) -> tuple[float, float, float, float]:
    """The four valve columns of eqs. (10)/(11): g, g x, g x^2, g x^3 (g: signed sqrt of the edge drop)."""
    gx = g * x
    gxx = gx * x
    return g, gx, gxx, gxx * x


def regressor_A(
    y_V: float, p_S: float, p_A: float, p_B: float, pdot_A: float, y: float, V_0A: float, A_A: float, p_T: float = 0.0
) -> list[float]:
    """Regressor psi of eq. (10) (y_V > 0) or eq. (11) (y_V < 0), with A_A ydot = psi^T theta.

    theta = (a_0, a_1, a_2, a_3, G_AB, kappa_A) of the branch of ``y_V``.
    """
    g = ssqrt(p_S - p_A) if y_V > 0.0 else ssqrt(p_A - p_T)
    c0, c1, c2, c3 = valve_regressor(g, y_V)
    return [c0, c1, c2, c3, -(p_A - p_B), -(V_0A + A_A * y) * pdot_A]
