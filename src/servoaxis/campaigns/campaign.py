"""Campaigns: many closed-loop runs from one TOML spec, in parallel, resumable.

A campaign spec (``campaigns/*.toml``) describes groups of runs; each group is
a grid (the Cartesian product of its axes) or, with ``sample = N``, N random
draws from them. :func:`expand` turns a spec into a deterministic list of
:class:`Run`, each with a stable ``run_id`` (a hash of the complete scenario it
runs, so the same run has the same id in any campaign). :func:`run_campaign`
executes the runs in local worker processes (default) or on a
dask.distributed cluster (``scheduler="tcp://HOST:PORT"``) and appends one CSV
row per finished run (run_id, every scenario parameter, every metric of
:func:`servoaxis.sim.metrics.run_metrics`, bookkeeping), flushed and fsync'ed at
once; restarted on the same file, it skips every run already recorded. A run
whose worker process dies (segfault in an FMU, ``os._exit``, OOM kill,
timeout) costs only that run; it is retried up to ``retries`` times and then
recorded with ``status = "failed"`` and the error. A Python exception in a
run is deterministic (same scenario, same noise seed, same result), so it is
recorded as failed at once, not retried.

:func:`summarize` aggregates a results file (false alarms, detection rate and
delay per class, detection rate against magnitude, isolation confusion matrix,
soft-sensor error after the switch, the issue's acceptance criteria);
:func:`write_summary` writes it as JSON and markdown.

Spec format (every key optional unless stated)::

    name = "smoke"                 # default: file stem
    seed = 0                       # seed of the random groups
    stop_time = 20.0               # default of every group
    use_fault_manager = "fmu"      # "fmu" (default), "core" (faster) or "none"
    retries = 2                    # re-runs of a run whose worker died
    timeout = 600.0                # s per run, then the worker is killed (counts as a crash)
    run_function = "pkg.mod:func"  # instead of servoaxis.campaigns.campaign:run_scenario (func(scenario, fmu_dir) -> dict)
    drift_time = 10.0              # s: a drift of magnitude f reaches f of full scale after drift_time
    fault_manager = { d = 20 }     # FaultManager parameters for every run
    [defaults]                     # base scenario: T_0, trajectory, plant, controller, fault_manager
    plant = { p_sensor_range = 160e5 }

    [[group]]
    name = "offsets"               # required, unique
    fault_free = false             # true: include a fault-free run in the fault axis
    sensors = ["p_A", "y"]         # names or codes 1..7, or "all"
    kinds = ["offset"]             # offset gain drift stuck loss noise (or codes 1..6), or "all"
    magnitudes_fs = [0.01]         # fractions of full scale (sensor faults)
    signs = [1, -1]
    fault_times = [10.0]
    process_faults = "all"         # supply_line_congestion return_line_congestion internal_leakage
    process_magnitudes = [0.3]     # severity 0..1
    temperatures_C = [40.0]        # fluid temperature at start (plant T_P_start = 273.15 + value)
    trajectories = ["sine", { kind = "multisine", amplitude = 0.06 }]
    noise_seeds = [1, 2]
    stop_time = 20.0               # overrides; also use_fault_manager, fault_manager, plant, controller
    sample = 100                   # random draws instead of the grid; then an axis may be a range
                                   # { min = 0.0025, max = 0.05, log = true } (integers for noise_seeds)

Magnitudes: a fraction f of full scale gives, per fault kind, offset
sign * f * FS (in the sensor's unit), gain factor 1 + sign * f, drift rate
sign * f * FS / drift_time per second, noise standard deviation f * FS; stuck
and total loss take no magnitude (one run, whatever the magnitudes and signs).
Full scale: ``p_sensor_range`` (default 160e5 Pa) for p_S, p_P, p_A, p_B;
``stroke`` (0.3 m) for y; 1e-3 m (the spool travel) for y_V; 100 K for T_P
(a span of 0 ... 100 degC of a typical fluid temperature transmitter).
"""
import csv
import hashlib
import json
import math
import multiprocessing
import os
import signal
import socket
import tempfile
import time
import traceback
import zlib
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path

import numpy as np

from ..paths import FMU_DIR, OUT

SENSOR_CODES = {"p_S": 1, "p_P": 2, "p_A": 3, "p_B": 4, "T_P": 5, "y_V": 6, "y": 7}
SENSOR_NAMES = {v: k for k, v in SENSOR_CODES.items()}
KIND_CODES = {"offset": 1, "gain": 2, "drift": 3, "stuck": 4, "loss": 5, "noise": 6}
KIND_NAMES = {v: k for k, v in KIND_CODES.items()}
PROCESS_CODES = {"supply_line_congestion": 1, "return_line_congestion": 2, "internal_leakage": 3}
PROCESS_NAMES = {v: k for k, v in PROCESS_CODES.items()}

#: sensors of the paper's Table 1 (the ones the acceptance criteria are about)
TABLE1_SENSORS = ("p_S", "p_P", "p_A", "p_B", "y")
#: the pair of classes the paper's Table 1 cannot tell apart (identical symptom rows)
AMBIGUOUS = ({"supply_line_congestion", "internal_leakage"},)

#: fixed full-scale spans of the sensors not given by plant parameters
T_P_SPAN = 100.0      # K
Y_V_SPAN = 1e-3       # m
DEFAULT_P_RANGE = 160e5
DEFAULT_STROKE = 0.3

#: the classes of INTERFACE.md, used when faultmanager is not importable
INTERFACE_CLASSES = {
    0: "fault_free", 1: "supply_line_congestion", 2: "return_line_congestion", 3: "internal_leakage",
    4: "p_A_offset_pos", 5: "p_A_offset_neg", 6: "p_B_offset_pos", 7: "p_B_offset_neg",
    8: "p_P_offset_pos", 9: "p_P_offset_neg", 10: "p_S_offset_pos", 11: "p_S_offset_neg",
    12: "y_offset_pos", 13: "y_offset_neg", 99: "unknown",
}

