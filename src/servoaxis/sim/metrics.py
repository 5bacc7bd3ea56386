"""Figures of merit of one closed-loop run, from its recorded result.

Definitions follow the FDI benchmarks (DAMADICS, Bartys et al. 2006):
detection delay = first fault_detected after the onset minus the onset;
a false alarm is fault_detected while no fault has been injected; isolation
is the class diagnosed first after the onset. All times in seconds.
"""

import math

import numpy as np

#: the class each injected fault should be diagnosed as; (sensor, sign) -> name
SENSOR_NAMES = {1: "p_S", 2: "p_P", 3: "p_A", 4: "p_B", 5: "T_P", 6: "y_V", 7: "y"}
PROCESS_NAMES = {1: "supply_line_congestion", 2: "return_line_congestion", 3: "internal_leakage"}


def onset(plant):
    """Onset time of the injected fault of a scenario's plant parameters, or None."""
    plant = plant or {}
    if plant.get("fault_sensor", 0):
        return float(plant.get("fault_time", 0.0))
    if plant.get("process_fault", 0):
        return float(plant.get("process_fault_time", 0.0))
    return None


def expected_class(plant):
    """Name of the class the fault of ``plant`` parameters should be diagnosed as.

    Sensor offsets map to the paper's Table 1 rows by sign; the other sensor
    fault kinds of the position sensor count as position-sensor faults
    (the soft sensor must take over), of any sign.
    """
    plant = plant or {}
    sensor = plant.get("fault_sensor", 0)
    if sensor:
        name = SENSOR_NAMES[sensor]
        kind = plant.get("fault_kind", 1)
        magnitude = plant.get("fault_magnitude", 0.0)
        if kind == 1:
            return f"{name}_offset_{'pos' if magnitude > 0 else 'neg'}"
        return f"{name}_fault"
    process = plant.get("process_fault", 0)
    if process:
        return PROCESS_NAMES[process]
    return "fault_free"


def first_time(t, mask, after=-math.inf):
    """First t where ``mask`` is true and t >= after, or None."""
    idx = np.flatnonzero(mask & (t >= after))
    return float(t[idx[0]]) if idx.size else None


def run_metrics(result, plant=None, class_names=None, second_fault=None):
    """Dict of the run's metrics (plain floats / ints / strings; None where not applicable)."""
    t = result["time"]
    names = result.dtype.names
    t_fault = onset(plant)
    m = {"duration": float(t[-1] - t[0]), "onset": t_fault, "expected": expected_class(plant)}

    if "y_ref" in names and "y_true" in names:
        settle = t >= min(1.0, t[-1])
        end = t < (t_fault if t_fault is not None else math.inf)
        window = settle & end
        if window.any():
            err = result["y_true"][window] - result["y_ref"][window]
            m["tracking_rms"] = float(np.sqrt(np.mean(err**2)))
        # the control error of the whole run and after the onset (never harm: against the same run
        # without a FaultManager)
        err = result["y_true"] - result["y_ref"]
        m["tracking_rms_all"] = float(np.sqrt(np.mean(err[settle] ** 2))) if settle.any() else None
        after = t >= (t_fault if t_fault is not None else math.inf)
        m["tracking_rms_after"] = float(np.sqrt(np.mean(err[after] ** 2))) if after.any() else None

    if "fault_detected" not in names:
        return m

    detected = result["fault_detected"] > 0.5
    before = t < (t_fault if t_fault is not None else math.inf)
    m["false_alarm_time"] = float(np.count_nonzero(detected & before) * _dt(t))
    m["false_alarms"] = int(
        np.count_nonzero(np.diff(detected[before].astype(int)) == 1)
        + (1 if before.any() and detected[before][0] else 0)
    )
    m["fault_free_time"] = float(np.count_nonzero(before) * _dt(t))

    if t_fault is not None:
        t_det = first_time(t, detected, after=t_fault)
        m["detected"] = t_det is not None
        m["detection_delay"] = None if t_det is None else t_det - t_fault
        cls = result["fault_class"]
        diagnosed = (cls > 0) & (cls != 99) & (cls != 98)  # 98: model not valid (no diagnosis)
        t_iso = first_time(t, diagnosed, after=t_fault)
        m["isolation_delay"] = None if t_iso is None else t_iso - t_fault
        if t_iso is not None:
            code = int(cls[np.searchsorted(t, t_iso)])
            m["diagnosed"] = class_names.get(code, str(code)) if class_names else code
        else:
            m["diagnosed"] = "unknown" if (detected & (t >= t_fault)).any() else "fault_free"

    if "model_valid" in names:
        m["model_not_valid_time"] = float(np.count_nonzero(result["model_valid"] < 0.5) * _dt(t))

    if "soft_sensor_active" in names:
        active = result["soft_sensor_active"] > 0.5
        t_sw = first_time(t, active)
        m["switch_time"] = t_sw
        if t_sw is not None and "y_true" in names:
            err = result["y_C"] - result["y_true"]
            for after in (1.0, 10.0, 50.0, 60.0):
                k = np.searchsorted(t, t_sw + after)
                m[f"y_C_error_{after:g}s"] = float(abs(err[k])) if k < len(t) else None
            win = (t >= t_sw) & (t < t_sw + 10.0)
            m["y_C_rms_10s"] = float(np.sqrt(np.mean(err[win] ** 2))) if t[-1] >= t_sw + 10.0 else None
            if "y_hat_sigma" in names:
                m.update(degraded_metrics(result, t_sw, second_fault, class_names))
    return m


#: windows after the switch [s] over which the degraded metrics take the largest |y_C - y_true|
MAX_WINDOWS = (60.0, 120.0, 300.0, 600.0)
#: the second level is armed this long after the switch (faultmanager.after_switch.N_ARM)
ARM_TIME = 0.5


