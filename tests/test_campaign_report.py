"""servoaxis.reports.campaign: the HTML page of a campaign results file."""

import json
import re

import pandas as pd

from campaign_rows import offset_fault, result_row
from servoaxis.reports import campaign as cr
from servoaxis.reports.campaign import write_campaign_report


def _results(path):
    rows = []

    def add(**kw):
        rows.append(result_row(f"r{len(rows):03d}", **{"symptoms_isolation": None, "wall_time": 2.0, **kw}))

    for _ in range(3):
        add()
    patterns = {"p_A": ("++00+", "--00-"), "y": ("+++++", "-----")}
    for sensor, code in (("p_A", 3), ("y", 7)):
        for fs in (0.0025, 0.01, 0.05):
            for sign in (1, -1):
                hit = fs >= 0.01
                fault = offset_fault(sensor, code, fs, sign)
                exp = fault["expected"]
                add(
                    **fault,
                    detected=int(hit),
                    detection_delay=0.03 if hit else None,
                    isolation_delay=0.05 if hit else None,
                    diagnosed=exp if hit else "fault_free",
                    symptoms_isolation=patterns[sensor][sign < 0] if hit else None,
                    direction_isolation=("pos" if fs == 0.01 else "neg") if hit else None,
                    switch_time=10.05 if hit and sensor == "y" else None,
                    y_C_rms_10s=4e-4 if hit and sensor == "y" else None,
                )
    add(
        process_fault=3,
        expected="internal_leakage",
        fault_free_time=10.0,
        detected=1,
        detection_delay=0.2,
        diagnosed="supply_line_congestion",
        symptoms_isolation="--++0",
        direction_isolation="pos",
    )
    add(status="failed", error="worker died from signal SIGSEGV (attempt 3)")
    pd.DataFrame(rows).to_csv(path, index=False)
    return path


def test_report_writes_html_with_images(tmp_path):
    results = _results(tmp_path / "camp.csv")
    derived = tmp_path / "data"
    derived.mkdir()
    # the core's format: per class a row per valve direction, None = no evidence
    table = {name: {"pos": list(row), "neg": list(row)} for name, row in cr.PAPER_TABLE1.items()}
    table["p_P_offset_pos"] = {"pos": [-1, 0, 0, 0, 0], "neg": [0, 0, 1, 0, 0]}  # differs from the paper
    table["internal_leakage"] = {"pos": [None] * 5, "neg": [None] * 5}
    (derived / "symptom_table.json").write_text(json.dumps({"source": "derived", "table": table}))
    html = cr.write_campaign_report(results, out=tmp_path / "page" / "index.html", derived_dir=derived)
    text = html.read_text()
    images = re.findall(r"<img src='([^']+)'", text)
    assert len(images) == 3  # p_A, y curves + confusion matrix
    for rel in images:
        data = (html.parent / rel).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    assert "detection_p_A.png" in text and "detection_y.png" in text and "confusion.png" in text
    for heading in (
        "Acceptance criteria",
        "Summary",
        "Isolation confusion matrix",
        "Fault-symptom table against the paper",
        "Failed runs",
    ):
        assert heading in text
    # the derived table is shown and its deviation from the paper marked
    assert "symptom_table.json" in text
    assert re.search(
        r"p_P_offset_pos</td><td>- 0 \+ 0 0</td><td class='diff'[^>]*>- 0 0 0 0</td>"
        r"<td class='diff'[^>]*>0 0 \+ 0 0</td>",
        text,
    )
    assert re.search(r"internal_leakage</td><td>- - \+ \+ 0</td><td>no rule</td><td>no rule</td>", text)
    # observed patterns from the campaign, by valve direction at isolation
    assert re.search(
        r"y_offset_pos</td>.*?<td>\+ \+ \+ \+ \+ \(100 % of 1\)</td>"
        r"<td>\+ \+ \+ \+ \+ \(100 % of 1\)</td><td>-</td>",
        text,
    )
    assert re.search(r"internal_leakage</td>.*?<td>- - \+ \+ 0 \(100 % of 1\)</td>", text)
    assert "SIGSEGV" in text
    # the confusion matrix marks the ambiguity pair
    assert "class='amb'" in text


def test_report_default_path_and_no_derived_table(tmp_path):
    results = _results(tmp_path / "camp.csv")
    path = write_campaign_report(results)
    assert path == tmp_path / "camp.html" and (tmp_path / "camp_figures" / "confusion.png").exists()
    html = cr.write_campaign_report(results, out=tmp_path / "b.html", derived_dir=tmp_path / "missing")
    assert "No fault-symptom table of the FaultManager found" in html.read_text()


def test_derived_table_formats():
    assert cr._row("+-0+-") == (1, -1, 0, 1, -1)
    assert cr._entry({"pos": [1, 0, None, 0, 0], "neg": "0 0 + 0 0"}) == {
        "pos": (1, 0, None, 0, 0),
        "neg": (0, 0, 1, 0, 0),
    }
    assert cr._row(["+", "-", "0", "0", "+"]) == (1, -1, 0, 0, 1)
    assert cr._row({"r_1": 1, "r_2": 0, "r_3": -1, "r_4": 0, "r_5": 0}) == (1, 0, -1, 0, 0)
    assert cr._row({"symptoms": "increased normal decreased normal normal"}) == (1, 0, -1, 0, 0)
    rows = [{"name": k, "symptoms": list(v)} for k, v in cr.PAPER_TABLE1.items()]
    assert cr._find_table({"classes": rows}) == {k: {"pos": v, "neg": v} for k, v in cr.PAPER_TABLE1.items()}
