"""``servoaxis commission``: fit the FaultManager to an axis from recordings of its fault-free operation.

The paper (section 2): "For the parity equation itself, different sets of
system parameters for different fluid temperatures have been determined by
measurements at the time of the initiation of the hydraulic servo axis."
This is that step, from recordings alone (:mod:`.recording`; ``servoaxis
record`` makes them from a plant FMU, a test bed's logger from a real axis):

1. the recordings are checked (:func:`.recording.check`, :func:`.recording.check_excitation`);
2. each is cut into chunks of ``CHUNK`` seconds; two of every three fit, the
   third is held out for validation (so both parts see every kind of motion);
3. the spool overlap x0, then the edges' laminar-turbulent transition pressure dp_lam
   (:mod:`faultmanager.parity`, "Edge flow"), are those that fit the recordings nearest
   40 degC best;
4. per group of recordings at one start temperature, the 14 parameters of each
   of the five parity equations (:mod:`faultmanager.parity`) are the least-squares
   fit of the window sums y(k) - y(k - W) = sum R_i(m) . theta_i on the fitting part;
5. on the held-out part the core's own residuals (short and long window, the
   parameter sets interpolated in T_P as on line) give the adaptive thresholds
   thr_i = c0_i + c1_i D (the least line above every |r_i|, times the margin),
   the bound of the residual spread and the long window's thresholds;
6. with the valve command u recorded: the spool drive (natural frequency and
   damping of y_V against u) and the thresholds of the spool residual;
7. the commissioned envelope (:mod:`faultmanager.envelope`): the region the fitting part covered;
8. the smallest offset per sensor that the thresholds detect, by adding it to the held-out part.

The result is written atomically (a reader never sees a half-finished file),
with an HTML report beside it on request. The axis's geometry comes from a
small TOML file (:data:`GEOMETRY_KEYS`) taken from its data sheet.
"""

import argparse
import datetime
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from faultmanager.classes import SENSORS
from faultmanager.commissioning import FORMAT, VERSION, geometry_of
from faultmanager.envelope import record as record_envelope
from faultmanager.params import Params
from faultmanager.parity import N_RES, ParityBank, ParitySet
from faultmanager.regimes import EDGES as REGIME_EDGES
from faultmanager.regimes import window_regimes

from . import parity_fit, recording
from .recording import RecordingError

#: keys of a geometry file [m, m3, Pa] and what they set
GEOMETRY_KEYS = ("d_piston", "d_rod", "stroke", "V_0A", "V_0B", "p_sensor_range", "y_V_max")
CHUNK = 3.0  # [s] fit/validation chunks (pattern FIT_PATTERN): every segment of a
# recording gives both parts, and a chunk holds several long windows
FIT_PATTERN = (True, True, False)
GROUP_TOLERANCE = 8.0  # [K] recordings whose mean T_P lie closer form one parameter set
#: [Pa] windows with a chamber pressure below this stay out of the fit and the thresholds: the air then
#: dominates the compressibility and an overrunning load cavitates the chamber (no flow balance holds);
#: the envelope's p_chamber_min keeps operation there outside the commissioned region
P_CHAMBER_MIN = 3e5
DETECT_FS = (0.001, 0.002, 0.003, 0.005, 0.0075, 0.01, 0.015, 0.02, 0.03)
#: [m] of model travel in a window below which the window is at rest (its error: the sensors' noise)
D_REST = 2e-4
#: held-out samples a regime needs for thresholds of its own (else those of the regimes above it count)
N_REGIME_MIN = 2000


def load_geometry(path=None) -> dict:
    """The geometry of a TOML file (keys of GEOMETRY_KEYS; others refused, missing ones default)."""
    if path is None:
        return {}
    import tomllib

    with open(path, "rb") as f:
        data = tomllib.load(f)
    unknown = sorted(set(data) - set(GEOMETRY_KEYS))
    if unknown:
        raise RecordingError(
            f"{path}: unknown key(s) {', '.join(unknown)}; a geometry file has "
            f"{', '.join(GEOMETRY_KEYS)} (SI units: m, m3, Pa)"
        )
    for k, v in data.items():
        if not (isinstance(v, (int, float)) and v > 0):
            raise RecordingError(f"{path}: {k} = {v!r} must be a positive number (SI units)")
    if "d_rod" in data and data["d_rod"] >= data.get("d_piston", 0.050):
        raise RecordingError(f"{path}: d_rod = {data['d_rod']} must be smaller than the bore d_piston")
    return {k: float(v) for k, v in data.items()}


