"""``make bench``: cost per step, real-time factor, tail latency, scaling, campaign throughput.

Every figure is the median of repeated runs on this machine, and every
comparison a ratio of figures measured in the same run. Results go to
``out/bench/bench.json`` and a table on the terminal.
"""

import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from ..paths import FMU_DIR
from ..sim.master import SENSORS, Scenario, Slave, simulate

PAPER_TRAJECTORY = {"kind": "multisine", "offset": 0.15, "amplitude": 0.06}


def median_of(fn, repeats):
    """Median and all values of ``fn()`` (each call returns one figure)."""
    values = [fn() for _ in range(repeats)]
    return statistics.median(values), values


def recorded_sensors(stop_time=10.0, fmu_dir=None):
    """Plant sensor signals of a fault-free closed-loop run (inputs to replay)."""
    result = simulate(
        Scenario(stop_time=stop_time, trajectory=PAPER_TRAJECTORY, use_fault_manager="none", plant={"noise_seed": 1}),
        fmu_dir=fmu_dir,
        record=list(SENSORS),
    )
    return np.column_stack([result[s] for s in SENSORS])


def plant_step_us(fmu_dir, n=20000):
    """The plant FMU's fmi2DoStep at T_0 = 1 ms (valve held half open and reversing)."""
    plant = Slave(Path(fmu_dir) / "HydraulicServoAxis.fmu", "plant", {"noise_seed": 1})
    ((u_port, _),) = plant.ports(["u"])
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


#: the core's operating modes (issue 15): the plant fault each replay carries from 5 s on (the model
#: has fitted the axis by then: model_valid, which a switch needs)
CORE_MODES = {
    "healthy": {},
    # a 1 %-of-FS offset on p_A: detected and diagnosed, y_C stays y (the detected path)
    "detected": {"fault_sensor": 3, "fault_kind": 1, "fault_magnitude": 0.01 * 160e5, "fault_time": 5.0},
    # the paper's +2 cm on y: detected in its sample and switched (the soft sensor's path)
    "switched": {"fault_sensor": 7, "fault_kind": 1, "fault_magnitude": 0.02, "fault_time": 5.0},
}


def core_mode_replay(mode, stop_time, fmu_dir=None):
    """Sensor rows (and u of the previous sample) of a closed-loop run with the fault of ``mode``."""
    plant = {"noise_seed": 3, **CORE_MODES[mode]}
    result = simulate(
        Scenario(stop_time=stop_time, trajectory=PAPER_TRAJECTORY, use_fault_manager="none", plant=plant),
        fmu_dir=fmu_dir,
        record=[*SENSORS, "u"],
    )
    u_prev = np.concatenate([[0.0], result["u"][:-1]])
    return [tuple(float(x) for x in row) for row in np.column_stack([*(result[s] for s in SENSORS), u_prev])]


def core_mode_us(rows, mode, minute=60000):
    """(median us per sample in ``mode``, median of the first and of the last minute in it) of
    Manager.step replaying ``rows``; only the samples in the mode count (healthy: no detection;
    detected: detected, not switched; switched: after the switch)."""
    from faultmanager import Manager, Params

    from .fmu import mode_of

    m = Manager(Params(u_available=True))
    step, clock = m.step, time.perf_counter
    times = []
    for row in rows:
        t0 = clock()
        step(*row)
        t1 = clock()
        if mode_of(m) == mode:
            times.append(t1 - t0)
    if len(times) < 1000:
        raise RuntimeError(f"core_mode_us: only {len(times)} samples in mode {mode}")
    first, last = times[:minute], times[-minute:]
    return statistics.median(times) * 1e6, statistics.median(first) * 1e6, statistics.median(last) * 1e6


def campaign_overhead(fmu_dir, n_small=4, n_large=12, stop_time=1.0):
    """(worker start-up s, seconds per run) of a 1-worker campaign of ``stop_time`` runs: the
    intercept and slope of its wall time over ``n_small`` and ``n_large`` runs."""
    walls = [n / campaign_runs_per_min(fmu_dir, 1, n, stop_time) * 60.0 for n in (n_small, n_large)]
    per_run = (walls[1] - walls[0]) / (n_large - n_small)
    return walls[0] - n_small * per_run, per_run


