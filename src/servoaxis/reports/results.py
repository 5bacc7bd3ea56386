"""Markdown summaries of the committed campaigns against their issues' targets (docs/results/).

``servoaxis results KIND RESULTS.csv --out FILE.md``, KIND one of

* ``variants``   campaigns/variants.toml: plant variants commissioned from their own recordings;
* ``envelope``   campaigns/envelope.toml: quiet over the operating envelope, y offsets in every state;
* ``never_harm`` campaigns/never_harm.toml: mismatched plants and spool-sensor faults, never worse;
* ``issue13_table`` campaigns/issue13_table.toml: the operations of issue 13's table, rerun.

Every figure is computed from the results file; nothing is typed in.
"""

import math

import numpy as np

from ..campaigns import read_results
from ..campaigns.summary import isolation_correct


def _f(v, fmt="{:.3g}"):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt.format(v)


def _ms(v):
    return _f(None if v is None or (isinstance(v, float) and math.isnan(v)) else v * 1e3, "{:.0f} ms")


def _mm(v):
    return _f(None if v is None or (isinstance(v, float) and math.isnan(v)) else v * 1e3, "{:.2f} mm")


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "| " + " | ".join("---" for _ in header) + " |"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _ok(df):
    return df[df["status"] == "ok"] if "status" in df else df


def _col(df, name):
    return df[name] if name in df else np.full(len(df), np.nan)


def _alarm_hours(df):
    ff = df[df["expected"] == "fault_free"]
    return int(np.nansum(_col(ff, "false_alarms"))), float(np.nansum(_col(ff, "fault_free_time"))) / 3600.0


def _switched(df):
    return df[_col(df, "switch_time").notna()]


def variants_md(df):
    """Per variant: commissioning time, false alarms, the +2 cm y offset, 1 % offsets."""
    df = _ok(df)
    rows, worst = [], {}
    for key, g in sorted(df.groupby("variant"), key=lambda kv: str(kv[0])):
        alarms, hours = _alarm_hours(g)
        y2 = g[g["group"].str.endswith("_y_2cm")]
        off = g[g["group"].str.endswith("_offsets_1pct")]
        det = float(np.mean(off["detected"] > 0.5)) if len(off) else None
        iso = (
            float(np.mean([isolation_correct(e, d) for e, d in zip(off["expected"], off["diagnosed"])]))
            if len(off)
            else None
        )
        delay = float(np.nanmax(y2["detection_delay"])) if len(y2) else None
        rms = float(np.nanmax(y2["y_C_rms_10s"])) if len(y2) and y2["y_C_rms_10s"].notna().any() else None
        sw_ff = len(_switched(g[g["expected"] == "fault_free"]))
        row = {
            "variant": key,
            "group": str(g["group"].iloc[0]).split("_")[0],
            "commission_s": float(np.nanmax(_col(g, "commission_seconds"))),
            "alarms": alarms,
            "hours": hours,
            "switches_ff": sw_ff,
            "y_delay": delay,
            "y_rms": rms,
            "det": det,
            "iso": iso,
        }
        rows.append(row)
        for k in ("commission_s", "alarms", "switches_ff", "y_delay", "y_rms"):
            if row[k] is not None and (k not in worst or row[k] > worst[k][0]):
                worst[k] = (row[k], row["group"])
        for k in ("det", "iso"):
            if row[k] is not None and (k not in worst or row[k] < worst[k][0]):
                worst[k] = (row[k], row["group"])
    lines = [
        "| variant | commissioning | false alarms (fault-free) | switches (fault-free) "
        "| +2 cm y: detection delay (max) "
        "| y_C RMS over 10 s (max) | 1 % offsets detected | isolated |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r['group']} ({r['variant']}) | {r['commission_s']:.0f} s | {r['alarms']} in {r['hours'] * 60:.1f} min "
            f"| {r['switches_ff']} | {_ms(r['y_delay'])} | {_mm(r['y_rms'])} "
            f"| {_f(r['det'], '{:.0%}')} | {_f(r['iso'], '{:.0%}')} |"
        )
    lines.append("")
    lines.append("Worst case of each: " + "; ".join(f"{k} {_f(v[0])} ({v[1]})" for k, v in worst.items()))
    return "\n".join(lines)


