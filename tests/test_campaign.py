"""servoaxis.campaigns: expansion, resume, retry after a worker death, dask, summary figures.

Most tests inject fake run functions (module-level here so the spawned
workers can import them); the tests marked by the FMUs run real closed-loop
simulations of the plant and controller (``use_fault_manager = "none"``) and
skip while build/fmus is not built yet.
"""

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from campaign_rows import offset_fault, result_row
from servoaxis import campaigns as c
from servoaxis import paths
from servoaxis.sim.metrics import expected_class

ROOT = paths.ROOT
FMU_DIR = ROOT / "build" / "fmus"
HAVE_PLANT = (FMU_DIR / "HydraulicServoAxis.fmu").exists() and (FMU_DIR / "PositionController.fmu").exists()


# --------------------------------------------------------------------------- fake run functions


def fake_run(scenario, fmu_dir):
    """Deterministic metrics from the scenario alone: offsets >= 0.5 % FS are detected."""
    plant = scenario["plant"]
    exp = expected_class(plant)
    m = {
        "duration": scenario["stop_time"],
        "onset": None,
        "expected": exp,
        "fault_free_time": scenario["stop_time"],
        "false_alarms": 0,
        "false_alarm_time": 0.0,
        "noise_seed_seen": plant["noise_seed"],
    }
    if exp != "fault_free":
        t0 = plant.get("fault_time", plant.get("process_fault_time"))
        m.update(onset=t0, fault_free_time=t0)
        span = c.full_scale(c.SENSOR_NAMES.get(plant.get("fault_sensor", 0), "p_A"), plant)
        big = abs(plant.get("fault_magnitude", 1.0)) >= 0.005 * span or plant.get("fault_kind", 1) != 1
        m.update(
            detected=big,
            detection_delay=0.01 * plant["noise_seed"] if big else None,
            diagnosed=exp if big else "fault_free",
        )
    return m


def slow_run(scenario, fmu_dir):
    time.sleep(0.25)
    return fake_run(scenario, fmu_dir)


#: set by a test in the campaign's process: a forked worker inherits it, a spawned one imports
#: this module afresh
PARENT_MARK = None


def where_run(scenario, fmu_dir):
    """fake_run's metrics, and how the worker started (PARENT_MARK) and whether it holds the
    campaign's files open."""
    m = fake_run(scenario, fmu_dir)
    held = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            held.append(os.readlink(f"/proc/self/fd/{fd}"))
        except OSError:
            pass
    m["spawned"] = PARENT_MARK is None
    m["holds_results"] = any(h.endswith((".csv", ".csv.lock")) for h in held)
    return m


def crash_once_run(scenario, fmu_dir):
    """Dies (os._exit, as a segfaulting FMU would) on the first attempt of every run with seed 2;
    seed 3 always dies; seed 4 raises. ``fmu_dir`` is the marker folder."""
    seed = scenario["plant"]["noise_seed"]
    marker = Path(fmu_dir) / f"{scenario['name']}.started"
    if seed == 2 and not marker.exists():
        marker.write_text("x")
        os._exit(7)
    if seed == 3:
        os.kill(os.getpid(), signal.SIGKILL)
    if seed == 4:
        raise ValueError("bad parameter")
    return fake_run(scenario, fmu_dir)


def shipped_run(scenario, fmu_dir):
    """Reports where the FMU files arrived and what they hold."""
    m = fake_run(scenario, fmu_dir)
    m["fmu_dir_seen"] = str(fmu_dir)
    m["fmu_bytes"] = (Path(fmu_dir) / "Fake.fmu").read_bytes().decode()
    return m


def hang_run(scenario, fmu_dir):
    if scenario["plant"]["noise_seed"] == 2:
        time.sleep(60)
    return fake_run(scenario, fmu_dir)


SPEC = {
    "name": "t",
    "stop_time": 12.0,
    "group": [
        {"name": "ff", "fault_free": True, "noise_seeds": [1, 2], "temperatures_C": [20.0, 60.0]},
        {
            "name": "off",
            "sensors": ["p_A", "y"],
            "magnitudes_fs": [0.0025, 0.01],
            "signs": [1, -1],
            "fault_times": [5.0],
        },
        {"name": "proc", "process_faults": "all", "process_magnitudes": [0.2]},
    ],
}
N_SPEC = 4 + 2 * 2 * 2 + 3

COMPARE = [
    "run_id",
    "status",
    "expected",
    "detected",
    "detection_delay",
    "diagnosed",
    "noise_seed_seen",
    "fault_magnitude",
    "T_P_start",
]


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# --------------------------------------------------------------------------- expansion