def reused_run_s(fmu_dir, stop_time, repeats=5):
    """Wall time [s] of one closed-loop run (fmu) on FMU instances reused from the previous run, as
    a campaign worker runs them (the instantiation is the worker's start-up, not the run's)."""
    scenario = Scenario(
        stop_time=stop_time, trajectory=PAPER_TRAJECTORY, use_fault_manager="fmu", plant={"noise_seed": 1}
    )
    simulate(scenario, fmu_dir=fmu_dir, reuse=True)
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate(scenario, fmu_dir=fmu_dir, reuse=True)
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls)


def closed_loop(fmu_dir, mode="fmu", stop_time=20.0):
    """Wall time per step and real-time factor of the closed loop of three FMUs."""
    scenario = Scenario(
        stop_time=stop_time, trajectory=PAPER_TRAJECTORY, use_fault_manager=mode, plant={"noise_seed": 1}
    )
    t0 = time.perf_counter()
    result = simulate(scenario, fmu_dir=fmu_dir)
    wall = time.perf_counter() - t0
    return wall / len(result) * 1e6, stop_time / wall


def _fm_xmlslave_classes():
    """The XmlSlave classes of the FaultManager FMUs loaded in this (Python) host."""
    import sys

    return [
        m.XmlSlave
        for name, m in list(sys.modules.items())
        if name.startswith("FaultManager_") and name.endswith("_pkg.xmlslave")
    ]


def campaign_runs_per_min(fmu_dir, workers, n_runs, stop_time, mode="fmu", fresh=True):
    """Throughput of run_campaign with ``workers`` local workers on a small fault-free spec.

    ``fresh``: measured in a new interpreter (its start not timed), as ``servoaxis campaign``
    runs: forked workers would otherwise inherit what the bench's own closed loops left in its
    process (extracted FMUs, parsed descriptions, the FaultManager's imported package, the
    trajectories' caches) and start faster than any user's."""
    if fresh:
        import subprocess
        import sys

        code = (
            "import sys; from servoaxis.bench.run import campaign_runs_per_min as f; "
            "print(repr(f(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), sys.argv[5], False)))"
        )
        args = [str(fmu_dir), str(workers), str(n_runs), repr(float(stop_time)), mode]
        out = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, check=True)
        return float(out.stdout.strip().splitlines()[-1])
    import tempfile

    from ..campaigns import run_campaign

    spec = {
        "name": "bench",
        "seed": 0,
        "use_fault_manager": mode,
        "retries": 0,
        "defaults": {"T_0": 1e-3, "trajectory": PAPER_TRAJECTORY},
        "group": [
            {
                "name": "ff",
                "fault_free": True,
                "stop_time": stop_time,
                "temperatures_C": [40.0],
                "noise_seeds": list(range(1, n_runs + 1)),
            }
        ],
    }
    with tempfile.TemporaryDirectory(prefix="bench_campaign_") as d:
        t0 = time.perf_counter()
        run_campaign(spec, out=Path(d) / "bench.csv", workers=workers, fmu_dir=fmu_dir, progress=False, summary=False)
        wall = time.perf_counter() - t0
    return n_runs / wall * 60.0