#: CSV columns of the scenario parameters, in order
PARAM_COLUMNS = [
    "run_id", "group", "label", "fault_sensor", "fault_sensor_name", "fault_kind", "fault_kind_name",
    "fault_fs", "fault_sign", "fault_magnitude", "fault_time", "process_fault", "process_fault_name",
    "process_fault_magnitude", "process_fault_time", "temperature_C", "T_P_start", "trajectory",
    "noise_seed", "stop_time", "T_0", "use_fault_manager", "fault_manager", "scenario",
]
#: metrics of servoaxis.sim.metrics.run_metrics (others are added as columns when they appear)
METRIC_COLUMNS = [
    "duration", "onset", "expected", "tracking_rms", "false_alarm_time", "false_alarms",
    "fault_free_time", "detected", "detection_delay", "isolation_delay", "diagnosed", "switch_time",
    "y_C_error_1s", "y_C_error_10s", "y_C_error_50s", "y_C_error_60s", "y_C_rms_10s",
    "symptoms_detection", "symptoms_isolation", "direction_isolation",
]
BOOK_COLUMNS = ["status", "error", "attempts", "wall_time", "host", "finished"]
COLUMNS = PARAM_COLUMNS + METRIC_COLUMNS + BOOK_COLUMNS
#: columns that hold strings which pandas would otherwise read as numbers
STRING_COLUMNS = {"symptoms_detection": str, "symptoms_isolation": str, "direction_isolation": str, "error": str,
                  "diagnosed": str, "expected": str}


# --------------------------------------------------------------------------- spec


def load_spec(path):
    """Read a campaign TOML; ``name`` defaults to the file stem."""
    import tomllib

    with open(path, "rb") as f:
        spec = tomllib.load(f)
    spec.setdefault("name", Path(path).stem)
    return spec


@dataclass
class Run:
    """One run of a campaign: its id, the flat parameters recorded, the scenario it runs."""

    run_id: str
    params: dict
    scenario: dict = field(repr=False)


def _clean(x):
    """Round floats to 12 significant digits so ids do not depend on float noise."""
    if isinstance(x, float):
        return float(f"{x:.12g}")
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.generic):
        return _clean(x.item())
    return x


def canonical(obj):
    return json.dumps(_clean(obj), sort_keys=True, separators=(",", ":"))


def run_id_of(scenario):
    """Stable id of a scenario: the first 16 hex digits of the SHA-256 of its canonical JSON."""
    body = {k: v for k, v in scenario.items() if k != "name"}
    return hashlib.sha256(canonical(body).encode()).hexdigest()[:16]


def full_scale(sensor, plant):
    """Full-scale span of a sensor (name) in its unit, for the plant parameters ``plant``."""
    plant = plant or {}
    if sensor in ("p_S", "p_P", "p_A", "p_B"):
        return float(plant.get("p_sensor_range", DEFAULT_P_RANGE))
    if sensor == "y":
        return float(plant.get("stroke", DEFAULT_STROKE))
    if sensor == "T_P":
        return T_P_SPAN
    if sensor == "y_V":
        return Y_V_SPAN
    raise ValueError(f"unknown sensor {sensor!r}")


def fault_magnitude(kind, fs, sign, span, drift_time=10.0):
    """The plant's ``fault_magnitude`` of a fault of ``kind`` (code) at fraction ``fs`` of full scale."""
    if kind == 1:
        return sign * fs * span
    if kind == 2:
        return 1.0 + sign * fs
    if kind == 3:
        return sign * fs * span / drift_time
    if kind in (4, 5):
        return 0.0
    if kind == 6:
        return fs * span
    raise ValueError(f"unknown fault kind {kind}")


def _codes(values, table, what):
    if values == "all":
        return sorted(set(table.values()))
    if values is None:
        return []
    if not isinstance(values, list):
        values = [values]
    out = []
    for v in values:
        if isinstance(v, str):
            if v not in table:
                raise ValueError(f"unknown {what} {v!r}; known: {', '.join(table)}")
            out.append(table[v])
        else:
            if int(v) not in table.values():
                raise ValueError(f"unknown {what} code {v}")
            out.append(int(v))
    return out


def _trajectory(t):
    if isinstance(t, str):
        return {"kind": t}
    return dict(t)


def _faults(group):
    """The fault axis of a group: list of dicts with sensor/kind or process, or fault-free."""
    faults = []
    if group.get("fault_free", False):
        faults.append({"type": "none"})
    sensors = _codes(group.get("sensors"), SENSOR_CODES, "sensor")
    kinds = _codes(group.get("kinds", ["offset"] if sensors else None), KIND_CODES, "fault kind")
    for s, k in product(sensors, kinds):
        faults.append({"type": "sensor", "sensor": s, "kind": k})
    for p in _codes(group.get("process_faults"), PROCESS_CODES, "process fault"):
        faults.append({"type": "process", "process": p})
    if not faults:
        raise ValueError(f"group {group.get('name')!r} has no fault axis "
                         "(fault_free, sensors or process_faults)")
    return faults


_AXES = {  # axis key -> default
    "magnitudes_fs": [0.01],
    "signs": [1],
    "fault_times": [10.0],
    "process_magnitudes": [0.3],
    "temperatures_C": [40.0],
    "trajectories": [None],
    "noise_seeds": [1],
}


def _is_range(v):
    return isinstance(v, dict) and "min" in v and "max" in v


def _grid_points(group):
    axes = {}
    for key, default in _AXES.items():
        v = group.get(key, default)
        if _is_range(v):
            raise ValueError(f"group {group['name']!r}: {key} is a range; ranges need 'sample = N'")
        axes[key] = v if isinstance(v, list) else [v]
    for fault in _faults(group):
        for values in product(*axes.values()):
            yield fault, dict(zip(axes, values))


def _draw(rng, v, integer=False):
    if _is_range(v):
        lo, hi = float(v["min"]), float(v["max"])
        if integer:
            return int(rng.integers(int(lo), int(hi) + 1))
        if v.get("log"):
            return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        return float(rng.uniform(lo, hi))
    if isinstance(v, list):
        return v[int(rng.integers(len(v)))]
    return v


def _sample_points(group, seed):
    n = int(group["sample"])
    rng = np.random.default_rng([int(seed), zlib.crc32(group["name"].encode())])
    faults = _faults(group)
    for _ in range(n):
        fault = faults[int(rng.integers(len(faults)))]
        point = {key: _draw(rng, group.get(key, default), integer=(key == "noise_seeds"))
                 for key, default in _AXES.items()}
        yield fault, point


def _merge(*dicts):
    out = {}
    for d in dicts:
        out.update(d or {})
    return out


