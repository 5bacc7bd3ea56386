"""Commissioning of the FaultManager: parity parameters and thresholds from fault-free runs.

The paper (section 2): "For the parity equation itself, different sets of
system parameters for different fluid temperatures have been determined by
measurements at the time of the initiation of the hydraulic servo axis."

This runs the plant FMU fault-free in closed loop at several fluid start
temperatures (default 20/30/40/50/60 degC), and for each temperature fits the
14 parameters of each of the five parity equations (faultmanager.parity)
by linear least squares (scipy.linalg.lstsq on column-scaled regressors) to
the windowed output error the FaultManager evaluates on line:

    y(k) - y(k-W) = sum_{m=k-W+1}^{k} R_i(m) . theta_i

Thresholds: the residuals of the finished parameter sets (interpolated in
T_P exactly as the core does) are evaluated on *validation* runs (other
trajectories and noise seeds than the fitting runs, at the commissioning
temperatures and in between). The threshold is adaptive, thr_i = c0_i + c1_i
D with D the distance the model travelled in the window: (c0_i, c1_i) is
the least line (linear programme) lying above every fault-free |r_i|,
times the margin Params.threshold_margin = 1.5. Nothing is tuned to a test.

Writes src/faultmanager/data/commissioning.json (or --out).

    servoaxis commission-sim [--out FILE] [--temperatures 20 30 40 50 60] [--quick]
"""
import argparse
import datetime
import json
import math
import shutil
import time
from pathlib import Path

import numpy as np

from faultmanager.classes import SENSORS
from faultmanager.params import DATA_DIR, Params
from faultmanager.parity import N_RES, N_THETA, ParityBank, ParitySet, regressors, window_sums

from ..paths import FMU_DIR

#: fitting trajectories (persistently exciting, both directions, small and large speeds)
FIT_TRAJECTORIES = [
    {"kind": "multisine", "offset": 0.15, "amplitude": 0.09, "frequencies": [0.13, 0.31, 0.57, 1.1], "seed": 1},
    {"kind": "triangle", "offset": 0.15, "amplitude": 0.08, "frequency": 0.4},
    {"kind": "multisine", "offset": 0.15, "amplitude": 0.05, "frequencies": [0.23, 0.71, 1.7, 2.9], "seed": 2},
    {"kind": "steps", "levels": [0.10, 0.20, 0.15, 0.05, 0.25, 0.12], "period": 1.5},
    {"kind": "multisine", "offset": 0.15, "amplitude": 0.08, "frequencies": [0.19, 0.43, 0.67, 1.4], "seed": 3},
]
#: validation trajectories (thresholds): other shapes, seeds and amplitudes
VAL_TRAJECTORIES = [
    {"kind": "sine", "offset": 0.15, "amplitude": 0.0375, "frequency": 0.5},
    {"kind": "multisine", "offset": 0.15, "amplitude": 0.08, "frequencies": [0.17, 0.41, 0.83, 1.3], "seed": 7},
    {"kind": "triangle", "offset": 0.15, "amplitude": 0.1, "frequency": 0.25},
    {"kind": "steps", "levels": [0.08, 0.22, 0.15, 0.27, 0.05], "period": 2.0},
    {"kind": "multisine", "offset": 0.15, "amplitude": 0.08, "frequencies": [0.15, 0.35, 0.65, 1.25], "seed": 9},
]


def celsius(T):
    return T + 273.15


# ---------------------------------------------------------------------------
# closed-loop simulation (servoaxis.sim.master when the controller FMU exists)
# ---------------------------------------------------------------------------

def simulate(trajectory, stop_time, plant=None, fmu_dir=None, record=None):
    """Fault-free closed loop without the FaultManager; returns a structured array."""
    fmu_dir = Path(fmu_dir or FMU_DIR)
    plant = dict(plant or {})
    if (fmu_dir / "PositionController.fmu").exists():
        from ..sim.master import Scenario
        from ..sim.master import simulate as master_simulate

        sc = Scenario(name="commission", stop_time=stop_time, trajectory=dict(trajectory), plant=plant,
                      use_fault_manager="none")
        return master_simulate(sc, fmu_dir=fmu_dir, record=record)
    return _simulate_p_loop(trajectory, stop_time, plant, fmu_dir)


