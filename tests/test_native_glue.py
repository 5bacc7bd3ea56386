"""The FMI 2.0 glue shared by the native FMUs (fmus/common) and their build (servoaxis/fmubuild/native.py).

* the state machine: every fmi2 function that takes an instance refuses, with
  fmi2Error and a logged message naming it, a call in a state outside its mask
  (the table FMI2_CALLS of fmi2Functions.c, read here: the test follows the
  table, so a function added without a check or a mask fails it);
* get/set by value reference from the generated tables: unknown, not settable,
  out of range, fixed and tunable parameters;
* the generated header follows the modelDescription; the <SourceFiles> are checked;
* the build fails on a compiler warning and every binary declares libm.
"""

from __future__ import annotations

import ctypes
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from ctypes import byref, c_double, c_int, c_size_t, c_uint, c_void_p

import pytest

from servoaxis import paths
from servoaxis.fmubuild import native

GLUE = paths.COMMON_C / "fmi2Functions.c"
STATES = [
    "instantiated",
    "initializationMode",
    "eventMode",
    "continuousTimeMode",
    "stepComplete",
    "terminated",
    "error",
]
MASK_BITS = {
    "S_INST": {"instantiated"},
    "S_INIT": {"initializationMode"},
    "S_EVENT": {"eventMode"},
    "S_CONT": {"continuousTimeMode"},
    "S_STEP": {"stepComplete"},
    "S_TERM": {"terminated"},
    "S_ERROR": {"error"},
    "S_ANY": set(STATES),
    "S_NEVER": set(),
}
INTERFACES = {"IF_ME": {"ME"}, "IF_CS": {"CS"}, "IF_BOTH": {"ME", "CS"}}
# the states each interface has (CS never passes through event or continuous-time mode)
REACHABLE = {
    "CS": ["instantiated", "initializationMode", "stepComplete", "terminated", "error"],
    "ME": ["instantiated", "initializationMode", "eventMode", "continuousTimeMode", "terminated", "error"],
}


def call_table():
    """{function: (allowed states, interfaces)} from the FMI2_CALLS table of fmi2Functions.c."""
    text = GLUE.read_text()
    block = text[text.index("#define FMI2_CALLS(X)") : text.index("#define CALL_ID")]
    table = {}
    for name, mask, interfaces in re.findall(r"X\((\w+),\s*([^,]+?),\s*(IF_\w+)\)", block):
        states = set().union(*(MASK_BITS[m.strip()] for m in mask.split("|")))
        table["fmi2" + name] = (states, INTERFACES[interfaces])
    return table


def test_the_table_covers_every_exported_function_but_the_instance_free_ones(fmu_paths, tmp_path):
    if shutil.which("nm") is None:
        pytest.skip("no nm")
    table = call_table()
    for model, fmu in fmu_paths.items():
        with zipfile.ZipFile(fmu) as zf:
            so = tmp_path / f"{model}.so"
            so.write_bytes(zf.read(f"binaries/linux64/{model}.so"))
        out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
        exported = set(re.findall(r"\b(fmi2\w+)$", out, re.M))
        assert exported - set(table) == {"fmi2Instantiate", "fmi2GetVersion", "fmi2GetTypesPlatform"}, model
        assert set(table) <= exported, model


# ---------------------------------------------------------------------------
# driving an instance into each state, raw calls
# ---------------------------------------------------------------------------