def params_for(geometry, T_0=1e-3, p_S_nom=None) -> Params:
    """Params with the axis's geometry (bore and rod give A_A and A_B)."""
    p = Params(T_0=T_0)
    d = geometry.get("d_piston", 0.050)
    rod = geometry.get("d_rod", 0.032)
    p.A_A = math.pi / 4 * d * d
    p.A_B = math.pi / 4 * (d * d - rod * rod)
    for k in ("stroke", "V_0A", "V_0B", "p_sensor_range", "y_V_max"):
        if k in geometry:
            setattr(p, k, float(geometry[k]))
    if p_S_nom:
        p.p_S_nom = float(p_S_nom)
    return p


# --------------------------------------------------------------------------- the split


def chunk_masks(n, T_0, chunk=CHUNK, pattern=FIT_PATTERN):
    """(fit, validation) boolean masks of n samples: chunks of ``chunk`` s in the repeating pattern."""
    idx = (np.arange(n) * T_0 // chunk).astype(int) % len(pattern)
    fit = np.array(pattern)[idx]
    return fit, ~fit


def inner(mask, W, start=0):
    """The samples of ``mask`` whose last W + 1 samples (a residual window) all lie in the mask,
    from sample ``start`` on."""
    run = np.zeros(len(mask), dtype=int)
    c = 0
    for k, m in enumerate(mask):
        c = c + 1 if m else 0
        run[k] = c
    out = run > W
    out[:start] = False
    return out


def temperature_groups(recs, tol=GROUP_TOLERANCE):
    """Lists of recordings whose mean T_P lie within ``tol`` of the group's first (coldest first)."""
    order = sorted(recs, key=lambda r: float(np.mean(r["T_P"])))
    groups = []
    for r in order:
        T = float(np.mean(r["T_P"]))
        if groups and T - float(np.mean(groups[-1][0]["T_P"])) <= tol:
            groups[-1].append(r)
        else:
            groups.append([r])
    return groups


# --------------------------------------------------------------------------- the core's residuals


def residuals_core(rec, temperatures, thetas, params, x0, dp_lam=0.0):
    """The core's (ParityBank's) residuals on a recording: r (N, 5), D (N), r_L (N, 5), D_L (N)."""
    bank = ParityBank(params, ParitySet(temperatures, thetas), overlap=x0, dp_lam=dp_lam)
    cols = [np.asarray(rec[s], float).tolist() for s in SENSORS]
    n = len(cols[0])
    r, D, rL, DL = np.empty((n, N_RES)), np.empty(n), np.zeros((n, N_RES)), np.zeros(n)
    step = bank.step
    for k, vals in enumerate(zip(*cols)):
        r[k] = step(*vals)
        D[k] = bank.D
        rL[k] = bank.rL
        DL[k] = bank.DL
    return r, D, rL, DL


def thresholds_of(r, D, margin, floors=None):
    """(c0, c1) per residual: margin times the floor-and-slope line above |r| against D
    (parity_fit.floor_and_slope; ``floors``: each residual's error at rest, before the margin)."""
    floors = floors or [0.0] * N_RES
    env = [parity_fit.floor_and_slope(np.abs(r[:, i]), D, floor=floors[i]) for i in range(N_RES)]
    return [margin * c0 for c0, _ in env], [margin * c1 for _, c1 in env]


def regime_samples(reg, j, n_regimes):
    """The held-out samples that set regime j's thresholds: its own, or with fewer than N_REGIME_MIN
    of them those of every regime from j up (from the one below for the top regime)."""
    own = reg == j
    if own.sum() >= N_REGIME_MIN:
        return own
    lo = j if j < n_regimes - 1 else max(0, j - 1)
    return reg >= lo


def regime_lines(r, D, reg, margin, n_regimes):
    """Per regime: thresholds (c0, c1 of each residual) and the spread bound (s0, s1). The error of the
    windows at rest (the model travelled less than D_REST: the sensors' noise) is every regime's least
    floor: the slope counts only what a window's error has beyond it, and a regime whose held-out
    windows all travelled far would leave its own floor undetermined."""
    c0s, c1s, spreads = [], [], []
    rest = D < D_REST
    floors = np.max(np.abs(r[rest]), axis=0).tolist() if rest.any() else [0.0] * N_RES
    s_floor = float(np.max(np.ptp(r[rest], axis=1))) if rest.any() else 0.0
    for j in range(n_regimes):
        sel = regime_samples(reg, j, n_regimes)
        c0, c1 = thresholds_of(r[sel], D[sel], margin, floors)
        s0, s1 = parity_fit.floor_and_slope(np.ptp(r[sel], axis=1), D[sel], floor=s_floor)
        c0s.append(c0)
        c1s.append(c1)
        spreads.append([margin * s0, margin * s1])
    return c0s, c1s, spreads


# --------------------------------------------------------------------------- commissioning


def commission(recordings, geometry=None, out=None, report=None, margin=None, verbose=True):
    """Commission from ``recordings`` (paths or Recording objects); returns the file's dict."""
    t_start = time.perf_counter()
    geometry = dict(geometry or {})
    recs = [r if isinstance(r, recording.Recording) else recording.read(r) for r in recordings]
    if not recs:
        raise RecordingError("no recordings given")
    probe = params_for(geometry)
    for r in recs:
        recording.check(r, probe.T_0, probe.stroke, probe.y_V_max, probe.p_sensor_range, probe.p_max_factor)
    recording.check_excitation(recs, probe.y_V_max, probe.y_V_min)
    p_S_nom = float(np.median(np.concatenate([r["p_S"] for r in recs])))
    params = params_for(geometry, probe.T_0, p_S_nom)
    margin = params.threshold_margin if margin is None else float(margin)
    masks = {id(r): _usable(r, chunk_masks(len(r.time), params.T_0)) for r in recs}
    fit_masks = {id(r): inner(masks[id(r)][0], params.W) for r in recs}
    groups = temperature_groups(recs)
    mid = min(groups, key=lambda g: abs(float(np.mean(g[0]["T_P"])) - 313.15))
    x0 = parity_fit.fit_overlap([(r, fit_masks[id(r)]) for r in mid], params)
    dp_lam = parity_fit.fit_transition([(r, fit_masks[id(r)]) for r in mid], params, x0)
    _say(verbose, f"spool overlap x0 = {x0 * 1e6:.2f} um, edge transition dp_lam = {dp_lam / 1e5:.2f} bar")
    sets_T, sets_theta, fit_rms = [], [], []
    for g in groups:
        theta, rms = parity_fit.fit_theta(
            [parity_fit.windowed(r, params, x0, fit_masks[id(r)], dp_lam=dp_lam) for r in g]
        )
        T_fit = float(np.mean(np.concatenate([r["T_P"][fit_masks[id(r)]] for r in g])))
        sets_T.append(T_fit)
        sets_theta.append(theta)
        fit_rms.append(rms)
        _say(
            verbose,
            f"set at {T_fit - 273.15:.1f} degC ({len(g)} recording(s)): fit rms [um] "
            + " ".join(f"{1e6 * v:.1f}" for v in rms),
        )
    core = {id(r): residuals_core(r, sets_T, sets_theta, params, x0, dp_lam) for r in recs}
    val = _validation(recs, masks, core, params, margin)
    data = {
        "format": FORMAT,
        "version": VERSION,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "geometry": geometry_of(params),
        "T_0": params.T_0,
        "W": int(params.W),
        "W_long": int(params.W_long),
        "temperatures": sets_T,
        "y_V_overlap": x0,
        "dp_lam": dp_lam,
        "theta": sets_theta,
        "theta_layout": "per temperature, per residual r_1..r_5: [a0, a1, a2, a3, G, kappa, air] of y_V > 0, "
        "then the same of y_V < 0 (divided by the chamber area; valve and G columns carry T_0)",
        "fit_rms": fit_rms,
        "margin": margin,
        **val["thresholds"],
        "envelope": _envelope(recs, fit_masks, core, params),
        **_spool(recs, masks, params, margin),
        "detectable_fs": _detectable(recs, val, sets_T, sets_theta, params, (x0, dp_lam)),
        "recordings": [{**recording.summary(r), "use": f"fit and validation (chunks of {CHUNK:g} s)"} for r in recs],
        "validation": val["report"],
        "seconds": None,
    }
    data["seconds"] = round(time.perf_counter() - t_start, 1)
    if out is not None:
        _write_json(out, data)
        _say(verbose, f"written {out} ({data['seconds']} s)")
    if report is not None:
        from ..reports.commissioning import write_report

        write_report(data, report)
        _say(verbose, f"report {report}")
    return data


def _usable(rec, masks):
    """The (fit, validation) masks without the samples whose chamber pressure is below P_CHAMBER_MIN."""
    ok = np.minimum(rec["p_A"], rec["p_B"]) >= P_CHAMBER_MIN
    return masks[0] & ok, masks[1] & ok


def _say(verbose, text):
    if verbose:
        print(text, flush=True)


def _write_json(path, data):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)


