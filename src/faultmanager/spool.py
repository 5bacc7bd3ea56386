"""Spool-position residual: the y_V sensor against a model of the valve drive (beyond the paper).

The paper's five residuals all use y_V, so a fault of the spool sensor moves
them together, in the pattern of a fault of y (docs/core.md): with the valve
command u the spool sensor gets a residual of its own. The direct-acting
valve's spool follows its command as a second-order lag (DOMAIN.md: about
80 Hz, damping 0.7, y_V_max at u = 1),

    y_V'' = w_V^2 (y_V_max sat(u) - y_V) - 2 zeta_V w_V y_V',   w_V = 2 pi f_V,

discretised exactly for u held over each sample (zero-order hold):
x(k+1) = Ad x(k) + Bd sat(u(k)), x = (y_V, y_V'). The residual is the mean of
y_V - y_V_model over the last W samples (the sensor's noise averages out),
its threshold thr_V = c0 + c1 D_V with D_V the model's spool travel within
the window (a mismatch of the drive's dynamics shows in proportion to how
much the spool moved).

The host gives u(k-1), the command that acted over the sample just ended, at
sample k (Manager.step's ``u``): the model is propagated with it before it is
compared with y_V(k).
"""

from math import pi

from .sums import plain_sum

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from .params import Params


def _expm2(a: list[list[float]], t: float) -> list[list[float]]:
    """exp(A t) of a 2 x 2 matrix ``a`` (nested lists): scaling and squaring of a Taylor series."""
    n = 0
    norm = max(abs(a[0][0]) + abs(a[0][1]), abs(a[1][0]) + abs(a[1][1])) * t
    while norm > 0.5:
        norm *= 0.5
        n += 1
    s = t / 2.0**n
    m = [[a[0][0] * s, a[0][1] * s], [a[1][0] * s, a[1][1] * s]]
    e = [[1.0, 0.0], [0.0, 1.0]]
    term = [[1.0, 0.0], [0.0, 1.0]]
    for j in range(1, 20):
        term = [
            [(term[0][0] * m[0][0] + term[0][1] * m[1][0]) / j, (term[0][0] * m[0][1] + term[0][1] * m[1][1]) / j],
            [(term[1][0] * m[0][0] + term[1][1] * m[1][0]) / j, (term[1][0] * m[0][1] + term[1][1] * m[1][1]) / j],
        ]
        e = [[e[0][0] + term[0][0], e[0][1] + term[0][1]], [e[1][0] + term[1][0], e[1][1] + term[1][1]]]
    for _ in range(n):
        e = [
            [e[0][0] * e[0][0] + e[0][1] * e[1][0], e[0][0] * e[0][1] + e[0][1] * e[1][1]],
            [e[1][0] * e[0][0] + e[1][1] * e[1][0], e[1][0] * e[0][1] + e[1][1] * e[1][1]],
        ]
    return e


def discretise(f_V: float, zeta_V: float, T_0: float) -> tuple[list[list[float]], tuple[float, float]]:
    """(Ad, Bd) of the spool drive for a unit step of the target y_V_max sat(u), held over T_0.

    With A = [[0, 1], [-w^2, -2 zeta w]] and the input column (0, w^2): Ad = exp(A T_0) and,
    since the steady state of a held target c is (c, 0), Bd = (I - Ad) (1, 0)^T."""
    w = 2.0 * pi * f_V
    ad = _expm2([[0.0, 1.0], [-w * w, -2.0 * zeta_V * w]], T_0)
    return ad, (1.0 - ad[0][0], -ad[1][0])


class SpoolResidual:
    """r_V: windowed mean of y_V - y_V_model (see the module docstring). :meth:`update` per sample."""

    def __init__(self, params: "Params") -> None:
        p = params
        self.W = int(p.W)
        self.y_V_max = float(p.y_V_max)
        (a00, a01), (a10, a11) = discretise(p.f_V, p.zeta_V, p.T_0)[0]
        self._ad = (a00, a01, a10, a11)
        self.c0 = float(p.y_V_threshold)
        self.c1 = float(p.y_V_threshold_slope)
        self.x: list[float] | None = None  # model state (y_V, y_V')
        self.ring = [0.0] * self.W  # y_V - model, last W samples
        self.dring = [0.0] * self.W  # |model spool travel| per sample
        self.sum = 0.0
        self.dsum = 0.0
        self.k = 0
        self.r = 0.0
        self.thr = self.c0
        self.symptom = 0

    def update(self, y_V: float, u: float) -> int:
        """One sample: y_V(k) measured, u = u(k-1). Returns the symptom (-1, 0, +1) once the window
        has filled (0 before)."""
        x = self.x
        if x is None:  # start at rest where the sensor says
            x = self.x = [y_V, 0.0]
        y0 = x[0]
        c = u if -1.0 <= u <= 1.0 else (1.0 if u > 1.0 else (-1.0 if u < -1.0 else 0.0))  # NaN -> 0
        c *= self.y_V_max
        a00, a01, a10, a11 = self._ad
        e0 = x[0] - c  # x(k+1) = c + Ad (x(k) - (c, 0)) = Ad x(k) + Bd c
        x[0] = c + a00 * e0 + a01 * x[1]
        x[1] = a10 * e0 + a11 * x[1]
        j = self.k % self.W
        self.k += 1
        e = y_V - x[0]
        dy = x[0] - y0
        dy = dy if dy >= 0.0 else -dy
        self.sum += e - self.ring[j]
        self.dsum += dy - self.dring[j]
        self.ring[j] = e
        self.dring[j] = dy
        if j == self.W - 1:  # fresh sums once per turn: no round-off drift
            self.sum = plain_sum(self.ring)
            self.dsum = plain_sum(self.dring)
        self.r = r = self.sum / self.W
        self.thr = thr = self.c0 + self.c1 * self.dsum
        if self.k < self.W:
            self.symptom = 0
        else:
            self.symptom = 1 if r > thr else (-1 if r < -thr else 0)
        return self.symptom
