"""A second sensor fault, injected by the harness between the plant and the FaultManager.

The plant FMU injects one sensor fault (``fault_sensor`` ...). Faults after the switch to
the soft sensor (docs/results/degraded.md) need a second one: the scenario key ``second_fault``
alters one measured signal in the row of the sample before the FaultManager reads it,
with the plant's fault kinds (INTERFACE.md: 1 offset, 2 gain, 3 drift per second,
4 stuck at the last value, 5 total loss (NaN), 6 added noise)::

    [second_fault]
    sensor = "p_A"        # p_S p_P p_A p_B T_P y_V y, or the plant's codes 1..7
    kind = 1              # or "offset", "gain", "drift", "stuck", "loss", "noise"
    magnitude = 3.2e5     # offset in the sensor's unit, gain factor, drift rate, noise sigma
    time = 20.0           # onset [s]
    seed = 1              # noise stream of kind 6

The recorded column of that sensor is what the FaultManager saw (the plant's true values
stay in ``<sensor>_true``).
"""

import math

import numpy as np

from faultmanager.classes import SENSORS

KINDS = {"offset": 1, "gain": 2, "drift": 3, "stuck": 4, "loss": 5, "noise": 6}


def _code(value, table, what):
    if isinstance(value, str):
        if value not in table:
            raise ValueError(f"second_fault: unknown {what} {value!r}; known: {', '.join(table)}")
        return table[value]
    return int(value)


class SecondFault:
    """``apply(k, tk, values)``: the faulty value of one sensor written into ``values`` (a row)."""

    def __init__(self, spec, column_of):
        """``spec``: the scenario's ``second_fault`` table; ``column_of(name)``: the column of a
        sensor in the rows that :meth:`apply` alters."""
        spec = dict(spec)
        sensor = spec.pop("sensor")
        self.sensor = SENSORS[_code(sensor, {s: i + 1 for i, s in enumerate(SENSORS)}, "sensor") - 1]
        self.kind = _code(spec.pop("kind", 1), KINDS, "kind")
        if not 1 <= self.kind <= 6:
            raise ValueError(f"second_fault: kind must be 1..6, not {self.kind}")
        self.magnitude = float(spec.pop("magnitude", 0.0))
        self.time = float(spec.pop("time"))
        self.rng = np.random.default_rng(int(spec.pop("seed", 1)))
        if spec:
            raise ValueError(f"second_fault: unknown keys {', '.join(sorted(spec))}")
        self.column = column_of(self.sensor)
        self.stuck = None
        self.last = math.nan

    def apply(self, k, tk, values):
        """Alter ``values[column]`` of the sample at ``tk`` (in place) once the fault has set in."""
        c = self.column
        m = float(values[c])
        if tk < self.time - 1e-9:
            self.last = m
            return
        kind = self.kind
        if kind == 1:
            m += self.magnitude
        elif kind == 2:
            m *= self.magnitude
        elif kind == 3:
            m += self.magnitude * (tk - self.time)
        elif kind == 4:
            if self.stuck is None:
                self.stuck = self.last if math.isfinite(self.last) else m
            m = self.stuck
        elif kind == 5:
            m = math.nan
        else:
            m += self.magnitude * float(self.rng.standard_normal())
        values[c] = m
