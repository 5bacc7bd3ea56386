"""FaultManager.fmu (and a probe Python FMU) in a Python host: fmpy, in one process.

State roll-back and serialization, errors from Python -> fmi2Error with a
message, an exception that escapes the facade does not crash the host (reset
recovers), logging categories, several Python FMUs (and two versions of one) in
one process, many instantiate/free cycles, y_C and y_hat at initialisation.
"""

import math
import sys
import textwrap
import zipfile

import pytest

from faultmanager.classes import SENSORS  # noqa: E402
from servoaxis import paths  # noqa: E402

ROOT = paths.ROOT

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from servoaxis.fmubuild import pyfmu  # noqa: E402

INPUTS = SENSORS


@pytest.fixture(scope="module")
def fm(tmp_path_factory):
    path = pyfmu.build_faultmanager(tmp_path_factory.mktemp("fm_rt"))
    return path, read_model_description(str(path)), extract(str(path))


def _callbacks(logger):
    """fmi2CallbackFunctions that route the FMU's messages to ``logger`` (kept alive by the caller)."""
    from fmpy import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    return cb


class Inst:
    def __init__(self, fm, name="fm", logger=None, logging=False):
        path, md, unz = fm
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        kw = {}
        if logger is not None:
            kw["fmiCallLogger"] = None
        self.f = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier="FaultManager", instanceName=name)
        if logger is not None:
            self._cb = _callbacks(logger)
            self.f.instantiate(callbacks=self._cb, loggingOn=logging)
        else:
            self.f.instantiate(loggingOn=logging)
        self.inputs = [self.vr[n] for n in INPUTS]
        self.t = 0.0

    def init(self, **params):
        self.f.setupExperiment(startTime=0.0)
        self.f.enterInitializationMode()
        for k, v in params.items():
            self.f.setReal([self.vr[k]], [v])
        self.f.exitInitializationMode()

    def step(self, k):
        t = k * 1e-3
        s = math.sin(2 * math.pi * 0.5 * t)
        self.f.setReal(
            self.inputs,
            [
                80e5,
                79.5e5,
                40e5 + 5e5 * s,
                30e5 - 5e5 * s,
                313.15,
                2e-4 * s,
                0.15 + 0.05 * math.sin(2 * math.pi * 0.5 * t - 1.0),
            ],
        )
        self.f.doStep(t, 1e-3)

    def outputs(self):
        reals = [v.valueReference for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"]
        ints = [v.valueReference for v in self.md.modelVariables if v.causality == "output" and v.type == "Integer"]
        bools = [v.valueReference for v in self.md.modelVariables if v.causality == "output" and v.type == "Boolean"]
        return self.f.getReal(reals), self.f.getInteger(ints), self.f.getBoolean(bools)

    def free(self):
        self.f.freeInstance()


def test_get_set_state_rolls_back_exactly(fm):
    a = Inst(fm)
    a.init()
    for k in range(1500):
        a.step(k)
    s = a.f.getFMUstate()
    for k in range(1500, 3000):
        a.step(k)
    first = a.outputs()
    a.f.setFMUstate(s)
    for k in range(1500, 3000):
        a.step(k)
    assert a.outputs() == first
    blob = a.f.serializeFMUstate(s)
    a.f.freeFMUstate(s)
    b = Inst(fm, "fresh")
    b.init()
    s2 = b.f.deSerializeFMUstate(blob)
    b.f.setFMUstate(s2)
    for k in range(1500, 3000):
        b.step(k)
    assert b.outputs() == first
    b.f.freeFMUstate(s2)
    a.free()
    b.free()


def test_state_holds_the_whole_core():
    # the FMU state is the pickled core: every attribute the core holds is in it
    import pickle

    from faultmanager import Manager, Params

    m = Manager(Params())
    for k in range(300):
        m.step(80e5, 79.5e5, 40e5, 30e5, 313.15, 1e-4 * math.sin(k / 50), 0.15)
    m2 = pickle.loads(pickle.dumps(m))
    for k in range(300):
        args = (80e5, 79.5e5, 40e5 + k, 30e5, 313.15, 1e-4 * math.sin(k / 30), 0.15 + 1e-5 * k)
        m.step(*args)
        m2.step(*args)
    assert (m.y_C, m.y_hat, m.r, m.degrees, m.theta_pos) == (m2.y_C, m2.y_hat, m2.r, m2.degrees, m2.theta_pos)


def test_parameters_apply_and_are_checked(fm):
    msgs = []
    a = Inst(fm, logger=lambda env, name, status, cat, msg: msgs.append((status, cat.decode(), msg.decode())))
    a.f.setupExperiment(startTime=0.0)
    a.f.enterInitializationMode()
    with pytest.raises(FMICallException):
        a.f.setReal([a.vr["lambda"]], [1.5])  # outside [min, max]
    assert any(s == 3 and "lambda" in m and "outside" in m for s, _c, m in msgs)
    a.free()
    b = Inst(fm)
    b.init(T_0=2e-3)
    with pytest.raises(FMICallException):
        b.f.doStep(0.0, 1e-3)  # step size must equal T_0
    b.free()


def test_non_finite_inputs_never_make_y_c_nan(fm):
    a = Inst(fm)
    a.init()
    for k in range(200):
        a.step(k)
    vals = [float("nan"), float("inf"), -float("inf")]
    for k in range(200, 800):
        u = [80e5, 79.5e5, 40e5, 30e5, 313.15, 1e-4, 0.15]
        u[k % 7] = vals[k % 3]
        a.f.setReal(a.inputs, u)
        a.f.doStep(k * 1e-3, 1e-3)
        y_C = a.f.getReal([a.vr["y_C"]])[0]
        assert math.isfinite(y_C), (k, u)
    a.free()


def test_logging_is_quiet_unless_asked_and_filtered_by_category(fm):
    msgs = []
    log = lambda env, name, status, cat, msg: msgs.append((status, cat.decode() if cat else "", msg.decode()))  # noqa: E731
    a = Inst(fm, logger=log, logging=False)
    a.init()
    for k in range(3000):
        a.step(k)
    assert msgs == []
    a.free()
    b = Inst(fm, logger=log, logging=True)
    b.f.setDebugLogging(True, ["logEvents"])
    b.init()
    for k in range(3000):
        b.step(k)
    assert msgs and {c for _s, c, _m in msgs} == {"logEvents"}
    msgs.clear()
    b.f.setDebugLogging(True, ["logStatusWarning"])
    for k in range(3000, 3100):
        b.step(k)
    assert all(c == "logStatusWarning" for _s, c, _m in msgs)
    b.free()


# ------------------------------------------------------------------ a probe FMU

# Written out in full, deliberately, although all but its parameter ``mode`` is the modelDescription
# of the bench's floor FMU (src/servoaxis/bench/fmu.py, FLOOR_XML): a test FMU's XML reads on its own
# here, one ScalarVariable per line as the standard writes them, and the bench's may change freely.
PROBE_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Probe" guid="{00000000-0000-0000-0000-000000000000}"
  description="test probe" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Probe" canHandleVariableCommunicationStepSize="false"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions><Unit name="1"/><Unit name="s"><BaseUnit s="1"/></Unit></UnitDefinitions>
  <LogCategories><Category name="logEvents"/><Category name="logStatusError"/><Category name="logStatusWarning"/></LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" description="in" causality="input" variability="continuous"><Real unit="1" start="0.0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" description="out" causality="output" variability="discrete"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="T_0" valueReference="2" description="sample time" causality="parameter" variability="fixed" initial="exact"><Real unit="s" start="0.001" min="1e-6" max="1"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" description="0 ok, 1 core raises, 2 step raises past the facade" causality="parameter" variability="fixed" initial="exact"><Integer start="0" min="0" max="2"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="2" dependencies="3 4"/></InitialUnknowns></ModelStructure>
</fmiModelDescription>
"""

PROBE_FACADE = """
from .xmlslave import XmlSlave

GAIN = {gain}


class Core:
    def __init__(self, mode):
        self.mode, self.y = mode, 0.0

    def step(self, x):
        if self.mode == 1:
            raise ValueError("probe core failure")
        self.y = GAIN * x


class ProbeSlave(XmlSlave):
    INPUT_ARGS = ("x",)
    OUTPUTS = {{"y": "m.y"}}

    def make_core(self, params):
        return Core(params["mode"])

    def step(self):
        if self._core is not None and self._core.mode == 2:
            raise RuntimeError("escapes the facade")
        return XmlSlave.step(self)
"""


def build_probe(d, gain):
    d.mkdir(parents=True, exist_ok=True)
    (d / "Probe.xml").write_text(PROBE_XML)
    (d / "probe_slave.py").write_text(textwrap.dedent(PROBE_FACADE.format(gain=gain)))
    fmu = pyfmu.build_python_fmu("Probe", d / "Probe.xml", "probe_slave", "ProbeSlave", {}, d / "out", facade_dir=d)
    return fmu, read_model_description(str(fmu)), extract(str(fmu))


@pytest.fixture(scope="module")
def probes(tmp_path_factory):
    d = tmp_path_factory.mktemp("probe")
    return build_probe(d / "a", 2.0), build_probe(d / "b", 3.0)


def probe(p, name, mode=0, logger=None):
    path, md, unz = p
    f = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier="Probe", instanceName=name)
    if logger is None:
        f.instantiate()
    else:
        f._keep = _callbacks(logger)
        f.instantiate(callbacks=f._keep)
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.setInteger([0], [mode])
    f.exitInitializationMode()
    return f


def test_all_python_fmus_of_the_project_load_in_one_process(fm, probes):
    # FaultManager and two builds of one more Python FMU whose entry files have the same
    # name (Probe): each has its own module, so all three run side by side
    a = Inst(fm)
    a.init()
    pa, pb = probe(probes[0], "pa"), probe(probes[1], "pb")
    for k in range(100):
        a.step(k)
        for f in (pa, pb):
            f.setReal([0], [float(k)])
            f.doStep(k * 1e-3, 1e-3)
    assert pa.getReal([1]) == [2.0 * 99] and pb.getReal([1]) == [3.0 * 99]
    assert math.isfinite(a.f.getReal([a.vr["y_C"]])[0])
    cfgs = [zipfile.ZipFile(p[0]).read("resources/pyfmu.cfg").decode() for p in (fm, *probes)]
    mods = {line.split("=", 1)[1] for c in cfgs for line in c.splitlines() if line.startswith("package=")}
    assert len(mods) == 3 and all(m in sys.modules for m in mods)
    for f in (pa, pb):
        f.terminate()
        f.freeInstance()
    a.free()


def failing_step(probes, name, mode):
    """A probe in ``mode`` whose first doStep fails; (the instance, the (status, message) logged)."""
    msgs = []
    f = probe(probes[0], name, mode=mode, logger=lambda e, n, s, c, m: msgs.append((s, m.decode())))
    f.setReal([0], [1.0])
    with pytest.raises(FMICallException):
        f.doStep(0.0, 1e-3)
    return f, msgs


def reset_and_initialize(f):
    f.reset()  # the FMI way out of the error state
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.exitInitializationMode()


def test_python_exception_becomes_fmi2error_with_its_message(probes):
    f, msgs = failing_step(probes, "err", mode=1)
    assert any(s == 3 and "ValueError: probe core failure" in m for s, m in msgs)
    reset_and_initialize(f)
    f.freeInstance()


def test_an_exception_that_escapes_the_facade_is_an_fmi2error_and_reset_recovers(probes):
    # the shim holds nothing but references to Python objects: an exception that escapes the
    # facade (a bug in a subclass) is reported with its text, the instance goes to the error
    # state (FMI 2.0), fmi2Reset brings it back, nothing is freed twice
    f, msgs = failing_step(probes, "boom", mode=2)
    assert any(s == 3 and "escapes the facade" in m for s, m in msgs)
    with pytest.raises(FMICallException):  # the error state refuses a step, and says so
        f.doStep(0.0, 1e-3)
    assert any("not allowed in state 'error'" in m for _s, m in msgs)
    assert f.getReal([1]) == [0.0]  # reading in the error state is allowed
    reset_and_initialize(f)  # mode 0 again: the start value
    f.setReal([0], [2.0])
    f.doStep(0.0, 1e-3)
    assert f.getReal([1]) == [4.0]
    f.freeInstance()
    g = probe(probes[0], "after")  # other instances are fine
    g.setReal([0], [2.0])
    g.doStep(0.0, 1e-3)
    assert g.getReal([1]) == [4.0]
    g.freeInstance()


def test_many_instantiate_free_cycles_in_a_python_host(fm):
    # pythonfmu's runtime lost a reference to its entry module per fmi2Instantiate (a segfault
    # after ~300 cycles) and leaked ~1 kB per instance: neither here
    import gc
    import resource

    def cycle():
        a = Inst(fm, "cycle")
        a.init()
        for k in range(5):
            a.step(k)
        a.free()

    for _ in range(50):
        cycle()
    gc.collect()
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for _ in range(450):
        cycle()
    gc.collect()
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0 < 20000  # kB


def test_y_c_and_y_hat_start_at_the_input_y(fm):
    # a master that reads y_C before the first step must feed its controller y, not 0 (in an
    # ecospy closed loop a 0 gave u = +1 for one step: a 0.6 mm piston jump)
    a = Inst(fm)
    a.f.setupExperiment(startTime=0.0)
    a.f.enterInitializationMode()
    a.f.setReal(a.inputs, [80e5, 79.5e5, 40e5, 30e5, 313.15, 1e-5, 0.1234])
    y_C, y_hat = a.f.getReal([a.vr["y_C"], a.vr["y_hat"]])
    assert y_C == y_hat == 0.1234  # in initialisation mode already
    a.f.exitInitializationMode()
    assert a.f.getReal([a.vr["y_C"], a.vr["y_hat"]]) == [0.1234, 0.1234]
    a.f.setReal([a.vr["y"]], [0.2])  # no direct feedthrough while stepping
    assert a.f.getReal([a.vr["y_C"]]) == [0.1234]
    a.f.doStep(0.0, 1e-3)
    assert a.f.getReal([a.vr["y_C"]]) == [0.2]  # the core's, after its first sample
    a.free()
