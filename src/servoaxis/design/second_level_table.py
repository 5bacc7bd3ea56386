"""The second-level fault-symptom table: derived by injection after the switch, as Table 1 is before it.

``servoaxis symptom-table --second-level`` runs the closed loop with the core (a +2 cm offset
of y at ``T1``, the switch to the soft sensor), replays every run through a fresh
``faultmanager.Manager`` (the core is a pure function of its inputs: the replay is the run) and
reads the second level's residuals (faultmanager.second_level: r_PS, r_AB, r_F) sample by sample:

1. **thresholds**, from fault-free runs after the switch (trajectories x temperatures x seeds of
   :data:`FREE`): for r_PS and r_AB the least line c0 + c1 D above every |r| of the samples where
   the core would read them (AfterSwitch.models_valid)
   (D: the fused model's travel in the window), for r_F the least line c0 + c1 |v|; each line
   through the largest |r| of 12 bins of its abscissa, times the margin :data:`MARGIN`;
2. **table**, from second faults at ``T2`` (offsets of p_A, p_B, p_P, p_S, both signs, the
   magnitudes of :data:`OFFSET_FS`, on every trajectory at 20 and 60 degC): per spool direction the
   most deflected z = r / threshold of each residual after the onset (the direction kept for W
   samples, as the diagnosis memorises it), combined over the runs that raised a symptom there as
   the first table is (servoaxis.design.symptom_table.combine: '+'/'-' beyond the threshold in every
   run, '0' below 0.9 in every run, weak if only the sign holds, 'x' otherwise).

Writes src/faultmanager/data/second_level.json (the core reads it when imported) and
docs/second_level_table.md (the table against what the models predict).
"""

import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from faultmanager.classes import SENSORS
from faultmanager.second_level import PHYSICS_TABLE, RESIDUALS, TABLE2_CLASSES
from faultmanager.symptoms import direction_of

from ..paths import CORE_DATA, DOCS
from .symptom_table import combine

TRAJECTORIES = {
    "sine": {"kind": "sine", "amplitude": 0.06},
    "triangle": {"kind": "triangle", "amplitude": 0.06},
    "multisine": {"kind": "multisine", "offset": 0.15, "amplitude": 0.06, "frequencies": [0.13, 0.31, 0.57, 1.1]},
    "trapezoid": {"kind": "trapezoid"},
}
T1 = 10.0  #: onset of the first fault (y +2 cm) [s]
T2 = 20.0  #: onset of the second fault [s]
FREE = {"temperatures": (20.0, 40.0, 60.0), "seeds": (301, 302), "stop": 80.0}
OFFSET_FS = (0.01, 0.03)
INJECT_TEMPERATURES = (20.0, 60.0)
FS = 160e5
MARGIN = 1.5


def scenario(traj, T_C, seed, stop, second=None, trajectories=TRAJECTORIES, load=None):
    """The scenario dict of one run (y offset +2 cm at T1, optionally a second fault and a load
    profile, servoaxis.sim.loads) on the trajectory named ``traj`` of ``trajectories``."""
    plant = {
        "fault_sensor": 7,
        "fault_kind": 1,
        "fault_magnitude": 0.02,
        "fault_time": T1,
        "noise_seed": int(seed),
        "T_P_start": 273.15 + T_C,
    }
    return {
        "name": "second-level",
        "stop_time": stop,
        "trajectory": dict(trajectories[traj]),
        "plant": plant,
        "use_fault_manager": "core",
        "second_fault": second,
        "load": None if load is None else dict(load),
    }


def simulate(sc, fmu_dir=None):
    from ..sim.master import Scenario
    from ..sim.master import simulate as _simulate

    return _simulate(Scenario.from_dict(sc), fmu_dir=fmu_dir, record=list(SENSORS) + ["u"])


