"""The soft sensor: analytical redundancy for the piston position (paper, section 3.3).

Velocity from the chamber-A model, eq. (4), with the current DSFI estimates
(eq. 10 for y_V > 0, eq. 11 for y_V < 0):

    v_hat(k) = (b_V(y_V) ssqrt(dp) - G_AB (p_A - p_B) - kappa_A V_A pdot_A) / A_A

(``pdot_A`` as the backward difference (p_A(k) - p_A(k-1)) / T_0, which the
integrator sums exactly to the pressure change). The integrator is eq. (12),
``G_I(z) = T_0 / (z - 1)``: ``yhat(k+1) = yhat(k) + T_0 v_hat(k)``.

Switch, eq. (13): the integrator starts from the position measured d samples
ago plus the integral of the last d velocity estimates,

    y_0(k) = y(k - d) + T_0 sum_{m=k-d}^{k-1} v_hat(m),

kept in a shift register (ring of the last d v_hat and the last d+1 y). The
paper's index ``yhat(t - i T_0)`` with ``i = -d ... -1`` reads ``t + i T_0``:
the samples t - d T_0 ... t - T_0. Before the switch ``y_hat`` is this y_0 at
every sample (what the soft sensor would give if it took over now); after it
the integrator runs free and y_C = y_hat for good.

Hold at detection (beyond the paper): eq. (13) assumes the switch comes within
d samples of the fault's onset. A fault that does not step (stuck y) is
detected at once but diagnosed only after a dwell (tens of ms), and by then
y(k - d) is itself faulty: on the triangle trajectory (50 mm/s) y_C started
1-2 mm off and kept that offset. So from the sample after a detection
(``step(..., hold=True)``) the shift register takes no new position; y_0
continues from its last fault-free value with the velocity estimates,

    y_0(k) = y_0(k-1) + T_0 v_hat(k-1) = y(k_det - d) + T_0 sum_{m=k_det-d}^{k-1} v_hat(m),

the same data cut as the estimator's (it stops at the first detection). When
the detection clears (no latch) before a switch, y_0 is eq. (13) again.
The estimate is kept inside
the stroke [0, stroke] (the piston cannot leave it; the paper resets the
integrator at the end stops).
"""

from .sums import plain_sum


class SoftSensor:
    _held = False  # class default: states pickled before the hold existed

    def __init__(self, T_0: float, d: int, stroke: float | None = None) -> None:
        self.T_0 = float(T_0)
        self.d = int(d)
        if self.d < 0:
            raise ValueError("d must be >= 0")
        self.stroke = stroke
        self.v = [0.0] * max(self.d, 1)  # ring of the last d velocity estimates
        self.vsum = 0.0
        self.yr = [0.0] * (self.d + 1)  # ring of the last d+1 positions
        self.k = 0
        self.active = False
        self.y_hat = 0.0
        # integrator state yhat(k+1): None until switch() sets it, read only once active
        self.y_next: float = None  # type: ignore[assignment]
        self._y0 = 0.0
        self._v_last = 0.0

    def _clip(self, y: float) -> float:
        s = self.stroke
        if s is not None:
            if y < 0.0:
                return 0.0
            if y > s:
                return s
        return y

    def initial_condition(self) -> float:
        """Eq. (13) for the current sample k (after :meth:`step` of k): y(k - d) + T_0 sum v_hat(k-d ... k-1)."""
        return self._y0

    def step(self, y: float, v_hat: float, hold: bool = False) -> float:
        """One sample: y(k) measured, v_hat(k) from eq. (4). Returns y_hat(k).

        ``hold``: a fault is detected; from the next sample on y_0 no longer takes y (see above)."""
        d = self.d
        k = self.k
        self.k = k + 1
        if self.active:
            yh = self.y_next
            self.y_hat = yh
            self.y_next = self._clip(yh + self.T_0 * v_hat)
            return yh
        n = d + 1
        yr = self.yr
        yr[k % n] = y
        if k >= d:
            y0 = yr[(k + 1) % n] + self.T_0 * self.vsum  # y(k - d) + T_0 sum v(k-d .. k-1)
        else:
            y0 = yr[0] + self.T_0 * self.vsum  # y(0) + T_0 sum v(0 .. k-1)
        if self._held:
            y0 = self._y0 + self.T_0 * self._v_last  # held since a detection: y(k_det - d) + ...
        self._held = bool(hold)
        self._y0 = y0
        self.y_hat = self._clip(y0)
        if d > 0:
            j = k % d
            if k >= d:
                self.vsum -= self.v[j]
            self.v[j] = v_hat
            self.vsum += v_hat
            if j == d - 1:  # fresh sum once per turn: no round-off drift
                self.vsum = plain_sum(self.v)
        self._v_last = v_hat
        return self.y_hat

    def switch(self) -> None:
        """Enable the integrator (permanent). Call after :meth:`step` of the current sample:
        y_hat(k) (already y_0(k)) stays the output and yhat(k+1) = yhat(k) + T_0 v_hat(k)."""
        if self.active:
            return
        self.active = True
        # the integrator continues from y_hat(k) with v_hat(k)
        self.y_next = self._clip(self.y_hat + self.T_0 * self._v_last)