def test_expand_is_deterministic_complete_and_converts_units():
    spec = {
        "name": "x",
        "seed": 3,
        "group": [
            {
                "name": "all",
                "fault_free": True,
                "sensors": "all",
                "kinds": "all",
                "process_faults": "all",
                "magnitudes_fs": [0.01, 0.05],
                "signs": [1, -1],
                "temperatures_C": [20.0, 60.0],
            },
            {
                "name": "rnd",
                "sample": 40,
                "sensors": "all",
                "kinds": "all",
                "magnitudes_fs": {"min": 0.0025, "max": 0.05, "log": True},
                "fault_times": {"min": 5, "max": 15},
                "temperatures_C": {"min": 20, "max": 60},
                "noise_seeds": {"min": 1, "max": 1000},
            },
        ],
    }
    runs = c.expand(spec)
    assert [r.run_id for r in runs] == [r.run_id for r in c.expand(spec)]
    assert len({r.run_id for r in runs}) == len(runs)
    grid = [r for r in runs if r.params["group"] == "all"]
    # per temperature: fault-free 1; 7 sensors x (offset, gain, drift, noise: 2 magnitudes x signs
    # (noise has no sign) + stuck, loss: one run); 3 process faults
    per_temp = 1 + 7 * (3 * 2 * 2 + 2 + 2) + 3
    assert len(grid) == 2 * per_temp
    combos = {(r.params["fault_sensor"], r.params["fault_kind"]) for r in grid if r.params["fault_sensor"]}
    assert combos == {(s, k) for s in range(1, 8) for k in range(1, 7)}
    assert {r.params["process_fault"] for r in grid} == {0, 1, 2, 3}

    def one(sensor, kind, fs, sign=1):
        (r,) = [
            r
            for r in grid
            if r.params["fault_sensor_name"] == sensor
            and r.params["fault_kind"] == kind
            and r.params["fault_fs"] == fs
            and r.params["fault_sign"] in (sign, None)
            and r.params["temperature_C"] == 20.0
        ]
        return r

    assert one("p_A", 1, 0.01).scenario["plant"]["fault_magnitude"] == pytest.approx(1.6e5)
    assert one("p_S", 1, 0.05, -1).scenario["plant"]["fault_magnitude"] == pytest.approx(-8e5)
    assert one("y", 1, 0.01).scenario["plant"]["fault_magnitude"] == pytest.approx(3e-3)
    assert one("T_P", 1, 0.01).scenario["plant"]["fault_magnitude"] == pytest.approx(1.0)
    assert one("y_V", 1, 0.01, -1).scenario["plant"]["fault_magnitude"] == pytest.approx(-1e-5)
    assert one("p_B", 2, 0.05, -1).scenario["plant"]["fault_magnitude"] == pytest.approx(0.95)
    assert one("y", 3, 0.01).scenario["plant"]["fault_magnitude"] == pytest.approx(3e-3 / 10.0)
    assert one("p_P", 6, 0.01).scenario["plant"]["fault_magnitude"] == pytest.approx(1.6e5)
    r = one("y", 1, 0.01)
    assert r.scenario["plant"]["T_P_start"] == pytest.approx(293.15)
    assert r.scenario["plant"]["fault_time"] == 10.0 and r.scenario["use_fault_manager"] == "fmu"
    assert r.run_id == c.run_id_of(r.scenario) == r.scenario["name"]
    assert json.loads(r.params["scenario"]) == r.scenario

    rnd = [r for r in runs if r.params["group"] == "rnd"]
    assert len(rnd) == 40
    for r in rnd:
        assert 5 <= r.params["fault_time"] <= 15 and 20 <= r.params["temperature_C"] <= 60
        assert r.params["fault_fs"] is None or 0.0025 <= r.params["fault_fs"] <= 0.05
        assert 1 <= r.params["noise_seed"] <= 1000


def test_run_ids_do_not_depend_on_the_process():
    """Same ids in a fresh interpreter with another hash seed (no use of hash())."""
    code = (
        "import json,sys; from servoaxis import campaigns as c; "
        "print(json.dumps([r.run_id for r in c.expand(json.loads(sys.argv[1]))]))"
    )
    env = dict(os.environ, PYTHONHASHSEED="12345", PYTHONPATH=os.pathsep.join(sys.path))
    out = subprocess.run(
        [sys.executable, "-c", code, json.dumps(SPEC)], env=env, capture_output=True, text=True, check=True
    ).stdout
    assert json.loads(out) == [r.run_id for r in c.expand(SPEC)]


