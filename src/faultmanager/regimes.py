"""Operating regimes of a residual window: how far the spool opened within it.

The parity models' error grows with the flow they integrate, and not only in
proportion to it: at full opening the line losses and the valve's saturation
add errors the cubic valve curve does not follow (docs/core.md, "Thresholds by
regime"). So the commissioned thresholds are lines thr_i = c0_i + c1_i D per
*regime* of the window, the largest opening class the spool reached within the
window's samples: class j of |y_V| / y_V_max between EDGES[j - 1] and EDGES[j]
(default: below 10 %, 10-35 %, 35-90 %, saturated above 90 %).

:class:`RegimeTracker` keeps, per class, the last sample at which the spool
was in it; the regime of a window of W samples is the largest class seen
within its last W samples: O(number of classes) per sample.
"""

from collections.abc import Iterable, Sequence

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    # not "as np": a module-level np would change how CPython compiles window_regimes' np.f() calls
    import numpy
    import numpy.typing as npt

EDGES = (0.1, 0.35, 0.9)


def opening_class(a: float, edges: Iterable[float] = EDGES) -> int:
    """Class of the opening a = |y_V| / y_V_max: the number of edges at or below it."""
    j = 0
    for e in edges:
        if a >= e:
            j += 1
    return j


class RegimeTracker:
    """The regime (largest opening class) of the last W and of the last W_long samples."""

    def __init__(self, W: int, W_long: int, y_V_max: float, edges: Iterable[float] = EDGES) -> None:
        self.W = int(W)
        self.W_long = int(W_long)
        self.inv = 1.0 / float(y_V_max)
        self.edges = tuple(float(e) for e in edges)
        self.n = len(self.edges) + 1
        self.last = [-(10**9)] * self.n  # sample index at which each class was last seen
        self.k = 0
        self.regime = 0
        self.regime_long = 0

    def update(self, y_V: float) -> tuple[int, int]:
        a = (y_V if y_V >= 0.0 else -y_V) * self.inv
        j = 0
        for e in self.edges:
            if a >= e:
                j += 1
        k = self.k
        last = self.last
        last[j] = k
        self.k = k + 1
        short = long = 0
        for c in range(self.n - 1, 0, -1):
            seen = last[c]
            if not long and seen > k - self.W_long:
                long = c
            if seen > k - self.W:
                short = c
                break
        if long < short:
            long = short
        self.regime, self.regime_long = short, long
        return short, long


def window_regimes(
    y_V: "npt.ArrayLike", W: int, y_V_max: float, edges: Sequence[float] = EDGES
) -> "npt.NDArray[numpy.int_]":
    """The regime of the window ending at every sample of a recording (numpy; commissioning)."""
    import numpy as np

    a = np.abs(np.asarray(y_V, float)) / y_V_max
    cls = np.searchsorted(np.asarray(edges), a, side="right")
    out = np.zeros(len(a), dtype=int)
    n = len(edges) + 1
    for c in range(1, n):
        idx = np.flatnonzero(cls == c)
        mark = np.zeros(len(a) + W + 1, dtype=int)
        np.add.at(mark, idx, 1)
        np.add.at(mark, idx + W, -1)
        inside = np.cumsum(mark)[: len(a)] > 0
        out[inside] = np.maximum(out[inside], c)
    return out