def replay(res, hook, thresholds=None):
    """Run a recorded run through a fresh Manager, calling ``hook(m, k)`` after every sample."""
    from faultmanager import Manager, Params

    m = Manager(Params(u_available=True))
    if thresholds is not None:
        sl = m.after.second
        sl.c0 = [float(thresholds[n][0]) for n in RESIDUALS]
        sl.c1 = [float(thresholds[n][1]) for n in RESIDUALS]
    cols = [np.asarray(res[s], float).tolist() for s in SENSORS]
    u = np.asarray(res["u"], float).tolist()
    for k in range(len(u)):
        m.step(*[c[k] for c in cols], u[k - 1] if k else 0.0)
        hook(m, k)
    return m


def _armed(a):
    """The samples the thresholds are for: those where the core lets the models' residuals raise
    a symptom (AfterSwitch.models_valid: armed, clear of the stops, the model valid, the
    corrections learned at this spool position), read from the core, not restated here."""
    return a.active and a.models_valid


def free_samples(job):
    """(D, |r_PS|, |r_AB|, |v|, |r_F|) of the armed samples of one fault-free run after the switch."""
    traj, T_C, seed, stop, fmu_dir = job
    res = simulate(scenario(traj, T_C, seed, stop), fmu_dir)
    out = []

    def hook(m, k):
        a = m.after
        if _armed(a):
            s = a.second.sums
            out.append((s[2], abs(s[0]), abs(s[1]), abs(a.force.psi[2]), abs(a.force.r)))

    m = replay(res, hook)
    S = np.asarray(out)
    return {
        "trajectory": traj,
        "T_C": T_C,
        "seed": seed,
        "samples": S.tolist(),
        "max_abs": {"r_PS": float(S[:, 1].max()), "r_AB": float(S[:, 2].max()), "r_F": float(S[:, 4].max())},
        "second_fault_class_end": int(m.second_fault_class),
    }


def least_line(x, y, bins=12):
    """(c0, c1) >= 0 of the least line above the largest y of each of ``bins`` quantile bins of x
    (the smallest mean of c0 + c1 x over the bins' maxima among the lines through pairs of them)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    edges = np.unique(np.quantile(x, np.linspace(0.0, 1.0, bins + 1)))
    px, py = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (x >= lo) & (x <= hi)
        if sel.any():
            i = np.argmax(y[sel])
            px.append(x[sel][i])
            py.append(y[sel][i])
    px, py = np.array(px), np.array(py)
    best = (float(py.max()), 0.0)
    cost = best[0]
    for i in range(len(px)):
        for j in range(i + 1, len(px)):
            if px[j] == px[i]:
                continue
            c1 = (py[j] - py[i]) / (px[j] - px[i])
            if c1 < 0.0:
                continue
            c0 = float(np.max(py - c1 * px))
            if c0 < 0.0:
                continue
            m = c0 + c1 * float(px.mean())
            if m < cost:
                best, cost = (c0, float(c1)), m
    return best


def thresholds_from(samples, margin=MARGIN):
    """The three threshold lines (margin times the least lines) from the armed fault-free samples."""
    S = np.asarray(samples, float)
    out = {}
    for name, (xi, yi) in zip(RESIDUALS, ((0, 1), (0, 2), (3, 4))):
        c0, c1 = least_line(S[:, xi], S[:, yi])
        out[name] = (margin * c0, margin * c1)
    return out


def injection_pattern(job):
    """Per direction the most deflected z of each residual after the onset of the second fault."""
    traj, T_C, seed, stop, name, fs, thresholds, fmu_dir = job
    sensor, sign = name[:3], (1.0 if name.endswith("pos") else -1.0)
    second = {"sensor": sensor, "kind": 1, "magnitude": sign * fs * FS, "time": T2}
    res = simulate(scenario(traj, T_C, seed, stop, second), fmu_dir)
    k2 = int(round(T2 / 1e-3))
    ext = [None, None]
    first = [None]

    def hook(m, k):
        a = m.after
        if k < k2 or not _armed(a):
            return
        sl = a.second
        z = list(sl.z)
        if first[0] is None and any(abs(v) > 1.0 for v in z):
            first[0] = (k - k2) * 1e-3
        d = direction_of(sl.run, sl.W)
        if d < 0:
            return
        if ext[d] is None:
            ext[d] = [0.0] * len(z)
        for i, v in enumerate(z):
            if abs(v) > abs(ext[d][i]):
                ext[d][i] = v

    m = replay(res, hook, thresholds)
    return {
        "class": name,
        "trajectory": traj,
        "T_C": T_C,
        "fs": fs,
        "first_symptom_s": first[0],
        "extreme_z": {"pos": ext[0], "neg": ext[1]},
        "diagnosed": int(m.second_fault_class),
    }


def table_from(runs):
    """Combine the runs' extreme z per class, direction and residual (symptom_table.combine)."""
    table = {}
    for name in TABLE2_CLASSES:
        mine = [r for r in runs if r["class"] == name and r["first_symptom_s"] is not None]
        row = {}
        for key in ("pos", "neg"):
            zs = [r["extreme_z"][key] for r in mine if r["extreme_z"][key] is not None]
            hit = [z for z in zs if any(abs(v) > 1.0 for v in z)]
            use = hit or zs
            row[key] = [combine([z[i] for z in use]) for i in range(len(RESIDUALS))]
        table[name] = row
    return table