def test_shipped_campaign_specs():
    smoke = c.expand(ROOT / "campaigns" / "smoke.toml")
    assert 20 <= len(smoke) <= 60
    assert sum(r.params["fault_sensor"] == 0 and r.params["process_fault"] == 0 for r in smoke) >= 2
    offsets = {
        (r.params["fault_sensor_name"], r.params["fault_sign"])
        for r in smoke
        if r.params["fault_kind"] == 1 and r.params["fault_fs"] == 0.01
    }
    assert offsets == {(s, sign) for s in (*c.TABLE1_SENSORS, "y_V") for sign in (1, -1)}

    full = c.expand(ROOT / "campaigns" / "full.toml")
    assert len(full) >= 500
    p = [r.params for r in full]
    assert {(x["fault_sensor"], x["fault_kind"]) for x in p if x["fault_sensor"]} == {
        (s, k) for s in range(1, 8) for k in range(1, 7)
    }
    assert {x["process_fault"] for x in p} == {0, 1, 2, 3}
    fs = {x["fault_fs"] for x in p if x["fault_kind"] == 1}
    assert min(fs) == 0.0025 and max(fs) >= 0.05
    assert min(x["temperature_C"] for x in p) == 20.0 and max(x["temperature_C"] for x in p) == 60.0
    assert {json.loads(x["trajectory"])["kind"] for x in p} == {"multisine", "sine", "triangle", "steps"}
    assert {x["fault_sign"] for x in p if x["fault_kind"] == 1} == {1, -1}
    assert max(x["stop_time"] - (x["fault_time"] or 0) for x in p if x["fault_sensor_name"] == "y") >= 61


def test_bad_specs_are_refused():
    with pytest.raises(ValueError, match="unknown sensor"):
        c.expand({"group": [{"name": "a", "sensors": ["p_X"]}]})
    with pytest.raises(ValueError, match="range"):
        c.expand({"group": [{"name": "a", "fault_free": True, "temperatures_C": {"min": 20, "max": 60}}]})
    with pytest.raises(ValueError, match="unique name"):
        c.expand({"group": [{"name": "a", "fault_free": True}, {"name": "a", "fault_free": True}]})


# --------------------------------------------------------------------------- execution, resume, retry


def test_local_run_resume_loses_nothing(tmp_path):
    out = tmp_path / "r.csv"
    c.run_campaign(SPEC, out=out, run_function=fake_run, workers=2, limit=5, progress=False, summary=False)
    first = rows(out)
    assert len(first) == 5
    # a kill while writing leaves a partial line: it is cut off on restart
    with open(out, "a") as f:
        f.write("deadbeef,ff,fault fr")
    c.run_campaign(SPEC, out=out, run_function=fake_run, workers=2, progress=False)
    final = rows(out)
    assert len(final) == N_SPEC
    assert final[:5] == first  # nothing finished is lost or rewritten
    assert sorted(r["run_id"] for r in final) == sorted(r.run_id for r in c.expand(SPEC))
    assert all(r["status"] == "ok" and r["attempts"] == "1" for r in final)
    # the extra metric the fake returns widened the header
    assert "noise_seed_seen" in final[0]
    # a third start has nothing to do
    mtime = out.stat().st_mtime_ns
    c.run_campaign(SPEC, out=out, run_function=fake_run, workers=2, progress=False, summary=False)
    assert rows(out) == final and out.stat().st_mtime_ns == mtime
    assert (tmp_path / "r.summary.json").exists() and (tmp_path / "r.summary.md").exists()


