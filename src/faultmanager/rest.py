"""The axis at rest: the soft sensor's models inside the spool's overlap (beyond the paper).

With the spool inside the commissioned overlap x0 (|y_V| <= x0) every parity model's
valve term is zero and what is left are its fitted leakage and compressibility terms.
Neither describes a closed valve: the fitted leakage coefficients stand for the models'
average error over motions (chamber A +0.5 mm/s, chamber B -0.7 mm/s at the same rest
point). And in closed loop the soft sensor's loop parks the spool wherever its model says
zero velocity, so the piston then moves at the plant's velocity *there*; what matters is
that the model's velocity crosses zero where the plant's does.

The plant at rest (trapezoid cycle, 1 s dwells): the pressures settle through the valve's
null leakage, and the piston creeps at ~0.4 mm/s (the null leakage fills chamber A) until
the healthy loop has moved the spool to the edge of the overlap (-15 ... -17 um), where the
A->T edge cracks open and stops it. So inside the band the models of each chamber are the
flow balance of a closed valve plus a correction that is a function of the spool position,

    chamber A:  A_A v = s_T [G_V,A (p_sup - 2 p_A) + G_AB,A (p_B - p_A)] - kappa_A V_A pdot_A + A_A c_A(y_V)
    chamber B:  A_B v = -s_T [G_V,B (p_sup - 2 p_B) + G_AB,B (p_A - p_B)] + kappa_B V_B pdot_B + A_B c_B(y_V)

(null leakage of the two edges of an overlapped valve and the internal leakage; DOMAIN.md
0.0016 l/(min bar) per edge for this valve class; s_T = nu_ref / nu(T_P) the laminar
scaling, Walther's equation of the project's ISO VG 46 oil; the compressibility and air
terms those of each parity model, :func:`rest_increments`), with c(y_V) = sum_j c_j phi_j on
the hat functions :data:`KNOTS` (fractions of x0). Both chambers' coefficients are fitted
before the first detection on windows of ``W`` consecutive in-band samples of the measured
position (y(k) - y(k - W) minus the compressibility increments, against the window sums of
T_0 times the regressors; a window enters only after the next one has passed without a
detection), by least squares whose ridge pulls G to zero and c towards a restoring slope
c_0(y_V) = :data:`K_PRIOR` y_V: where the data never put the spool the model moves away
from there, and the loop has no reason to park the spool there.

They apply once the spool has stayed in the band for :data:`N_REST` samples (a dwell, not a
reversal passing through), and learn from such samples only.

Measured on the trapezoid after the switch (one dwell each, 40 degC, the piston's motion in
the dwell / the model's): the parity models' own terms held the spool at +29 um, 14 um beyond
the plant's overlap, 4.4 mm/s of creep; compressibility alone with a slope towards the rest
position parked it at -28 ... -32 um in every other dwell (+2.7 mm each); the leakage model
with that slope at -29 um (-3 mm/s); the correction alone (ridge to zero) at +-20 ... 27 um
(2.2-2.6 mm/s), with the slope prior at -9 um (0.4 mm/s, -0.3 mm per dwell).
"""

from collections.abc import Sequence
from math import log10

from .parity import CHAMBER_NEG, CHAMBER_POS, N_BRANCH
from .velocity_models import N_MODELS, HatBasis, RidgeLS

#: knots of the rest correction, as fractions of the commissioned overlap x0
KNOTS = tuple(i / 10.0 for i in range(-10, 11))
#: slope of the rest correction's prior [1/s] (module docstring): 1 mm/s at 10 um of spool
K_PRIOR = 100.0
#: Walther's equation log10 log10(nu[cSt] + 0.7) = A - B log10(T[K]) of the oil (ISO VG 46, DOMAIN.md)
WALTHER_A = 9.32
WALTHER_B = 3.65
T_REF = 313.15
N_LEAK = 2
#: samples the spool must have stayed inside the band before the models of rest apply: the
#: reversals of a motion pass the band within ~40 ms (sine 0.5 Hz), where the parity models'
#: own compressibility terms describe the decelerating piston (with the models of rest from the
#: first in-band sample the sine's error after 290 s grew from 0.98 to 2.96 mm)
N_REST = 50
#: windows' worth of data (W samples at one knot, hat-weighted as VelocityCorrection.learned weighs
#: them) the models of rest need at a spool position before the second level may compare them
#: there. Fewer than the correction's N_LEARNED: they learn only in the dwells before the first
#: detection (a trapezoid cycle switched at 10 s leaves 2-3 windows at the knots its healthy loop
#: parks the spool at), and the spool noise splits each window between two knots. Where they have
#: none, each chamber's model is its prior plus fitted leakage and compressibility terms that
#: disagree: a dwell at -0.4 x0, where no window had been (60 degC, seed 1002), gave r_AB at
#: z = -1.12 on a healthy axis, against -0.46 ... -0.71 in the 11 seeds that parked at knots with data.
N_REST_LEARNED = 1.0

