"""``servoaxis report RESULTS.csv``: a campaign's results as one HTML page.

The page shows the issue's acceptance criteria, the summary table, the
isolation confusion matrix (table and PNG), the detection rate against
offset magnitude per sensor (one PNG each), and the fault-symptom table:
the paper's Table 1 against the table the FaultManager uses (derived by the
core, ``fmu_src/faultmanager/data/*.json``, when present) and against the
symptom patterns observed in the campaign at the moment of isolation. Every
number comes from the results file; figures are written beside the page.
"""

import html
import json
from pathlib import Path

from faultmanager.classes import PAPER_TABLE

from .. import campaigns as campaign
from ..campaigns import summary as campaign_summary
from ..paths import CORE_DATA, ROOT
from ..sim.metrics import class_names
from .html import figure, page, table

#: the paper's Table 1 (fault-symptom table): the core's reference copy.
PAPER_TABLE1 = PAPER_TABLE

_SYM = {1: "+", -1: "-", 0: "0"}


def _symbol(v):
    if v is None:
        return None
    if isinstance(v, str):
        v = v.strip().lower()
        return {
            "+": 1,
            "+1": 1,
            "1": 1,
            "increased": 1,
            "inc": 1,
            "-": -1,
            "-1": -1,
            "decreased": -1,
            "dec": -1,
            "reduced": -1,
            "0": 0,
            "normal": 0,
            "o": 0,
            "?": None,
            "x": None,
            "none": None,
            "null": None,
        }.get(v)
    try:
        return int(round(float(v)))
    except (TypeError, ValueError):
        return None


def _row(v):
    """A symptom row in any plausible encoding -> tuple of 5 (int or None for 'no evidence'), or None."""
    if isinstance(v, dict):
        for key in ("symptoms", "pattern", "row", "derived"):
            if key in v:
                return _row(v[key])
        keys = [k for k in (f"r_{i}" for i in range(1, 6)) if k in v]
        if len(keys) != 5:
            return None
        v = [v[k] for k in keys]
    if isinstance(v, str):
        compact = v.replace(" ", "").replace(",", "")
        v = list(compact) if len(compact) == 5 else v.replace(",", " ").split()
    if isinstance(v, (list, tuple)) and len(v) == 5:
        return tuple(_symbol(x) for x in v)
    return None


def _entry(v):
    """A table entry -> {"pos": row, "neg": row} (rows per valve direction y_V > 0 / y_V < 0)."""
    if isinstance(v, dict) and ("pos" in v or "neg" in v):
        pos, neg = _row(v.get("pos")), _row(v.get("neg"))
        pos, neg = (None if r is None or all(x is None for x in r) else r for r in (pos, neg))
        if pos is None and neg is None:
            return None
        return {"pos": pos or neg, "neg": neg or pos}
    row = _row(v)
    return None if row is None or all(x is None for x in row) else {"pos": row, "neg": row}


def derived_table(folder=None):
    """The fault-symptom table the FaultManager uses: ({class: {"pos": row, "neg": row}}, source).

    The core's derived table (``fmu_src/faultmanager/data/symptom_table.json``,
    or the first JSON file there that holds a table of 5-symptom rows keyed by
    class name, per valve direction or not); failing that, with ``folder`` not
    given, the core's built-in default (faultmanager.fuzzy.physics_table), the
    one its Manager falls back on. ({}, None) if neither is there.
    """
    explicit = folder is not None
    folder = Path(folder) if explicit else CORE_DATA
    if folder.is_dir():
        files = sorted(folder.glob("*.json"), key=lambda f: (f.name != "symptom_table.json", f.name))
        for path in files:
            try:
                data = json.loads(path.read_text())
            except (OSError, ValueError):
                continue
            table = _find_table(data)
            if table:
                return table, path
    if not explicit:
        try:
            from faultmanager.fuzzy import physics_table

            table = {k: _entry(v) for k, v in physics_table().items()}
            return table, "faultmanager.fuzzy.physics_table() (built-in default; no data/symptom_table.json)"
        except Exception:  # noqa: BLE001 - the core is optional for a report
            pass
    return {}, None


