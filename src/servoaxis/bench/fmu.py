"""FMU-level benchmarks: round trip per step, the floor, tail latency, growth with instances.

* :func:`build_floor` builds ``BenchFloor.fmu``: the trivial Python-backed FMU
  (facade ``servoaxis/bench/floor_slave.py``: copies ``x`` to ``y``), packaged
  exactly like FaultManager.fmu (same shim, runtime, generic facade);
* :func:`round_trip` times set inputs + doStep + get outputs per step, either
  through fmpy's convenience methods (``api="fmpy"``) or with raw ctypes calls
  on fmpy's loaded FMU2Slave (``api="raw"``: own prototypes, preallocated
  buffers; what servoaxis.sim.master does);
* :func:`step_times` records every single fmi2DoStep (for percentiles);
* :func:`instances_step_us` steps N instances side by side.
"""

import ctypes
import shutil
import statistics
import tempfile
import time
from math import exp, sqrt
from pathlib import Path

from faultmanager.classes import SENSORS

from ..paths import model_description

INPUTS = SENSORS

FAULTMANAGER_XML = model_description("FaultManager")
#: the floor facades (floor_slave.py) live beside this module
FLOOR_DIR = Path(__file__).resolve().parent

FLOOR_XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BenchFloor" guid="{00000000-0000-0000-0000-000000000000}"
  description="benchmark floor: y = x" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="BenchFloor" canHandleVariableCommunicationStepSize="false"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions><Unit name="1"/><Unit name="s"><BaseUnit s="1"/></Unit></UnitDefinitions>
  <LogCategories><Category name="logEvents"/><Category name="logStatusError"/><Category name="logStatusWarning"/></LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" description="in" causality="input" variability="continuous"><Real unit="1" start="0.0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" description="out = x" causality="output" variability="discrete"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="T_0" valueReference="2" description="sample time" causality="parameter" variability="fixed" initial="exact"><Real unit="s" start="0.001" min="1e-6" max="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="2" dependencies="3"/></InitialUnknowns></ModelStructure>
