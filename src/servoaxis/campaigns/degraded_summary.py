"""The summary of the degraded-mode campaign (campaigns/degraded.toml): issue 14's "Done when".

    servoaxis degraded-summary out/campaigns/degraded.csv [--out docs/results/degraded.md]

Reads the results file (the metrics of servoaxis.sim.metrics.degraded_metrics per run) and gives
each criterion with its value: the soft sensor's largest error over 10 minutes after the switch
(no second fault), after end-stop contacts, a second fault's detection (200 ms) and isolation,
y_C after it, the "no healthy model" status, the second level's false alarms, and how often the
reported 3-sigma bound covered the error.
"""

import json
import math
from pathlib import Path

from .results import read_results
from .summary import _pct

DRIFT_LIMIT = 3e-3
STOP_LIMIT = 1e-3
AFTER_SECOND_LIMIT = 5e-3
DELAY_LIMIT = 0.2


def _num(x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(x) else x


def _kind(row):
    try:
        return json.loads(row["trajectory"]).get("kind", "?")
    except (TypeError, ValueError, KeyError):
        return "?"


def _second(row):
    try:
        return json.loads(row["scenario"]).get("second_fault")
    except (TypeError, ValueError, KeyError):
        return None


def _u_available(row):
    try:
        return bool(json.loads(row["fault_manager"]).get("u_available", True))
    except (TypeError, ValueError, KeyError):
        return True


def _rate(flags):
    flags = list(flags)
    return (sum(flags) / len(flags)) if flags else None


def drift(rows):
    """Runs without a second fault: the largest error within 600 s after the switch."""
    out = []
    for r in rows:
        if _second(r) is not None or _num(r.get("switch_time")) is None:
            continue
        e = _num(r.get("y_C_error_max_600s"))
        if e is None:
            e = _num(r.get("y_C_error_max")) if r.get("group") == "end_stops" else None
        if e is None:
            continue
        out.append(
            {
                "group": r["group"],
                "label": r["label"],
                "trajectory": _kind(r),
                "T_C": _num(r["temperature_C"]),
                "max_error": e,
                "stop_error": _num(r.get("stop_error_max_1s")),
                "contacts": _num(r.get("stop_contacts")),
                "coverage": _num(r.get("sigma_coverage")),
            }
        )
    return out


def second_faults(rows):
    """Runs with a second fault: detection and isolation delays, the diagnosis, y_C after it."""
    out = []
    for r in rows:
        sf = _second(r)
        if sf is None:
            continue
        exp, got = r.get("second_expected"), r.get("second_diagnosed")
        out.append(
            {
                "label": r["label"],
                "trajectory": _kind(r),
                "sensor": sf["sensor"],
                "kind": sf["kind"],
                "u": _u_available(r),
                "expected": exp,
                "diagnosed": got,
                "det": _num(r.get("second_detection_delay")),
                "iso": _num(r.get("second_isolation_delay")),
                "unhealthy": _num(r.get("unhealthy_delay")),
                "err60": _num(r.get("y_C_error_max_after_second_60s")),
                "err": _num(r.get("y_C_error_max_after_second")),
                "err_healthy": _num(r.get("y_C_error_max_healthy_after_second")),
                "coverage": _num(r.get("sigma_coverage")),
            }
        )
    return out


def criteria(d, s, rows):
    """The Done-when rows: (criterion, value, target, pass, note)."""
    crit = []
    drift10 = [x for x in d if x["group"] != "end_stops"]
    worst = max((x["max_error"] for x in drift10), default=None)
    n_ok = sum(x["max_error"] <= DRIFT_LIMIT for x in drift10)
    crit.append(
        (
            "|y_C - y_true| <= 3 mm over 10 min after a y fault (no second fault)",
            f"{n_ok}/{len(drift10)} runs; worst {_mm(worst)} mm",
            "all",
            n_ok == len(drift10) if drift10 else None,
            "drift_10min group",
        )
    )
    stops = [x["stop_error"] for x in d if x["stop_error"] is not None]
    crit.append(
        (
            "<= 1 mm within 1 s after any end-stop contact",
            f"worst {_mm(max(stops, default=None))} mm over {int(sum(x['contacts'] or 0 for x in d))} contacts",
            "<= 1 mm",
            (max(stops) <= STOP_LIMIT) if stops else None,
            "largest |e| 0.05-1 s after each contact",
        )
    )
    with_u = [x for x in s if x["u"]]
    det = _rate(x["det"] is not None and x["det"] <= DELAY_LIMIT for x in with_u)
    iso = _rate(x["diagnosed"] == x["expected"] for x in with_u)
    crit.append(
        (
            "second fault detected within 200 ms",
            _pct(det),
            ">= 95 %",
            None if det is None else det >= 0.95,
            f"{len(with_u)} runs with u",
        )
    )
    crit.append(
        (
            "second fault isolated",
            _pct(iso),
            ">= 90 %",
            None if iso is None else iso >= 0.90,
            "the expected class (offsets by sign; stuck, loss: <sensor>_invalid)",
        )
    )
    kept = [x["err60"] for x in with_u if x["err60"] is not None]
    n_kept = sum(e <= AFTER_SECOND_LIMIT for e in kept)
    crit.append(
        (
            "y_C within 5 mm for 60 s after the second fault (a healthy model left)",
            f"{n_kept}/{len(kept)}; worst {_mm(max(kept, default=None))} mm",
            "all",
            (n_kept == len(kept)) if kept else None,
            "",
        )
    )
    vouched = [x["err_healthy"] for x in s if x["err_healthy"] is not None]
    n_bad = sum(e > AFTER_SECOND_LIMIT for e in vouched)
    crit.append(
        (
            "y_C never more than 5 mm off while soft_sensor_healthy is true after a second fault",
            f"{n_bad}/{len(vouched)} runs off; worst {_mm(max(vouched, default=None))} mm",
            "none",
            (n_bad == 0) if vouched else None,
            "a runaway the status vouched for (false: the machine can stop)",
        )
    )
    none_left = [x for x in s if not x["u"] and x["sensor"] == "y_V"]
    nl = _rate(x["unhealthy"] is not None and x["unhealthy"] <= DELAY_LIMIT for x in none_left)
    crit.append(
        (
            "no healthy model left: soft_sensor_healthy false within 200 ms",
            _pct(nl),
            "all",
            None if nl is None else nl == 1.0,
            f"{len(none_left)} runs: y_V stuck/lost without u",
        )
    )
    armed = sum(_num(r.get("second_armed_time")) or 0.0 for r in rows)
    alarms = sum(bool(_num(r.get("second_false_alarm"))) for r in rows)
    crit.append(
        (
            "no second-level alarm in fault-free operation after the switch",
            f"{alarms} runs with an alarm in {armed / 3600:.3g} h",
            "0 in >= 1 h",
            (alarms == 0 and armed >= 3600.0) if armed else None,
            "before any second fault",
        )
    )
    cov = [x["coverage"] for x in d + s if x["coverage"] is not None]
    ok = sum(c >= 0.99 for c in cov)
    crit.append(
        (
            "|y_C - y_true| <= 3 y_hat_sigma in >= 99 % of samples",
            f"{ok}/{len(cov)} runs; lowest {_pct(min(cov, default=None))}",
            "every run",
            (ok == len(cov)) if cov else None,
            "per run",
        )
    )
    return crit


# millimetres to 0.01 and whole milliseconds: the degraded tables' resolution (summary.py's _mm and
# _ms keep 3 significant digits and 0.1 ms for the detection tables)
def _mm(v):
    return "-" if v is None else f"{1e3 * v:.2f}"


def _ms(v):
    return "-" if v is None else f"{1e3 * v:.0f}"


def markdown(path):
    """The summary page of a results file."""
    df = read_results(path)
    rows = [r for r in df.to_dict("records") if r.get("status") == "ok"]
    d, s = drift(rows), second_faults(rows)
    md = [
        f"# Degraded-mode campaign: {Path(path).stem}",
        "",
        f"{len(rows)} runs ok of {len(df)}; generated by `servoaxis degraded-summary`.",
        "",
        "## Done when (issue 14)",
        "",
        "| criterion | value | target | result | note |",
        "| --- | --- | --- | --- | --- |",
    ]
    for c, v, tgt, ok, note in criteria(d, s, rows):
        md.append(f"| {c} | {v} | {tgt} | {({True: 'pass', False: '**FAIL**', None: 'not measured'})[ok]} | {note} |")
    md += [
        "",
        "## Drift after the switch (no second fault)",
        "",
        "| group | run | cycle | degC | max |e| mm | contacts | max |e| after a contact mm | 3-sigma coverage |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for x in sorted(d, key=lambda x: (x["group"], x["trajectory"], x["T_C"] or 0, x["label"])):
        md.append(
            f"| {x['group']} | {x['label']} | {x['trajectory']} | {x['T_C']:g} | {_mm(x['max_error'])} | "
            f"{int(x['contacts'] or 0)} | {_mm(x['stop_error'])} | {_pct(x['coverage'])} |"
        )
    md += [
        "",
        "## Second fault",
        "",
        "| run | cycle | u | expected | diagnosed | detection ms | isolation ms | unhealthy ms | max |e| 60 s mm "
        "| max |e| while healthy mm |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for x in sorted(s, key=lambda x: (x["sensor"], x["kind"], x["label"])):
        md.append(
            f"| {x['label']} | {x['trajectory']} | {'yes' if x['u'] else 'no'} | {x['expected']} | "
            f"{x['diagnosed']} | {_ms(x['det'])} | {_ms(x['iso'])} | {_ms(x['unhealthy'])} | {_mm(x['err60'])} "
            f"| {_mm(x['err_healthy'])} |"
        )
    return "\n".join(md) + "\n"


def add_arguments(ap):
    ap.add_argument("results", help="the degraded campaign's results CSV")
    ap.add_argument("--out", help="markdown file (default beside the results, .degraded.md)")


def run(a):
    out = Path(a.out) if a.out else Path(a.results).with_suffix(".degraded.md")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(markdown(a.results))
    print(out)
    print("\n".join(line for line in out.read_text().splitlines()[5:16]))
