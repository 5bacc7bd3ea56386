"""Metrics, campaign specs and the summary of the degraded mode (no simulation)."""

import json

import numpy as np
import pandas as pd

from servoaxis.campaigns import degraded_summary as ds
from servoaxis.campaigns.spec import expand
from servoaxis.sim.metrics import degraded_metrics, expected_second_class, stop_contacts


def _result(n=20001, dt=1e-3):
    t = np.arange(n) * dt
    names = ["time", "y_C", "y_true", "y_hat_sigma", "second_fault_class", "soft_sensor_healthy"]
    r = np.zeros(n, dtype=[(k, "f8") for k in names])
    r["time"] = t
    r["y_true"] = 0.15 + 0.1 * np.sin(t)
    r["y_C"] = r["y_true"] + 1e-4 * t  # a drift of 0.1 mm/s
    r["y_hat_sigma"] = 1e-4 + 5e-5 * t
    r["soft_sensor_healthy"] = 1.0
    return r


def test_expected_second_class():
    assert expected_second_class(None) == "fault_free"
    assert expected_second_class({"sensor": "p_A", "kind": "offset", "magnitude": 1e5}) == "p_A_offset_pos"
    assert expected_second_class({"sensor": "y_V", "kind": 1, "magnitude": -1e-5}) == "y_V_offset_neg"
    assert expected_second_class({"sensor": "p_B", "kind": "stuck"}) == "p_B_invalid"
    assert expected_second_class({"sensor": "p_S", "kind": "loss"}) == "p_S_invalid"


def test_stop_contacts():
    t = np.arange(10) * 1.0
    y = np.array([0.1, 0.0, 0.0, 0.1, 0.3, 0.3, 0.2, 0.0, 0.1, 0.1])
    assert stop_contacts(t, y, 0.3, 0.0) == [1.0, 4.0, 7.0]
    assert stop_contacts(t, y, 0.3, 5.0) == [7.0]


def test_degraded_metrics_drift_coverage_and_second_fault():
    r = _result()
    r["second_fault_class"][15000:] = 99
    r["second_fault_class"][15100:] = 4
    m = degraded_metrics(
        r,
        5.0,
        {"sensor": "p_A", "kind": "offset", "magnitude": 1e5, "time": 15.0},
        {0: "fault_free", 4: "p_A_offset_pos", 99: "unknown"},
    )
    assert m["y_C_error_max"] == np.abs(r["y_C"] - r["y_true"])[5000:].max()
    assert m["y_C_error_max_60s"] is None  # the run ends before
    assert m["sigma_coverage"] == 1.0
    assert m["second_detection_delay"] == np.float64(0.0) and abs(m["second_isolation_delay"] - 0.1) < 1e-9
    assert m["second_diagnosed"] == "p_A_offset_pos" and m["second_expected"] == "p_A_offset_pos"
    assert not m["second_false_alarm"] and m["unhealthy_delay"] is None
    assert m["y_C_error_max_healthy_after_second"] == m["y_C_error_max_after_second"]
    assert m["unhealthy_time_before_second"] == 0.0
    r["soft_sensor_healthy"][8000:9500] = 0.0  # 1.5 s told to stop before the fault
    m = degraded_metrics(r, 5.0, {"sensor": "p_A", "kind": "offset", "magnitude": 1e5, "time": 15.0})
    assert abs(m["unhealthy_time_before_second"] - 1.5) < 1e-9 and m["unhealthy_before_second"]


def test_the_error_vouched_for_is_taken_where_the_status_was_healthy():
    r = _result()
    r["y_C"][16000:] += 0.05  # a runaway of 5 cm from 16 s
    sf = {"sensor": "p_B", "kind": "offset", "magnitude": 1e5, "time": 15.0}
    r["soft_sensor_healthy"][16000:] = 0.0  # reported at once: nothing vouched for beyond the drift
    m = degraded_metrics(r, 5.0, sf)
    assert m["y_C_error_max_after_second"] > 0.05
    assert m["y_C_error_max_healthy_after_second"] == np.abs(r["y_C"] - r["y_true"])[15000:16000].max() < 2e-3
    r["soft_sensor_healthy"][17000:] = 1.0  # healthy again while 5 cm off: vouched for
    assert degraded_metrics(r, 5.0, sf)["y_C_error_max_healthy_after_second"] > 0.05
    r["soft_sensor_healthy"][:] = 0.0
    assert degraded_metrics(r, 5.0, sf)["y_C_error_max_healthy_after_second"] == 0.0


def test_spec_second_fault_axis_and_unchanged_ids():
    spec = {
        "name": "t",
        "group": [
            {
                "name": "g",
                "sensors": ["y"],
                "kinds": ["offset"],
                "magnitudes_fs": [0.0667],
                "second_sensors": ["p_A", "y_V"],
                "second_kinds": ["offset", "stuck"],
                "second_magnitudes_fs": [0.01],
                "second_signs": [1, -1],
            }
        ],
    }
    runs = expand(spec)
    sfs = [r.scenario["second_fault"] for r in runs]
    assert {"sensor": "p_A", "kind": "offset", "time": 20.0, "magnitude": 160000.0} in sfs
    assert {"sensor": "y_V", "kind": "stuck", "time": 20.0} in sfs and len(runs) == 6
    plain = expand({"name": "t", "group": [{"name": "g", "sensors": ["y"], "kinds": ["offset"]}]})
    assert "second_fault" not in plain[0].scenario


def test_summary_criteria():
    def row(group, second, **kw):
        base = {
            "status": "ok",
            "group": group,
            "label": "x",
            "trajectory": json.dumps({"kind": "sine"}),
            "temperature_C": 40.0,
            "scenario": json.dumps({"second_fault": second}),
            "fault_manager": json.dumps({}),
            "switch_time": 10.0,
            "sigma_coverage": 1.0,
            "second_armed_time": 2000.0,
            "second_false_alarm": 0,
        }
        base.update(kw)
        return base

    rows = [
        row("drift_10min", None, y_C_error_max_600s=2e-3, stop_contacts=0),
        row(
            "second_fault",
            {"sensor": "p_A", "kind": "offset", "magnitude": 1e5, "time": 20.0},
            second_expected="p_A_offset_pos",
            second_diagnosed="p_A_offset_pos",
            second_detection_delay=0.01,
            second_isolation_delay=0.08,
            y_C_error_max_after_second_60s=1e-3,
        ),
    ]
    df = pd.DataFrame(rows)
    crit = {c[0]: c[3] for c in ds.criteria(ds.drift(rows), ds.second_faults(rows), rows)}
    assert all(v in (True, None) for v in crit.values())
    assert len(df) == 2
    vouched = "y_C never more than 5 mm off while soft_sensor_healthy is true after a second fault"
    assert crit[vouched] is None  # rows of before the column: not judged
    rows[1]["y_C_error_max_healthy_after_second"] = 1e-3
    crit = {c[0]: c[3] for c in ds.criteria(ds.drift(rows), ds.second_faults(rows), rows)}
    assert crit[vouched] is True
    rows[1]["y_C_error_max_healthy_after_second"] = 0.3
    crit = {c[0]: c[3] for c in ds.criteria(ds.drift(rows), ds.second_faults(rows), rows)}
    assert crit[vouched] is False
