"""The summary of a results file: false alarms, detection, isolation, soft sensor, the acceptance criteria."""

import json
import math
import os
from pathlib import Path

import numpy as np

from .results import read_results
from .spec import AMBIGUOUS, TABLE1_SENSORS


def _num(x):
    if x is None:
        return None
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(x) else x


def _stats(values):
    v = np.asarray([x for x in values if _num(x) is not None], dtype=float)
    if not v.size:
        return {"n": 0, "mean": None, "median": None, "p95": None, "max": None}
    return {
        "n": int(v.size),
        "mean": float(v.mean()),
        "median": float(np.median(v)),
        "p95": float(np.percentile(v, 95)),
        "max": float(v.max()),
    }


def _max_by_trajectory(rows, key):
    """{trajectory kind: largest value of ``key``} over the rows where it was evaluated."""
    out = {}
    for r in rows:
        v = _num(r.get(key))
        if v is None:
            continue
        traj = r.get("trajectory")
        try:
            kind = json.loads(traj).get("kind", "?") if isinstance(traj, str) else "?"
        except ValueError:
            kind = "?"
        out[kind] = max(out.get(kind, v), v)
    return dict(sorted(out.items()))


def isolation_correct(expected, diagnosed, strict=False):
    """Is ``diagnosed`` right for ``expected``?

    Offsets and process faults: the class itself, or (unless ``strict``) its
    ambiguity partner of Table 1 (supply_line_congestion / internal_leakage).
    Other sensor fault kinds (expected ``<sensor>_fault``): an offset class of
    that sensor, either sign, or its ``<sensor>_invalid`` class (a class the
    core adds beyond the paper for non-finite or out-of-range readings); for y
    also ``y_suspect_pos/neg``, the pattern of a y fault reported as ambiguous
    (no switch: the evidence does not exclude a model that is off).
    """
    if not isinstance(diagnosed, str) or not isinstance(expected, str):
        return False
    if expected == diagnosed:
        return True
    if expected.endswith("_fault"):
        sensor = expected[: -len("_fault")]
        return (
            diagnosed.startswith(sensor + "_offset_")
            or diagnosed == sensor + "_invalid"
            or diagnosed.startswith(sensor + "_suspect_")
        )
    if not strict:
        return any({expected, diagnosed} <= pair for pair in AMBIGUOUS)
    return False


def table1_fault(row):
    """Does the run inject a fault of the paper's Table 1 (an offset on its sensors, a process fault)?"""
    if int(_num(row.get("process_fault")) or 0):
        return True
    return int(_num(row.get("fault_kind")) or 0) == 1 and row.get("fault_sensor_name") in TABLE1_SENSORS


def _text(v):
    return v if isinstance(v, str) else ""


def _flag(v):
    v = _num(v)
    return bool(v) if v is not None else False


def summarize(results, rate_threshold=0.95, headline_fs=0.01):
    """Aggregate a results file (path or DataFrame) into a JSON-able dict."""
    df = results if not isinstance(results, (str, os.PathLike)) else read_results(results)
    rows = df.to_dict("records")
    ok = [r for r in rows if r.get("status") == "ok"]
    failed = [r for r in rows if r.get("status") != "ok"]
    s = {
        "runs": len(rows),
        "ok": len(ok),
        "failed": len(failed),
        "failed_runs": [
            {"run_id": r["run_id"], "label": _text(r.get("label")), "error": _text(r.get("error"))} for r in failed[:50]
        ],
        "wall_time_total_s": float(np.nansum([_num(r.get("wall_time")) or 0.0 for r in rows])),
        "simulated_time_total_s": float(np.nansum([_num(r.get("duration")) or 0.0 for r in ok])),
    }
    with_fm = [r for r in ok if _num(r.get("fault_free_time")) is not None]
    s["runs_with_fault_manager"] = len(with_fm)
    free = [r for r in with_fm if r.get("expected") == "fault_free"]
    s["false_alarms"] = {"fault_free_runs": _false_alarms(free), "all_runs_before_onset": _false_alarms(with_fm)}
    faulty = [r for r in with_fm if r.get("expected") != "fault_free"]
    s["detection_per_class"] = _detection_per_class(faulty)
    curves = _detection_vs_magnitude(faulty)
    s["detection_vs_magnitude"] = curves
    s["smallest_detectable_fs"] = {
        sensor: {
            "both_signs": _smallest(pts, "rate", rate_threshold),
            "pos": _smallest(pts, "rate_pos", rate_threshold),
            "neg": _smallest(pts, "rate_neg", rate_threshold),
            "isolated": _smallest(pts, "isolated_rate", rate_threshold),
            "tested": [p["fs"] for p in pts],
        }
        for sensor, pts in curves.items()
    }
    s["rate_threshold"] = rate_threshold
    s["isolation"] = _isolation(faulty)
    s["soft_sensor"] = _soft_sensor(with_fm, faulty)
    s["criteria"] = _criteria(s, curves, rate_threshold, headline_fs)
    return s


