"""Generic pythonfmu slave whose interface comes from the authored modelDescription.

Part of every Python-backed FMU of the project (copied into the FMU's private
package ``<unique>_pkg`` next to the core; it imports pythonfmu from there as
``.pythonfmu``). A subclass says only how FMI variables map to its core
(:attr:`XmlSlave.INPUT_ARGS`, :attr:`XmlSlave.OUTPUTS`, :meth:`make_core`);
this class does the rest:

* reads ``resources/modelDescription.xml`` (the authored file, with the
  build's GUID) and registers exactly its variables, value references and
  start values, so the XML and the code cannot disagree;
* keeps one value array per FMI type indexed by value reference (Real,
  Integer and Boolean in ctypes arrays, i.e. C memory); ``get_*`` is a
  lookup, ``do_step`` calls generated code that writes every output once
  (no per-step name lookups, no per-step allocation beyond the core's own);
* hands those arrays to the FMU's shim after initialisation (:func:`_fast_claim`):
  the shim then serves fmi2Set/Get* of inputs and outputs from C memory and
  calls :meth:`XmlSlave._fast_step` for fmi2DoStep, one Python call per step
  instead of pythonfmu's two per FMI call (docs/performance.md);
* garbage collection: no collector pause inside a step (see :meth:`_fast_step`);
* never lets an exception escape to pythonfmu's runtime (which would
  release the instance's Python objects and leave dangling pointers): it
  reports it as an fmi2Error message, which the FMU's shim turns into the
  fmi2Error status of the call;
* checks causality/variability on every set, min/max of parameters, and
  that the communication step size equals the sample time ``T_0``;
* FMU state = the pickled core plus the value lists: get/set/serialize
  capture everything the core holds.
"""
import ctypes
import gc
import math
import pickle
import traceback
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

from .pythonfmu.enums import Fmi2Status
from .pythonfmu.fmi2slave import Fmi2Slave

TYPES = ("Real", "Integer", "Boolean", "String")
_STATE_FORMAT = 1
_PARSED = {}  # resources path -> parsed interface (shared by the instances of one FMU)
_MESSAGES = {}  # text -> the one str object handed to the runtime for it
_CTYPES = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "Boolean": ctypes.c_int}
_SERVED_BY_SHIM = ("get_real", "get_integer", "get_boolean", "set_real")
_FAST = []  # the instance whose initialisation just succeeded, until the shim claims it


def _fast_claim():
    """Called by the FMU's shim right after fmi2ExitInitializationMode succeeded (under its lock).

    Returns (step, address of the Real array, its length, Integer address, length,
    Boolean address, length, settable flags of the Real value references in step
    mode) or None. The arrays live as long as the instance (never replaced; the
    shim drops them before fmi2Reset and fmi2FreeInstance).
    """
    if not _FAST:
        return None
    slave = _FAST.pop()
    _FAST.clear()
    cls = type(slave)
    if any(getattr(cls, name) is not getattr(XmlSlave, name) for name in _SERVED_BY_SHIM):
        return None  # a subclass that overrides them wants its own get/set called
    rv, iv, bv = slave._rv, slave._iv, slave._bv
    settable = slave._settable_run["Real"]
    flags = bytes(1 if vr in settable else 0 for vr in range(len(rv)))
    return (slave._fast_step, ctypes.addressof(rv), len(rv), ctypes.addressof(iv), len(iv),
            ctypes.addressof(bv), len(bv), flags)


class Variable:
    __slots__ = ("name", "vr", "type", "causality", "variability", "initial", "start", "min", "max",
                 "description", "unit")

    def __init__(self, sv):
        self.name = sv.get("name")
        self.vr = int(sv.get("valueReference"))
        self.causality = sv.get("causality", "local")
        self.variability = sv.get("variability", "continuous")
        self.initial = sv.get("initial")
        self.description = sv.get("description", "")
        t = next(iter(sv))
        self.type = t.tag
        conv = {"Real": float, "Integer": int, "Boolean": lambda s: s in ("true", "1"), "String": str}[t.tag]
        self.start = conv(t.get("start")) if t.get("start") is not None else None
        self.min = conv(t.get("min")) if t.get("min") is not None and t.tag != "Boolean" else None
        self.max = conv(t.get("max")) if t.get("max") is not None and t.tag != "Boolean" else None
        self.unit = t.get("unit")


