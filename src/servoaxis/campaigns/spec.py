"""Campaign specs: from a TOML file to the deterministic list of runs, each with a stable id.

See the package docstring (:mod:`servoaxis.campaigns`) for the spec format.
"""

import hashlib
import json
import math
import zlib
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path

import numpy as np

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
T_P_SPAN = 100.0  # K
Y_V_SPAN = 1e-3  # m
DEFAULT_P_RANGE = 160e5
DEFAULT_STROKE = 0.3

PARAM_COLUMNS = [
    "run_id",
    "group",
    "label",
    "fault_sensor",
    "fault_sensor_name",
    "fault_kind",
    "fault_kind_name",
    "fault_fs",
    "fault_sign",
    "fault_magnitude",
    "fault_time",
    "process_fault",
    "process_fault_name",
    "process_fault_magnitude",
    "process_fault_time",
    "temperature_C",
    "T_P_start",
    "trajectory",
    "noise_seed",
    "stop_time",
    "T_0",
    "use_fault_manager",
    "fault_manager",
    "scenario",
]
#: the plant's fault parameters (../shared/INTERFACE.md): a run sets them, a group's plant dict may not
FAULT_KEYS = (
    "fault_sensor",
    "fault_kind",
    "fault_magnitude",
    "fault_time",
    "process_fault",
    "process_fault_magnitude",
    "process_fault_time",
)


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
        raise ValueError(f"group {group.get('name')!r} has no fault axis (fault_free, sensors or process_faults)")
    return faults


_AXES = {  # axis key -> default
    "magnitudes_fs": [0.01],
    "signs": [1],
    "fault_times": [10.0],
    "process_magnitudes": [0.3],
    "temperatures_C": [40.0],
    "trajectories": [None],
    "loads": [None],
    "noise_seeds": [1],
}


#: group keys of the second fault (injected by the harness after the switch; sim/second_fault.py)
_SECOND_KEYS = ("second_sensors", "second_kinds", "second_magnitudes_fs", "second_signs")


def _second_axis(group):
    """The second faults of a group (the product of its ``second_*`` keys), or [None] without any.
    Stuck and loss take no magnitude and no sign."""
    sensors = group.get("second_sensors")
    if not sensors:
        return [None]
    out = []
    for s, k in product(sensors, group.get("second_kinds", ["offset"])):
        if k in ("stuck", "loss"):
            out.append({"sensor": s, "kind": k})
            continue
        for fs, sign in product(group.get("second_magnitudes_fs", [0.02]), group.get("second_signs", [1])):
            out.append({"sensor": s, "kind": k, "fs": float(fs), "sign": 1 if float(sign) >= 0 else -1})
    return out


def _second_fault(spec, group, second, plant, first_time):
    """(scenario's second_fault, label suffix) of an entry of :func:`_second_axis`: onset
    ``second_delay`` (default 10) s after the first fault, magnitudes as fractions of full scale."""
    if second is None:
        return None, ""
    delay = float(group.get("second_delay", spec.get("second_delay", 10.0)))
    sf = {"sensor": second["sensor"], "kind": second["kind"], "time": float(first_time or 0.0) + delay}
    label = f"; then {second['sensor']} {second['kind']}"
    if "fs" in second:
        sf["magnitude"] = second["sign"] * second["fs"] * full_scale(second["sensor"], plant)
        label += f" {'+' if second['sign'] > 0 else '-'}{100 * second['fs']:g}%FS"
    return sf, label


def _is_range(v):
    return isinstance(v, dict) and "min" in v and "max" in v