class Instance:
    """One instance through fmpy (its logger prints the FMU's messages), called raw."""

    def __init__(self, unzipped, kind):
        from fmpy.fmi2 import FMU2Model, FMU2Slave

        cls = FMU2Slave if kind == "CS" else FMU2Model
        ident = (unzipped.md.coSimulation if kind == "CS" else unzipped.md.modelExchange).modelIdentifier
        self.kind = kind
        self.u = unzipped
        self.fmu = cls(
            guid=unzipped.md.guid, unzipDirectory=unzipped.dir, modelIdentifier=ident, instanceName=f"glue_{kind}"
        )
        self.fmu.instantiate()
        self.c = self.fmu.component

    def raw(self, name, *args):
        """``name(instance, *args)``; plain ints go as 64-bit words (fit for both the size_t and
        the int parameters on x86-64), pointers and doubles as given."""
        f = self.fmu.dll[name]  # a new function object each time: fmpy's own keep their argtypes
        f.restype = c_int
        return f(c_void_p(self.c), *[c_size_t(a) if isinstance(a, int) else a for a in args])

    def go(self, state):
        """Bring the fresh instance to ``state`` with legal calls."""
        if state == "instantiated":
            return
        if state == "error":
            assert self.raw("fmi2CancelStep") == 3  # refused in every state: leaves it in error
            return
        assert self.raw("fmi2SetupExperiment", 0, c_double(0.0), c_double(0.0), 0, c_double(0.0)) == 0
        assert self.raw("fmi2EnterInitializationMode") == 0
        if state == "initializationMode":
            return
        assert self.raw("fmi2ExitInitializationMode") == 0
        if self.kind == "ME" and state in ("continuousTimeMode", "terminated"):
            info = (ctypes.c_byte * 64)()
            assert self.raw("fmi2NewDiscreteStates", info) == 0
            assert self.raw("fmi2EnterContinuousTimeMode") == 0
        if state == "terminated":
            assert self.raw("fmi2Terminate") == 0

    def free(self):
        self.fmu.freeInstance()


def arguments(name, nx):
    """Plausible arguments of every fmi2 function after the instance (valid pointers and sizes)."""
    vr = (c_uint * 1)(1)
    real, integer = (c_double * 16)(), (c_int * 16)()
    ptr = (c_void_p * 1)()
    size = c_size_t()
    states = (c_double * max(nx, 1))()
    if name in ("fmi2GetReal", "fmi2SetReal"):
        return vr, 1, real
    if name.startswith(("fmi2GetInteger", "fmi2SetInteger", "fmi2GetBoolean", "fmi2SetBoolean")) and not name.endswith(
        "Status"
    ):
        return vr, 1, integer
    if name in ("fmi2GetString", "fmi2SetString"):
        return vr, 0, ptr
    return {
        "fmi2SetDebugLogging": (0, 0, None),
        "fmi2SetupExperiment": (0, c_double(0.0), c_double(0.0), 0, c_double(0.0)),
        "fmi2GetFMUstate": (ptr,),
        "fmi2SetFMUstate": (ptr,),
        "fmi2FreeFMUstate": (ptr,),
        "fmi2SerializedFMUstateSize": (None, byref(size)),
        "fmi2SerializeFMUstate": (None, real, 0),
        "fmi2DeSerializeFMUstate": (real, 0, ptr),
        "fmi2GetDirectionalDerivative": (vr, 0, vr, 0, real, real),
        "fmi2NewDiscreteStates": ((ctypes.c_byte * 64)(),),
        "fmi2CompletedIntegratorStep": (0, byref(integer), byref(integer)),
        "fmi2SetTime": (c_double(0.0),),
        "fmi2SetContinuousStates": (states, nx),
        "fmi2GetDerivatives": (states, nx),
        "fmi2GetEventIndicators": (real, 0),
        "fmi2GetContinuousStates": (states, nx),
        "fmi2GetNominalsOfContinuousStates": (states, nx),
        "fmi2SetRealInputDerivatives": (vr, 0, integer, real),
        "fmi2GetRealOutputDerivatives": (vr, 0, integer, real),
        "fmi2DoStep": (c_double(0.0), c_double(1e-3), 1),
        "fmi2GetStatus": (0, byref(integer)),
        "fmi2GetRealStatus": (2, byref(real)),
        "fmi2GetIntegerStatus": (0, byref(integer)),
        "fmi2GetBooleanStatus": (3, byref(integer)),
        "fmi2GetStringStatus": (0, ptr),
    }.get(name, ())


