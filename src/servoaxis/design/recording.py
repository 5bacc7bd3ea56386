"""Recordings of fault-free operation: the data a FaultManager is commissioned from (INTERFACE.md, "Commissioning").

A recording is a CSV file (header row, comma-separated) or a Parquet file with
the columns ``time`` [s] and the seven sensors ``p_S p_P p_A p_B`` [Pa],
``T_P`` [K], ``y_V y`` [m], optionally the valve command ``u`` [1] and the load
force ``F_load`` [N] (kept for reports), sampled uniformly at T_0.

:func:`read` loads one and :func:`check` refuses what cannot be commissioned
from, with a message that says what is wrong and what to do (pressures in
bar, temperatures in degC, non-uniform time, gaps, too little motion ...).
What makes a *good* recording is in docs/commissioning.md.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from faultmanager.classes import SENSORS
from faultmanager.params import Params

REQUIRED = ("time", *SENSORS)
OPTIONAL = ("u", "F_load")

#: what a commissioning needs at least (docs/commissioning.md says why)
MIN_SECONDS_TOTAL = 60.0  # all recordings together
MIN_SECONDS_EACH = 10.0  # one recording (the residual windows and filters need to settle)
MIN_DIRECTION_FRACTION = 0.05  # of the samples with the spool open in each direction
MIN_SPEED = 2e-3  # [m/s] the piston must reach in each direction
MIN_OPENING_SPAN = 0.15  # of y_V_max: the spool openings must cover at least this much
SAMPLE_TOL = 1e-3  # relative tolerance on the sampling interval


class RecordingError(ValueError):
    """A recording that cannot be commissioned from; the message says why and what to do."""


@dataclass
class Recording:
    """One recording as plain numpy arrays (SI units), with where it came from."""

    source: str
    time: np.ndarray
    signals: dict = field(repr=False)

    def __getitem__(self, name):
        if name == "time":
            return self.time
        return self.signals[name]

    def __contains__(self, name):
        return name == "time" or name in self.signals

    @property
    def names(self):
        return ("time", *self.signals)

    @property
    def T_0(self):
        return float(np.median(np.diff(self.time))) if len(self.time) > 1 else float("nan")

    @property
    def duration(self):
        return float(self.time[-1] - self.time[0]) if len(self.time) else 0.0

    def slice(self, i0, i1, tag=""):
        """Samples i0 .. i1 - 1 as a recording of their own."""
        return Recording(
            f"{self.source}{tag}", self.time[i0:i1].copy(), {k: v[i0:i1].copy() for k, v in self.signals.items()}
        )


def read(path) -> Recording:
    """A recording from a CSV or Parquet file (columns as in the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such file")
    if path.suffix.lower() in (".parquet", ".pq"):
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        cols = {name: np.asarray(table.column(name).to_numpy(), dtype=float) for name in table.column_names}
    else:
        cols = _read_csv(path)
    missing = [c for c in REQUIRED if c not in cols]
    if missing:
        raise RecordingError(
            f"{path}: missing column(s) {', '.join(missing)}; a recording needs "
            f"{', '.join(REQUIRED)} in SI units (Pa, K, m), optionally {', '.join(OPTIONAL)}"
        )
    signals = {c: cols[c] for c in (*SENSORS, *OPTIONAL) if c in cols}
    return Recording(str(path), cols["time"], signals)


def _read_csv(path):
    import pandas as pd

    try:
        df = pd.read_csv(path)
    except Exception as exc:  # noqa: BLE001 - a message for the user, not a traceback
        raise RecordingError(f"{path}: not a readable CSV file ({exc})") from None
    out = {}
    for c in df.columns:
        name = str(c).strip().strip('"')
        try:
            out[name] = df[c].to_numpy(dtype=float)
        except (TypeError, ValueError):
            if name in REQUIRED or name in OPTIONAL:
                raise RecordingError(f"{path}: column {name} holds text that is not a number") from None
    return out


def write(path, data, names=(*REQUIRED, *OPTIONAL)) -> Path:
    """Write the columns ``names`` of ``data`` (a structured array, a Recording or a dict of arrays)
    as CSV or Parquet (by the suffix), atomically: a reader never sees a half-written file."""
    import os

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    available = (
        data.dtype.names if hasattr(data, "dtype") else tuple(data.names if isinstance(data, Recording) else data)
    )
    cols = {n: np.asarray(data[n], dtype=float) for n in names if n in available}
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    if path.suffix.lower() in (".parquet", ".pq"):
        import pyarrow as pa
        import pyarrow.parquet as pq

        pq.write_table(pa.table(cols), tmp, compression="zstd")
    else:
        with open(tmp, "w") as f:
            f.write(",".join(cols) + "\n")
            np.savetxt(f, np.column_stack(list(cols.values())), delimiter=",", fmt="%.10g")
    os.replace(tmp, path)
    return path


# --------------------------------------------------------------------------- checks


def check(rec: Recording, T_0=1e-3, stroke=0.3, y_V_max=1e-3, p_sensor_range=160e5, p_max_factor=Params.p_max_factor):
    """Refuse a recording the commissioning cannot use (RecordingError with what to do).

    Checked, in this order: enough samples, time increasing and uniform at ``T_0``, every value
    finite, units (pressures in Pa not bar, T_P in K not degC, positions in m not mm), pressures
    within the highest reading the FaultManager takes as plausible (``p_max_factor`` x
    ``p_sensor_range``, its Params), the position within the stroke, the length. Motion and
    excitation are checked over all recordings together (:func:`check_excitation`)."""
    src = rec.source
    t = rec.time
    if len(t) < 3:
        raise RecordingError(f"{src}: only {len(t)} samples")
    _check_time(src, t, T_0)
    for name in rec.signals:
        _check_finite(src, name, rec[name], t)
    _check_units(src, rec, stroke, y_V_max, p_sensor_range, p_max_factor)
    if rec.duration < MIN_SECONDS_EACH:
        raise RecordingError(
            f"{src}: {rec.duration:.1f} s of operation; each recording needs at least "
            f"{MIN_SECONDS_EACH:g} s (the residual windows and filters must settle); "
            "record longer or join it with the next one"
        )


def _check_time(src, t, T_0):
    dt = np.diff(t)
    bad = np.flatnonzero(~(dt > 0.0))
    if bad.size:
        i = int(bad[0]) + 1
        raise RecordingError(
            f"{src}: time does not increase at row {i + 1} (t = {t[i]!r} s after {t[i - 1]!r} s): "
            "sort the recording by time and remove repeated rows"
        )
    med = float(np.median(dt))
    if abs(med - T_0) > SAMPLE_TOL * T_0:
        raise RecordingError(
            f"{src}: sampled every {med * 1e3:.4g} ms, the FaultManager runs at T_0 = "
            f"{T_0 * 1e3:.4g} ms: record (or resample) at T_0, or commission with --T0 {med:.6g}"
        )
    off = np.flatnonzero(np.abs(dt - T_0) > SAMPLE_TOL * T_0)
    if off.size:
        i = int(off[0]) + 1
        raise RecordingError(
            f"{src}: the sampling is not uniform: {off.size} steps differ from T_0 = "
            f"{T_0 * 1e3:g} ms (the first at t = {t[i]:.6g} s, a step of {dt[i - 1] * 1e3:.4g} ms); "
            "a gap or a jitter of the logger: split the recording at the gap or resample it uniformly"
        )


def _check_finite(src, name, x, t):
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise RecordingError(
            f"{src}: column {name} has {bad.size} non-finite value(s) (NaN or inf; the first at "
            f"t = {t[bad[0]]:.6g} s): a commissioning recording must be of fault-free operation "
            "with every sensor reading; cut that part out"
        )


def _check_units(src, rec, stroke, y_V_max, p_sensor_range, p_max_factor):
    for name in ("p_S", "p_P", "p_A", "p_B"):
        x = rec[name]
        med = float(np.median(np.abs(x)))
        if 0.5 < float(np.max(np.abs(x))) < 1e3:
            raise RecordingError(
                f"{src}: {name} looks like bar, not Pa (median {med:.4g}, max "
                f"{np.max(x):.4g}): pressures must be in Pa; multiply by 1e5"
            )
        # a reading the FaultManager would diagnose as implausible (a sensor fault) in operation
        # cannot be fault-free data; on a real axis it means the sensor's range is too small for
        # the pressures the axis reaches (the rod side intensifies p_S by A_A / A_B)
        if np.max(x) > p_max_factor * p_sensor_range:
            i = int(np.argmax(x))
            raise RecordingError(
                f"{src}: {name} reaches {x[i] / 1e5:.1f} bar at t = {rec.time[i]:.6g} s, above the "
                f"highest reading the FaultManager takes as plausible ({p_max_factor:g} x the sensor "
                f"range p_sensor_range = {p_sensor_range / 1e5:g} bar), which it would diagnose as a "
                "sensor fault: check the units and p_sensor_range in the geometry file; if the axis "
                "does reach that pressure, fit sensors of a larger range"
            )
    T = rec["T_P"]
    if float(np.median(T)) < 150.0:
        raise RecordingError(
            f"{src}: T_P looks like degC, not K (median {np.median(T):.4g}): temperatures must be in K; add 273.15"
        )
    y = rec["y"]
    if np.max(np.abs(y)) > 5.0 * stroke and np.max(np.abs(y)) < 5e3 * stroke:
        raise RecordingError(
            f"{src}: y looks like mm, not m (max {np.max(y):.4g} against a stroke of {stroke:g} m): "
            "positions must be in m; divide by 1000"
        )
    margin = max(0.02, 0.05 * stroke)
    if np.min(y) < -margin or np.max(y) > stroke + margin:
        raise RecordingError(
            f"{src}: y leaves the stroke [0, {stroke:g}] m (min {np.min(y):.4g}, max {np.max(y):.4g} m): "
            "check the sensor's zero (y = 0 is fully retracted) and the stroke in the geometry file"
        )
    yv = rec["y_V"]
    if np.max(np.abs(yv)) > 5.0 * y_V_max:
        raise RecordingError(
            f"{src}: y_V reaches {np.max(np.abs(yv)):.4g}, more than 5 x the spool travel "
            f"y_V_max = {y_V_max:g} m: positions must be in m (mm or um?), or set y_V_max "
            "in the geometry file"
        )


def check_excitation(recs, y_V_max=1e-3, y_V_min=2e-5):
    """Refuse recordings that together do not show the axis enough to fit its model."""
    total = sum(r.duration for r in recs)
    if total < MIN_SECONDS_TOTAL:
        raise RecordingError(
            f"the recordings hold {total:.1f} s of operation; commissioning needs at least "
            f"{MIN_SECONDS_TOTAL:g} s (docs/commissioning.md: about 90 s per temperature)"
        )
    yv = np.concatenate([r["y_V"] for r in recs])
    v = np.concatenate([np.gradient(r["y"], r.time) for r in recs])
    for sign, word in ((1.0, "extended"), (-1.0, "retracted")):
        open_frac = float(np.mean(sign * yv > y_V_min))
        fast = float(np.quantile(sign * v, 0.99))
        if open_frac < MIN_DIRECTION_FRACTION or fast < MIN_SPEED:
            raise RecordingError(
                f"the piston hardly ever {word} (spool open that way in {open_frac * 100:.1f} % "
                f"of the samples, 99th percentile of the speed {fast * 1e3:.2f} mm/s): record moves "
                "in both directions, slow and fast"
            )
    for sign, word in ((1.0, "positive"), (-1.0, "negative")):
        opening = sign * yv[sign * yv > y_V_min]
        span = (
            (float(np.quantile(opening, 0.99)) - float(np.quantile(opening, 0.01))) / y_V_max if opening.size else 0.0
        )
        if span < MIN_OPENING_SPAN:
            raise RecordingError(
                f"too little excitation: the {word} spool openings span only {span * 100:.1f} % of "
                f"the spool travel ({y_V_max * 1e3:g} mm); the valve curve cannot be fitted: "
                "record slow and fast moves (several speeds, e.g. a multisine) in both directions"
            )


def fmt_duration(seconds):
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


def summary(rec: Recording):
    """One line per recording for reports: duration, temperatures, speeds, load."""
    T = rec["T_P"] - 273.15
    v = np.gradient(rec["y"], rec.time)
    return {
        "source": Path(rec.source).name,
        "seconds": rec.duration,
        "T_P_C": [float(np.min(T)), float(np.max(T))],
        "speed_m_s": [float(np.min(v)), float(np.max(v))],
        "has_u": "u" in rec,
        "has_F_load": "F_load" in rec,
        "F_load_N": ([float(np.min(rec["F_load"])), float(np.max(rec["F_load"]))] if "F_load" in rec else None),
        "T_0": rec.T_0 if math.isfinite(rec.T_0) else None,
    }
