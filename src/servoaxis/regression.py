"""Co-simulation regression: re-run reference scenarios, compare with committed results.

The scenarios are ``scenarios/regression/*.toml``; their reference results
``tests/references/<name>.csv`` (every output of the three FMUs, sampled every
``DECIMATION`` steps to keep the files small).

The comparison is a tube around the reference with a band of ``DY`` =
0.1 % of each signal's range over the run and no widening in time: a run
passes only if every sample of every signal lies in its band. fmpy's
``validate_result`` (band 10 % of the range, 20 samples wide) lets a 5 %
offset through; this one catches a 0.2 % change (tests/test_regression.py
shows both).

Update the references after an intended change of behaviour:

    servoaxis regression --update
"""

import argparse
from pathlib import Path

import numpy as np
from fmpy.util import read_csv

from .paths import REFERENCES, REGRESSION_SCENARIOS
from .sim.master import Scenario, simulate

SCENARIO_DIR = REGRESSION_SCENARIOS
REFERENCE_DIR = REFERENCES
DECIMATION = 40  # every 40th sample of T_0 = 1 ms: 25 Hz
DY = 1e-3  # band: 0.1 % of the signal's range


def scenarios():
    return sorted(SCENARIO_DIR.glob("*.toml"))


def run(path, fmu_dir=None, mode="fmu"):
    """The decimated result of one regression scenario."""
    scenario = Scenario.from_toml(path)
    scenario.use_fault_manager = mode
    return simulate(scenario, fmu_dir=fmu_dir)[::DECIMATION].copy()


def compare(result, reference, dy=DY):
    """{signal: number of samples outside its band} (empty: the run matches).

    The band of a signal is ``dy`` times its range over the reference run,
    at every sample, with no widening in time: a class switching one sample
    earlier or later is a difference. A signal constant in the reference
    gets a band of 1e-12 of its size (1e-15 if it is zero); NaN must stay
    NaN. Missing signals on either side count as wholly different.
    """
    t, t_ref = result["time"], reference["time"]
    if len(t) != len(t_ref) or not np.allclose(t, t_ref, rtol=0, atol=1e-9):
        return {"time": max(len(t), len(t_ref))}
    out = {}
    for name in reference.dtype.names[1:]:
        if name not in result.dtype.names:
            out[name] = len(t_ref)
            continue
        y, y_ref = result[name], reference[name]
        finite = np.isfinite(y_ref)
        n = int(np.count_nonzero(finite != np.isfinite(y)))
        if finite.any():
            ref = y_ref[finite]
            band = dy * np.ptp(ref) or 1e-12 * np.abs(ref).max() or 1e-15
            n += int(np.count_nonzero(np.abs(y[finite] - ref) > band))
        if n:
            out[name] = n
    for name in result.dtype.names[1:]:
        if name not in reference.dtype.names:
            out[name] = len(t)
    return out


def write_reference(path, result):
    """CSV as fmpy.util.read_csv reads it, 10 significant digits (far finer than the band)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = ",".join(f'"{n}"' for n in result.dtype.names)
    data = np.column_stack([result[n] for n in result.dtype.names])
    np.savetxt(path, data, delimiter=",", fmt="%.10g", header=header, comments="")
    return path


def reference_path(scenario_path):
    return REFERENCE_DIR / (Path(scenario_path).stem + ".csv")


def load_reference(scenario_path):
    return read_csv(str(reference_path(scenario_path)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--update", action="store_true", help="rewrite the reference results")
    parser.add_argument("--fmu-dir")
    args = parser.parse_args(argv)
    failed = 0
    for path in scenarios():
        result = run(path, fmu_dir=args.fmu_dir)
        if args.update:
            write_reference(reference_path(path), result)
            print(f"{path.stem}: reference written ({len(result)} samples, {len(result.dtype.names) - 1} signals)")
            continue
        bad = compare(result, load_reference(path))
        failed += bool(bad)
        print(f"{path.stem}: {'ok' if not bad else 'DIFFERS ' + str(bad)}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
