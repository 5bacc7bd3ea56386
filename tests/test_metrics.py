"""servoaxis.sim.metrics: the figures of merit of one run, on small hand-built results whose answers
are known by construction (the campaigns' summaries and the demo's report are built from these)."""

import numpy as np
import pytest

from servoaxis.sim import metrics

DT = 0.01
Y_OFFSET = {"fault_sensor": 7, "fault_kind": 1, "fault_magnitude": 0.02, "fault_time": 5.0}
NAMES = {0: "fault_free", 5: "p_A_offset_neg", 12: "y_offset_pos", 98: "model_not_valid", 99: "unknown"}


def _result(stop=10.0, **columns):
    """A structured result on a DT grid from 0 to ``stop``: ``time`` and the given columns (a number
    is a constant column, a function of t an array); every field float64, as simulate() gives."""
    t = np.arange(int(round(stop / DT)) + 1) * DT
    res = np.zeros(len(t), dtype=[("time", "f8")] + [(name, "f8") for name in columns])
    res["time"] = t
    for name, value in columns.items():
        res[name] = value(t) if callable(value) else value
    return res


def _between(a, b, inside=1.0, outside=0.0):
    """inside on [a, b), outside elsewhere."""
    return lambda t: np.where((t >= a - 1e-9) & (t < b - 1e-9), inside, outside)


# --------------------------------------------------------------------------- the scenario's fault


@pytest.mark.parametrize(
    "plant, expected",
    [
        (Y_OFFSET, 5.0),
        ({"process_fault": 2, "process_fault_magnitude": 0.3, "process_fault_time": 7.5}, 7.5),
        ({"fault_sensor": 0, "fault_time": 3.0}, None),
        ({}, None),
        (None, None),
    ],
    ids=["sensor", "process", "sensor-0", "empty", "none"],
)
def test_onset_is_the_injected_faults_time(plant, expected):
    """The sensor fault's fault_time, the process fault's process_fault_time, None without a fault."""
    assert metrics.onset(plant) == expected


@pytest.mark.parametrize(
    "plant, expected",
    [
        (Y_OFFSET, "y_offset_pos"),
        (dict(Y_OFFSET, fault_magnitude=-0.01), "y_offset_neg"),
        ({"fault_sensor": 3, "fault_kind": 1, "fault_magnitude": -1e5}, "p_A_offset_neg"),
        ({"fault_sensor": 7, "fault_kind": 3, "fault_magnitude": -0.001}, "y_fault"),
        ({"process_fault": 3, "process_fault_magnitude": 0.3}, "internal_leakage"),
        ({}, "fault_free"),
    ],
    ids=["y+", "y-", "p_A-", "y-drift", "leakage", "none"],
)
def test_expected_class_names_the_table_row(plant, expected):
    """Offsets map to <sensor>_offset_<sign>, other kinds of a sensor fault to <sensor>_fault,
    process faults to their names."""
    assert metrics.expected_class(plant) == expected


def test_first_time_is_the_first_true_sample_at_or_after():
    t = np.arange(10) * 0.5
    mask = np.array([0, 1, 0, 0, 1, 1, 0, 0, 0, 0], bool)
    assert metrics.first_time(t, mask) == 0.5
    assert metrics.first_time(t, mask, after=1.0) == 2.0
    assert metrics.first_time(t, mask, after=2.0) == 2.0
    assert metrics.first_time(t, mask, after=3.0) is None


# --------------------------------------------------------------------------- tracking


def test_tracking_rms_is_taken_from_1_s_to_the_onset():
    """The start-up transient (t < 1 s) and the faulty part (t >= onset) are left out: an error of
    3 mm in [1, 5) and 50 mm elsewhere gives 3 mm."""
    res = _result(y_ref=0.15, y_true=lambda t: 0.15 + _between(1.0, 5.0, 0.003, 0.05)(t))
    m = metrics.run_metrics(res, Y_OFFSET)
    assert m["tracking_rms"] == pytest.approx(0.003, rel=1e-9)