def derive(fmu_dir=None, workers=2, quick=False, verbose=True):
    """Thresholds from the fault-free runs, then the table from the injections."""
    trajs = ["sine"] if quick else list(TRAJECTORIES)
    temps = (40.0,) if quick else FREE["temperatures"]
    seeds = FREE["seeds"][:1] if quick else FREE["seeds"]
    stop = 40.0 if quick else FREE["stop"]
    jobs = [(t, T, s, stop, fmu_dir) for t in trajs for T in temps for s in seeds]
    with ProcessPoolExecutor(workers) as ex:
        free = list(ex.map(free_samples, jobs))
    samples = [s for r in free for s in r["samples"]]
    thr = thresholds_from(samples)
    if verbose:
        print(f"thresholds from {len(free)} fault-free runs, {len(samples)} armed samples: {thr}", flush=True)
    fss = OFFSET_FS[:1] if quick else OFFSET_FS
    itemps = (40.0,) if quick else INJECT_TEMPERATURES
    jobs = [
        (t, T, 401, T2 + 4.0, name, fs, thr, fmu_dir)
        for name in TABLE2_CLASSES
        for t in trajs
        for T in itemps
        for fs in fss
    ]
    with ProcessPoolExecutor(workers) as ex:
        runs = list(ex.map(injection_pattern, jobs))
    if verbose:
        for r in runs:
            print(
                f"{r['class']:16s} {r['trajectory']:10s} T {r['T_C']:.0f} {100 * r['fs']:g} % FS first "
                f"{r['first_symptom_s']} diagnosed {r['diagnosed']} pos {r['extreme_z']['pos']} "
                f"neg {r['extreme_z']['neg']}",
                flush=True,
            )
    return thr, table_from(runs), runs, free


def _fmt(e):
    return {1: "+", -1: "-", 0: "0", None: "x", 0.5: "(+)", -0.5: "(-)"}[e]