def _grid_points(group):
    axes = {}
    for key, default in _AXES.items():
        v = group.get(key, default)
        if _is_range(v):
            raise ValueError(f"group {group['name']!r}: {key} is a range; ranges need 'sample = N'")
        axes[key] = v if isinstance(v, list) else [v]
    axes["second"] = _second_axis(group)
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
        point = {
            key: _draw(rng, group.get(key, default), integer=(key == "noise_seeds")) for key, default in _AXES.items()
        }
        if any(k in group for k in _SECOND_KEYS):  # only then: other groups draw what they drew
            point["second"] = _draw(rng, _second_axis(group))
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
    trajectory = _trajectory(
        point["trajectories"]
        or group.get("trajectory")
        or spec.get("trajectory")
        or defaults.get("trajectory")
        or {"kind": "sine"}
    )
    load = point["loads"] or group.get("load") or spec.get("load") or defaults.get("load")
    stop_time = float(group.get("stop_time", spec.get("stop_time", defaults.get("stop_time", 20.0))))
    T_0 = float(group.get("T_0", spec.get("T_0", defaults.get("T_0", 1e-3))))
    mode = group.get("use_fault_manager", spec.get("use_fault_manager", "fmu"))
    drift_time = float(group.get("drift_time", spec.get("drift_time", 10.0)))

    temperature = float(point["temperatures_C"])
    plant["T_P_start"] = 273.15 + temperature
    plant["noise_seed"] = int(point["noise_seeds"])
    p = {
        "group": group["name"],
        "fault_sensor": 0,
        "fault_kind": 0,
        "fault_fs": None,
        "fault_sign": None,
        "fault_magnitude": None,
        "fault_time": None,
        "process_fault": 0,
        "process_fault_magnitude": None,
        "process_fault_time": None,
    }
    for key in FAULT_KEYS:
        plant.pop(key, None)
    if fault["type"] == "sensor":
        s, k = fault["sensor"], fault["kind"]
        name = SENSOR_NAMES[s]
        fs = float(point["magnitudes_fs"]) if k not in (4, 5) else None
        sign = (1 if float(point["signs"]) >= 0 else -1) if k in (1, 2, 3) else None
        magnitude = fault_magnitude(k, fs or 0.0, sign or 1, full_scale(name, plant), drift_time)
        plant.update(fault_sensor=s, fault_kind=k, fault_magnitude=magnitude, fault_time=float(point["fault_times"]))
        p.update(
            fault_sensor=s,
            fault_kind=k,
            fault_fs=fs,
            fault_sign=sign,
            fault_magnitude=magnitude,
            fault_time=float(point["fault_times"]),
        )
        label = f"{name} {KIND_NAMES[k]}"
        if fs is not None:
            label += f" {'' if sign is None else '+' if sign > 0 else '-'}{fs * 100:g}%FS"
    elif fault["type"] == "process":
        pf = fault["process"]
        plant.update(
            process_fault=pf,
            process_fault_magnitude=float(point["process_magnitudes"]),
            process_fault_time=float(point["fault_times"]),
        )
        p.update(
            process_fault=pf,
            process_fault_magnitude=float(point["process_magnitudes"]),
            process_fault_time=float(point["fault_times"]),
        )
        label = f"{PROCESS_NAMES[pf]} {float(point['process_magnitudes']):g}"
    else:
        label = "fault free"

    scenario = _clean(
        {
            "stop_time": stop_time,
            "T_0": T_0,
            "trajectory": trajectory,
            "plant": plant,
            "fault_manager": fm,
            "controller": controller,
            "use_fault_manager": mode,
        }
    )
    if load:  # only then: the ids of runs without a load stay what they were
        scenario["load"] = _clean(dict(load))
    second, suffix = _second_fault(spec, group, point.get("second"), plant, p["fault_time"])
    if second:  # likewise
        scenario["second_fault"] = _clean(second)
        label += suffix
    if group.get("compare_without", spec.get("compare_without")):
        scenario["compare_without"] = True
    rid = run_id_of(scenario)
    scenario["name"] = rid
    p.update(
        run_id=rid,
        label=label,
        fault_sensor_name=SENSOR_NAMES.get(p["fault_sensor"], ""),
        fault_kind_name=KIND_NAMES.get(p["fault_kind"], ""),
        process_fault_name=PROCESS_NAMES.get(p["process_fault"], ""),
        temperature_C=temperature,
        T_P_start=plant["T_P_start"],
        trajectory=canonical(trajectory),
        noise_seed=plant["noise_seed"],
        stop_time=stop_time,
        T_0=T_0,
        use_fault_manager=mode,
        fault_manager=canonical(fm),
        scenario=canonical(scenario),
    )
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
