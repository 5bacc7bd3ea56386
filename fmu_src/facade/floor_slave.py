"""The benchmark's floor: a pythonfmu FMU that copies its input ``x`` to its output ``y``.

Built by ``servoaxis bench`` (harness/bench_fmu.py) with the same packaging,
shim and generic facade (:mod:`.xmlslave`) as FaultManager.fmu, so that its
round trip is what the FMI machinery costs before any fault management.
"""
from .xmlslave import XmlSlave


class Copy:
    def __init__(self):
        self.y = 0.0

    def step(self, x):
        self.y = x


class FloorSlave(XmlSlave):
    INPUT_ARGS = ("x",)
    OUTPUTS = {"y": "m.y"}

    def make_core(self, params):
        return Copy()