def _validation(recs, masks, core, params, margin):
    """Thresholds, spread bounds and the long window's, from the core's residuals (``core``: per
    recording, residuals_core's arrays) on the held-out part."""
    n0 = int(round(params.t_startup / params.T_0))
    nL = n0 + max(0, params.W_long - params.W)
    parts = {"r": [], "D": [], "rL": [], "DL": [], "reg": [], "regL": []}
    per_rec = []
    for rec in recs:
        r, D, rL, DL = core[id(rec)]
        vs = inner(masks[id(rec)][1], params.W, n0)
        vl = inner(masks[id(rec)][1], params.W_long, nL)
        parts["r"].append(r[vs])
        parts["D"].append(D[vs])
        parts["rL"].append(rL[vl])
        parts["DL"].append(DL[vl])
        parts["reg"].append(window_regimes(rec["y_V"], params.W, params.y_V_max)[vs])
        parts["regL"].append(window_regimes(rec["y_V"], params.W_long, params.y_V_max)[vl])
        per_rec.append(
            {
                "source": Path(rec.source).name,
                "max_abs_r": np.max(np.abs(r[vs]), axis=0).tolist(),
                "rms_r": np.sqrt(np.mean(r[vs] ** 2, axis=0)).tolist(),
                "cache": (r, D, rL, DL, vs, vl),
            }
        )
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    n_reg = len(REGIME_EDGES) + 1
    c0, c1, spread = regime_lines(cat["r"], cat["D"], cat["reg"], margin, n_reg)
    L0, L1, spreadL = regime_lines(cat["rL"], cat["DL"], cat["regL"], margin, n_reg)
    # the model's relative error per metre of travel is a property of the model: a long window wholly
    # in one direction accumulates it over all its travel, while the held-out long windows mostly hold
    # both directions, whose errors partly cancel. So no long slope is below the short window's.
    L1 = [[max(a, b) for a, b in zip(rowL, row)] for rowL, row in zip(L1, c1)]
    # nor is a long floor below the short window's of the same regime
    L0 = [[max(a, b) for a, b in zip(rowL, row)] for rowL, row in zip(L0, c0)]
    spreadL = [[s0, max(s1, spread[j][1])] for j, (s0, s1) in enumerate(spreadL)]
    r, rL = cat["r"], cat["rL"]
    thresholds = {
        "regime_edges": list(REGIME_EDGES),
        "regime_samples": np.bincount(cat["reg"], minlength=n_reg).tolist(),
        "thresholds": c0,
        "threshold_slopes": c1,
        "threshold_rule": "per regime j of the window (its largest opening class, regime_edges of y_V_max): "
        "thr_i = thresholds[j][i] + threshold_slopes[j][i] * D, D = travel of the r_2 model in "
        "the window [m]; margin times the least line above the fault-free |r_i| of the "
        "held-out samples of that regime",
        "spread_threshold": [s[0] for s in spread],
        "spread_slope": [s[1] for s in spread],
        "long_thresholds": L0,
        "long_threshold_slopes": L1,
        "long_spread_threshold": [s[0] for s in spreadL],
        "long_spread_slope": [s[1] for s in spreadL],
        "fault_free_max_abs_r": np.max(np.abs(r), axis=0).tolist(),
        "long_fault_free_max_abs_r": np.max(np.abs(rL), axis=0).tolist(),
    }
    report = [{k: v for k, v in e.items() if k != "cache"} for e in per_rec]
    return {"thresholds": thresholds, "report": report, "cache": [e["cache"] for e in per_rec]}


