"""Design of the PositionController gains from the linearised plant.

The plant is ``build/fmus/HydraulicServoAxis.fmu`` itself (no second model
that could drift from it):

1. operating points at mid-stroke: the Co-Simulation FMU runs with a constant
   valve command ``u0`` until the flow transients have settled; the nine
   continuous states are read back (``p_S_true``, ``alpha_pump``, ...);
2. linearisation: the Model Exchange interface of the same FMU is evaluated at
   that state and the Jacobians ``A = df/dx``, ``B = df/du`` are taken by
   central differences (pump ripple switched off);
3. python-control: the 9-state model is discretised with a zero-order hold at
   ``T_0`` (the loop of servoaxis/sim/master.py: the command computed from the
   samples at ``t_k`` acts over ``[t_k, t_k+1)``, so ``y(t_k+1)`` is the first
   sample it moves: one sample from measurement to effect); the loop
   ``L(z) = K_p G(z)`` is analysed for gain and phase margin and the
   closed-loop bandwidth, and again with one extra sample of computation delay
   ``z^-1`` (robustness against a slower master or controller hardware);
4. ``K_p`` is the largest gain that keeps ``gm_target_dB`` of gain margin at
   the worst operating point (progressive valve: the flow gain, hence the loop
   gain, grows with the opening);
5. velocity feed-forward: from the static velocity characteristic ``v(u)``
   (steady runs of the FMU), a straight line ``u = u_overlap + K_ff v`` per
   direction over the velocity range of the reference (the intercept is the
   overlap of the spool, compensated with ``u_overlap tanh(e / e_overlap)``).

``servoaxis controller-design`` prints the design;
``servoaxis controller-design --write`` writes the gains (start values)
and the margins (description) into ``fmus/PositionController/modelDescription.xml``.
tests/test_controller.py checks that the XML holds what ``design()`` computes.
"""

from __future__ import annotations

import argparse
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..paths import FMU_DIR, model_description

PLANT_FMU = FMU_DIR / "HydraulicServoAxis.fmu"
CONTROLLER_XML = model_description("PositionController")

STATE_NAMES = ["p_S_true", "alpha_pump", "p_A_true", "p_B_true", "y_true", "v_true", "y_V_true", "v_V", "T_P_true"]
Y_INDEX = 4

T_0 = 1e-3
GM_TARGET_DB = 10.0
# operating points (valve command) at mid-stroke used for the margins:
# small and medium openings in both directions, above the Stribeck velocity range
# (below it the friction slope is negative and the open loop oscillates, see docs)
U_OPERATING = (0.1, 0.2, 0.35, -0.1, -0.2, -0.35)
# velocity range over which the feed-forward line is fitted [m/s]
V_FIT_MAX = 0.15
U_STATIC = tuple(np.round(np.concatenate([np.linspace(0.02, 0.40, 20), -np.linspace(0.02, 0.40, 20)]), 4))
E_OVERLAP = 2e-4  # [m] error over which the overlap compensation fades in (about 60 x sensor noise)


def sig(x: float, digits: int = 4) -> float:
    """Round to ``digits`` significant digits (the values that go into the XML)."""
    if x == 0 or not math.isfinite(x):
        return x
    return float(f"{x:.{digits - 1}e}")


@dataclass
class OperatingPoint:
    u0: float
    x0: np.ndarray
    A: np.ndarray
    B: np.ndarray
    K_v: float = 0.0  # static velocity gain dv/du [m/s]
    w_h: float = 0.0  # hydraulic natural frequency [rad/s]
    zeta_h: float = 0.0  # its damping ratio
    gm1: float = 0.0  # gain margin of G(z) alone (K_p = 1)
    gm_dB: float = 0.0
    pm_deg: float = 0.0
    w_c: float = 0.0  # crossover frequency [rad/s]
    bandwidth_Hz: float = 0.0
    gm_delay_dB: float = 0.0  # margins with one extra sample of delay
    pm_delay_deg: float = 0.0


