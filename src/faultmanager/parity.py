"""The five parity equations r_i = y - yhat_i, eqs. (5)-(9), in a bounded output-error form.

Models (each a flow balance solved for the velocity, eq. 4 and its chamber-B
analogue, see :mod:`faultmanager.model`), by the open valve edge:

==== ============================ ============================ ==============
r_i  y_V > 0 (extending)          y_V < 0 (retracting)          sensors
==== ============================ ============================ ==============
r_1  chamber A, edge P->A, p_P    chamber A, edge A->T          p_P p_A p_B
r_2  chamber A, edge P->A, p_S    chamber A, edge A->T          p_S p_A p_B
r_3  chamber B, edge B->T         chamber B, edge P->B, p_P     p_P p_A p_B
r_4  chamber B, edge B->T         chamber B, edge P->B, p_S     p_S p_A p_B
r_5  chamber B, edge B->T         chamber A, edge A->T          p_A p_B
==== ============================ ============================ ==============

(all with T_P, through the temperature-dependent parameters, and y_V.) So
while extending r_3 = r_4 = r_5 share one model, and while retracting
r_1 = r_2 = r_5: a supply-side sensor (p_P, p_S) can only show on the
chamber that the supply edge feeds, i.e. on r_1 / r_2 while extending and on
r_3 / r_4 while retracting (docs/core.md).

Bounded residuals. Integrating yhat_i open loop from t = 0 would accumulate
every model error and drift without bound (an output-error model of an
integrating plant has no restoring force), so fault-free residuals could not
be held below a threshold for long. Instead each yhat_i restarts from the
measured position W samples back:

    r_i(k) = y(k) - [ y(k - W) + sum_{m=k-W+1}^{k} dyhat_i(m) ]

with the per-sample model increment (linear in the parameters theta_i)

    dyhat_i(m) = (f_i(m) + f_i(m-1)) / 2 + theta_kappa (-/+) V (p(m) - p(m-1))
                 + theta_air (-/+) V (1/p_abs(m-1) - 1/p_abs(m))
    f_i(m)     = T_0 sum_j theta_ij y_V^j g(m)  (valve, eq. 1/2)
               + theta_G T_0 (-(p_A - p_B))      (leakage)

(trapezoidal rule for the flows between the samples m-1 and m).

The compressibility term integrates exactly (sum of kappa V pdot T_0 is
kappa V times the pressure change), so no derivative of a noisy pressure is
needed. Fault-free, r_i is the model error over at most W T_0 seconds:
bounded. A sensor offset on p_* gives a constant bias of dyhat, hence r_i
= W T_0 times that bias; an offset step on y shows at once with its full
size in all five residuals (y(k) is offset, y(k - W) is not yet) and
vanishes after W samples — long enough to detect and diagnose it.

Thresholds (fuzzy.py) adapt to the motion: thr_i = c0_i + c1_i D(k), with
D(k) the distance the model travels within the window (sum of |dyhat_2|):
the errors of a flow model, and the effect of an offset of a pressure sensor
too, grow with the flow that passed, while noise sets the floor c0.

The valve polynomial is evaluated in the opening beyond the spool overlap,
``x = sign(y_V) max(|y_V| - x0, 0)`` (x0 found at commissioning, 0 = the
paper's polynomial in y_V itself), clamped where the ports are fully open
(|y_V| = y_V_max): a cubic in y_V cannot follow the kink at the overlap, and
near null its error dominated the fault-free residuals.

Edge flow: the turbulent orifice law sqrt(dp) of the paper, or, with a commissioned
transition pressure dp_lam > 0, ``dp / (dp^2 + dp_lam^2)^(1/4)``: the same for
dp >> dp_lam, laminar (proportional to dp) near zero. Below a few dp_lam the
pure square root over-predicts the flow (2.6 % at 3 dp_lam): a pulling load
that leaves an inlet edge 3-4 bar of drop raised the long window's residuals
above their thresholds in the envelope campaign; fitted, it does not.

Compressibility: besides the liquid's kappa (eq. 4) an isothermal entrained-air
term alpha p_atm / p_abs^2, which dominates below about 20 bar (DOMAIN.md:
0.5 % air halves the bulk modulus at 5 bar); both integrate exactly.

Parameters: for each residual 14 values, (a_0..a_3, theta_G, theta_kappa, theta_air) of
the y_V > 0 branch and the same of the y_V < 0 branch, already divided by the
chamber's area; sets at several fluid temperatures from commissioning
(servoaxis commission; its array form in servoaxis.design.parity_fit), linearly interpolated in
T_P (clamped at the ends).
"""