def _start_campaign(out):
    """The slow test campaign in a process group of its own, writing to ``out``."""
    code = (
        "import sys, test_campaign as t; from servoaxis.campaigns import run_campaign; "
        "run_campaign(t.SPEC, out=sys.argv[1], run_function=t.slow_run, workers=2, progress=False)"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.Popen([sys.executable, "-c", code, str(out)], env=env, start_new_session=True)


def test_killed_campaign_resumes(tmp_path):
    """SIGKILL the whole campaign (parent and workers) mid-way; the restart completes it."""
    out = tmp_path / "r.csv"
    proc = _start_campaign(out)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if out.exists() and len(out.read_text().splitlines()) >= 4:
                break
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    done = rows(out)
    assert 3 <= len(done) < N_SPEC
    c.run_campaign(SPEC, out=out, run_function=fake_run, workers=2, progress=False, summary=False)
    final = rows(out)
    assert final[: len(done)] == done
    assert sorted(r["run_id"] for r in final) == sorted(r.run_id for r in c.expand(SPEC))


def test_worker_death_costs_only_its_run(tmp_path):
    spec = {
        "name": "crash",
        "group": [{"name": "g", "sensors": ["p_A"], "magnitudes_fs": [0.01], "noise_seeds": [1, 2, 3, 4]}],
    }
    out = tmp_path / "r.csv"
    t0 = time.monotonic()
    c.run_campaign(
        spec,
        out=out,
        run_function=crash_once_run,
        fmu_dir=tmp_path,
        workers=2,
        retries=2,
        progress=False,
        summary=False,
    )
    assert time.monotonic() - t0 < 30
    by_seed = {}
    for r in rows(out):
        by_seed.setdefault(int(r["noise_seed"]), []).append(r)
    assert len(rows(out)) == 4
    for r in by_seed[1]:
        assert (r["status"], r["attempts"]) == ("ok", "1")
    for r in by_seed[2]:  # died once, retried, fine
        assert (r["status"], r["attempts"], r["detected"]) == ("ok", "2", "1")
    for r in by_seed[3]:  # dies every time: bounded
        assert (r["status"], r["attempts"]) == ("failed", "3")
        assert "SIGKILL" in r["error"]
    for r in by_seed[4]:  # a Python error is not retried
        assert (r["status"], r["attempts"]) == ("failed", "1")
        assert r["error"].startswith("ValueError: bad parameter")
    # failed runs are not re-run on restart unless asked
    c.run_campaign(spec, out=out, run_function=fake_run, workers=2, progress=False, summary=False)
    assert len(rows(out)) == 4
    c.run_campaign(spec, out=out, run_function=fake_run, workers=2, progress=False, summary=False, retry_failed=True)
    df = c.read_results(out)
    assert len(df) == 4 and (df["status"] == "ok").all()


def test_timeout_kills_a_hung_run(tmp_path):
    spec = {"name": "hang", "group": [{"name": "g", "fault_free": True, "noise_seeds": [1, 2]}]}
    out = tmp_path / "r.csv"
    t0 = time.monotonic()
    c.run_campaign(
        spec, out=out, run_function=hang_run, workers=2, retries=0, timeout=1.5, progress=False, summary=False
    )
    assert time.monotonic() - t0 < 20
    status = {r["noise_seed"]: (r["status"], r["error"]) for r in rows(out)}
    assert status["1"] == ("ok", "")
    assert status["2"][0] == "failed" and "timeout" in status["2"][1]


class SlowToStart:
    """A run function whose unpickling in the worker takes longer than the runs' timeout, as a
    spawned worker's imports do on a loaded machine; the run itself is quick."""

    def __init__(self, seconds):
        self.seconds = seconds

    def __setstate__(self, state):
        time.sleep(state["seconds"])
        self.__dict__.update(state)

    def __call__(self, scenario, fmu_dir):
        return fake_run(scenario, fmu_dir)


def test_timeout_counts_from_the_workers_start_not_from_the_send(tmp_path):
    spec = {"name": "slow", "group": [{"name": "g", "fault_free": True, "noise_seeds": [1, 2]}]}
    out = tmp_path / "r.csv"
    c.run_campaign(
        spec, out=out, run_function=SlowToStart(2.5), workers=2, retries=0, timeout=1.5, progress=False, summary=False
    )
    assert [(r["status"], r["error"]) for r in rows(out)] == [("ok", "")] * 2


def test_workers_fork_only_from_a_process_of_one_thread(monkeypatch):
    import threading

    from servoaxis.campaigns import pools

    stop = threading.Event()
    t = threading.Thread(target=stop.wait)
    t.start()
    try:
        assert pools.start_method() == "spawn"  # another thread: fork could copy a held lock
    finally:
        stop.set()
        t.join()
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    assert pools.start_method() == "fork"


def _parent_end_closed_everywhere(pool, i):
    """Close worker ``i``'s pipe in the parent without telling it to stop: it must read EOF."""
    w = pool.workers[i]
    w["conn"].close()
    w["proc"].join(10.0)
    return not w["proc"].is_alive()


def test_a_forked_worker_sees_its_campaign_go():
    """A forked worker holds no copy of the parent's pipe ends (its own, the workers' before it):
    once the parent's end is closed (the campaign killed), it reads EOF and exits, instead of
    waiting forever on a pipe whose other end it or a sibling keeps open."""
    from servoaxis.campaigns import pools

    pool = pools.LocalPool(2, context="fork")
    try:
        assert _parent_end_closed_everywhere(pool, 0)
        assert _parent_end_closed_everywhere(pool, 1)
    finally:
        pool.close(kill=True)


def test_forked_workers_do_not_keep_the_results_lock(tmp_path):
    """The results file's lock is the campaign's: a forked worker closes its copy, so the lock
    goes with the campaign even while a worker lives on."""
    import fcntl

    from servoaxis.campaigns import pools
    from servoaxis.campaigns.results import ResultsFile

    results = ResultsFile(tmp_path / "r.csv")
    pool = pools.LocalPool(1, context="fork", close_in_workers=results.descriptors)
    try:
        results.close()
        deadline = time.monotonic() + 10.0  # the worker closes its copies as it starts
        with open(tmp_path / "r.csv.lock", "w") as f:
            while True:
                try:
                    fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except BlockingIOError:  # held by the worker's copy
                    assert time.monotonic() < deadline, "a forked worker keeps the results lock"
                    time.sleep(0.05)
        assert pool.workers[0]["proc"].is_alive()
    finally:
        pool.close(kill=True)


def test_a_campaign_forks_its_workers_and_they_hold_none_of_its_files(tmp_path, monkeypatch):
    """run_campaign as the CLI calls it (with its progress bar): the workers are forked (where the
    process has one thread) and hold neither the results file nor its lock."""
    import threading

    monkeypatch.setattr(threading, "active_count", lambda: 1)  # (a dask fixture may have left threads)
    monkeypatch.setattr(sys.modules[__name__], "PARENT_MARK", "the campaign's")
    spec = {"name": "where", "group": [{"name": "g", "fault_free": True, "noise_seeds": [1, 2, 3]}]}
    out = tmp_path / "r.csv"
    c.run_campaign(spec, out=out, run_function=where_run, workers=2, progress=True, summary=False)
    done = rows(out)
    assert len(done) == 3 and all(r["status"] == "ok" for r in done)
    assert [r["spawned"] for r in done] == ["0"] * 3
    assert [r["holds_results"] for r in done] == ["0"] * 3


def _idle_instances_in_child(conn):
    from servoaxis.sim import master

    conn.send(len(master.INSTANCES._idle))


def test_a_forked_child_does_not_reuse_the_parents_instances():
    import multiprocessing

    from servoaxis.sim import master

    ctx = multiprocessing.get_context("fork")
    master.INSTANCES._idle[("parent's", 0, "x")] = [object()]
    try:
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_idle_instances_in_child, args=(child,))
        proc.start()
        child.close()  # a child that dies makes recv raise EOFError instead of waiting
        assert parent.poll(30.0) and parent.recv() == 0
        proc.join(10.0)
    finally:
        master.INSTANCES._idle.pop(("parent's", 0, "x"))


