"""Run (or resume) a campaign: expand the spec, skip what the results file has, run the rest, summarise."""
import json
import os
import signal
import time
from pathlib import Path

from ..paths import FMU_DIR, OUT
from .pools import LocalPool, _run_dask, _terminate_as_exit
from .results import ResultsFile
from .runs import run_scenario
from .spec import expand, load_spec
from .summary import headline_text, write_summary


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