def test_tracking_rms_all_and_after_cover_the_run_after_1_s_and_after_the_onset():
    """Error 1 mm in [1, 5), 2 mm from the onset on: after = 2 mm; all = sqrt of the sample-weighted
    mean of the squares over t >= 1."""
    res = _result(y_ref=0.1, y_true=lambda t: 0.1 + np.where(t < 5.0 - 1e-9, 0.001, 0.002))
    m = metrics.run_metrics(res, Y_OFFSET)
    n1, n2 = 400, 501  # samples in [1, 5) and [5, 10]
    assert m["tracking_rms_after"] == pytest.approx(0.002, rel=1e-9)
    assert m["tracking_rms_all"] == pytest.approx(np.sqrt((n1 * 1e-6 + n2 * 4e-6) / (n1 + n2)), rel=1e-9)


def test_tracking_rms_without_a_fault_uses_the_whole_run_after_1_s():
    """No onset: tracking_rms over t >= 1, nothing after the onset."""
    res = _result(y_ref=0.1, y_true=lambda t: 0.1 + np.where(t < 1.0 - 1e-9, 0.05, 0.004))
    m = metrics.run_metrics(res, None)
    assert m["tracking_rms"] == pytest.approx(0.004, rel=1e-9)
    assert m["tracking_rms_after"] is None
    assert m["onset"] is None and m["expected"] == "fault_free"
    assert m["duration"] == pytest.approx(10.0)


def test_a_result_without_fault_manager_outputs_has_no_detection_figures():
    """Plant and controller only: tracking figures, no detection keys."""
    m = metrics.run_metrics(_result(y_ref=0.1, y_true=0.1), Y_OFFSET)
    assert "detection_delay" not in m and "false_alarms" not in m and "switch_time" not in m


# --------------------------------------------------------------------------- false alarms


def test_false_alarms_count_the_rising_edges_before_the_onset():
    """Three alarms before the onset at 5 s (one already on at t = 0), each 0.2 s long: 3 false
    alarms, 0.6 s of false alarm; the detection after the onset is not a false alarm."""

    def detected(t):
        on = np.zeros_like(t)
        for a in (0.0, 1.0, 3.0, 6.0):
            on += _between(a, a + 0.2)(t)
        return on

    res = _result(fault_detected=detected, fault_class=0.0)
    m = metrics.run_metrics(res, Y_OFFSET)
    assert m["false_alarms"] == 3
    assert m["false_alarm_time"] == pytest.approx(0.6, abs=1e-9)
    assert m["fault_free_time"] == pytest.approx(5.0, abs=1e-9)


def test_a_run_without_a_fault_is_fault_free_throughout():
    """No onset: every alarm is false; the fault-free time is the whole run (samples x dt)."""
    res = _result(fault_detected=_between(2.0, 2.5), fault_class=0.0)
    m = metrics.run_metrics(res, None)
    assert m["false_alarms"] == 1
    assert m["false_alarm_time"] == pytest.approx(0.5, abs=1e-9)
    assert m["fault_free_time"] == pytest.approx(1001 * DT, abs=1e-9)
    assert "detection_delay" not in m


# --------------------------------------------------------------------------- detection and isolation


def test_detection_delay_is_the_first_detection_after_the_onset_minus_the_onset():
    """fault_detected from 5.37 s with the onset at 5 s: detected, 0.37 s."""
    res = _result(fault_detected=_between(5.37, 99.0), fault_class=0.0)
    m = metrics.run_metrics(res, Y_OFFSET)
    assert m["detected"] is True
    assert m["detection_delay"] == pytest.approx(0.37, abs=1e-9)


def test_an_alarm_standing_at_the_onset_detects_with_zero_delay():
    """An alarm raised before the onset and still on at it: a false alarm, and detected at the
    onset (the definition: the first fault_detected at or after the onset)."""
    res = _result(fault_detected=_between(4.0, 99.0), fault_class=0.0)
    m = metrics.run_metrics(res, Y_OFFSET)
    assert m["false_alarms"] == 1
    assert m["detection_delay"] == pytest.approx(0.0, abs=1e-9)


