"""``make bench``: cost per step, real-time factor, tail latency, scaling, campaign throughput.

Every figure is the median of repeated runs on this machine, and every
comparison a ratio of figures measured in the same run. Results go to
``out/bench/bench.json`` and a table on the terminal.
"""
import gc
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from .master import FMU_DIR, SENSORS, Scenario, Slave, simulate

PAPER_TRAJECTORY = {"kind": "multisine", "offset": 0.15, "amplitude": 0.06}


def median_of(fn, repeats):
    """Median and all values of ``fn()`` (each call returns one figure)."""
    values = [fn() for _ in range(repeats)]
    return statistics.median(values), values


def recorded_sensors(stop_time=10.0, fmu_dir=None):
    """Plant sensor signals of a fault-free closed-loop run (inputs to replay)."""
    result = simulate(Scenario(stop_time=stop_time, trajectory=PAPER_TRAJECTORY, use_fault_manager="none",
                               plant={"noise_seed": 1}), fmu_dir=fmu_dir, record=list(SENSORS))
    return np.column_stack([result[s] for s in SENSORS])


def plant_step_us(fmu_dir, n=20000):
    """The plant FMU's fmi2DoStep at T_0 = 1 ms (valve held half open and reversing)."""
    plant = Slave(Path(fmu_dir) / "HydraulicServoAxis.fmu", "plant", {"noise_seed": 1})
    (u_port, _), = plant.ports(["u"])
    try:
        t0 = time.perf_counter()
        for k in range(n):
            if k % 500 == 0:
                u_port.set((0.5 if (k // 500) % 2 == 0 else -0.5,))
            plant.do_step(k * 1e-3, 1e-3)
        return (time.perf_counter() - t0) / n * 1e6
    finally:
        plant.free()


def core_step_us(sensors):
    """The fault-management core called directly, per sample."""
    from faultmanager import Manager, Params

    m = Manager(Params())
    step = m.step
    rows = [tuple(float(x) for x in row) for row in sensors]
    t0 = time.perf_counter()
    for row in rows:
        step(*row)
    return (time.perf_counter() - t0) / len(rows) * 1e6


def closed_loop(fmu_dir, mode="fmu", stop_time=20.0):
    """Wall time per step and real-time factor of the closed loop of three FMUs."""
    scenario = Scenario(stop_time=stop_time, trajectory=PAPER_TRAJECTORY, use_fault_manager=mode,
                        plant={"noise_seed": 1})
    t0 = time.perf_counter()
    result = simulate(scenario, fmu_dir=fmu_dir)
    wall = time.perf_counter() - t0
    return wall / len(result) * 1e6, stop_time / wall


def run_bench(out, quick=False, fmu_dir=None):
    fmu_dir = Path(fmu_dir or FMU_DIR)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    repeats = 3 if quick else 5
    figures = {}
    notes = {}

    def record(key, value, unit, what):
        figures[key] = {"value": value, "unit": unit, "what": what}

    sensors = recorded_sensors(fmu_dir=fmu_dir)

    med, _ = median_of(lambda: plant_step_us(fmu_dir), repeats)
    record("plant_step_us", med, "us", "HydraulicServoAxis fmi2DoStep (1 ms)")

    med, _ = median_of(lambda: core_step_us(sensors), repeats)
    record("core_step_us", med, "us", "FaultManager core, Manager.step, called directly")

    if (fmu_dir / "FaultManager.fmu").exists():
        from . import bench_fmu

        fmu_figures = bench_fmu.run(fmu_dir, sensors, repeats=repeats, quick=quick)
        for key, (value, unit, what) in fmu_figures.items():
            record(key, value, unit, what)

    for mode in ("none", "core", "fmu"):
        if mode == "fmu" and not (fmu_dir / "FaultManager.fmu").exists():
            continue
        runs = [closed_loop(fmu_dir, mode, stop_time=10.0 if quick else 20.0) for _ in range(repeats)]
        step = statistics.median(r[0] for r in runs)
        rtf = statistics.median(r[1] for r in runs)
        label = {"none": "plant + controller", "core": "plant + core + controller",
                 "fmu": "plant + FaultManager.fmu + controller"}[mode]
        record(f"closed_loop_{mode}_step_us", step, "us", f"closed loop per step, {label}")
        record(f"closed_loop_{mode}_rtf", rtf, "x", f"real-time factor, {label}")

    if "fmu_step_us" in figures and "floor_step_us" in figures:
        record("fmu_over_floor", figures["fmu_step_us"]["value"] / figures["floor_step_us"]["value"], "x",
               "FaultManager FMU round trip / trivial pythonfmu FMU round trip")

    machine = {"python": platform.python_version(), "machine": platform.machine(),
               "cpus": os.cpu_count(), "processor": platform.processor()}
    (out / "bench.json").write_text(json.dumps({"machine": machine, "repeats": repeats,
                                                "figures": figures, "notes": notes}, indent=2))
    print(format_table(figures))
    print(f"written: {out / 'bench.json'}")
    return figures


def format_table(figures):
    width = max(len(k) for k in figures)
    lines = [f"{'figure':<{width}}  {'value':>12}  what"]
    for key, f in figures.items():
        value = f["value"]
        text = f"{value:12.3f}" if isinstance(value, float) else f"{value!s:>12}"
        lines.append(f"{key:<{width}}  {text} {f['unit']:<3} {f['what']}")
    return "\n".join(lines)
