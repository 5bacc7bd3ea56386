"""Tests of HydraulicServoAxis.fmu (fmus/HydraulicServoAxis).

The FMUs are taken from build/fmus/ (``make test`` builds them first); if they
are missing they are built into a temporary folder.
"""

from __future__ import annotations

import importlib.util
import math
import zipfile

import numpy as np
import pytest

from faultmanager.classes import SENSORS
from servoaxis import paths

ROOT = paths.ROOT
FMU_DIR = ROOT / "build" / "fmus"
T0 = 1e-3

MEASURED = list(SENSORS)
TRUE = ["y_true", "v_true", "p_A_true", "p_B_true", "p_S_true", "p_P_true", "y_V_true"]


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------


def run_open_loop(plant, t_end, u_of_t, outputs, F_of_t=None, h=T0, start_values=None, inst=None, t_start=0.0):
    """Open-loop CS run; u and F_load are evaluated at the start of each step.
    Returns dict name -> array with the samples at t_start, t_start + h, ..."""
    s = inst or plant.slave(**(start_values or {}))
    vrs = [plant.vr[n] for n in outputs]
    n = int(round((t_end - t_start) / h))
    data = np.empty((n + 1, len(outputs)))
    t = t_start
    data[0] = s.getReal(vrs)
    for k in range(n):
        s.setReal([plant.vr["u"], plant.vr["F_load"]], [u_of_t(t), F_of_t(t) if F_of_t else 0.0])
        s.doStep(t, h)
        t = t_start + (k + 1) * h
        data[k + 1] = s.getReal(vrs)
    out = {name: data[:, i] for i, name in enumerate(outputs)}
    out["time"] = t_start + h * np.arange(n + 1)
    if inst is None:
        s.terminate()
        s.freeInstance()
    return out


def steps(*pairs):
    """Piecewise-constant signal from (t_from, value) pairs."""

    def f(t):
        v = 0.0
        for t0, val in pairs:
            if t >= t0 - 1e-12:
                v = val
        return v

    return f


U_SEQUENCE = steps((0.0, 0.0), (0.2, 0.4), (0.5, -0.4), (0.9, 0.15), (1.3, -0.1), (1.6, 0.0))


# ---------------------------------------------------------------------------
# model description, build
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("model", ["HydraulicServoAxis", "PositionController"])
def test_validate_fmu_clean(fmu_paths, model):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu_paths[model])) == []


def test_model_description_contents(plant):
    md = plant.md
    assert md.modelExchange is not None and md.coSimulation is not None
    for interface in (md.modelExchange, md.coSimulation):
        assert interface.modelIdentifier == "HydraulicServoAxis"
        assert interface.canGetAndSetFMUstate and interface.canSerializeFMUstate
    assert float(md.defaultExperiment.stepSize) == pytest.approx(1e-3)
    names = {v.name: v for v in md.modelVariables}
    # INTERFACE.md names, causalities, types
    for n in ("u", "F_load"):
        assert names[n].causality == "input"
    for n in MEASURED + TRUE:
        assert names[n].causality == "output", n
    ints = ["fault_sensor", "fault_kind", "process_fault", "noise_seed"]
    reals = [
        "fault_magnitude",
        "fault_time",
        "process_fault_magnitude",
        "process_fault_time",
        "T_P_start",
        "stroke",
        "p_sensor_range",
        "y_start",
    ]
    for n in ints:
        assert names[n].causality == "parameter" and names[n].type == "Integer", n
    for n in reals:
        assert names[n].causality == "parameter" and names[n].type == "Real", n
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real" and v.name != "fault_magnitude":  # its unit is that of the sensor
            assert v.unit is not None, v.name
        if v.causality == "parameter" and v.type in ("Real", "Integer"):
            assert v.min is not None and v.max is not None, v.name
    for n in ("p_S", "p_A", "p_A_true"):
        assert names[n].displayUnit == "bar"
    for n in ("y", "y_true", "y_V", "stroke"):
        assert names[n].displayUnit == "mm"
    assert names["T_P"].displayUnit == "degC"
    # nominal geometry of DEVELOPERS.md
    assert float(names["stroke"].start) == 0.3
    assert float(names["p_S_set"].start) == 80e5
    assert float(names["d_piston"].start) == 0.05 and float(names["d_rod"].start) == 0.032
    assert float(names["V_0A"].start) == 1e-4 and float(names["V_0B"].start) == 1.2e-4
    assert float(names["p_sensor_range"].start) == 160e5
    assert float(names["Q_V_nom"].start) * 60000 == pytest.approx(32.0)
    assert len(md.derivatives) == 9


