"""FaultManager.fmu with the plant and the controller: the paper's scenario, three masters, the SSP.

* fmpy's FMU2Slave, stepped here: the paper's scenario (+2 cm offset on the
  piston position sensor at t = 10 s) gives the same y_C through the FMU as
  through the core fed with the same samples (1e-12; in fact bit-identical);
* fmpy's simulate_fmu with the recorded plant outputs as input: same y_C;
* libcosim (libcosimpy), an independent master: the FaultManager's outputs
  equal the core's on the inputs libcosim delivered;
"""

import math

import numpy as np
import pytest

from faultmanager.classes import SENSORS  # noqa: E402
from servoaxis import paths  # noqa: E402

ROOT = paths.ROOT

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from servoaxis.fmubuild import pyfmu  # noqa: E402

FMUS = ROOT / "build" / "fmus"
INPUTS = SENSORS
T0 = 1e-3
PAPER_FAULT = {"fault_sensor": 7, "fault_kind": 1, "fault_magnitude": 0.02, "fault_time": 10.0}


def need(name):
    p = FMUS / name
    if not p.is_file():
        pytest.skip(f"{p} not built (python build_fmu.py)")
    return p


@pytest.fixture(scope="module")
def fm(tmp_path_factory):
    return pyfmu.build_faultmanager(tmp_path_factory.mktemp("fm_loop"))


def y_ref(t):
    return 0.15 + 0.05 * math.sin(2 * math.pi * 0.25 * t)


class Fmu:
    def __init__(self, path, name):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v for v in self.md.modelVariables}
        self.f = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.f.instantiate()
        self.f.setupExperiment(startTime=0.0)
        self.f.enterInitializationMode()

    def set(self, **kw):
        for k, v in kw.items():
            var = self.vr[k]
            {"Real": self.f.setReal, "Integer": self.f.setInteger, "Boolean": self.f.setBoolean}[var.type](
                [var.valueReference], [v]
            )

    def reals(self, names):
        return self.f.getReal([self.vr[n].valueReference for n in names])


def closed_loop(fm_path, stop, plant_params):
    plant, fm, ctl = (
        Fmu(need("HydraulicServoAxis.fmu"), "plant"),
        Fmu(fm_path, "fm"),
        Fmu(need("PositionController.fmu"), "controller"),
    )
    plant.set(**plant_params)
    for x in (plant, fm, ctl):
        x.f.exitInitializationMode()
    in_vrs = [fm.vr[n].valueReference for n in INPUTS]
    n = int(round(stop / T0))
    rec_in = np.empty((n, 7))
    rec_y_C = np.empty(n)
    meas = plant.reals(INPUTS)
    y_C = fm.reals(["y_C"])[0]
    for k in range(n):
        t = k * T0
        ctl.set(y_ref=y_ref(t), y_C=y_C)
        ctl.f.doStep(t, T0)
        u = ctl.reals(["u"])[0]
        plant.set(u=u)
        plant.f.doStep(t, T0)
        meas = plant.reals(INPUTS)
        fm.f.setReal(in_vrs, meas)
        fm.f.doStep(t, T0)
        y_C = fm.reals(["y_C"])[0]
        rec_in[k] = meas
        rec_y_C[k] = y_C
    soft = fm.f.getBoolean([fm.vr["soft_sensor_active"].valueReference])[0]
    fault = fm.f.getInteger([fm.vr["fault_class"].valueReference])[0]
    for x in (plant, fm, ctl):
        x.f.terminate()
        x.f.freeInstance()
    return rec_in, rec_y_C, soft, fault


def core_y_C(inputs):
    from faultmanager import Manager, Params

    m = Manager(Params())
    out = np.empty(len(inputs))
    for k, row in enumerate(inputs):
        m.step(*map(float, row))
        out[k] = m.y_C
    return out, m


@pytest.fixture(scope="module")
def paper(fm):
    return closed_loop(fm, 14.0, PAPER_FAULT)


def test_paper_scenario_same_y_c_through_the_fmu_as_through_the_core(paper):
    inputs, y_C_fmu, soft, fault = paper
    y_C_core, m = core_y_C(inputs)
    assert np.max(np.abs(y_C_fmu - y_C_core)) <= 1e-12
    assert soft == m.soft_sensor_active and fault == m.fault_class
    assert np.all(np.isfinite(y_C_fmu))


def test_simulate_fmu_gives_the_same_y_c(fm, paper):
    from fmpy import simulate_fmu

    inputs, y_C_fmu, _soft, _fault = paper
    n = 4000
    sig = np.zeros(n, dtype=[("time", np.float64)] + [(name, np.float64) for name in INPUTS])
    sig["time"] = np.arange(n) * T0
    for i, name in enumerate(INPUTS):
        sig[name] = inputs[:n, i]
    res = simulate_fmu(
        str(fm), start_time=0.0, stop_time=(n - 1) * T0, step_size=T0, input=sig, output=["y_C"], output_interval=T0
    )
    # simulate_fmu records the initial outputs first, then after each step
    got = res["y_C"][1:]
    y_C_core, _m = core_y_C(inputs[: len(got)])
    assert len(got) == n - 1
    assert np.max(np.abs(got - y_C_core)) <= 1e-12


