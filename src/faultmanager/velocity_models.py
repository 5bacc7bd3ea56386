"""The five parity models as velocity sources of the soft sensor after the switch (beyond the paper).

Once the piston position sensor has failed, the models of the parity
equations (:mod:`.parity`, eqs. 5-9) are what is left of the axis's
redundancy: each is a flow balance solved for the piston velocity (eq. 4 and
its chamber-B analogue), and :class:`~faultmanager.parity.ParityBank`
computes their per-sample increments dyhat_i(k) every sample anyway. By
spool direction they use (the leakage column G_AB (p_A - p_B) of every model
reads the other chamber's pressure as well):

==== ============================ ============================
r_i  y_V > 0 (extending, "ext")   y_V < 0 (retracting, "ret")
==== ============================ ============================
r_1  chamber A, P->A, p_P         chamber A, A->T
r_2  chamber A, P->A, p_S         chamber A, A->T
r_3  chamber B, B->T              chamber B, P->B, p_P
r_4  chamber B, B->T              chamber B, P->B, p_S
r_5  chamber B, B->T              chamber A, A->T
==== ============================ ============================

so a second sensor fault leaves models that do not read it (:data:`USES`,
:func:`healthy`): p_S and p_P one model per direction each, p_A the chamber-A
models, p_B the chamber-B ones, y_V all of them (with the valve command u the
spool drive's model of y_V replaces the sensor, :mod:`.spool`).

Online correction (learned before the first detection, frozen at it). The
commissioned models carry errors of ~0.5 % of the flow that depend on the
opening (near the overlap, where the axis reverses and rests, up to 50 %);
integrated for minutes they drift by tens of mm (the five models, sine, 40 degC:
-8 ... -29 mm in 580 s). Each model gets an additive velocity correction that is
a piecewise-linear function of the spool position (hat functions phi_j on the
knots :data:`KNOTS`, fraction of y_V_max),

    dyhat_i'(k) = dyhat_i(k) + T_0 sum_j w_ij phi_j(y_V(k)),

fitted by least squares to what the healthy position sensor saw before the
fault, over non-overlapping windows of ``W_c`` samples (the output-error form of
the parity equations: the position change over the window against the model's
increments, no derivative of y),

    y(k) - y(k - W_c) - sum_m dyhat_i(m) = (sum_m T_0 phi(y_V(m)))^T w_i,

with exponential forgetting per window and a ridge prior pulling w_i to zero
(:class:`RidgeLS`: P + rho diag(P), rho = :data:`RIDGE`, the Jacobi-scaled
ridge). A window enters only after the next one has passed without a detection
(a fault detected within W_c samples of its onset never enters, the same data
cut as the estimator's d). Measured, open loop on recorded runs (fault-free,
learning 9 s, then 590 s, mean of the five models): max |error| sine 1.0 / 3.0 /
0.3 mm, triangle 2.0 / 2.9 / 0.2 mm, multisine 1.0 / 3.7 / 3.4 mm at 40 / 20 /
60 degC start (uncorrected 8-47 mm); a per-direction gain and offset instead
gave up to 9 mm, a correction fitted on other trajectories (commissioning-like)
up to 28 mm (docs/results/degraded.md).

Inside the spool's overlap the models are replaced by those of :mod:`.rest` (no correction
applies there).

Pure Python; per sample only additions (the hat weights of one spool position
are shared by all models); one rank-one update per window, one solve at the
freeze.
"""

from bisect import bisect_right
from collections.abc import Iterable, Sequence

from .parity import N_BRANCH

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from .parity import ParityBank

#: knots of the correction's hat functions, as fractions of y_V_max (denser near the overlap,
#: where the commissioned models err most; 13 knots)
KNOTS = (-1.0, -0.5, -0.25, -0.12, -0.06, -0.03, 0.0, 0.03, 0.06, 0.12, 0.25, 0.5, 1.0)
#: windows' worth of data at a knot (W_c samples there each) before the corrected models are compared
N_LEARNED = 10
#: ridge of the correction's least squares: RIDGE times the diagonal of P (Jacobi-scaled) plus
#: RIDGE_ABS times its largest element (a knot the data barely visit stays near zero: on a trapezoid
#: cycle the spool passes +-60 um only in transit, and without the absolute part their corrections
#: came out at -16 ... +27 mm/s, made the model cross zero there and the loop held the spool at
#: +-60 um in a dwell, the piston moving at 10-20 mm/s)
RIDGE = 1e-3
RIDGE_ABS = 1e-2

