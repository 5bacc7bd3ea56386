"""One run of a campaign, in a worker: simulate a scenario and return its metrics as a flat row."""

import hashlib
import os
import socket
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np

from ..sim.metrics import class_names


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
        out["direction_isolation"] = None if not idx.size else "pos" if result["y_V"][idx[0]] > 0 else "neg"
    return out


def run_scenario(scenario, fmu_dir=None):
    """Default run function: simulate ``scenario`` (dict of Scenario fields) and return its metrics.
    With ``compare_without`` in the scenario, the same run without a FaultManager too: its control
    error beside (``tracking_rms_after_without``, ``tracking_rms_all_without``: never harm)."""
    from ..sim.master import Scenario, simulate
    from ..sim.metrics import run_metrics

    scenario = dict(scenario)
    compare = scenario.pop("compare_without", False)
    sc = Scenario.from_dict(scenario)
    result = simulate(sc, fmu_dir=fmu_dir, reuse=True)  # a worker's FMU instances, reset between runs
    names = class_names() if sc.use_fault_manager != "none" else None
    m = run_metrics(result, sc.plant, names, sc.second_fault)
    m.update(symptom_metrics(result, sc.plant))
    if compare:
        sc.use_fault_manager = "none"
        base = run_metrics(simulate(sc, fmu_dir=fmu_dir, reuse=True), sc.plant, None)
        for k in ("tracking_rms_after", "tracking_rms_all"):
            m[k + "_without"] = base.get(k)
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


def worker_exit():
    """What a campaign worker's exit handlers do, for a forked one (it ends in os._exit and runs
    none): free its FMU instances, remove its private extractions."""
    from ..sim import extraction, master

    master.INSTANCES.clear()
    extraction.remove_private()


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