def test_libcosim_master_with_the_plant_connected(fm):
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    plant_path, ctl_path = need("HydraulicServoAxis.fmu"), need("PositionController.fmu")
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(int(T0 * 1e9))
    idx = {
        name: ex.add_local_slave(CosimLocalSlave(fmu_path=str(p), instance_name=name))
        for name, p in (("plant", plant_path), ("fm", fm), ("controller", ctl_path))
    }

    def vrs(i):
        return {v.name.decode(): v.reference for v in ex.slave_variables(i)}

    pv, fv, cv = vrs(idx["plant"]), vrs(idx["fm"]), vrs(idx["controller"])
    for n in INPUTS:
        ex.connect_real_variables(idx["plant"], pv[n], idx["fm"], fv[n])
    ex.connect_real_variables(idx["fm"], fv["y_C"], idx["controller"], cv["y_C"])
    ex.connect_real_variables(idx["controller"], cv["u"], idx["plant"], pv["u"])
    ex.real_initial_value(idx["controller"], cv["y_ref"], 0.2)
    for k, v in PAPER_FAULT.items():
        if isinstance(v, int):
            ex.integer_initial_value(idx["plant"], pv[k], v)
        else:
            ex.real_initial_value(idx["plant"], pv[k], v)
    obs = CosimObserver.create_time_series(buffer_size=4000)
    ex.add_observer(obs)
    for n in (*INPUTS, "y_C"):
        obs.start_time_series(idx["fm"], fv[n], CosimVariableType.REAL)
    steps = 3000
    assert ex.simulate_until(int(round(steps * T0 * 1e9)))  # nanoseconds
    cols = {}
    for n in (*INPUTS, "y_C"):
        _times, _steps, values = obs.time_series_real_samples(idx["fm"], fv[n], from_step=1, sample_count=steps)
        cols[n] = np.array(values)
    m = min(len(c) for c in cols.values())
    assert m > steps // 2
    inputs = np.column_stack([cols[n][:m] for n in INPUTS])
    y_C_core, _m = core_y_C(inputs)
    assert np.max(np.abs(cols["y_C"][:m] - y_C_core)) <= 1e-12
    assert np.ptp(cols["y"][:m]) > 1e-3  # the axis moved under libcosim's control loop


def test_master_stops_at_an_fmi_error_and_names_the_fmu():
    """The harness's loop checks every return code once per sample and FMU: the FaultManager
    refuses a communication step that differs from its T_0 (fmi2Error), and the run stops there."""
    from servoaxis.sim.master import Scenario, simulate

    scenario = Scenario(
        stop_time=0.01,
        trajectory={"kind": "constant", "offset": 0.15},
        fault_manager={"T_0": 2e-3},
        use_fault_manager="fmu",
    )
    with pytest.raises(RuntimeError, match=r"fault_manager: an FMI call at t = 0\.0 failed \(status 3"):
        simulate(scenario, fmu_dir=FMUS)


def test_reused_instances_give_the_runs_of_new_ones():
    """simulate(..., reuse=True) (campaign workers) resets the FMU instances with fmi2Reset between
    runs instead of loading and instantiating them again: every recorded value equals that of a
    run on new instances, whatever ran on the instance before (another trajectory, a sensor
    fault, other parameters), and an instance whose initialisation failed is not kept."""
    from servoaxis.sim.master import INSTANCES, Scenario, simulate

    need("FaultManager.fmu")
    runs = [
        dict(stop_time=1.5, trajectory={"kind": "multisine", "amplitude": 0.06}, plant={"noise_seed": 3}),
        dict(
            stop_time=1.5,
            trajectory={"kind": "sine"},
            plant=dict(PAPER_FAULT, noise_seed=4, T_P_start=298.15, fault_time=0.5),
        ),
        dict(stop_time=1.0, trajectory={"kind": "steps"}, plant={"noise_seed": 5}, fault_manager={"lambda": 0.99}),
        dict(stop_time=1.0, trajectory={"kind": "steps"}, use_fault_manager="none"),
    ]
    fresh = [simulate(Scenario(**r), fmu_dir=FMUS) for r in runs]
    INSTANCES.clear()
    for _ in range(2):
        for r, f in zip(runs, fresh):
            got = simulate(Scenario(**r), fmu_dir=FMUS, reuse=True)
            assert got.dtype == f.dtype
            assert [n for n in f.dtype.names if not np.array_equal(got[n], f[n], equal_nan=True)] == []
    assert sorted(k[2] for k in INSTANCES._idle) == ["controller", "fault_manager", "plant"]
    with pytest.raises(FMICallException, match="ExitInitializationMode"):  # W differs from the packaged commissioning
        simulate(Scenario(**dict(runs[0], fault_manager={"W": 40})), fmu_dir=FMUS, reuse=True)
    assert all(len(v) == 0 for v in INSTANCES._idle.values())  # a failed run keeps nothing
    got = simulate(Scenario(**runs[0]), fmu_dir=FMUS, reuse=True)
    assert all(np.array_equal(got[n], fresh[0][n], equal_nan=True) for n in got.dtype.names)
    INSTANCES.clear()