def _false_alarms(subset):
    hours = sum(_num(r["fault_free_time"]) or 0.0 for r in subset) / 3600.0
    count = int(sum(_num(r.get("false_alarms")) or 0 for r in subset))
    atime = sum(_num(r.get("false_alarm_time")) or 0.0 for r in subset)
    return {
        "runs": len(subset),
        "runs_with_alarm": sum(1 for r in subset if (_num(r.get("false_alarms")) or 0) > 0),
        "count": count,
        "fault_free_hours": hours,
        "alarm_time_s": atime,
        "alarms_per_hour": count / hours if hours else None,
        "alarm_time_per_hour_s": atime / hours if hours else None,
        "runs_listed": [r["run_id"] for r in subset if (_num(r.get("false_alarms")) or 0) > 0][:20],
    }


def _detection_per_class(faulty):
    per_class = {}
    for r in faulty:
        per_class.setdefault(r["expected"], []).append(r)
    return {
        cls: {
            "runs": len(rs),
            "detected": sum(_flag(r.get("detected")) for r in rs),
            "rate": sum(_flag(r.get("detected")) for r in rs) / len(rs),
            "isolated_correct": sum(isolation_correct(cls, r.get("diagnosed")) for r in rs),
            "detection_delay_s": _stats(r.get("detection_delay") for r in rs),
            "isolation_delay_s": _stats(r.get("isolation_delay") for r in rs),
        }
        for cls, rs in sorted(per_class.items())
    }


def _rate(sub, f=lambda r: _flag(r.get("detected"))):
    return sum(f(r) for r in sub) / len(sub) if sub else None


def _detection_vs_magnitude(faulty):
    """Detection rate against the magnitude of the offsets, per sensor."""
    by_mag = {}
    for r in faulty:
        if int(_num(r.get("fault_kind")) or 0) != 1 or _num(r.get("fault_fs")) is None:
            continue
        key = (r["fault_sensor_name"], round(float(r["fault_fs"]), 9))
        by_mag.setdefault(key, []).append(r)
    curves = {}
    for (sensor, fs), rs in sorted(by_mag.items()):
        pos = [r for r in rs if (_num(r.get("fault_sign")) or 1) > 0]
        neg = [r for r in rs if (_num(r.get("fault_sign")) or 1) < 0]
        curves.setdefault(sensor, []).append(
            {
                "fs": fs,
                "runs": len(rs),
                "detected": sum(_flag(r.get("detected")) for r in rs),
                "rate": _rate(rs),
                "rate_pos": _rate(pos),
                "rate_neg": _rate(neg),
                "isolated_rate": _rate(rs, lambda r: isolation_correct(r["expected"], r.get("diagnosed"))),
                "isolated_rate_strict": _rate(rs, lambda r: isolation_correct(r["expected"], r.get("diagnosed"), True)),
                "detection_delay_median_s": _stats(r.get("detection_delay") for r in rs)["median"],
            }
        )
    return curves


def _smallest(points, key, rate_threshold):
    """Smallest tested magnitude with rate >= threshold there and at every larger magnitude."""
    best = None
    for p in sorted(points, key=lambda p: -p["fs"]):
        if p[key] is None:
            continue
        if p[key] >= rate_threshold:
            best = p["fs"]
        else:
            break
    return best