@dataclass
class Design:
    K_p: float
    K_ff_ext: float
    K_ff_ret: float
    u_overlap: float
    e_overlap: float
    gm_dB: float  # worst case over the operating points
    pm_deg: float
    bandwidth_Hz: float  # closed-loop -3 dB bandwidth at the worst point
    gm_delay_dB: float = 0.0  # worst case with one extra sample of delay
    pm_delay_deg: float = 0.0
    points: list = field(default_factory=list)

    def xml_values(self) -> dict:
        return {
            "K_p": self.K_p,
            "K_ff_ext": self.K_ff_ext,
            "K_ff_ret": self.K_ff_ret,
            "u_overlap": self.u_overlap,
            "e_overlap": self.e_overlap,
        }

    def summary(self) -> str:
        return (
            f"P controller with velocity feed-forward, designed with python-control on the "
            f"plant linearised at mid-stroke (sampled at T_0 = 1 ms, ZOH): "
            f"K_p = {self.K_p:g} 1/m, K_ff_ext = {self.K_ff_ext:g} s/m, "
            f"K_ff_ret = {self.K_ff_ret:g} s/m, overlap compensation {self.u_overlap:g}; "
            f"worst-case gain margin {self.gm_dB:.1f} dB, phase margin {self.pm_deg:.1f} deg, "
            f"closed-loop bandwidth {self.bandwidth_Hz:.1f} Hz; with one extra sample of delay "
            f"{self.gm_delay_dB:.1f} dB, {self.pm_delay_deg:.1f} deg"
        )


# ---------------------------------------------------------------------------
# FMU access
# ---------------------------------------------------------------------------


class _Plant:
    def __init__(self, fmu: Path):
        from fmpy import extract, read_model_description

        self.fmu = str(fmu)
        self.md = read_model_description(self.fmu)
        self.unzip = extract(self.fmu)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    def close(self):
        import shutil

        shutil.rmtree(self.unzip, ignore_errors=True)

    def _params(self, inst, start_values):
        for name, value in start_values.items():
            if isinstance(value, int) and not isinstance(value, bool):
                inst.setInteger([self.vr[name]], [value])
            else:
                inst.setReal([self.vr[name]], [float(value)])

    def _instance(self, cls, model_identifier, name, start_values):
        """An fmpy ``cls`` (FMU2Slave or FMU2Model) instantiated, its experiment set up and its
        parameters at ``start_values`` (the pump ripple off), before initialization."""
        inst = cls(guid=self.md.guid, unzipDirectory=self.unzip, modelIdentifier=model_identifier, instanceName=name)
        inst.instantiate()
        inst.setupExperiment(startTime=0.0)
        self._params(inst, {"ripple": 0.0, **start_values})
        return inst

    def run_constant(self, u0: float, t_end: float, y_start: float, **start_values):
        """Run the CS FMU with constant u0; return the final state vector."""
        from fmpy.fmi2 import FMU2Slave

        s = self._instance(
            FMU2Slave, self.md.coSimulation.modelIdentifier, "design", {"y_start": y_start, **start_values}
        )
        s.setReal([self.vr["u"]], [u0])
        s.enterInitializationMode()
        s.exitInitializationMode()
        n = int(round(t_end / T_0))
        t = 0.0
        for _ in range(n):
            s.doStep(t, T_0)
            t += T_0
        x = np.array(s.getReal([self.vr[k] for k in STATE_NAMES]))
        s.terminate()
        s.freeInstance()
        return x

    def jacobian(self, x0: np.ndarray, u0: float, **start_values):
        """A = df/dx, B = df/du of the ME equations at (x0, u0) by central differences."""
        import ctypes

        from fmpy.fmi2 import FMU2Model

        m = self._instance(FMU2Model, self.md.modelExchange.modelIdentifier, "lin", start_values)
        m.enterInitializationMode()
        m.exitInitializationMode()
        m.newDiscreteStates()
        m.enterContinuousTimeMode()
        nx = len(STATE_NAMES)
        xb = (ctypes.c_double * nx)()
        db = (ctypes.c_double * nx)()
        nominal = np.array([1e6, 1.0, 1e6, 1e6, 0.1, 0.1, 1e-3, 0.1, 300.0])

        def f(x, u):
            m.setReal([self.vr["u"]], [u])
            xb[:] = list(x)
            m.setContinuousStates(xb, nx)
            m.getDerivatives(db, nx)
            return np.array(db[:])

        A = np.zeros((nx, nx))
        for j in range(nx):
            h = 1e-6 * nominal[j]
            e = np.zeros(nx)
            e[j] = h
            A[:, j] = (f(x0 + e, u0) - f(x0 - e, u0)) / (2 * h)
        du = 1e-4
        B = ((f(x0, u0 + du) - f(x0, u0 - du)) / (2 * du)).reshape(nx, 1)
        m.terminate()
        m.freeInstance()
        return A, B