def envelope_md(df):
    """False alarms, switches and model_not_valid time per group; the y offsets' detection delays."""
    df = _ok(df)
    rows = []
    for name, g in df.groupby("group", sort=False):
        ff = g[g["expected"] == "fault_free"]
        faulty = g[g["expected"] != "fault_free"]
        diag = faulty["diagnosed"].value_counts().to_dict() if len(faulty) else {}
        rows.append(
            [
                name,
                len(g),
                f"{np.nansum(_col(g, 'fault_free_time')) / 60:.1f} min",
                int(np.nansum(_col(ff, "false_alarms"))),
                len(_switched(ff)),
                f"{np.nansum(_col(g, 'model_not_valid_time')) / max(np.nansum(_col(g, 'duration')), 1e-9):.1%}",
                (
                    "-"
                    if not len(faulty)
                    else f"{np.mean(faulty['detected'] > 0.5):.0%} / {_ms(np.nanmax(faulty['detection_delay']))}"
                ),
                ", ".join(f"{k} {v}" for k, v in diag.items()) or "-",
            ]
        )
    alarms, hours = _alarm_hours(df)
    head = (
        f"Fault-free operation: {hours:.2f} h, {alarms} false alarm(s), "
        f"{len(_switched(df[df['expected'] == 'fault_free']))} switch(es); "
        f"classes shown in fault-free runs other than 0/98: {_other_classes(df)}."
    )
    return (
        head
        + "\n\n"
        + _table(
            [
                "group",
                "runs",
                "fault-free time",
                "false alarms",
                "switches",
                "model not valid",
                "y offsets detected / max delay",
                "diagnosed",
            ],
            rows,
        )
    )


def _other_classes(df):
    ff = df[df["expected"] == "fault_free"]
    seen = set(str(x) for x in ff.get("diagnosed", []) if isinstance(x, str) and x not in ("fault_free",))
    return ", ".join(sorted(seen)) or "none"


def never_harm_md(df):
    """Switches and the control error with the FaultManager against the same run without it."""
    df = _ok(df)
    rows = []
    for name, g in df.groupby("group", sort=False):
        ratio = _col(g, "tracking_rms_all") / _col(g, "tracking_rms_all_without")
        rows.append(
            [
                name,
                len(g),
                len(_switched(g)),
                f"{np.nanmax(ratio):.4f}",
                ", ".join(f"{k} {v}" for k, v in g["diagnosed"].value_counts().to_dict().items())
                if "diagnosed" in g and g["diagnosed"].notna().any()
                else "-",
            ]
        )
    sw = len(_switched(df))
    ratio = _col(df, "tracking_rms_all") / _col(df, "tracking_rms_all_without")
    head = (
        f"{len(df)} runs, {sw} switch(es) to the soft sensor; control error RMS with the FaultManager / without it: "
        f"max {np.nanmax(ratio):.4f}."
    )
    return head + "\n\n" + _table(["group", "runs", "switches", "control error ratio (max)", "classes reported"], rows)


def issue13_table_md(df):
    """The operations of issue 13's table, one row per group: alarms, reported classes, switches, the
    time without a model, and the control error against the same run without a FaultManager."""
    df = _ok(df)
    rows = []
    for name, g in df.groupby("group", sort=False):
        ff = g[g["expected"] == "fault_free"]
        ratio = _col(g, "tracking_rms_all") / _col(g, "tracking_rms_all_without")
        classes = g["diagnosed"].dropna().value_counts().to_dict() if "diagnosed" in g else {}
        rows.append(
            [
                name,
                len(g),
                int(np.nansum(_col(ff, "false_alarms"))),
                ", ".join(f"{k} {v}" for k, v in classes.items()) or "none",
                len(_switched(g)),
                _f(np.nanmax(_col(g, "model_not_valid_time")), "{:.1f} s"),
                f"{_mm(np.nanmax(_col(g, 'tracking_rms_all')))} / "
                f"{_mm(np.nanmax(_col(g, 'tracking_rms_all_without')))}",
                _f(np.nanmax(ratio), "{:.4f}"),
            ]
        )
    header = [
        "operation",
        "runs",
        "false alarms",
        "classes reported",
        "switches",
        "model_not_valid (max)",
        "control error RMS with / without (max)",
        "ratio (max)",
    ]
    return _table(header, rows)


KINDS = {
    "variants": variants_md,
    "envelope": envelope_md,
    "never_harm": never_harm_md,
    "issue13_table": issue13_table_md,
}


def add_arguments(ap):
    ap.add_argument("kind", choices=list(KINDS))
    ap.add_argument("results", help="the campaign's results CSV")
    ap.add_argument("--out", help="markdown file (default: print)")


def run(a):
    text = KINDS[a.kind](read_results(a.results))
    if a.out:
        from pathlib import Path

        Path(a.out).write_text(text + "\n")
        print(a.out)
    else:
        print(text)