def _make_run(spec, group, fault, point):
    defaults = spec.get("defaults", {})
    plant = _merge(defaults.get("plant"), spec.get("plant"), group.get("plant"))
    fm = _merge(defaults.get("fault_manager"), spec.get("fault_manager"), group.get("fault_manager"))
    controller = _merge(defaults.get("controller"), spec.get("controller"), group.get("controller"))
    trajectory = _trajectory(point["trajectories"] or group.get("trajectory") or spec.get("trajectory")
                             or defaults.get("trajectory") or {"kind": "sine"})
    stop_time = float(group.get("stop_time", spec.get("stop_time", defaults.get("stop_time", 20.0))))
    T_0 = float(group.get("T_0", spec.get("T_0", defaults.get("T_0", 1e-3))))
    mode = group.get("use_fault_manager", spec.get("use_fault_manager", "fmu"))
    drift_time = float(group.get("drift_time", spec.get("drift_time", 10.0)))

    temperature = float(point["temperatures_C"])
    plant["T_P_start"] = 273.15 + temperature
    plant["noise_seed"] = int(point["noise_seeds"])
    p = {"group": group["name"], "fault_sensor": 0, "fault_kind": 0, "fault_fs": None, "fault_sign": None,
         "fault_magnitude": None, "fault_time": None, "process_fault": 0, "process_fault_magnitude": None,
         "process_fault_time": None}
    for key in ("fault_sensor", "fault_kind", "fault_magnitude", "fault_time", "process_fault",
                "process_fault_magnitude", "process_fault_time"):
        plant.pop(key, None)
    if fault["type"] == "sensor":
        s, k = fault["sensor"], fault["kind"]
        name = SENSOR_NAMES[s]
        fs = float(point["magnitudes_fs"]) if k not in (4, 5) else None
        sign = (1 if float(point["signs"]) >= 0 else -1) if k in (1, 2, 3) else None
        magnitude = fault_magnitude(k, fs or 0.0, sign or 1, full_scale(name, plant), drift_time)
        plant.update(fault_sensor=s, fault_kind=k, fault_magnitude=magnitude,
                     fault_time=float(point["fault_times"]))
        p.update(fault_sensor=s, fault_kind=k, fault_fs=fs, fault_sign=sign, fault_magnitude=magnitude,
                 fault_time=float(point["fault_times"]))
        label = f"{name} {KIND_NAMES[k]}"
        if fs is not None:
            label += f" {'' if sign is None else '+' if sign > 0 else '-'}{fs * 100:g}%FS"
    elif fault["type"] == "process":
        pf = fault["process"]
        plant.update(process_fault=pf, process_fault_magnitude=float(point["process_magnitudes"]),
                     process_fault_time=float(point["fault_times"]))
        p.update(process_fault=pf, process_fault_magnitude=float(point["process_magnitudes"]),
                 process_fault_time=float(point["fault_times"]))
        label = f"{PROCESS_NAMES[pf]} {float(point['process_magnitudes']):g}"
    else:
        label = "fault free"

    scenario = _clean({"stop_time": stop_time, "T_0": T_0, "trajectory": trajectory, "plant": plant,
                       "fault_manager": fm, "controller": controller, "use_fault_manager": mode})
    rid = run_id_of(scenario)
    scenario["name"] = rid
    p.update(run_id=rid, label=label,
             fault_sensor_name=SENSOR_NAMES.get(p["fault_sensor"], ""),
             fault_kind_name=KIND_NAMES.get(p["fault_kind"], ""),
             process_fault_name=PROCESS_NAMES.get(p["process_fault"], ""),
             temperature_C=temperature, T_P_start=plant["T_P_start"], trajectory=canonical(trajectory),
             noise_seed=plant["noise_seed"], stop_time=stop_time, T_0=T_0, use_fault_manager=mode,
             fault_manager=canonical(fm), scenario=canonical(scenario))
    return Run(rid, _clean({k: p[k] for k in PARAM_COLUMNS}), scenario)


def expand(spec):
    """The deterministic list of runs of ``spec`` (dict or TOML path), duplicates removed."""
    if not isinstance(spec, dict):
        spec = load_spec(spec)
    groups = spec.get("group", [])
    if not groups:
        raise ValueError("a campaign needs at least one [[group]]")
    names = [g.get("name") for g in groups]
    if None in names or len(set(names)) != len(names):
        raise ValueError("every [[group]] needs a unique name")
    seed = spec.get("seed", 0)
    runs, seen = [], set()
    for group in groups:
        points = _sample_points(group, seed) if "sample" in group else _grid_points(group)
        for fault, point in points:
            run = _make_run(spec, group, fault, point)
            if run.run_id not in seen:
                seen.add(run.run_id)
                runs.append(run)
    return runs


# --------------------------------------------------------------------------- one run (in a worker)


def _class_names():
    try:
        from ..sim.metrics import class_names

        return class_names()
    except Exception:
        return dict(INTERFACE_CLASSES)


def _pattern(row):
    return "".join({1: "+", -1: "-"}.get(int(round(v)), "0") for v in row)


def symptom_metrics(result, plant):
    """The symptom pattern (e.g. ``"++00+"``) at the first detection and at the isolation after
    onset, and the valve direction (sign of y_V: "pos"/"neg") at the isolation."""
    from ..sim.metrics import onset

    names = result.dtype.names
    cols = [f"symptom_{i}" for i in range(1, 6)]
    t_fault = onset(plant)
    if t_fault is None or not all(c in names for c in cols) or "fault_detected" not in names:
        return {}
    t = result["time"]
    after = t >= t_fault
    sym = np.column_stack([result[c] for c in cols])
    out = {}
    idx = np.flatnonzero(after & (result["fault_detected"] > 0.5))
    out["symptoms_detection"] = _pattern(sym[idx[0]]) if idx.size else None
    cls = result["fault_class"]
    idx = np.flatnonzero(after & (cls > 0) & (cls != 99))
    out["symptoms_isolation"] = _pattern(sym[idx[0]]) if idx.size else None
    if "y_V" in names:
        out["direction_isolation"] = (None if not idx.size else
                                      "pos" if result["y_V"][idx[0]] > 0 else "neg")
    return out


def run_scenario(scenario, fmu_dir=None):
    """Default run function: simulate ``scenario`` (dict of Scenario fields) and return its metrics."""
    from ..sim.master import Scenario, simulate
    from ..sim.metrics import run_metrics

    sc = Scenario.from_dict(scenario)
    result = simulate(sc, fmu_dir=fmu_dir)
    names = _class_names() if sc.use_fault_manager != "none" else None
    m = run_metrics(result, sc.plant, names)
    m.update(symptom_metrics(result, sc.plant))
    return m


_FMU_CACHE = {}