def test_start_values_in_binary_equal_xml(plant):
    """Every parameter and input of the binary starts at the value of the XML (read in
    initialization mode: FMI 2.0 allows no fmi2Get<Type> before it)."""
    from fmpy.fmi2 import FMU2Slave

    s = FMU2Slave(
        guid=plant.md.guid, unzipDirectory=plant.dir, modelIdentifier="HydraulicServoAxis", instanceName="starts"
    )
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for v in plant.md.modelVariables:
        if v.causality not in ("parameter", "input"):
            continue
        if v.type == "Integer":
            assert s.getInteger([v.valueReference])[0] == int(v.start), v.name
        else:
            assert s.getReal([v.valueReference])[0] == float(v.start), v.name
    # out-of-range parameters are refused
    from fmpy.fmi1 import FMICallException

    with pytest.raises(FMICallException):
        s.setReal([plant.vr["process_fault_magnitude"]], [1.5])
    with pytest.raises(FMICallException):
        s.setInteger([plant.vr["fault_sensor"]], [8])
    s.freeInstance()


def test_guid_is_hash_of_sources_and_zip_is_deterministic(fmu_paths, tmp_path):
    from servoaxis.fmubuild import native

    with zipfile.ZipFile(fmu_paths["HydraulicServoAxis"]) as zf:
        names = zf.namelist()
        assert names == sorted(names)
        assert all(i.date_time == (1980, 1, 1, 0, 0, 0) for i in zf.infolist())
        assert "sources/model.c" in names and "sources/fmi2Functions.c" in names
        assert "binaries/linux64/HydraulicServoAxis.so" in names
    md_xml = (ROOT / "fmus" / "HydraulicServoAxis" / "modelDescription.xml").read_text()
    sources = native._sources("HydraulicServoAxis")
    sources["fmu_variables.h"] = native.variables_header(md_xml, "HydraulicServoAxis").encode()
    guid = native.guid_of(md_xml, sources)
    a = native.build_one("HydraulicServoAxis", tmp_path / "a")
    b = native.build_one("HydraulicServoAxis", tmp_path / "b")
    assert a.read_bytes() == b.read_bytes()
    from fmpy import read_model_description

    assert read_model_description(str(a)).guid == guid
    # a change of the sources changes the GUID
    sources2 = dict(sources)
    sources2["model.c"] = sources["model.c"] + b"\n"
    assert native.guid_of(md_xml, sources2) != guid


# ---------------------------------------------------------------------------
# CS vs ME, mass balance, numerics
# ---------------------------------------------------------------------------


def _unique_last(res):
    t = res["time"]
    keep = np.r_[t[1:] != t[:-1], True]
    return res[keep]