N_MODELS = 5
#: the models (0-based r_i) that read a sensor, per direction (0 ext, 1 ret); the leakage column
#: (the other chamber's pressure) is replaced instead (:func:`leak_substitution`)
USES = {
    "p_S": (frozenset({1}), frozenset({3})),
    "p_P": (frozenset({0}), frozenset({2})),
    "p_A": (frozenset({0, 1}), frozenset({0, 1, 4})),
    "p_B": (frozenset({2, 3, 4}), frozenset({2, 3})),
    "y_V": (frozenset(range(N_MODELS)), frozenset(range(N_MODELS))),
}
ALL = frozenset(range(N_MODELS))


def latest_increments(bank: "ParityBank", out: list[float]) -> list[float]:
    """The increments dyhat_i of the sample just processed by ``bank`` (a ParityBank), into ``out``.

    ParityBank keeps them in its rings ``inc[i]`` at index (k - 1) mod W after its step."""
    j = (bank.k - 1) % bank.W
    inc = bank.inc
    out[0] = inc[0][j]
    out[1] = inc[1][j]
    out[2] = inc[2][j]
    out[3] = inc[3][j]
    out[4] = inc[4][j]
    return out


def direction(y_V: float) -> int:
    """0 extending (y_V > 0), 1 retracting (y_V < 0), -1 spool exactly at null."""
    return 0 if y_V > 0.0 else (1 if y_V < 0.0 else -1)


def healthy(faulty: str | None, d: int, substitute_y_V: bool = False) -> frozenset[int]:
    """The models not reading the sensor ``faulty`` (None: none faulty) in direction ``d``.

    ``substitute_y_V``: the valve command's spool model stands in for y_V (then a y_V fault
    leaves every model). At null (d = -1) every model has a zero valve term: all count."""
    if faulty is None or faulty not in USES or (faulty == "y_V" and substitute_y_V):
        return ALL
    if d < 0:
        return ALL if faulty != "y_V" else frozenset()
    return ALL - USES[faulty][d]


def leak_substitution(
    theta: Sequence[Sequence[float]], y_V: float, T_0: float, dp_A: float, dp_B: float, out: list[float]
) -> list[float]:
    """Increments to add when the leakage column reads substituted pressures.

    The leakage column of every model is -T_0 (p_A - p_B) with coefficient theta_G (index 4 of
    the branch, parity.py); reading p_A - dp_A and p_B - dp_B instead of the measured values
    changes dyhat_i by theta_G,i T_0 (dp_A - dp_B). ``theta``: the bank's five parameter
    vectors at the current temperature. Written into ``out`` (returned)."""
    off = N_BRANCH if y_V < 0.0 else 0
    c = T_0 * (dp_A - dp_B)
    for i in range(N_MODELS):
        out[i] = theta[i][off + 4] * c
    return out


def fuse(d: Sequence[float], models: Iterable[int]) -> float:
    """The fused increment: the mean of the increments ``d`` of ``models`` (0.0 if none)."""
    s = 0.0
    n = 0
    for i in models:
        s += d[i]
        n += 1
    return s / n if n else 0.0


class HatBasis:
    """Piecewise-linear hat functions on knots (in metres): at most two are non-zero."""

    def __init__(self, knots_m: Iterable[float]) -> None:
        self.knots = [float(x) for x in knots_m]
        if any(b <= a for a, b in zip(self.knots, self.knots[1:])):
            raise ValueError("knots must increase")
        self.n = len(self.knots)

    def weights(self, x: float) -> tuple[int, float, float]:
        """(j, phi_j(x), phi_j+1(x)) with x clamped to the outer knots."""
        kn = self.knots
        if x <= kn[0]:
            return 0, 1.0, 0.0
        if x >= kn[-1]:
            return self.n - 2, 0.0, 1.0
        lo = bisect_right(kn, x) - 1  # kn[lo] <= x < kn[lo + 1] (x is inside: above)
        w = (x - kn[lo]) / (kn[lo + 1] - kn[lo])
        return lo, 1.0 - w, w

    def value(self, coef: Sequence[float], x: float) -> float:
        """sum_j coef_j phi_j(x)."""
        j, a, b = self.weights(x)
        return coef[j] * a + coef[j + 1] * b

    def information(self, P: Sequence[Sequence[float]], x: float, offset: int = 0) -> float:
        """sum_j phi_j(x) P[offset + j][offset + j]: what the data of a least squares on these
        hat functions (their columns from ``offset`` on) hold at x, the diagonal of its P
        weighted as the hat functions weigh it (the "learned" tests of the corrections)."""
        j, a, b = self.weights(x)
        i = offset + j
        return a * P[i][i] + b * P[i + 1][i + 1]