def _materialise(fmu_dir):
    """A bundle {file name: bytes} of FMUs shipped to a remote worker -> a local folder (once)."""
    if not isinstance(fmu_dir, dict):
        return fmu_dir
    digest = hashlib.sha256(b"".join(k.encode() + v for k, v in sorted(fmu_dir.items()))).hexdigest()[:16]
    if digest not in _FMU_CACHE:
        folder = Path(tempfile.gettempdir()) / f"servoaxis_fmus_{os.getuid()}" / digest
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in fmu_dir.items():
            target = folder / name
            if not target.exists() or target.stat().st_size != len(data):
                tmp = folder / f".{name}.{os.getpid()}"
                tmp.write_bytes(data)
                os.replace(tmp, target)
        _FMU_CACHE[digest] = str(folder)
    return _FMU_CACHE[digest]


def execute(run_function, run_id, scenario, fmu_dir):
    """Run one scenario in a worker; always returns a row dict (exceptions become status 'failed')."""
    start = time.perf_counter()
    row = {"run_id": run_id, "host": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        metrics = run_function(scenario, _materialise(fmu_dir))
        row.update(flatten(metrics))
        row["status"] = "ok"
    except Exception as exc:  # noqa: BLE001 - recorded, not hidden
        row["status"] = "failed"
        row["error"] = f"{type(exc).__name__}: {exc}".strip()[:500]
        row["traceback"] = traceback.format_exc()[-2000:]
        row["retry"] = False
    row["wall_time"] = round(time.perf_counter() - start, 4)
    return row


def flatten(d, prefix=""):
    """Nested dicts/lists to flat columns; bools to 0/1."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "_"))
        elif isinstance(v, (list, tuple)):
            out.update(flatten({str(i): x for i, x in enumerate(v)}, key + "_"))
        elif isinstance(v, (bool, np.bool_)):
            out[key] = int(v)
        elif isinstance(v, np.generic):
            out[key] = v.item()
        else:
            out[key] = v
    return out


# --------------------------------------------------------------------------- results file


class ResultsFile:
    """Append-only CSV of run rows; survives being killed at any point.

    A partial last line (killed while writing) is cut off when the file is
    opened again. A row with a column the header lacks rewrites the file
    (atomically) with the wider header.
    """

    def __init__(self, path):
        import fcntl

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.path.with_name(self.path.name + ".lock"), "w")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise RuntimeError(f"another campaign is writing {self.path}") from None
        self.header = list(COLUMNS)
        self.done = {}          # run_id -> status
        if self.path.exists() and self.path.stat().st_size > 0:
            self._repair()
            with open(self.path, newline="") as f:
                reader = csv.reader(f)
                self.header = next(reader)
                i_id = self.header.index("run_id")
                i_st = self.header.index("status") if "status" in self.header else None
                for rec in reader:
                    if len(rec) == len(self.header):
                        self.done[rec[i_id]] = rec[i_st] if i_st is not None else "ok"
        else:
            with open(self.path, "w", newline="") as f:
                csv.writer(f).writerow(self.header)
        self._file = open(self.path, "a", newline="")
        self._writer = csv.writer(self._file)

    def _repair(self):
        with open(self.path, "rb+") as f:
            data = f.read()
            if data.endswith(b"\n"):
                return
            cut = data.rfind(b"\n") + 1
            f.truncate(cut)

    def write(self, row):
        extra = [k for k in row if k not in self.header]
        if extra:
            self._widen(extra)
        self._writer.writerow(["" if row.get(k) is None else row.get(k) for k in self.header])
        self._file.flush()
        os.fsync(self._file.fileno())
        self.done[str(row["run_id"])] = row.get("status", "ok")

    def _widen(self, extra):
        self._file.close()
        with open(self.path, newline="") as f:
            rows = list(csv.reader(f))[1:]
        header = self.header + extra
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            for rec in rows:
                w.writerow(rec + [""] * len(extra))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        self.header = header
        self._file = open(self.path, "a", newline="")
        self._writer = csv.writer(self._file)

    def close(self):
        self._file.close()
        self._lock.close()


def read_results(path):
    """A results CSV as a pandas DataFrame, the last row of each run_id kept."""
    import pandas as pd

    df = pd.read_csv(path, dtype=STRING_COLUMNS, keep_default_na=True)
    if "run_id" in df:
        df = df.drop_duplicates("run_id", keep="last").reset_index(drop=True)
    return df


# --------------------------------------------------------------------------- execution


def _worker_loop(conn):
    """A local worker process: receive (function, run_id, scenario, fmu_dir), send back the row."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's business
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        row = execute(*task)
        try:
            conn.send(row)
        except (BrokenPipeError, OSError):   # the campaign is gone: nothing to report to
            return


class LocalPool:
    """N worker processes, one run each at a time, so a dead worker is pinned on its run.

    (concurrent.futures.ProcessPoolExecutor marks the whole pool broken when
    one worker dies and fails every pending future with it.)
    """

    def __init__(self, n, context="spawn"):
        self.ctx = multiprocessing.get_context(context)
        self.n = n
        self.workers = [self._start() for _ in range(n)]

    def _start(self):
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=_worker_loop, args=(child,), daemon=True)
        proc.start()
        child.close()
        return {"proc": proc, "conn": parent, "task": None, "started": None}

    def run(self, tasks, on_result, timeout=None):
        """Run ``tasks`` (list of (key, payload)); call ``on_result(key, row_or_None, error)``.

        ``on_result`` may return a new (key, payload) to queue (a retry).
        """
        from multiprocessing.connection import wait

        queue = list(tasks)[::-1]
        while queue or any(w["task"] for w in self.workers):
            for i, w in enumerate(self.workers):
                if w["task"] is None and queue:
                    key, payload = queue.pop()
                    try:
                        w["conn"].send(payload)
                    except (BrokenPipeError, OSError):
                        self._replace(i)
                        queue.append((key, payload))
                        continue
                    w["task"], w["started"] = key, time.monotonic()
            busy = [w for w in self.workers if w["task"]]
            handles = [w["conn"] for w in busy] + [w["proc"].sentinel for w in busy]
            ready = set(wait(handles, timeout=1.0))
            for i, w in enumerate(self.workers):
                if not w["task"]:
                    continue
                key, row, error = w["task"], None, None
                if w["conn"] in ready or w["proc"].sentinel in ready:
                    try:
                        if w["conn"].poll():
                            row = w["conn"].recv()
                    except (EOFError, OSError):
                        row = None
                    if row is None:
                        if w["proc"].sentinel in ready or not w["proc"].is_alive():
                            w["proc"].join(1.0)
                            error = _death_message(w["proc"].exitcode)
                        else:
                            continue
                elif timeout and time.monotonic() - w["started"] > timeout:
                    w["proc"].kill()
                    w["proc"].join(5.0)
                    error = f"timeout after {timeout:g} s (worker killed)"
                else:
                    continue
                w["task"] = None
                if error:
                    self._replace(i)
                again = on_result(key, row, error)
                if again:
                    queue.append(again)

    def _replace(self, i):
        w = self.workers[i]
        try:
            w["conn"].close()
        except OSError:
            pass
        if w["proc"].is_alive():
            w["proc"].kill()
        w["proc"].join(5.0)
        self.workers[i] = self._start()

    def close(self, kill=False):
        """Stop the workers: after their current run, or at once with ``kill``."""
        for w in self.workers:
            if kill:
                w["proc"].kill()
                continue
            try:
                w["conn"].send(None)
            except (BrokenPipeError, OSError):
                pass
        for w in self.workers:
            w["proc"].join(5.0)
            if w["proc"].is_alive():
                w["proc"].kill()
                w["proc"].join()