@pytest.mark.parametrize(
    "model, kind", [("HydraulicServoAxis", "CS"), ("HydraulicServoAxis", "ME"), ("PositionController", "CS")]
)
def test_every_function_refuses_the_states_outside_its_mask(request, capsys, model, kind):
    unzipped = request.getfixturevalue("plant" if model == "HydraulicServoAxis" else "controller")
    nx = len(unzipped.md.derivatives)
    checked, problems = 0, []
    for name, (allowed, interfaces) in call_table().items():
        if name == "fmi2FreeInstance":
            continue
        for state in REACHABLE[kind]:
            if kind in interfaces and state in allowed:
                continue
            inst = Instance(unzipped, kind)
            try:
                inst.go(state)
                capsys.readouterr()
                status = inst.raw(name, *arguments(name, nx))
                log = capsys.readouterr().out
                if kind not in interfaces:
                    expect = f"{name}: not a function of {'Co-Simulation' if kind == 'CS' else 'Model Exchange'}"
                else:
                    expect = f"{name}: not allowed in state '{state}'"
                if status != 3 or expect not in log:
                    problems.append(f"{name} in {state}: status {status}, log {log.strip()!r}")
                # the refusal leaves the instance in the error state
                inst.raw("fmi2DoStep", c_double(0.0), c_double(1e-3), 1)
                after = capsys.readouterr().out
                if kind == "CS" and "not allowed in state 'error'" not in after:
                    problems.append(f"{name} in {state}: not in the error state afterwards ({after.strip()!r})")
                checked += 1
            finally:
                inst.free()
    assert not problems, "\n".join(problems)
    assert checked > 40


@pytest.mark.parametrize("kind", ["CS", "ME"])
def test_the_allowed_calls_of_a_whole_run_pass_and_reset_leaves_the_error_state(plant, capsys, kind):
    inst = Instance(plant, kind)
    try:
        inst.go("initializationMode")
        assert inst.raw("fmi2ExitInitializationMode") == 0
        real = (c_double * 1)()
        vr = (c_uint * 1)(plant.vr["y_true"])
        assert inst.raw("fmi2GetReal", vr, 1, real) == 0 and real[0] == 0.15
        assert inst.raw("fmi2CancelStep") == 3
        assert "fmi2CancelStep: not " in capsys.readouterr().out  # in no state, and no ME function
        assert inst.raw("fmi2GetReal", vr, 1, real) == 0  # getters stay allowed in error
        assert inst.raw("fmi2Terminate") == 3  # FMI 2.0: not from the error state
        assert inst.raw("fmi2Reset") == 0
        inst.go("initializationMode")
        assert inst.raw("fmi2ExitInitializationMode") == 0
        if kind == "CS":
            assert inst.raw("fmi2DoStep", c_double(0.0), c_double(1e-3), 1) == 0
        assert inst.raw("fmi2Terminate") == 0
        assert inst.raw("fmi2GetReal", vr, 1, real) == 0
    finally:
        inst.free()


# ---------------------------------------------------------------------------
# get/set by value reference (common/variables.c on the generated lists)
# ---------------------------------------------------------------------------


def test_set_checks_settable_range_and_the_parameters_variability(plant, controller, capsys):
    from fmpy.fmi1 import FMICallException

    s = plant.slave("vars")
    try:
        with pytest.raises(FMICallException):
            s.setReal([plant.vr["y_true"]], [0.1])  # an output
        assert "variable 20 cannot be set now" in capsys.readouterr().out
        s.reset()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.setReal([9999], [0.0])
        assert "fmi2SetReal: unknown value reference 9999" in capsys.readouterr().out
        s.reset()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.setInteger([plant.vr["n_substeps_min"]], [0])  # min 1
        assert "value of variable 205 out of range" in capsys.readouterr().out
        s.reset()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.setInteger([plant.vr["n_substeps_min"]], [7])
        s.exitInitializationMode()
        assert s.getInteger([plant.vr["n_substeps_min"]]) == [7]
        with pytest.raises(FMICallException):  # fixed: only before the end of initialization
            s.setReal([plant.vr["m_load"]], [60.0])
        assert "variable 166 cannot be set now" in capsys.readouterr().out
    finally:
        s.freeInstance()
    c = controller.slave("gains")
    try:
        c.setReal([controller.vr["K_p"]], [100.0])  # tunable: also after initialization
        assert c.getReal([controller.vr["K_p"]]) == [100.0]
        with pytest.raises(FMICallException):
            c.setReal([controller.vr["u_overlap"]], [2.0])  # max 1 in the modelDescription
        assert "value of variable 13 out of range" in capsys.readouterr().out
    finally:
        c.freeInstance()