def test_a_worker_that_never_starts_is_overdue_after_the_allowance():
    from servoaxis.campaigns import pools

    w = {"sent": 0.0, "started": None}
    assert not pools._overdue(w, 1.5, pools.START_ALLOWANCE_S - 1)
    assert pools._overdue(w, 1.5, pools.START_ALLOWANCE_S + 1)
    assert pools._overdue(w, 1e4, 2e4)
    w["started"] = 100.0
    assert not pools._overdue(w, 1.5, 101.0) and pools._overdue(w, 1.5, 101.6)


@pytest.fixture(scope="module")
def dask_cluster():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None, silence_logs=40
    )
    try:
        yield cluster
    finally:
        cluster.close()


def test_dask_cluster_gives_the_local_results(tmp_path, dask_cluster):
    address = dask_cluster.scheduler_address
    assert address.startswith("tcp://127.0.0.1:")
    c.run_campaign(SPEC, out=tmp_path / "local.csv", run_function=fake_run, workers=2, progress=False, summary=False)
    c.run_campaign(
        SPEC, out=tmp_path / "dask.csv", run_function=fake_run, scheduler=address, progress=False, summary=False
    )
    local = c.read_results(tmp_path / "local.csv").sort_values("run_id")[COMPARE].reset_index(drop=True)
    remote = c.read_results(tmp_path / "dask.csv").sort_values("run_id")[COMPARE].reset_index(drop=True)
    pd.testing.assert_frame_equal(local, remote)
    hosts = {h.split(":")[-1] for h in c.read_results(tmp_path / "dask.csv")["host"]}
    assert os.getpid() not in {int(h) for h in hosts}  # ran in the cluster's worker processes


def test_dask_worker_death_is_retried(tmp_path, dask_cluster):
    spec = {"name": "crash", "group": [{"name": "g", "sensors": ["p_A"], "noise_seeds": [1, 2]}]}
    out = tmp_path / "r.csv"
    c.run_campaign(
        spec,
        out=out,
        run_function=crash_once_run,
        fmu_dir=tmp_path,
        scheduler=dask_cluster.scheduler_address,
        progress=False,
        summary=False,
    )
    df = c.read_results(out)
    assert len(df) == 2 and (df["status"] == "ok").all()


