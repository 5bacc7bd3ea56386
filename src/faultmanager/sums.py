"""The plain float sum of the core's ring buffers.

Running window sums (the soft sensor's velocities, the spool residual, the force balance, the
second level, eq. (13)'s start sigma) add the new sample and subtract the one leaving, and once
per turn of the ring take a fresh sum so that round-off cannot drift. That fresh sum is a plain
left-to-right loop, not ``sum()``: Python 3.12's float ``sum()`` is compensated, so it gives other
last bits than 3.11's, and the core's outputs must be the same on every Python the FMU runs on.
"""

from collections.abc import Iterable


def plain_sum(xs: Iterable[float]) -> float:
    """0.0 + x_0 + x_1 + ..., in that order (the same bits on every Python)."""
    s = 0.0
    for x in xs:
        s += x
    return s