def _isolation(faulty):
    """The confusion matrix (every faulty run; 'fault_free' = missed) and the isolation rates."""
    matrix = {}
    for r in faulty:
        d = r.get("diagnosed") if isinstance(r.get("diagnosed"), str) else "fault_free"
        row = matrix.setdefault(r["expected"], {})
        row[d] = row.get(d, 0) + 1
    detected = [r for r in faulty if _flag(r.get("detected"))]
    t1 = [r for r in detected if table1_fault(r)]

    def frac(sub, strict):
        return (
            sum(isolation_correct(r["expected"], r.get("diagnosed"), strict) for r in sub) / len(sub) if sub else None
        )

    return {
        "confusion": {k: dict(sorted(v.items())) for k, v in sorted(matrix.items())},
        "ambiguous_pairs": [sorted(p) for p in AMBIGUOUS],
        "detected_runs": len(detected),
        "table1_detected_runs": len(t1),
        "correct_rate_table1": frac(t1, False),
        "correct_rate_table1_strict": frac(t1, True),
        "correct_rate_all": frac(detected, False),
        "correct_rate_all_strict": frac(detected, True),
    }


def _soft_sensor(with_fm, faulty):
    """The soft sensor after the switch, and the switches of runs without a position-sensor fault."""
    switched = [r for r in with_fm if _num(r.get("switch_time")) is not None]
    y_runs = [r for r in switched if int(_num(r.get("fault_sensor")) or 0) == 7]
    other = [r for r in switched if int(_num(r.get("fault_sensor")) or 0) != 7]
    keys = ("y_C_error_1s", "y_C_error_10s", "y_C_error_60s", "y_C_rms_10s")
    y_faults = [r for r in faulty if int(_num(r.get("fault_sensor")) or 0) == 7]
    rms = [_num(r.get("y_C_rms_10s")) for r in y_runs if _num(r.get("y_C_rms_10s")) is not None]
    return {
        "y_fault_runs": len(y_faults),
        "switched": len(y_runs),
        "spurious_switches": len(other),
        "spurious_switch_runs": [r["run_id"] for r in other][:20],
        **{k + "_m": _stats(r.get(k) for r in y_runs) for k in keys},
        "rms_10s_under_1mm": sum(v < 1e-3 for v in rms),
        "rms_10s_evaluated": len(rms),
        "rms_10s_max_by_trajectory_m": _max_by_trajectory(y_runs, "y_C_rms_10s"),
    }


def _criteria(s, curves, rate_threshold, headline_fs):
    """The acceptance criteria of the full campaign (issue 5), each with value, target, pass."""
    ffr = s["false_alarms"]["fault_free_runs"]
    crit = [
        {
            "criterion": "zero false alarms in fault-free runs",
            "value": ffr["count"],
            "target": 0,
            "pass": (ffr["count"] == 0) if ffr["runs"] else None,
            "note": f"{ffr['runs']} fault-free runs, {ffr['fault_free_hours']:.3g} h",
        }
    ]
    worst, missing = None, []
    for sensor in TABLE1_SENSORS:
        pts = [p for p in curves.get(sensor, []) if abs(p["fs"] - headline_fs) < 1e-9]
        if not pts:
            missing.append(sensor)
            continue
        if worst is None or pts[0]["rate"] < worst[1]:
            worst = (sensor, pts[0]["rate"])
    crit.append(
        {
            "criterion": f"{headline_fs * 100:g} %-of-FS offsets detected on every Table 1 sensor",
            "value": None if worst is None else worst[1],
            "target": f">= {rate_threshold:g}",
            "pass": None if (worst is None or missing) else worst[1] >= rate_threshold,
            "note": ("lowest: " + worst[0] if worst else "")
            + (f"; not tested: {', '.join(missing)}" if missing else ""),
        }
    )
    iso = s["isolation"]["correct_rate_table1"]
    crit.append(
        {
            "criterion": "correct isolation of detected Table 1 faults (ambiguity pair counted)",
            "value": iso,
            "target": f">= {rate_threshold:g}",
            "pass": None if iso is None else iso >= rate_threshold,
            "note": f"strict: {_fmt(s['isolation']['correct_rate_table1_strict'])}",
        }
    )
    soft = s["soft_sensor"]
    mx = soft["y_C_rms_10s_m"]["max"]
    unjudged = soft["switched"] - soft["rms_10s_evaluated"]
    crit.append(
        {
            "criterion": "soft-sensor error RMS over 10 s after the switch < 1 mm (worst run)",
            "value": mx,
            "target": "< 0.001 m",
            "pass": None if mx is None else mx < 1e-3,
            "note": f"{soft['rms_10s_under_1mm']}/{soft['rms_10s_evaluated']} runs under 1 mm"
            + (f"; {unjudged} switches less than 10 s before the run's end not evaluated" if unjudged > 0 else ""),
        }
    )
    return crit


