"""The plant's true valve flow characteristic, for checking an estimate of it.

The paper (eq. 1) models the flow into chamber A as
``Vdot_A = b_V(y_V) sqrt(|dp|) sign(dp)``, with ``dp = p_S - p_A`` for
``y_V > 0`` (P->A edge) and ``dp = p_A`` (A to tank) for ``y_V < 0``, so
``b_V < 0`` on the negative branch.  This module evaluates the formula of
``model.c`` (``edge_coefficient``) for both branches; the FMU outputs the same
value at every instant as ``b_VA_true`` / ``b_VB_true`` (tests/test_plant.py
checks that they agree).

What the plant has beyond this coefficient (so an estimator fitted to eq. 1
and 2 will not reproduce the plant exactly): the laminar transition below
``dp_lam``, the clearance leakage ``G_V_leak`` per edge (scaled with 1/viscosity),
the supply line and fitting between p_S/p_P and the edge, the return line
between the edge and the tank.  The turbulent coefficient itself does not
depend on temperature (sharp-edged orifice, constant density).

Usage (no installation needed, import by path or run as a script)::

    from valve_curve import b_VA, load_params
    p = load_params()                  # start values of the modelDescription.xml beside this file
    b = b_VA(np.linspace(-1e-3, 1e-3, 201), p)
"""

from __future__ import annotations

import math
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

XML = Path(__file__).resolve().parent / "modelDescription.xml"
SMOOTH_EPS = 2e-3  # as in model.c


def load_params(xml: Path | str = XML, **overrides) -> dict:
    """Start values of every Real/Integer variable of the plant's modelDescription."""
    root = ET.parse(xml).getroot()
    p = {}
    for sv in root.iter("ScalarVariable"):
        for typ in ("Real", "Integer"):
            el = sv.find(typ)
            if el is not None and el.get("start") is not None:
                p[sv.get("name")] = (int if typ == "Integer" else float)(el.get("start"))
    p.update(overrides)
    return p


def edge_coefficient(x, p: dict):
    """Turbulent flow coefficient [m3/(s Pa^0.5)] of one edge at opening ``x`` [m]
    (spool position in the edge's opening direction)."""
    x = np.asarray(x, dtype=float)
    k_V = p["Q_V_nom"] / math.sqrt(p["dp_V_nom"])
    s = (x - p["x_overlap"]) / (p["y_V_max"] - p["x_overlap"])
    sp = 0.5 * (s + np.sqrt(s * s + SMOOTH_EPS**2))
    sp = np.minimum(sp, 1.0)
    return k_V * sp * (p["c_lin"] + (1.0 - p["c_lin"]) * np.sqrt(sp))


def b_VA(y_V, p: dict | None = None):
    """b_V of chamber A (paper eq. 1): P->A edge for y_V >= 0, minus the A->T edge for y_V < 0."""
    p = p or load_params()
    y_V = np.asarray(y_V, dtype=float)
    return np.where(y_V >= 0.0, edge_coefficient(y_V, p), -edge_coefficient(-y_V, p))


def b_VB(y_V, p: dict | None = None):
    """Same for chamber B: P->B edge for y_V < 0, minus the B->T edge for y_V >= 0."""
    p = p or load_params()
    y_V = np.asarray(y_V, dtype=float)
    k = p["k_VB"]
    return np.where(y_V < 0.0, k * edge_coefficient(-y_V, p), -k * edge_coefficient(y_V, p))


if __name__ == "__main__":  # pragma: no cover
    params = load_params()
    for yv in np.linspace(-1e-3, 1e-3, 11):
        print(f"y_V = {yv * 1e3:+.2f} mm  b_VA = {float(b_VA(yv, params)):+.4e}  b_VB = {float(b_VB(yv, params)):+.4e}")
