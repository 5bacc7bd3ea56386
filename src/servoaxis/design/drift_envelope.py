"""Calibrate the soft sensor's uncertainty after the switch (faultmanager.drift_bound.Uncertainty).

``servoaxis drift-envelope`` runs the closed loop with the core on training runs (a +2 cm offset
of y at 10 s, then :data:`AFTER` s of the soft sensor, the cycles of :data:`TRAINING` at
20/40/60 degC, seeds of :data:`SEEDS`, none of the campaign's), replays each through a fresh
``faultmanager.Manager`` and records per sample the error e = y_hat - y_true and the envelope's
inputs (sigma_0, the model travel D, the time t and the net displacement Y since the reference,
the healthy models' spread s). It then picks, on a grid of c_t and c_Y, the least c_D for which

    |e| <= 3 sqrt(sigma_0^2 + (c_D D + c_t t + c_Y |Y|)^2 + s^2)

holds in :data:`COVERAGE` of the samples of **every** training run (those where the soft sensor
reports itself healthy), and of those pairs the one with the smallest mean sigma; written into the
core's data/second_level.json ("sigma") and printed. Two of the cycles carry a load (:data:`LOADS`).

Every run, not the pool: the pool's quantile lets the long drift runs, whose error grows with
time, stand for the short horizons after an end-stop contact, which the training set now has its
own cycle for (``end_stops``: other amplitude, speed and dwell than the degraded campaign's).
On 2026-12-17 both gave the same constants (c_D = 0, c_t = 2e-5 m/s, c_Y = 0; the end-stop cycle's
runs covered 99.96-100 %). A first run found 6.4 mm per retraction at 20 degC and a c_D of
0.071 /m: that run had latched a false detection at its first end-stop impact, which froze the
estimator (fixed since, docs/results/envelope.md, "End-stop impacts").
"""

import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from ..paths import CORE_DATA
from .second_level_table import TRAJECTORIES, replay, scenario

#: the training cycles: the second level's, plus a full-stroke machine cycle that holds the piston
#: at both end stops (contacts re-reference y_hat: short horizons, error per travel)
TRAINING = {
    **TRAJECTORIES,
    "end_stops": {"kind": "trapezoid", "offset": 0.15, "amplitude": 0.156, "speed": 0.03, "dwell": 2.0},
    "load_steps": {"kind": "trapezoid", "offset": 0.15, "amplitude": 0.1, "speed": 0.03, "dwell": 1.5},
    "load_sine": {"kind": "sine", "amplitude": 0.08, "frequency": 0.2},
}
#: the load profile of a training cycle (servoaxis.sim.loads; none: no load). The models' error per
#: travel grows with the load (their parameters carry the commissioned loads' average: under load
#: steps at 40 mm/s the five fused models were 2.4 mm off over a stroke), and a calibration on
#: unloaded cycles alone gave no travel term (c_D = 0) and a sigma of 0.1-0.3 mm there (the hold-out
#: campaigns/end_stop_departures_b.toml covered 44 % of such a run). Levels, periods and shapes
#: other than those of the campaigns.
LOADS = {
    "load_steps": {"kind": "steps", "levels": [0.0, 3300.0, -3300.0], "period": 6.0},
    "load_sine": {"kind": "sine", "amplitude": 2500.0, "frequency": 0.05},
}
SEEDS = (501,)
TEMPERATURES = (20.0, 40.0, 60.0)
AFTER = 600.0
COVERAGE = 0.995
C_T_GRID = (0.0, 1e-6, 2e-6, 5e-6, 1e-5, 2e-5)
C_Y_GRID = (0.0, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2)


def samples(job):
    """(|e|, sigma_0, D, t, spread, Y) every 10th sample after the switch of one training run
    while the soft sensor reports itself healthy."""
    traj, T_C, seed, stop, fmu_dir = job
    from faultmanager.classes import SENSORS

    from ..sim.master import Scenario
    from ..sim.master import simulate as master_simulate

    sc = scenario(traj, T_C, seed, stop, trajectories=TRAINING, load=LOADS.get(traj))
    res = master_simulate(Scenario.from_dict(sc), fmu_dir=fmu_dir, record=list(SENSORS) + ["u", "y_true"])
    y_true = np.asarray(res["y_true"])
    out = []

    def hook(m, k):
        a = m.after
        # where the soft sensor calls itself unhealthy its sigma is the stroke's (drift_bound.
        # unknown_sigma), not this envelope's: those samples calibrate nothing
        if a.active and k % 10 == 0 and a.soft_sensor_healthy:
            sg = a.sigma
            # the spread the core used this sample (read from the core, not restated here)
            out.append((abs(a.y_hat - y_true[k]), sg.sigma_0, sg.D, sg.t, a.spread, sg.Y))

    replay(res, hook)
    return {"trajectory": traj, "T_C": T_C, "seed": seed, "samples": out}