# ---------------------------------------------------------------------------
# analysis
# ---------------------------------------------------------------------------


def _loop(A, B, extra_delay: int = 0):
    """Discrete plant u -> y: ZOH at T_0 (the command computed from y(t_k) acts
    over [t_k, t_k+1), as in servoaxis/sim/master.py), optionally with extra samples
    of computation delay."""
    import control as ct

    C = np.zeros((1, A.shape[0]))
    C[0, Y_INDEX] = 1.0
    G = ct.ss(A, B, C, np.zeros((1, 1)))
    Gd = ct.minreal(ct.ss2tf(ct.c2d(G, T_0, method="zoh")), tol=1e-9, verbose=False)
    if extra_delay:
        Gd = Gd * ct.tf([1.0], [1.0] + [0.0] * extra_delay, T_0)
    return Gd


def _bandwidth(T) -> float:
    """-3 dB bandwidth [Hz] of a discrete closed loop (first crossing)."""
    import control as ct

    w = np.logspace(-1, math.log10(math.pi / T_0 * 0.999), 4000)
    mag = np.abs(ct.frequency_response(T, w).complex).ravel()
    dc = mag[0]
    below = np.nonzero(mag < dc / math.sqrt(2.0))[0]
    return float(w[below[0]] / (2 * math.pi)) if len(below) else float(w[-1] / (2 * math.pi))


def _hydraulic_mode(A):
    """Natural frequency and damping of the dominant oscillatory mode (piston on the oil springs)."""
    ev = np.linalg.eigvals(A)
    osc = [e for e in ev if e.imag > 1.0]
    # the piston mode: the oscillatory eigenvalue below the spool's frequency band
    # with the largest participation of y and v
    vals, vecs = np.linalg.eig(A)
    best, score = None, -1.0
    for k, e in enumerate(vals):
        if e.imag <= 1.0:
            continue
        vec = vecs[:, k]
        part = abs(vec[Y_INDEX + 1]) / (
            np.linalg.norm(vec / np.array([1e6, 1, 1e6, 1e6, 0.1, 0.1, 1e-3, 0.1, 300])) + 1e-30
        )
        if part > score:
            best, score = e, part
    if best is None and osc:
        best = osc[0]
    if best is None:
        return 0.0, 1.0
    wn = abs(best)
    return float(wn), float(-best.real / wn)


def static_velocity_curve(plant: _Plant, y_mid: float, u_values=U_STATIC, start_values=None):
    """Steady piston velocity at mid-stroke for constant valve commands."""
    v = []
    for u0 in u_values:
        # start so that the piston passes mid-stroke after the transient
        x = plant.run_constant(float(u0), 0.08, y_mid, **(start_values or {}))
        v.append(x[5])
    return np.array(u_values, dtype=float), np.array(v)


def _fit_feedforward(u, v):
    """u = u_overlap + K_ff v per direction (least squares over |v| <= V_FIT_MAX)."""
    res = {}
    for name, sel in (("ext", u > 0), ("ret", u < 0)):
        uu, vv = np.abs(u[sel]), np.abs(v[sel])
        keep = (vv <= V_FIT_MAX) & (vv > 1e-3)
        k, c = np.polyfit(vv[keep], uu[keep], 1)
        res[name] = (float(k), float(c))
    return res