import json
import os
from collections.abc import Sequence
from math import sqrt

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from typing import Any

    from .params import Params

N_RES = 5
N_THETA = 14
N_BRANCH = 7
P_ATM = 1.01325e5


def opening(y_V: float, x0: float, y_V_max: float) -> float:
    """x = sign(y_V) max(|y_V| - x0, 0), clamped at the full opening y_V_max - x0: the argument of
    the valve polynomial (module docstring; ParityBank.step writes it out)."""
    xm = y_V_max - x0
    if y_V > 0.0:
        x = y_V - x0
        return 0.0 if x < 0.0 else (xm if x > xm else x)
    x = y_V + x0
    return 0.0 if x > 0.0 else (-xm if x < -xm else x)


# chamber of each residual per branch: "A" or "B"; supply of the P edge: "P" (p_P) or "S" (p_S)
CHAMBER_POS = ("A", "A", "B", "B", "B")
CHAMBER_NEG = ("A", "A", "B", "B", "A")
SUPPLY = ("P", "S", "P", "S", None)


def _ssqrt(x: float) -> float:
    return sqrt(x) if x >= 0.0 else -sqrt(-x)


def nominal_theta(params: "Params") -> list[list[float]]:
    """Parity parameters from nominal data (linear valve, rated flow; no commissioning)."""
    p = params
    a1 = 32.0 / 60000.0 / sqrt(10e5) / p.y_V_max  # b_V = a1 y_V
    kappa = 1.0 / 1.4e9
    thetas = []
    for i in range(N_RES):
        th = []
        for ch in (CHAMBER_POS[i], CHAMBER_NEG[i]):
            A = p.A_A if ch == "A" else p.A_B
            th += [0.0, a1 / A, 0.0, 0.0, 0.0, kappa / A, 0.0]
        thetas.append(th)
    return thetas


def inv_abs(p_gauge: float) -> float:
    """1 / absolute pressure (bounded below at 0.1 bar absolute)."""
    pa = p_gauge + P_ATM
    return 1.0 / (pa if pa > 1e4 else 1e4)


class ParitySet:
    """Temperature-dependent parameter sets, interpolated in T_P: through the three nearest sets by
    the Lagrange quadratic (linearly with two; held at the ends outside their range).

    The parameters follow the fluid's viscosity and bulk modulus, which change with T_P far from
    linearly (viscosity about exponentially), and the straight line between two sets misses that
    curvature most midway: commissioned at 20/40/60 degC, r_5 reached 1.02 x its threshold at 30 degC
    on steps (0.63 at 20, 0.73 at 40) and false-alarmed twice in the full campaign's 30 degC runs;
    through the three sets 0.83 at 30 degC, and the largest |r|/threshold over 12 unseen trajectories
    at 30 degC fell from 0.99 to 0.81 (docs/core.md, "Residuals and thresholds")."""

    def __init__(self, temperatures: Sequence[float], thetas: Sequence[Sequence[Sequence[float]]]) -> None:
        # thetas[t][i] = 12 floats of residual i at temperatures[t]
        order = sorted(range(len(temperatures)), key=lambda t: temperatures[t])
        self.T = [float(temperatures[t]) for t in order]
        self.thetas = [[[float(v) for v in thetas[t][i]] for i in range(N_RES)] for t in order]

    def at(self, T_P: float) -> list[list[float]]:
        T = self.T
        if len(T) == 1 or T_P <= T[0]:
            return [list(th) for th in self.thetas[0]]
        if T_P >= T[-1]:
            return [list(th) for th in self.thetas[-1]]
        j = 1
        while T[j] < T_P:
            j += 1
        if len(T) == 2:
            w = (T_P - T[0]) / (T[1] - T[0])
            lo, hi = self.thetas[0], self.thetas[1]
            om = 1.0 - w
            return [[om * a + w * b for a, b in zip(lo[i], hi[i])] for i in range(N_RES)]
        # the three sets T[k-1..k+1] with T[j-1] < T_P <= T[j]: the next set above (the one below in the
        # top interval). The triple changes only at a set's own temperature, which both triples
        # reproduce exactly, so theta(T_P) is continuous
        k = min(j, len(T) - 2)
        t0, t1, t2 = T[k - 1], T[k], T[k + 1]
        l0 = (T_P - t1) * (T_P - t2) / ((t0 - t1) * (t0 - t2))
        l1 = (T_P - t0) * (T_P - t2) / ((t1 - t0) * (t1 - t2))
        l2 = (T_P - t0) * (T_P - t1) / ((t2 - t0) * (t2 - t1))
        a0, a1, a2 = self.thetas[k - 1], self.thetas[k], self.thetas[k + 1]
        return [[l0 * x + l1 * y + l2 * z for x, y, z in zip(a0[i], a1[i], a2[i])] for i in range(N_RES)]


