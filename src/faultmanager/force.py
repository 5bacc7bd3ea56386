"""The piston's force balance: a residual that tells a p_A fault from a p_B fault (beyond the paper).

After the switch the flow models of chamber A and chamber B are compared with each
other (:mod:`.second_level`). A positive offset of p_A and a positive offset of p_B move
that comparison the same way: p_A + makes the chamber-A models slower extending (less
p_S - p_A) and faster retracting (more p_A), i.e. their velocity falls in both
directions; p_B + makes the chamber-B models faster extending and slower retracting, so
their velocity rises: chamber A minus chamber B falls either way, only the sizes differ.
The mechanics separates them. With the piston's velocity v from the soft sensor,

    F(k) = p_A A_A - p_B A_B = m a + F_fric(v) + F_load,

and an offset dp shifts F by +A_A dp (p_A) or by -A_B dp (p_B): opposite signs. The
right-hand side is learned, not modelled: over windows of ``W`` samples the window mean of
F against the window means of

    psi = ((1 + s) / 2, (1 - s) / 2, v, a),   s = tanh(v / v_0),   v_0 = 5 mm/s,
    a = (v(k) - v(k - W)) / (W T_0)

(the force moving out and moving in, each the load plus or minus the Coulomb and Stribeck
friction, through the tanh; viscous friction, inertia) by least squares with forgetting
(memory 30 s) while no second fault is detected (:class:`ForceBalance`; windows at an end
stop, where the stop carries the force, are left out); the residual needs windows of both
directions of motion. The two levels are two columns, not a constant and a tanh (the same
span): the ridge holds each back by its own data only, and the first strokes of a direction
not seen before set their own level at once (with (1, tanh) after 8 s moving out only, 52
windows of retraction left the prediction 230 N short of a 3.9-kN load: the ridge on both
columns, sized by the 740 windows out). The residual is the window mean of F minus the prediction,

    r_F(k) = mean_W F - psi(k)^T theta,

and the part of it that keeps its sign for 50 samples (:class:`Persistence`) is what the
second level reads.

Measured on fault-free runs with the plant's true velocity (fitted 1-10 s, tested to
600 s, W = 50): std 4-10 N, max 15-60 N; a 1 % FS offset is 314 N on p_A, 186 N on p_B.
The load must be repeatable for this to hold (a cycle's load as a function of v and a); a
load that changes shows in r_F alone, a pattern of no sensor fault.

The model also gives the other chamber's pressure when one is faulty (the leakage terms
of the healthy chamber's models read it):

    p_A,sub = (p_B A_B + F_hat) / A_A,   p_B,sub = (p_A A_A - F_hat) / A_B.
"""

from collections import deque
from math import tanh

from .sums import plain_sum
from .velocity_models import RidgeLS

V_0 = 5e-3  #: [m/s] velocity scale of the friction's sign (tanh)
N_PSI = 4
#: windows of motion in each direction before the residual is formed (:attr:`ForceBalance.both_ways`):
#: 1 s at W = 20; after 4 windows (80 ms) of the first retraction the prediction was still 1.1 kN
#: short of a learned 3.9-kN load (the ridge, sized by 740 windows moving out, held the new level back)
N_WAY = 50
#: samples over which the residual must keep its sign (:class:`Persistence`)
N_PERSIST = 50


class Persistence:
    """The part of a residual that persists: over the last n samples the smallest value if all were
    positive, the largest if all were negative, else 0 (sliding minimum and maximum, monotonic
    queues, O(1) per sample). A sensor offset shifts the force balance for good; the model's errors
    at a reversal or the start of a move last tens of ms (a triangle's reversal within 20 ms:
    m a = 300 N and the friction's sign: |r_F| up to 545 N, against 314 N of a 1 % FS offset of p_A)."""

    def __init__(self, n: int = N_PERSIST) -> None:
        self.n = int(n)
        self.k = 0
        self.lo: deque[tuple[int, float]] = deque()  # (k, r) increasing r: the window's minimum first
        self.hi: deque[tuple[int, float]] = deque()  # (k, r) decreasing r: the maximum first

    def update(self, r: float) -> float:
        k = self.k
        self.k = k + 1
        lo, hi = self.lo, self.hi
        while lo and lo[-1][1] >= r:
            lo.pop()
        lo.append((k, r))
        while hi and hi[-1][1] <= r:
            hi.pop()
        hi.append((k, r))
        old = k - self.n
        while lo[0][0] <= old:
            lo.popleft()
        while hi[0][0] <= old:
            hi.popleft()
        if k + 1 < self.n:
            return 0.0
        mn, mx = lo[0][1], hi[0][1]
        return mn if mn > 0.0 else (mx if mx < 0.0 else 0.0)