</fmiModelDescription>
"""


def build_floor(out_dir):
    """BenchFloor.fmu in ``out_dir`` (same packaging and shim as FaultManager.fmu): y = x."""
    from ..fmubuild import pyfmu

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    xml = out_dir / "BenchFloor.xml"
    xml.write_text(FLOOR_XML)
    return pyfmu.build_python_fmu("BenchFloor", xml, "floor_slave", "FloorSlave", {}, out_dir, facade_dir=FLOOR_DIR)


def build_interface_floor(out_dir, xml_path=FAULTMANAGER_XML):
    """BenchFloorFM.fmu in ``out_dir``: FaultManager.fmu's modelDescription (every variable,
    value reference and type) with the inputs copied to the outputs instead of any fault
    management, packaged like FaultManager.fmu."""
    from ..fmubuild import pyfmu

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    xml = Path(xml_path).read_text(encoding="utf-8")
    for old, new in (
        ('modelIdentifier="FaultManager"', 'modelIdentifier="BenchFloorFM"'),
        ('modelName="FaultManager"', 'modelName="BenchFloorFM"'),
    ):
        if old not in xml:
            raise ValueError(f"{xml_path}: no {old}")
        xml = xml.replace(old, new)
    path = out_dir / "BenchFloorFM.xml"
    path.write_text(xml, encoding="utf-8")
    return pyfmu.build_python_fmu(
        "BenchFloorFM", path, "floor_slave", "InterfaceFloorSlave", {}, out_dir, facade_dir=FLOOR_DIR
    )


class Instance:
    """One initialised FMU2Slave with the value references of its inputs and outputs."""

    def __init__(self, fmu_path, inputs, name="bench"):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        md = read_model_description(str(fmu_path))
        self.unzipdir = extract(str(fmu_path), tempfile.mkdtemp(prefix="bench_"))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        self.ins = [vr[n] for n in inputs]
        self.outs = {
            t: [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == t]
            for t in ("Real", "Integer", "Boolean")
        }
        f = self.f = FMU2Slave(
            guid=md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()

    def raw(self):
        """(set(values), do_step(t, h), get()) on the C functions, buffers preallocated."""
        dll, c = self.f.dll, self.f.component

        def proto(name, value_type=ctypes.c_void_p):
            fn = dll[name]
            fn.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, value_type]
            fn.restype = ctypes.c_int
            return fn

        set_real, get_real = proto("fmi2SetReal"), proto("fmi2GetReal")
        get_int, get_bool = proto("fmi2GetInteger"), proto("fmi2GetBoolean")
        do = dll["fmi2DoStep"]
        do.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        do.restype = ctypes.c_int
        vin = (ctypes.c_uint * len(self.ins))(*self.ins)
        xin = (ctypes.c_double * len(self.ins))()
        groups = []
        for fn, t, ct in (
            (get_real, "Real", ctypes.c_double),
            (get_int, "Integer", ctypes.c_int),
            (get_bool, "Boolean", ctypes.c_int),
        ):
            if self.outs[t]:
                groups.append(
                    (
                        fn,
                        (ctypes.c_uint * len(self.outs[t]))(*self.outs[t]),
                        len(self.outs[t]),
                        (ct * len(self.outs[t]))(),
                    )
                )
        n_in = len(self.ins)

        def set_inputs(values):
            xin[:] = values
            if set_real(c, vin, n_in, xin) > 1:
                raise RuntimeError("fmi2SetReal failed")

        def do_step(t, h):
            if do(c, t, h, 1) > 1:
                raise RuntimeError("fmi2DoStep failed")

        def get_outputs():
            for fn, vr, n, buf in groups:
                if fn(c, vr, n, buf) > 1:
                    raise RuntimeError("fmi2Get* failed")

        return set_inputs, do_step, get_outputs

    def fmpy(self):
        f, ins, outs = self.f, self.ins, self.outs
        getters = [
            (g, outs[t])
            for g, t in ((f.getReal, "Real"), (f.getInteger, "Integer"), (f.getBoolean, "Boolean"))
            if outs[t]
        ]

        def set_inputs(values):
            f.setReal(ins, values)

        def get_outputs():
            for g, vr in getters:
                g(vr)

        return set_inputs, f.doStep, get_outputs

    def free(self):
        self.f.terminate()
        self.f.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def replay(calls, rows, t=0.0):
    """Set inputs + doStep (1 ms) + get all outputs for each of ``rows``, from time ``t``, with
    ``calls`` = (set_inputs, do_step, get_outputs) of :meth:`Instance.raw` or :meth:`Instance.fmpy`;
    returns the time after the last step."""
    set_inputs, do_step, get_outputs = calls
    for row in rows:
        set_inputs(row)
        do_step(t, 1e-3)
        get_outputs()
        t += 1e-3
    return t


def round_trip(fmu_path, inputs, rows, api="raw", warmup=500):
    """Mean microseconds per step of set inputs + doStep + get all outputs over ``rows``."""
    inst = Instance(fmu_path, inputs)
    try:
        calls = inst.raw() if api == "raw" else inst.fmpy()
        clock = time.perf_counter
        t = replay(calls, rows[:warmup])
        t0 = clock()
        replay(calls, rows[warmup:], t)
        return (clock() - t0) / (len(rows) - warmup) * 1e6
    finally:
        inst.free()


class _Pauses:
    """Untimed pauses: :meth:`due` (called with the clock in ns) sleeps ``pause_s`` once
    ``every_s`` of wall time has passed since the last pause and returns True if it slept.
    ``every_s`` None or 0: never."""

    def __init__(self, every_s, pause_s):
        self.every_ns = int(every_s * 1e9) if every_s else 0
        self.pause_s = pause_s
        self.next = time.perf_counter_ns() + self.every_ns

    def due(self, now):
        if not self.every_ns or now <= self.next:
            return False
        time.sleep(self.pause_s)
        self.next = time.perf_counter_ns() + self.every_ns
        return True


def step_times(fmu_path, inputs, rows, n_steps, pause_every_s=None, pause_s=0.02):
    """Every single fmi2DoStep time [us] of one instance over ``n_steps`` (rows replayed cyclically);
    inputs set and outputs read each step (raw calls), only the doStep timed.

    ``pause_every_s``: sleep ``pause_s`` (untimed) after that much wall time. A test bed's 1 kHz
    loop idles between its steps; a real-time process (SCHED_FIFO) that never idles is stopped by
    the kernel's RT throttling (sched_rt_runtime_us: 50 ms in every second) - a stall of the
    measurement, not of the FMU."""
    inst = Instance(fmu_path, inputs)
    try:
        set_inputs, do_step, get_outputs = inst.raw()
        clock = time.perf_counter_ns
        out = [0] * n_steps
        m = len(rows)
        t = 0.0
        pauses = _Pauses(pause_every_s, pause_s)
        for k in range(n_steps):
            set_inputs(rows[k % m])
            t0 = clock()
            do_step(t, 1e-3)
            t1 = clock()
            out[k] = t1 - t0
            get_outputs()
            t += 1e-3
            pauses.due(t1)
        return [x * 1e-3 for x in out]
    finally:
        inst.free()


def machine_gaps(seconds, pause_every_s=0.2, pause_s=0.03):
    """The machine's own jitter floor: (longest gap [us], gaps > 1 ms) between consecutive clock
    readings of a Python busy loop over ``seconds`` (untimed pauses as in :func:`step_times`).
    Whatever stalls this loop (hypervisor, interrupts, other real-time work) stalls any step."""
    clock = time.perf_counter_ns
    pauses = _Pauses(pause_every_s, pause_s)
    last = clock()
    end = last + int(seconds * 1e9)
    longest = 0
    over = 0
    while last < end:
        now = clock()
        gap = now - last
        if gap > longest:
            longest = gap
        if gap > 1_000_000:
            over += 1
        last = clock() if pauses.due(now) else now
    return longest * 1e-3, over


def _fixed_work(n):
    """A fixed pure-Python workload (floats, calls, a loop), like a fault-management step."""
    s = 0.0
    for i in range(n):
        s += exp(-1e-3 * i) * sqrt(i + 0.5)
    return s


def machine_work_times(n_steps, median_us, pause_every_s=0.2, pause_s=0.03):
    """Times [us] of a fixed pure-Python workload sized to about ``median_us``, run and paused like
    :func:`step_times`: the tail the machine gives any Python step of that length."""
    clock = time.perf_counter_ns
    t0 = clock()
    _fixed_work(1000)
    per_iter = (clock() - t0) / 1000 * 1e-3
    n = max(1, int(median_us / per_iter))
    out = [0] * n_steps
    pauses = _Pauses(pause_every_s, pause_s)
    for k in range(n_steps):
        t0 = clock()
        _fixed_work(n)
        t1 = clock()
        out[k] = t1 - t0
        pauses.due(t1)
    return [x * 1e-3 for x in out]


class realtime:
    """Context: this process at SCHED_FIFO priority ``priority`` with its memory locked
    (mlockall), as a test-bed host would run a 1 kHz loop; ``self.active`` tells whether the
    system allowed it (root or CAP_SYS_NICE). Restores the previous policy on exit."""

    def __init__(self, priority=50):
        self.priority = priority
        self.active = False

    def __enter__(self):
        import os

        try:
            self._old = (os.sched_getscheduler(0), os.sched_getparam(0))
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(self.priority))
            self.active = True
        except (AttributeError, OSError):
            return self
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            self._locked = libc.mlockall(3) == 0  # MCL_CURRENT | MCL_FUTURE
        except (OSError, AttributeError):
            self._locked = False
        return self

    def __exit__(self, *exc):
        import os

        if self.active:
            if self._locked:
                ctypes.CDLL(None).munlockall()
            os.sched_setscheduler(0, *self._old)
        return False


def instances_step_us(fmu_path, inputs, rows, n_instances, n_steps):
    """Mean microseconds per step and instance with ``n_instances`` stepped side by side."""
    insts = [Instance(fmu_path, inputs, name=f"fm{i}") for i in range(n_instances)]
    try:
        calls = [i.raw() for i in insts]
        m = len(rows)
        t = 0.0
        t0 = time.perf_counter()
        for k in range(n_steps):
            row = rows[k % m]
            for set_inputs, do_step, get_outputs in calls:
                set_inputs(row)
                do_step(t, 1e-3)
                get_outputs()
            t += 1e-3
        return (time.perf_counter() - t0) / (n_steps * n_instances) * 1e6
    finally:
        for i in insts:
            i.free()


def percentiles(values):
    s = sorted(values)

    def q(p):
        return s[min(len(s) - 1, int(round(p * (len(s) - 1))))]

    return {"median": statistics.median(s), "p99": q(0.99), "p999": q(0.999), "max": s[-1]}


# ------------------------------------------------ the self-contained FMU against the old one

#: the landed build-environment FMU (pythonfmu runtime, resources/python.cfg naming the .venv)
OLD_COMMIT = "bbd1da7"


def build_old_fmu(work_dir, commit=OLD_COMMIT):
    """FaultManager.fmu built from ``commit``'s sources with its own packaging (pythonfmu's
    runtime, the build environment named in resources/python.cfg), in a subprocess of this
    Python (which has pythonfmu, numpy, scipy: bench-only dependencies). Cached per commit."""
    import subprocess
    import sys

    from ..paths import ROOT

    work_dir = Path(work_dir)
    out = work_dir / commit / "fmus"
    fmu = out / "FaultManager.fmu"
    if fmu.is_file():
        return fmu
    src = work_dir / commit / "src"
    shutil.rmtree(src, ignore_errors=True)
    src.mkdir(parents=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(src)], input=archive, check=True)
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); from harness.fmubuild import pyfmu; "
        "print(pyfmu.build_faultmanager(sys.argv[2]))"
    )
    subprocess.run([sys.executable, "-c", code, str(src), str(out)], check=True, capture_output=True, cwd=src)
    return fmu


def old_packaging_today_core(old_fmu, sc_fmu, out):
    """``old_fmu`` (the build-environment packaging of :func:`build_old_fmu`) carrying today's core
    and the interface of ``sc_fmu``: the round trip of the old packaging with the same work per step
    as the self-contained FMU, so that their ratio is the packaging's alone (the old FMU's own core
    does less per sample). Its private module is renamed (one process imports both old FMUs, and
    Python's module cache would hand the second the first one's package). Returns ``out``."""
    import re
    import zipfile

    import faultmanager

    out = Path(out)
    with zipfile.ZipFile(old_fmu) as z:
        names = z.namelist()
        files = {n: z.read(n) for n in names}
    (module,) = {m.group(1) for n in names if (m := re.match(r"resources/(\w+)_pkg/", n))}
    renamed = module + "_today"
    with zipfile.ZipFile(sc_fmu) as z:
        xml = z.read("modelDescription.xml")
    core = Path(faultmanager.__file__).parent
    core_prefix = f"resources/{module}_pkg/faultmanager/"
    result = {n: b for n, b in files.items() if not n.startswith(core_prefix)}
    for f in sorted(core.rglob("*")):
        if f.is_file() and "__pycache__" not in f.parts:
            result[core_prefix + f.relative_to(core).as_posix()] = f.read_bytes()
    result["modelDescription.xml"] = result["resources/modelDescription.xml"] = xml
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for n, b in result.items():
            if n.startswith("resources/") and not n.startswith(core_prefix) and not n.endswith(".xml"):
                b = b.replace(module.encode(), renamed.encode())
            z.writestr(n.replace(module, renamed), b)
    return out


def compile_c_host(exe, src=None, flags=(), libs=(), cc=None):
    """Compile a plain C FMU host (default: fmus/pyruntime/fmu_c_host.c) into ``exe``; returns it.

    ``flags`` (warnings, defines) go before the sources, ``libs`` after ``-ldl -lm``; the FMI
    headers are fmpy's. The one compile command of the C hosts of the bench and the tests."""
    import subprocess

    import fmpy

    from ..paths import PYRUNTIME

    subprocess.run(
        [
            cc or shutil.which("cc") or "gcc",
            "-std=gnu11",
            "-O2",
            *flags,
            f"-I{Path(fmpy.__file__).parent / 'c-code'}",
            str(src or PYRUNTIME / "fmu_c_host.c"),
            "-o",
            str(exe),
            "-ldl",
            "-lm",
            *libs,
        ],
        check=True,
    )
    return exe


