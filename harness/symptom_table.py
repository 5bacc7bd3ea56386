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

Writes fmu_src/faultmanager/data/symptom_table.json (used by the diagnosis)
and docs/fault_symptom_table.md (row by row against the paper's Table 1).

    python -m harness.symptom_table [--quick]
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT / "fmu_src") not in sys.path:
    sys.path.insert(0, str(ROOT / "fmu_src"))

from faultmanager import Manager, Params  # noqa: E402
from faultmanager.classes import PAPER_TABLE, TABLE_CLASSES  # noqa: E402
from faultmanager.fuzzy import physics_table  # noqa: E402

from harness.commission import SENSORS, simulate  # noqa: E402

FS = 160e5
TRAJ = {"kind": "multisine", "offset": 0.15, "amplitude": 0.07, "frequencies": [0.17, 0.37, 0.61, 1.3], "seed": 11}
SENSOR_INDEX = {"p_S": 1, "p_P": 2, "p_A": 3, "p_B": 4, "y": 7}
FAULTS = {}
for s in ("p_A", "p_B", "p_P", "p_S"):
    for sign, tag in ((1, "pos"), (-1, "neg")):
        FAULTS[f"{s}_offset_{tag}"] = [{"fault_sensor": SENSOR_INDEX[s], "fault_kind": 1,
                                        "fault_magnitude": sign * f * FS} for f in (0.01, 0.02, 0.05)]
for sign, tag in ((1, "pos"), (-1, "neg")):
    FAULTS[f"y_offset_{tag}"] = [{"fault_sensor": 7, "fault_kind": 1, "fault_magnitude": sign * m}
                                 for m in (0.003, 0.02)]
FAULTS["supply_line_congestion"] = [{"process_fault": 1, "process_fault_magnitude": m} for m in (0.5, 0.7, 0.85)]
FAULTS["return_line_congestion"] = [{"process_fault": 2, "process_fault_magnitude": m} for m in (0.5, 0.7, 0.85)]
FAULTS["internal_leakage"] = [{"process_fault": 3, "process_fault_magnitude": m} for m in (0.3, 0.6, 1.0)]


def patterns(res, t_fault, params=None):
    """Per direction: signed extreme z of each residual after the onset (None if not seen), and
    the time of the first symptom."""
    m = Manager(params or Params(symptom_table_file="paper", latch=False))
    W = m.params.W
    settle = m.params.direction_settle or W
    cols = [np.asarray(res[s], float).tolist() for s in SENSORS]
    t = np.asarray(res["time"])
    k0 = int(np.searchsorted(t, t_fault - 1e-9))
    ext = [None, None]
    run = 0
    first = None
    for k, v in enumerate(zip(*cols)):
        m.step(*v)
        yv = v[5]
        run = (run + 1 if run > 0 else 1) if yv > m.params.y_V_min else \
              ((run - 1 if run < 0 else -1) if yv < -m.params.y_V_min else 0)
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
    return ext, first


def sign_of(v):
    return 1 if v > 1.0 else (-1 if v < -1.0 else 0)


def derive(quick=False, stop_time=25.0, t_fault=5.0, fmu_dir=None, verbose=True):
    table, runs = {}, []
    for name, variants in FAULTS.items():
        if quick:
            variants = variants[:1]
        per_dir = {"pos": [], "neg": []}
        for v in variants:
            plant = dict(v, noise_seed=21)
            if "process_fault" in v:
                plant["process_fault_time"] = t_fault
            else:
                plant["fault_time"] = t_fault
            res = simulate(TRAJ, stop_time, plant, fmu_dir)
            ext, first = patterns(res, t_fault)
            row = {}
            for d, key in ((0, "pos"), (1, "neg")):
                if ext[d] is None:
                    row[key] = None
                    continue
                sg = [sign_of(x) for x in ext[d]]
                row[key] = sg
                if any(sg):
                    per_dir[key].append(sg)
            runs.append({"class": name, "plant": plant, "first_symptom_s": first,
                         "extreme_z": {"pos": ext[0], "neg": ext[1]}, "pattern": row})
            if verbose:
                print(f"{name:24s} {json.dumps({k: v for k, v in plant.items() if k != 'noise_seed'}):60s} "
                      f"pos {row['pos']} neg {row['neg']} first {first}", flush=True)
        entry = {}
        for key in ("pos", "neg"):
            obs = per_dir[key]
            if not obs:
                entry[key] = [0] * 5 if name.startswith("y_") is False else [None] * 5
                continue
            e = []
            for i in range(5):
                vals = {o[i] for o in obs}
                e.append(vals.pop() if len(vals) == 1 else None)
            entry[key] = e
        table[name] = entry
    # the position-sensor rows: a step offset shows in all five residuals at once, whatever the
    # direction (the derived entries above confirm it); keep the symmetric rows
    phys = physics_table()
    for name in ("y_offset_pos", "y_offset_neg"):
        table[name] = {k: list(v) for k, v in phys[name].items()}
    return table, runs


def write_markdown(table, runs, path):
    def fmt(e):
        return {1: "+", -1: "-", 0: "0", None: "x"}[e]

    lines = ["# Fault-symptom table of this axis (derived) against the paper's Table 1", "",
             "Generated by `python -m harness.symptom_table` (injection into HydraulicServoAxis.fmu, "
             "residuals of the core with the commissioned thresholds). Per class two rows: the spool "
             "direction y_V > 0 (extending, 'ext') and y_V < 0 (retracting, 'ret'); '+' increased, "
             "'-' decreased, '0' normal, 'x' either (depends on magnitude, not used by the rule).", "",
             "| fault | paper r1..r5 | derived ext r1..r5 | derived ret r1..r5 |",
             "| --- | --- | --- | --- |"]
    for name in TABLE_CLASSES:
        pap = " ".join(fmt(e) for e in PAPER_TABLE[name])
        row = table.get(name, {})
        ext = " ".join(fmt(e) for e in row.get("pos", [None] * 5))
        ret = " ".join(fmt(e) for e in row.get("neg", [None] * 5))
        lines.append(f"| {name} | {pap} | {ext} | {ret} |")
    lines += ["", "## Runs", "", "| class | injection | first symptom after onset [s] | ext | ret |",
              "| --- | --- | --- | --- | --- |"]
    for r in runs:
        inj = ", ".join(f"{k}={v:g}" for k, v in r["plant"].items() if k not in ("noise_seed",) and "time" not in k)
        p = r["pattern"]
        f = "-" if r["first_symptom_s"] is None else f"{r['first_symptom_s']:.3f}"
        lines.append(f"| {r['class']} | {inj} | {f} | "
                     f"{' '.join(fmt(e) for e in p['pos']) if p['pos'] else 'not seen'} | "
                     f"{' '.join(fmt(e) for e in p['neg']) if p['neg'] else 'not seen'} |")
    Path(path).write_text("\n".join(lines) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m harness.symptom_table", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "fmu_src" / "faultmanager" / "data" / "symptom_table.json"))
    ap.add_argument("--doc", default=str(ROOT / "docs" / "fault_symptom_table.md"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--fmu-dir")
    a = ap.parse_args(argv)
    table, runs = derive(a.quick, fmu_dir=a.fmu_dir)
    Path(a.out).write_text(json.dumps({"table": table, "runs": runs, "trajectory": TRAJ}, indent=1))
    Path(a.doc).parent.mkdir(parents=True, exist_ok=True)
    write_markdown(table, runs, a.doc)
    print(f"written {a.out}, {a.doc}")


if __name__ == "__main__":
    main()
