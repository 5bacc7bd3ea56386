"""The fault-symptom table this axis really produces, derived by fault injection.

Injects every fault class of Table 1 into the plant FMU (both signs, several
magnitudes; a multisine trajectory moves the piston both ways), evaluates the
five residuals with the core's own parity equations, adaptive thresholds and
direction memory (faultmanager.parity / fuzzy), and records per spool
direction ("pos": y_V > 0, extending; "neg": y_V < 0, retracting) the sign
of the most deflected value of each residual after the fault onset (the
same statistic the on-line diagnosis memorises). Per class and direction the
entries of the magnitudes that showed any symptom in that direction are
combined: all the same -> that sign; 0 at some magnitudes and a deflection at
others -> None (either; the entry does not count in the rule); conflicting
signs -> None.

The same is recorded for the long window (r_L / thr_L, only while the spool has kept its direction
for W_long samples) and combined into a second table, ``table_long`` (table_from_runs(runs, "long")),
which the diagnosis reads the long window's direction memory against. Spool-position (y_V) offsets
are injected too, for analysis only (EXTRA; no class of the table).

Writes src/faultmanager/data/symptom_table.json (used by the diagnosis)
and docs/fault_symptom_table.md (row by row against the paper's Table 1).

    servoaxis symptom-table [--quick]
"""

import argparse
import json
from pathlib import Path

import numpy as np

from faultmanager import Manager, Params
from faultmanager.classes import PAPER_TABLE, SENSORS, TABLE_CLASSES
from faultmanager.fuzzy import physics_table

from ..paths import CORE_DATA, DOCS
from ..sim.master import Scenario
from ..sim.master import simulate as _simulate


def simulate(trajectory, stop_time, plant=None, fmu_dir=None):
    """One closed-loop run of the plant (its faults in ``plant``) without a FaultManager."""
    sc = Scenario(
        name="symptom-table",
        stop_time=stop_time,
        trajectory=dict(trajectory),
        plant=dict(plant or {}),
        use_fault_manager="none",
    )
    return _simulate(sc, fmu_dir=fmu_dir)


FS = 160e5
#: the operating points: every trajectory kind of servoaxis/sim/trajectories.py (with the campaigns'
#: default multisine), fluid temperatures 20/40/60 degC, several noise seeds
TRAJECTORIES = {
    "multisine": {"kind": "multisine", "offset": 0.15, "amplitude": 0.06, "frequencies": [0.13, 0.31, 0.57, 1.1]},
    "sine": {"kind": "sine"},
    "triangle": {"kind": "triangle"},
    "steps": {"kind": "steps"},
}
TEMPERATURES_C = (20.0, 60.0)  # the ends of the commissioned range
OFFSET_FS = (0.005, 0.01, 0.03)
PROCESS_MAGNITUDES = (0.1, 0.3, 0.6)
SENSOR_INDEX = {"p_S": 1, "p_P": 2, "p_A": 3, "p_B": 4, "y_V": 6, "y": 7}
FAULTS = {}
for s in ("p_A", "p_B", "p_P", "p_S"):
    for sign, tag in ((1, "pos"), (-1, "neg")):
        FAULTS[f"{s}_offset_{tag}"] = [
            {"fault_sensor": SENSOR_INDEX[s], "fault_kind": 1, "fault_magnitude": sign * f * FS} for f in OFFSET_FS
        ]
for sign, tag in ((1, "pos"), (-1, "neg")):
    FAULTS[f"y_offset_{tag}"] = [
        {"fault_sensor": 7, "fault_kind": 1, "fault_magnitude": sign * m} for m in (0.003, 0.02)
    ]