def test_cs_and_me_agree_on_valve_steps(plant):
    from fmpy import simulate_fmu

    t_end = 2.0
    rows = []
    for t0, t1, u in (
        (0, 0.2, 0.0),
        (0.2, 0.5, 0.4),
        (0.5, 0.9, -0.4),
        (0.9, 1.3, 0.15),
        (1.3, 1.6, -0.1),
        (1.6, 2.0, 0.0),
    ):
        rows += [(t0, u, 0.0), (t1, u, 0.0)]
    sig = np.array(rows, dtype=[("time", float), ("u", float), ("F_load", float)])
    run = {"stop_time": t_end, "output_interval": T0, "input": sig, "output": TRUE}
    cs = simulate_fmu(str(plant.path), fmi_type="CoSimulation", step_size=T0, **run)
    me = simulate_fmu(str(plant.path), fmi_type="ModelExchange", relative_tolerance=1e-7, **run)
    me = _unique_last(me)
    dy = np.max(np.abs(cs["y_true"] - np.interp(cs["time"], me["time"], me["y_true"])))
    dp = max(
        np.max(np.abs(cs[n] - np.interp(cs["time"], me["time"], me[n])))
        for n in ("p_A_true", "p_B_true", "p_S_true", "p_P_true")
    )
    print(f"CS vs ME: max |dy| = {dy * 1e3:.2e} mm, max |dp| = {dp / 1e5:.4f} bar")
    assert dy < 0.1e-3
    assert dp < 0.5e5
    # the piston really moved (the comparison is not trivial)
    assert np.ptp(cs["y_true"]) > 0.05


@pytest.mark.parametrize("chamber", ["A", "B"])
def test_mass_balance_of_the_cylinder(plant, chamber):
    """Q_in = A v + V/E dp/dt + Q_leak along a trajectory (dp/dt from the state trajectory)."""
    md = {v.name: v for v in plant.md.modelVariables}
    A_A = math.pi / 4 * float(md["d_piston"].start) ** 2
    A_B = math.pi / 4 * (float(md["d_piston"].start) ** 2 - float(md["d_rod"].start) ** 2)
    V0A, V0B, stroke = float(md["V_0A"].start), float(md["V_0B"].start), float(md["stroke"].start)
    h = 1e-4
    r = run_open_loop(
        plant,
        0.4,
        lambda t: 0.4 * math.sin(2 * math.pi * 3 * t),
        h=h,
        outputs=[
            "Q_A_true",
            "Q_B_true",
            "Q_leak_true",
            "E_A_true",
            "E_B_true",
            "p_A_true",
            "p_B_true",
            "y_true",
            "v_true",
        ],
        start_values={"y_start": 0.1},
    )

    def dpdt(p):
        return (p[2:] - p[:-2]) / (2 * h)

    s = slice(1, -1)
    if chamber == "A":
        V = V0A + A_A * r["y_true"][s]
        lhs = r["Q_A_true"][s]
        rhs = A_A * r["v_true"][s] + V / r["E_A_true"][s] * dpdt(r["p_A_true"]) + r["Q_leak_true"][s]
    else:
        V = V0B + A_B * (stroke - r["y_true"][s])
        lhs = r["Q_B_true"][s]
        rhs = -A_B * r["v_true"][s] + V / r["E_B_true"][s] * dpdt(r["p_B_true"]) - r["Q_leak_true"][s]
    err = np.max(np.abs(lhs - rhs)) / np.max(np.abs(lhs))
    print(f"chamber {chamber}: max mass-balance error {err:.2e} of max |Q|")
    assert np.max(np.abs(lhs)) > 1e-4  # real flow (> 6 l/min)
    assert err < 2e-3


def test_end_stops_hold(plant):
    stroke = float(plant.var["stroke"].start)
    r = run_open_loop(plant, 2.0, steps((0, 1.0), (1.0, -1.0)), outputs=TRUE + ["p_A", "y"])
    for n in TRUE:
        assert np.all(np.isfinite(r[n])), n
    upper = (r["time"] > 0.7) & (r["time"] < 1.0)
    lower = r["time"] > 1.7
    assert np.all(r["y_true"][upper] > stroke - 1e-4) and np.all(r["y_true"][upper] < stroke + 1e-4)
    assert np.all(np.abs(r["y_true"][lower]) < 1e-4)
    assert np.max(np.abs(r["v_true"][upper])) < 1e-3 and np.max(np.abs(r["v_true"][lower])) < 1e-3
    # the pressure behind the piston reaches the supply pressure at the stop
    assert r["p_A_true"][upper][-1] > 75e5
    assert r["p_B_true"][lower][-1] > 75e5


