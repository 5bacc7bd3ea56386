"""The results file of a campaign: an append-only CSV of run rows that survives being killed."""

import csv
import os
from pathlib import Path

from .spec import PARAM_COLUMNS

METRIC_COLUMNS = [
    "duration",
    "onset",
    "expected",
    "tracking_rms",
    "false_alarm_time",
    "false_alarms",
    "fault_free_time",
    "detected",
    "detection_delay",
    "isolation_delay",
    "diagnosed",
    "switch_time",
    "y_C_error_1s",
    "y_C_error_10s",
    "y_C_error_50s",
    "y_C_error_60s",
    "y_C_rms_10s",
    "symptoms_detection",
    "symptoms_isolation",
    "direction_isolation",
]
BOOK_COLUMNS = ["status", "error", "attempts", "wall_time", "host", "finished"]
COLUMNS = PARAM_COLUMNS + METRIC_COLUMNS + BOOK_COLUMNS
#: columns that hold strings which pandas would otherwise read as numbers
STRING_COLUMNS = {
    "symptoms_detection": str,
    "symptoms_isolation": str,
    "direction_isolation": str,
    "error": str,
    "diagnosed": str,
    "expected": str,
}


class ResultsFile:
    """Append-only CSV of run rows; survives being killed at any point.

    A partial last line (killed while writing) is cut off when the file is
    opened again. A row with a column the header lacks rewrites the file
    (atomically) with the wider header.
    """

    def __init__(self, path):
        import fcntl

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.path.with_name(self.path.name + ".lock"), "w")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise RuntimeError(f"another campaign is writing {self.path}") from None
        self.header = list(COLUMNS)
        self.done = {}  # run_id -> status
        if self.path.exists() and self.path.stat().st_size > 0:
            self._repair()
            with open(self.path, newline="") as f:
                reader = csv.reader(f)
                self.header = next(reader)
                i_id = self.header.index("run_id")
                i_st = self.header.index("status") if "status" in self.header else None
                for rec in reader:
                    if len(rec) == len(self.header):
                        self.done[rec[i_id]] = rec[i_st] if i_st is not None else "ok"
        else:
            with open(self.path, "w", newline="") as f:
                csv.writer(f).writerow(self.header)
        self._file = open(self.path, "a", newline="")
        self._writer = csv.writer(self._file)

    def descriptors(self):
        """The open files' descriptors (the lock's, the CSV's): for a forked worker to close, so
        that its copy neither holds the lock past the campaign nor can write the file."""
        return (self._lock.fileno(), self._file.fileno())

    def _repair(self):
        with open(self.path, "rb+") as f:
            data = f.read()
            if data.endswith(b"\n"):
                return
            cut = data.rfind(b"\n") + 1
            f.truncate(cut)

    def write(self, row):
        extra = [k for k in row if k not in self.header]
        if extra:
            self._widen(extra)
        self._writer.writerow(["" if row.get(k) is None else row.get(k) for k in self.header])
        self._file.flush()
        os.fsync(self._file.fileno())
        self.done[str(row["run_id"])] = row.get("status", "ok")

    def _widen(self, extra):
        self._file.close()
        with open(self.path, newline="") as f:
            rows = list(csv.reader(f))[1:]
        header = self.header + extra
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            for rec in rows:
                w.writerow(rec + [""] * len(extra))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        self.header = header
        self._file = open(self.path, "a", newline="")
        self._writer = csv.writer(self._file)

    def close(self):
        self._file.close()
        self._lock.close()


def read_results(path):
    """A results CSV as a pandas DataFrame, the last row of each run_id kept."""
    import pandas as pd

    df = pd.read_csv(path, dtype=STRING_COLUMNS, keep_default_na=True)
    if "run_id" in df:
        df = df.drop_duplicates("run_id", keep="last").reset_index(drop=True)
    return df