class ForceBalance:
    """Learned force balance and its residual (see the module docstring); :meth:`step` per sample."""

    #: windows learned moving out (tanh(v / v_0) > 0.5) and in (< -0.5) (class defaults: states
    #: pickled before they existed)
    n_out = 0
    n_in = 0

    def __init__(self, A_A: float, A_B: float, T_0: float, W: int = 20, memory: float = 30.0) -> None:
        self.A_A = float(A_A)
        self.A_B = float(A_B)
        self.T_0 = float(T_0)
        self.W = int(W)
        lam = max(0.0, 1.0 - self.W * self.T_0 / float(memory)) if memory > 0.0 else 1.0
        self.ls = RidgeLS(N_PSI, 1, lambda_=lam, groups=tuple((i, i + 1) for i in range(N_PSI)))
        self._theta = [0.0] * N_PSI
        self._solved = True  # _theta is the solution of ls's data (see theta)
        self.ready = False
        self.frozen = False
        self.F = [0.0] * self.W  # ring of F
        self.F_now = 0.0  # F of the last sample (p_A A_A - p_B A_B)
        self.d = [0.0] * self.W  # ring of the fused increments
        self.vw = [0.0] * self.W  # ring of the window velocities
        self.sF = 0.0
        self.sd = 0.0
        self.k = 0
        self.n_clean = 0  # samples since the last one at an end stop
        self.psi = [0.5, 0.5, 0.0, 0.0]
        self.F_mean = 0.0
        self.r = 0.0
        self.persist = Persistence()
        self.pending: tuple[list[float], list[float]] | None = None

    def step(self, p_A: float, p_B: float, d_fused: float, at_stop: bool, learn: bool, residual: bool = True) -> float:
        """One sample: the chamber pressures, the soft sensor's fused increment, whether the piston
        is at an end stop, whether to learn (no second fault detected), whether the residual is
        wanted (before the switch only the learning is: the regressor is then formed at window
        ends only). Returns the persistent part of r_F (0.0 until the model is ready, at an end
        stop, and without ``residual``)."""
        W = self.W
        j = self.k % W
        self.k += 1
        F = self.F_now = p_A * self.A_A - p_B * self.A_B
        self.sF += F - self.F[j]
        self.sd += d_fused - self.d[j]
        self.F[j] = F
        self.d[j] = d_fused
        if j == W - 1:  # fresh sums once per turn: no round-off drift
            self.sF = plain_sum(self.F)
            self.sd = plain_sum(self.d)
        v = self.sd / (W * self.T_0)
        a = (v - self.vw[j]) / (W * self.T_0)
        self.vw[j] = v
        self.n_clean = 0 if at_stop else self.n_clean + 1
        if not residual and j != W - 1:
            return 0.0
        self.F_mean = self.sF / W
        psi = self.psi
        s = tanh(v / V_0)
        psi[0] = 0.5 + 0.5 * s
        psi[1] = 0.5 - 0.5 * s
        psi[2] = v
        psi[3] = a
        clean = self.n_clean >= 2 * W and self.k >= 2 * W
        if learn and not self.frozen and j == W - 1:
            self._learn(clean)
        if not residual:
            return 0.0
        if not (self.ready and clean and self.both_ways):
            self.r = self.persist.update(0.0)
            return self.r
        self.r = self.persist.update(self.F_mean - self.predict())
        return self.r

    @property
    def both_ways(self) -> bool:
        """The balance has learned windows of motion in both directions (N_WAY each). Before that its
        load and its friction are one number (a full-stroke cycle at 10 mm/s retracted first 8 s
        after the switch: a prediction learned moving out only read the friction's change of sign
        as -540 N, 3.5 thresholds, and the second level stood at class 99 for 46 s)."""
        return self.n_out >= N_WAY and self.n_in >= N_WAY

    def _learn(self, clean: bool) -> None:
        """One window: enter the pending one (the window before), keep this one pending."""
        if self.pending is not None:
            s = self.pending[0][0] - self.pending[0][1]  # tanh(v / v_0) of that window
            if s > 0.5:
                self.n_out += 1
            elif s < -0.5:
                self.n_in += 1
            self.ls.update(*self.pending)
            if self.ls.count >= 2 * N_PSI:
                self._solved = False
                self.ready = True
        self.pending = (list(self.psi), [self.F_mean]) if clean else None

    def freeze(self) -> None:
        """Stop learning (a second fault is detected): the pending window may hold it."""
        self.frozen = True
        self.pending = None

    def resume(self) -> None:
        """Learn again after a detection that cleared without a diagnosis (AfterSwitch): the windows
        of the detection stay out, the pending one with them."""
        self.frozen = False
        self.pending = None

    def relearn(self) -> None:
        """A detection was a load change (:mod:`.load_change`): the constant term takes this
        window's residual (the new load, without the data's other terms), and learning resumes."""
        if self.ready:
            dF = self.F_mean - self.predict()
            self.ls.shift(0, dF)  # a load: the same on both levels
            self.ls.shift(1, dF)
            self._solved = False
        self.resume()
        self.persist = Persistence(self.persist.n)

    @property
    def theta(self) -> list[float]:
        """The fitted force-balance parameters, solved when first read after new data: before the
        switch nothing reads them, and a solve every window cost ~5 % of a healthy step. The same
        numbers as solving at every window (the data change only there)."""
        if not self._solved:
            self._theta = self.ls.solve()[0]
            self._solved = True
        return self._theta

    @property
    def load(self) -> float:
        """The learned load [N] (positive pushing out): the mean of the two levels."""
        th = self.theta
        return 0.5 * (th[0] + th[1])

    @property
    def coulomb(self) -> float:
        """The learned Coulomb term [N]: half the difference of the two levels."""
        th = self.theta
        return 0.5 * (th[0] - th[1])

    def predict(self) -> float:
        """The force the model expects for the current window."""
        th = self.theta
        psi = self.psi
        return th[0] * psi[0] + th[1] * psi[1] + th[2] * psi[2] + th[3] * psi[3]

    def p_A_substitute(self, p_B: float) -> float:
        """p_A from the force balance (p_A faulty)."""
        return (p_B * self.A_B + self.predict()) / self.A_A

    def p_B_substitute(self, p_A: float) -> float:
        """p_B from the force balance (p_B faulty)."""
        return (p_A * self.A_A - self.predict()) / self.A_B
