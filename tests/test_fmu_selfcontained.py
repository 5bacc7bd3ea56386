"""FaultManager.fmu without any Python on the machine: independent C importers in a mount namespace.

Every Python of the machine (pyenv, /usr/lib/python3*, /usr/bin/python*, /usr/local/...,
the checkout's .venv, any libpython) is hidden by tmpfs / bind mounts in a private mount
namespace (``unshare --mount``, as root), the environment is empty, and the FMU is replayed
with the paper scenario's recorded sensor inputs (including the valve command u, so the
spool residual runs) by

* the project's plain C host (fmus/pyruntime/fmu_c_host.c, ``replay``),
* the Reference FMUs' fmusim (../shared/tools/fmusim, its own XML parser and unzip).

Their outputs must equal, value for value, those of the same replay through fmpy in this
Python process (where the FMU runs on the host's interpreter instead of its own).
"""

import glob
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from servoaxis import paths
from servoaxis.bench.fmu import compile_c_host
from servoaxis.fmubuild import pyfmu

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fmu_replay  # noqa: E402

ROOT = paths.ROOT
CC = shutil.which("cc") or shutil.which("gcc")
T0 = 1e-3
REPLAY_SECONDS = 12.0  # the fault at 10 s, its detection and the switch to the soft sensor
PAPER = paths.SCENARIOS / "paper.toml"


def hidden_pythons():
    """(directories, files) that hold a Python interpreter, its library or packages."""
    dirs = [
        "/root/.pyenv",
        *glob.glob("/usr/lib/python3*"),
        *glob.glob("/usr/lib/python2*"),
        *glob.glob("/usr/local/lib/python3*"),
        str(ROOT / ".venv"),
        *glob.glob("/opt/*python*"),
    ]
    dirs += [str(Path(sys.prefix)), str(Path(sys.base_prefix))]
    files = [
        *glob.glob("/usr/bin/python*"),
        *glob.glob("/usr/local/bin/python*"),
        *glob.glob("/usr/lib/x86_64-linux-gnu/libpython*"),
        *glob.glob("/usr/local/lib/libpython*"),
    ]
    dirs = sorted({os.path.realpath(d) for d in dirs if os.path.isdir(d)} - {"/", "/usr", "/usr/local"})
    dirs = [d for d in dirs if not any(d != o and d.startswith(o + "/") for o in dirs)]  # outermost only
    files = sorted({os.path.realpath(f) for f in files if os.path.exists(f)} | {f for f in files if os.path.isfile(f)})
    return dirs, files


NS_SCRIPT = r"""
for f in $FILES; do mount --bind /dev/null "$f" 2>/dev/null || true; done
for d in $DIRS; do mount -t tmpfs -o size=1m,mode=0755 none "$d" || exit 96; done
for p in python python3 python3.10 python3.11 python3.12 python3.13; do
  if command -v "$p" >/dev/null 2>&1 && "$p" -c pass >/dev/null 2>&1; then
    echo "a Python is visible: $p" >&2; exit 97
  fi
done
for d in $DIRS; do [ -z "$(ls -A "$d")" ] || { echo "$d not hidden" >&2; exit 98; }; done
exec env -i "$@"
"""