def _fmt(v, unit=""):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}{unit}"
    return f"{v}{unit}"


def _pct(v):
    return "-" if v is None else f"{100 * v:.1f} %"


def _ms(v):
    return "-" if v is None else f"{1e3 * v:.1f}"


def _mm(v):
    return "-" if v is None else f"{1e3 * v:.3g}"


def _md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def headline_text(s):
    lines = []
    for c in s["criteria"]:
        mark = {True: "PASS", False: "FAIL", None: "n/a "}[c["pass"]]
        lines.append(f"  [{mark}] {c['criterion']}: {_fmt(c['value'])} (target {c['target']}) {c['note']}")
    return "\n".join(lines)


def summary_markdown(s, title="Campaign summary"):
    """The summary as a markdown page (for docs/results/)."""
    md = [
        f"# {title}",
        "",
        f"{s['runs']} runs ({s['ok']} ok, {s['failed']} failed); {s['runs_with_fault_manager']} with a "
        f"FaultManager; {s['simulated_time_total_s'] / 3600:.3g} h simulated in "
        f"{s['wall_time_total_s'] / 3600:.3g} h of worker time.",
        "",
        "## Acceptance criteria (issue 5)",
        "",
    ]
    md.append(
        _md_table(
            ["criterion", "value", "target", "result", "note"],
            [
                [
                    c["criterion"],
                    _fmt(c["value"]),
                    c["target"],
                    {True: "pass", False: "**FAIL**", None: "not measured"}[c["pass"]],
                    c["note"],
                ]
                for c in s["criteria"]
            ],
        )
    )
    md += ["", "## False alarms", ""]
    md.append(
        _md_table(
            ["operation", "runs", "runs with alarm", "alarms", "hours", "alarms/h", "alarm time s/h"],
            [
                [
                    k.replace("_", " "),
                    v["runs"],
                    v["runs_with_alarm"],
                    v["count"],
                    f"{v['fault_free_hours']:.3g}",
                    _fmt(v["alarms_per_hour"]),
                    _fmt(v["alarm_time_per_hour_s"]),
                ]
                for k, v in s["false_alarms"].items()
            ],
        )
    )
    md += ["", "## Detection per class", "", "Delays in ms (median / 95th percentile / max) from the onset."]
    md.append(
        _md_table(
            ["expected class", "runs", "detected", "rate", "isolated correctly", "detection delay", "isolation delay"],
            [
                [
                    k,
                    v["runs"],
                    v["detected"],
                    _pct(v["rate"]),
                    v["isolated_correct"],
                    " / ".join(_ms(v["detection_delay_s"][q]) for q in ("median", "p95", "max")),
                    " / ".join(_ms(v["isolation_delay_s"][q]) for q in ("median", "p95", "max")),
                ]
                for k, v in s["detection_per_class"].items()
            ],
        )
    )
    md += [
        "",
        "## Detection rate against offset magnitude",
        "",
        f"Smallest detectable offset: the smallest tested magnitude (fraction of full scale) detected in "
        f">= {100 * s['rate_threshold']:g} % of runs there and at every larger tested magnitude.",
    ]
    md.append(
        _md_table(
            ["sensor", "both signs", "+", "-", "detected and isolated", "tested (% FS)"],
            [
                [
                    k,
                    _pct(v["both_signs"]),
                    _pct(v["pos"]),
                    _pct(v["neg"]),
                    _pct(v["isolated"]),
                    ", ".join(f"{100 * f:g}" for f in v["tested"]),
                ]
                for k, v in s["smallest_detectable_fs"].items()
            ],
        )
    )
    for sensor, pts in s["detection_vs_magnitude"].items():
        md += ["", f"### {sensor}", ""]
        md.append(
            _md_table(
                ["% FS", "runs", "detected", "+", "-", "isolated", "isolated strict", "median delay ms"],
                [
                    [
                        f"{100 * p['fs']:g}",
                        p["runs"],
                        _pct(p["rate"]),
                        _pct(p["rate_pos"]),
                        _pct(p["rate_neg"]),
                        _pct(p["isolated_rate"]),
                        _pct(p["isolated_rate_strict"]),
                        _ms(p["detection_delay_median_s"]),
                    ]
                    for p in pts
                ],
            )
        )
    iso = s["isolation"]
    md += [
        "",
        "## Isolation",
        "",
        f"Correct isolation of detected Table 1 faults: {_pct(iso['correct_rate_table1'])} "
        f"(strict {_pct(iso['correct_rate_table1_strict'])}); of all detected faults: "
        f"{_pct(iso['correct_rate_all'])} (strict {_pct(iso['correct_rate_all_strict'])}). "
        "The paper's Table 1 gives supply_line_congestion and internal_leakage the same symptoms; "
        "the lenient figure counts either for the other. Other fault kinds than offsets count as "
        "correct when an offset class or the <sensor>_invalid class of the same sensor is diagnosed.",
        "",
    ]
    diag = sorted({d for row in iso["confusion"].values() for d in row})
    md.append(
        _md_table(
            ["expected \\ diagnosed"] + diag,
            [[e] + [row.get(d, "") for d in diag] for e, row in iso["confusion"].items()],
        )
    )
    ss = s["soft_sensor"]
    md += [
        "",
        "## Soft sensor after the switch",
        "",
        f"{ss['switched']} switches in {ss['y_fault_runs']} runs with a position-sensor fault; "
        f"{ss['spurious_switches']} switches in runs without one. |y_C - y_true| in mm:",
        "",
    ]
    md.append(
        _md_table(
            ["figure", "runs", "mean", "median", "95th pct", "max"],
            [
                [k, ss[k + "_m"]["n"]] + [_mm(ss[k + "_m"][q]) for q in ("mean", "median", "p95", "max")]
                for k in ("y_C_error_1s", "y_C_error_10s", "y_C_error_60s", "y_C_rms_10s")
            ],
        )
    )
    by_traj = ss.get("rms_10s_max_by_trajectory_m") or {}
    if by_traj:
        md += [
            "",
            "Worst RMS over the 10 s after the switch, per trajectory: "
            + ", ".join(f"{k} {_mm(v)} mm" for k, v in by_traj.items())
            + ".",
        ]
    if s["failed_runs"]:
        md += ["", "## Failed runs", ""]
        md.append(
            _md_table(
                ["run_id", "run", "error"],
                [[r["run_id"], r["label"], str(r["error"]).replace("|", "/")] for r in s["failed_runs"]],
            )
        )
    return "\n".join(md) + "\n"


def write_summary(results, out=None, title=None):
    """Write <results>.summary.json and .md (or ``out``.json/.md); returns both paths."""
    results = Path(results)
    s = summarize(results)
    s["results_file"] = results.name
    base = Path(out) if out else results.with_suffix("")
    base = base.with_name(base.name.removesuffix(".json").removesuffix(".md"))
    if not out:
        base = base.with_name(base.name + ".summary")
    base.parent.mkdir(parents=True, exist_ok=True)
    jpath, mpath = base.with_name(base.name + ".json"), base.with_name(base.name + ".md")
    jpath.write_text(json.dumps(s, indent=1, default=str) + "\n")
    mpath.write_text(summary_markdown(s, title or f"Campaign summary: {results.stem}"))
    return jpath, mpath
