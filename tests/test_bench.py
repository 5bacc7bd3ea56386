"""Smoke test of the benchmark functions with tiny sizes (not a timed test)."""

import math
import shutil
from pathlib import Path

import pytest
from fmpy.fmi1 import FMICallException

from servoaxis.bench import fmu as bench_fmu
from servoaxis.bench import run as bench
from servoaxis.paths import FMU_DIR

FM = FMU_DIR / "FaultManager.fmu"
pytestmark = pytest.mark.skipif(not FM.exists(), reason="FMUs not built")


@pytest.fixture(scope="module")
def rows():
    sensors = bench.recorded_sensors(stop_time=0.3)
    return [tuple(float(x) for x in r) for r in sensors]


@pytest.fixture(scope="module")
def floor(tmp_path_factory):
    return bench_fmu.build_floor(tmp_path_factory.mktemp("floor"))


def test_round_trips_and_floor(rows, floor):
    for api in ("raw", "fmpy"):
        assert bench_fmu.round_trip(FM, bench_fmu.INPUTS, rows, api, warmup=10) > 0
        assert bench_fmu.round_trip(floor, ("x",), [(r[-1],) for r in rows], api, warmup=10) > 0


def test_floor_copies_its_input(floor):
    inst = bench_fmu.Instance(floor, ("x",))
    try:
        set_inputs, do_step, get_outputs = inst.raw()
        for k in range(3):
            inst.f.setReal(inst.ins, [float(k)])
            do_step(k * 1e-3, 1e-3)
        assert inst.f.getReal(inst.outs["Real"]) == [2.0]
    finally:
        inst.free()


@pytest.fixture(scope="module")
def interface_floor(tmp_path_factory):
    return bench_fmu.build_interface_floor(tmp_path_factory.mktemp("floor_fm"))


def test_interface_floor_has_the_faultmanagers_variables_and_copies_its_inputs(interface_floor, rows):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(interface_floor)) == []
    key = lambda v: (v.name, v.valueReference, v.type, v.causality)  # noqa: E731
    assert [key(v) for v in read_model_description(str(interface_floor)).modelVariables] == [
        key(v) for v in read_model_description(str(FM)).modelVariables
    ]
    inst = bench_fmu.Instance(interface_floor, bench_fmu.INPUTS)
    try:
        set_inputs, do_step, get_outputs = inst.raw()
        set_inputs(rows[5])
        do_step(0.0, 1e-3)
        assert inst.f.getReal(inst.outs["Real"])[:7] == list(rows[5])
        assert bench_fmu.round_trip(interface_floor, bench_fmu.INPUTS, rows, "fmpy", warmup=10) > 0
    finally:
        inst.free()


def test_fast_path_still_reports_errors(rows):
    inst = bench_fmu.Instance(FM, bench_fmu.INPUTS)
    try:
        inst.f.setReal(inst.ins, list(rows[0]))
        with pytest.raises(FMICallException):
            inst.f.doStep(0.0, 2e-3)  # step size != T_0: refused with fmi2Error
    finally:
        inst.f.freeInstance()


def test_step_times_percentiles_instances(rows):
    times = bench_fmu.step_times(FM, bench_fmu.INPUTS, rows, 200)
    assert len(times) == 200 and all(t > 0 for t in times)
    pc = bench_fmu.percentiles(times)
    assert pc["median"] <= pc["p99"] <= pc["p999"] <= pc["max"]
    assert bench_fmu.instances_step_us(FM, bench_fmu.INPUTS, rows, 2, 20) > 0
    paused = bench_fmu.step_times(FM, bench_fmu.INPUTS, rows, 200, pause_every_s=0.001, pause_s=0.001)
    assert len(paused) == 200
    longest, over = bench_fmu.machine_gaps(0.05, pause_every_s=0.01, pause_s=0.001)
    assert 0 < longest and over >= 0
    work = bench_fmu.machine_work_times(200, 30.0)
    assert len(work) == 200 and 10.0 < sorted(work)[100] < 300.0


def test_realtime_context_restores_the_scheduling_policy():
    import os

    before = os.sched_getscheduler(0)
    with bench_fmu.realtime() as rt:
        if rt.active:
            assert os.sched_getscheduler(0) == os.SCHED_FIFO
    assert os.sched_getscheduler(0) == before


def test_plant_core_closed_loop_campaign(rows, tmp_path):
    assert bench.plant_step_us(FMU_DIR, n=100) > 0
    assert bench.core_step_us(rows[:50]) > 0
    step, rtf = bench.closed_loop(FMU_DIR, "fmu", stop_time=0.2)
    assert step > 0 and rtf > 0
    assert bench.campaign_runs_per_min(FMU_DIR, 1, 1, 0.2) > 0
    assert "plant_step_us" in bench.format_table({"plant_step_us": {"value": 1.0, "unit": "us", "what": "x"}})
    assert math.isfinite(bench_fmu.percentiles([1.0, 2.0])["max"])