def _simulate_p_loop(trajectory, stop_time, plant, fmu_dir, K=40.0, T_0=1e-3):
    """Minimal loop: the plant FMU and a P controller u = K (y_ref - y) in Python."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from ..sim import trajectories

    path = str(Path(fmu_dir) / "HydraulicServoAxis.fmu")
    md = read_model_description(path)
    unzip = extract(path)
    vr = {v.name: v for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="plant")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for k, v in plant.items():
        var = vr[k]
        if var.type == "Real":
            fmu.setReal([var.valueReference], [float(v)])
        else:
            fmu.setInteger([var.valueReference], [int(v)])
    fmu.exitInitializationMode()
    outs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    out_vr = [vr[n].valueReference for n in outs]
    n = int(round(stop_time / T_0)) + 1
    t = np.arange(n) * T_0
    y_ref = trajectories.make(trajectory, t)
    data = np.empty((n, len(outs) + 2))
    yi = outs.index("y")
    for k in range(n):
        vals = fmu.getReal(out_vr)
        data[k, 2:] = vals
        y = vals[yi]
        u = K * (y_ref[k] - y) if math.isfinite(y) else 0.0
        u = max(-1.0, min(1.0, u))
        data[k, 0], data[k, 1] = t[k], u
        fmu.setReal([vr["u"].valueReference], [u])
        if k < n - 1:
            fmu.doStep(currentCommunicationPoint=t[k], communicationStepSize=T_0)
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzip, ignore_errors=True)
    res = np.empty(n, dtype=[(nm, "f8") for nm in ["time", "u"] + outs])
    for j, nm in enumerate(["time", "u"] + outs):
        res[nm] = data[:, j]
    return res


# ---------------------------------------------------------------------------
# fitting and evaluation
# ---------------------------------------------------------------------------

def run_regression(res, params, x0=0.0):
    """Window-summed regressors and targets of one run: (Rw[N,5,14], target[N])."""
    y = np.asarray(res["y"], float)
    R = regressors(res["y_V"], res["p_S"], res["p_P"], res["p_A"], res["p_B"], y, params, x0)
    W = params.W
    Rw = window_sums(R, W)
    y_back = np.concatenate([np.full(W, y[0]), y[:-W]])
    return Rw, y - y_back


def fit_overlap(runs, params, bounds=(0.0, 60e-6)):
    """The spool overlap x0 that minimises the parity fit (scipy minimize_scalar, bounded)."""
    from scipy.optimize import minimize_scalar

    def cost(x0):
        return float(np.sum(fit_theta(runs, params, x0)[1]))

    res = minimize_scalar(cost, bounds=bounds, method="bounded", options={"xatol": 0.5e-6})
    return float(res.x)


def fit_theta(runs, params, x0=0.0):
    """Least-squares parity parameters (5 x 14) from a list of runs at one temperature."""
    from scipy.linalg import lstsq

    parts = [run_regression(r, params, x0) for r in runs]
    Rw = np.concatenate([p[0][params.W:] for p in parts])
    tgt = np.concatenate([p[1][params.W:] for p in parts])
    thetas = []
    rms = []
    for i in range(N_RES):
        X = Rw[:, i, :]
        scale = np.sqrt(np.mean(X * X, axis=0))
        used = scale > 0
        th = np.zeros(N_THETA)
        sol, *_ = lstsq(X[:, used] / scale[used], tgt)
        th[used] = sol / scale[used]
        thetas.append(th.tolist())
        rms.append(float(np.sqrt(np.mean((tgt - X @ th) ** 2))))
    return thetas, rms


def residuals_core(res, temperatures, thetas, params, with_travel=False, x0=0.0, with_long=False):
    """The five residuals of the core's hot path (ParityBank) on a recorded run, shape (N, 5);
    with_travel: also D(k), the model's travel in the window (adaptive thresholds);
    with_long: also the long window's residuals (N, 5) and travel D_L(k) (Params.W_long)."""
    bank = ParityBank(params, ParitySet(temperatures, thetas), overlap=x0)
    cols = [np.asarray(res[s], float).tolist() for s in SENSORS]
    n = len(cols[0])
    out = np.empty((n, N_RES))
    D = np.empty(n)
    outL = np.zeros((n, N_RES))
    DL = np.zeros(n)
    step = bank.step
    for k, vals in enumerate(zip(*cols)):
        out[k] = step(*vals)
        D[k] = bank.D
        if with_long:
            outL[k] = bank.rL
            DL[k] = bank.DL
    if with_long:
        return out, D, outL, DL
    return (out, D) if with_travel else out