#: recorded for analysis (not a class of the table): spool-position sensor offsets, 1 % / 3 % of y_V_max
EXTRA = {
    f"y_V_offset_{tag}": [
        {"fault_sensor": 6, "fault_kind": 1, "fault_magnitude": sign * f * 1e-3} for f in (0.01, 0.03)
    ]
    for sign, tag in ((1, "pos"), (-1, "neg"))
}
FAULTS["supply_line_congestion"] = [{"process_fault": 1, "process_fault_magnitude": m} for m in PROCESS_MAGNITUDES]
FAULTS["return_line_congestion"] = [{"process_fault": 2, "process_fault_magnitude": m} for m in PROCESS_MAGNITUDES]
FAULTS["internal_leakage"] = [{"process_fault": 3, "process_fault_magnitude": m} for m in PROCESS_MAGNITUDES]

#: combination of the runs' extreme normalised residuals z into one entry (see combine())
ZERO_BELOW = 0.9  # |z| below this in every run: "normal" (fault-free |z| <= 1/1.5 by the margin)
WEAK_FLOOR = 0.5  # weak "+": every run above -0.5 (the sign holds), some below threshold


def patterns(res, t_fault, params=None):
    """Per direction: signed extreme z of each residual after the onset (None if not seen), the time
    of the first symptom, and the same for the long window (z_L = r_L / thr_L, only while the spool
    has kept its direction for the whole long window, as the diagnosis memorises it)."""
    m = Manager(params or Params(symptom_table_file="paper", latch=False))
    W = m.params.W
    WL = int(m.params.W_long) if m.long else 0
    settle = m.params.direction_settle or W
    cols = [np.asarray(res[s], float).tolist() for s in SENSORS]
    t = np.asarray(res["time"])
    k0 = int(np.searchsorted(t, t_fault - 1e-9))
    ext = [None, None]
    extL = [None, None]
    run = 0
    first = None
    firstL = None
    dg = m.diagnoser
    for k, v in enumerate(zip(*cols)):
        m.step(*v)
        yv = v[5]
        run = (
            (run + 1 if run > 0 else 1)
            if yv > m.params.y_V_min
            else ((run - 1 if run < 0 else -1) if yv < -m.params.y_V_min else 0)
        )
        if k < k0:
            continue
        z = [ri / ti for ri, ti in zip(m.r, m.thr)]
        if first is None and any(abs(zi) > 1 for zi in z):
            first = t[k] - t_fault
        d = 0 if run >= settle else (1 if -run >= settle else -1)
        if d < 0:
            continue
        if ext[d] is None:
            ext[d] = [0.0] * 5
        for i in range(5):
            if abs(z[i]) > abs(ext[d][i]):
                ext[d][i] = z[i]
        if WL and abs(run) >= WL and k >= m._n_startup_long:
            zl = [ri / ti for ri, ti in zip(m.r_long, dg.thrL)]
            if firstL is None and any(abs(x) > 1 for x in zl):
                firstL = t[k] - t_fault
            if extL[d] is None:
                extL[d] = [0.0] * 5
            for i in range(5):
                if abs(zl[i]) > abs(extL[d][i]):
                    extL[d][i] = zl[i]
    return ext, first, extL, firstL


def sign_of(v):
    return 1 if v > 1.0 else (-1 if v < -1.0 else 0)


def combine(values):
    """One table entry from the extreme z of the runs (detected faults, direction seen):
    +1 / -1 if beyond the threshold in every run; 0 if below ZERO_BELOW in every run;
    +0.5 / -0.5 (weak: "increased or normal") if the sign holds in every run (no run beyond
    -WEAK_FLOOR) but not the size; None if the sign itself changes."""
    if not values:
        return None
    if all(v > 1.0 for v in values):
        return 1
    if all(v < -1.0 for v in values):
        return -1
    if all(abs(v) < ZERO_BELOW for v in values):
        return 0
    if all(v > -WEAK_FLOOR for v in values):
        return 0.5
    if all(v < WEAK_FLOOR for v in values):
        return -0.5
    return None