def test_dask_workers_get_the_fmus_shipped(tmp_path, dask_cluster):
    (tmp_path / "fmus").mkdir()
    (tmp_path / "fmus" / "Fake.fmu").write_bytes(b"fmu-content-%d" % os.getpid())
    spec = {"name": "ship", "group": [{"name": "g", "fault_free": True, "noise_seeds": [1, 2, 3]}]}
    c.run_campaign(
        spec,
        out=tmp_path / "r.csv",
        run_function=shipped_run,
        fmu_dir=tmp_path / "fmus",
        scheduler=dask_cluster.scheduler_address,
        progress=False,
        summary=False,
    )
    df = c.read_results(tmp_path / "r.csv")
    assert (df["status"] == "ok").all(), df["error"].tolist()
    assert set(df["fmu_bytes"]) == {f"fmu-content-{os.getpid()}"}
    assert str(tmp_path) not in " ".join(df["fmu_dir_seen"])  # a copy in the worker's temp folder


@pytest.mark.skipif(not HAVE_PLANT, reason="build/fmus not built yet (make test builds them)")
def test_real_fmus_local_and_dask_agree(tmp_path, dask_cluster):
    """Plant + controller FMUs in closed loop; the dask workers get the FMU files shipped."""
    spec = {
        "name": "real",
        "use_fault_manager": "none",
        "stop_time": 1.5,
        "group": [
            {"name": "ff", "fault_free": True, "noise_seeds": [1, 2]},
            {"name": "y", "sensors": ["y"], "magnitudes_fs": [0.01], "signs": [1, -1], "fault_times": [1.2]},
        ],
    }
    c.run_campaign(spec, out=tmp_path / "local.csv", workers=2, fmu_dir=FMU_DIR, progress=False, summary=False)
    c.run_campaign(
        spec,
        out=tmp_path / "dask.csv",
        fmu_dir=FMU_DIR,
        scheduler=dask_cluster.scheduler_address,
        progress=False,
        summary=False,
    )
    local = c.read_results(tmp_path / "local.csv").sort_values("run_id").reset_index(drop=True)
    remote = c.read_results(tmp_path / "dask.csv").sort_values("run_id").reset_index(drop=True)
    assert (local["status"] == "ok").all(), local["error"].tolist()
    cols = ["run_id", "duration", "onset", "expected", "tracking_rms"]
    pd.testing.assert_frame_equal(local[cols], remote[cols])
    assert local["tracking_rms"].notna().all()


# --------------------------------------------------------------------------- summary


def _row(**kw):
    HAND.append(result_row(f"r{len(HAND)}", **kw))


HAND = []


def _offset(sensor, fs, sign, detected, diagnosed=None, delay=0.02):
    fault = offset_fault(sensor, c.SENSOR_CODES[sensor], fs, sign)
    _row(
        **fault,
        detected=int(detected),
        detection_delay=delay if detected else None,
        diagnosed=(diagnosed or fault["expected"]) if detected else "fault_free",
    )


def _hand_table():
    HAND.clear()
    # 10 fault-free runs of 360 s = 1 h; one has 2 alarms lasting 3.6 s in total
    for i in range(10):
        _row(
            duration=360.0,
            fault_free_time=360.0,
            false_alarms=2 if i == 0 else 0,
            false_alarm_time=3.6 if i == 0 else 0.0,
        )
    # p_A: 0.25 %: 1/4, 0.5 %: 4/4, 1 %: 4/4 -> smallest 0.5 %
    for fs, hits in ((0.0025, 1), (0.005, 4), (0.01, 4)):
        for i in range(4):
            _offset("p_A", fs, 1 if i % 2 else -1, i < hits)
    # p_B: 0.5 %: 4/4 but 1 %: 3/4 -> no magnitude passes at every larger one except 2 %
    for fs, hits in ((0.005, 4), (0.01, 3), (0.02, 4)):
        for i in range(4):
            _offset("p_B", fs, 1 if i % 2 else -1, i < hits)
    # y: 1 %, all detected, one isolated wrongly; with soft sensor switches
    for i in range(4):
        _offset("y", 0.01, 1, True, diagnosed="p_A_offset_pos" if i == 0 else None)
    for i, rms in enumerate((2e-4, 5e-4, 8e-4)):
        HAND[-1 - i]["switch_time"] = 10.05
        HAND[-1 - i]["y_C_rms_10s"] = rms
        HAND[-1 - i]["y_C_error_1s"] = rms / 2
    # process faults: supply congestion diagnosed as internal leakage (ambiguity pair)
    for diag in ("supply_line_congestion", "internal_leakage"):
        _row(
            process_fault=1,
            expected="supply_line_congestion",
            fault_free_time=10.0,
            detected=1,
            detection_delay=0.1,
            diagnosed=diag,
        )
    # a failed run, and a spurious switch in a p_A run
    _row(status="failed", error="worker died from signal SIGSEGV (attempt 3)", duration=None, fault_free_time=None)
    HAND[12]["switch_time"] = 11.0
    return pd.DataFrame(HAND)