def expected_second_class(second_fault):
    """The class a second fault should be diagnosed as: offsets by sign, stuck and loss as
    ``<sensor>_invalid`` (a frozen or non-finite reading), other kinds ``<sensor>_fault``."""
    if not second_fault:
        return "fault_free"
    sensor = second_fault["sensor"]
    sensor = SENSOR_NAMES[sensor] if isinstance(sensor, int) else sensor
    kind = second_fault.get("kind", 1)
    kind = {"offset": 1, "gain": 2, "drift": 3, "stuck": 4, "loss": 5, "noise": 6}.get(kind, kind)
    if kind == 1:
        return f"{sensor}_offset_{'pos' if second_fault.get('magnitude', 0.0) > 0 else 'neg'}"
    if kind in (4, 5):
        return f"{sensor}_invalid"
    return f"{sensor}_fault"


def stop_contacts(t, y_true, stroke, after):
    """Start times (t >= after) of the piston's contacts with an end stop (the true position at or
    beyond 0 or the stroke)."""
    at = (y_true <= 1e-6) | (y_true >= stroke - 1e-6)
    starts = np.flatnonzero(at[1:] & ~at[:-1]) + 1
    return [float(t[k]) for k in starts if t[k] >= after]


def degraded_metrics(result, t_sw, second_fault=None, class_names=None, stroke=0.3):
    """The soft sensor after the switch (docs/results/degraded.md): the largest error over growing windows,
    the error after end-stop contacts, how often its 3-sigma bound covered the error, and the second
    fault's detection, isolation and effect."""
    t = result["time"]
    err = np.abs(result["y_C"] - result["y_true"])
    after = t >= t_sw
    m = {}
    for w in MAX_WINDOWS:
        m[f"y_C_error_max_{w:g}s"] = float(err[after & (t <= t_sw + w)].max()) if t[-1] >= t_sw + w else None
    m["y_C_error_max"] = float(err[after].max())
    m["sigma_coverage"] = float(np.mean(err[after] <= 3.0 * result["y_hat_sigma"][after]))
    contacts = stop_contacts(t, result["y_true"], stroke, t_sw)
    worst = None
    for tc in contacts:
        win = (t >= tc + 0.05) & (t <= tc + 1.0)
        if win.any():
            worst = max(worst or 0.0, float(err[win].max()))
    m["stop_contacts"] = len(contacts)
    m["stop_error_max_1s"] = worst
    if "second_fault_class" in result.dtype.names:
        m.update(_second_fault_metrics(result, t_sw, second_fault, class_names))
    return m


def _second_fault_metrics(result, t_sw, second_fault, class_names):
    t = result["time"]
    cls = result["second_fault_class"]
    healthy = result["soft_sensor_healthy"] > 0.5
    t2 = float(second_fault["time"]) if second_fault else math.inf
    armed = t >= t_sw + ARM_TIME
    before = armed & (t < t2)
    m = {
        "second_expected": expected_second_class(second_fault),
        "second_false_alarm": bool(np.any(cls[before] != 0)),
        "second_false_alarm_time": float(np.count_nonzero(cls[before] != 0) * _dt(t)),
        "second_armed_time": float(np.count_nonzero(before) * _dt(t)),
        "unhealthy_before_second": bool(np.any(~healthy[before])),
        # how long a fault-free axis was told to stop (the availability the status costs)
        "unhealthy_time_before_second": float(np.count_nonzero(~healthy[before]) * _dt(t)),
    }
    if not second_fault:
        return m
    t_det = first_time(t, cls != 0, after=t2)
    t_iso = first_time(t, (cls != 0) & (cls != 99), after=t2)
    t_unh = first_time(t, ~healthy, after=t2)
    m["second_detection_delay"] = None if t_det is None else t_det - t2
    m["second_isolation_delay"] = None if t_iso is None else t_iso - t2
    code = int(cls[np.searchsorted(t, t_iso)]) if t_iso is not None else (99 if t_det is not None else 0)
    m["second_diagnosed"] = class_names.get(code, str(code)) if class_names else code
    m["unhealthy_delay"] = None if t_unh is None else t_unh - t2
    err = np.abs(result["y_C"] - result["y_true"])
    win = (t >= t2) & (t <= t2 + 60.0)
    m["y_C_error_max_after_second_60s"] = float(err[win].max()) if t[-1] >= t2 + 60.0 - 1e-9 else None
    m["y_C_error_max_after_second"] = float(err[t >= t2].max())
    # the error the FaultManager vouched for: a runaway while soft_sensor_healthy is true is what a
    # machine cannot guard against (an unhealthy status lets it stop)
    vouched = (t >= t2) & healthy
    m["y_C_error_max_healthy_after_second"] = float(err[vouched].max()) if vouched.any() else 0.0
    return m


def _dt(t):
    return float(t[1] - t[0]) if len(t) > 1 else 0.0


def class_names():
    """code -> name of the FaultManager's classes."""
    from faultmanager.classes import CLASSES

    return dict(CLASSES)


def format_metrics(m):
    """A short human-readable summary, one figure a line."""
    lines = []
    for key, value in m.items():
        if value is None:
            text = "-"
        elif isinstance(value, bool):
            text = "yes" if value else "no"
        elif isinstance(value, float):
            if key.startswith(("y_C_", "tracking_rms")):
                text = f"{value * 1e3:.4g} mm"
            elif key.endswith(("delay", "time", "duration", "onset")):
                text = f"{value * 1e3:.4g} ms" if key.endswith("delay") else f"{value:.6g} s"
            else:
                text = f"{value:.6g}"
        else:
            text = str(value)
        lines.append(f"  {key:<22} {text}")
    return "\n".join(lines)
