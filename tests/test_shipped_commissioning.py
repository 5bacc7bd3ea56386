"""Whether the shipped commissioning (src/faultmanager/data/commissioning.json) is what today's code
makes from the project plant with the documented commands (docs/commissioning.md, "The shipped
data").

It is not, and the second test says so (xfail, strict: it fails the day it passes, so that the mark
goes with the defect). The recordings are reproducible: `servoaxis record` with seeds 20/40/60
gives the file's samples per regime exactly, its temperature and speed ranges within 6 mK and
1e-5. The commissioning code has changed since the file was written (09:28 on 2026-12-16) and the
file was not regenerated: today's code gives 451 other values, among them x0 20.21 against 20.53 um
and the saturated regime's thresholds c0 0.097-0.150 against 0.106-0.242 mm. Not regenerated here,
because that changes the FaultManager's behaviour and every campaign in docs/results ran this file.
"""

import json
import math

import pytest

from servoaxis.paths import CORE_DATA

pytestmark = pytest.mark.slow

#: (start temperature [K], seed of servoaxis record's program) of the shipped recordings (docs/commissioning.md)
RECORDINGS = ((293.15, 20), (313.15, 40), (333.15, 60))
#: the program they were recorded with had no moves at its end (`--edge-speeds none`; today's default
#: appends a 24 mm/s move)
EDGE_SPEEDS = ()
#: fields that name the run rather than the result
VOLATILE = ("created", "recordings", "report", "seconds")


def _close(a, b, path="$"):
    """Paths where two JSON values differ (floats to 1e-9 relative: the same code on the same
    libraries gives the same bits, another BLAS may round differently)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return [f"{path}: keys {sorted(set(a) ^ set(b))}"]
        return [d for k in a for d in _close(a[k], b[k], f"{path}.{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _close(x, y, f"{path}[{i}]")]
    if isinstance(a, float) or isinstance(b, float):
        ok = (
            isinstance(a, (int, float))
            and isinstance(b, (int, float))
            and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-15)
        )
        return [] if ok else [f"{path}: {a!r} != {b!r}"]
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


@pytest.fixture(scope="module")
def remade(fmu_paths, tmp_path_factory):
    """The documented commands rerun: three recordings, their commissioning (a dict)."""
    from servoaxis.design.commission import commission
    from servoaxis.design.record import record

    d = tmp_path_factory.mktemp("shipped")
    recs = [
        record(
            fmu_paths["HydraulicServoAxis"], d / f"nominal_{seed}C.csv", T_start=T, seed=seed, edge_speeds=EDGE_SPEEDS
        )
        for T, seed in RECORDINGS
    ]
    return json.loads(json.dumps(commission(recs, verbose=False)))


def _shipped():
    return json.loads((CORE_DATA / "commissioning.json").read_text())


def test_the_shipped_recordings_are_what_the_documented_commands_record(remade):
    """The same program and seeds: the same samples per regime, the same temperature and speed ranges
    within 0.01 K and 1e-4 (the plant and the master have changed in the last digits since)."""
    shipped = _shipped()
    assert remade["regime_samples"] == shipped["regime_samples"]
    for a, b in zip(remade["recordings"], shipped["recordings"]):
        assert a["source"] == b["source"] and a["seconds"] == b["seconds"]
        assert a["T_P_C"] == pytest.approx(b["T_P_C"], abs=0.01)
        assert a["speed_m_s"] == pytest.approx(b["speed_m_s"], rel=1e-4)


@pytest.mark.xfail(strict=True, reason="the shipped file predates today's commissioning code (module docstring)")
def test_the_shipped_commissioning_is_remade_from_the_documented_recordings(remade):
    made, shipped = dict(remade), _shipped()
    for k in VOLATILE:
        made.pop(k, None)
        shipped.pop(k, None)
    diffs = _close(made, shipped)
    assert not diffs, f"{len(diffs)} values differ, first: {diffs[:5]}"