def test_a_second_extraction_runs_the_same_after_the_first_was_deleted(rows):
    """Instances of one build share the core's module in a Python host; the first extraction's
    directory is deleted when it is freed (Instance.free). A later instance from a new extraction
    must still read its own packaged data (it fell back to nominal parameters once)."""

    def run():
        inst = bench_fmu.Instance(FM, bench_fmu.INPUTS)
        try:
            set_inputs, do_step, get_outputs = inst.raw()
            out = []
            for k, row in enumerate(rows):
                set_inputs(row)
                do_step(k * 1e-3, 1e-3)
                out.append(tuple(inst.f.getReal(inst.outs["Real"])))
            return out
        finally:
            inst.free()

    first = run()
    assert first == run()


@pytest.mark.parametrize("mode", list(bench.CORE_MODES))
def test_each_core_mode_replay_reaches_its_mode(mode):
    """The replay of each operating mode spends samples in it (core_mode_us refuses fewer than
    1000), and a mode's replay does not count the samples of another."""
    rows = bench.core_mode_replay(mode, 7.5)
    med, first, last = bench.core_mode_us(rows, mode, minute=500)
    assert med > 0 and first > 0 and last > 0
    if mode != "healthy":
        with pytest.raises(RuntimeError, match="only 0 samples"):
            bench.core_mode_us(bench.core_mode_replay("healthy", 1.5), mode)


def test_reused_run_times_runs_on_kept_instances():
    """reused_run_s times runs on the instances a worker keeps (not a timed test: the figure is only
    checked to be a duration, and the instances to be the kept ones)."""
    from servoaxis.sim.master import INSTANCES

    INSTANCES.clear()
    assert 0 < bench.reused_run_s(FMU_DIR, 0.2, repeats=2) < 60
    assert sorted(k[2] for k in INSTANCES._idle) == ["controller", "fault_manager", "plant"]


def test_old_packaging_today_core_swaps_the_core_and_renames_the_module(tmp_path):
    """The same-core comparison's FMU: the old packaging (entry module, facade, pythonfmu) kept, its
    core and interface today's, its private module renamed everywhere it is named."""
    import zipfile

    import faultmanager

    mod = "FaultManager_0123abcd"
    old = tmp_path / "old.fmu"
    with zipfile.ZipFile(old, "w") as z:
        z.writestr("binaries/linux64/FaultManager.so", b"\x7fELF" + mod.encode())
        z.writestr(f"resources/{mod}.py", f"from {mod}_pkg.facade import Slave\n")
        z.writestr(f"resources/{mod}_pkg/facade.py", "from .faultmanager import Manager\n")
        z.writestr(f"resources/{mod}_pkg/faultmanager/manager.py", "OLD CORE\n")
        z.writestr(f"resources/{mod}_pkg/faultmanager/gone.py", "a module today's core no longer has\n")
        z.writestr("resources/slavemodule.txt", mod)
        z.writestr("resources/modelDescription.xml", "<old/>")
        z.writestr("modelDescription.xml", "<old/>")
    sc = tmp_path / "sc.fmu"
    with zipfile.ZipFile(sc, "w") as z:
        z.writestr("modelDescription.xml", "<today/>")
    out = bench_fmu.old_packaging_today_core(old, sc, tmp_path / "x" / "FaultManager.fmu")
    with zipfile.ZipFile(out) as z:
        files = {n: z.read(n) for n in z.namelist()}
    new = mod + "_today"
    core = Path(faultmanager.__file__).parent
    assert files[f"resources/{new}_pkg/faultmanager/manager.py"] == (core / "manager.py").read_bytes()
    assert not any(n.endswith("gone.py") for n in files)
    assert files["resources/slavemodule.txt"] == new.encode()
    assert files[f"resources/{new}.py"] == f"from {new}_pkg.facade import Slave\n".encode()
    assert files["binaries/linux64/FaultManager.so"] == b"\x7fELF" + mod.encode()  # binaries untouched
    assert files["modelDescription.xml"] == files["resources/modelDescription.xml"] == b"<today/>"
    assert not any("__pycache__" in n for n in files)


def test_core_mode_instructions_checks_the_mode_it_counts():
    rows = bench.core_mode_replay("healthy", 1.0)
    with pytest.raises(RuntimeError, match="in mode healthy"):
        bench_fmu.core_mode_instructions(rows, "switched", skip=500)


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind not installed")
def test_core_mode_instructions_counts_the_steps_after_the_pickled_state():
    rows = bench.core_mode_replay("switched", 6.0)
    n = bench_fmu.core_mode_instructions(rows, "switched", skip=5500, steps=200)
    assert 5e4 < n < 5e6  # a Manager.step: tens to hundreds of thousands of instructions