def test_summary_figures_on_a_hand_made_table(tmp_path):
    df = _hand_table()
    s = c.summarize(df)
    assert (s["runs"], s["ok"], s["failed"]) == (len(df), len(df) - 1, 1)
    ff = s["false_alarms"]["fault_free_runs"]
    assert (ff["runs"], ff["count"], ff["runs_with_alarm"]) == (10, 2, 1)
    assert ff["fault_free_hours"] == pytest.approx(1.0)
    assert ff["alarms_per_hour"] == pytest.approx(2.0) and ff["alarm_time_per_hour_s"] == pytest.approx(3.6)
    assert s["false_alarms"]["all_runs_before_onset"]["fault_free_hours"] == pytest.approx(1.0 + 30 * 10 / 3600)

    pa = {p["fs"]: p for p in s["detection_vs_magnitude"]["p_A"]}
    assert pa[0.0025]["rate"] == 0.25 and pa[0.005]["rate"] == 1.0
    assert pa[0.0025]["rate_pos"] == 0.0 and pa[0.0025]["rate_neg"] == 0.5  # hits at i = 0 (sign -)
    assert s["smallest_detectable_fs"]["p_A"]["both_signs"] == 0.005
    assert s["smallest_detectable_fs"]["p_B"]["both_signs"] == 0.02
    assert s["smallest_detectable_fs"]["y"]["both_signs"] == 0.01
    assert s["detection_per_class"]["p_A_offset_pos"]["detection_delay_s"]["median"] == pytest.approx(0.02)

    iso = s["isolation"]
    assert iso["confusion"]["y_offset_pos"] == {"p_A_offset_pos": 1, "y_offset_pos": 3}
    assert iso["confusion"]["supply_line_congestion"] == {"internal_leakage": 1, "supply_line_congestion": 1}
    assert iso["confusion"]["p_A_offset_neg"]["fault_free"] == 1  # the missed 0.25 % ones
    detected = 1 + 4 + 4 + 4 + 3 + 4 + 4 + 2
    assert iso["detected_runs"] == detected
    assert iso["correct_rate_table1"] == pytest.approx((detected - 1) / detected)
    assert iso["correct_rate_table1_strict"] == pytest.approx((detected - 2) / detected)

    ss = s["soft_sensor"]
    assert (ss["switched"], ss["spurious_switches"], ss["y_fault_runs"]) == (3, 1, 4)
    assert ss["y_C_rms_10s_m"]["max"] == pytest.approx(8e-4)
    assert ss["y_C_rms_10s_m"]["median"] == pytest.approx(5e-4)
    assert ss["rms_10s_under_1mm"] == 3

    crit = {x["criterion"].split()[0]: x for x in s["criteria"]}
    assert crit["zero"]["pass"] is False and crit["zero"]["value"] == 2
    assert crit["1"]["pass"] is None  # p_S, p_P not tested
    assert "p_S" in crit["1"]["note"] and crit["1"]["value"] == 0.75
    assert crit["correct"]["pass"] is True
    assert crit["soft-sensor"]["pass"] is True

    # through a CSV file and the JSON/markdown writer
    df.to_csv(tmp_path / "hand.csv", index=False)
    j, m = c.write_summary(tmp_path / "hand.csv")
    again = json.loads(j.read_text())
    assert again["smallest_detectable_fs"] == json.loads(json.dumps(s["smallest_detectable_fs"]))
    text = m.read_text()
    assert "**FAIL**" in text and "| p_A | 0.5 % |" in text and "SIGSEGV" in text


def test_isolation_rule():
    assert c.isolation_correct("supply_line_congestion", "internal_leakage")
    assert c.isolation_correct("internal_leakage", "supply_line_congestion")
    assert not c.isolation_correct("internal_leakage", "supply_line_congestion", strict=True)
    assert not c.isolation_correct("return_line_congestion", "internal_leakage")
    assert c.isolation_correct("y_fault", "y_offset_neg") and not c.isolation_correct("y_fault", "p_A_offset_pos")
    assert c.isolation_correct("p_B_fault", "p_B_invalid") and not c.isolation_correct("p_B_fault", "p_A_invalid")
    assert not c.isolation_correct("p_A_offset_pos", float("nan"))
    assert math.isclose(c.fault_magnitude(1, 0.01, -1, 160e5), -1.6e5)


# --------------------------------------------------------------------------- the CI guard