def write_markdown(thr, table, runs, free, path):
    """docs/second_level_table.md: the derived table against what the models predict."""
    lines = [
        "# Second-level fault-symptom table (after the switch to the soft sensor)",
        "",
        "Generated by `servoaxis symptom-table --second-level` (src/servoaxis/design/second_level_table.py): "
        f"a +2 cm offset of y at {T1:g} s switches y_C to the soft sensor, a second sensor offset follows at "
        f"{T2:g} s; every run replayed through the core. Residuals (faultmanager.second_level): r_PS the p_P "
        "model minus the p_S model of the supply-fed chamber, r_AB chamber A minus chamber B, r_F the force "
        "balance. Per direction ('ext' y_V > 0, 'ret' y_V < 0): '+'/'-' beyond the threshold in every run "
        "that raised a symptom, '0' below 0.9 of it in every such run, '(+)'/'(-)' the sign holds but not "
        "the size, 'x' the sign changes.",
        "",
        f"Thresholds (margin {MARGIN:g} over {len(free)} fault-free runs after the switch: trajectories "
        f"{', '.join(TRAJECTORIES)}, {', '.join(f'{t:g}' for t in FREE['temperatures'])} degC, seeds "
        f"{', '.join(str(s) for s in FREE['seeds'])}, {FREE['stop'] - T1:g} s after the switch each):",
        "",
        "| residual | c0 | c1 |",
        "| --- | --- | --- |",
    ]
    units = {
        "r_PS": ("um", "um/m of travel", 1e6, 1e6),
        "r_AB": ("um", "um/m of travel", 1e6, 1e6),
        "r_F": ("N", "N/(m/s)", 1.0, 1.0),
    }
    for name in RESIDUALS:
        u0, u1, s0, s1 = units[name]
        lines.append(f"| {name} | {thr[name][0] * s0:.4g} {u0} | {thr[name][1] * s1:.4g} {u1} |")
    lines += [
        "",
        "Largest fault-free |r| per run (r_PS, r_AB in um, r_F in N; the class the run ended with, "
        "with the thresholds in force when it ran):",
        "",
        "| trajectory | degC | seed | r_PS | r_AB | r_F | second_fault_class |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in free:
        mx = r.get("max_abs", {})
        lines.append(
            f"| {r['trajectory']} | {r['T_C']:g} | {r['seed']} | {1e6 * mx.get('r_PS', 0):.1f} | "
            f"{1e6 * mx.get('r_AB', 0):.1f} | {mx.get('r_F', 0):.1f} | {r.get('second_fault_class_end')} |"
        )
    lines += [
        "",
        "| fault | predicted ext | predicted ret | derived ext r_PS r_AB r_F | derived ret r_PS r_AB r_F |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name in TABLE2_CLASSES:
        ph = PHYSICS_TABLE[name]
        row = table[name]
        lines.append(
            f"| {name} | {' '.join(_fmt(e) for e in ph['pos'])} | {' '.join(_fmt(e) for e in ph['neg'])} | "
            f"{' '.join(_fmt(e) for e in row['pos'])} | {' '.join(_fmt(e) for e in row['neg'])} |"
        )
    lines += [
        "",
        "## Runs",
        "",
        "| class | trajectory | degC | % FS | first symptom [s] | diagnosed | ext z | ret z |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in runs:

        def zs(z):
            return "not seen" if z is None else " ".join(f"{v:+.2f}" for v in z)

        f = "-" if r["first_symptom_s"] is None else f"{r['first_symptom_s']:.3f}"
        lines.append(
            f"| {r['class']} | {r['trajectory']} | {r['T_C']:g} | {100 * r['fs']:g} | {f} | "
            f"{r['diagnosed']} | "
            f"{zs(r['extreme_z']['pos'])} | {zs(r['extreme_z']['neg'])} |"
        )
    Path(path).write_text("\n".join(lines) + "\n")


def run(a):
    """``servoaxis symptom-table --second-level``: derive and write data/second_level.json and the doc."""
    out = Path(a.out) if a.out and not a.out.endswith("symptom_table.json") else CORE_DATA / "second_level.json"
    doc = Path(a.doc) if a.doc and not a.doc.endswith("fault_symptom_table.md") else DOCS / "second_level_table.md"
    thr, table, runs, free = derive(a.fmu_dir, a.workers, a.quick)
    old = json.loads(out.read_text()) if out.exists() else {}
    data = {
        "thresholds": {k: list(v) for k, v in thr.items()},
        "table": table,
        "runs": runs,
        "free_runs": [{k: v for k, v in r.items() if k != "samples"} | {"n_samples": len(r["samples"])} for r in free],
        "margin": MARGIN,
        "T1": T1,
        "T2": T2,
        "trajectories": TRAJECTORIES,
    }
    if "sigma" in old:
        data["sigma"] = old["sigma"]
    out.write_text(json.dumps(data, indent=1))
    write_markdown(thr, table, runs, free, doc)
    print(f"written {out}, {doc}")