def _envelope(recs, fit_masks, core, params):
    """The region the fitting part covered (faultmanager.envelope), on the low-passed T_P."""
    a = params.T_0 / (params.tau_T + params.T_0)
    samples = []
    for rec in recs:
        T = np.asarray(rec["T_P"], float)
        T_f = np.empty_like(T)
        acc = T[0]
        for k in range(len(T)):
            acc = acc + a * (T[k] - acc) if k else T[0]
            T_f[k] = acc
        keep = fit_masks[id(rec)]
        samples += list(
            zip(
                rec["p_S"][keep].tolist(),
                rec["p_A"][keep].tolist(),
                rec["p_B"][keep].tolist(),
                T_f[keep].tolist(),
                rec["y_V"][keep].tolist(),
                core[id(rec)][1][keep].tolist(),
            )
        )
    return record_envelope(samples, params.A_A, params.A_B, params.y_V_max, params.y_V_min)


def _spool(recs, masks, params, margin):
    """The spool drive and the spool residual's thresholds, when every recording has u."""
    if not all("u" in r for r in recs):
        return {}
    from .spool_fit import fit_drive, residual_thresholds

    f_V, zeta_V, y_V_max = fit_drive(recs, masks, params)
    c0, c1 = residual_thresholds(recs, masks, params, f_V, zeta_V, y_V_max, margin)
    return {
        "spool": {
            "f_V": f_V,
            "zeta_V": zeta_V,
            "y_V_max": y_V_max,
            "y_V_threshold": c0,
            "y_V_threshold_slope": c1,
            "rule": "y_V'' = w_V^2 (y_V_max sat(u) - y_V) - 2 zeta_V w_V y_V' fitted to the recorded "
            "y_V (fitting part); thresholds: margin times the least line above the held-out |r_V|",
        }
    }