def _terminate_as_exit():
    """SIGTERM raises SystemExit (so the workers are stopped); returns the previous handler."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        raise SystemExit(128 + signum)

    return signal.signal(signal.SIGTERM, handler)


def _death_message(code):
    if code is None:
        return "worker died"
    if code < 0:
        try:
            return f"worker died from signal {signal.Signals(-code).name}"
        except ValueError:
            return f"worker died from signal {-code}"
    return f"worker exited with code {code}"


def _fmu_bundle(fmu_dir):
    """The FMUs of ``fmu_dir`` as {file name: bytes}, or None if there are none."""
    folder = Path(fmu_dir)
    files = sorted(folder.glob("*.fmu")) if folder.is_dir() else []
    return {f.name: f.read_bytes() for f in files} or None


def _run_dask(scheduler, items, on_result, ship_fmus, fmu_dir, run_function):
    from distributed import Client, as_completed
    from distributed.scheduler import KilledWorker

    client = Client(scheduler) if isinstance(scheduler, str) else scheduler
    try:
        target = fmu_dir
        if ship_fmus:
            bundle = _fmu_bundle(fmu_dir)
            if bundle:
                target = client.scatter([bundle], broadcast=True, hash=False)[0]
        attempt = {}

        def submit(key):
            attempt[key] = attempt.get(key, 0) + 1
            run_id, scenario = items[key]
            return client.submit(execute, run_function, run_id, scenario, target,
                                 key=f"servoaxis-run-{run_id}-{attempt[key]}-{time.time_ns()}",
                                 pure=False, retries=0)

        futures = {}
        for key in items:
            futures[submit(key)] = key
        ac = as_completed(list(futures))
        for fut in ac:
            key = futures.pop(fut)
            row, error, final = None, None, False
            try:
                row = fut.result()
            except KilledWorker as exc:
                # the scheduler has already re-run it on allowed-failures workers
                error, final = f"worker died (dask KilledWorker: {exc})", True
            except Exception as exc:  # noqa: BLE001 - lost worker/connection: retried below
                error = f"{type(exc).__name__}: {exc}"
            fut.release()
            again = on_result(key, row, error, final=final)
            if again:
                new = submit(key)
                futures[new] = key
                ac.add(new)
    finally:
        if isinstance(scheduler, str):
            client.close()


def run_campaign(spec, out=None, scheduler=None, workers=None, fmu_dir=None, run_function=None,
                 retries=None, timeout=None, progress=True, retry_failed=False, ship_fmus=None,
                 summary=True, limit=None):
    """Run (or resume) the campaign ``spec`` (dict or TOML path); returns the results path.

    ``out``: results CSV (default out/campaigns/<name>.csv), appended to and
    resumed. ``scheduler``: None for local worker processes (``workers``,
    default os.cpu_count()), or a dask.distributed address ``tcp://HOST:PORT``
    (or a Client). ``run_function(scenario_dict, fmu_dir) -> metrics dict``
    (default :func:`run_scenario`) must be importable by the workers.
    ``retry_failed``: re-run runs recorded as failed. ``ship_fmus`` (default:
    when a scheduler is given): send the FMU files to the dask workers rather
    than their path. ``limit``: run at most this many of the pending runs.
    ``summary``: write <out>.summary.json/.md at the end.
    """
    if not isinstance(spec, dict):
        spec = load_spec(spec)
    name = spec.get("name", "campaign")
    out = Path(out or OUT / "campaigns" / f"{name}.csv")

    fmu_dir = str(Path(fmu_dir or FMU_DIR).resolve())
    run_function = run_function or _import(spec.get("run_function")) or run_scenario
    retries = int(spec.get("retries", 2) if retries is None else retries)
    timeout = spec.get("timeout") if timeout is None else timeout
    runs = expand(spec)
    results = ResultsFile(out)
    skip = {rid for rid, st in results.done.items() if st == "ok" or not retry_failed}
    todo = [r for r in runs if r.run_id not in skip]
    if limit is not None:
        todo = todo[:limit]
    by_key = {r.run_id: r for r in todo}
    attempts = {}
    failed = [0]

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(runs), initial=len(runs) - len(todo), desc=name, unit="run",
                   dynamic_ncols=True, smoothing=0.05)

    def record(key, row, error, final=False):
        run = by_key[key]
        attempts[key] = attempts.get(key, 0) + 1
        if row is None:
            if not final and attempts[key] <= retries:
                return True   # retry
            row = {"status": "failed", "error": f"{error} (attempt {attempts[key]})"}
        row.pop("traceback", None)
        row.pop("retry", None)
        full = dict(run.params)
        full.update(row)
        full["run_id"] = run.run_id
        full["attempts"] = attempts[key]
        full["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S")
        results.write(full)
        if full.get("status") != "ok":
            failed[0] += 1
        if bar is not None:
            bar.update(1)
            if failed[0]:
                bar.set_postfix(failed=failed[0])
        return False

    t0 = time.perf_counter()
    try:
        if todo:
            if scheduler is None:
                n = max(1, min(int(workers or os.cpu_count() or 1), len(todo)))
                pool = LocalPool(n)
                previous = _terminate_as_exit()
                try:
                    payload = {r.run_id: (run_function, r.run_id, r.scenario, fmu_dir) for r in todo}
                    pool.run(list(payload.items()),
                             lambda k, row, err: (k, payload[k]) if record(k, row, err) else None,
                             timeout=timeout)
                except BaseException:
                    pool.close(kill=True)     # Ctrl-C / SIGTERM: runs in progress are lost, nothing else
                    raise
                else:
                    pool.close()
                finally:
                    if previous is not None:
                        signal.signal(signal.SIGTERM, previous)
            else:
                items = {r.run_id: (r.run_id, r.scenario) for r in todo}

                _run_dask(scheduler, items, record,
                          ship_fmus if ship_fmus is not None else True, fmu_dir, run_function)
    finally:
        results.close()
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - t0
    if progress and todo:
        print(f"{name}: {len(todo)} runs in {elapsed:.1f} s ({len(todo) / elapsed * 60:.1f} runs/min), "
              f"{failed[0]} failed; results: {out}")
    if summary:
        paths = write_summary(out)
        if progress:
            print(headline_text(json.loads(Path(paths[0]).read_text())))
            print(f"summary: {paths[0]}, {paths[1]}")
    return out


def _import(path):
    """'package.module:function' -> the function (None for None)."""
    if not path:
        return None
    import importlib

    module, _, name = path.partition(":")
    return getattr(importlib.import_module(module), name)


def run_campaign_file(spec, out=None, scheduler=None, workers=None, fmu_dir=None, use_fault_manager=None,
                      **kwargs):
    """The ``servoaxis campaign SPEC.toml`` entry point; ``use_fault_manager``
    overrides the spec's default ("fmu", "core" or "none")."""
    spec = load_spec(spec)
    if use_fault_manager:
        spec["use_fault_manager"] = use_fault_manager
    return run_campaign(spec, out=out, scheduler=scheduler, workers=workers, fmu_dir=fmu_dir,
                        **kwargs)


