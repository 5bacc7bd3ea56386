"""Co-simulation master: plant -> FaultManager -> controller -> plant at T_0.

The loop of one sample k (time t_k = k T_0):

1. read the plant's measured outputs at t_k;
2. the FaultManager (FMU, or the core called directly) takes them and the
   valve command u(t_{k-1}) that acted over the sample just ended (its spool
   residual; ``u_available`` is set unless the scenario says otherwise) and
   does its step, giving y_C(t_k);
3. the controller takes y_ref(t_k) and y_C(t_k) and gives u(t_k);
4. the plant holds u over [t_k, t_k + T_0) and integrates to t_{k+1}.

So u acts one sample after the measurement it is computed from, as on a
digital controller with zero-order hold. Without a FaultManager, y_C = y.

Variables are wired by name: the plant's outputs p_S ... y are the
FaultManager's inputs of the same names. Every output of every FMU is
recorded; :func:`simulate` returns a numpy structured array (field ``time``
first) that :func:`write_result` writes as Parquet or CSV.

The per-step calls go straight to the FMU's C functions with preallocated
ctypes buffers: fmpy's convenience methods build new arrays on every call,
which would cost more than the plant's physics.
"""

import atexit
import ctypes
import functools
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy.fmi2 import FMU2Slave

from faultmanager.classes import SENSORS

from ..paths import FMU_DIR
from . import extraction, loads, trajectories

_extracted = {}


def _unzip(path):
    """An FMU unzipped (shared by all processes, :mod:`.extraction`) and its model description,
    read once per process (campaign workers run many simulations)."""
    path = Path(path).resolve()
    key = (str(path), path.stat().st_mtime_ns)
    if key not in _extracted:
        # one extraction per FMU content for all workers and campaigns (extraction.py)
        folder = extraction.unzipped(path)
        _extracted[key] = (str(folder), extraction.model_description(folder))
    return _extracted[key]


class _Port:
    """A fixed list of variables of one FMI type with preallocated buffers."""

    def __init__(self, slave, variables, ctype, getter, setter):
        self.names = [v.name for v in variables]
        n = len(variables)
        self.n = n
        self.vr = (ctypes.c_uint * n)(*[v.valueReference for v in variables])
        self.values = (ctype * n)()
        self._get = slave._functions[getter]
        self._set = slave._functions[setter]
        self._c = slave.component
        self._slave = None  # the Slave, set by Slave.ports (for raw calls)

    def get(self):
        status = self._get(self._c, self.vr, self.n, self.values)
        if status > 1:
            raise RuntimeError(f"{self._get.__name__} failed with status {status}")
        return self.values

    def set(self, values):
        self.values[:] = values
        status = self._set(self._c, self.vr, self.n, self.values)
        if status > 1:
            raise RuntimeError(f"{self._set.__name__} failed with status {status}")


_TYPES = {
    "Real": (ctypes.c_double, "fmi2GetReal", "fmi2SetReal"),
    "Integer": (ctypes.c_int, "fmi2GetInteger", "fmi2SetInteger"),
    "Boolean": (ctypes.c_int, "fmi2GetBoolean", "fmi2SetBoolean"),
    "Enumeration": (ctypes.c_int, "fmi2GetInteger", "fmi2SetInteger"),
}


