"""The demo's result files: the full-rate result as Parquet that reads back exactly, and a CSV at a
tenth of the rate for people (the full-rate CSV of the paper's 70 s was 86 MB)."""

import math

import numpy as np
import pytest
from fmpy.util import read_csv

from servoaxis.reports import demo
from servoaxis.sim.master import read_result, write_result

T_0 = 1e-3


def _awkward_result(n=1234):
    """A result as simulate() gives it (time first, float64 columns), with the values a text
    format gets wrong: shortest-repr edge cases, NaN, infinities, -0.0, subnormals, extremes."""
    rng = np.random.default_rng(7)
    names = ["time", "y", "y_C", "fault_class", "soft_sensor_active", "r_1"]
    res = np.zeros(n, dtype=[(name, "f8") for name in names])
    res["time"] = np.arange(n) * T_0
    res["y"] = rng.normal(0.15, 0.03, n)
    res["y_C"] = res["y"] + rng.normal(0.0, 1e-17, n)
    res["fault_class"] = np.where(np.arange(n) > n // 2, 12.0, 0.0)
    res["soft_sensor_active"] = np.arange(n) > 2 * n // 3
    res["r_1"][:8] = [np.nan, np.inf, -np.inf, -0.0, 5e-324, np.finfo(float).max, 0.1 + 0.2, 1 / 3]
    res["r_1"][8:] = rng.standard_cauchy(n - 8)
    return res


def _assert_identical(read, written):
    """Same columns in the same order, same dtypes, every value equal (NaN where NaN) and the same
    bits (so -0.0 stays -0.0)."""
    assert read.dtype.names == written.dtype.names
    for name in written.dtype.names:
        assert read[name].dtype == written[name].dtype, name
        assert np.array_equal(read[name], written[name], equal_nan=True), name
        assert read[name].tobytes() == np.ascontiguousarray(written[name]).tobytes(), name


@pytest.mark.parametrize("suffix", [".parquet", ".pq"])
def test_parquet_result_reads_back_bit_for_bit(tmp_path, suffix):
    """write_result to .parquet and read_result give the same structured array: every column, =="""
    res = _awkward_result()
    path = write_result(tmp_path / "sub" / f"r{suffix}", res)
    assert path.read_bytes()[:4] == b"PAR1"
    _assert_identical(read_result(path), res)


def test_parquet_result_reads_with_pandas_too(tmp_path):
    """The file is plain Parquet: pandas (a dependency) reads the same columns and values."""
    import pandas as pd

    res = _awkward_result()
    df = pd.read_parquet(write_result(tmp_path / "r.parquet", res))
    assert list(df.columns) == list(res.dtype.names)
    np.testing.assert_array_equal(df["y"].to_numpy(), res["y"])


def test_csv_result_still_reads_with_fmpy(tmp_path):
    """Any other suffix is the CSV of before, which fmpy.util.read_csv reads back."""
    res = _awkward_result(50)[8:]  # finite values: fmpy's CSV
    path = write_result(tmp_path / "r.csv", res)
    back = read_result(path)
    assert back.dtype.names == res.dtype.names
    for name in res.dtype.names:
        np.testing.assert_array_equal(back[name], res[name])
    np.testing.assert_array_equal(read_csv(str(path))["y"], res["y"])


def test_demo_writes_the_full_rate_parquet_and_a_100_hz_csv(tmp_path):
    """write_results: <name>.parquet holds every sample, <name>_100Hz.csv every 10th from the first
    (ceil(n / 10) rows at t = 0, 10 ms, 20 ms, ...), at 1 kHz sampling."""
    res = _awkward_result(1234)
    full, csv = demo.write_results(tmp_path, res, T_0)
    assert full == tmp_path / "paper.parquet"
    assert csv == tmp_path / "paper_100Hz.csv"
    _assert_identical(read_result(full), res)
    rows = read_csv(str(csv))
    assert len(rows) == math.ceil(1234 / 10) == 124
    np.testing.assert_allclose(rows["time"], np.arange(124) * 0.01, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(rows["fault_class"], res["fault_class"][::10])


def test_demo_csv_name_says_its_rate(tmp_path):
    """The rate in the file name follows the sample time and the decimation."""
    _, csv = demo.write_results(tmp_path, _awkward_result(100), 2e-3, name="x", every=5)
    assert csv.name == "x_100Hz.csv"
    _, csv = demo.write_results(tmp_path, _awkward_result(100), 1e-3, name="x", every=4)
    assert csv.name == "x_250Hz.csv"


SHORT_PAPER = """
name = "paper"
stop_time = 11.5
[trajectory]
kind = "multisine"
offset = 0.15
amplitude = 0.06
frequencies = [0.13, 0.31, 0.57, 1.1]
[plant]
fault_sensor = 7
fault_kind = 1
fault_magnitude = 0.02
fault_time = 10.0
noise_seed = 1
"""


@pytest.mark.slow
def test_demo_end_to_end_parquet_is_the_simulated_result_and_csv_a_tenth(tmp_path, monkeypatch):
    """run_demo on the paper's scenario cut to 11.5 s (the offset at 10 s): the parquet reads back
    as exactly the array the simulation returned, the CSV holds every 10th sample of it; the
    figures and the report are written beside them, no full-rate CSV."""
    simulated = []
    simulate = demo.simulate

    def recording(*args, **kwargs):
        simulated.append(simulate(*args, **kwargs))
        return simulated[-1]

    monkeypatch.setattr(demo, "simulate", recording)
    scenario = tmp_path / "paper.toml"
    scenario.write_text(SHORT_PAPER)
    out = tmp_path / "demo"
    demo.run_demo(out, scenario_path=scenario)
    (result,) = simulated
    assert len(result) == 11501
    _assert_identical(read_result(out / "paper.parquet"), result)
    rows = read_csv(str(out / "paper_100Hz.csv"))
    assert len(rows) == 1151
    for name in ("time", "y", "y_C", "fault_class", "r_1"):
        np.testing.assert_array_equal(rows[name], result[name][::10])
    assert not (out / "paper.csv").exists()
    for name in ("metrics.json", "report.html", "fig9_consolidated.png"):
        assert (out / name).is_file()