# --------------------------------------------------------------------------- summary


def _num(x):
    if x is None:
        return None
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(x) else x


def _stats(values):
    v = np.asarray([x for x in values if _num(x) is not None], dtype=float)
    if not v.size:
        return {"n": 0, "mean": None, "median": None, "p95": None, "max": None}
    return {"n": int(v.size), "mean": float(v.mean()), "median": float(np.median(v)),
            "p95": float(np.percentile(v, 95)), "max": float(v.max())}


def _max_by_trajectory(rows, key):
    """{trajectory kind: largest value of ``key``} over the rows where it was evaluated."""
    out = {}
    for r in rows:
        v = _num(r.get(key))
        if v is None:
            continue
        traj = r.get("trajectory")
        try:
            kind = json.loads(traj).get("kind", "?") if isinstance(traj, str) else "?"
        except ValueError:
            kind = "?"
        out[kind] = max(out.get(kind, v), v)
    return dict(sorted(out.items()))


def isolation_correct(expected, diagnosed, strict=False):
    """Is ``diagnosed`` right for ``expected``?

    Offsets and process faults: the class itself, or (unless ``strict``) its
    ambiguity partner of Table 1 (supply_line_congestion / internal_leakage).
    Other sensor fault kinds (expected ``<sensor>_fault``): an offset class of
    that sensor, either sign, or its ``<sensor>_invalid`` class (a class the
    core adds beyond the paper for non-finite or out-of-range readings).
    """
    if not isinstance(diagnosed, str) or not isinstance(expected, str):
        return False
    if expected == diagnosed:
        return True
    if expected.endswith("_fault"):
        sensor = expected[:-len("_fault")]
        return diagnosed.startswith(sensor + "_offset_") or diagnosed == sensor + "_invalid"
    if not strict:
        return any({expected, diagnosed} <= pair for pair in AMBIGUOUS)
    return False


def table1_fault(row):
    """Does the run inject a fault of the paper's Table 1 (an offset on its sensors, a process fault)?"""
    if int(_num(row.get("process_fault")) or 0):
        return True
    return (int(_num(row.get("fault_kind")) or 0) == 1
            and row.get("fault_sensor_name") in TABLE1_SENSORS)


def _text(v):
    return v if isinstance(v, str) else ""


def _flag(v):
    v = _num(v)
    return bool(v) if v is not None else False


