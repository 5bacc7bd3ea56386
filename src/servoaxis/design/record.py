"""``servoaxis record``: run a plant FMU in closed loop and write a recording to commission from.

Any Co-Simulation plant FMU with the contract's variable names (inputs ``u``
and optionally ``F_load``; outputs ``p_S p_P p_A p_B T_P y_V y``; INTERFACE.md)
runs in closed loop with the project's PositionController, which is fed the
raw ``y`` (no FaultManager). The excitation is a trajectory kind of
:mod:`servoaxis.sim.trajectories`, or by default the *commissioning program*
(:func:`commissioning_program`, docs/commissioning.md): a multisine through
the stroke, constant-speed moves at several speeds both ways, motion and
standstill under load steps, and fast moves; 91-99 s per start temperature.
The recording holds ``time``, the seven sensors, ``u`` and ``F_load``.
"""

import argparse
from pathlib import Path

from ..paths import FMU_DIR
from . import recording

#: the program's share of the stroke and its load as a fraction of p_S A_A (docs/commissioning.md)
LOAD_FRACTION = 0.4
#: [m/s] the slow constant-speed moves early in the program (the spool just beyond its overlap)
SLOW_SPEEDS = (0.003, 0.012)
#: [m/s] constant-speed moves appended at the program's end, through the first regime's edge (10 % of
#: y_V_max). Each regime of the spool opening needs held-out long windows of steady one-way travel at
#: its smallest openings, where the valve model's relative error is largest (an overlap fitted a few
#: um off is a larger share of a small opening). With 3 and 12 mm/s alone (the program of the shipped
#: recordings) a variant's spool sat just below that edge, and a steady 20 mm/s retraction, just above
#: it, false-alarmed at a recorded temperature (docs/results/commissioning.md). Appended, not put
#: beside the others: inserted there the move shifted every later segment against the 3-s fit and
#: held-out chunks, and thresholds that rest on the largest held-out residuals moved with it (a fresh
#: set of variants then had a false alarm the old program did not give).
EDGE_SPEEDS = (0.024,)
#: [m] each slow move goes out and back over at most 0.1 x the stroke, 2.5 s x its speed (a 5-s move)
#: and this, which keeps a recording under 100 s (3 temperatures in 5 minutes)
SLOW_AMPLITUDE_MAX = 0.042


def _slow_move(v, stroke):
    """Out and back at the constant speed ``v`` about mid-stroke, with half-second dwells."""
    amp = min(0.1 * stroke, 2.5 * v, SLOW_AMPLITUDE_MAX)
    move = 2.0 * amp / v
    return {
        "kind": "trapezoid",
        "offset": 0.5 * stroke,
        "amplitude": amp,
        "speed": v,
        "dwell": 0.5,
        "start": 0.0,
        "duration": 2.0 * (move + 0.5),
    }