class Interface:
    """The variables of a modelDescription.xml, grouped for the slave."""

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.guid = root.get("guid")
        self.model_name = root.get("modelName")
        self.variables = [Variable(sv) for sv in root.find("ModelVariables")]
        self.by_name = {v.name: v for v in self.variables}
        self.size = {t: 0 for t in TYPES}
        for v in self.variables:
            self.size[v.type] = max(self.size[v.type], v.vr + 1)
        de = root.find("DefaultExperiment")
        self.step_size = float(de.get("stepSize")) if de is not None and de.get("stepSize") else None
        cats = root.find("LogCategories")
        self.log_categories = {c.get("name"): c.get("description", "") for c in cats} if cats is not None else {}

    @classmethod
    def of(cls, resources):
        path = str(Path(resources) / "modelDescription.xml")
        iface = _PARSED.get(path)
        if iface is None:
            iface = _PARSED[path] = cls(path)
        return iface


def _describe(exc):
    """One line: the exception and where it was raised (innermost frame)."""
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno} in {tb[-1].name})" if tb else ""
    return "".join(traceback.format_exception_only(type(exc), exc)).strip() + where


class XmlSlave(Fmi2Slave):
    """pythonfmu slave registered from resources/modelDescription.xml; subclass per FMU."""

    #: names of the Real inputs, in the order of the core's step() arguments
    INPUT_ARGS = ()
    #: output name -> Python expression on the core ``m`` (e.g. ``"m.r[0]"``)
    OUTPUTS = {}
    #: expressions on the core ``m`` whose change is logged after a step (category logEvents)
    EVENTS = ()
    #: name of the parameter that is the sample time (the step size must equal it)
    SAMPLE_TIME = "T_0"
    #: relative tolerance on step size == sample time
    STEP_TOL = 1e-9

    # ------------------------------------------------------------------ setup
    def __init__(self, **kwargs):
        self._broken = None
        try:
            super().__init__(**kwargs)
            iface = self._iface = Interface.of(self.resources)
            self.modelName = iface.model_name
            self.log_categories = dict(iface.log_categories)
            self._values = {t: (_CTYPES[t] * iface.size[t])() if t in _CTYPES else [None] * iface.size[t]
                            for t in TYPES}
            self._rv, self._iv, self._bv, self._sv = (self._values[t] for t in TYPES)
            cfg = {t: set() for t in TYPES}
            run = {t: set() for t in TYPES}
            self._params = []
            for v in iface.variables:
                self._values[v.type][v.vr] = v.start if v.start is not None else {
                    "Real": 0.0, "Integer": 0, "Boolean": False, "String": ""}[v.type]
                if v.causality == "input":
                    cfg[v.type].add(v.vr)
                    run[v.type].add(v.vr)
                elif v.causality == "parameter" and v.variability != "constant":
                    cfg[v.type].add(v.vr)
                    if v.variability == "tunable":
                        run[v.type].add(v.vr)
                    self._params.append(v)
            self._settable_cfg = {t: frozenset(s) for t, s in cfg.items()}
            self._settable_run = {t: frozenset(s) for t, s in run.items()}
            self._settable = self._settable_cfg
            self._bounded = {t: {v.vr: v for v in self._params if v.type == t and (v.min is not None or v.max is not None)}
                             for t in TYPES}
            self._compile()
            self._phase = "instantiated"
            self._time = 0.0
            self._core = None
            self._core_params = None
            self._lazy = True          # outputs are rebuilt from the parameters before reading
            self._T0 = None
        except BaseException as exc:  # noqa: BLE001 - nothing may escape to the runtime
            self._broken = f"instantiation failed: {_describe(exc)}"
            if not hasattr(self, "log_queue"):
                self.log_queue = []
            self._error(self._broken)

    def _compile(self):
        """Generate the step and output-refresh functions from the interface."""
        iface = self._iface
        args = []
        for name in self.INPUT_ARGS:
            v = iface.by_name[name]
            if v.causality != "input" or v.type != "Real":
                raise ValueError(f"{name} must be a Real input in modelDescription.xml")
            args.append(f"rv[{v.vr}]")
        missing = [v.name for v in iface.variables if v.causality == "output" and v.name not in self.OUTPUTS]
        extra = [n for n in self.OUTPUTS if n not in iface.by_name]
        if missing or extra:
            raise ValueError(f"outputs of modelDescription.xml without a source: {missing}; "
                             f"sources without an output: {extra}")
        arr = {"Real": "rv", "Integer": "iv", "Boolean": "bv", "String": "sv"}
        lines = ["def _out(m, rv, iv, bv, sv):"]
        items = sorted((iface.by_name[n].type, iface.by_name[n].vr, expr) for n, expr in self.OUTPUTS.items())
        # group runs "X[0], X[1], ..." on consecutive value references into one slice assignment
        i = 0
        while i < len(items):
            t, vr, expr = items[i]
            base, idx = _indexed(expr)
            j = i + 1
            if base is not None and idx == 0:
                while (j < len(items) and items[j][0] == t and items[j][1] == vr + (j - i)
                       and _indexed(items[j][2]) == (base, j - i)):
                    j += 1
            if j - i > 1:
                lines.append(f"    {arr[t]}[{vr}:{vr + j - i}] = {base}[0:{j - i}]")
            else:
                lines.append(f"    {arr[t]}[{vr}] = {expr}")
                j = i + 1
            i = j
        # the step returns the values of the EVENTS expressions if one of them changed (the
        # facade logs it), else None: one comparison per step instead of an extra Python frame
        lines.append("def _step(m, rv, iv, bv, sv, last):")
        lines.append(f"    m.step({', '.join(args)})")
        lines.append("    _out(m, rv, iv, bv, sv)")
        events = "(" + "".join(e + ", " for e in self.EVENTS) + ")"
        lines.append("def _events(m):")
        lines.append(f"    return {events}")
        if self.EVENTS:
            lines.append(f"    now = {events}")
            lines.append("    if now != last[0]:")
            lines.append("        last[0] = now")
            lines.append("        return now")
        ns = {}
        exec(compile("\n".join(lines) + "\n", f"<{iface.model_name} facade>", "exec"), ns)
        self._out_fn = ns["_out"]
        self._step_fn = ns["_step"]
        self._events_fn = ns["_events"]
        self._events = [None]
        self._source = "\n".join(lines)

    # --------------------------------------------------------- to override
    def make_core(self, params):
        """The core object for parameter values ``{xml name: value}``."""
        raise NotImplementedError

    def event_message(self, time, values):
        """The log text when the EVENTS values changed at ``time``."""
        return f"t = {time:.6f} s: " + ", ".join(f"{e.removeprefix('m.')} = {v}" for e, v in zip(self.EVENTS, values))

    # ---------------------------------------------------------------- logging
    def log(self, msg, status=Fmi2Status.ok, category=None, debug=None):
        # pythonfmu's runtime never releases its references to a message's text
        # (PyObject_GetAttr without Py_DECREF): hand it one object per distinct
        # text, so that repeated messages do not accumulate
        if len(_MESSAGES) < 2000:
            msg = _MESSAGES.setdefault(msg, msg)
        super().log(msg, status, category)

    def _error(self, msg):
        self.log(msg, Fmi2Status.error, "logStatusError")

    def log_event(self, msg):
        self.log(msg, Fmi2Status.ok, "logEvents")

    # ---------------------------------------------------------- core life
    def _param_values(self):
        vals = self._values
        return {v.name: bool(vals[v.type][v.vr]) if v.type == "Boolean" else vals[v.type][v.vr]
                for v in self._params}

    def _ensure_core(self):
        params = self._param_values()
        if self._core is None or params != self._core_params:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                self._core = self.make_core(dict(params))
            for w in caught:  # to the FMI logger, not the host's stderr
                self.log(f"{w.category.__name__}: {w.message}", Fmi2Status.warning, "logStatusWarning")
            self._core_params = params
            self._T0 = float(params[self.SAMPLE_TIME]) if self.SAMPLE_TIME in params else None
            self._events[0] = self._events_fn(self._core)
        self._out_fn(self._core, self._rv, self._iv, self._bv, self._sv)

    # ------------------------------------------------------ FMI: lifecycle
    def setup_experiment(self, start_time=0.0, *args):
        if self._broken:
            return self._error(self._broken)
        self._time = float(start_time)

    def enter_initialization_mode(self, *args):
        if self._broken:
            return self._error(self._broken)
        self._phase = "init"

    def exit_initialization_mode(self):
        if self._broken:
            return self._error(self._broken)
        try:
            self._ensure_core()
            self._phase = "run"
            self._settable = self._settable_run
            self._lazy = False
            self.log_event(f"initialised: {self._core_params}")
            _FAST[:] = [self]
        except BaseException as exc:  # noqa: BLE001
            self._error(f"exitInitializationMode: {_describe(exc)}")

    #: no collection inside a step (see _fast_step); the benchmark switches it off to compare
    GC_OFF_IN_STEP = True

    def _fast_step(self, current_time, step_size):
        """fmi2DoStep through the shim's fast path; True if no message is waiting.

        No collector pause inside a step: the collector is off while the core
        runs (if the host had it on, it is switched back on before returning,
        so a collection the step's allocations call for runs in the host,
        between steps). Nothing process-wide is frozen: in a Python host the
        host's objects stay collectable.
        """
        if self.GC_OFF_IN_STEP and _gc_isenabled():
            _gc_disable()
            try:
                self.do_step(current_time, step_size)
            finally:
                _gc_enable()
        else:
            self.do_step(current_time, step_size)
        return not self.log_queue

    def do_step(self, current_time, step_size):
        T0 = self._T0
        if T0 is not None and abs(step_size - T0) > self.STEP_TOL * T0:
            self._error(f"doStep refused at t = {current_time!r}: communication step size {step_size!r} s "
                        f"differs from the sample time T_0 = {T0!r} s (the FMU is a sampled system; "
                        f"set the master's step size to T_0)")
            return True
        try:
            changed = self._step_fn(self._core, self._rv, self._iv, self._bv, self._sv, self._events)
            self._time = current_time + step_size
            if changed is not None:
                self.log_event(self.event_message(current_time + step_size, changed))
        except BaseException as exc:  # noqa: BLE001
            self._error(f"doStep at t = {current_time!r}: {_describe(exc)}")
        return True

    def terminate(self):
        pass

    # ----------------------------------------------------- FMI: get / set
    def _get(self, t, vrs):
        try:
            if self._lazy:
                if self._broken:
                    raise RuntimeError(self._broken)
                self._ensure_core()
            vals = self._values[t]
            if vrs and min(vrs) < 0:
                raise IndexError("negative value reference")
            return list(map(vals.__getitem__, vrs))
        except BaseException as exc:  # noqa: BLE001
            self._error(f"get{t}({list(vrs)}): {_describe(exc)}")
            return [{"Real": math.nan, "Integer": 0, "Boolean": False, "String": ""}[t]] * len(vrs)

    def get_real(self, vrs):
        rv = self._rv
        try:
            return list(map(rv.__getitem__, vrs)) if not self._lazy and min(vrs, default=0) >= 0 else self._get("Real", vrs)
        except BaseException:  # noqa: BLE001
            return self._get("Real", vrs)

    def get_integer(self, vrs):
        return self._get("Integer", vrs)

    def get_boolean(self, vrs):
        return self._get("Boolean", vrs)

    def get_string(self, vrs):
        return self._get("String", vrs)

    def _set(self, t, vrs, values):
        try:
            if self._broken:
                raise RuntimeError(self._broken)
            settable = self._settable[t]
            if not settable.issuperset(vrs):
                bad = [v for v in vrs if v not in settable]
                names = [v.name for v in self._iface.variables if v.type == t and v.vr in bad]
                raise ValueError(f"{t} value reference(s) {bad} {names} cannot be set "
                                 f"{'after initialisation' if self._phase == 'run' else 'at all'} "
                                 f"(only inputs{'' if self._phase == 'run' else ' and parameters'})")
            vals = self._values[t]
            bounded = self._bounded[t]
            for vr, x in zip(vrs, values):
                v = bounded.get(vr)
                if v is not None and ((v.min is not None and not x >= v.min) or (v.max is not None and not x <= v.max)):
                    raise ValueError(f"{v.name} = {x!r} is outside [{v.min!r}, {v.max!r}]")
                vals[vr] = x
        except BaseException as exc:  # noqa: BLE001
            self._error(f"set{t}: {_describe(exc)}")

    def set_real(self, vrs, values):
        if self._phase == "run":   # the per-step path: inputs only
            try:
                if self._settable_run["Real"].issuperset(vrs):
                    rv = self._rv
                    for vr, x in zip(vrs, values):
                        rv[vr] = x
                    return
            except BaseException:  # noqa: BLE001
                pass
        self._set("Real", vrs, values)

    def set_integer(self, vrs, values):
        self._set("Integer", vrs, values)

    def set_boolean(self, vrs, values):
        self._set("Boolean", vrs, [bool(x) for x in values])

    def set_string(self, vrs, values):
        self._set("String", vrs, values)

    # ----------------------------------------------------------- FMU state
    def _get_fmu_state(self):
        try:
            if self._broken:
                raise RuntimeError(self._broken)
            values = {t: list(v) for t, v in self._values.items()}
            return pickle.dumps((_STATE_FORMAT, self._iface.guid, self._phase, self._time, self._core,
                                 self._core_params, self._T0, self._lazy, values), protocol=5)
        except BaseException as exc:  # noqa: BLE001
            self._error(f"getFMUstate: {_describe(exc)}")
            return b""

    def _set_fmu_state(self, state):
        try:
            fmt, guid, phase, time, core, core_params, T0, lazy, values = pickle.loads(state)
            if fmt != _STATE_FORMAT or guid != self._iface.guid:
                raise ValueError(f"the state was saved by another FMU (guid {guid}, this is {self._iface.guid})")
            self._phase, self._time, self._core, self._core_params, self._T0, self._lazy = (
                phase, time, core, core_params, T0, lazy)
            self._settable = self._settable_run if phase == "run" else self._settable_cfg
            for t in TYPES:  # in place: the lists stay the ones the generated code gets
                self._values[t][:] = values[t]
        except BaseException as exc:  # noqa: BLE001
            self._error(f"setFMUstate: {_describe(exc)}")

    @staticmethod
    def _fmu_state_to_bytes(state):
        return state if isinstance(state, bytes) else bytes(state)

    @staticmethod
    def _fmu_state_from_bytes(data):
        return bytes(data)


_gc_isenabled, _gc_disable, _gc_enable = gc.isenabled, gc.disable, gc.enable


def _indexed(expr):
    """("m.r", 3) for "m.r[3]", else (None, None)."""
    if expr.endswith("]") and "[" in expr:
        base, _, idx = expr[:-1].rpartition("[")
        if idx.isdigit():
            return base, int(idx)
    return None, None