def _find_table(data, depth=0):
    names = set(PAPER_TABLE1) | set(class_names().values())
    if isinstance(data, dict):
        rows = {k: _entry(v) for k, v in data.items() if k in names}
        if sum(v is not None for v in rows.values()) >= 3:
            return rows
        if depth < 3:
            for v in data.values():
                found = _find_table(v, depth + 1)
                if found:
                    return found
    if isinstance(data, list) and depth < 3:
        rows = {}
        for item in data:
            if isinstance(item, dict):
                name = item.get("name") or item.get("class") or item.get("fault")
                if name in names and _entry(item) is not None:
                    rows[name] = _entry(item)
        if len(rows) >= 3:
            return rows
    return {}


def _pattern_text(row):
    return " ".join(_SYM.get(v, "?") for v in row) if row else "-"


def observed_table(df):
    """Per expected class and valve direction at isolation: the most frequent symptom pattern.

    Returns {class: {"pos"/"neg"/"any": {"pattern", "share", "n"}}}; "any" when
    the results do not record the direction.
    """
    out = {}
    col = "symptoms_isolation"
    if col not in df:
        return out
    ok = df[(df["status"] == "ok") & df[col].notna()].copy()
    if "direction_isolation" in ok:
        ok["_dir"] = ok["direction_isolation"].fillna("any")
    else:
        ok["_dir"] = "any"
    for (cls, direction), sub in ok.groupby(["expected", "_dir"]):
        counts = sub[col].value_counts()
        pattern = counts.index[0]
        out.setdefault(cls, {})[direction] = {
            "pattern": tuple({"+": 1, "-": -1}.get(ch, 0) for ch in pattern),
            "share": float(counts.iloc[0] / len(sub)),
            "n": int(len(sub)),
        }
    return out


def _cell(text, cls=None, title=None):
    attrs = (f" class='{cls}'" if cls else "") + (f" title='{html.escape(title)}'" if title else "")
    return f"<td{attrs}>{html.escape(str(text))}</td>"


def _raw_table(header, rows):
    out = ["<table>", "<tr>" + "".join(f"<th>{html.escape(str(h))}</th>" for h in header) + "</tr>"]
    out += ["<tr>" + "".join(row) + "</tr>" for row in rows]
    out.append("</table>")
    return "\n".join(out)


def _matches(row, reference):
    """Does a row agree with ``reference``, where the reference's None ('no evidence') matches anything?"""
    if row is None or reference is None:
        return row == reference
    return all(r is None or a is None or a == r for a, r in zip(row, reference))