def commissioning_program(stroke=0.3, seed=0, load=0.0, slow_speeds=SLOW_SPEEDS, edge_speeds=EDGE_SPEEDS):
    """(trajectory, load, duration) of the standard recording for one start temperature (91-99 s).

    ``load``: the largest load force [N] to apply (0: none; the axis's own loads are better:
    record what it meets in operation). Segments, each exciting what the model must cover:
    a multisine over most of the stroke (the valve curve, both directions, every speed), slow
    constant-speed moves (the spool just beyond its overlap), point-to-point steps (the valve
    thrown open from rest), motion and standstill under load steps (chamber pressures far from
    the unloaded ones), fast moves into saturation, and constant-speed moves through the first
    opening regime's edge (``edge_speeds``)."""
    mid = 0.5 * stroke
    speeds = [_slow_move(v, stroke) for v in slow_speeds]
    traj = [
        {
            "kind": "multisine",
            "offset": mid,
            "amplitude": 0.3 * stroke,
            "frequencies": [0.13, 0.31, 0.57, 1.1],
            "seed": seed,
            "duration": 18.0,
        },
        *speeds,
        {
            "kind": "steps",
            "levels": [mid + f * stroke for f in (0.1, -0.1, 0.2, -0.2, 0.05, -0.15)],
            "period": 1.2,
            "duration": 7.2,
        },
        {
            "kind": "multisine",
            "offset": mid,
            "amplitude": 0.2 * stroke,
            "frequencies": [0.2, 0.45, 0.9, 1.7],
            "seed": seed + 100,
            "duration": 16.0,
        },
        {"kind": "constant", "offset": mid, "duration": 8.0},
        {
            "kind": "multisine",
            "offset": mid,
            "amplitude": 0.15 * stroke,
            "frequencies": [0.5, 1.1, 1.7, 2.3],
            "seed": seed + 200,
            "duration": 8.0,
        },
        {"kind": "sine", "offset": mid, "amplitude": 0.2 * stroke, "frequency": 1.0, "duration": 6.0},
        {"kind": "sine", "offset": mid, "amplitude": 0.05 * stroke, "frequency": 3.0, "duration": 6.0},
        *(_slow_move(v, stroke) for v in edge_speeds),
    ]
    t_before = 18.0 + sum(s["duration"] for s in speeds) + 7.2
    loads = [
        {"kind": "constant", "force": 0.0, "duration": t_before},
        {
            "kind": "steps",
            "levels": [0.0, load, -load, 0.5 * load, -0.5 * load],
            "period": 1.6,
            "start": 0.0,
            "duration": 16.0,
        },
        {"kind": "steps", "levels": [0.0, load, -load, 0.0], "period": 2.0, "start": 0.0, "duration": 8.0},
        {"kind": "constant", "force": 0.0, "duration": 20.0},
    ]
    duration = sum(s["duration"] for s in traj)
    return (
        {"kind": "sequence", "segments": traj, "blend": 1.0},
        {"kind": "sequence", "segments": loads} if load else None,
        duration,
    )


def _start_values(plant_fmu):
    from fmpy import read_model_description

    md = read_model_description(str(plant_fmu))
    return {v.name: v.start for v in md.modelVariables if v.start is not None}, {
        v.name for v in md.modelVariables if v.causality == "input"
    }


def _float(params, starts, name):
    v = params.get(name, starts.get(name))
    return None if v is None else float(v)


def record(
    plant_fmu,
    out,
    trajectory=None,
    stop_time=None,
    T_start=None,
    params=None,
    controller=None,
    seed=0,
    load_fraction=LOAD_FRACTION,
    design_controller=False,
    slow_speeds=SLOW_SPEEDS,
    edge_speeds=EDGE_SPEEDS,
):
    """Run the closed loop and write the recording ``out`` (CSV or Parquet); returns its path."""
    from ..sim.master import Scenario, simulate

    plant_fmu = Path(plant_fmu)
    params = dict(params or {})
    if T_start is not None:
        params["T_P_start"] = float(T_start)
    params.setdefault("noise_seed", 1000 + seed)
    starts, inputs = _start_values(plant_fmu)
    stroke = _float(params, starts, "stroke") or 0.3
    load = None
    if trajectory in (None, "commissioning"):
        force = 0.0
        d, p = _float(params, starts, "d_piston"), _float(params, starts, "p_S_set")
        if load_fraction and "F_load" in inputs and d and p:
            force = load_fraction * p * 3.141592653589793 / 4.0 * d * d
        trajectory, load, duration = commissioning_program(stroke, seed, force, slow_speeds, edge_speeds)
        stop_time = stop_time or duration
    elif isinstance(trajectory, str):
        trajectory = {"kind": trajectory, **({} if trajectory in ("steps", "sequence") else {"offset": 0.5 * stroke})}
    ctrl = dict(controller or {})
    if design_controller:
        from .controller_design import design

        ctrl = {**design(plant_fmu, start_values=params).xml_values(), **ctrl}
    sc = Scenario(
        name=Path(out).stem,
        stop_time=float(stop_time or 60.0),
        trajectory=trajectory,
        plant=params,
        controller=ctrl,
        use_fault_manager="none",
        load=load,
    )
    result = simulate(sc, fmu_dir=FMU_DIR, plant_fmu=plant_fmu)
    return recording.write(out, result)


