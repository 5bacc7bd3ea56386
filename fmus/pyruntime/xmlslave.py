"""Generic facade of a Python-backed FMU: the object the FMU's C shim calls, one per instance.

Part of every Python-backed FMU of the project (copied into the FMU's private package
``<unique>_pkg`` next to the core). No FMI library is involved: the shim
(``fmus/pyruntime/pyfmu_*.c``) implements the FMI 2.0 Co-Simulation API itself and calls the
methods below through CPython's stable ABI; each returns an ``fmi2Status`` (0 ok, 1 warning,
3 error), plus :data:`MESSAGES` when log messages are waiting (:meth:`XmlSlave.pop_log`).

A subclass says only how FMI variables map to its core (:attr:`XmlSlave.INPUT_ARGS`,
:attr:`XmlSlave.OUTPUTS`, :meth:`XmlSlave.make_core`); this class does the rest:

* the variables are those of the FMU's modelDescription.xml, as the build wrote them into
  ``_interface.py`` beside this file (the authored XML stays the single source; no XML parser
  at run time);
* one value array per FMI type indexed by value reference (Real, Integer and Boolean in
  ``array.array``, written through memoryviews; C memory whose addresses :meth:`XmlSlave.layout` hands to the shim,
  which then serves fmi2Get*, fmi2Set* of inputs and the step's time and size as memory
  copies); ``step`` calls generated code that writes every output once;
* garbage collection: no collector pause inside a step (see :meth:`XmlSlave.step`);
* nothing escapes: an exception becomes an fmi2Error with its text;
* checks causality/variability on every set, min/max of parameters, and that the
  communication step size equals the sample time ``T_0``;
* outputs listed in :attr:`XmlSlave.INITIAL` take the value of an input at initialisation
  (before the first step), as the modelDescription's InitialUnknowns declare;
* FMU state = the pickled core plus the value arrays.

Pure Python 3.10+, standard library only (``array``, ``gc``, ``pickle``, ``warnings``): it runs
in whichever interpreter the shim found, the host's or the one the FMU carries.
"""

import gc
import pickle
import warnings
from array import array

from . import _interface

TYPES = ("Real", "Integer", "Boolean", "String")
OK, WARNING, ERROR = 0, 1, 3
#: added to a status when messages are waiting
MESSAGES = 0x10
_STATE_FORMAT = 2
_TYPECODE = {"Real": "d", "Integer": "i", "Boolean": "i"}
_ZERO = {"Real": 0.0, "Integer": 0, "Boolean": 0, "String": ""}
_gc_isenabled, _gc_disable, _gc_enable = gc.isenabled, gc.disable, gc.enable


class Variable:
    __slots__ = ("name", "vr", "type", "causality", "variability", "initial", "start", "min", "max")

    def __init__(self, name, vr, type_, causality, variability, initial, start, min_, max_):
        self.name, self.vr, self.type = name, vr, type_
        self.causality, self.variability, self.initial = causality, variability, initial
        self.start, self.min, self.max = start, min_, max_


class Interface:
    """The variables of the FMU's modelDescription.xml (from ``_interface.py``)."""

    def __init__(self, module):
        self.model_name = module.MODEL_NAME
        self.variables = [Variable(*v) for v in module.VARIABLES]
        self.by_name = {v.name: v for v in self.variables}
        self.size = {t: 0 for t in TYPES}
        for v in self.variables:
            self.size[v.type] = max(self.size[v.type], v.vr + 1)
        self.step_size = module.STEP_SIZE


_IFACE = Interface(_interface)