class Slave:
    """One instantiated co-simulation FMU with fast access to its inputs and outputs."""

    def __init__(self, path, instance_name=None, parameters=None, logging_on=False):
        unzipdir, md = _unzip(path)
        self.model_description = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.name = instance_name or md.coSimulation.modelIdentifier
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        self.fmu.instantiate(loggingOn=logging_on)
        self._do_step = self.fmu._functions["fmi2DoStep"]
        self._component = self.fmu.component
        try:
            self._initialise(parameters)
        except BaseException:  # a refused parameter: no instance left behind
            self.fmu.freeInstance()
            raise

    def _initialise(self, parameters):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in (parameters or {}).items():
            self.set_value(name, value)
        self.fmu.exitInitializationMode()

    def reset(self, parameters=None):
        """fmi2Reset, then initialise again with ``parameters``: the instance as new (FMI 2.0: a
        reset instance has its start values), without loading the library and instantiating."""
        status = self.fmu._functions["fmi2Reset"](self._component)
        if status > 1:
            raise RuntimeError(f"{self.name}: fmi2Reset failed with status {status}")
        self._initialise(parameters)

    def set_value(self, name, value):
        try:
            v = self.variables[name]
        except KeyError:
            raise KeyError(f"{self.name} has no variable {name!r}") from None
        if v.type == "Real":
            self.fmu.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.fmu.setInteger([v.valueReference], [int(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean([v.valueReference], [bool(value)])
        else:
            self.fmu.setString([v.valueReference], [str(value)])

    def ports(self, names):
        """Group ``names`` by FMI type: list of (_Port, positions of its names in ``names``)."""
        groups = {}
        for i, name in enumerate(names):
            groups.setdefault(self.variables[name].type, []).append(i)
        result = []
        for typ, idx in groups.items():
            ctype, getter, setter = _TYPES[typ]
            port = _Port(self.fmu, [self.variables[names[i]] for i in idx], ctype, getter, setter)
            port._slave = self
            result.append((port, idx))
        return result

    def outputs(self):
        return [v.name for v in self.model_description.modelVariables if v.causality == "output"]

    def do_step(self, t, h):
        status = self._do_step(self._component, t, h, 1)
        if status > 1:
            raise RuntimeError(f"{self.name}: fmi2DoStep at t = {t} failed with status {status}")

    def raw_do_step(self):
        """``do_step(t, h, 1) -> status`` straight on the C function (own ctypes prototype; a
        ``functools.partial`` in C, no Python frame per call). The caller checks the status."""
        f = self.fmu.dll["fmi2DoStep"]  # a new function object: fmpy's own keeps its argtypes
        f.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        f.restype = ctypes.c_int
        return functools.partial(f, self._component)

    def free(self):
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


class _Instances:
    """Instantiated FMUs kept for the next simulation of the same process (``simulate(...,
    reuse=True)``; campaign workers run thousands). A reused instance is reset (fmi2Reset) and
    initialised with the new run's parameters: loading an FMU's library and instantiating it cost
    more than the physics of a 1-s run. An instance whose run failed is freed, not kept."""

    def __init__(self):
        self._idle = {}
        atexit.register(self.clear)  # free them while the interpreter (and ctypes) still runs

    def acquire(self, path, name, parameters):
        path = Path(path).resolve()
        key = (str(path), path.stat().st_mtime_ns, name)
        idle = self._idle.get(key)
        if idle:
            slave = idle.pop()
            try:
                slave.reset(parameters)
            except Exception:
                slave.free()
                raise
        else:
            slave = Slave(path, name, parameters)
        slave._pool_key = key
        return slave

    def release(self, slave, ok):
        key = getattr(slave, "_pool_key", None)
        if not ok or key is None:
            slave.free()
            return
        status = slave.fmu._functions["fmi2Terminate"](slave._component)
        if status > 1:
            slave.fmu.freeInstance()
        else:
            self._idle.setdefault(key, []).append(slave)

    def clear(self):
        idle, self._idle = self._idle, {}
        for slaves in idle.values():
            for slave in slaves:
                slave.fmu.freeInstance()

    def forget(self):
        """In a forked child: the parent's idle instances are copies of the parent's, not this
        process's to reset or free (a campaign worker forked from a process that ran simulations).
        Dropped, not freed: a Slave frees its instance only when told to."""
        self._idle = {}


INSTANCES = _Instances()
if hasattr(os, "register_at_fork"):  # (POSIX)
    os.register_at_fork(after_in_child=INSTANCES.forget)


def _raw_call(slave, function, names):
    """``call(address) -> status``: fmi2Get/Set<Type> of ``names`` on the values at ``address``.

    An own ctypes prototype of the C function taking the values as a plain
    address, so that the loop can point it into a row of the result array;
    bound as a ``functools.partial`` (called in C, no Python frame per call).
    The caller checks the returned status (see :func:`_check`).
    """
    f = slave.fmu.dll[function]  # a new function object: fmpy's own keeps its argtypes
    f.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    f.restype = ctypes.c_int
    vrs = (ctypes.c_uint * len(names))(*[slave.variables[n].valueReference for n in names])
    call = functools.partial(f, slave._component, ctypes.addressof(vrs), len(names))
    call.keep = vrs  # the value references must outlive the call
    return call


def _check(status, slave, t):
    """Raise if an FMI call of ``slave`` at ``t`` returned more than fmi2Warning. ``status`` is
    the bitwise OR of one sample's return codes: 0/1 (ok/warning) OR'ed stay <= 1, anything
    else (discard 2, error 3, fatal 4, pending 5) makes it > 1."""
    if status > 1:
        raise RuntimeError(
            f"{slave.name}: an FMI call at t = {t} failed (status {status}; "
            f"run with logging on to see the FMU's message)"
        )


def _raw_set(slave, names):
    return _raw_call(slave, "fmi2SetReal", names)


def _raw_get(slave, names):
    return _raw_call(slave, "fmi2GetReal", names)


def _concat(lists):
    return [x for xs in lists for x in xs]


class _Reader:
    """Reads a list of variables of mixed types; ``names`` are ordered by FMI type
    so that each type's values land in one contiguous slice of ``buffer``."""

    def __init__(self, slave, names):
        order = {"Real": 0, "Integer": 1, "Enumeration": 1, "Boolean": 2, "String": 3}
        self.names = sorted(names, key=lambda n: order[slave.variables[n].type])
        self.buffer = np.zeros(len(self.names))
        self._slices = []
        for port, idx in slave.ports(self.names):
            dtype = np.float64 if port.values._type_ is ctypes.c_double else np.int32
            view = np.frombuffer(port.values, dtype=dtype)
            self._slices.append((port, self.buffer[idx[0] : idx[-1] + 1], view))

    def raw_reads(self, first_column):
        """[(get(address), byte offset)]: each Real group read straight into a row of float64
        whose column ``first_column`` holds ``names[0]``."""
        reads = []
        for port, _target, _view in self._slices:
            if port.values._type_ is ctypes.c_double:
                col = first_column + self.names.index(port.names[0])
                reads.append((_raw_call(port._slave, "fmi2GetReal", port.names), col * 8))
        return reads

    def raw_int_reads(self, first_column, n_rows):
        """[(get(address), int32 array [n_rows, group size], column slice)] of the non-Real groups:
        the loop reads each group straight into row k of its own int32 array (copied into the
        float64 columns once, after the run)."""
        out = []
        for port, _target, _view in self._slices:
            if port.values._type_ is not ctypes.c_double:
                col = first_column + self.names.index(port.names[0])
                getter = _TYPES[port._slave.variables[port.names[0]].type][1]
                out.append(
                    (
                        _raw_call(port._slave, getter, port.names),
                        np.zeros((n_rows, port.n), np.int32),
                        slice(col, col + port.n),
                    )
                )
        return out

    def read(self):
        for port, target, view in self._slices:
            port.get()
            target[:] = view
        return self.buffer


class CoreFaultManager:
    """The fault-management core behind the same calls as the FaultManager FMU.

    Lets a scenario run with the core called directly (for speed, debugging,
    and to show the FMU computes the same thing).
    """

    def __init__(self, parameters=None):
        from faultmanager import Manager
        from faultmanager.interface import OUTPUTS, output_getter, params_from_interface

        self.manager = Manager(params_from_interface(parameters or {}))
        self.names = list(OUTPUTS)
        self._outputs = output_getter(self.names)
        self.buffer = np.zeros(len(self.names))

    def step(self, sensors, u=0.0):
        m = self.manager
        m.step(*sensors, u)
        self.buffer[:] = self._outputs(m)
        return self.buffer


@dataclass
class Scenario:
    """One closed-loop run: trajectory, plant faults and parameters, stop time."""

    name: str = "scenario"
    stop_time: float = 20.0
    T_0: float = 1e-3
    trajectory: dict = None
    plant: dict = None
    fault_manager: dict = None
    controller: dict = None
    use_fault_manager: str = "fmu"  # "fmu", "core" or "none"
    load: dict = None  # F_load(t) profile (servoaxis.sim.loads); None: no load
    second_fault: dict = None  # a second sensor fault injected by the harness (sim/second_fault.py)

    @classmethod
    def from_dict(cls, data):
        known = {k: data[k] for k in cls.__dataclass_fields__ if k in data}
        unknown = set(data) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown scenario keys: {', '.join(sorted(unknown))}")
        return cls(**known)

    @classmethod
    def from_toml(cls, path):
        import tomllib

        with open(path, "rb") as f:
            data = tomllib.load(f)
        data.setdefault("name", Path(path).stem)
        return cls.from_dict(data)


class _FaultManagerPart:
    """The FaultManager's share of one sample, as one call ``step(k, tk, row) -> status``: the
    sensors of the plant's row in, the outputs into the row, y_C for the controller at
    ``yc_address(k, row)``."""

    names: list = []

    def free(self, close):
        pass


class _NoFaultManager(_FaultManagerPart):
    """Without a FaultManager the controller gets the raw y (y_C = y)."""

    def __init__(self, y_off):
        self.y_off = y_off
        self.step = None

    def yc_address(self, k, row):
        return row + self.y_off


class _FmuFaultManager(_FaultManagerPart):
    """FaultManager.fmu: its FMI calls bound as C partials on the rows of the data array."""

    def __init__(self, fmu_dir, scenario, T_0, open_fmu):
        fm_params = dict(scenario.fault_manager or {})
        fm_params.setdefault("T_0", T_0)
        fm_params.setdefault("u_available", True)  # the loop hands it u(k-1), see the module docstring
        self.slave = open_fmu(fmu_dir / "FaultManager.fmu", "fault_manager", fm_params)
        self.inputs = self.slave.ports(list(SENSORS))
        self.reader = _Reader(self.slave, self.slave.outputs())
        self.names = self.reader.names

    def bind(self, data, plant_col, sensor_index, n_plant, T_0):
        """Bind the calls to the rows of ``data`` (the plant's columns from ``plant_col``)."""
        f8 = data.itemsize
        fm_col = 3 + n_plant
        self.reads = self.reader.raw_reads(fm_col)
        self.int_reads = self.reader.raw_int_reads(fm_col, len(data))
        self.ints = [(get, a.ctypes.data, a.strides[0]) for get, a, _ in self.int_reads]
        order = _concat(idx for _, idx in self.inputs)
        self.set_sensors = _raw_set(self.slave, [SENSORS[i] for i in order])
        cols = [plant_col + sensor_index[i] for i in order]
        self.contiguous = cols == list(range(cols[0], cols[0] + len(cols)))
        self.sensor_off = cols[0] * f8
        self.sensor_cols = cols
        self.sensor_buf = (ctypes.c_double * len(cols))()
        self.yc_off = (fm_col + self.names.index("y_C")) * f8
        self.do_step = self.slave.raw_do_step()
        self.set_u = _raw_set(self.slave, ["u"])
        self.u_zero = (ctypes.c_double * 1)()  # u(-1): the valve starts closed
        self.u_off = 2 * f8
        self.row_bytes = data.strides[0]
        self.data = data
        self.T_0 = T_0
        self.step = self._step

    def _step(self, k, tk, row):
        if self.contiguous:
            st = self.set_sensors(row + self.sensor_off)
        else:
            values = self.data[k]
            buf = self.sensor_buf
            for j, col in enumerate(self.sensor_cols):
                buf[j] = values[col]
            st = self.set_sensors(ctypes.addressof(buf))
        st |= self.set_u(row - self.row_bytes + self.u_off if k else ctypes.addressof(self.u_zero))
        st |= self.do_step(tk, self.T_0, 1)
        for get, off in self.reads:
            st |= get(row + off)
        for get, a_base, a_row in self.ints:
            st |= get(a_base + k * a_row)
        if st > 1:
            _check(st, self.slave, tk)
        return st

    def yc_address(self, k, row):
        return row + self.yc_off

    def free(self, close):
        close(self.slave)


class _CoreFaultManager(_FaultManagerPart):
    """The core called directly, behind the same per-sample call."""

    def __init__(self, scenario, T_0):
        self.core = CoreFaultManager(dict({"u_available": True}, **(scenario.fault_manager or {}), T_0=T_0))
        self.names = self.core.names
        self.yc = (ctypes.c_double * 1)()
        self.yc_addr = ctypes.addressof(self.yc)

    def bind(self, data, plant_col, sensor_index, n_plant, T_0):
        self.data = data
        self.cols = slice(3 + n_plant, 3 + n_plant + len(self.names))
        self.sensor_cols = [plant_col + i for i in sensor_index]
        self.yc_index = self.names.index("y_C")
        self.step = self._step

    def _step(self, k, tk, row):
        data = self.data
        values = data[k]
        out = self.core.step([values[c] for c in self.sensor_cols], data[k - 1, 2] if k else 0.0)
        data[k, self.cols] = out
        self.yc[0] = out[self.yc_index]
        return 0

    def yc_address(self, k, row):
        return self.yc_addr


def _fault_manager(mode, fmu_dir, scenario, T_0, y_off, open_fmu):
    if mode == "fmu":
        return _FmuFaultManager(fmu_dir, scenario, T_0, open_fmu)
    if mode == "core":
        return _CoreFaultManager(scenario, T_0)
    if mode == "none":
        return _NoFaultManager(y_off)
    raise ValueError(f"use_fault_manager must be 'fmu', 'core' or 'none', not {mode!r}")


def _loop(data, times, T_0, plant, plant_reads, plant_ints, fm, controller, set_load=None, load_off=0, inject=None):
    """The per-sample loop (see the module docstring), in place on the rows of ``data``: every FMI
    call reads its Real values from, or writes them to, their column of row k (a pointer into
    ``data``), so a step allocates nothing and copies nothing. The return codes of one sample are
    OR'ed per FMU and checked once (see _check). ``inject``: a second sensor fault
    (:class:`~servoaxis.sim.second_fault.SecondFault`) altering row k before the FaultManager reads it."""
    ctrl_set_ref, ctrl_set_yc, ctrl_step, ctrl_get_u, plant_set_u, plant_step = controller
    row_bytes = data.strides[0]
    base = data.ctypes.data
    u_off = 2 * data.itemsize
    fm_step = fm.step
    yc_address = fm.yc_address
    isfinite = math.isfinite
    last = len(times) - 1
    for k in range(len(times)):
        tk = times[k]
        row = base + k * row_bytes
        st = 0
        for get, off in plant_reads:
            st |= get(row + off)
        for get, a_base, a_row in plant_ints:
            st |= get(a_base + k * a_row)
        if st > 1:
            _check(st, plant, tk)
        if inject is not None:
            inject(k, tk, data[k])
        if fm_step is not None:
            fm_step(k, tk, row)
        st = ctrl_set_ref(row + 8) | ctrl_set_yc(yc_address(k, row)) | ctrl_step(tk, T_0, 1) | ctrl_get_u(row + u_off)
        if st > 1:
            _check(st, controller.slave, tk)
        # Without a FaultManager a lost sensor (NaN) makes u NaN: close
        # the valve rather than hand NaN to the plant.
        if not isfinite(data[k, 2]):
            data[k, 2] = 0.0
        if k < last:
            st = (
                plant_set_u(row + u_off) | plant_step(tk, T_0, 1)
                if set_load is None
                else plant_set_u(row + u_off) | set_load(row + load_off) | plant_step(tk, T_0, 1)
            )
            if st > 1:
                _check(st, plant, tk)


class _ControllerCalls(tuple):
    """(set y_ref, set y_C, doStep, get u) of the controller and (set u, doStep) of the plant."""

    slave = None


def _controller_calls(controller, plant):
    calls = _ControllerCalls(
        (
            _raw_set(controller, ["y_ref"]),
            _raw_set(controller, ["y_C"]),
            controller.raw_do_step(),
            _raw_get(controller, ["u"]),
            _raw_set(plant, ["u"]),
            plant.raw_do_step(),
        )
    )
    calls.slave = controller
    return calls


def _structured(data, names, record):
    if record is not None:
        keep = ["time"] + [name for name in names[1:] if name in set(record)]
        idx = [names.index(name) for name in keep]
        data, names = data[:, idx], keep
    result = np.empty(len(data), dtype=[(name, "f8") for name in names])
    for j, name in enumerate(names):
        result[name] = data[:, j]
    return result


def simulate(scenario, fmu_dir=None, record=None, plant_fmu=None, reuse=False):
    """Run ``scenario`` in closed loop; returns the recorded structured array.

    ``record``: names to keep (default: everything). ``fmu_dir``: where the
    three FMUs are (default build/fmus, or $SERVOAXIS_FMU_DIR). ``plant_fmu``:
    another plant FMU with the contract's variable names (default the project's).
    ``reuse``: take the FMU instances from, and give them back to, this process's
    :data:`INSTANCES` (reset with fmi2Reset between runs; the results are the same,
    tests/test_master.py).
    """
    fmu_dir = Path(fmu_dir or FMU_DIR)
    T_0 = float(scenario.T_0)
    n = int(round(scenario.stop_time / T_0)) + 1
    t = np.arange(n) * T_0
    y_ref = trajectories.make(scenario.trajectory, t)
    ok = False
    open_fmu = INSTANCES.acquire if reuse else Slave

    def close(slave):
        if reuse:
            INSTANCES.release(slave, ok)
        else:
            slave.free()

    plant = open_fmu(plant_fmu or fmu_dir / "HydraulicServoAxis.fmu", "plant", scenario.plant)
    controller = fm = None
    try:
        controller = open_fmu(fmu_dir / "PositionController.fmu", "controller", scenario.controller)
        plant_out = _Reader(plant, plant.outputs())
        plant_col = 3
        fm = _fault_manager(
            scenario.use_fault_manager, fmu_dir, scenario, T_0, (plant_col + plant_out.names.index("y")) * 8, open_fmu
        )
        force = loads.make(scenario.load, t)
        names = ["time", "y_ref", "u"] + plant_out.names + fm.names + ([] if force is None else ["F_load"])
        data = np.empty((n, len(names)))
        data[:, 0] = t
        data[:, 1] = y_ref
        if force is not None:  # the last column; the plant holds F_load(t_k) over the step like u
            data[:, -1] = force
        sensor_index = [plant_out.names.index(s) for s in SENSORS]
        if fm.names:
            fm.bind(data, plant_col, sensor_index, len(plant_out.names), T_0)
        plant_int_reads = plant_out.raw_int_reads(plant_col, n)
        plant_ints = [(get, a.ctypes.data, a.strides[0]) for get, a, _ in plant_int_reads]
        inject = None
        if scenario.second_fault:
            from .second_fault import SecondFault

            inject = SecondFault(scenario.second_fault, lambda s: plant_col + plant_out.names.index(s)).apply
        _loop(
            data,
            t.tolist(),
            T_0,
            plant,
            plant_out.raw_reads(plant_col),
            plant_ints,
            fm,
            _controller_calls(controller, plant),
            None if force is None else _raw_set(plant, ["F_load"]),
            (len(names) - 1) * data.itemsize,
            inject,
        )
        # the Integer/Boolean outputs were read into int32 rows: into their float64 columns once
        for _get, values, cols in plant_int_reads + getattr(fm, "int_reads", []):
            data[:, cols] = values
        ok = True
    finally:
        close(plant)
        if controller is not None:
            close(controller)
        if fm is not None:
            fm.free(close)
    return _structured(data, names, record)


PARQUET_SUFFIXES = (".parquet", ".pq")


def write_result(path, result):
    """Write a result by the path's suffix: ``.parquet`` / ``.pq`` as Parquet (zstd-compressed
    columns, each with its dtype: :func:`read_result` gives back the same array bit for bit),
    anything else as CSV (fmpy.util.read_csv reads it back)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() in PARQUET_SUFFIXES:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({name: np.ascontiguousarray(result[name]) for name in result.dtype.names})
        # byte-stream split (each float's bytes grouped by position) before zstd: the paper's 70 s take
        # 17.6 MB against 26.8 MB with the default dictionary encoding (noisy floats have no repeats)
        pq.write_table(table, path, compression="zstd", use_dictionary=False, use_byte_stream_split=True)
        return path
    from fmpy.util import write_csv

    write_csv(str(path), result)
    return path


def read_result(path):
    """A result written by :func:`write_result` (Parquet or CSV) as a structured array."""
    path = Path(path)
    if path.suffix.lower() in PARQUET_SUFFIXES:
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        columns = {name: table.column(name).to_numpy() for name in table.column_names}
        result = np.empty(table.num_rows, dtype=[(name, col.dtype) for name, col in columns.items()])
        for name, col in columns.items():
            result[name] = col
        return result
    from fmpy.util import read_csv

    return read_csv(str(path))