def test_an_undetected_fault_has_no_delays_and_is_diagnosed_fault_free():
    res = _result(fault_detected=0.0, fault_class=0.0)
    m = metrics.run_metrics(res, Y_OFFSET, NAMES)
    assert m["detected"] is False
    assert m["detection_delay"] is None and m["isolation_delay"] is None
    assert m["diagnosed"] == "fault_free"


def test_isolation_is_the_first_class_diagnosed_after_the_onset():
    """Detected at 5.1 s, 'unknown' (99) first, y_offset_pos (12) from 5.5 s, p_A (5) later: the
    isolation delay is 0.5 s and the class the first one, y_offset_pos."""
    res = _result(
        fault_detected=_between(5.1, 99.0),
        fault_class=lambda t: _between(5.1, 5.5, 99.0)(t) + _between(5.5, 8.0, 12.0)(t) + _between(8.0, 99.0, 5.0)(t),
    )
    m = metrics.run_metrics(res, Y_OFFSET, NAMES)
    assert m["isolation_delay"] == pytest.approx(0.5, abs=1e-9)
    assert m["diagnosed"] == "y_offset_pos"


def test_a_diagnosis_before_the_onset_does_not_count_as_isolation():
    """A class shown before the onset (a false alarm's) is not the isolation of the injected fault."""
    res = _result(
        fault_detected=lambda t: _between(2.0, 3.0)(t) + _between(5.2, 99.0)(t),
        fault_class=lambda t: _between(2.0, 3.0, 5.0)(t) + _between(5.2, 99.0, 12.0)(t),
    )
    m = metrics.run_metrics(res, Y_OFFSET, NAMES)
    assert m["isolation_delay"] == pytest.approx(0.2, abs=1e-9)
    assert m["diagnosed"] == "y_offset_pos"


def test_model_not_valid_is_not_a_diagnosis():
    """Class 98 (model not valid) says that no diagnosis is made: isolation waits for a real class."""
    res = _result(
        fault_detected=_between(5.0, 99.0),
        fault_class=lambda t: _between(5.0, 6.0, 98.0)(t) + _between(6.0, 99.0, 12.0)(t),
    )
    m = metrics.run_metrics(res, Y_OFFSET, NAMES)
    assert m["isolation_delay"] == pytest.approx(1.0, abs=1e-9)
    assert m["diagnosed"] == "y_offset_pos"


def test_detected_but_never_isolated_is_unknown():
    """Symptoms after the onset, only class 99: no isolation delay, diagnosed 'unknown'."""
    res = _result(fault_detected=_between(5.3, 99.0), fault_class=_between(5.3, 99.0, 99.0))
    m = metrics.run_metrics(res, Y_OFFSET, NAMES)
    assert m["isolation_delay"] is None
    assert m["diagnosed"] == "unknown"


def test_diagnosed_is_the_code_without_class_names_and_the_code_as_text_for_an_unnamed_one():
    res = _result(fault_detected=_between(5.0, 99.0), fault_class=_between(5.0, 99.0, 7.0))
    assert metrics.run_metrics(res, Y_OFFSET)["diagnosed"] == 7
    assert metrics.run_metrics(res, Y_OFFSET, NAMES)["diagnosed"] == "7"


def test_model_not_valid_time_counts_the_samples_with_model_valid_false():
    res = _result(fault_detected=0.0, fault_class=0.0, model_valid=lambda t: 1.0 - _between(3.0, 4.5)(t))
    assert metrics.run_metrics(res, None)["model_not_valid_time"] == pytest.approx(1.5, abs=1e-9)


# --------------------------------------------------------------------------- the soft sensor after the switch