def _detectable(recs, val, sets_T, sets_theta, params, law):
    """The smallest offset (fraction of full scale) per sensor that the thresholds detect in at
    least 95 % of the held-out chunks (added to the recorded sensor over the chunk)."""
    from .detectability import smallest_offsets

    return smallest_offsets(recs, val, sets_T, sets_theta, params, law, DETECT_FS)


# --------------------------------------------------------------------------- command line


def add_arguments(ap):
    """The options of ``servoaxis commission``."""
    ap.add_argument("recordings", nargs="+", metavar="REC", help="recordings (CSV or Parquet) of fault-free operation")
    ap.add_argument("--out", required=True, help="the commissioning file to write (AXIS.json)")
    ap.add_argument(
        "--geometry",
        help="TOML with d_piston, d_rod, stroke, V_0A, V_0B, p_sensor_range [SI] "
        "(missing keys keep the FaultManager's defaults)",
    )
    ap.add_argument("--report", help="write an HTML commissioning report here")
    ap.add_argument("--margin", type=float, help="threshold margin on the held-out residuals (default 1.5)")
    ap.add_argument("--quiet", action="store_true")


def run(a):
    try:
        commission(a.recordings, load_geometry(a.geometry), a.out, a.report, a.margin, verbose=not a.quiet)
    except RecordingError as exc:
        raise SystemExit(f"servoaxis commission: {exc}") from None


def main(argv=None):
    ap = argparse.ArgumentParser(prog="servoaxis commission", description=__doc__.splitlines()[0])
    add_arguments(ap)
    run(ap.parse_args(argv))