def solve_spd(A: Sequence[Sequence[float]], b: Sequence[float]) -> list[float]:
    """x with A x = b for a symmetric positive definite A (Cholesky; lists of floats)."""
    n = len(A)
    L = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = A[i][j]
            for m in range(j):
                s -= L[i][m] * L[j][m]
            if i == j:
                if not s > 0.0:
                    raise ValueError("matrix not positive definite")
                L[i][i] = s**0.5
            else:
                L[i][j] = s / L[j][j]
    y = [0.0] * n
    for i in range(n):
        s = b[i]
        for m in range(i):
            s -= L[i][m] * y[m]
        y[i] = s / L[i][i]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        s = y[i]
        for m in range(i + 1, n):
            s -= L[m][i] * x[m]
        x[i] = s / L[i][i]
    return x


class RidgeLS:
    """Least squares with several right-hand sides, exponential forgetting and a ridge prior.

    Accumulates P = sum lambda^(N-k) psi psi^T and b_i = sum lambda^(N-k) psi z_i; :meth:`solve`
    gives w_i = (P + rho diag(P) + rho_abs max(diag P) I)^-1 b_i (the ridge of column-normalised
    regressors, and an absolute part: directions the data barely excite stay near zero); the
    maximum is taken within each group of columns of one physical scale (``groups``: (start, end)).
    n is small (13): the normal equations in double precision are far from their limits here,
    and the solve runs once (at the freeze)."""

    def __init__(
        self,
        n: int,
        n_rhs: int,
        lambda_: float = 1.0,
        rho: float = RIDGE,
        rho_abs: float = RIDGE_ABS,
        groups: Iterable[tuple[int, int]] | None = None,
    ) -> None:
        self.groups = tuple(groups) if groups else ((0, int(n)),)  # column ranges of one scale
        self.n = int(n)
        self.n_rhs = int(n_rhs)
        self.lambda_ = float(lambda_)
        self.rho = float(rho)
        self.rho_abs = float(rho_abs)
        self.P = [[0.0] * self.n for _ in range(self.n)]
        self.b = [[0.0] * self.n for _ in range(self.n_rhs)]
        self.count = 0

    def update(self, psi: Sequence[float], z: Sequence[float]) -> None:
        """One window: regressor ``psi`` (n floats), targets ``z`` (n_rhs floats)."""
        lam = self.lambda_
        n = self.n
        P = self.P
        for i in range(n):
            Pi = P[i]
            pi = psi[i]
            for j in range(n):
                Pi[j] = lam * Pi[j] + pi * psi[j]
        for r in range(self.n_rhs):
            br = self.b[r]
            zr = z[r]
            for i in range(n):
                br[i] = lam * br[i] + psi[i] * zr
        self.count += 1

    def shift(self, i: int, delta: float, rhs: int = 0) -> None:
        """Move the solution's parameter ``i`` (of right-hand side ``rhs``) by ``delta``, the others
        kept: b += (P + R) e_i delta with R the ridge of :meth:`solve` (which then gives
        w + delta e_i); the prior's pull is the data's, so the data of before are read as if
        they had carried the new value."""
        br = self.b[rhs]
        P = self.P
        for j in range(self.n):
            br[j] += P[j][i] * delta
        br[i] += self._ridge()[i] * delta

    def _ridge(self) -> list[float]:
        """The ridge's diagonal R (rho diag(P) + rho_abs max(diag P) per group, module docstring)."""
        P = self.P
        r = [0.0] * self.n
        for lo, hi in self.groups:
            dmax = max(P[i][i] for i in range(lo, hi))
            for i in range(lo, hi):
                r[i] = self.rho * P[i][i] + (self.rho_abs + 1e-12) * dmax + 1e-300
        return r

    def solve(self, prior: Sequence[float] | None = None) -> list[list[float]]:
        """The n_rhs parameter vectors; the ridge pulls towards ``prior`` (n floats, default zeros),
        which is also the answer before any data."""
        n = self.n
        w0 = list(prior) if prior is not None else [0.0] * n
        if not self.count:
            return [w0[:] for _ in range(self.n_rhs)]
        A = [row[:] for row in self.P]
        r = self._ridge()
        for i in range(n):
            A[i][i] += r[i]
        return [solve_spd(A, [br[i] + r[i] * w0[i] for i in range(n)]) for br in self.b]