def _switched(stop, t_sw=5.5, err=None):
    """Soft sensor active from t_sw; y_C - y_true = err(t) (default: 1 mm for 5 s, then -4 mm)."""
    err = err or (lambda t: np.where(t < t_sw + 5.0 - 1e-9, 0.001, -0.004))
    return _result(
        stop,
        fault_detected=_between(5.1, 999.0),
        fault_class=_between(5.1, 999.0, 12.0),
        soft_sensor_active=_between(t_sw, 999.0),
        y_true=lambda t: 0.1 + 0.01 * t,
        y_C=lambda t: 0.1 + 0.01 * t + err(t),
    )


def test_switch_time_is_the_first_sample_with_the_soft_sensor_active():
    m = metrics.run_metrics(_switched(20.0), Y_OFFSET, NAMES)
    assert m["switch_time"] == pytest.approx(5.5, abs=1e-9)


def test_soft_sensor_errors_after_the_switch_are_absolute_values_at_those_times():
    """|y_C - y_true| 1 s after the switch (1 mm) and 10 s after (|-4 mm|); 50 s and 60 s after lie
    beyond a 20 s run: None."""
    m = metrics.run_metrics(_switched(20.0), Y_OFFSET, NAMES)
    assert m["y_C_error_1s"] == pytest.approx(0.001, rel=1e-9)
    assert m["y_C_error_10s"] == pytest.approx(0.004, rel=1e-9)
    assert m["y_C_error_50s"] is None and m["y_C_error_60s"] is None


def test_soft_sensor_rms_over_the_10_s_after_the_switch():
    """1 mm for 5 s, 4 mm for 5 s: sqrt((1 + 16) / 2) mm; the error after the 10 s does not count."""
    m = metrics.run_metrics(_switched(40.0), Y_OFFSET, NAMES)
    assert m["y_C_rms_10s"] == pytest.approx(np.sqrt((1e-6 + 16e-6) / 2), rel=1e-9)


def test_soft_sensor_rms_needs_10_s_after_the_switch():
    """A run that ends less than 10 s after the switch has no 10-s RMS."""
    m = metrics.run_metrics(_switched(12.0), Y_OFFSET, NAMES)
    assert m["y_C_rms_10s"] is None


def test_no_switch_means_no_soft_sensor_figures():
    res = _result(fault_detected=0.0, fault_class=0.0, soft_sensor_active=0.0, y_true=0.1, y_C=0.1)
    m = metrics.run_metrics(res, Y_OFFSET, NAMES)
    assert m["switch_time"] is None
    assert "y_C_rms_10s" not in m


# --------------------------------------------------------------------------- format_metrics


def _line(text, key):
    return next(line.split(None, 1)[1] for line in text.splitlines() if line.split()[0] == key)


def test_format_metrics_shows_delays_in_ms_times_in_s_and_flags_as_words():
    text = metrics.format_metrics(
        {"detection_delay": 0.0421, "switch_time": 5.5, "detected": True, "isolation_delay": None, "false_alarms": 0}
    )
    assert _line(text, "detection_delay") == "42.1 ms"
    assert _line(text, "switch_time") == "5.5 s"
    assert _line(text, "detected") == "yes"
    assert _line(text, "isolation_delay") == "-"
    assert _line(text, "false_alarms") == "0"


def test_format_metrics_shows_every_position_error_in_mm():
    """The position errors (tracking and soft sensor) are all in mm: the report lists them side by
    side, and a bare 0.0012 among values in mm reads as 0.0012 mm."""
    text = metrics.format_metrics(
        {"tracking_rms": 0.0012, "tracking_rms_all": 0.0015, "tracking_rms_after": 0.002, "y_C_rms_10s": 0.0003}
    )
    assert _line(text, "tracking_rms") == "1.2 mm"
    assert _line(text, "tracking_rms_all") == "1.5 mm"
    assert _line(text, "tracking_rms_after") == "2 mm"
    assert _line(text, "y_C_rms_10s") == "0.3 mm"