def selfcontained_vs_old(out, fm_path, sensors, rows, repeats, record, figures):
    """The self-contained FaultManager.fmu against today's build-environment FMU (bbd1da7's
    packaging on pythonfmu's runtime), side by side: size, cold instantiation, round trip per
    step; and the round trip against the core and the floor (issue 15: <= core + 1.5 x floor;
    issue 11: not slower than the old FMU by more than 10 %). Repeats interleaved."""
    from ..paths import BUILD_DIR
    from . import fmu as bench_fmu

    work = BUILD_DIR / "bench"
    work.mkdir(parents=True, exist_ok=True)
    old = bench_fmu.build_old_fmu(work / "old")
    old_today = bench_fmu.old_packaging_today_core(old, fm_path, work / "old_today" / "FaultManager.fmu")
    floor = bench_fmu.build_interface_floor(out / "floor")
    ins = bench_fmu.INPUTS
    record(
        "sc_fmu_size_MB", fm_path.stat().st_size / 1e6, "MB", "self-contained FaultManager.fmu, file size (target < 20)"
    )
    record(
        "old_fmu_size_MB",
        old.stat().st_size / 1e6,
        "MB",
        f"build-environment FaultManager.fmu ({bench_fmu.OLD_COMMIT}), file size (needs the .venv beside it)",
    )
    keys = ("sc_cold_c", "old_cold_c", "sc_cold_py", "old_cold_py", "sc_rt", "old_rt", "old_today_rt", "core", "floor")
    series = {k: [] for k in keys}
    for _ in range(repeats):
        series["sc_cold_c"].append(bench_fmu.cold_instantiate_ms(fm_path, "c", work))
        series["old_cold_c"].append(bench_fmu.cold_instantiate_ms(old, "c", work))
        series["sc_cold_py"].append(bench_fmu.cold_instantiate_ms(fm_path, "python", work))
        series["old_cold_py"].append(bench_fmu.cold_instantiate_ms(old, "python", work))
        series["sc_rt"].append(bench_fmu.round_trip(fm_path, ins, rows, "raw"))
        series["old_rt"].append(bench_fmu.round_trip(old, ins, rows, "raw"))
        series["old_today_rt"].append(bench_fmu.round_trip(old_today, ins, rows, "raw"))
        series["core"].append(core_step_us(sensors))
        series["floor"].append(bench_fmu.round_trip(floor, ins, rows, "raw"))
    m = {k: statistics.median(v) for k, v in series.items()}
    what = {
        "sc_cold_c": ("ms", "self-contained FMU: fresh C host (env -i) to an initialised instance (target < 300)"),
        "old_cold_c": ("ms", "old FMU: the same (starts the .venv's interpreter, imports numpy and scipy)"),
        "sc_cold_py": ("ms", "self-contained FMU: instantiate + initialise in a fresh Python host (fmpy)"),
        "old_cold_py": ("ms", "old FMU: the same"),
        "sc_rt": ("us", "self-contained FMU round trip: set 7 + doStep + get all outputs, raw ctypes"),
        "old_rt": ("us", "old FMU round trip, the same calls"),
        "old_today_rt": ("us", "old FMU's packaging carrying today's core and interface, the same calls"),
        "core": ("us", "the core's Manager.step, called directly"),
        "floor": ("us", "floor: FaultManager's interface, inputs copied to outputs, same packaging, same calls"),
    }
    for k, (unit, text) in what.items():
        record(f"{k}_{unit}", m[k], unit, text, series[k])
    record("sc_rt_over_old_rt", m["sc_rt"] / m["old_rt"], "x", "self-contained / old round trip (target <= 1.10)")
    record(
        "sc_rt_over_old_today_rt",
        m["sc_rt"] / m["old_today_rt"],
        "x",
        "self-contained / old packaging with today's core: the packaging's share of sc_rt_over_old_rt",
    )
    record(
        "sc_rt_layer_over_floor",
        (m["sc_rt"] - m["core"]) / m["floor"],
        "x",
        "(round trip - core) / floor (target <= 1.5)",
    )
    # the same comparison in instructions (callgrind): independent of the machine's load, which
    # moves the wall-time figures above by tens of percent here (2 CPUs shared)
    ir = {
        k: bench_fmu.instructions_per_step(p, sensors, work_dir=work)
        for k, p in (("sc", fm_path), ("old", old), ("core", "core"), ("floor", floor))
    }
    if None not in ir.values():
        for k, text in (
            ("sc", "self-contained FMU round trip"),
            ("core", "the core's Manager.step"),
            ("old", "old FMU round trip (its own, older core)"),
            ("floor", "floor round trip"),
        ):
            record(f"{k}_instructions_per_step", ir[k], "ins", f"{text}: instructions per step (callgrind)")
        record(
            "sc_layer_over_floor_instructions",
            (ir["sc"] - ir["core"]) / ir["floor"],
            "x",
            "(round trip - core) / floor in instructions (the layer's own work; target <= 1.5)",
        )
    rows_ = [
        ("FMU size [MB]", figures["sc_fmu_size_MB"]["value"], figures["old_fmu_size_MB"]["value"]),
        ("cold instantiate, C host [ms]", m["sc_cold_c"], m["old_cold_c"]),
        ("cold instantiate, Python host [ms]", m["sc_cold_py"], m["old_cold_py"]),
        ("round trip per step [us]", m["sc_rt"], m["old_rt"]),
    ]
    print(f"old packaging carrying today's core: round trip {m['old_today_rt']:.2f} us")
    print(f"\n{'':36s} {'self-contained':>15s} {'old (' + bench_fmu.OLD_COMMIT + ')':>15s}")
    for label, a, b in rows_:
        print(f"{label:36s} {a:15.2f} {b:15.2f}")
    print(f"{'core step [us]':36s} {m['core']:15.2f}\n{'floor round trip [us]':36s} {m['floor']:15.2f}")
    if None not in ir.values():
        print(f"{'round trip [instructions]':36s} {ir['sc']:15.0f} {ir['old']:15.0f}")
        print(f"{'core step, floor [instructions]':36s} {ir['core']:15.0f} {ir['floor']:15.0f}")
    print(flush=True)