class VelocityCorrection:
    """The online correction w_i of the five models (module docstring): learn, freeze, apply."""

    def __init__(self, T_0: float, y_V_max: float, W_c: int = 50, memory: float = 60.0, x0: float = 0.0) -> None:
        self.T_0 = float(T_0)
        self.x0 = float(x0)  # inside |y_V| <= x0 no correction (at rest)
        self.basis = HatBasis([k * y_V_max for k in KNOTS])
        self.W_c = int(W_c)
        lam = 1.0 - self.W_c * self.T_0 / float(memory) if memory > 0.0 else 1.0
        self.ls = RidgeLS(self.basis.n, N_MODELS, lambda_=max(lam, 0.0))
        self.psi = [0.0] * self.basis.n  # the window being accumulated
        self.dsum = [0.0] * N_MODELS
        self.y_start: float | None = None
        self.n = 0
        self.pending: tuple[list[float], list[float]] | None = (
            None  # the last finished window, entered one window later
        )
        self.frozen = False
        self.w = [[0.0] * self.basis.n for _ in range(N_MODELS)]

    def learn(self, y: float, y_V: float, d: Sequence[float], detected: bool) -> None:
        """One sample before the freeze: y measured, y_V, the five increments ``d``; ``detected``:
        a fault is detected (this freezes the correction: :meth:`freeze`)."""
        if self.frozen:
            return
        if detected:
            self.freeze()
            return
        if self.y_start is None:
            self.y_start = y
            return
        if y_V > self.x0 or y_V < -self.x0:
            j, a, b = self.basis.weights(y_V)
            T0 = self.T_0
            self.psi[j] += a * T0
            self.psi[j + 1] += b * T0
        ds = self.dsum
        for i in range(N_MODELS):
            ds[i] += d[i]
        self.n += 1
        if self.n < self.W_c:
            return
        dy = y - self.y_start
        window = (self.psi, [dy - ds[i] for i in range(N_MODELS)])
        if self.pending is not None:
            self.ls.update(*self.pending)
        self.pending = window
        self.psi = [0.0] * self.basis.n
        self.dsum = [0.0] * N_MODELS
        self.y_start = y
        self.n = 0

    def learned(self, y_V: float) -> bool:
        """Whether the correction has data at spool position ``y_V``: its knots' information,
        weighted as the hat functions weigh them, worth N_LEARNED windows spent at one knot (inside
        the overlap, where no correction applies: True). A run that extended for its first 8 s
        and retracted only after the detection had no data at any y_V < 0: the uncorrected models
        of chamber A and B then differed by 11 % of the travel at 10 mm/s, and the second level
        read it as a p_B offset (campaigns/end_stop_departures.toml)."""
        if -self.x0 <= y_V <= self.x0:
            return True
        full = self.W_c * self.T_0  # psi of a window spent at one knot
        return self.basis.information(self.ls.P, y_V) >= N_LEARNED * full * full

    def freeze(self) -> None:
        """Stop learning (the pending window is dropped: it may hold the fault) and solve."""
        if self.frozen:
            return
        self.frozen = True
        self.pending = None
        self.w = self.ls.solve()

    def correct(self, y_V: float, d: Sequence[float], out: list[float]) -> list[float]:
        """The corrected increments dyhat_i' of ``d`` at spool position y_V, into ``out``
        (``d`` itself inside the overlap)."""
        if -self.x0 <= y_V <= self.x0:
            out[:] = d
            return out
        j, a, b = self.basis.weights(y_V)
        k = j + 1
        T0 = self.T_0
        w0, w1, w2, w3, w4 = self.w  # N_MODELS, written out: a quarter of the soft sensor's step as a loop
        out[0] = d[0] + T0 * (w0[j] * a + w0[k] * b)
        out[1] = d[1] + T0 * (w1[j] * a + w1[k] * b)
        out[2] = d[2] + T0 * (w2[j] * a + w2[k] * b)
        out[3] = d[3] + T0 * (w3[j] * a + w3[k] * b)
        out[4] = d[4] + T0 * (w4[j] * a + w4[k] * b)
        return out