LONG_RULE = ("long window: r_L,i = y(k) - [y(k - W_long) + sum of the model's increments over the last "
             "W_long samples]; thr_L,i = long_thresholds[i] + long_threshold_slopes[i] * D_L, spread bound "
             "long_spread_threshold + long_spread_slope * D_L; margin times the least line above the "
             "fault-free |r_L,i| (spread) of the validation runs, each from t_startup + (W_long - W) T_0 on "
             "(the core evaluates the long window only once it no longer reaches into the start transient)")


def long_start(params):
    """First sample at which the core evaluates the long window."""
    return int(round(params.t_startup / params.T_0)) + max(0, int(params.W_long) - int(params.W))


def long_envelopes(runs_rL, runs_DL, params, margin):
    """Thresholds and spread bound of the long window (dict of commissioning-file entries)."""
    n0 = long_start(params)
    r = np.concatenate([np.abs(np.asarray(x)[n0:]) for x in runs_rL])
    s = np.concatenate([np.ptp(np.asarray(x)[n0:], axis=1) for x in runs_rL])
    D = np.concatenate([np.asarray(d)[n0:] for d in runs_DL])
    env = [envelope(r[:, i], D) for i in range(N_RES)]
    sc0, sc1 = envelope(s, D)
    return {
        "W_long": int(params.W_long),
        "long_thresholds": [margin * c0 for c0, _ in env],
        "long_threshold_slopes": [margin * c1 for _, c1 in env],
        "long_spread_threshold": margin * sc0,
        "long_spread_slope": margin * sc1,
        "long_fault_free_max_abs_r": np.max(r, axis=0).tolist(),
        "long_rule": LONG_RULE,
    }


def add_long(path=None, params=None, fmu_dir=None, verbose=True):
    """Add the long window's thresholds and spread bound to an existing commissioning file:
    re-simulates its validation runs (recorded in "runs") with its parameter sets (deterministic:
    the same result as a full commission())."""
    params = params or Params()
    path = Path(path or DATA_DIR / "commissioning.json")
    data = json.loads(path.read_text())
    rLs, DLs = [], []
    for run in data["runs"]:
        if run["use"] != "validation":
            continue
        res = simulate(run["trajectory"], run["stop_time"], run["plant"], fmu_dir)
        _, _, rL, DL = residuals_core(res, data["temperatures"], data["theta"], params,
                                      x0=data.get("y_V_overlap", 0.0), with_long=True)
        rLs.append(rL)
        DLs.append(DL)
    data.update(long_envelopes(rLs, DLs, params, data["margin"]))
    path.write_text(json.dumps(data, indent=1))
    if verbose:
        print(f"long window W_long = {params.W_long}: thresholds c0 [um] "
              + " ".join(f"{1e6 * v:.1f}" for v in data["long_thresholds"])
              + ", slopes [%] " + " ".join(f"{1e2 * v:.2f}" for v in data["long_threshold_slopes"])
              + f", spread {1e6 * data['long_spread_threshold']:.1f} um + "
              f"{1e2 * data['long_spread_slope']:.2f} % of D_L -> {path}")
    return data


def envelope(absr, D, bins=400):
    """Smallest line c0 + c1 D (c0, c1 >= 0, least mean over the data) above all |r| (linprog)."""
    from scipy.optimize import linprog

    absr = np.asarray(absr)
    D = np.asarray(D)
    edges = np.linspace(0.0, D.max() * (1 + 1e-12) + 1e-12, bins + 1)
    idx = np.clip(np.searchsorted(edges, D, side="right") - 1, 0, bins - 1)
    pts = []
    for b in range(bins):
        sel = idx == b
        if np.any(sel):
            j = np.argmax(np.where(sel, absr, -1.0))
            pts.append((D[j], absr[j]))
    pts = np.array(pts)
    A_ub = -np.column_stack([np.ones(len(pts)), pts[:, 0]])
    b_ub = -pts[:, 1]
    sc = max(pts[:, 1].max(), 1e-12)
    res = linprog([1.0, float(np.mean(D))], A_ub=A_ub / sc, b_ub=b_ub / sc, bounds=[(0, None), (0, None)],
                  method="highs")
    c0, c1 = res.x
    return float(c0), float(c1)


SPREAD_RULE = ("spread s = max_i r_i - min_i r_i (the position sensor enters all five residuals "
               "identically, so s does not see it); bound s_thr = spread_threshold + spread_slope * D, "
               "margin times the least line above the fault-free s of the validation runs "
               "(from t_startup on, as the core evaluates them)")