#: one chamber's regressor of a sample: (leak values, knot j, phi_j, phi_j+1)
_Row = tuple[tuple[float, float], int, float, float]
#: one finished window per chamber: (regressor, [target])
_Window = tuple[tuple[list[float], list[float]], tuple[list[float], list[float]]]


def viscosity(T: float, A: float = WALTHER_A, B: float = WALTHER_B) -> float:
    """Kinematic viscosity [cSt] at T [K] (Walther)."""
    return float(10.0 ** (10.0 ** (A - B * log10(T)))) - 0.7


def chambers_of(y_V: float) -> tuple[str, ...]:
    """The chamber ("A"/"B") of each model in the bank's branch of y_V (at null: CHAMBER_POS)."""
    return CHAMBER_NEG if y_V < 0.0 else CHAMBER_POS


def rest_increments(
    theta: Sequence[Sequence[float]],
    y_V: float,
    V_A: float,
    V_B: float,
    dp_A: float,
    dp_B: float,
    dq_A: float,
    dq_B: float,
    out: list[float],
) -> list[float]:
    """The increments of the five models from their compressibility terms alone.

    Chamber A: theta_kappa (-V_A dp_A) + theta_air (-V_A dq_A); chamber B: theta_kappa (V_B dp_B)
    + theta_air (V_B dq_B) (parity.py: dq = 1/p_abs(k-1) - 1/p_abs(k)). Into ``out``."""
    off = N_BRANCH if y_V < 0.0 else 0
    chambers = chambers_of(y_V)
    cA = -V_A * dp_A
    qA = -V_A * dq_A
    cB = V_B * dp_B
    qB = V_B * dq_B
    for i in range(N_MODELS):
        th = theta[i]
        if chambers[i] == "A":
            out[i] = th[off + 5] * cA + th[off + 6] * qA
        else:
            out[i] = th[off + 5] * cB + th[off + 6] * qB
    return out