def _margin(L):
    """(gm, pm, w_pc, w_gc) as python-control's ``margin``, with gm the *upper* gain margin: the
    smallest gm > 1 over the phase crossings, at its frequency w_pc, and the smallest phase margin
    at its w_gc. Near-integrating loops (the spool just beyond its overlap, u0 = +-0.1) have their
    phase wander about -180 deg at 1e-4 ... 1e-3 rad/s where |L| is ~50-100: python-control's
    minimum over all crossings then returned gm = 0.011-0.020 (a bound on a gain *reduction*) and
    the design a K_p of 0.0034 instead of 127 (a fresh checkout on 2026-12-17, where the same code
    had passed before: the spurious crossings depend on the last bits of the linearisation)."""
    import control as ct

    with warnings.catch_warnings():
        # python-control falls back to its frequency-response method for these
        # high-order discrete loops and says so; the result is what we want
        warnings.simplefilter("ignore", UserWarning)
        gm, pm, _, w_pc, w_gc, _ = ct.stability_margins(L, returnall=True)
    upper = [(float(g), float(w)) for g, w in zip(np.atleast_1d(gm), np.atleast_1d(w_pc)) if g > 1.0]
    g_up, w_up = min(upper) if upper else (math.inf, math.nan)
    pms = list(zip(np.atleast_1d(pm), np.atleast_1d(w_gc)))
    p_min, w_min = min(pms) if pms else (math.inf, math.nan)
    return g_up, float(p_min), w_up, float(w_min)


def design(plant_fmu: Path = PLANT_FMU, gm_target_dB: float = GM_TARGET_DB, start_values=None) -> Design:
    """The gains for the plant FMU with the parameters ``start_values`` (default: its own)."""
    import control as ct

    plant = _Plant(Path(plant_fmu))
    sv = dict(start_values or {})
    try:
        stroke = float(sv.get("stroke", next(v.start for v in plant.md.modelVariables if v.name == "stroke")))
        y_mid = 0.5 * stroke
        points = []
        for u0 in U_OPERATING:
            x0 = plant.run_constant(u0, 0.1, y_mid, **sv)
            x0[Y_INDEX] = y_mid  # evaluate the linearisation exactly at mid-stroke
            A, B = plant.jacobian(x0, u0, **sv)
            op = OperatingPoint(u0=u0, x0=x0, A=A, B=B)
            L = _loop(A, B)
            gm1, _, _, _ = _margin(L)
            op.gm1 = float(gm1)
            op.w_h, op.zeta_h = _hydraulic_mode(A)
            # static velocity gain: v / u of the continuous model with y removed
            # (integrator): K_v = d v / d u at steady state of the other states
            keep = [i for i in range(A.shape[0]) if i != Y_INDEX]
            Ar, Br = A[np.ix_(keep, keep)], B[keep]
            xs = -np.linalg.solve(Ar, Br)
            op.K_v = float(xs[keep.index(Y_INDEX + 1), 0])
            points.append(op)
        gm1_worst = min(op.gm1 for op in points)
        K_p = sig(gm1_worst / 10 ** (gm_target_dB / 20.0), 3)
        for op in points:
            L = K_p * _loop(op.A, op.B)
            gm, pm, wcg, wcp = _margin(L)
            op.gm_dB = float(20 * math.log10(gm))
            op.pm_deg = float(pm)
            op.w_c = float(wcp)
            op.bandwidth_Hz = _bandwidth(ct.feedback(L, 1))
            gm, pm, _, _ = _margin(K_p * _loop(op.A, op.B, extra_delay=1))
            op.gm_delay_dB = float(20 * math.log10(gm))
            op.pm_delay_deg = float(pm)
        worst = min(points, key=lambda op: op.gm_dB)
        u_s, v_s = static_velocity_curve(plant, y_mid, start_values=sv)
        ff = _fit_feedforward(u_s, v_s)
        u_ov = sig(0.5 * (ff["ext"][1] + ff["ret"][1]), 3)
        d = Design(
            K_p=K_p,
            K_ff_ext=sig(ff["ext"][0]),
            K_ff_ret=sig(ff["ret"][0]),
            u_overlap=max(u_ov, 0.0),
            e_overlap=E_OVERLAP,
            gm_dB=round(worst.gm_dB, 1),
            pm_deg=round(min(op.pm_deg for op in points), 1),
            bandwidth_Hz=round(min(op.bandwidth_Hz for op in points), 1),
            gm_delay_dB=round(min(op.gm_delay_dB for op in points), 1),
            pm_delay_deg=round(min(op.pm_delay_deg for op in points), 1),
            points=points,
        )
        d.static_curve = (u_s, v_s)
        return d
    finally:
        plant.close()


