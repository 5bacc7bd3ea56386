"""``make demo``: the paper's experiment end to end through the three FMUs.

Runs scenarios/paper.toml (closed loop, +2 cm offset on y at t = 10 s),
prints a short summary and writes under ``out``: the result at the full rate
(1 kHz) as ``paper.parquet`` (every output of every FMU, compressed; read it
with ``servoaxis.sim.master.read_result`` or pandas.read_parquet), the same
at a tenth of the rate (100 Hz) as ``paper_100Hz.csv`` to look at, the
run's figures of merit as ``metrics.json``, the paper's three figures as PNG
and a one-page HTML report with the key numbers.
"""

import json
from pathlib import Path

from ..paths import FMU_DIR, SCENARIOS
from ..sim import metrics
from ..sim.master import Scenario, simulate, write_result
from . import html as report
from . import plots

PAPER = SCENARIOS / "paper.toml"
#: the CSV keeps every CSV_EVERY-th sample (1 kHz -> 100 Hz): the full-rate CSV was 86 MB
CSV_EVERY = 10


def write_results(out, result, T_0, name="paper", every=CSV_EVERY):
    """The full-rate result as ``<name>.parquet`` and every ``every``-th sample (from the first)
    as ``<name>_<rate>Hz.csv``; returns both paths."""
    out = Path(out)
    full = write_result(out / f"{name}.parquet", result)
    rate = 1.0 / (T_0 * every)
    csv = write_result(out / f"{name}_{round(rate, 6):g}Hz.csv", result[::every])
    return full, csv


def run_demo(out, fmu_dir=None, scenario_path=PAPER):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fmu_dir = Path(fmu_dir or FMU_DIR)
    scenario = Scenario.from_toml(scenario_path)
    with_fm = (fmu_dir / "FaultManager.fmu").exists()
    if not with_fm:
        scenario.use_fault_manager = "none"
    result = simulate(scenario, fmu_dir=fmu_dir)
    full, csv = write_results(out, result, scenario.T_0)
    names = metrics.class_names() if with_fm else None
    m = metrics.run_metrics(result, scenario.plant, names)
    (out / "metrics.json").write_text(json.dumps(m, indent=2))

    figures = {}
    if with_fm:
        from faultmanager import Params

        from ..sim import plant_truth

        figures["Fig. 7: valve flow characteristic"] = plots.valve_characteristic(
            result, out / "fig7_valve_characteristic.png", true_curve=plant_truth.valve_curve()
        )
        figures["Fig. 8: residuals and diagnosis"] = plots.residuals(
            result,
            out / "fig8_residuals.png",
            thresholds=Params().thresholds_for_plot(),
            class_names=names,
            window=(scenario.plant["fault_time"] - 1.0, scenario.plant["fault_time"] + 1.0),
        )
    figures["Fig. 9: consolidated position"] = (
        plots.consolidated_position(result, out / "fig9_consolidated.png")
        if with_fm
        else plots.tracking(result, out / "tracking.png")
    )
    html = report.write_demo_report(out / "report.html", scenario, m, figures)

    print(
        f"{scenario.name}: {scenario.trajectory['kind']} trajectory, "
        f"{scenario.stop_time:g} s, FaultManager {'FMU' if with_fm else 'absent (plant + controller only)'}"
    )
    print(metrics.format_metrics(m))
    print(f"written: {full} ({1e-3 / scenario.T_0:g} kHz), {csv} (every {CSV_EVERY}th sample), {html}")
    return m