def _describe(exc):
    """One line: the exception and where it was raised (innermost frame; no traceback module)."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    where = ""
    if tb is not None:
        code = tb.tb_frame.f_code
        where = f" (at {code.co_filename.rsplit('/', 1)[-1]}:{tb.tb_lineno} in {code.co_name})"
    text = str(exc)
    return f"{type(exc).__name__}: {text}{where}" if text else f"{type(exc).__name__}{where}"


def _guid(resources):
    try:
        with open(f"{resources}/modelDescription.xml", "rb") as f:
            xml = f.read(8192)
        i = xml.index(b' guid="') + 7
        return xml[i : xml.index(b'"', i)].decode()
    except (OSError, ValueError):
        return None


class XmlSlave:
    """The facade of one instance; subclass per FMU."""

    #: names of the Real inputs, in the order of the core's step() arguments
    INPUT_ARGS = ()
    #: output name -> Python expression on the core ``m`` (e.g. ``"m.r[0]"``)
    OUTPUTS = {}
    #: output name -> input name: the output's value until the first step (InitialUnknowns)
    INITIAL = {}
    #: expressions on the core ``m`` whose change is logged after a step (category logEvents)
    EVENTS = ()
    #: name of the parameter that is the sample time (the step size must equal it)
    SAMPLE_TIME = "T_0"
    #: relative tolerance on step size == sample time
    STEP_TOL = 1e-9
    #: no collection inside a step (see step); the benchmark switches it off to compare
    GC_OFF_IN_STEP = True

    # ------------------------------------------------------------------ setup
    def __init__(self, resources, instance_name="instance"):
        self.resources = resources
        self.instance_name = instance_name
        self._log = []
        self._broken = None
        self._core = None
        try:
            iface = self._iface = _IFACE
            self._guid = _guid(resources)
            # the memory: one array.array per numeric type, never resized (the shim holds its
            # address; an exported memoryview makes resizing impossible anyway); the code writes
            # through the memoryview, whose item store is ~35 % cheaper than the array's
            self._arrays = {t: array(_TYPECODE[t], [0]) * iface.size[t] for t in _TYPECODE}
            self._values = {t: memoryview(self._arrays[t]) if t in _TYPECODE else [""] * iface.size[t] for t in TYPES}
            self._rv, self._iv, self._bv, self._sv = (self._values[t] for t in TYPES)
            self._inputs = {t: array("B", [0]) * max(iface.size[t], 1) for t in _TYPECODE}
            self._ctl = array("d", [0.0, 0.0])
            cfg = {t: set() for t in TYPES}
            run = {t: set() for t in TYPES}
            self._params = []
            for v in iface.variables:
                if v.causality == "input":
                    cfg[v.type].add(v.vr)
                    run[v.type].add(v.vr)
                    if v.type in self._inputs:
                        self._inputs[v.type][v.vr] = 1
                elif v.causality == "parameter" and v.variability != "constant":
                    cfg[v.type].add(v.vr)
                    if v.variability == "tunable":
                        run[v.type].add(v.vr)
                    self._params.append(v)
            self._settable_cfg = {t: frozenset(s) for t, s in cfg.items()}
            self._settable_run = {t: frozenset(s) for t, s in run.items()}
            self._bounded = {
                t: {v.vr: v for v in self._params if v.type == t and (v.min is not None or v.max is not None)}
                for t in TYPES
            }
            self._initial = [(iface.by_name[o].vr, iface.by_name[i].vr) for o, i in self.INITIAL.items()]
            self._compile()
            self._start_values()
        except BaseException as exc:  # noqa: BLE001 - nothing may escape to the shim
            self._broken = f"instantiation failed: {_describe(exc)}"
            self._error(self._broken)

    def _start_values(self):
        for v in self._iface.variables:
            self._values[v.type][v.vr] = v.start if v.start is not None else _ZERO[v.type]
        self._phase = "instantiated"
        self._settable = self._settable_cfg
        self._time = 0.0
        self._core = None
        self._core_params = None
        self._T0 = None

    def _compile(self):
        """Generate the step and output functions from the interface."""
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
            raise ValueError(
                f"outputs of modelDescription.xml without a source: {missing}; sources without an output: {extra}"
            )
        arr = {"Real": "rv", "Integer": "iv", "Boolean": "bv", "String": "sv"}
        lines = ["def _out(m, rv, iv, bv, sv):"]
        # one local per list the outputs index into (m.r[0], m.r[1], ... -> r = m.r; r[0], r[1])
        bases = {}
        for name in self.OUTPUTS:
            base, _idx = _indexed(self.OUTPUTS[name])
            if base is not None and base not in bases:
                bases[base] = f"_l{len(bases)}"
                lines.append(f"    {bases[base]} = {base}")
        for name, expr in sorted(
            self.OUTPUTS.items(), key=lambda kv: (iface.by_name[kv[0]].type, iface.by_name[kv[0]].vr)
        ):
            v = iface.by_name[name]
            base, idx = _indexed(expr)
            src = f"{bases[base]}[{idx}]" if base is not None else expr
            lines.append(f"    {arr[v.type]}[{v.vr}] = {src}")
        if len(lines) == 1:
            lines.append("    pass")
        # the step returns the values of the EVENTS expressions if one of them changed (the
        # facade logs it), else None: one comparison per step instead of an extra Python frame
        # (the output stores inlined: one Python frame less per step)
        body = lines[1:]
        lines.append("def _step(m, rv, iv, bv, sv, last):")
        lines.append(f"    m.step({', '.join(args)})")
        lines += [x for x in body if x != "    pass"]
        events = "(" + "".join(e + ", " for e in self.EVENTS) + ")"
        if self.EVENTS:
            lines.append(f"    now = {events}")
            lines.append("    if now != last[0]:")
            lines.append("        last[0] = now")
            lines.append("        return now")
        lines.append("def _events(m):")
        lines.append(f"    return {events}")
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
    def log(self, msg, status=OK, category="logAll"):
        if len(self._log) < 1000:
            self._log.append(f"{int(status)}|{category}|{msg}")

    def _error(self, msg):
        self.log(msg, ERROR, "logStatusError")
        return self._ret(ERROR)

    def log_event(self, msg):
        self.log(msg, OK, "logEvents")

    def _ret(self, status):
        return status | MESSAGES if self._log else status

    # ----------------------------------------------------- called by the shim
    def pop_log(self):
        """The oldest waiting message as "status|category|text", or None."""
        return self._log.pop(0) if self._log else None

    def status(self):
        return self._ret(ERROR if self._broken else OK)

    def layout(self):
        """(address, length) of the Real, Integer, Boolean arrays, the control block [t, h], and
        the addresses of the per-type input flags (value references the shim may write itself)."""

        def addr(a):
            return a.buffer_info()[0]

        arr = self._arrays
        return (
            addr(arr["Real"]),
            len(self._rv),
            addr(arr["Integer"]),
            len(self._iv),
            addr(arr["Boolean"]),
            len(self._bv),
            addr(self._ctl),
            addr(self._inputs["Real"]),
            addr(self._inputs["Integer"]),
            addr(self._inputs["Boolean"]),
        )

    def _param_values(self):
        vals = self._values
        return {v.name: bool(vals[v.type][v.vr]) if v.type == "Boolean" else vals[v.type][v.vr] for v in self._params}

    def _ensure_core(self):
        params = self._param_values()
        if self._core is None or params != self._core_params:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                self._core = self.make_core(dict(params))
            for w in caught:  # to the FMI logger, not the host's stderr
                self.log(f"{w.category.__name__}: {w.message}", WARNING, "logStatusWarning")
            self._core_params = params
            self._T0 = float(params[self.SAMPLE_TIME]) if self.SAMPLE_TIME in params else None
            self._events[0] = self._events_fn(self._core)
        rv = self._rv
        self._out_fn(self._core, rv, self._iv, self._bv, self._sv)
        for out, inp in self._initial:  # before the first step: as the InitialUnknowns say
            rv[out] = rv[inp]

    def setup_experiment(self, start_time=0.0):
        if self._broken:
            return self._error(self._broken)
        self._time = float(start_time)
        return self._ret(OK)

    def enter_initialization_mode(self):
        if self._broken:
            return self._error(self._broken)
        self._phase = "init"
        return self._ret(OK)

    def refresh(self):
        """Bring the outputs up to date before a get outside step mode."""
        if self._phase == "run" or self._broken:
            return self._ret(OK)
        try:
            self._ensure_core()
            return self._ret(OK)
        except BaseException as exc:  # noqa: BLE001
            return self._error(f"reading before initialisation: {_describe(exc)}")

    def exit_initialization_mode(self):
        if self._broken:
            return self._error(self._broken)
        try:
            self._ensure_core()
            self._phase = "run"
            self._settable = self._settable_run
            self.log_event(f"initialised: {self._core_params}")
            return self._ret(OK)
        except BaseException as exc:  # noqa: BLE001
            return self._error(f"exitInitializationMode: {_describe(exc)}")

    def step(self):
        """fmi2DoStep: time and step size are in the control block the shim wrote.

        No collector pause inside a step: the collector is off while the core runs (if the
        host had it on, it is switched back on before returning, so a collection the step's
        allocations call for runs in the host, between steps). Nothing process-wide is frozen:
        in a Python host the host's objects stay collectable.
        """
        ctl = self._ctl
        t = ctl[0]
        h = ctl[1]
        T0 = self._T0
        if T0 is not None and abs(h - T0) > self.STEP_TOL * T0:
            return self._error(
                f"doStep refused at t = {t!r}: communication step size {h!r} s "
                f"differs from the sample time T_0 = {T0!r} s (the FMU is a sampled system; "
                f"set the master's step size to T_0)"
            )
        off = self.GC_OFF_IN_STEP and _gc_isenabled()
        if off:
            _gc_disable()
        try:
            changed = self._step_fn(self._core, self._rv, self._iv, self._bv, self._sv, self._events)
            self._time = t + h
            if changed is not None:
                self.log_event(self.event_message(t + h, changed))
        except BaseException as exc:  # noqa: BLE001
            return self._error(f"doStep at t = {t!r}: {_describe(exc)}")
        finally:
            if off:
                _gc_enable()
        return MESSAGES if self._log else OK

    def terminate(self):
        return self._ret(OK)

    def reset(self):
        if self._broken:
            return self._error(self._broken)
        self._start_values()
        self._events[0] = None
        return self._ret(OK)

    # ----------------------------------------------------- set / get (not per step)
    def set(self, kind, vrs, values):
        """fmi2Set<kind> of anything but inputs: ``vrs`` and ``values`` are the C arrays' bytes."""
        try:
            if self._broken:
                raise RuntimeError(self._broken)
            vrs = memoryview(vrs).cast("I").tolist()
            if kind == "String":
                values = [s.decode("utf-8", "replace") for s in values.split(b"\0")[: len(vrs)]]
            else:
                values = memoryview(values).cast(_TYPECODE[kind]).tolist()
                if kind == "Boolean":
                    values = [1 if x else 0 for x in values]
            settable = self._settable[kind]
            if not settable.issuperset(vrs):
                bad = [v for v in vrs if v not in settable]
                names = [v.name for v in self._iface.variables if v.type == kind and v.vr in bad]
                raise ValueError(
                    f"{kind} value reference(s) {bad} {names} cannot be set "
                    f"{'after initialisation' if self._phase == 'run' else 'at all'} "
                    f"(only inputs{'' if self._phase == 'run' else ' and parameters'})"
                )
            vals = self._values[kind]
            bounded = self._bounded[kind]
            for vr, x in zip(vrs, values):
                v = bounded.get(vr)
                if v is not None and ((v.min is not None and not x >= v.min) or (v.max is not None and not x <= v.max)):
                    raise ValueError(f"{v.name} = {x!r} is outside [{v.min!r}, {v.max!r}]")
            for vr, x in zip(vrs, values):
                vals[vr] = x
            return self._ret(OK)
        except BaseException as exc:  # noqa: BLE001
            return self._error(f"set{kind}: {_describe(exc)}")

    def get_string(self, vrs):
        try:
            sv = self._sv
            return (self._ret(OK), *[sv[vr] for vr in memoryview(vrs).cast("I").tolist()])
        except BaseException as exc:  # noqa: BLE001
            return (self._error(f"getString: {_describe(exc)}"),)

    # ----------------------------------------------------------- FMU state
    def get_state(self):
        try:
            if self._broken:
                raise RuntimeError(self._broken)
            values = {t: v.tolist() if t in _TYPECODE else list(v) for t, v in self._values.items()}
            return pickle.dumps(
                (
                    _STATE_FORMAT,
                    self._guid,
                    self._phase,
                    self._time,
                    self._core,
                    self._core_params,
                    self._T0,
                    self._events[0],
                    values,
                ),
                protocol=4,
            )
        except BaseException as exc:  # noqa: BLE001
            self._error(f"getFMUstate: {_describe(exc)}")
            return b""

    def set_state(self, state):
        try:
            fmt, guid, phase, time, core, core_params, T0, events, values = pickle.loads(state)
            if fmt != _STATE_FORMAT or guid != self._guid:
                raise ValueError(f"the state was saved by another FMU (guid {guid}, this is {self._guid})")
            self._phase, self._time, self._core, self._core_params, self._T0 = phase, time, core, core_params, T0
            self._events[0] = events
            self._settable = self._settable_run if phase == "run" else self._settable_cfg
            for t in TYPES:  # in place: the shim holds the arrays' addresses
                self._values[t][:] = array(_TYPECODE[t], values[t]) if t in _TYPECODE else values[t]
            return self._ret(OK)
        except BaseException as exc:  # noqa: BLE001
            return self._error(f"setFMUstate: {_describe(exc)}")


def _indexed(expr):
    """("m.r", 3) for "m.r[3]", else (None, None)."""
    if expr.endswith("]") and "[" in expr:
        base, _, idx = expr[:-1].rpartition("[")
        if idx.isdigit():
            return base, int(idx)
    return None, None