def test_valve_curve_matches_true_coefficient(plant):
    spec = importlib.util.spec_from_file_location(
        "valve_curve", ROOT / "fmus" / "HydraulicServoAxis" / "valve_curve.py"
    )
    vc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(vc)
    p = vc.load_params()
    r = run_open_loop(plant, 1.0, lambda t: -1.0 + 2.0 * t, outputs=["y_V_true", "b_VA_true", "b_VB_true"])
    assert np.ptp(r["y_V_true"]) > 1.8e-3
    np.testing.assert_allclose(r["b_VA_true"], vc.b_VA(r["y_V_true"], p), rtol=1e-12, atol=1e-20)
    np.testing.assert_allclose(r["b_VB_true"], vc.b_VB(r["y_V_true"], p), rtol=1e-12, atol=1e-20)
    # progressive: the coefficient grows faster than linearly, and it is 32 l/min at 10 bar at full opening
    assert float(vc.b_VA(1e-3, p)) * math.sqrt(10e5) * 60000 == pytest.approx(32.0)
    assert float(vc.b_VA(0.5e-3, p)) < 0.5 * float(vc.b_VA(1e-3, p))
    assert float(vc.b_VA(-1e-3, p)) < 0


# ---------------------------------------------------------------------------
# sensors: noise, seeds, faults
# ---------------------------------------------------------------------------


def _u_sine(t):
    return 0.25 * math.sin(2 * math.pi * 2.0 * t)


FAULT_T = 0.1
FAULT_RUN = 0.25
OUTS = MEASURED + ["y_true", "p_A_true", "p_S_true"]


@pytest.fixture(scope="module")
def reference_run(plant):
    return run_open_loop(plant, FAULT_RUN, _u_sine, outputs=OUTS, start_values={"noise_seed": 7})


MAGNITUDE = {  # (offset/drift/noise, gain) per sensor, in the sensor's unit
    "p_S": 2e5,
    "p_P": 2e5,
    "p_A": 2e5,
    "p_B": 2e5,
    "T_P": 2.0,
    "y_V": 5e-5,
    "y": 0.02,
}


@pytest.mark.parametrize("kind", [1, 2, 3, 4, 5, 6], ids=["offset", "gain", "drift", "stuck", "loss", "noise"])
@pytest.mark.parametrize("sensor", range(1, 8), ids=MEASURED)
def test_sensor_fault_changes_exactly_its_sensor(plant, reference_run, sensor, kind):
    name = MEASURED[sensor - 1]
    mag = 1.05 if kind == 2 else MAGNITUDE[name]
    r = run_open_loop(
        plant,
        FAULT_RUN,
        _u_sine,
        outputs=OUTS,
        start_values={
            "noise_seed": 7,
            "fault_sensor": sensor,
            "fault_kind": kind,
            "fault_magnitude": mag,
            "fault_time": FAULT_T,
        },
    )
    ref = reference_run
    t = r["time"]
    on = t >= FAULT_T - 1e-12
    assert on.sum() > 100 and (~on).sum() > 50
    # physics untouched, every other sensor bit-identical
    for n in OUTS:
        if n != name:
            assert np.array_equal(r[n], ref[n]), n
    # the faulty sensor: identical before the onset ...
    assert np.array_equal(r[name][~on], ref[name][~on])
    got, healthy = r[name][on], ref[name][on]
    # ... and as specified from the first sample at t >= fault_time
    if kind == 1:
        np.testing.assert_allclose(got - healthy, mag, rtol=1e-9)
    elif kind == 2:
        np.testing.assert_array_equal(got, healthy * mag)
    elif kind == 3:
        np.testing.assert_allclose(got - healthy, mag * (t[on] - FAULT_T), rtol=1e-6, atol=abs(mag) * 1e-9)
    elif kind == 4:
        assert np.all(got == ref[name][~on][-1])
    elif kind == 5:
        assert np.all(np.isnan(got))
    elif kind == 6:
        d = got - healthy
        assert abs(np.std(d) / mag - 1.0) < 0.2
        assert abs(np.mean(d)) < 0.3 * mag
    # the fault is visible at the onset sample itself
    first = np.argmax(on)
    if kind in (1, 2, 5, 6):
        assert not (r[name][first] == ref[name][first])


