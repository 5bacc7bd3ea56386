"""Tests of PositionController.fmu and of its design (servoaxis/design/controller_design.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from servoaxis import paths

ROOT = paths.ROOT
FMU_DIR = ROOT / "build" / "fmus"
T0 = 1e-3


@pytest.fixture(scope="module")
def ctrl(controller):
    return controller


def closed_loop(plant, ctrl, y_ref, t_end, plant_start=None, F_load=None):
    """Plant and controller at 1 ms in the order of servoaxis/sim/master.py: the
    controller samples y_ref(t_k) and the plant's measured y(t_k) in its
    fmi2DoStep(t_k), the command acts on the plant over [t_k, t_k+1) (one sample
    from measurement to effect)."""
    p = plant.slave("plant", **(plant_start or {}))
    c = ctrl.slave("ctrl")
    n = int(round(t_end / T0))
    out = np.empty((n, 4))
    for k in range(n):
        t = k * T0
        y = p.getReal([plant.vr["y"]])[0]
        c.setReal([ctrl.vr["y_ref"], ctrl.vr["y_C"]], [y_ref(t), y])
        c.doStep(t, T0)
        u = c.getReal([ctrl.vr["u"]])[0]
        p.setReal([plant.vr["u"], plant.vr["F_load"]], [u, F_load(t) if F_load else 0.0])
        p.doStep(t, T0)
        out[k] = (t + T0, p.getReal([plant.vr["y_true"]])[0], y_ref(t + T0), u)
    for s in (p, c):
        s.terminate()
        s.freeInstance()
    return out


def test_validate_and_interface(ctrl):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(ctrl.path)) == []
    md = ctrl.md
    assert md.coSimulation.modelIdentifier == "PositionController"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert ctrl.var["y_ref"].causality == "input" and ctrl.var["y_ref"].unit == "m"
    assert ctrl.var["y_C"].causality == "input" and ctrl.var["y_C"].unit == "m"
    assert ctrl.var["u"].causality == "output" and ctrl.var["u"].unit == "1"
    assert "gain margin" in md.description and "phase margin" in md.description
    assert "bandwidth" in md.description


def _same_last_digit(a: float, b: float, digits: int) -> bool:
    """a and b agree to ``digits`` significant digits (one unit of the last digit allowed)."""
    if b == 0:
        return a == 0
    unit = 10 ** (math.floor(math.log10(abs(b))) - (digits - 1))
    return abs(a - b) <= 1.01 * unit


def test_xml_holds_the_designed_gains_and_margins(fmu_paths):
    from servoaxis.design import controller_design as cd

    d = cd.design(fmu_paths["HydraulicServoAxis"])
    xml = cd.read_xml_values()
    assert _same_last_digit(xml["K_p"], d.K_p, 3), (xml["K_p"], d.K_p)
    for name in ("K_ff_ext", "K_ff_ret"):
        assert _same_last_digit(xml[name], getattr(d, name), 4), (name, xml[name], getattr(d, name))
    assert _same_last_digit(xml["u_overlap"], d.u_overlap, 3)
    assert xml["e_overlap"] == d.e_overlap
    desc = xml["description"]
    for text in (
        f"gain margin {d.gm_dB:.1f} dB",
        f"phase margin {d.pm_deg:.1f} deg",
        f"bandwidth {d.bandwidth_Hz:.1f} Hz",
    ):
        assert text in desc, text
    # the design itself: the margins a servo engineer asks for
    assert d.gm_dB >= cd.GM_TARGET_DB - 0.5
    assert d.pm_deg >= 45.0
    assert d.bandwidth_Hz > 3.0
    for op in d.points:
        assert 60 < op.w_h / (2 * math.pi) < 150  # hydraulic natural frequency, about 90-100 Hz
        assert 0 < op.zeta_h < 0.5


def test_binary_uses_the_xml_gains(ctrl):
    c = ctrl.slave("gains")
    for name in ("K_p", "K_ff_ext", "K_ff_ret", "u_overlap", "e_overlap"):
        assert c.getReal([ctrl.vr[name]])[0] == float(ctrl.var[name].start), name
    c.freeInstance()


def test_control_law_sampling_saturation_nan(ctrl):
    c = ctrl.slave("law")
    vr = ctrl.vr
    kp = float(ctrl.var["K_p"].start)
    u_ov = float(ctrl.var["u_overlap"].start)
    e_ov = float(ctrl.var["e_overlap"].start)

    def u_of():
        return c.getReal([vr["u"]])[0]

    e = 1e-4
    c.setReal([vr["y_ref"], vr["y_C"]], [0.15, 0.15 - e])
    assert u_of() == 0.0  # held until the next sample
    c.doStep(0.0, T0)  # first sample: v_ref = 0
    assert u_of() == pytest.approx(kp * e + u_ov * math.tanh(e / e_ov), rel=1e-9)
    assert c.getReal([vr["v_ref"]])[0] == 0.0
    # feed-forward: reference moving at 0.1 m/s, no error
    c.setReal([vr["y_ref"], vr["y_C"]], [0.15 + 1e-4, 0.15 + 1e-4])
    c.doStep(T0, T0)
    assert c.getReal([vr["v_ref"]])[0] == pytest.approx(0.1)
    assert u_of() == pytest.approx(0.1 * float(ctrl.var["K_ff_ext"].start))
    c.setReal([vr["y_ref"], vr["y_C"]], [0.15, 0.15])
    c.doStep(2 * T0, T0)
    assert u_of() == pytest.approx(-0.1 * float(ctrl.var["K_ff_ret"].start))
    # saturation and NaN
    c.setReal([vr["y_ref"], vr["y_C"]], [0.15, 0.0])
    c.doStep(3 * T0, T0)
    assert u_of() == 1.0
    c.setReal([vr["y_ref"], vr["y_C"]], [0.15, 0.3])
    c.doStep(4 * T0, T0)
    assert u_of() == -1.0
    c.setReal([vr["y_C"]], [float("nan")])
    c.doStep(5 * T0, T0)
    assert u_of() == 0.0
    c.freeInstance()


def test_closed_loop_follows_sine(plant, ctrl):
    """0.5 Hz sine over a quarter of the stroke (75 mm peak to peak) around mid-stroke."""

    def y_ref(t):
        return 0.15 + 0.0375 * math.sin(2 * math.pi * 0.5 * t)

    r = closed_loop(plant, ctrl, y_ref, 6.0, plant_start={"y_start": 0.15})
    sel = r[:, 0] > 1.0
    e = r[sel, 1] - r[sel, 2]
    rms = float(np.sqrt(np.mean(e**2)))
    print(
        f"closed loop 0.5 Hz sine: RMS error {rms * 1e3:.3f} mm, max {np.max(np.abs(e)) * 1e3:.3f} mm, "
        f"max |u| {np.max(np.abs(r[sel, 3])):.2f}"
    )
    assert rms < 0.5e-3
    assert np.max(np.abs(r[sel, 3])) < 1.0  # never saturates


def test_closed_loop_step_settles(plant, ctrl):
    r = closed_loop(plant, ctrl, lambda t: 0.15 if t < 0.2 else 0.20, 1.0, plant_start={"y_start": 0.15})
    after = r[:, 0] > 0.6
    assert np.max(np.abs(r[after, 1] - 0.20)) < 0.3e-3
    overshoot = np.max(r[:, 1]) - 0.20
    assert overshoot < 2e-3
