"""Run (or resume) a campaign: expand the spec, skip what the results file has, run the rest, summarise."""

import json
import os
import signal
import time
from pathlib import Path

from ..paths import FMU_DIR, OUT
from .pools import LocalPool, _run_dask, _terminate_as_exit, start_method
from .results import ResultsFile
from .runs import run_scenario
from .spec import expand, load_spec
from .summary import headline_text, write_summary


# Its keyword parameters, one per line as ruff format writes them, resemble other long keyword
# lists by shape alone (tests/test_core_decision.py's run and its call of decide): deliberate,
# no logic is shared.
def run_campaign(
    spec,
    out=None,
    scheduler=None,
    workers=None,
    fmu_dir=None,
    run_function=None,
    retries=None,
    timeout=None,
    progress=True,
    retry_failed=False,
    ship_fmus=None,
    summary=True,
    limit=None,
):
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
    pool = None
    try:
        if todo and scheduler is None:
            pool = _local_pool(len(todo), workers, results.descriptors)
        rec = _Recorder(
            results,
            {r.run_id: r for r in todo},
            retries,
            _progress_bar(name, len(runs), len(runs) - len(todo)) if progress else None,
        )
    except BaseException:
        if pool is not None:
            pool.close(kill=True)
        results.close()
        raise
    t0 = time.perf_counter()
    try:
        if pool is not None:
            _run_local(pool, todo, rec, run_function, fmu_dir, timeout)
        elif todo:
            items = {r.run_id: (r.run_id, r.scenario) for r in todo}
            _run_dask(scheduler, items, rec, ship_fmus if ship_fmus is not None else True, fmu_dir, run_function)
    finally:
        results.close()
        if rec.bar is not None:
            rec.bar.close()
    elapsed = time.perf_counter() - t0
    if progress and todo:
        print(
            f"{name}: {len(todo)} runs in {elapsed:.1f} s ({len(todo) / elapsed * 60:.1f} runs/min), "
            f"{rec.failed} failed; results: {out}"
        )
    if summary:
        paths = write_summary(out)
        if progress:
            print(headline_text(json.loads(Path(paths[0]).read_text())))
            print(f"summary: {paths[0]}, {paths[1]}")
    return out


def _progress_bar(name, total, initial):
    """The campaign's bar, without tqdm's monitor thread (a thread in the campaign's process would
    make the workers that replace dead ones spawn, :func:`.pools.start_method`; the bar is updated
    at each finished run, which is all the monitor would catch up on)."""
    from tqdm import tqdm

    class Bar(tqdm):
        monitor_interval = 0

    return Bar(total=total, initial=initial, desc=name, unit="run", dynamic_ncols=True, smoothing=0.05)


class _Recorder:
    """Writes each finished run's row; says whether a run whose worker died is to be retried."""

    def __init__(self, results, by_key, retries, bar):
        self.results = results
        self.by_key = by_key
        self.retries = retries
        self.bar = bar
        self.attempts = {}
        self.failed = 0

    def __call__(self, key, row, error, final=False):
        """Record the run ``key`` (``row``: its metrics, or None if its worker died with ``error``);
        True: run it again."""
        run = self.by_key[key]
        self.attempts[key] = self.attempts.get(key, 0) + 1
        if row is None:
            if not final and self.attempts[key] <= self.retries:
                return True
            row = {"status": "failed", "error": f"{error} (attempt {self.attempts[key]})"}
        row.pop("traceback", None)
        row.pop("retry", None)
        full = dict(run.params)
        full.update(row)
        full["run_id"] = run.run_id
        full["attempts"] = self.attempts[key]
        full["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S")
        self.results.write(full)
        if full.get("status") != "ok":
            self.failed += 1
        if self.bar is not None:
            self.bar.update(1)
            if self.failed:
                self.bar.set_postfix(failed=self.failed)
        return False


#: What every run of a worker imports: imported once in the campaign's process before its workers
#: fork, so that none of them pays it (fmpy, the master, numpy.random of the trajectories: ~70 ms of
#: a worker's start). A spawned worker imports them itself, as before.
WORKER_IMPORTS = ("numpy.random", "servoaxis.sim.master", "servoaxis.sim.metrics")


def _local_pool(n_todo, workers, close_in_workers=None):
    """The local workers of ``n_todo`` runs: forked with :data:`WORKER_IMPORTS` where that is safe
    (``close_in_workers``: the parent's descriptors they close, :class:`LocalPool`)."""
    n = max(1, min(int(workers or os.cpu_count() or 1), n_todo))
    if start_method() == "fork":
        import importlib

        for module in WORKER_IMPORTS:
            importlib.import_module(module)
    return LocalPool(n, close_in_workers=close_in_workers)


def _run_local(pool, todo, record, run_function, fmu_dir, timeout):
    previous = _terminate_as_exit()
    try:
        payload = {r.run_id: (run_function, r.run_id, r.scenario, fmu_dir) for r in todo}
        pool.run(
            list(payload.items()), lambda k, row, err: (k, payload[k]) if record(k, row, err) else None, timeout=timeout
        )
    except BaseException:
        pool.close(kill=True)  # Ctrl-C / SIGTERM: runs in progress are lost, nothing else
        raise
    else:
        pool.close()
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _import(path):
    """'package.module:function' -> the function (None for None)."""
    if not path:
        return None
    import importlib

    module, _, name = path.partition(":")
    return getattr(importlib.import_module(module), name)


def run_campaign_file(
    spec, out=None, scheduler=None, workers=None, fmu_dir=None, use_fault_manager=None, compare_without=False, **kwargs
):
    """The ``servoaxis campaign SPEC.toml`` entry point; ``use_fault_manager``
    overrides the spec's default ("fmu", "core" or "none"); ``compare_without`` adds to every run
    the same run without a FaultManager (as the spec key of that name)."""
    spec = load_spec(spec)
    if use_fault_manager:
        spec["use_fault_manager"] = use_fault_manager
    if compare_without:
        spec["compare_without"] = True
    return run_campaign(spec, out=out, scheduler=scheduler, workers=workers, fmu_dir=fmu_dir, **kwargs)
