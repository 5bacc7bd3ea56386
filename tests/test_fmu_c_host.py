"""FaultManager.fmu in a plain C host (fmus/pyruntime/fmu_c_host.c), run under ``env -i``.

No LD_PRELOAD, PYTHONPATH, PYTHONHOME, not even PATH: the FMU starts the
interpreter it carries (resources/python/) by itself.
"""

import shutil
import subprocess
import zipfile

import pytest

from servoaxis.bench.fmu import compile_c_host
from servoaxis.fmubuild import pyfmu

CC = shutil.which("cc") or shutil.which("gcc")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    return compile_c_host(tmp_path_factory.mktemp("c_host") / "fmu_c_host", flags=("-Wall",), cc=CC)


@pytest.fixture(scope="module")
def fmu_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("fm_c")
    fmu = pyfmu.build_faultmanager(d)
    unz = d / "unzipped"
    zipfile.ZipFile(fmu).extractall(unz)
    return unz


def run(host, fmu_dir, *args, env=None, timeout=300):
    r = subprocess.run(
        ["env", "-i", *[f"{k}={v}" for k, v in (env or {}).items()], str(host), str(fmu_dir), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    out = {}
    for line in r.stdout.splitlines():
        key, _, rest = line.partition(" ")
        out.setdefault(key, []).append(rest)
    return r, out


def values(line):
    return [float(x) for x in line.split()]


def test_runs_in_a_plain_c_host_with_an_empty_environment(host, fmu_dir):
    r, out = run(host, fmu_dir, "run", 3000, "log")
    assert r.returncode == 0, r.stdout + r.stderr
    assert out["init"] == ["0"] and out["terminate"] == ["0"]
    y = values(out["out"][0])
    assert all(v == v for v in y)  # finite results
    assert "Traceback" not in r.stderr and "Warning" not in r.stderr  # warnings go to the FMI logger
    logs = "\n".join(out.get("log", []))
    assert "logEvents" in logs  # logging was asked for (loggingOn): the events arrive


def test_quiet_unless_asked(host, fmu_dir):
    r, out = run(host, fmu_dir, "run", 500)
    assert r.returncode == 0
    assert "log" not in out and r.stderr == ""


def test_state_roll_back_and_serialization_are_exact(host, fmu_dir):
    r, out = run(host, fmu_dir, "state", 4000)
    assert r.returncode == 0, r.stdout + r.stderr
    for key in ("get_state", "set_state", "size_state", "deserialize", "set_state_fresh"):
        assert out[key] == ["0"], key
    assert out["first"] == out["again"] == out["fresh"]


def test_calls_out_of_order_and_bad_steps_are_refused(host, fmu_dir):
    r, out = run(host, fmu_dir, "misuse")
    assert r.returncode == 0, r.stdout + r.stderr
    err = "3"  # fmi2Error
    for key in (
        "step_before_init",
        "exit_before_enter",
        "enter_twice",
        "step_zero",
        "step_negative",
        "step_nan",
        "set_output",
        "step_in_error_state",
        "step_wrong_size",
        "step_after_terminate",
    ):
        assert out[key] == [err], key
    for key in (
        "init",
        "step_ok",
        "step_nan_inputs",
        "reset",
        "init_after_reset",
        "step_after_reset",
        "step_after_second_reset",
        "terminate",
    ):
        assert out[key] == ["0"], key
    assert out["bad_guid"] == ["1"] and out["model_exchange"] == ["1"]
    # non-finite inputs: y_C stays finite
    for key in ("after_nan", "after_nan_200"):
        y_C = values(out[key][0])[0]
        assert y_C == y_C and abs(y_C) < 1.0
    logs = "\n".join(out["log"])
    assert "not allowed in state 'instantiated'" in logs
    assert "differs from the sample time T_0" in logs
    assert "cannot be set" in logs and "GUID mismatch" in logs


def test_instances_are_independent(host, fmu_dir):
    r, out = run(host, fmu_dir, "multi", 2000)
    assert r.returncode == 0, r.stdout + r.stderr
    assert out["a"] == out["a2"] != out["b"]


def test_thousand_instantiate_run_free_cycles_do_not_grow(host, fmu_dir):
    r, out = run(host, fmu_dir, "cycles", 1000, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert out["errors"] == ["0"]
    rss = [int(x.split()[1]) for x in out["rss"]]  # kB after 0, 100, ... 900 cycles
    growth = int(out["rss_growth_kb"][0])
    # allocator settling, not a leak: measured 0.6 MB in the first 500 cycles, then flat
    assert growth < 3000, rss
    assert rss[-1] - rss[len(rss) // 2] < 1000, rss


def test_the_hosts_python_variables_are_ignored(host, fmu_dir):
    # the FMU starts the interpreter it carries, isolated: whatever the environment says
    env = {
        "PYTHONHOME": "/nonexistent",
        "PYTHONPATH": "/nonexistent",
        "PYTHONSTARTUP": "/nonexistent",
        "PYTHONNOUSERSITE": "0",
        "FAULTMANAGER_PYTHON": "/nonexistent/bin/python",
    }
    r, out = run(host, fmu_dir, "run", 10, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert out["init"] == ["0"] and out["terminate"] == ["0"]