@pytest.mark.parametrize("model", native.MODELS)
def test_generated_header_follows_the_model_description(model):
    xml = paths.model_description(model).read_text()
    header = native.variables_header(xml, model)
    root = ET.fromstring(xml)
    for sv in root.iter("ScalarVariable"):
        cname = native._c_name(sv.get("name"))
        assert f"    VR_{cname} = {sv.get('valueReference')}," in header, sv.get("name")
        if sv.get("causality") == "parameter":
            typ = "double" if sv.find("Real") is not None else "int"
            tunable = 1 if sv.get("variability") == "tunable" else 0
            assert f"    {typ} {cname};" in header and f"X({cname}, {tunable})" in header
    assert native._c_name("der(p_S_true)") == "der_p_S_true"
    flag = (
        '<ScalarVariable name="flag" valueReference="900" causality="parameter" variability="fixed"'
        ' description="a Boolean parameter"><Boolean start="true"/></ScalarVariable>'
    )
    with_flag = native.variables_header(xml.replace("</ModelVariables>", flag + "</ModelVariables>"), model)
    assert "#define FMU_PARAMETERS_Boolean(X) \\\n    X(flag, 0)" in with_flag
    assert all(d in with_flag for d in ("START_flag (1)", "MIN_flag (0)", "MAX_flag (1)", "    int flag;"))
    with pytest.raises(ValueError, match="needs min and max"):
        native.variables_header(re.sub(r' min="[^"]*"', "", xml, count=0), model)


def test_source_files_must_list_what_is_shipped():
    xml = paths.model_description("PositionController").read_text()
    sources = native._sources("PositionController")
    native.check_source_files(xml, sources, "PositionController")
    with pytest.raises(ValueError, match="SourceFiles"):
        native.check_source_files(xml, {**sources, "extra.c": b""}, "PositionController")
    with pytest.raises(ValueError, match="SourceFiles"):
        native.check_source_files(xml.replace('<File name="solver.c"/>', ""), sources, "PositionController")


# ---------------------------------------------------------------------------
# the build: warnings are errors, libm is declared
# ---------------------------------------------------------------------------


def test_a_compiler_warning_fails_the_build(controller, tmp_path):
    src = tmp_path / "PositionController"
    shutil.copytree(controller.dir, src)
    shutil.rmtree(src / "binaries")
    with open(src / "sources" / "model.c", "a") as f:
        f.write("\nint model_unused_probe(int a) { int b; return a; }\n")
    (tmp_path / "build").mkdir()
    with pytest.raises(RuntimeError, match=r"unused variable .b. \[-Werror=unused-variable\]"):
        native.compile_binary(src, tmp_path / "build", tmp_path / "build.log")


@pytest.mark.skipif(shutil.which("readelf") is None, reason="no readelf")
@pytest.mark.parametrize("model", native.MODELS)
def test_binary_declares_libm(fmu_paths, tmp_path, model):
    with zipfile.ZipFile(fmu_paths[model]) as zf:
        so = tmp_path / f"{model}.so"
        so.write_bytes(zf.read(f"binaries/linux64/{model}.so"))
    dyn = subprocess.run(["readelf", "-d", str(so)], capture_output=True, text=True, check=True).stdout
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[([^]]+)\]", dyn)
    assert "libm.so.6" in needed, f"{model}.so declares only {needed}"