def sigma_of(S, c_D, c_t, c_Y):
    """The envelope's sigma per sample (rows |e|, sigma_0, D, t, s, Y)."""
    _, s0, D, t, sp, Y = np.asarray(S, float).T
    return np.sqrt(s0**2 + (c_D * D + c_t * t + c_Y * np.abs(Y)) ** 2 + sp**2)


def needed_c_D(S, c_t, c_Y=0.0):
    """Per sample (rows |e|, sigma_0, D, t, s, Y): the least c_D whose 3 sigma covers it at ``c_t``
    and ``c_Y``: (sqrt((e/3)^2 - s0^2 - s^2) - c_t t - c_Y |Y|) / D, inf where no c_D can (D = 0)."""
    e, s0, D, t, sp, Y = np.asarray(S, float).T
    rest = np.maximum((e / 3.0) ** 2 - s0**2 - sp**2, 0.0) ** 0.5 - c_t * t - c_Y * np.abs(Y)
    return np.where(D > 0.0, rest / np.maximum(D, 1e-12), np.where(rest > 0.0, np.inf, 0.0))


def calibrate(runs, coverage=COVERAGE):
    """(c_D, c_t, c_Y, mean sigma) of the module docstring from the samples of each run (a list
    of arrays of rows |e|, sigma_0, D, t, s, Y): coverage in every run, least mean sigma."""
    runs = [np.asarray(r, float) for r in runs if len(r)]
    pooled = np.concatenate(runs)
    best = None
    for c_t in C_T_GRID:
        for c_Y in C_Y_GRID:
            c_D = max(max(float(np.quantile(needed_c_D(r, c_t, c_Y), coverage)) for r in runs), 0.0)
            if not np.isfinite(c_D):
                continue
            mean_sigma = float(np.mean(sigma_of(pooled, c_D, c_t, c_Y)))
            if best is None or mean_sigma < best[3]:
                best = (c_D, c_t, c_Y, mean_sigma)
    return best


def add_arguments(ap):
    ap.add_argument("--fmu-dir", help="folder of the plant and controller FMUs (default build/fmus)")
    ap.add_argument("--workers", type=int, default=2, help="parallel simulations (default 2)")
    ap.add_argument("--quick", action="store_true", help="two short runs (a smoke test, not for use)")
    ap.add_argument(
        "--out",
        default=str(CORE_DATA / "second_level.json"),
        help="the file whose 'sigma' entry is written (default the core's data/second_level.json)",
    )


def run(a):
    trajs = ["sine"] if a.quick else list(TRAINING)
    temps = (40.0,) if a.quick else TEMPERATURES
    stop = 40.0 if a.quick else 10.0 + AFTER
    jobs = [(tr, T, s, stop, a.fmu_dir) for tr in trajs for T in temps for s in SEEDS]
    with ProcessPoolExecutor(a.workers) as ex:
        runs = list(ex.map(samples, jobs))
    c_D, c_t, c_Y, mean_sigma = calibrate([r["samples"] for r in runs])
    for r in runs:
        R = np.asarray(r["samples"])
        r["coverage"] = float(np.mean(R[:, 0] <= 3.0 * sigma_of(R, c_D, c_t, c_Y)))
        print(
            f"{r['trajectory']:10s} T {r['T_C']:.0f}: max |e| {R[:, 0].max() * 1e3:.2f} mm, "
            f"travel {R[:, 2].max():.1f} m, 3-sigma coverage {r['coverage']:.4f}"
        )
    print(
        f"c_D = {c_D:.4g} /m, c_t = {c_t:.4g} m/s, c_Y = {c_Y:.4g} /m, mean sigma {mean_sigma * 1e3:.3f} mm "
        f"({sum(len(r['samples']) for r in runs)} samples, coverage {COVERAGE:g})"
    )
    out = Path(a.out)
    data = json.loads(out.read_text()) if out.exists() else {}
    data["sigma"] = {"c_D": c_D, "c_t": c_t, "c_Y": c_Y}
    data["sigma_calibration"] = {
        "runs": [{k: v for k, v in r.items() if k != "samples"} for r in runs],
        "coverage": COVERAGE,
        "mean_sigma": mean_sigma,
        "after_s": AFTER,
    }
    out.write_text(json.dumps(data, indent=1))
    print(f"written {out}")