def symptom_table_html(derived, derived_source, observed):
    header = ["class", "paper Table 1"]
    if derived:
        header += ["in use, y_V > 0", "in use, y_V < 0"]
    if observed:
        header += ["observed, y_V > 0", "observed, y_V < 0", "observed (direction not recorded)"]
    rows = []
    names = list(PAPER_TABLE1) + sorted((set(derived) | set(observed)) - set(PAPER_TABLE1) - {"fault_free"})
    for cls in names:
        paper = PAPER_TABLE1.get(cls)
        row = [_cell(cls, "l"), _cell(_pattern_text(paper) if paper else "(not in the paper)")]
        entry = derived.get(cls) if derived else None
        if derived:
            for direction in ("pos", "neg"):
                d = entry[direction] if entry else None
                same = paper is not None and d == paper
                row.append(
                    _cell(
                        _pattern_text(d) if d else ("no rule" if paper else "-"),
                        None if same or d is None else "diff",
                        None if same or d is None else "differs from the paper",
                    )
                )
        if observed:
            obs = observed.get(cls, {})
            for direction in ("pos", "neg", "any"):
                o = obs.get(direction)
                if not o:
                    row.append(_cell("-"))
                    continue
                reference = entry[direction if direction != "any" else "pos"] if entry else paper
                ok = _matches(o["pattern"], reference) or (
                    direction == "any" and entry is not None and _matches(o["pattern"], entry["neg"])
                )
                row.append(
                    _cell(
                        f"{_pattern_text(o['pattern'])} ({100 * o['share']:.0f} % of {o['n']})",
                        None if ok else "diff",
                        None if ok else "differs from the table in use",
                    )
                )
        rows.append(row)
    note = (
        "Symptoms of r_1 ... r_5: + increased, - decreased, 0 normal, ? no evidence (the rule ignores "
        "that residual). The paper's rows for supply_line_congestion and internal_leakage are identical, "
        "so the two cannot be told apart. "
    )
    if derived:
        src = derived_source
        if isinstance(src, Path) and src.is_relative_to(ROOT):
            src = src.relative_to(ROOT)
        note += (
            f"'In use': the table of the FaultManager's rules, per valve direction, from {src}; "
            "cells that differ from the paper are marked. "
        )
    else:
        note += "No fault-symptom table of the FaultManager found. "
    if observed:
        note += (
            "'Observed': the most frequent symptom pattern at the moment of isolation over the "
            "campaign's runs of that injected fault, by the sign of y_V then (share of those runs), "
            "marked where it differs from the table in use."
        )
    return f"<p>{html.escape(note)}</p>\n" + _raw_table(header, rows)


def confusion_html(conf):
    diag = sorted({d for row in conf.values() for d in row})
    rows = []
    for exp, row in conf.items():
        n = sum(row.values())
        cells = [_cell(exp, "l")]
        for d in diag:
            c = row.get(d, 0)
            ok = campaign.isolation_correct(exp, d)
            strict = campaign.isolation_correct(exp, d, strict=True)
            cls = None
            if c:
                cls = "ok" if strict else ("amb" if ok else "bad")
            cells.append(_cell(c if c else "", cls, f"{c}/{n}" if c else None))
        cells.append(_cell(n))
        rows.append(cells)
    return _raw_table(["expected \\ diagnosed"] + diag + ["runs"], rows)