def test_noise_levels_and_seeds(plant):
    a = run_open_loop(
        plant, 0.3, lambda t: 0.0, outputs=OUTS + ["p_B_true", "T_P_true", "y_V_true"], start_values={"noise_seed": 11}
    )
    b = run_open_loop(
        plant, 0.3, lambda t: 0.0, outputs=OUTS + ["p_B_true", "T_P_true", "y_V_true"], start_values={"noise_seed": 11}
    )
    c = run_open_loop(
        plant, 0.3, lambda t: 0.0, outputs=OUTS + ["p_B_true", "T_P_true", "y_V_true"], start_values={"noise_seed": 12}
    )
    for n in a:
        assert np.array_equal(a[n], b[n]), n
    for n in MEASURED:
        assert not np.array_equal(a[n], c[n]), n
    for n in ("y_true", "p_A_true"):
        assert np.array_equal(a[n], c[n]), n  # noise does not act on the physics
    # noise levels: 0.075 % of 160 bar on pressures, 3 um on y, 1 um on y_V, 0.05 K

    def sd(m, t):
        return np.std(a[m] - a[t])

    assert sd("p_A", "p_A_true") == pytest.approx(7.5e-4 * 160e5, rel=0.15)
    assert sd("y", "y_true") == pytest.approx(3e-6, rel=0.15)
    assert sd("y_V", "y_V_true") == pytest.approx(1e-6, rel=0.15)
    assert sd("T_P", "T_P_true") == pytest.approx(0.05, rel=0.15)


def test_me_samples_sensors_on_time_events(plant):
    from fmpy import simulate_fmu

    r = simulate_fmu(
        str(plant.path),
        fmi_type="ModelExchange",
        stop_time=0.05,
        output_interval=1e-3,
        output=["y", "y_true"],
        start_values={"noise_seed": 3},
    )
    r = _unique_last(r)
    d = r["y"] - r["y_true"]
    assert 1e-6 < np.std(d) < 1e-5  # noisy, few micrometres
    assert len(np.unique(r["y"])) > 40  # a new sample every 1 ms


# ---------------------------------------------------------------------------
# process faults
# ---------------------------------------------------------------------------


def _pf_pair(plant, fault, mag, u, outputs, t_end=0.5, F=None, y_start=0.05, window=(0.35, 0.5)):
    kw = dict(outputs=outputs, F_of_t=F, start_values={"y_start": y_start})
    ok = run_open_loop(plant, t_end, u, **kw)
    kw["start_values"] = {
        "y_start": y_start,
        "process_fault": fault,
        "process_fault_magnitude": mag,
        "process_fault_time": 0.2,
    }
    bad = run_open_loop(plant, t_end, u, **kw)
    sel = (ok["time"] >= window[0]) & (ok["time"] <= window[1])
    before = ok["time"] < 0.2
    for n in outputs:
        assert np.array_equal(ok[n][before], bad[n][before]), n  # nothing before the onset
    return {n: np.mean(ok[n][sel]) for n in outputs}, {n: np.mean(bad[n][sel]) for n in outputs}