def summarize(results, rate_threshold=0.95, headline_fs=0.01):
    """Aggregate a results file (path or DataFrame) into a JSON-able dict."""
    df = results if not isinstance(results, (str, os.PathLike)) else read_results(results)
    rows = df.to_dict("records")
    ok = [r for r in rows if r.get("status") == "ok"]
    failed = [r for r in rows if r.get("status") != "ok"]
    s = {"runs": len(rows), "ok": len(ok), "failed": len(failed),
         "failed_runs": [{"run_id": r["run_id"], "label": _text(r.get("label")), "error": _text(r.get("error"))}
                         for r in failed[:50]],
         "wall_time_total_s": float(np.nansum([_num(r.get("wall_time")) or 0.0 for r in rows])),
         "simulated_time_total_s": float(np.nansum([_num(r.get("duration")) or 0.0 for r in ok]))}
    with_fm = [r for r in ok if _num(r.get("fault_free_time")) is not None]
    s["runs_with_fault_manager"] = len(with_fm)

    # false alarms
    def fa(subset):
        hours = sum(_num(r["fault_free_time"]) or 0.0 for r in subset) / 3600.0
        count = int(sum(_num(r.get("false_alarms")) or 0 for r in subset))
        atime = sum(_num(r.get("false_alarm_time")) or 0.0 for r in subset)
        return {"runs": len(subset), "runs_with_alarm": sum(1 for r in subset if (_num(r.get("false_alarms")) or 0) > 0),
                "count": count, "fault_free_hours": hours, "alarm_time_s": atime,
                "alarms_per_hour": count / hours if hours else None,
                "alarm_time_per_hour_s": atime / hours if hours else None,
                "runs_listed": [r["run_id"] for r in subset if (_num(r.get("false_alarms")) or 0) > 0][:20]}

    free = [r for r in with_fm if r.get("expected") == "fault_free"]
    s["false_alarms"] = {"fault_free_runs": fa(free), "all_runs_before_onset": fa(with_fm)}

    faulty = [r for r in with_fm if r.get("expected") != "fault_free"]
    # detection per class
    per_class = {}
    for r in faulty:
        per_class.setdefault(r["expected"], []).append(r)
    s["detection_per_class"] = {
        cls: {"runs": len(rs), "detected": sum(_flag(r.get("detected")) for r in rs),
              "rate": sum(_flag(r.get("detected")) for r in rs) / len(rs),
              "isolated_correct": sum(isolation_correct(cls, r.get("diagnosed")) for r in rs),
              "detection_delay_s": _stats(r.get("detection_delay") for r in rs),
              "isolation_delay_s": _stats(r.get("isolation_delay") for r in rs)}
        for cls, rs in sorted(per_class.items())}

    # detection rate against magnitude, offsets, per sensor
    by_mag = {}
    for r in faulty:
        if int(_num(r.get("fault_kind")) or 0) != 1 or _num(r.get("fault_fs")) is None:
            continue
        key = (r["fault_sensor_name"], round(float(r["fault_fs"]), 9))
        by_mag.setdefault(key, []).append(r)
    curves = {}
    for (sensor, fs), rs in sorted(by_mag.items()):
        pos = [r for r in rs if (_num(r.get("fault_sign")) or 1) > 0]
        neg = [r for r in rs if (_num(r.get("fault_sign")) or 1) < 0]

        def rate(sub, f=lambda r: _flag(r.get("detected"))):
            return sum(f(r) for r in sub) / len(sub) if sub else None

        curves.setdefault(sensor, []).append({
            "fs": fs, "runs": len(rs), "detected": sum(_flag(r.get("detected")) for r in rs),
            "rate": rate(rs), "rate_pos": rate(pos), "rate_neg": rate(neg),
            "isolated_rate": rate(rs, lambda r: isolation_correct(r["expected"], r.get("diagnosed"))),
            "isolated_rate_strict": rate(rs, lambda r: isolation_correct(r["expected"], r.get("diagnosed"), True)),
            "detection_delay_median_s": _stats(r.get("detection_delay") for r in rs)["median"]})
    s["detection_vs_magnitude"] = curves

    def smallest(points, key):
        """Smallest tested magnitude with rate >= threshold there and at every larger magnitude."""
        best = None
        for p in sorted(points, key=lambda p: -p["fs"]):
            if p[key] is None:
                continue
            if p[key] >= rate_threshold:
                best = p["fs"]
            else:
                break
        return best

    s["smallest_detectable_fs"] = {
        sensor: {"both_signs": smallest(pts, "rate"), "pos": smallest(pts, "rate_pos"),
                 "neg": smallest(pts, "rate_neg"), "isolated": smallest(pts, "isolated_rate"),
                 "tested": [p["fs"] for p in pts]}
        for sensor, pts in curves.items()}
    s["rate_threshold"] = rate_threshold

    # isolation confusion matrix (every faulty run; 'fault_free' = missed)
    matrix = {}
    for r in faulty:
        d = r.get("diagnosed") if isinstance(r.get("diagnosed"), str) else "fault_free"
        row = matrix.setdefault(r["expected"], {})
        row[d] = row.get(d, 0) + 1
    detected = [r for r in faulty if _flag(r.get("detected"))]
    t1 = [r for r in detected if table1_fault(r)]

    def frac(sub, strict):
        return sum(isolation_correct(r["expected"], r.get("diagnosed"), strict) for r in sub) / len(sub) if sub else None

    s["isolation"] = {
        "confusion": {k: dict(sorted(v.items())) for k, v in sorted(matrix.items())},
        "ambiguous_pairs": [sorted(p) for p in AMBIGUOUS],
        "detected_runs": len(detected), "table1_detected_runs": len(t1),
        "correct_rate_table1": frac(t1, False), "correct_rate_table1_strict": frac(t1, True),
        "correct_rate_all": frac(detected, False), "correct_rate_all_strict": frac(detected, True)}

    # soft sensor after the switch
    switched = [r for r in with_fm if _num(r.get("switch_time")) is not None]
    y_runs = [r for r in switched if int(_num(r.get("fault_sensor")) or 0) == 7]
    other = [r for r in switched if int(_num(r.get("fault_sensor")) or 0) != 7]
    keys = ("y_C_error_1s", "y_C_error_10s", "y_C_error_60s", "y_C_rms_10s")
    y_faults = [r for r in faulty if int(_num(r.get("fault_sensor")) or 0) == 7]
    rms = [_num(r.get("y_C_rms_10s")) for r in y_runs if _num(r.get("y_C_rms_10s")) is not None]
    s["soft_sensor"] = {
        "y_fault_runs": len(y_faults), "switched": len(y_runs),
        "spurious_switches": len(other), "spurious_switch_runs": [r["run_id"] for r in other][:20],
        **{k + "_m": _stats(r.get(k) for r in y_runs) for k in keys},
        "rms_10s_under_1mm": sum(v < 1e-3 for v in rms), "rms_10s_evaluated": len(rms),
        "rms_10s_max_by_trajectory_m": _max_by_trajectory(y_runs, "y_C_rms_10s")}

    # the acceptance criteria
    ffr = s["false_alarms"]["fault_free_runs"]
    crit = []
    crit.append({"criterion": "zero false alarms in fault-free runs",
                 "value": ffr["count"], "target": 0,
                 "pass": (ffr["count"] == 0) if ffr["runs"] else None,
                 "note": f"{ffr['runs']} fault-free runs, {ffr['fault_free_hours']:.3g} h"})
    worst, missing = None, []
    for sensor in TABLE1_SENSORS:
        pts = [p for p in curves.get(sensor, []) if abs(p["fs"] - headline_fs) < 1e-9]
        if not pts:
            missing.append(sensor)
            continue
        if worst is None or pts[0]["rate"] < worst[1]:
            worst = (sensor, pts[0]["rate"])
    crit.append({"criterion": f"{headline_fs * 100:g} %-of-FS offsets detected on every Table 1 sensor",
                 "value": None if worst is None else worst[1], "target": f">= {rate_threshold:g}",
                 "pass": None if (worst is None or missing) else worst[1] >= rate_threshold,
                 "note": ("lowest: " + worst[0] if worst else "")
                 + (f"; not tested: {', '.join(missing)}" if missing else "")})
    iso = s["isolation"]["correct_rate_table1"]
    crit.append({"criterion": "correct isolation of detected Table 1 faults (ambiguity pair counted)",
                 "value": iso, "target": f">= {rate_threshold:g}",
                 "pass": None if iso is None else iso >= rate_threshold,
                 "note": f"strict: {_fmt(s['isolation']['correct_rate_table1_strict'])}"})
    mx = s["soft_sensor"]["y_C_rms_10s_m"]["max"]
    crit.append({"criterion": "soft-sensor error RMS over 10 s after the switch < 1 mm (worst run)",
                 "value": mx, "target": "< 0.001 m", "pass": None if mx is None else mx < 1e-3,
                 "note": f"{s['soft_sensor']['rms_10s_under_1mm']}/{s['soft_sensor']['rms_10s_evaluated']} runs under 1 mm"
                         + (f"; {s['soft_sensor']['switched'] - s['soft_sensor']['rms_10s_evaluated']} switches "
                            "less than 10 s before the run's end not evaluated"
                            if s['soft_sensor']['switched'] > s['soft_sensor']['rms_10s_evaluated'] else "")})
    s["criteria"] = crit
    return s


def _fmt(v, unit=""):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}{unit}"
    return f"{v}{unit}"