def run_bench(out, quick=False, fmu_dir=None):
    from . import fmu as bench_fmu

    fmu_dir = Path(fmu_dir or FMU_DIR)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    repeats = 3 if quick else 5
    figures = {}
    load = {"before": os.getloadavg()}
    t_start = time.perf_counter()

    def record(key, value, unit, what, runs=None):
        figures[key] = {"value": value, "unit": unit, "what": what}
        if runs is not None:
            figures[key]["runs"] = runs
        print(f"  {key}: {value:.3f} {unit}", flush=True)

    def med(key, unit, what, fn):
        value, runs = median_of(fn, repeats)
        record(key, value, unit, what, runs)
        return value

    fm_path = fmu_dir / "FaultManager.fmu"
    sensors = recorded_sensors(fmu_dir=fmu_dir)
    rows = [tuple(float(x) for x in row) for row in sensors]
    selfcontained_vs_old(out, fm_path, sensors, rows, repeats, record, figures)
    # the floor: FaultManager.fmu's own interface with the inputs copied to the outputs, so that
    # the same call sequence (set 7, doStep, get every output) is timed; and the narrowest floor
    # (one input, one output) for what a single FMI call of each kind costs
    floor_path = bench_fmu.build_interface_floor(out / "floor")
    narrow_path = bench_fmu.build_floor(out / "floor")
    narrow_rows = [(r[-1],) for r in rows]
    ins = bench_fmu.INPUTS

    med("plant_step_us", "us", "HydraulicServoAxis fmi2DoStep (1 ms)", lambda: plant_step_us(fmu_dir))
    med("core_step_us", "us", "FaultManager core, Manager.step, called directly", lambda: core_step_us(sensors))
    med(
        "fmu_raw_us",
        "us",
        "FaultManager.fmu set 7 + doStep + get all outputs, raw ctypes on fmpy's FMU2Slave",
        lambda: bench_fmu.round_trip(fm_path, ins, rows, "raw"),
    )
    med(
        "fmu_fmpy_us",
        "us",
        "the same through fmpy's setReal/doStep/getReal/getInteger/getBoolean",
        lambda: bench_fmu.round_trip(fm_path, ins, rows, "fmpy"),
    )
    med(
        "floor_raw_us",
        "us",
        "floor: FaultManager's modelDescription, inputs copied to outputs, same packaging/shim, same calls, raw ctypes",
        lambda: bench_fmu.round_trip(floor_path, ins, rows, "raw"),
    )
    med(
        "floor_fmpy_us",
        "us",
        "the floor through fmpy's convenience methods (the same call sequence as fmu_fmpy_us)",
        lambda: bench_fmu.round_trip(floor_path, ins, rows, "fmpy"),
    )
    med(
        "floor_narrow_raw_us",
        "us",
        "narrowest floor (y = x: set 1, doStep, get 1), raw ctypes",
        lambda: bench_fmu.round_trip(narrow_path, ("x",), narrow_rows, "raw"),
    )
    med(
        "floor_narrow_fmpy_us",
        "us",
        "narrowest floor through fmpy",
        lambda: bench_fmu.round_trip(narrow_path, ("x",), narrow_rows, "fmpy"),
    )
    v = lambda k: figures[k]["value"]  # noqa: E731
    for key, over, under, what in (
        (
            "fmu_over_floor_fmpy",
            "fmu_fmpy_us",
            "floor_fmpy_us",
            "FaultManager FMU / floor, same fmpy call sequence (target <= 6)",
        ),
        ("fmu_over_floor_raw", "fmu_raw_us", "floor_raw_us", "FaultManager FMU / floor, raw calls"),
        (
            "fmu_over_floor_narrow_raw",
            "fmu_raw_us",
            "floor_narrow_raw_us",
            "FaultManager FMU / narrowest floor (y = x), raw calls",
        ),
        ("fmu_over_core", "fmu_raw_us", "core_step_us", "FaultManager FMU raw / core called directly"),
    ):
        record(key, v(over) / v(under), "x", what)

    stop = 10.0 if quick else 20.0
    for mode in ("none", "core", "fmu"):
        runs = [closed_loop(fmu_dir, mode, stop_time=stop) for _ in range(repeats)]
        label = {
            "none": "plant + controller",
            "core": "plant + core + controller",
            "fmu": "plant + FaultManager.fmu + controller",
        }[mode]
        for i, (key, unit, text) in enumerate(
            (
                (f"closed_loop_{mode}_step_us", "us", f"closed loop per step, {label}"),
                (f"closed_loop_{mode}_rtf", "x", f"real-time factor, {label} (target >= 20 for fmu)"),
            )
        ):
            values = [r[i] for r in runs]
            record(key, statistics.median(values), unit, text, values)
    record(
        "master_overhead_us",
        v("closed_loop_fmu_step_us") - v("fmu_raw_us") - v("plant_step_us"),
        "us",
        "closed loop (fmu) - FaultManager FMU raw - plant doStep: controller + master",
    )

    # tail latency over a 10-minute simulated run (quick: 1 minute)
    # At SCHED_FIFO with memory locked where the system allows it (a test-bed host runs its 1 kHz
    # loop so); 30 ms untimed pauses every 0.2 s keep the kernel's RT throttling out of the figures
    n_tail = 60000 if quick else 600000
    pause = {"pause_every_s": 0.2, "pause_s": 0.03}
    with bench_fmu.realtime() as rt:
        times = bench_fmu.step_times(fm_path, bench_fmu.INPUTS, rows, n_tail, **pause)
    pc = bench_fmu.percentiles(times)
    for k, val in pc.items():
        record(
            f"tail_doStep_{k}_us",
            val,
            "us",
            f"FaultManager fmi2DoStep over {n_tail} steps, {k} "
            f"({'SCHED_FIFO' if rt.active else 'default scheduling'}; targets p999 < 200, max < 1000)",
        )
    record(
        "tail_doStep_over_1ms",
        sum(1 for x in times if x > 1000.0),
        "steps",
        f"doSteps longer than 1 ms among the {n_tail}",
    )
    gap_s = 5.0 if quick else 30.0
    with bench_fmu.realtime():
        gap, gaps_over = bench_fmu.machine_gaps(gap_s, **pause)
    record(
        "machine_gap_max_us",
        gap,
        "us",
        f"longest stall of a busy loop over {gap_s:g} s, same scheduling (the machine's own jitter floor)",
    )
    record("machine_gaps_over_1ms", gaps_over, "gaps", f"stalls > 1 ms of that loop in {gap_s:g} s")
    n_ref = 20000 if quick else 200000
    with bench_fmu.realtime():
        ref = bench_fmu.percentiles(bench_fmu.machine_work_times(n_ref, pc["median"], **pause))
    record(
        "machine_work_median_us",
        ref["median"],
        "us",
        f"a fixed pure-Python workload sized to the doStep median, {n_ref} times, same scheduling: median",
    )
    record("machine_work_p999_us", ref["p999"], "us", "... its p99.9 (the machine's tail for a step of that length)")
    record("machine_work_max_us", ref["max"], "us", "... its max")
    minute = min(60000, n_tail // 2)
    record("first_minute_doStep_median_us", statistics.median(times[:minute]), "us", "median doStep, first minute")
    record("last_minute_doStep_median_us", statistics.median(times[-minute:]), "us", "median doStep, last minute")
    record(
        "last_over_first_minute",
        v("last_minute_doStep_median_us") / v("first_minute_doStep_median_us"),
        "x",
        "growth over the run (1 = none)",
    )
    # the same with the collector left running inside the step (what the facade did before)
    n_cmp = 30000 if quick else 120000
    classes = _fm_xmlslave_classes()
    for c in classes:
        c.GC_OFF_IN_STEP = False
    try:
        with bench_fmu.realtime():
            pg = bench_fmu.percentiles(bench_fmu.step_times(fm_path, bench_fmu.INPUTS, rows, n_cmp, **pause))
    finally:
        for c in classes:
            c.GC_OFF_IN_STEP = True
    pn = bench_fmu.percentiles(times[:n_cmp])
    for k in ("p999", "max"):
        record(f"tail_gc_in_step_{k}_us", pg[k], "us", f"doStep {k} over {n_cmp} steps, collector on in the step")
        record(
            f"tail_gc_off_in_step_{k}_us", pn[k], "us", f"doStep {k}, first {n_cmp} steps, collector off in the step"
        )

    n_grow = 2000 if quick else 5000
    for n_inst in (1, 4, 16):
        med(
            f"instances_{n_inst}_step_us",
            "us",
            f"FaultManager FMU raw per step and instance, {n_inst} instances",
            lambda n_inst=n_inst: bench_fmu.instances_step_us(fm_path, bench_fmu.INPUTS, rows, n_inst, n_grow),
        )
    record(
        "instances_16_over_1",
        v("instances_16_step_us") / v("instances_1_step_us"),
        "x",
        "per-instance cost, 16 instances / 1",
    )

    core_modes(record, figures, 60.0 if quick else 600.0, fmu_dir)
    campaign_figures(record, figures, fmu_dir, quick)

    all_workers = os.cpu_count() or 1
    c_repeats = 1 if quick else 3
    n_runs, c_stop = (2 * all_workers, 3.0) if quick else (4 * all_workers, 5.0)
    one = [campaign_runs_per_min(fmu_dir, 1, n_runs, c_stop) for _ in range(c_repeats)]
    record(
        "campaign_1_worker_runs_per_min",
        statistics.median(one),
        "runs/min",
        f"run_campaign, 1 worker, {n_runs} fault-free runs of {c_stop} s (fmu)",
        one,
    )
    many = [campaign_runs_per_min(fmu_dir, all_workers, n_runs, c_stop) for _ in range(c_repeats)]
    record(
        "campaign_all_workers_runs_per_min",
        statistics.median(many),
        "runs/min",
        f"run_campaign, {all_workers} workers, same spec",
        many,
    )
    record(
        "campaign_scaling_efficiency",
        v("campaign_all_workers_runs_per_min") / (all_workers * v("campaign_1_worker_runs_per_min")),
        "x",
        f"throughput / ({all_workers} x one worker)",
    )

    load["after"] = os.getloadavg()
    machine = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "processor": platform.processor(),
        "loadavg": load,
    }
    notes = {
        "quick": quick,
        "wall_s": time.perf_counter() - t_start,
        "tail_scheduling": ("SCHED_FIFO 50, mlockall" if rt.active else "default (SCHED_FIFO not permitted)")
        + "; 30 ms untimed pause every 0.2 s",
        "gc": "FaultManager.fmu: collector disabled inside each doStep (re-enabled after; nothing frozen)",
        "old_fmu": "built from bbd1da7's sources (pythonfmu runtime) into build/bench/old",
    }
    (out / "bench.json").write_text(
        json.dumps({"machine": machine, "repeats": repeats, "figures": figures, "notes": notes}, indent=2)
    )
    print(format_table(figures))
    print(f"load average (1, 5, 15 min) before {load['before']}, after {load['after']}; {os.cpu_count()} CPUs")
    print(f"written: {out / 'bench.json'}")
    return figures