def run_without_python(cmd, timeout=600):
    if os.geteuid() != 0:
        pytest.skip("hiding every Python needs a mount namespace: run as root (CI does)")
    unshare = shutil.which("unshare")
    if unshare is None:
        pytest.skip("no unshare (util-linux)")
    dirs, files = hidden_pythons()
    env = {"PATH": "/usr/sbin:/usr/bin:/sbin:/bin", "DIRS": " ".join(dirs), "FILES": " ".join(files)}
    r = subprocess.run(
        [unshare, "--mount", "--propagation", "private", "sh", "-c", NS_SCRIPT, "sh", *map(str, cmd)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
    )
    if r.returncode in (96, 97, 98):
        raise AssertionError(f"the namespace does not hide Python: {r.stderr}")
    return r


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return pyfmu.build_faultmanager(tmp_path_factory.mktemp("fm_selfcontained"))


@pytest.fixture(scope="module")
def unzipped(fmu, tmp_path_factory):
    import zipfile

    d = tmp_path_factory.mktemp("fm_unzipped")
    with zipfile.ZipFile(fmu) as z:
        z.extractall(d)
    (d / "binaries" / "linux64" / "FaultManager.so").chmod(0o755)
    return d


@pytest.fixture(scope="module")
def paper_inputs(tmp_path_factory, fmu_paths):
    """The paper scenario's sensor signals and valve command (u(k-1), as the harness hands it)."""
    from servoaxis.sim.master import SENSORS, Scenario, simulate

    sc = Scenario.from_toml(PAPER)
    sc.stop_time = REPLAY_SECONDS
    sc.use_fault_manager = "core"
    res = simulate(sc, fmu_dir=Path(fmu_paths["HydraulicServoAxis"]).parent, record=[*SENSORS, "u"])
    n = int(round(REPLAY_SECONDS / T0))
    u_prev = np.concatenate([[0.0], res["u"][: n - 1]])
    rows = [[k * T0, *(float(res[s][k]) for s in SENSORS), float(u_prev[k])] for k in range(n)]
    path = tmp_path_factory.mktemp("paper_inputs") / "inputs.csv"
    fmu_replay.write_inputs(path, [*SENSORS, "u"], rows)
    return path, n


@pytest.fixture(scope="module")
def reference(fmu, paper_inputs, tmp_path_factory):
    """The replay through fmpy in this process (the FMU on the host's interpreter)."""
    out = tmp_path_factory.mktemp("ref") / "ref.csv"
    fmu_replay.replay(fmu, paper_inputs[0], out)
    names, rows = fmu_replay.read_outputs(out)
    assert len(rows) == paper_inputs[1] + 1
    return names, rows


def as_floats(rows):
    return np.array([[float(x) for x in r] for r in rows])


def test_reference_replay_is_the_paper_scenario(reference):
    names, rows = reference
    a = as_floats(rows)
    col = {n: a[:, i] for i, n in enumerate(names)}
    k_switch = np.argmax(col["soft_sensor_active"] > 0)
    assert 10.0 <= k_switch * T0 <= 10.2  # diagnosed within the replay, soon after the fault
    from faultmanager.classes import CLASSES

    assert col["fault_class"][-1] == {n: c for c, n in CLASSES}["y_offset_pos"]
    assert col["y_C"][0] != 0.0  # y_C starts at y, not 0


@pytest.fixture(scope="module")
def c_host(tmp_path_factory):
    if CC is None:
        pytest.skip("no C compiler")
    exe = tmp_path_factory.mktemp("c_host_ns") / "fmu_c_host"
    return compile_c_host(exe, flags=("-Wall", "-Wextra", "-Werror"), cc=CC)


def test_c_host_without_any_python_gives_the_same_outputs(c_host, unzipped, paper_inputs, reference, tmp_path):
    out = tmp_path / "c_host.csv"
    r = run_without_python([c_host, unzipped, "replay", paper_inputs[0], out])
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"replay_steps {paper_inputs[1]}" in r.stdout
    names, rows = fmu_replay.read_outputs(out)
    assert names == reference[0]
    assert len(rows) == len(reference[1])
    assert np.array_equal(as_floats(rows), as_floats(reference[1]))  # exact, every output, every step


@pytest.fixture(scope="module")
def fmusim(tmp_path_factory):
    script = ROOT.parent / "shared" / "tools" / "fmusim" / "build.sh"
    if not script.is_file():
        pytest.skip(f"{script} not there")
    r = subprocess.run(["bash", str(script), str(ROOT / "build" / "tools")], capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"building fmusim failed: {r.stderr[-2000:]}")
    return Path(r.stdout.strip().splitlines()[-1])


def test_fmusim_without_any_python_gives_the_same_outputs(fmusim, fmu, paper_inputs, reference, tmp_path):
    import shutil as sh

    local = tmp_path / "FaultManager.fmu"  # outside every hidden folder
    sh.copyfile(fmu, local)
    out = tmp_path / "fmusim.csv"
    n = paper_inputs[1]
    r = run_without_python(
        [
            fmusim,
            "--interface-type",
            "cs",
            "--input-file",
            paper_inputs[0],
            "--output-file",
            out,
            "--output-interval",
            "0.001",
            "--stop-time",
            repr(n * T0),
            "--start-value",
            "u_available",
            "true",
            local,
        ]
    )
    assert r.returncode == 0, r.stdout + r.stderr
    import csv

    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    ref_names, ref_rows = reference
    assert sorted(header[1:]) == sorted(ref_names)  # every output (fmusim groups them by type)
    assert len(body) == len(ref_rows)
    # fmusim prints Reals with %.16g: compare at that precision, every output, every step
    order = [ref_names.index(n) for n in header[1:]]
    got = np.array([[float(x) for x in r[1:]] for r in body])
    want = np.array([[float(f"{float(r[i]):.16g}") for i in order] for r in ref_rows])
    assert np.array_equal(got, want)


TWO_FMUS_C = r"""
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"
static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c, fmi2String m, ...)
{ (void)e; printf("log %s %d %s %s\n", n, (int)s, c, m); }
static fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
static char *guid_of(const char *dir)
{
    static char buf[2][128]; static int k = 0; char path[4096], *x, *p; FILE *f; long n;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    f = fopen(path, "rb"); fseek(f, 0, SEEK_END); n = ftell(f); fseek(f, 0, SEEK_SET);
    x = calloc(1, n + 1); if (fread(x, 1, n, f) != (size_t)n) exit(2); fclose(f);
    p = strstr(x, " guid=\"") + 7; *strchr(p, '"') = 0; snprintf(buf[k], 128, "%s", p); free(x);
    return buf[k++];
}
int main(int argc, char **argv)
{
    int i, k; fmi2Component c[2]; void *h[2]; char uri[2][4200];
    fmi2ValueReference in[7] = {0, 1, 2, 3, 4, 5, 6}, yc = 7;
    for (i = 0; i < 2; i++) {
        char so[4200]; fmi2InstantiateTYPE *inst; fmi2SetupExperimentTYPE *setup;
        fmi2EnterInitializationModeTYPE *enter; fmi2ExitInitializationModeTYPE *ex;
        snprintf(so, sizeof so, "%s/binaries/linux64/FaultManager.so", argv[1 + i]);
        snprintf(uri[i], sizeof uri[i], "file://%s/resources", argv[1 + i]);
        h[i] = dlopen(so, RTLD_NOW | RTLD_LOCAL);
        if (!h[i]) { printf("dlopen %s\n", dlerror()); return 3; }
        inst = (fmi2InstantiateTYPE *)dlsym(h[i], "fmi2Instantiate");
        setup = (fmi2SetupExperimentTYPE *)dlsym(h[i], "fmi2SetupExperiment");
        enter = (fmi2EnterInitializationModeTYPE *)dlsym(h[i], "fmi2EnterInitializationMode");
        ex = (fmi2ExitInitializationModeTYPE *)dlsym(h[i], "fmi2ExitInitializationMode");
        c[i] = inst(i ? "b" : "a", fmi2CoSimulation, guid_of(argv[1 + i]), uri[i], &cb, fmi2False, fmi2False);
        if (!c[i] || setup(c[i], 0, 0, 0, 0, 0) || enter(c[i]) || ex(c[i])) { printf("init_failed %d\n", i); return 4; }
    }
    for (k = 0; k < 2000; k++) {
        for (i = 0; i < 2; i++) {
            double t = k * 1e-3, s = sin(2 * M_PI * 0.5 * t + i), u[7] = {80e5, 79.5e5, 40e5 + 5e5 * s, 30e5 - 5e5 * s,
                                                                           313.15, 2e-4 * s, 0.15 + 0.05 * s};
            ((fmi2SetRealTYPE *)dlsym(h[i], "fmi2SetReal"))(c[i], in, 7, u);
            if (((fmi2DoStepTYPE *)dlsym(h[i], "fmi2DoStep"))(c[i], t, 1e-3, fmi2True)) {
                printf("step_failed\n");
                return 5;
            }
        }
    }
    for (i = 0; i < 2; i++) {
        double y; ((fmi2GetRealTYPE *)dlsym(h[i], "fmi2GetReal"))(c[i], &yc, 1, &y);
        printf("y_C %d %.17g\n", i, y);
    }
    return 0;
}
"""


def test_two_builds_in_one_c_host_without_python(fmu, unzipped, tmp_path):
    """Two FaultManager builds (different packages) side by side in one C process with no Python
    on the machine, each giving what it gives alone."""
    import zipfile

    if CC is None:
        pytest.skip("no C compiler")
    xml = tmp_path / "FaultManager.xml"
    xml.write_text(
        (ROOT / "fmus" / "FaultManager" / "modelDescription.xml")
        .read_text()
        .replace('version="0.1.0"', 'version="0.1.0-second"')
    )
    other = pyfmu.build_faultmanager_from(xml, tmp_path / "b")
    b = tmp_path / "b_unzipped"
    zipfile.ZipFile(other).extractall(b)
    (b / "binaries" / "linux64" / "FaultManager.so").chmod(0o755)
    src = tmp_path / "two.c"
    src.write_text(TWO_FMUS_C)
    exe = compile_c_host(tmp_path / "two", src, cc=CC)
    r = run_without_python([exe, unzipped, b])
    assert r.returncode == 0, r.stdout + r.stderr
    both = dict(line.split()[1:] for line in r.stdout.splitlines() if line.startswith("y_C "))
    # each alone, the other one's inputs: the same instance pair with one of the two FMUs twice
    r_aa = run_without_python([exe, unzipped, unzipped])
    alone = dict(line.split()[1:] for line in r_aa.stdout.splitlines() if line.startswith("y_C "))
    assert r_aa.returncode == 0 and both == alone and both["0"] != both["1"]


def test_a_c_host_that_links_another_libpython_keeps_it_and_the_fmu_runs_its_own(c_host, unzipped, tmp_path):
    """The C host linked with Python 3.12's libpython (not started: its symbols in the global
    scope): the FMU's bundled 3.11, RTLD_LOCAL | RTLD_DEEPBIND with its extension modules bound to
    it, runs beside it and gives what it gives in a plain C host."""

    libs = sorted(Path("/root/.pyenv/versions").glob("3.12.*/lib/libpython3.12.so"))
    if not libs or CC is None:
        pytest.skip("no libpython3.12 to link against (or no C compiler)")
    link = ("-Wl,--no-as-needed", f"-L{libs[-1].parent}", "-lpython3.12", f"-Wl,-rpath,{libs[-1].parent}")
    exe = compile_c_host(tmp_path / "host312", libs=link, cc=CC)
    runs = [
        subprocess.run(["env", "-i", str(h), str(unzipped), "run", "2000"], capture_output=True, text=True)
        for h in (exe, c_host)
    ]
    assert all(r.returncode == 0 for r in runs), [r.stdout + r.stderr for r in runs]
    outs = [[line for line in r.stdout.splitlines() if line.startswith("out ")] for r in runs]
    assert outs[0] == outs[1] and outs[0]


def test_any_user_from_any_folder_without_python(c_host, unzipped, paper_inputs, reference):
    """As user nobody, the FMU in a folder of its own (read-only for that user), no Python."""
    import stat
    import tempfile

    setpriv = shutil.which("setpriv")
    if setpriv is None or os.geteuid() != 0:
        pytest.skip("needs root and setpriv (util-linux) to run as another user")
    d = Path(tempfile.mkdtemp(prefix="fm_anyuser_"))
    try:
        shutil.copytree(unzipped, d / "some folder" / "FaultManager")
        shutil.copyfile(c_host, d / "host")
        shutil.copyfile(paper_inputs[0], d / "inputs.csv")
        (d / "out").mkdir()
        for p in [d, *d.rglob("*")]:
            mode = stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH
            if p.is_dir() or p.name in ("host",) or p.suffix == ".so":
                mode |= stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH
            p.chmod(mode)
        (d / "out").chmod(0o777)
        out = d / "out" / "replay.csv"
        r = run_without_python(
            [
                setpriv,
                "--reuid=65534",
                "--regid=65534",
                "--clear-groups",
                d / "host",
                d / "some folder" / "FaultManager",
                "replay",
                d / "inputs.csv",
                out,
            ]
        )
        assert r.returncode == 0, r.stdout + r.stderr
        names, rows = fmu_replay.read_outputs(out)
        assert names == reference[0]
        assert np.array_equal(as_floats(rows), as_floats(reference[1]))
    finally:
        for p in [d, *d.rglob("*")]:
            p.chmod(0o755 if p.is_dir() else 0o644)
        shutil.rmtree(d, ignore_errors=True)