def c_host(work_dir):
    """fmus/pyruntime/fmu_c_host.c compiled into ``work_dir`` (once)."""
    from ..paths import PYRUNTIME

    work_dir = Path(work_dir)
    work_dir.mkdir(parents=True, exist_ok=True)
    exe = work_dir / "fmu_c_host"
    src = PYRUNTIME / "fmu_c_host.c"
    if not exe.is_file() or exe.stat().st_mtime < src.stat().st_mtime:
        compile_c_host(exe, src)
    return exe


def cold_instantiate_ms(fmu_path, host, work_dir):
    """Milliseconds from a fresh process to an initialised instance of a freshly extracted FMU.

    ``host="c"``: the plain C host under ``env -i`` (the FMU starts an interpreter: its own, or the
    one python.cfg names); ``host="python"``: a fresh Python process (this one's interpreter)
    with fmpy, timed from before fmpy loads the binary (interpreter start-up not counted)."""
    import subprocess
    import sys
    import zipfile

    d = Path(tempfile.mkdtemp(prefix="cold_", dir=work_dir))
    try:
        with zipfile.ZipFile(fmu_path) as z:
            z.extractall(d)
        for so in (d / "binaries" / "linux64").glob("*.so"):
            so.chmod(0o755)
        if host == "c":
            r = subprocess.run(
                ["env", "-i", str(c_host(work_dir)), str(d), "coldstart"], capture_output=True, text=True, timeout=120
            )
            line = next((x for x in r.stdout.splitlines() if x.startswith("coldstart_ms ")), None)
            if line is None:
                raise RuntimeError(f"cold start in the C host failed: {r.stdout}{r.stderr}")
            return float(line.split()[1])
        code = (
            "import sys, time\nfrom fmpy import read_model_description\nfrom fmpy.fmi2 import FMU2Slave\n"
            "md = read_model_description(sys.argv[1] + '/modelDescription.xml')\nt0 = time.perf_counter()\n"
            "f = FMU2Slave(guid=md.guid, unzipDirectory=sys.argv[1], modelIdentifier='FaultManager')\n"
            "f.instantiate(); f.setupExperiment(startTime=0.0); f.enterInitializationMode(); "
            "f.exitInitializationMode()\nprint('coldstart_ms', (time.perf_counter() - t0) * 1e3)\n"
        )
        r = subprocess.run([sys.executable, "-c", code, str(d)], capture_output=True, text=True, timeout=120)
        line = next((x for x in r.stdout.splitlines() if x.startswith("coldstart_ms ")), None)
        if line is None:
            raise RuntimeError(f"cold start in a Python host failed: {r.stdout}{r.stderr}")
        return float(line.split()[1])
    finally:
        shutil.rmtree(d, ignore_errors=True)