def core_modes(record, figures, stop_time, fmu_dir):
    """The core per operating mode over a ``stop_time`` replay, and its growth (last / first minute);
    the healthy and switched modes also in instructions (callgrind, if installed)."""
    from .fmu import core_mode_instructions

    ir = {}
    for mode in CORE_MODES:
        rows = core_mode_replay(mode, stop_time, fmu_dir)
        med, first, last = core_mode_us(rows, mode)
        record(f"core_{mode}_us", med, "us", f"Manager.step while {mode} ({stop_time:g} s replay, u connected)")
        record(f"core_{mode}_growth", last / first, "x", f"{mode}: median of the last minute / the first")
        if mode in ("healthy", "switched"):
            ir[mode] = core_mode_instructions(rows, mode)
    if None not in ir.values():
        record(
            "core_switched_over_healthy_instructions",
            ir["switched"] / ir["healthy"],
            "x",
            f"the same in instructions (callgrind; {ir['switched'] / 1e3:.0f} k against {ir['healthy'] / 1e3:.0f} k)",
        )
    record(
        "core_detected_over_healthy",
        figures["core_detected_us"]["value"] / figures["core_healthy_us"]["value"],
        "x",
        "core after a detection / before it (target <= 1.1)",
    )
    record(
        "core_switched_over_healthy",
        figures["core_switched_us"]["value"] / figures["core_healthy_us"]["value"],
        "x",
        "core after the switch / before any detection",
    )