def spread_envelope(runs_r, runs_D, params):
    """(c0, c1) of the least line above the fault-free spread max_i r_i - min_i r_i of the runs
    (signed residuals, each run from t_startup on; without margin)."""
    n0 = int(round(params.t_startup / params.T_0))
    s = np.concatenate([np.ptp(np.asarray(r)[n0:], axis=1) for r in runs_r])
    D = np.concatenate([np.asarray(d)[n0:] for d in runs_D])
    return envelope(s, D)


def add_spread(path=None, params=None, fmu_dir=None, verbose=True):
    """Add the spread bound to an existing commissioning file: re-simulates its validation runs
    (recorded in "runs") with its parameter sets. Same result as a full commission() would give
    for the spread (the runs are deterministic)."""
    params = params or Params()
    path = Path(path or DATA_DIR / "commissioning.json")
    data = json.loads(path.read_text())
    rs, Ds = [], []
    for run in data["runs"]:
        if run["use"] != "validation":
            continue
        res = simulate(run["trajectory"], run["stop_time"], run["plant"], fmu_dir)
        r, D = residuals_core(res, data["temperatures"], data["theta"], params, with_travel=True,
                              x0=data.get("y_V_overlap", 0.0))
        rs.append(r)
        Ds.append(D)
    c0, c1 = spread_envelope(rs, Ds, params)
    m = data["margin"]
    data["spread_threshold"] = m * c0
    data["spread_slope"] = m * c1
    data["spread_rule"] = SPREAD_RULE
    path.write_text(json.dumps(data, indent=1))
    if verbose:
        print(f"spread bound: {1e6 * m * c0:.1f} um + {1e2 * m * c1:.2f} % of D (margin {m}) -> {path}")
    return data