# ------------------------------------------------ instructions per step (deterministic)


def _ir_child():
    """Child of :func:`instructions_per_step`: argv = kind ("core" or an FMU path), steps, sensors .npy."""
    import sys

    import numpy as np

    kind, steps, npy = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    rows = [tuple(float(x) for x in r) for r in np.load(npy)][: max(steps, 1)]
    if kind == "core" or kind.startswith("core_state:"):
        import pickle

        from faultmanager import Manager, Params

        if kind == "core":
            step = Manager(Params()).step
        else:  # a Manager pickled in the operating mode to count (core_mode_instructions)
            with open(kind.partition(":")[2], "rb") as f:
                step = pickle.load(f).step
        for r in rows[:steps]:
            step(*r)
        return
    inst = Instance(kind, INPUTS)  # kept referenced while its calls run
    replay(inst.raw(), rows[:steps])


def mode_of(m):
    """The operating mode of the Manager ``m`` after its last step (``servoaxis.bench.run.CORE_MODES``):
    switched once the soft sensor drives y_C, detected while a fault is, else healthy."""
    return "switched" if m.soft_sensor_active else ("detected" if m.fault_detected else "healthy")


def core_mode_instructions(rows, mode, skip=8000, steps=2000, work_dir=None):
    """Instructions per Manager.step in an operating mode (``servoaxis.bench.run.CORE_MODES``),
    machine-independent: the Manager (u connected) replays ``rows`` (sensors and u) up to ``skip``,
    must then be in ``mode``, and is pickled; :func:`instructions_per_step` counts the next ``steps``
    samples from that state. None without valgrind."""
    import pickle

    from faultmanager import Manager, Params

    m = Manager(Params(u_available=True))
    for r in rows[:skip]:
        m.step(*r)
    now = mode_of(m)
    if now != mode:
        raise RuntimeError(f"core_mode_instructions: in mode {now} after {skip} samples, not {mode}")
    d = Path(tempfile.mkdtemp(prefix="ir_mode_", dir=work_dir))
    try:
        state = d / "manager.pkl"
        state.write_bytes(pickle.dumps(m))
        return instructions_per_step(f"core_state:{state}", rows[skip:], steps=steps, work_dir=d)
    finally:
        shutil.rmtree(d, ignore_errors=True)