def campaign_figures(record, figures, fmu_dir, quick):
    """Campaigns of 1-s runs (issue 15's spec: 8 runs) on 1 and on every worker, and what a worker
    costs to start and a run costs beyond its simulation."""
    from ..campaigns.pools import start_method

    all_workers = os.cpu_count() or 1
    n = 8
    for workers in sorted({1, all_workers}):
        runs = [campaign_runs_per_min(fmu_dir, workers, n, 1.0) for _ in range(1 if quick else 3)]
        record(
            f"campaign_1s_{workers}_workers_runs_per_min",
            statistics.median(runs),
            "runs/min",
            f"run_campaign, {workers} worker(s), {n} fault-free runs of 1 s (fmu; workers {start_method()}ed)",
            runs,
        )
    record(
        "campaign_1s_scaling",
        figures[f"campaign_1s_{all_workers}_workers_runs_per_min"]["value"]
        / figures["campaign_1s_1_workers_runs_per_min"]["value"],
        "x",
        f"{all_workers} workers / 1 worker, 1-s runs (target >= 1.7 on 2)",
    )
    start, per_run = campaign_overhead(fmu_dir)
    sim = reused_run_s(fmu_dir, 1.0)
    record("campaign_worker_start_s", start, "s", "1-worker campaign: wall time at 0 runs (fit over 4 and 12 runs)")
    record("campaign_per_run_s", per_run, "s", "1-worker campaign: wall time per 1-s run (same fit)")
    record(
        "campaign_per_run_overhead_s",
        per_run - sim,
        "s",
        "per run beyond its closed-loop simulation on reused instances (metrics, CSV, IPC)",
    )


def format_table(figures):
    width = max(len(k) for k in figures)
    lines = [f"{'figure':<{width}}  {'value':>12}  what"]
    for key, f in figures.items():
        value = f["value"]
        text = f"{value:12.3f}" if isinstance(value, float) else f"{value!s:>12}"
        lines.append(f"{key:<{width}}  {text} {f['unit']:<3} {f['what']}")
    return "\n".join(lines)