def _plot_confusion(conf, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    exp = list(conf)
    diag = sorted({d for row in conf.values() for d in row})
    m = np.array([[conf[e].get(d, 0) for d in diag] for e in exp], dtype=float)
    frac = m / np.maximum(m.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(max(6.0, 2.5 + 0.55 * len(diag)), 2.4 + 0.4 * len(exp)))
    ax.imshow(frac, cmap="Blues", vmin=0, vmax=1, aspect="auto")
    for i in range(len(exp)):
        for j in range(len(diag)):
            if m[i, j]:
                ax.text(
                    j,
                    i,
                    f"{int(m[i, j])}",
                    ha="center",
                    va="center",
                    color="white" if frac[i, j] > 0.6 else "black",
                    fontsize=8,
                )
    ax.set_xticks(range(len(diag)), diag, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(exp)), exp, fontsize=8)
    ax.set_xlabel("diagnosed class")
    ax.set_ylabel("injected fault (expected class)")
    ax.set_title("Isolation: counts, shade = share of the row", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plot_curve(sensor, points, threshold, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fs = [100 * p["fs"] for p in points]
    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    ax.plot(fs, [p["rate"] for p in points], "o-", label="detected (both signs)")
    if any(p["rate_pos"] is not None for p in points):
        ax.plot(fs, [p["rate_pos"] for p in points], "^--", ms=4, label="detected, + offset")
    if any(p["rate_neg"] is not None for p in points):
        ax.plot(fs, [p["rate_neg"] for p in points], "v--", ms=4, label="detected, - offset")
    ax.plot(fs, [p["isolated_rate"] for p in points], "s:", ms=4, label="isolated correctly")
    ax.axhline(threshold, color="grey", lw=0.8, ls="--")
    ax.axvline(1.0, color="grey", lw=0.8, ls=":")
    if len(fs) > 1 and min(fs) > 0:
        from matplotlib.ticker import FixedLocator, NullLocator

        ax.set_xscale("log")
        ax.xaxis.set_major_locator(FixedLocator(fs))
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xticks(fs, [f"{f:g}" for f in fs])
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("offset magnitude [% of full scale]")
    ax.set_ylabel("rate")
    ax.set_title(f"Offset on {sensor}: detection rate against magnitude ({sum(p['runs'] for p in points)} runs)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _fmt_ms(v):
    return "-" if v is None else f"{1e3 * v:.1f} ms"


def write_campaign_report(results, out=None, derived_dir=None):
    """Write the HTML page of the results file ``results``; returns its path.

    ``out``: the HTML file (default: beside the results, <stem>.html); the
    figures go to <out stem>_figures/.
    """
    results = Path(results)
    out = Path(out) if out else results.with_suffix(".html")
    figdir = out.with_name(out.stem + "_figures")
    figdir.mkdir(parents=True, exist_ok=True)
    df = campaign.read_results(results)
    s = campaign.summarize(df)
    style = (
        "<style>td.ok{background:#cfe8cf}td.amb{background:#e8e3b0}td.bad{background:#f3c4c4}"
        "td.diff{background:#f3c4c4}td.pass{color:#060}td.fail{color:#a00;font-weight:bold}</style>"
    )
    body = [
        style,
        f"<p>Results file <code>{html.escape(str(results))}</code>: {s['runs']} runs "
        f"({s['ok']} ok, {s['failed']} failed), {s['runs_with_fault_manager']} with a FaultManager; "
        f"{s['simulated_time_total_s'] / 3600:.3g} h simulated in {s['wall_time_total_s'] / 3600:.3g} h "
        "of worker time.</p>",
    ]

    # acceptance criteria
    rows = []
    for c in s["criteria"]:
        verdict = {True: ("pass", "pass"), False: ("FAIL", "fail"), None: ("not measured", None)}[c["pass"]]
        rows.append(
            [
                _cell(c["criterion"], "l"),
                _cell(campaign_summary._fmt(c["value"])),
                _cell(c["target"]),
                _cell(verdict[0], verdict[1]),
                _cell(c["note"]),
            ]
        )
    body += [
        "<h2>Acceptance criteria (issue 5)</h2>",
        _raw_table(["criterion", "value", "target", "result", "note"], rows),
    ]
    short = [c["criterion"] for c in s["criteria"] if c["pass"] is False]
    if short:
        body.append(
            "<p><b>Short of the target:</b> "
            + html.escape("; ".join(short))
            + ". See the notes of the campaign (docs/results/) for why.</p>"
        )

    # summary table
    fa = s["false_alarms"]
    iso = s["isolation"]
    ss = s["soft_sensor"]
    summary_rows = [
        ["runs (ok / failed)", f"{s['ok']} / {s['failed']}"],
        ["fault-free runs", fa["fault_free_runs"]["runs"]],
        ["false alarms in fault-free runs", fa["fault_free_runs"]["count"]],
        ["false alarms per hour (fault-free runs)", campaign_summary._fmt(fa["fault_free_runs"]["alarms_per_hour"])],
        [
            "alarm time per hour of fault-free operation (fault-free runs) [s/h]",
            campaign_summary._fmt(fa["fault_free_runs"]["alarm_time_per_hour_s"]),
        ],
        ["false alarms before onset, all runs", fa["all_runs_before_onset"]["count"]],
        [
            "alarm time per hour before onset, all runs [s/h]",
            campaign_summary._fmt(fa["all_runs_before_onset"]["alarm_time_per_hour_s"]),
        ],
        ["detected faulty runs", iso["detected_runs"]],
        [
            "correct isolation, Table 1 faults (ambiguity pair counted / strict)",
            f"{campaign_summary._pct(iso['correct_rate_table1'])} / "
            f"{campaign_summary._pct(iso['correct_rate_table1_strict'])}",
        ],
        [
            "correct isolation, all detected faults (lenient / strict)",
            f"{campaign_summary._pct(iso['correct_rate_all'])} / "
            f"{campaign_summary._pct(iso['correct_rate_all_strict'])}",
        ],
        ["soft-sensor switches (position-sensor faults / other runs)", f"{ss['switched']} / {ss['spurious_switches']}"],
    ]
    for k in ("y_C_error_1s", "y_C_error_10s", "y_C_error_60s", "y_C_rms_10s"):
        st = ss[k + "_m"]
        summary_rows.append(
            [
                f"|y_C - y_true| {k[4:]} after the switch: median / max [mm]",
                f"{campaign_summary._mm(st['median'])} / {campaign_summary._mm(st['max'])} ({st['n']} runs)",
            ]
        )
    body += ["<h2>Summary</h2>", table(summary_rows, ["figure", "value"])]

    # detection per class
    rows = [
        [
            k,
            v["runs"],
            v["detected"],
            campaign_summary._pct(v["rate"]),
            v["isolated_correct"],
            _fmt_ms(v["detection_delay_s"]["median"]),
            _fmt_ms(v["detection_delay_s"]["p95"]),
            _fmt_ms(v["isolation_delay_s"]["median"]),
        ]
        for k, v in s["detection_per_class"].items()
    ]
    body += [
        "<h2>Detection per class</h2>",
        table(
            rows,
            [
                "expected class",
                "runs",
                "detected",
                "rate",
                "isolated correctly",
                "detection delay median",
                "p95",
                "isolation delay median",
            ],
        ),
    ]

    # curves
    body.append("<h2>Detection rate against offset magnitude</h2>")
    rows = [
        [
            k,
            campaign_summary._pct(v["both_signs"]),
            campaign_summary._pct(v["pos"]),
            campaign_summary._pct(v["neg"]),
            campaign_summary._pct(v["isolated"]),
        ]
        for k, v in s["smallest_detectable_fs"].items()
    ]
    body.append(
        f"<p>Smallest detectable offset (fraction of full scale): the smallest tested magnitude "
        f"detected in at least {100 * s['rate_threshold']:g} % of the runs there and at every larger "
        "tested magnitude.</p>"
    )
    body.append(table(rows, ["sensor", "both signs", "+ offsets", "- offsets", "detected and isolated"]))
    for sensor, pts in s["detection_vs_magnitude"].items():
        png = _plot_curve(sensor, pts, s["rate_threshold"], figdir / f"detection_{sensor}.png")
        body.append(figure(png, f"Detection rate of offsets on {sensor}", out.parent))

    # confusion matrix
    body += [
        "<h2>Isolation confusion matrix</h2>",
        "<p>Rows: the injected fault's expected class; columns: the class diagnosed first after the "
        "onset ('fault_free' = not detected). Green: correct; yellow: the ambiguity partner of Table 1 "
        "(supply_line_congestion / internal_leakage); red: wrong.</p>",
    ]
    if iso["confusion"]:
        body.append(confusion_html(iso["confusion"]))
        png = _plot_confusion(iso["confusion"], figdir / "confusion.png")
        body.append(figure(png, "Isolation confusion matrix", out.parent))

    # fault-symptom table
    derived, source = derived_table(derived_dir)
    body += [
        "<h2>Fault-symptom table against the paper's Table 1</h2>",
        symptom_table_html(derived, source, observed_table(df)),
    ]

    if s["failed_runs"]:
        body += [
            "<h2>Failed runs</h2>",
            table([[r["run_id"], r["label"], r["error"]] for r in s["failed_runs"]], ["run_id", "run", "error"]),
        ]
    out.write_text(page(f"servoaxis campaign: {results.stem}", "\n".join(body)))
    return out
