"""Plausibility of the seven sensor readings: the diagnosis that needs no model.

A reading that does not convert to a float, is not finite (NaN, inf) or lies
outside its physical range (``Params``: pressures in [p_min, p_max_factor
p_sensor_range], T_P in [T_P_min, T_P_max], |y_V| <= y_V_factor y_V_max,
y within the stroke +- y_margin) marks its sensor invalid (class
``<sensor>_invalid``, the first such sensor in the order of
:data:`~faultmanager.classes.SENSORS`) and is replaced by the sensor's last
valid value, so nothing downstream ever sees NaN.
"""

from math import isfinite

from .classes import INVALID_CLASS, SENSORS

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from .params import Params

_ALL_VALID = (False,) * 7


class Plausibility:
    """Limits, last valid values and the per-sensor invalid flags (see the module docstring)."""

    def __init__(self, p: "Params") -> None:
        pmax = p.p_max_factor * p.p_sensor_range
        yvm = p.y_V_factor * p.y_V_max
        self.limits = (
            (p.p_min, pmax),
            (p.p_min, pmax),
            (p.p_min, pmax),
            (p.p_min, pmax),
            (p.T_P_min, p.T_P_max),
            (-yvm, yvm),
            (-p.y_margin, p.stroke + p.y_margin),
        )
        #: before the first valid reading: the nominal operating point
        self.last = [p.p_S_nom, p.p_S_nom, 0.5 * p.p_S_nom, 0.5 * p.p_S_nom, 313.15, 0.0, 0.5 * p.stroke]
        # the fast path of check() needs finite limits
        self.finite = all(isfinite(b) for lim in self.limits for b in lim)
        self.invalid = [False] * 7

    def check(
        self, p_S: float, p_P: float, p_A: float, p_B: float, T_P: float, y_V: float, y: float
    ) -> tuple[tuple[float, ...], str | None]:
        """(the seven values as floats, last valid ones where invalid; the class of the first
        invalid sensor or None)."""
        # Fast path: all seven convert to float and lie within their (finite) limits, which is the
        # per-sensor test of _check_each (a NaN fails every comparison, an infinity the finite
        # bounds); anything else goes through the per-sensor loop.
        try:
            a0 = float(p_S)
            a1 = float(p_P)
            a2 = float(p_A)
            a3 = float(p_B)
            a4 = float(T_P)
            a5 = float(y_V)
            a6 = float(y)
            fast = self.finite
        except (TypeError, ValueError):
            fast = False
        if fast:
            (l0, h0), (l1, h1), (l2, h2), (l3, h3), (l4, h4), (l5, h5), (l6, h6) = self.limits
            if (
                l0 <= a0 <= h0
                and l1 <= a1 <= h1
                and l2 <= a2 <= h2
                and l3 <= a3 <= h3
                and l4 <= a4 <= h4
                and l5 <= a5 <= h5
                and l6 <= a6 <= h6
            ):
                values = (a0, a1, a2, a3, a4, a5, a6)
                self.last[:] = values
                self.invalid[:] = _ALL_VALID
                return values, None
        return self._check_each([p_S, p_P, p_A, p_B, T_P, y_V, y])

    def _check_each(self, vals: list[float]) -> tuple[tuple[float, ...], str | None]:
        last = self.last
        lim = self.limits
        inv = self.invalid
        invalid_class = None
        for i in range(7):
            v = vals[i]
            try:
                v = float(v)
                ok = isfinite(v) and lim[i][0] <= v <= lim[i][1]
            except (TypeError, ValueError):
                ok = False
            if ok:
                last[i] = v
                vals[i] = v
                inv[i] = False
            else:
                vals[i] = last[i]
                inv[i] = True
                if invalid_class is None:
                    invalid_class = INVALID_CLASS[SENSORS[i]]
        return tuple(vals), invalid_class