def _pct(v):
    return "-" if v is None else f"{100 * v:.1f} %"


def _ms(v):
    return "-" if v is None else f"{1e3 * v:.1f}"


def _mm(v):
    return "-" if v is None else f"{1e3 * v:.3g}"


def _md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def headline_text(s):
    lines = []
    for c in s["criteria"]:
        mark = {True: "PASS", False: "FAIL", None: "n/a "}[c["pass"]]
        lines.append(f"  [{mark}] {c['criterion']}: {_fmt(c['value'])} (target {c['target']}) {c['note']}")
    return "\n".join(lines)


def summary_markdown(s, title="Campaign summary"):
    """The summary as a markdown page (for docs/results/)."""
    md = [f"# {title}", "",
          f"{s['runs']} runs ({s['ok']} ok, {s['failed']} failed); {s['runs_with_fault_manager']} with a "
          f"FaultManager; {s['simulated_time_total_s'] / 3600:.3g} h simulated in "
          f"{s['wall_time_total_s'] / 3600:.3g} h of worker time.", "",
          "## Acceptance criteria (issue 5)", ""]
    md.append(_md_table(["criterion", "value", "target", "result", "note"],
                        [[c["criterion"], _fmt(c["value"]), c["target"],
                          {True: "pass", False: "**FAIL**", None: "not measured"}[c["pass"]], c["note"]]
                         for c in s["criteria"]]))
    md += ["", "## False alarms", ""]
    md.append(_md_table(["operation", "runs", "runs with alarm", "alarms", "hours", "alarms/h", "alarm time s/h"],
                        [[k.replace("_", " "), v["runs"], v["runs_with_alarm"], v["count"],
                          f"{v['fault_free_hours']:.3g}", _fmt(v["alarms_per_hour"]),
                          _fmt(v["alarm_time_per_hour_s"])] for k, v in s["false_alarms"].items()]))
    md += ["", "## Detection per class", "",
           "Delays in ms (median / 95th percentile / max) from the onset."]
    md.append(_md_table(["expected class", "runs", "detected", "rate", "isolated correctly",
                         "detection delay", "isolation delay"],
                        [[k, v["runs"], v["detected"], _pct(v["rate"]), v["isolated_correct"],
                          " / ".join(_ms(v["detection_delay_s"][q]) for q in ("median", "p95", "max")),
                          " / ".join(_ms(v["isolation_delay_s"][q]) for q in ("median", "p95", "max"))]
                         for k, v in s["detection_per_class"].items()]))
    md += ["", "## Detection rate against offset magnitude", "",
           f"Smallest detectable offset: the smallest tested magnitude (fraction of full scale) detected in "
           f">= {100 * s['rate_threshold']:g} % of runs there and at every larger tested magnitude."]
    md.append(_md_table(["sensor", "both signs", "+", "-", "detected and isolated", "tested (% FS)"],
                        [[k, _pct(v["both_signs"]), _pct(v["pos"]), _pct(v["neg"]), _pct(v["isolated"]),
                          ", ".join(f"{100 * f:g}" for f in v["tested"])]
                         for k, v in s["smallest_detectable_fs"].items()]))
    for sensor, pts in s["detection_vs_magnitude"].items():
        md += ["", f"### {sensor}", ""]
        md.append(_md_table(["% FS", "runs", "detected", "+", "-", "isolated", "isolated strict", "median delay ms"],
                            [[f"{100 * p['fs']:g}", p["runs"], _pct(p["rate"]), _pct(p["rate_pos"]),
                              _pct(p["rate_neg"]), _pct(p["isolated_rate"]), _pct(p["isolated_rate_strict"]),
                              _ms(p["detection_delay_median_s"])] for p in pts]))
    iso = s["isolation"]
    md += ["", "## Isolation", "",
           f"Correct isolation of detected Table 1 faults: {_pct(iso['correct_rate_table1'])} "
           f"(strict {_pct(iso['correct_rate_table1_strict'])}); of all detected faults: "
           f"{_pct(iso['correct_rate_all'])} (strict {_pct(iso['correct_rate_all_strict'])}). "
           "The paper's Table 1 gives supply_line_congestion and internal_leakage the same symptoms; "
           "the lenient figure counts either for the other. Other fault kinds than offsets count as "
           "correct when an offset class or the <sensor>_invalid class of the same sensor is diagnosed.", ""]
    diag = sorted({d for row in iso["confusion"].values() for d in row})
    md.append(_md_table(["expected \\ diagnosed"] + diag,
                        [[e] + [row.get(d, "") for d in diag] for e, row in iso["confusion"].items()]))
    ss = s["soft_sensor"]
    md += ["", "## Soft sensor after the switch", "",
           f"{ss['switched']} switches in {ss['y_fault_runs']} runs with a position-sensor fault; "
           f"{ss['spurious_switches']} switches in runs without one. |y_C - y_true| in mm:", ""]
    md.append(_md_table(["figure", "runs", "mean", "median", "95th pct", "max"],
                        [[k, ss[k + "_m"]["n"]] + [_mm(ss[k + "_m"][q]) for q in ("mean", "median", "p95", "max")]
                         for k in ("y_C_error_1s", "y_C_error_10s", "y_C_error_60s", "y_C_rms_10s")]))
    by_traj = ss.get("rms_10s_max_by_trajectory_m") or {}
    if by_traj:
        md += ["", "Worst RMS over the 10 s after the switch, per trajectory: "
               + ", ".join(f"{k} {_mm(v)} mm" for k, v in by_traj.items()) + "."]
    if s["failed_runs"]:
        md += ["", "## Failed runs", ""]
        md.append(_md_table(["run_id", "run", "error"],
                            [[r["run_id"], r["label"], str(r["error"]).replace("|", "/")] for r in s["failed_runs"]]))
    return "\n".join(md) + "\n"


def write_summary(results, out=None, title=None):
    """Write <results>.summary.json and .md (or ``out``.json/.md); returns both paths."""
    results = Path(results)
    s = summarize(results)
    s["results_file"] = results.name
    base = Path(out) if out else results.with_suffix("")
    base = base.with_name(base.name.removesuffix(".json").removesuffix(".md"))
    if not out:
        base = base.with_name(base.name + ".summary")
    base.parent.mkdir(parents=True, exist_ok=True)
    jpath, mpath = base.with_name(base.name + ".json"), base.with_name(base.name + ".md")
    jpath.write_text(json.dumps(s, indent=1, default=str) + "\n")
    mpath.write_text(summary_markdown(s, title or f"Campaign summary: {results.stem}"))
    return jpath, mpath
