"""Campaigns: many closed-loop runs from one TOML spec, in parallel, resumable.

Modules: :mod:`.spec` (spec -> runs), :mod:`.runs` (one run in a worker),
:mod:`.results` (the results file), :mod:`.pools` (local workers, dask),
:mod:`.runner` (run or resume a campaign), :mod:`.summary` (figures and
markdown).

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
    run_function = "pkg.mod:func"  # instead of servoaxis.campaigns:run_scenario (func(scenario, fmu_dir) -> dict)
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

from .results import COLUMNS, ResultsFile, read_results
from .runner import run_campaign, run_campaign_file
from .runs import execute, flatten, run_scenario, symptom_metrics
from .spec import (
    KIND_CODES,
    KIND_NAMES,
    PROCESS_CODES,
    PROCESS_NAMES,
    SENSOR_CODES,
    SENSOR_NAMES,
    TABLE1_SENSORS,
    Run,
    expand,
    fault_magnitude,
    full_scale,
    load_spec,
    run_id_of,
)
from .summary import headline_text, isolation_correct, summarize, summary_markdown, write_summary

__all__ = [
    "COLUMNS",
    "KIND_CODES",
    "KIND_NAMES",
    "PROCESS_CODES",
    "PROCESS_NAMES",
    "ResultsFile",
    "Run",
    "SENSOR_CODES",
    "SENSOR_NAMES",
    "TABLE1_SENSORS",
    "execute",
    "expand",
    "fault_magnitude",
    "flatten",
    "full_scale",
    "headline_text",
    "isolation_correct",
    "load_spec",
    "read_results",
    "run_campaign",
    "run_campaign_file",
    "run_id_of",
    "run_scenario",
    "summarize",
    "summary_markdown",
    "symptom_metrics",
    "write_summary",
]