def test_supply_line_congestion(plant):
    """Fitting between the p_P sensor and the valve port P narrowed by 90 %: less flow to A under
    flow, lower pressure at the valve port; p_P (upstream of the restriction) sees less line drop."""
    outs = ["Q_A_true", "v_true", "p_V_true", "p_P_true", "p_S_true", "p_A_true"]
    ok, bad = _pf_pair(plant, 1, 0.9, lambda t: 0.3, outs)
    assert bad["Q_A_true"] < 0.9 * ok["Q_A_true"]
    assert bad["v_true"] < 0.9 * ok["v_true"]
    assert bad["p_V_true"] < ok["p_V_true"] - 3e5
    assert bad["p_P_true"] - bad["p_V_true"] > 3e5  # the drop is downstream of p_P
    # at rest the congestion is invisible
    ok0, bad0 = _pf_pair(plant, 1, 0.9, lambda t: 0.0, ["p_P_true", "p_A_true", "p_V_true"])
    assert abs(bad0["p_V_true"] - ok0["p_V_true"]) < 0.05e5


@pytest.mark.parametrize("direction", [1, -1], ids=["extending", "retracting"])
def test_return_line_congestion(plant, direction):
    """Return fitting narrowed by 90 %: the draining chamber's pressure rises."""
    outs = ["p_A_true", "p_B_true", "p_T_true", "v_true"]
    ok, bad = _pf_pair(plant, 2, 0.9, lambda t: 0.3 * direction, outs, y_start=0.05 if direction > 0 else 0.25)
    drain = "p_B_true" if direction > 0 else "p_A_true"
    assert bad[drain] > ok[drain] + 1.5e5
    assert bad["p_T_true"] > ok["p_T_true"] + 5e5
    assert abs(bad["v_true"]) < abs(ok["v_true"])


def test_internal_leakage_holds_position_worse_under_load(plant):
    """Valve at null, 5 kN load pushing the piston in: the leaking cylinder creeps much faster."""
    outs = ["v_true", "Q_leak_true", "G_AB_true", "y_true"]
    ok, bad = _pf_pair(
        plant, 3, 1.0, lambda t: 0.0, outs, t_end=1.0, F=lambda t: 5000.0, y_start=0.15, window=(0.5, 1.0)
    )
    assert bad["G_AB_true"] > 10 * ok["G_AB_true"]
    assert bad["Q_leak_true"] > 10 * ok["Q_leak_true"] > 0
    assert bad["v_true"] < 0 and abs(bad["v_true"]) > 3 * abs(ok["v_true"])


def test_internal_leakage_closed_loop_hold(plant, controller):
    """Closed loop holding 150 mm against a 5 kN load: larger position error with the leak."""
    errs = []
    for pf in ({}, {"process_fault": 3, "process_fault_magnitude": 1.0, "process_fault_time": 0.0}):
        p = plant.slave(name="p", y_start=0.15, **pf)
        c = controller.slave(name="c")
        e = []
        for k in range(1500):  # the loop order of servoaxis/sim/master.py
            t = k * T0
            y = p.getReal([plant.vr["y"]])[0]
            c.setReal([controller.vr["y_ref"], controller.vr["y_C"]], [0.15, y])
            c.doStep(t, T0)
            u = c.getReal([controller.vr["u"]])[0]
            p.setReal([plant.vr["u"], plant.vr["F_load"]], [u, 5000.0 if t >= 0.3 else 0.0])
            p.doStep(t, T0)
            if t >= 1.0:
                e.append(p.getReal([plant.vr["y_true"]])[0] - 0.15)
        errs.append(np.mean(np.abs(e)))
    print(f"hold error under 5 kN: {errs[0] * 1e6:.1f} um healthy, {errs[1] * 1e6:.1f} um leaking")
    assert errs[1] > 1.5 * errs[0]


# ---------------------------------------------------------------------------
# FMU state
# ---------------------------------------------------------------------------