def _pairs(items, what):
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--{what} {item!r}: give NAME=VALUE")
        v = value.strip()
        try:
            out[name.strip()] = int(v) if v.lstrip("+-").isdigit() else float(v)
        except ValueError:
            out[name.strip()] = v
    return out


def _speeds(text):
    if text.strip().lower() == "none":
        return ()
    try:
        speeds = tuple(1e-3 * float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give speeds in mm/s, e.g. 3,12,24") from None
    if not speeds or min(speeds) <= 0.0:
        raise argparse.ArgumentTypeError(f"{text!r}: every speed must be positive")
    return speeds


def _speeds_option(ap, flag, default, what, why):
    """A ``--...-speeds`` option of the program's constant-speed moves (mm/s on the command line)."""
    ap.add_argument(
        flag,
        type=_speeds,
        default=default,
        metavar="MM_S,...",
        help=f"{what} in mm/s (default {','.join(f'{1e3 * v:g}' for v in default)}): {why}",
    )


def add_arguments(ap):
    """The options of ``servoaxis record``."""
    ap.add_argument(
        "plant", help="the plant FMU (Co-Simulation; inputs u [, F_load], outputs p_S p_P p_A p_B T_P y_V y)"
    )
    ap.add_argument("--out", required=True, help="the recording to write (.csv or .parquet)")
    ap.add_argument(
        "--trajectory",
        default="commissioning",
        help="'commissioning' (the standard program, default) or a trajectory kind: "
        "sine, triangle, steps, multisine, trapezoid, ramp, constant",
    )
    ap.add_argument("--stop-time", type=float, help="seconds to record (default: the program's length, else 60)")
    ap.add_argument("--T-start", type=float, help="fluid temperature at the start [K] (plant parameter T_P_start)")
    ap.add_argument("--param", action="append", metavar="NAME=VALUE", help="a plant parameter (repeatable)")
    ap.add_argument(
        "--controller-param",
        action="append",
        metavar="NAME=VALUE",
        help="a PositionController parameter (repeatable), e.g. K_p=100",
    )
    ap.add_argument(
        "--design-controller",
        action="store_true",
        help="design the controller's gains for this plant first (needs the project's plant "
        "interface with Model Exchange)",
    )
    ap.add_argument("--seed", type=int, default=0, help="seed of the program's multisines and of the noise")
    _speeds_option(
        ap,
        "--slow-speeds",
        SLOW_SPEEDS,
        "speeds of the program's slow constant-speed moves",
        "the spool just beyond its overlap",
    )
    _speeds_option(
        ap,
        "--edge-speeds",
        EDGE_SPEEDS,
        "constant-speed moves at the program's end",
        "'none' for none; the spool through about a tenth of its travel",
    )
    ap.add_argument(
        "--load-fraction",
        type=float,
        default=LOAD_FRACTION,
        help="load steps of the program as a fraction of p_S A_A (needs F_load; 0: none)",
    )


def run(a):
    path = record(
        a.plant,
        a.out,
        a.trajectory,
        a.stop_time,
        a.T_start,
        _pairs(a.param, "param"),
        _pairs(a.controller_param, "controller-param"),
        a.seed,
        a.load_fraction,
        a.design_controller,
        a.slow_speeds,
        a.edge_speeds,
    )
    rec = recording.read(path)
    print(f"{path}: {rec.duration:.1f} s, T_P {rec['T_P'].min() - 273.15:.1f} .. {rec['T_P'].max() - 273.15:.1f} degC")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="servoaxis record", description=__doc__.splitlines()[0])
    add_arguments(ap)
    run(ap.parse_args(argv))
