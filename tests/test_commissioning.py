"""Commissioning from recordings (servoaxis record -> servoaxis commission -> the core with the file)."""

import json

import pytest

from faultmanager import Manager, Params
from faultmanager.classes import SENSORS
from faultmanager.commissioning import CommissioningError, params_from_file
from servoaxis.cli import main as cli
from servoaxis.design import recording
from servoaxis.design.commission import commission
from servoaxis.design.record import record

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def axis(tmp_path_factory, fmu_paths):
    d = tmp_path_factory.mktemp("axis")
    recs = [
        record(fmu_paths["HydraulicServoAxis"], d / f"rec{T}.csv", T_start=273.15 + T, seed=T, stop_time=45.0)
        for T in (30, 50)
    ]
    data = commission(recs, {}, d / "axis.json", d / "axis.html", verbose=False)
    return d, recs, data


def test_the_file_holds_what_the_core_needs(axis):
    d, _, data = axis
    assert data["format"] == "servoaxis-commissioning" and data["version"] == 2
    assert set(data["geometry"]) >= {"A_A", "A_B", "V_0A", "V_0B", "stroke", "p_sensor_range", "y_V_max"}
    assert len(data["temperatures"]) == 2 and len(data["thresholds"]) == len(data["regime_edges"]) + 1
    assert data["envelope"]["T_P"][0] < 303.2 and data["envelope"]["T_P"][1] > 323.1
    assert abs(data["spool"]["f_V"] - 80.0) < 2.0 and abs(data["spool"]["zeta_V"] - 0.7) < 0.03
    assert (d / "axis.html").read_text().count("Commissioned envelope") == 1
    assert not list(d.glob(".*tmp"))


def _replay(path, rec, offset=None):
    m = Manager(params_from_file(path, u_available=True))
    alarms = valid = 0
    cols = [rec[s].copy() for s in SENSORS]
    if offset:
        name, value, t0 = offset
        cols[SENSORS.index(name)][rec.time >= t0] += value
    u = rec["u"]
    for k in range(len(rec.time)):
        m.step(*(c[k] for c in cols), u[k - 1] if k else 0.0)
        alarms += m.fault_detected
        valid += m.model_valid
    m.valid_share = valid / len(rec.time)
    return m, alarms


def test_the_commissioned_core_is_quiet_on_its_axis_and_detects_an_offset(axis):
    d, recs, _ = axis
    rec = recording.read(recs[1])
    m, alarms = _replay(d / "axis.json", rec)
    assert alarms == 0 and m.valid_share > 0.6  # its own recording: mostly inside its envelope
    m, alarms = _replay(d / "axis.json", rec, ("y", 0.006, 30.0))
    assert m.fault_detected and m.soft_sensor_active and m.fault_name == "y_offset_pos"


def test_a_file_of_another_geometry_or_version_is_refused(axis):
    d, _, data = axis
    with pytest.raises(CommissioningError, match="geometry field A_A"):
        Manager(params_from_file(d / "axis.json", A_A=2e-3))
    bad = dict(data, version=1)
    (d / "old.json").write_text(json.dumps(bad))
    with pytest.raises(CommissioningError, match="version 1"):
        Manager(Params(commissioning_file=str(d / "old.json")))


def test_a_bad_recording_is_refused_and_nothing_is_written(axis, tmp_path, capsys):
    d, recs, _ = axis
    rec = recording.read(recs[0])
    rec.signals["p_A"] = rec["p_A"] / 1e5  # logged in bar
    bad = recording.write(tmp_path / "bar.csv", rec)
    out = tmp_path / "never.json"
    with pytest.raises(SystemExit, match="p_A looks like bar"):
        cli(["commission", str(bad), str(recs[1]), "--out", str(out)])
    assert not out.exists()


def test_a_variants_cached_commissioning_is_keyed_by_its_code_too():
    """servoaxis.design.variants caches each variant's commissioning under out/variants/<key>: the key
    changes with the variant and with the code that commissions it (a new commit must not reuse an
    old commit's files), and is stable otherwise."""
    from servoaxis.design import variants

    v = {"Q_V_nom": 5e-4}
    assert variants.key_of(v) == variants.key_of(dict(v))
    assert variants.key_of(v) != variants.key_of({"Q_V_nom": 5.1e-4})
    assert variants.key_of(v, code="a") != variants.key_of(v, code="b")
    assert variants.key_of(v) == variants.key_of(v, code=variants._code_hash())


def test_the_smallest_detectable_offset_is_the_first_of_an_unbroken_run_at_the_rate():
    """detectability.smallest_at: the smallest tested size detected at >= 95 % and at every larger
    one; a larger size that drops below the rate (a chunk lost to the threshold's slope) voids the
    smaller ones, and none at the rate gives None (the report's 'none up to 3 %')."""
    from servoaxis.design.detectability import smallest_at

    fs = (0.005, 0.01, 0.02, 0.03)
    assert smallest_at([0.5, 0.96, 1.0, 1.0], fs) == 0.01
    assert smallest_at([0.96, 0.5, 1.0, 1.0], fs) == 0.02
    assert smallest_at([0.5, 0.77, 0.77, 0.9], fs) is None
    assert smallest_at([1.0, 1.0, 1.0, 1.0], fs) == 0.005