def _one(job):
    name, traj_name, T_C, variant, stop_time, t_fault, fmu_dir = job
    plant = dict(variant, noise_seed=21 + int(T_C), T_P_start=273.15 + T_C)
    if "process_fault" in variant:
        plant["process_fault_time"] = t_fault
    else:
        plant["fault_time"] = t_fault
    res = simulate(TRAJECTORIES[traj_name], stop_time, plant, fmu_dir)
    ext, first, extL, firstL = patterns(res, t_fault)
    return {
        "class": name,
        "trajectory": traj_name,
        "plant": plant,
        "first_symptom_s": first,
        "extreme_z": {"pos": ext[0], "neg": ext[1]},
        "first_symptom_long_s": firstL,
        "extreme_z_long": {"pos": extL[0], "neg": extL[1]},
        "pattern": {k: (None if ext[d] is None else [sign_of(x) for x in ext[d]]) for d, k in ((0, "pos"), (1, "neg"))},
    }


def derive(quick=False, stop_time=10.0, t_fault=5.0, fmu_dir=None, verbose=True, workers=2):
    """Run the injections (in ``workers`` processes) and combine them into the table."""
    from concurrent.futures import ProcessPoolExecutor

    jobs = []
    trajs = ["multisine"] if quick else list(TRAJECTORIES)
    temps = (40.0,) if quick else TEMPERATURES_C
    for name, variants in list(FAULTS.items()) + list(EXTRA.items()):
        for tn in trajs:
            for T_C in temps:
                if name.startswith("y_offset") and (tn != "multisine" or T_C != temps[0]):
                    continue  # symmetric rows (below); one operating point for the record
                if name in EXTRA and T_C != temps[0]:
                    continue  # analysis only: one temperature
                for v in variants[1:2] if quick else variants:
                    jobs.append((name, tn, T_C, v, stop_time, t_fault, fmu_dir))
    runs = []
    with ProcessPoolExecutor(workers) as ex:
        for i, r in enumerate(ex.map(_one, jobs)):
            runs.append(r)
            if verbose:
                print(
                    f"{i + 1}/{len(jobs)} {r['class']:24s} {r['trajectory']:11s} "
                    f"T {r['plant']['T_P_start'] - 273.15:.0f} "
                    f"{json.dumps({k: v for k, v in r['plant'].items() if 'fault' in k and 'time' not in k})} "
                    f"pos {r['pattern']['pos']} neg {r['pattern']['neg']} first {r['first_symptom_s']}",
                    flush=True,
                )
    return table_from_runs(runs), runs


def table_from_runs(runs, window="short"):
    """Combine the runs' extreme z per class, direction and residual (combine()). A run counts for a
    direction if the fault raised a symptom in that direction (a 0.5 % offset of p_A shows only while
    retracting: its extending rows say nothing about the size of the deflection); a direction in which
    no run raised a symptom is combined from all runs (entries 0 or weak).

    window "long": the same on the long window's extremes (``extreme_z_long``, z_L = r_L / thr_L), from
    the runs in which the fault was detected at all (short or long window); the long window's pattern
    differs from the short one's (e.g. a p_A offset enters the chamber-B models through the leakage
    term, W_long / W times more), so the diagnosis reads it against this table."""
    table = {}
    key_z = "extreme_z" if window == "short" else "extreme_z_long"
    for name in FAULTS:
        entry = {}
        if window == "short":
            mine = [r for r in runs if r["class"] == name and r["first_symptom_s"] is not None]
        else:
            mine = [
                r
                for r in runs
                if r["class"] == name
                and key_z in r
                and (r["first_symptom_s"] is not None or r.get("first_symptom_long_s") is not None)
            ]
        for key in ("pos", "neg"):
            zs = [r[key_z][key] for r in mine if r[key_z][key] is not None]
            hit = [z for z in zs if any(abs(v) > 1.0 for v in z)]
            use = hit or zs
            entry[key] = [combine([z[i] for z in use]) for i in range(5)]
        table[name] = entry
    phys = physics_table()
    for name in ("y_offset_pos", "y_offset_neg"):
        table[name] = {k: list(v) for k, v in phys[name].items()}
    return table


