"""The benchmark's floors: Python-backed FMUs that copy their inputs to their outputs.

Built by ``servoaxis bench`` (servoaxis/bench/fmu.py) with the same packaging,
shim and generic facade (:mod:`.xmlslave`) as FaultManager.fmu, so that their
round trip is what the FMI machinery costs before any fault management:

* :class:`InterfaceFloorSlave`: FaultManager.fmu's own modelDescription (the
  same variables, value references and types), the core replaced by a copy
  of the seven inputs into the first seven Real outputs. The benchmark's
  call sequence (set the 7 inputs, doStep, get every output) is then the
  same, value for value, as against FaultManager.fmu;
* :class:`FloorSlave`: one input ``x``, one output ``y`` (the narrowest round
  trip: what one FMI call of each kind costs).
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


class CopyInputs:
    """Outputs per type as plain lists; step() copies the inputs to the first Real outputs."""

    def __init__(self, n_real, n_int, n_bool):
        self.real = [0.0] * n_real
        self.int = [0] * n_int
        self.bool = [False] * n_bool

    def step(self, *x):
        self.real[0 : len(x)] = x


class InterfaceFloorSlave(XmlSlave):
    """Any modelDescription: its Real inputs, in order, copied to its first Real outputs."""

    def _compile(self):
        outs = sorted((v for v in self._iface.variables if v.causality == "output"), key=lambda v: v.vr)
        self.INPUT_ARGS = tuple(v.name for v in self._iface.variables if v.causality == "input" and v.type == "Real")
        lists = {"Real": "real", "Integer": "int", "Boolean": "bool"}
        count = dict.fromkeys(lists, 0)
        outputs = {}
        for v in outs:
            outputs[v.name] = f"m.{lists[v.type]}[{count[v.type]}]"
            count[v.type] += 1
        self.OUTPUTS = outputs
        self._counts = (count["Real"], count["Integer"], count["Boolean"])
        super()._compile()

    def make_core(self, params):
        return CopyInputs(*self._counts)