def leak_regressors(
    p_sup: float, p_A: float, p_B: float, A_A: float, A_B: float, scale: float
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Regressors of the two chambers' closed-valve velocity (module docstring), times ``scale``
    (nu_ref / nu): chamber A (G_V,A, G_AB,A), chamber B (G_V,B, G_AB,B)."""
    return (
        ((p_sup - 2.0 * p_A) / A_A * scale, (p_B - p_A) / A_A * scale),
        (-(p_sup - 2.0 * p_B) / A_B * scale, -(p_A - p_B) / A_B * scale),
    )


class RestModel:
    """The closed-valve models of both chambers (module docstring): learn, freeze, apply."""

    def __init__(self, x0: float, A_A: float, A_B: float, T_0: float, W: int = 20, memory: float = 120.0) -> None:
        self.x0 = float(x0)
        self.A_A = float(A_A)
        self.A_B = float(A_B)
        self.T_0 = float(T_0)
        self.W = int(W)
        self.basis = HatBasis([k * self.x0 for k in KNOTS]) if self.x0 > 0.0 else None
        self.n = N_LEAK + len(KNOTS)
        lam = max(0.0, 1.0 - self.W * self.T_0 / float(memory)) if memory > 0.0 else 1.0
        groups = ((0, N_LEAK), (N_LEAK, self.n))  # leakage coefficients, knots
        self.ls = (RidgeLS(self.n, 1, lambda_=lam, groups=groups), RidgeLS(self.n, 1, lambda_=lam, groups=groups))
        self.nu_ref = viscosity(T_REF)
        self.frozen = self.basis is None
        self.theta = (self.prior(), self.prior())
        self.pending: _Window | None = None
        self._start(None)

    def prior(self) -> list[float]:
        """No leakage, the restoring slope c_0(y_V) = K_PRIOR y_V at the knots."""
        return [0.0] * N_LEAK + [K_PRIOR * k * self.x0 for k in KNOTS]

    def _start(self, y: float | None) -> None:
        self.y_start = y
        self.k = 0
        self.psi: tuple[list[float], list[float]] = ([0.0] * self.n, [0.0] * self.n)
        self.comp = [0.0, 0.0]

    def scale(self, T_P: float) -> float:
        """nu_ref / nu(T_P): the laminar coefficients at the fluid's temperature."""
        return self.nu_ref / viscosity(T_P)

    def _rows(self, y_V: float, p_sup: float, p_A: float, p_B: float, T_P: float) -> tuple[_Row, _Row]:
        """Per chamber: the (sparse) regressor of one sample as (leak values, knot j, phi_j, phi_j+1)."""
        lA, lB = leak_regressors(p_sup, p_A, p_B, self.A_A, self.A_B, self.scale(T_P))
        assert self.basis is not None  # rows are formed only while learning or applying (x0 > 0)
        j, a, b = self.basis.weights(y_V)
        return (lA, j, a, b), (lB, j, a, b)

    def learn(
        self,
        y: float,
        at_rest: bool,
        y_V: float = 0.0,
        p_sup: float = 0.0,
        p_A: float = 0.0,
        p_B: float = 0.0,
        T_P: float = T_REF,
        comp_A: float = 0.0,
        comp_B: float = 0.0,
        detected: bool = False,
    ) -> None:
        """One sample of the measured position before the freeze. ``at_rest``: the models of rest
        apply to this sample (else the window restarts); ``comp_A``/``comp_B``: this sample's
        compressibility increments of a chamber-A and a chamber-B model."""
        if self.frozen:
            return
        if detected:
            self.freeze()
            return
        if not at_rest or self.y_start is None:
            if at_rest or self.y_start is not None or self.k:
                self._start(y if at_rest else None)
            # else: moving with the window already empty (most samples): nothing to restart
            return
        T0 = self.T_0
        for c, (leak, j, a, b) in enumerate(self._rows(y_V, p_sup, p_A, p_B, T_P)):
            psi = self.psi[c]
            psi[0] += leak[0] * T0
            psi[1] += leak[1] * T0
            psi[N_LEAK + j] += a * T0
            psi[N_LEAK + j + 1] += b * T0
        self.comp[0] += comp_A
        self.comp[1] += comp_B
        self.k += 1
        if self.k < self.W:
            return
        dy = y - self.y_start
        window = ((self.psi[0], [dy - self.comp[0]]), (self.psi[1], [dy - self.comp[1]]))
        if self.pending is not None:
            self.ls[0].update(*self.pending[0])
            self.ls[1].update(*self.pending[1])
        self.pending = window
        self._start(y)

    def freeze(self) -> None:
        """Stop learning (the pending window may hold the fault) and solve."""
        if self.frozen:
            return
        self.frozen = True
        self.pending = None
        self.theta = (self.ls[0].solve(prior=self.prior())[0], self.ls[1].solve(prior=self.prior())[0])

    def learned(self, y_V: float) -> bool:
        """Whether the models of rest have data at spool position ``y_V``: the knots' information
        (the diagonal of P, shared by both chambers' knot columns), weighted as the hat functions
        weigh them, worth :data:`N_REST_LEARNED` windows spent at one knot. False without a
        commissioned overlap (no models of rest)."""
        if self.basis is None:
            return False
        full = self.W * self.T_0  # the knot column of a window spent at one knot
        return self.basis.information(self.ls[0].P, y_V, N_LEAK) >= N_REST_LEARNED * full * full

    def velocities(self, y_V: float, p_sup: float, p_A: float, p_B: float, T_P: float) -> tuple[float, float]:
        """(v_A, v_B): each chamber's closed-valve velocity without its compressibility terms (none
        without a commissioned overlap)."""
        if self.basis is None:
            return 0.0, 0.0
        out = []
        for th, (leak, j, a, b) in zip(self.theta, self._rows(y_V, p_sup, p_A, p_B, T_P)):
            out.append(leak[0] * th[0] + leak[1] * th[1] + a * th[N_LEAK + j] + b * th[N_LEAK + j + 1])
        return out[0], out[1]