SMOKE_FM = os.environ.get("SERVOAXIS_SMOKE_FM", "core")
HAVE_SMOKE = HAVE_PLANT and (SMOKE_FM != "fmu" or (FMU_DIR / "FaultManager.fmu").exists())


@pytest.mark.skipif(not HAVE_SMOKE, reason="build/fmus not built yet (make test builds them)")
def test_smoke_campaign_guards_the_headline_figures(tmp_path):
    """campaigns/smoke.toml (26 runs): no false alarm; every 1 %-of-FS offset on p_A, p_B, p_P,
    p_S, y and y_V, both signs, detected and isolated as its class; no switch to the soft sensor
    but for the y offsets.

    Runs the fault-management core in the master (the FMU computes the same, see its own
    tests) to stay fast; SERVOAXIS_SMOKE_FM=fmu runs it through FaultManager.fmu."""
    spec = c.load_spec(ROOT / "campaigns" / "smoke.toml")
    spec["use_fault_manager"] = SMOKE_FM
    out = tmp_path / "smoke.csv"
    c.run_campaign(spec, out=out, fmu_dir=FMU_DIR, progress=False)
    df = c.read_results(out)
    assert (df["status"] == "ok").all(), df.loc[df["status"] != "ok", ["label", "error"]].to_string()
    s = c.summarize(df)
    report = (tmp_path / "smoke.summary.md").read_text()
    assert s["false_alarms"]["fault_free_runs"]["runs"] >= 4
    assert s["false_alarms"]["all_runs_before_onset"]["count"] == 0, report
    faulty = df[df["expected"] != "fault_free"]
    assert len(faulty) == 22
    missed = faulty[faulty["detected"] != 1]
    assert missed.empty, missed[["label", "noise_seed"]].to_string()
    wrong = faulty[faulty["diagnosed"] != faulty["expected"]]
    assert wrong.empty, wrong[["label", "noise_seed", "diagnosed"]].to_string()
    switched = df[df["switch_time"].notna()]
    assert set(switched["expected"]) == {"y_offset_pos", "y_offset_neg"}, switched[["label", "diagnosed"]]


def test_one_writer_per_results_file(tmp_path):
    first = c.ResultsFile(tmp_path / "r.csv")
    try:
        with pytest.raises(RuntimeError, match="another campaign"):
            c.ResultsFile(tmp_path / "r.csv")
    finally:
        first.close()
    c.ResultsFile(tmp_path / "r.csv").close()


def test_cli_campaign_and_report(tmp_path, capsys):
    from servoaxis.cli import main

    spec = tmp_path / "cli.toml"
    spec.write_text(
        'run_function = "test_campaign:fake_run"\n[[group]]\nname = "g"\nsensors = ["p_A", "y"]\n'
        'magnitudes_fs = [0.0025, 0.01]\nsigns = [1, -1]\n[[group]]\nname = "ff"\nfault_free = true\n'
    )
    main(["campaign", str(spec), "--out", str(tmp_path / "cli.csv"), "--workers", "2"])
    assert len(rows(tmp_path / "cli.csv")) == 9
    summary = json.loads((tmp_path / "cli.summary.json").read_text())
    assert summary["smallest_detectable_fs"]["p_A"]["both_signs"] == 0.01
    main(["report", str(tmp_path / "cli.csv")])
    assert (tmp_path / "cli.html").exists()
    assert "cli.html" in capsys.readouterr().out
    assert not any("compare_without" in r["scenario"] for r in rows(tmp_path / "cli.csv"))
    main(["campaign", str(spec), "--out", str(tmp_path / "cmp.csv"), "--workers", "1", "--compare-without"])
    assert all(json.loads(r["scenario"]).get("compare_without") is True for r in rows(tmp_path / "cmp.csv"))


def test_sigterm_stops_the_workers(tmp_path):
    """SIGTERM to the campaign: workers are killed at once, finished rows stay, a restart completes."""
    out = tmp_path / "r.csv"
    proc = _start_campaign(out)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not (out.exists() and len(out.read_text().splitlines()) >= 3):
            time.sleep(0.05)
        proc.terminate()
        assert proc.wait(timeout=10) != 0
        for _ in range(40):  # no orphaned worker
            left = subprocess.run(
                ["pgrep", "-s", str(proc.pid)],
                capture_output=True,
                text=True,  # the campaign has exited
            ).stdout.split()
            if not left:
                break
            time.sleep(0.05)
        assert left == []
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    done = len(rows(out))
    assert 2 <= done < N_SPEC
    c.run_campaign(SPEC, out=out, run_function=fake_run, workers=2, progress=False, summary=False)
    assert len(rows(out)) == N_SPEC
