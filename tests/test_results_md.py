"""The markdown summaries of servoaxis.reports.results on a small synthetic results table."""

import numpy as np
import pandas as pd

from servoaxis.reports import results


def _df():
    return pd.DataFrame(
        {
            "group": ["slow", "slow", "loads"],
            "status": ["ok", "ok", "ok"],
            "expected": ["fault_free", "fault_free", "fault_free"],
            "false_alarms": [0, 2, 0],
            "diagnosed": [np.nan, "p_A_offset_pos", np.nan],
            "switch_time": [np.nan, 3.5, np.nan],
            "model_not_valid_time": [1.0, 2.5, 0.0],
            "tracking_rms_all": [1e-3, 2e-3, 1e-3],
            "tracking_rms_all_without": [1e-3, 1e-3, 1e-3],
            "fault_free_time": [10.0, 10.0, 10.0],
        }
    )


def test_issue13_table_counts_alarms_switches_and_the_worst_ratio():
    lines = results.issue13_table_md(_df()).splitlines()
    slow = next(line for line in lines if line.startswith("| slow |"))
    cells = [c.strip() for c in slow.strip("|").split("|")]
    assert cells[1:6] == ["2", "2", "p_A_offset_pos 1", "1", "2.5 s"]
    assert cells[7] == "2.0000"
    loads = next(line for line in lines if line.startswith("| loads |"))
    assert [c.strip() for c in loads.strip("|").split("|")][2:5] == ["0", "none", "0"]


def test_never_harm_reports_the_worst_control_error_ratio():
    text = results.never_harm_md(_df())
    assert "1 switch(es)" in text and "max 2.0000" in text