#: row by row: why the derived rows differ from (or agree with) the paper's Table 1. Residual
#: models (faultmanager.parity): r_1/r_2 chamber A (P->A edge with p_P / p_S while extending, A->T
#: edge while retracting); r_3/r_4 chamber B (B->T while extending, P->B edge with p_P / p_S while
#: retracting); r_5 chamber B (B->T) while extending and chamber A (A->T) while retracting.
#: r = y - yhat: a fault that makes a model predict a faster extension gives "-".
PHYSICS = {
    "supply_line_congestion": "The congestion sits between the p_P sensor and the valve's P port (plant "
    "model.c), so the P edge "
    "passes less flow than both supply models (p_P and p_S upstream of it) predict. Extending, P feeds A: "
    "r_1, r_2 '-', the B->T models see the true motion (0). Retracting, P feeds B: the piston retracts slower "
    "than r_3/r_4 predict, '+'; the A->T models 0. The paper's row (- - + + 0) is the union of the two "
    "directions; identical in substance.",
    "return_line_congestion": "Back pressure behind the T port: the outflow edge passes less than the models "
    "(tank at 0 Pa) predict. "
    "Extending, B drains: r_3, r_4, r_5 (all B->T) '-'; retracting, A drains: r_1, r_2, r_5 (A->T) '+'. "
    "The paper's row (+ + - - +) is the union; its r_5 '+' is our retracting r_5 (our r_5 changes chamber "
    "with the direction, so it is '-' while extending). Small severities show weakly (the return line is "
    "sized for the flow: 10 % lost area changes the back pressure little).",
    "internal_leakage": "Added laminar leakage across the piston, G (p_A - p_B). With this differential "
    "cylinder (A_A/A_B = 1.7) "
    "and the light load, p_B > p_A most of the time, so oil leaks from B into A: for the same valve flows "
    "the piston extends faster / retracts slower than every model (all of which carry only the nominal "
    "G_AB) predicts: all five residuals '+' (unequal, so not the position sensor), in both directions, "
    "growing with |p_A - p_B|. The paper's (- - + + 0) needs p_A > p_B (a load pushing against "
    "extension); the sign follows sign(p_A - p_B), hence weak or 'x' entries where the load changes it. "
    "This separates it from supply-line congestion here (which deflects only the supply-fed chamber).",
    "p_A_offset_pos": "Extending: sqrt(p_S - p_A) of r_1/r_2 drops by dp/(2 (p_S - p_A)), about 1.6 % at 1 % "
    "FS, so the "
    "models predict less inflow: '+', but often below threshold (weak entry). Retracting: sqrt(p_A) of the "
    "A->T models (r_1, r_2, r_5) rises by about 4-8 % at 1 % FS (p_A of 10-20 bar): faster predicted "
    "retraction, '+'. r_3/r_4 see p_A only through the leakage column G_AB (p_A - p_B): 0 while "
    "retracting, but while extending they (and r_5, a chamber-B model then) rise above threshold at "
    "3 % FS on some trajectories, hence weak '(+)' there (the commissioned leakage coefficient of the "
    "B models is a fitted value, larger than the physical one; cause not further isolated). Paper "
    "(+ + 0 0 +) = our retracting row.",
    "p_A_offset_neg": "Mirror image of p_A_offset_pos.",
    "p_B_offset_pos": "Extending: sqrt(p_B) of the B->T models (r_3, r_4, r_5) rises, faster predicted extension: '-'. "
    "Retracting: sqrt(p_S - p_B) of the P->B models (r_3, r_4) falls, slower predicted retraction: '-' "
    "(weaker: p_S - p_B is large); r_5 (chamber A while retracting) 0. Paper (0 0 - - -) = our extending "
    "row. Return-line congestion shares the extending row: only the retracting direction separates them.",
    "p_B_offset_neg": "Mirror image of p_B_offset_pos; shares its retracting row with supply-line congestion "
    "(0 0 + + 0): only the extending direction separates them.",
    "p_P_offset_pos": "p_P enters only the P-edge models that use it: r_1 while extending (more inflow to A "
    "predicted: '-') "
    "and r_3 while retracting (more inflow to B: faster predicted retraction, '+'). Paper (- 0 + 0 0) is "
    "the union of the two directions.",
    "p_P_offset_neg": "Mirror image of p_P_offset_pos.",
    "p_S_offset_pos": "As p_P with the p_S models: r_2 '-' while extending, r_4 '+' while retracting. Paper (0 "
    "- 0 + 0) is "
    "the union.",
    "p_S_offset_neg": "Mirror image of p_S_offset_pos.",
    "y_offset_pos": "A step of y enters every residual identically through y(k) - y(k-W): all five '+', equal, in both "
    "directions, for W samples: as the paper.",
    "y_offset_neg": "Mirror image of y_offset_pos.",
}


