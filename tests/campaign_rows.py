"""Hand-made rows of a campaign results file (the columns servoaxis.campaigns.summary and
servoaxis.reports.campaign read), shared by tests/test_campaign.py and tests/test_campaign_report.py."""


def result_row(run_id, **kw):
    """A fault-free run of 20 s that passed, with ``kw`` over those columns."""
    row = {
        "run_id": run_id,
        "status": "ok",
        "label": "",
        "fault_sensor": 0,
        "fault_sensor_name": "",
        "fault_kind": 0,
        "fault_fs": None,
        "fault_sign": None,
        "process_fault": 0,
        "duration": 20.0,
        "fault_free_time": 20.0,
        "false_alarms": 0,
        "false_alarm_time": 0.0,
        "expected": "fault_free",
        "detected": None,
        "detection_delay": None,
        "isolation_delay": None,
        "diagnosed": None,
        "switch_time": None,
        "y_C_rms_10s": None,
        "wall_time": 1.0,
    }
    row.update(kw)
    return row


def offset_fault(sensor, code, fs, sign):
    """The fault columns of an offset on ``sensor`` (its ``code``) of ``fs`` full scale and ``sign``,
    from 10 s on."""
    return {
        "fault_sensor": code,
        "fault_sensor_name": sensor,
        "fault_kind": 1,
        "fault_fs": fs,
        "fault_sign": sign,
        "fault_free_time": 10.0,
        "expected": f"{sensor}_offset_{'pos' if sign > 0 else 'neg'}",
    }
