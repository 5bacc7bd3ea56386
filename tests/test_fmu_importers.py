"""Every FMU of build/fmus in importers that are not fmpy (issue 11).

fmpy (and with it the harness) has libm and libpython loaded and its own way
of calling an FMU; two independent hosts show what it may hide:

* tests/importers/dlopen_host.c, a C program linked against nothing but libc
  and libdl (checked with readelf): it dlopens each FMU's binary with
  RTLD_NOW | RTLD_LOCAL, resolves its fmi2 functions and, for the native FMUs,
  instantiates them and runs 200 steps (the plant in ME too). A binary calling
  exp or tanh without declaring libm fails here with "undefined symbol".
* fmusim, the C simulator of the Modelica Reference FMUs
  (../shared/tools/fmusim, built once into build/tools/fmusim): Co-Simulation
  of all three FMUs, Model Exchange of the plant. The plant must reproduce its
  reference result; the controller and the FaultManager (fed with the sensor
  signals of a closed-loop run of the paper's scenario, +2 cm on y at 10 s)
  must give what fmpy gives with the same FMU on the same inputs.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from servoaxis import paths

ROOT = paths.ROOT
FMUS = ROOT / "build" / "fmus"
HERE = Path(__file__).resolve().parent
MODELS = ("HydraulicServoAxis", "PositionController", "FaultManager")
FMUSIM_BUILD = ROOT.parent / "shared" / "tools" / "fmusim" / "build.sh"
PLANT_DIR = ROOT / "fmus" / "HydraulicServoAxis"
CC = shutil.which("cc") or shutil.which("gcc")
# the quantities' scales for the comparison with the reference result (as tests/test_plant.py)
SCALE = {"y": 1e-3, "v": 1e-3, "p": 1e5, "T": 1.0, "Q": 1e-5}


@pytest.fixture(scope="module")
def fmus(fmu_paths, tmp_path_factory):
    """model -> (FMU path, unzipped folder, model description) for all three FMUs."""
    from fmpy import read_model_description

    found = dict(fmu_paths)
    fm = FMUS / "FaultManager.fmu"
    if not fm.is_file():
        from servoaxis.fmubuild import pyfmu

        fm = pyfmu.build_faultmanager(tmp_path_factory.mktemp("fm_importers"))
    found["FaultManager"] = fm
    out = {}
    for model in MODELS:
        unz = tmp_path_factory.mktemp(f"unz_{model}")
        zipfile.ZipFile(found[model]).extractall(unz)
        out[model] = (found[model], unz, read_model_description(str(found[model])))
    return out


def needed(binary: Path) -> list[str]:
    dyn = subprocess.run(["readelf", "-d", str(binary)], capture_output=True, text=True, check=True).stdout
    return re.findall(r"\(NEEDED\)\s+Shared library: \[([^]]+)\]", dyn)


# ---------------------------------------------------------------------------
# the plain C host
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    import fmpy

    if CC is None or shutil.which("readelf") is None:
        pytest.skip("no C compiler or readelf")
    exe = tmp_path_factory.mktemp("dlopen_host") / "dlopen_host"
    subprocess.run(
        [
            CC,
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            f"-I{Path(fmpy.__file__).parent / 'c-code'}",
            str(HERE / "importers" / "dlopen_host.c"),
            "-o",
            str(exe),
            "-ldl",
        ],
        check=True,
    )
    libs = needed(exe)
    assert not any(lib.startswith("libm.") for lib in libs), f"the host must not bring libm: {libs}"
    return exe


def host_args(model, md):
    """What the host does with each FMU: load and resolve only (FaultManager), or run too."""
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if model == "HydraulicServoAxis":  # valve open 30 %: the piston extends; ME: derivatives
        return [f"me={len(md.derivatives)}", md.guid, "200", str(vr["u"]), "0.3", str(vr["y_true"])]
    if model == "PositionController":  # reference 1 cm above the position: u > 0
        return ["cs", md.guid, "200", str(vr["y_ref"]), "0.16", str(vr["u"])]
    return ["cs"]


@pytest.mark.parametrize("model", MODELS)
def test_plain_c_host_without_libm_loads_every_fmu(host, fmus, model):
    fmu, unz, md = fmus[model]
    ident = md.coSimulation.modelIdentifier
    binary = unz / "binaries" / "linux64" / f"{ident}.so"
    r = subprocess.run(
        [str(host), str(binary), *host_args(model, md)],
        capture_output=True,
        text=True,
        timeout=120,
        env={"PATH": "/usr/bin:/bin"},
    )
    where = f"{fmu.name} in the plain C host (libc + libdl only, dlopen RTLD_NOW | RTLD_LOCAL)"
    assert r.returncode == 0, f"{where}: exit {r.returncode}\n{r.stdout}{r.stderr}"
    assert "resolved" in r.stdout, f"{where}:\n{r.stdout}"
    out = dict(line.split(" ", 1) for line in r.stdout.splitlines() if line.startswith(("out ", "derivative ")))
    if model == "HydraulicServoAxis":
        assert float(out["out"]) > 0.155, f"{where}: y_true {out['out']} after 0.2 s at u = 0.3"
        assert "derivative" in out, f"{where}: no Model Exchange run\n{r.stdout}"
    elif model == "PositionController":
        assert 0.0 < float(out["out"]) <= 1.0, f"{where}: u = {out['out']}"


# ---------------------------------------------------------------------------
# fmusim
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fmusim():
    """build/tools/fmusim, built by ../shared/tools/fmusim/build.sh (which installs its Debian
    build dependencies if missing, and rebuilds only when the binary is older than the script)."""
    if not FMUSIM_BUILD.is_file():
        pytest.skip(f"{FMUSIM_BUILD} not found (the shared folder beside the checkout)")
    r = subprocess.run(
        ["bash", str(FMUSIM_BUILD), str(ROOT / "build" / "tools")], capture_output=True, text=True, timeout=1800
    )
    if r.returncode != 0 or not r.stdout.strip():
        pytest.fail(f"building fmusim failed (exit {r.returncode}):\n{r.stderr[-3000:]}")
    return Path(r.stdout.strip().splitlines()[-1])


def write_input(path: Path, data: np.ndarray) -> Path:
    """CSV with every value written exactly (repr), so fmusim reads the numbers fmpy is handed."""
    with open(path, "w") as f:
        f.write(",".join(f'"{n}"' for n in data.dtype.names) + "\n")
        for row in data:
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    return path


def run_fmusim(fmusim, fmu, tmp_path, kind, stop_time, input_file=None, options=()):
    """fmusim's result (structured array); a failure names the FMU and the importer."""
    from fmpy.util import read_csv

    out = tmp_path / f"{fmu.stem}_{kind}.csv"
    cmd = [
        str(fmusim),
        "--interface-type",
        kind,
        "--output-interval",
        "0.001",
        "--stop-time",
        str(stop_time),
        "--output-file",
        str(out),
        *options,
    ]
    if input_file is not None:
        cmd += ["--input-file", str(input_file)]
    r = subprocess.run([*cmd, str(fmu)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and out.is_file(), (
        f"{fmu.name} ({kind}) in fmusim, the Reference FMUs' C importer: exit {r.returncode}\n{r.stdout}{r.stderr}"
    )
    return read_csv(str(out))


def last_of_each_time(result):
    """ME results hold two rows at an event time (before and after): keep the last."""
    t = result["time"]
    return result[np.r_[t[1:] != t[:-1], True]]


def test_fmusim_cs_plant_reproduces_the_reference_result(fmusim, fmus, tmp_path):
    from fmpy.util import read_csv

    fmu = fmus["HydraulicServoAxis"][0]
    ref = read_csv(str(PLANT_DIR / "HydraulicServoAxis_ref.csv"))
    r = run_fmusim(fmusim, fmu, tmp_path, "cs", 2.0, PLANT_DIR / "HydraulicServoAxis_in.csv")[::5]
    assert len(r) == len(ref), f"{fmu.name} in fmusim: {len(r)} rows, the reference {len(ref)}"
    np.testing.assert_allclose(r["time"], ref["time"], atol=1e-12)
    for name in ref.dtype.names[1:]:
        atol = 1e-9 * SCALE.get(name[0], 1.0) if not name.startswith("y_V") else 1e-13
        np.testing.assert_allclose(
            r[name], ref[name], rtol=1e-9, atol=atol, err_msg=f"{fmu.name} (CS) in fmusim: {name}"
        )


def test_fmusim_me_plant_agrees_with_the_cs_reference(fmusim, fmus, tmp_path):
    """CVODE at rtol 1e-7 in fmusim against the RK4 reference: the limits of
    tests/test_plant.py::test_cs_and_me_agree_on_valve_steps (measured 0.024 mm, 0.22 bar)."""
    from fmpy.util import read_csv

    fmu = fmus["HydraulicServoAxis"][0]
    ref = read_csv(str(PLANT_DIR / "HydraulicServoAxis_ref.csv"))
    r = last_of_each_time(
        run_fmusim(
            fmusim,
            fmu,
            tmp_path,
            "me",
            2.0,
            PLANT_DIR / "HydraulicServoAxis_in.csv",
            ["--solver", "cvode", "--tolerance", "1e-7"],
        )
    )

    def at(name):
        return np.interp(ref["time"], r["time"], r[name])

    dy = np.max(np.abs(at("y_true") - ref["y_true"]))
    dp = max(np.max(np.abs(at(n) - ref[n])) for n in ("p_A_true", "p_B_true", "p_S_true", "p_P_true"))
    assert dy < 0.1e-3 and dp < 0.5e5, f"{fmu.name} (ME) in fmusim: |dy| {dy * 1e3:.3g} mm, |dp| {dp / 1e5:.3g} bar"
    assert np.ptp(r["y_true"]) > 0.05


def test_fmusim_cs_controller_equals_fmpy(fmusim, fmus, tmp_path):
    from fmpy import simulate_fmu

    fmu = fmus["PositionController"][0]
    t = np.arange(1001) * 1e-3
    data = np.zeros(len(t), dtype=[("time", float), ("y_ref", float), ("y_C", float)])
    data["time"] = t
    data["y_ref"] = 0.15 + 0.02 * np.sin(2 * np.pi * 2.0 * t)
    data["y_C"] = 0.15 + 0.02 * np.sin(2 * np.pi * 2.0 * (t - 0.02))
    r = run_fmusim(fmusim, fmu, tmp_path, "cs", 1.0, write_input(tmp_path / "ctrl_in.csv", data))
    f = simulate_fmu(
        str(fmu), stop_time=1.0, step_size=1e-3, output_interval=1e-3, input=data, output=["u", "e", "v_ref"]
    )
    assert len(r) == len(f), f"{fmu.name} in fmusim: {len(r)} rows, fmpy {len(f)}"
    for name in ("u", "e", "v_ref"):
        np.testing.assert_allclose(
            r[name], f[name], rtol=1e-12, atol=1e-15, err_msg=f"{fmu.name} (CS) in fmusim vs fmpy: {name}"
        )
    assert np.ptp(r["u"]) > 0.1


def test_fmusim_cs_faultmanager_equals_fmpy_on_the_paper_scenario(fmusim, fmus, tmp_path):
    """The sensor signals (and the valve command of the previous sample) of a closed-loop run
    of scenarios/paper.toml, cut to 12 s (the +2 cm offset on y at 10 s), fed to
    FaultManager.fmu in fmusim and in fmpy: the same y_C, class, switch and residuals."""
    from fmpy import simulate_fmu

    from servoaxis.sim.master import SENSORS, Scenario, simulate

    fmu = fmus["FaultManager"][0]
    scenario = Scenario.from_toml(paths.SCENARIOS / "paper.toml")
    scenario.stop_time = 12.0
    scenario.use_fault_manager = "core"
    loop = simulate(scenario, fmu_dir=fmus["HydraulicServoAxis"][0].parent)
    data = np.zeros(len(loop), dtype=[("time", float)] + [(n, float) for n in (*SENSORS, "u")])
    for name in ("time", *SENSORS):
        data[name] = loop[name]
    data["u"][1:] = loop["u"][:-1]  # the command that acted over the sample just ended
    outputs = ["y_C", "fault_class", "soft_sensor_active", "r_1", "r_2", "r_3", "r_4", "r_5"]
    r = run_fmusim(
        fmusim,
        fmu,
        tmp_path,
        "cs",
        12.0,
        write_input(tmp_path / "fm_in.csv", data),
        ["--start-value", "u_available", "true"],
    )
    f = simulate_fmu(
        str(fmu),
        stop_time=12.0,
        step_size=1e-3,
        output_interval=1e-3,
        input=data,
        start_values={"u_available": True},
        output=outputs,
    )
    assert len(r) == len(f), f"{fmu.name} in fmusim: {len(r)} rows, fmpy {len(f)}"
    np.testing.assert_allclose(r["time"], f["time"], atol=1e-12)
    for name in ("fault_class", "soft_sensor_active"):
        diff = np.flatnonzero(r[name].astype(int) != f[name].astype(int))
        assert diff.size == 0, f"{fmu.name} in fmusim vs fmpy: {name} differs from t = {r['time'][diff[0]]} s"
    for name in ("y_C", "r_1", "r_2", "r_3", "r_4", "r_5"):
        np.testing.assert_allclose(
            r[name], f[name], rtol=1e-12, atol=1e-15, err_msg=f"{fmu.name} (CS) in fmusim vs fmpy: {name}"
        )
    # not a trivial comparison: the offset is diagnosed and y_C switches to the soft sensor
    on = r["soft_sensor_active"].astype(int) > 0
    assert on.any() and r["time"][np.argmax(on)] > 10.0, "no switch to the soft sensor after the onset"