def _fmt_long(r, key, fmt):
    z = r.get("extreme_z_long", {}).get(key)
    return "not seen" if z is None else " ".join(fmt(sign_of(v)) for v in z)


def write_markdown(table, runs, path, table_long=None):
    def fmt(e):
        return {1: "+", -1: "-", 0: "0", None: "x", 0.5: "(+)", -0.5: "(-)"}[e]

    lines = [
        "# Fault-symptom table of this axis (derived) against the paper's Table 1",
        "",
        "Generated by `servoaxis symptom-table` (injection into HydraulicServoAxis.fmu, "
        "residuals of the core with the commissioned thresholds). Per class two rows: the spool "
        "direction y_V > 0 (extending, 'ext') and y_V < 0 (retracting, 'ret'); '+' increased, "
        "'-' decreased, '0' normal, '(+)'/'(-)' weak (the sign holds in every run, the size not: "
        "'increased or normal'), 'x' either (the sign changes between runs; not used by the rule). "
        f"Entries combine {len(runs)} injections: trajectories {', '.join(TRAJECTORIES)}, "
        f"{', '.join(f'{t:g}' for t in TEMPERATURES_C)} degC, "
        f"offsets {', '.join(f'{100 * f:g}' for f in OFFSET_FS)} % FS "
        f"both signs, process faults at severities {', '.join(f'{m:g}' for m in PROCESS_MAGNITUDES)}; "
        f"a run counts if the fault raised a symptom; '0' means |z| < {ZERO_BELOW} in every such run "
        "(z = r / threshold; fault-free |z| <= 1/1.5 by the commissioning margin).",
        "",
        "| fault | paper r1..r5 | derived ext r1..r5 | derived ret r1..r5 |",
        "| --- | --- | --- | --- |",
    ]
    for name in TABLE_CLASSES:
        pap = " ".join(fmt(e) for e in PAPER_TABLE[name])
        row = table.get(name, {})
        ext = " ".join(fmt(e) for e in row.get("pos", [None] * 5))
        ret = " ".join(fmt(e) for e in row.get("neg", [None] * 5))
        lines.append(f"| {name} | {pap} | {ext} | {ret} |")
    if table_long:
        lines += [
            "",
            "## Long window (W_long samples): the table the diagnosis reads the long residuals against",
            "",
            "The same combination on the long window's extremes z_L = r_L / thr_L (memorised only while the "
            "spool has kept its direction for the whole long window), from every run in which the fault was "
            "detected (short or long window). It differs from the short table where a fault enters a model "
            "through a term that integrates over the window (the leakage column: a p_A offset deflects the "
            "chamber-B models W_long / W times more). The diagnosis uses it when the short window's "
            "direction memory holds no symptom (see docs/core.md).",
            "",
            "| fault | long ext r1..r5 | long ret r1..r5 |",
            "| --- | --- | --- |",
        ]
        for name in TABLE_CLASSES:
            row = table_long.get(name, {})
            ext = " ".join(fmt(e) for e in row.get("pos", [None] * 5))
            ret = " ".join(fmt(e) for e in row.get("neg", [None] * 5))
            lines.append(f"| {name} | {ext} | {ret} |")
    lines += [
        "",
        "## Row by row against the paper's Table 1",
        "",
        "Residual models (`faultmanager.parity`): r_1/r_2 chamber A (P->A edge with p_P / p_S while "
        "extending, A->T edge while retracting); r_3/r_4 chamber B (B->T while extending, P->B edge with "
        "p_P / p_S while retracting); r_5 chamber B (B->T) while extending, chamber A (A->T) while "
        "retracting; r = y - yhat, so a fault that makes a model predict a faster extension gives '-'. "
        "The paper's table has one row per fault: it is, row by row, the union of our two directions "
        "(a long run shows both), except internal leakage (below).",
        "",
    ]
    for name in TABLE_CLASSES:
        lines.append(f"* **{name}**: {PHYSICS[name]}")
    lines += [
        "",
        "## Runs",
        "",
        "| class | trajectory | injection | first symptom after onset [s] | ext | ret | long ext | long ret |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in runs:
        inj = ", ".join(f"{k}={v:g}" for k, v in r["plant"].items() if k not in ("noise_seed",) and "time" not in k)
        p = r["pattern"]
        f = "-" if r["first_symptom_s"] is None else f"{r['first_symptom_s']:.3f}"
        lines.append(
            f"| {r['class']} | {r.get('trajectory', '')} | {inj} | {f} | "
            f"{' '.join(fmt(e) for e in p['pos']) if p['pos'] else 'not seen'} | "
            f"{' '.join(fmt(e) for e in p['neg']) if p['neg'] else 'not seen'} | "
            f"{_fmt_long(r, 'pos', fmt)} | {_fmt_long(r, 'neg', fmt)} |"
        )
    Path(path).write_text("\n".join(lines) + "\n")


def add_arguments(ap):
    """The options of ``servoaxis symptom-table``."""
    ap.add_argument(
        "--out",
        default=str(CORE_DATA / "symptom_table.json"),
        help="the table file the core reads (default: the core's data/symptom_table.json)",
    )
    ap.add_argument(
        "--doc",
        default=str(DOCS / "fault_symptom_table.md"),
        help="the markdown comparison with the paper's Table 1 (default docs/fault_symptom_table.md)",
    )
    ap.add_argument("--quick", action="store_true", help="a few short runs (a smoke test, not for use)")
    ap.add_argument("--fmu-dir", help="folder of the plant and controller FMUs (default build/fmus)")
    ap.add_argument("--workers", type=int, default=2, help="parallel simulations (default 2)")
    ap.add_argument("--from-runs", help="recombine the runs of an earlier output file (no simulation)")
    ap.add_argument(
        "--second-level",
        action="store_true",
        help="derive the second-level table instead (faults after the switch to the soft sensor; "
        "writes the core's data/second_level.json and docs/second_level_table.md)",
    )


def main(argv=None):
    ap = argparse.ArgumentParser(prog="servoaxis symptom-table", description=__doc__.splitlines()[0])
    add_arguments(ap)
    run(ap.parse_args(argv))


def run(a):
    """Derive the table (or recombine earlier runs) and write the table file and its markdown."""
    if getattr(a, "second_level", False):
        from .second_level_table import run as run_second

        return run_second(a)
    if a.from_runs:
        runs = json.loads(Path(a.from_runs).read_text())["runs"]
        table = table_from_runs(runs)
    else:
        table, runs = derive(a.quick, fmu_dir=a.fmu_dir, workers=a.workers)
    table_long = table_from_runs(runs, "long") if any("extreme_z_long" in r for r in runs) else None
    Path(a.out).write_text(
        json.dumps(
            {
                "table": table,
                "table_long": table_long,
                "runs": runs,
                "trajectories": TRAJECTORIES,
                "temperatures_C": TEMPERATURES_C,
                "zero_below": ZERO_BELOW,
                "weak_floor": WEAK_FLOOR,
            },
            indent=1,
        )
    )
    Path(a.doc).parent.mkdir(parents=True, exist_ok=True)
    write_markdown(table, runs, a.doc, table_long)
    print(f"written {a.out}, {a.doc}")


if __name__ == "__main__":
    main()