def commission(temperatures_C=(20, 30, 40, 50, 60), fit_time=30.0, val_time=60.0, margin=None,
               params=None, fmu_dir=None, out=None, val_temperatures_C=None, verbose=True):
    params = params or Params()
    margin = params.threshold_margin if margin is None else margin
    t_start = time.time()
    sets_T, sets_theta, fit_rms, runs_info = [], [], [], []
    all_runs = []
    for i, TC in enumerate(temperatures_C):
        runs = []
        for j, traj in enumerate(FIT_TRAJECTORIES):
            plant = {"T_P_start": celsius(TC), "noise_seed": 100 + 10 * i + j}
            runs.append(simulate(traj, fit_time, plant, fmu_dir))
            runs_info.append({"use": "fit", "T_P_start_C": TC, "trajectory": traj, "plant": plant,
                              "stop_time": fit_time})
        all_runs.append(runs)
    # the spool overlap (one value for the axis) from the runs nearest 40 degC
    mid = int(np.argmin([abs(TC - 40.0) for TC in temperatures_C]))
    x0 = fit_overlap(all_runs[mid], params)
    if verbose:
        print(f"spool overlap x0 = {1e6 * x0:.2f} um", flush=True)
    for i, TC in enumerate(temperatures_C):
        runs = all_runs[i]
        theta, rms = fit_theta(runs, params, x0)
        T_mean = float(np.mean(np.concatenate([np.asarray(r["T_P"]) for r in runs])))
        sets_T.append(T_mean)
        sets_theta.append(theta)
        fit_rms.append(rms)
        if verbose:
            print(f"T_P_start {TC} degC: mean T_P {T_mean - 273.15:.2f} degC, fit rms [um] "
                  + " ".join(f"{1e6 * v:.1f}" for v in rms), flush=True)
    # validation: thresholds from the core's residuals on other runs
    val_T = list(val_temperatures_C or sorted(set(temperatures_C) | {25, 35, 45, 55}))
    rmax = np.zeros(N_RES)
    per_run = []
    all_r, all_D = [], []
    all_rL, all_DL = [], []
    for i, TC in enumerate(val_T):
        for j, traj in enumerate(VAL_TRAJECTORIES):
            plant = {"T_P_start": celsius(TC), "noise_seed": 5000 + 10 * i + j}
            res = simulate(traj, val_time, plant, fmu_dir)
            r, D, rL, DL = residuals_core(res, sets_T, sets_theta, params, x0=x0, with_long=True)
            all_rL.append(rL)
            all_DL.append(DL)
            all_r.append(r)
            all_D.append(D)
            m = np.max(np.abs(r), axis=0)
            rmax = np.maximum(rmax, m)
            per_run.append({"T_P_start_C": TC, "trajectory": traj["kind"], "max_abs_r": m.tolist(),
                            "rms_r": np.sqrt(np.mean(r ** 2, axis=0)).tolist()})
            runs_info.append({"use": "validation", "T_P_start_C": TC, "trajectory": traj, "plant": plant,
                              "stop_time": val_time})
        if verbose:
            print(f"validation {TC} degC: max |r| so far [um] " + " ".join(f"{1e6 * v:.1f}" for v in rmax),
                  flush=True)
    spread_env = spread_envelope(all_r, all_D, params)
    all_r = np.concatenate([np.abs(r) for r in all_r])
    all_D = np.concatenate(all_D)
    env = [envelope(all_r[:, i], all_D) for i in range(N_RES)]
    thresholds = [margin * c0 for c0, _ in env]
    slopes = [margin * c1 for _, c1 in env]
    data = {
        "version": 1,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "W": int(params.W),
        "T_0": params.T_0,
        "temperatures": sets_T,
        "y_V_overlap": x0,
        "theta": sets_theta,
        "theta_layout": "per temperature, per residual r_1..r_5: [a0, a1, a2, a3, G, kappa, air] of y_V > 0, "
                        "then the same of y_V < 0 (divided by the chamber area; valve and G columns carry T_0)",
        "fit_rms": fit_rms,
        "thresholds": thresholds,
        "threshold_slopes": slopes,
        "threshold_rule": "thr_i = thresholds[i] + threshold_slopes[i] * D, D = travel of the r_2 model "
                          "in the window [m]; margin times the least line above all fault-free |r_i| "
                          "of the validation runs",
        "margin": margin,
        "spread_threshold": margin * spread_env[0],
        "spread_slope": margin * spread_env[1],
        "spread_rule": SPREAD_RULE,
        "fault_free_max_abs_r": rmax.tolist(),
        **(long_envelopes(all_rL, all_DL, params, margin) if params.W_long else {}),
        "validation": per_run,
        "runs": runs_info,
        "seconds": round(time.time() - t_start, 1),
    }
    out = Path(out or DATA_DIR / "commissioning.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(data, indent=1))
    if verbose:
        print("thresholds c0 [um]: " + " ".join(f"{1e6 * v:.1f}" for v in thresholds))
        print("slopes c1 [%]: " + " ".join(f"{1e2 * v:.2f}" for v in slopes))
        print(f"written {out} ({data['seconds']} s)")
    return data


def add_arguments(ap):
    """The options of the simulation-based commissioning."""
    ap.add_argument("--out", help="commissioning file (default src/faultmanager/data/commissioning.json)")
    ap.add_argument("--temperatures", type=float, nargs="+", default=[20, 30, 40, 50, 60],
                    help="fluid start temperatures [degC]")
    ap.add_argument("--fit-time", type=float, default=30.0)
    ap.add_argument("--val-time", type=float, default=60.0)
    ap.add_argument("--margin", type=float, help="threshold margin (default Params.threshold_margin)")
    ap.add_argument("--W", type=int, help="residual window [samples] (default Params.W)")
    ap.add_argument("--fmu-dir")
    ap.add_argument("--quick", action="store_true", help="short runs (a smoke test, not for use)")
    ap.add_argument("--add-spread", action="store_true",
                    help="only add the residual-spread bound to the existing file (--out or the packaged one)")
    ap.add_argument("--add-long", action="store_true",
                    help="only add the long window's thresholds and spread bound to the existing file")
    ap.add_argument("--W-long", type=int, help="long residual window [samples] (default Params.W_long)")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="servoaxis commission", description=__doc__.splitlines()[0])
    add_arguments(ap)
    run(ap.parse_args(argv))


def run(a):
    """Commission on simulated runs of the plant FMU and write the commissioning file."""
    params = Params(W=a.W) if a.W else Params()
    if a.W_long is not None:
        params.W_long = a.W_long
    if a.add_long:
        add_long(a.out, params, a.fmu_dir)
        return
    if a.add_spread:
        add_spread(a.out, params, a.fmu_dir)
        return
    fit, val = (a.fit_time, a.val_time) if not a.quick else (5.0, 5.0)
    commission(a.temperatures, fit, val, a.margin, params, a.fmu_dir, a.out)


if __name__ == "__main__":
    main()