# ---------------------------------------------------------------------------
# the modelDescription
# ---------------------------------------------------------------------------


def read_xml_values(path: Path = CONTROLLER_XML) -> dict:
    from xml.etree import ElementTree as ET

    root = ET.parse(path).getroot()
    out = {"description": root.get("description")}
    for sv in root.iter("ScalarVariable"):
        real = sv.find("Real")
        if real is not None and real.get("start") is not None:
            out[sv.get("name")] = float(real.get("start"))
    return out


def write_xml(d: Design, path: Path = CONTROLLER_XML) -> None:
    text = path.read_text(encoding="utf-8")
    for name, value in d.xml_values().items():
        pattern = re.compile(r'(<ScalarVariable name="' + name + r'"[^>]*>\s*<Real[^>]*?start=")[^"]*(")')
        text, n = pattern.subn(lambda m, v=value: m.group(1) + repr(float(v)) + m.group(2), text)
        if n != 1:
            raise ValueError(f"start value of {name} not found in {path}")
    text, n = re.subn(
        r'(<fmiModelDescription[^>]*?description=")[^"]*(")',
        lambda m: m.group(1) + d.summary() + m.group(2),
        text,
        count=1,
        flags=re.S,
    )
    if n != 1:
        raise ValueError("description attribute not found")
    path.write_text(text, encoding="utf-8")


def report(d: Design) -> str:
    lines = [
        d.summary(),
        "",
        "operating points at mid-stroke (linearised FMU, K_p applied):",
        f"{'u0':>6} {'K_v [m/s]':>10} {'f_h [Hz]':>9} {'zeta_h':>7} {'GM [dB]':>8} {'PM [deg]':>9} "
        f"{'f_c [Hz]':>9} {'BW [Hz]':>8} {'GM+1 [dB]':>10} {'PM+1 [deg]':>11}",
    ]
    for op in d.points:
        lines.append(
            f"{op.u0:6.2f} {op.K_v:10.4f} {op.w_h / 2 / math.pi:9.1f} {op.zeta_h:7.3f} "
            f"{op.gm_dB:8.1f} {op.pm_deg:9.1f} {op.w_c / 2 / math.pi:9.2f} {op.bandwidth_Hz:8.1f} "
            f"{op.gm_delay_dB:10.1f} {op.pm_delay_deg:11.1f}"
        )
    return "\n".join(lines)


def add_arguments(ap):
    """The options of ``servoaxis controller-design``."""
    ap.add_argument("--plant", default=str(PLANT_FMU), help="plant FMU (default build/fmus/HydraulicServoAxis.fmu)")
    ap.add_argument(
        "--write", action="store_true", help="write gains and margins into fmus/PositionController/modelDescription.xml"
    )


def main(argv=None):
    ap = argparse.ArgumentParser(prog="servoaxis controller-design", description="design the PositionController gains")
    add_arguments(ap)
    run(ap.parse_args(argv))


def run(args):
    """Design the gains on the linearised plant, print the margins, optionally write them."""
    d = design(Path(args.plant))
    print(report(d))
    if args.write:
        write_xml(d)
        print(f"written to {CONTROLLER_XML}")


if __name__ == "__main__":
    main()