def load_commissioning(path: str | os.PathLike[str]) -> "dict[str, Any]":
    """Read a commissioning file; returns the dict (written by servoaxis commission)."""
    with open(path) as f:
        data: dict[str, Any] = json.load(f)
    return data


class ParityBank:
    """The five windowed residuals, updated once per sample."""

    def __init__(
        self, params: "Params", parity_set: ParitySet, T_step: float = 0.05, overlap: float = 0.0, dp_lam: float = 0.0
    ) -> None:
        self.p = params
        self.x0 = float(overlap)
        self.dp_lam = float(dp_lam)
        self.lam2 = self.dp_lam * self.dp_lam  # 0: the pure square root (the paper's law)
        self.W = int(params.W)
        if self.W < 1:
            raise ValueError("W must be >= 1")
        self.set = parity_set
        self.T_step = T_step
        self.T_used: float | None = None
        # theta, yring, prev (and yringL) are None only until the first step() sets them, before
        # anything reads them: declared with the type they have from then on (the type: ignores;
        # mypy cannot follow step's tests of T_used and ``first``)
        self.theta: list[list[float]] = None  # type: ignore[assignment]  # the parameter set at T_used
        # the temperature that selects the parameter set: T_P low-passed (time constant tau_T)
        tau = float(getattr(params, "tau_T", 0.0) or 0.0)
        self.a_T = params.T_0 / (tau + params.T_0)
        self.T_f: float | None = None
        self.inc = [[0.0] * self.W for _ in range(N_RES)]  # ring of increments
        self.sums = [0.0] * N_RES
        self.yring: list[float] = None  # type: ignore[assignment]  # y of the last W samples
        self.k = 0
        # (p_A, p_B, 1/p_abs of A, 1/p_abs of B) of the last sample
        self.prev: tuple[float, float, float, float] = None  # type: ignore[assignment]
        self.f_prev = [0.0] * N_RES  # flow part of the last increment
        self.r = [0.0] * N_RES
        self.dring = [0.0] * self.W  # |dyhat_2| per sample
        self.D = 0.0  # distance travelled in the window
        # the long window (W_long samples, 0: none): the same bounded output-error form restarting
        # from y(k - W_long). O(1) per sample: rings of the cumulative sums of the increments (and of
        # |dyhat_2|), the window sum is the difference of two of them (round-off: the W_long additions
        # in between, ~1e-13 m)
        self.WL = int(getattr(params, "W_long", 0) or 0)
        self.rL = [0.0] * N_RES
        self.DL = 0.0
        if self.WL:
            self.cum = [0.0] * N_RES  # cumulative increments since the start
            self.cumring = [[0.0] * self.WL for _ in range(N_RES)]
            self.cumD = 0.0
            self.cumDring = [0.0] * self.WL
            self.yringL: list[float] = None  # type: ignore[assignment]  # y of the last W_long samples

    def step(self, p_S: float, p_P: float, p_A: float, p_B: float, T_P: float, y_V: float, y: float) -> list[float]:
        """One sample; returns r (the list :attr:`r`, updated in place).

        A written-out hot path (the regressor columns and the window sums inlined):
        pinned against the vectorised window by
        tests/test_core_parity.py::test_hot_path_equals_vectorised_window and
        ::test_long_window_equals_vectorised_window_and_travel."""
        T_f = self.T_f
        T_f = T_P if T_f is None or self.a_T == 1.0 else T_f + self.a_T * (T_P - T_f)
        self.T_f = T_f
        T_used = self.T_used
        if T_used is None or abs(T_f - T_used) > self.T_step:
            self.theta = self.set.at(T_f)
            self.T_used = T_f
        W = self.W
        prev = self.prev
        first = prev is None
        # inv_abs, inlined
        pa = p_A + P_ATM
        qa = 1.0 / (pa if pa > 1e4 else 1e4)
        pa = p_B + P_ATM
        qb = 1.0 / (pa if pa > 1e4 else 1e4)
        if first:
            prev = (p_A, p_B, qa, qb)
            self.yring = [y] * W
            if self.WL:
                self.yringL = [y] * self.WL
        self.prev = (p_A, p_B, qa, qb)
        # the regressor columns (servoaxis.design.parity_fit.regressors has them as arrays), written out:
        # the same operations on the distinct edges
        p = self.p
        T0 = p.T_0
        x0 = self.x0
        leak = -T0 * (p_A - p_B)
        V_A = p.V_0A + p.A_A * y
        V_B = p.V_0B + p.A_B * (p.stroke - y)
        cA = -V_A * (p_A - prev[0])
        cB = V_B * (p_B - prev[1])
        qA = -V_A * (prev[2] - qa)
        qB = V_B * (prev[3] - qb)
        ym = p.y_V_max - x0
        if y_V > 0.0:
            x = y_V - x0
            x = 0.0 if x < 0.0 else (ym if x > ym else x)
        else:
            x = y_V + x0
            x = 0.0 if x > 0.0 else (-ym if x < -ym else x)
        x2 = x * x
        x3 = x2 * x
        # g: the valve edge's flow factor of each residual; c, q: its chamber's compressibility columns
        lam2 = self.lam2
        if y_V > 0.0:
            off = 0
            d = p_P - p_A
            g0 = ((sqrt(d) if d >= 0.0 else -sqrt(-d)) if lam2 == 0.0 else d / sqrt(sqrt(d * d + lam2))) * T0
            d = p_S - p_A
            g1 = ((sqrt(d) if d >= 0.0 else -sqrt(-d)) if lam2 == 0.0 else d / sqrt(sqrt(d * d + lam2))) * T0
            d = p_B - p.p_T
            g2 = g3 = g4 = ((sqrt(d) if d >= 0.0 else -sqrt(-d)) if lam2 == 0.0 else d / sqrt(sqrt(d * d + lam2))) * T0
            c0 = c1 = cA
            q0 = q1 = qA
            c2 = c3 = c4 = cB
            q2 = q3 = q4 = qB
        elif y_V < 0.0:
            # mirrors the y_V > 0 branch above deliberately (the other edges, the other branch's
            # coefficients): the symmetric pos/neg formulas read better written out on this hot path
            off = N_BRANCH
            d = p_A - p.p_T
            g0 = g1 = g4 = ((sqrt(d) if d >= 0.0 else -sqrt(-d)) if lam2 == 0.0 else d / sqrt(sqrt(d * d + lam2))) * T0
            d = p_P - p_B
            g2 = ((sqrt(d) if d >= 0.0 else -sqrt(-d)) if lam2 == 0.0 else d / sqrt(sqrt(d * d + lam2))) * T0
            d = p_S - p_B
            g3 = ((sqrt(d) if d >= 0.0 else -sqrt(-d)) if lam2 == 0.0 else d / sqrt(sqrt(d * d + lam2))) * T0
            c0 = c1 = c4 = cA
            q0 = q1 = q4 = qA
            c2 = c3 = cB
            q2 = q3 = qB
        else:
            off = 0
            g0 = g1 = g2 = g3 = g4 = 0.0
            c0 = c1 = cA
            q0 = q1 = qA
            c2 = c3 = c4 = cB
            q2 = q3 = q4 = qB
        e = off + N_BRANCH
        # the five residuals' model terms, one block each, deliberately written out (no loop over
        # the residuals on this hot path; pinned as the docstring says)
        th0, th1, th2, th3, th4 = self.theta
        a0, a1, a2, a3, aG, aK, aQ = th0[off:e]
        f0 = a0 * g0 + a1 * (g0 * x) + a2 * (g0 * x2) + a3 * (g0 * x3) + aG * leak
        k0 = aK * c0
        l0 = aQ * q0
        a0, a1, a2, a3, aG, aK, aQ = th1[off:e]
        f1 = a0 * g1 + a1 * (g1 * x) + a2 * (g1 * x2) + a3 * (g1 * x3) + aG * leak
        k1 = aK * c1
        l1 = aQ * q1
        a0, a1, a2, a3, aG, aK, aQ = th2[off:e]
        f2 = a0 * g2 + a1 * (g2 * x) + a2 * (g2 * x2) + a3 * (g2 * x3) + aG * leak
        k2 = aK * c2
        l2 = aQ * q2
        a0, a1, a2, a3, aG, aK, aQ = th3[off:e]
        f3 = a0 * g3 + a1 * (g3 * x) + a2 * (g3 * x2) + a3 * (g3 * x3) + aG * leak
        k3 = aK * c3
        l3 = aQ * q3
        a0, a1, a2, a3, aG, aK, aQ = th4[off:e]
        f4 = a0 * g4 + a1 * (g4 * x) + a2 * (g4 * x2) + a3 * (g4 * x3) + aG * leak
        k4 = aK * c4
        l4 = aQ * q4
        f_prev = self.f_prev
        if first:
            dy0 = dy1 = dy2 = dy3 = dy4 = 0.0
        else:
            fp0, fp1, fp2, fp3, fp4 = f_prev
            dy0 = 0.5 * (f0 + fp0) + k0 + l0
            dy1 = 0.5 * (f1 + fp1) + k1 + l1
            dy2 = 0.5 * (f2 + fp2) + k2 + l2
            dy3 = 0.5 * (f3 + fp3) + k3 + l3
            dy4 = 0.5 * (f4 + fp4) + k4 + l4
        f_prev[:] = (f0, f1, f2, f3, f4)
        j = self.k % W
        self.k += 1
        yring = self.yring
        y_old = yring[j]  # y(k - W)
        yring[j] = y
        dy_old = y - y_old
        sums = self.sums
        inc = self.inc
        r = self.r
        if j == W - 1:  # no round-off accumulates in the running sum
            for i, dy in ((0, dy0), (1, dy1), (2, dy2), (3, dy3), (4, dy4)):
                ring = inc[i]
                ring[j] = dy
                s = 0.0
                for v in ring:
                    s += v
                sums[i] = s
                r[i] = dy_old - s
        else:
            r0, r1, r2, r3, r4 = inc
            s0, s1, s2, s3, s4 = sums
            s0 = s0 - r0[j] + dy0
            r0[j] = dy0
            s1 = s1 - r1[j] + dy1
            r1[j] = dy1
            s2 = s2 - r2[j] + dy2
            r2[j] = dy2
            s3 = s3 - r3[j] + dy3
            r3[j] = dy3
            s4 = s4 - r4[j] + dy4
            r4[j] = dy4
            sums[:] = (s0, s1, s2, s3, s4)
            r[:] = (dy_old - s0, dy_old - s1, dy_old - s2, dy_old - s3, dy_old - s4)
        # the travel of the model of r_2 in the window
        a = dy1 if dy1 >= 0.0 else -dy1
        dr = self.dring
        if j == W - 1:
            dr[j] = a
            D = 0.0
            for v in dr:
                D += v
        else:
            D = self.D - dr[j] + a
            dr[j] = a
        self.D = D
        WL = self.WL
        if WL:
            jL = (self.k - 1) % WL
            yL = self.yringL[jL]  # y(k - W_long)
            self.yringL[jL] = y
            cum = self.cum
            rL = self.rL
            cr = self.cumring
            for i in range(N_RES):
                c = cum[i] + inc[i][j]
                cum[i] = c
                ring = cr[i]
                rL[i] = y - yL - (c - ring[jL])
                ring[jL] = c
            c = self.cumD + self.dring[j]
            self.cumD = c
            self.DL = c - self.cumDring[jL]
            self.cumDring[jL] = c
        return r