def instructions_per_step(kind, sensors, steps=2000, work_dir=None):
    """Instructions per step executed by this process's CPU (valgrind's callgrind: the same count
    on a loaded machine as on an idle one), of ``kind``: "core" (Manager.step called directly),
    "core_state:<pickle>" (a pickled Manager's step, :func:`core_mode_instructions`) or
    the path of an FMU (set inputs + doStep + get all outputs, raw calls). Two runs, of 200 and
    200 + ``steps`` steps: their difference is the steps' alone (set-up, warm-up and exit
    subtracted). None if valgrind is not installed."""
    import os
    import re
    import subprocess
    import sys

    import numpy as np

    valgrind = shutil.which("valgrind")
    if valgrind is None:
        return None
    d = Path(tempfile.mkdtemp(prefix="ir_", dir=work_dir))
    try:
        npy = d / "sensors.npy"
        np.save(npy, np.asarray(sensors)[: steps + 200])
        totals = []
        for n in (200, 200 + steps):
            out = d / f"cg.{n}"
            subprocess.run(
                [
                    valgrind,
                    "--tool=callgrind",
                    f"--callgrind-out-file={out}",
                    sys.executable,
                    "-c",
                    "from servoaxis.bench.fmu import _ir_child; _ir_child()",
                    str(kind),
                    str(n),
                    str(npy),
                ],
                check=True,
                capture_output=True,
                timeout=1800,
                env={**os.environ, "PYTHONHASHSEED": "0"},  # set and dict order: the same count every time
            )
            m = re.search(rb"^summary:\s+(\d+)", out.read_bytes(), re.M)
            totals.append(int(m.group(1)))
        return (totals[1] - totals[0]) / steps
    finally:
        shutil.rmtree(d, ignore_errors=True)