def _run_steps(plant, s, t, n, outs):
    rows = []
    for _ in range(n):
        s.setReal([plant.vr["u"]], [_u_sine(t)])
        s.doStep(t, T0)
        t = round(t + T0, 12)
        rows.append(s.getReal([plant.vr[o] for o in outs]))
    return t, np.array(rows)


def test_get_set_and_serialize_state_roll_back_bit_identically(plant):
    outs = OUTS + ["Q_A_true", "p_V_true", "T_P_true"]
    s = plant.slave(
        name="a",
        noise_seed=5,
        fault_sensor=3,
        fault_kind=6,
        fault_magnitude=1e5,
        fault_time=0.05,
        process_fault=1,
        process_fault_magnitude=0.5,
        process_fault_time=0.15,
    )
    t, _ = _run_steps(plant, s, 0.0, 100, outs)
    state = s.getFMUstate()
    t1, first = _run_steps(plant, s, t, 150, outs)
    s.setFMUstate(state)
    t2, second = _run_steps(plant, s, t, 150, outs)
    assert t1 == t2
    assert np.array_equal(first, second)
    blob = s.serializeFMUstate(state)
    assert isinstance(blob, bytes) and len(blob) > 100
    # a fresh instance continues from the de-serialized state exactly
    other = plant.slave(name="b")
    st2 = other.deSerializeFMUstate(blob)
    other.setFMUstate(st2)
    _, third = _run_steps(plant, other, t, 150, outs)
    assert np.array_equal(first, third)
    # corrupted data is refused
    from fmpy.fmi1 import FMICallException

    bad = bytearray(blob)
    bad[-1] ^= 0xFF
    with pytest.raises(FMICallException):
        other.deSerializeFMUstate(bytes(bad))
    s.freeFMUstate(state)
    other.freeFMUstate(st2)


def test_model_exchange_state_roll_back(plant):
    import ctypes

    from fmpy.fmi2 import FMU2Model

    m = FMU2Model(guid=plant.md.guid, unzipDirectory=plant.dir, modelIdentifier="HydraulicServoAxis", instanceName="me")
    m.instantiate()
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    nx = 9
    x = (ctypes.c_double * nx)()
    dx0 = (ctypes.c_double * nx)()
    dx1 = (ctypes.c_double * nx)()
    m.getContinuousStates(x, nx)
    m.setReal([plant.vr["u"]], [0.3])
    m.getDerivatives(dx0, nx)
    state = m.getFMUstate()
    x2 = (ctypes.c_double * nx)(*[v * 1.01 for v in x])
    m.setContinuousStates(x2, nx)
    m.setReal([plant.vr["u"]], [-0.3])
    m.getDerivatives(dx1, nx)
    assert list(dx1) != list(dx0)
    m.setFMUstate(state)
    m.getDerivatives(dx1, nx)
    assert list(dx1) == list(dx0)
    m.freeFMUstate(state)
    m.terminate()
    m.freeInstance()


def test_reference_result(plant):
    """The FMU reproduces the reference result beside the model (regenerate with
    fmus/HydraulicServoAxis/make_reference.py after a change of the physics)."""
    from fmpy.util import read_csv

    here = ROOT / "fmus" / "HydraulicServoAxis"
    spec = importlib.util.spec_from_file_location("make_reference", here / "make_reference.py")
    mr = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mr)
    ref = read_csv(here / "HydraulicServoAxis_ref.csv")
    r = mr.simulate(plant.path)[:: mr.DECIMATE]
    assert len(r) == len(ref)
    np.testing.assert_allclose(r["time"], ref["time"], atol=1e-12)
    scale = {"y": 1e-3, "v": 1e-3, "p": 1e5, "T": 1.0, "Q": 1e-5}
    for name in mr.COLUMNS:
        atol = 1e-6 * scale.get(name[0], 1.0) if not name.startswith("y_V") else 1e-10
        np.testing.assert_allclose(r[name], ref[name], rtol=1e-6, atol=atol, err_msg=name)
