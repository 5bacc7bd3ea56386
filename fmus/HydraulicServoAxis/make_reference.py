"""Regenerate the reference result beside the model (as in the Modelica Reference FMUs):

    HydraulicServoAxis_in.csv   the input (valve step sequence, no load)
    HydraulicServoAxis_ref.csv  the Co-Simulation result at 1 ms (every 5th sample
                                written), default parameters, noise_seed 1

    .venv/bin/python fmus/HydraulicServoAxis/make_reference.py [path/to/HydraulicServoAxis.fmu]

tests/test_plant.py::test_reference_result compares the FMU against it.
"""

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
COLUMNS = [
    "y_true",
    "v_true",
    "p_S_true",
    "p_P_true",
    "p_A_true",
    "p_B_true",
    "y_V_true",
    "T_P_true",
    "Q_A_true",
    "Q_B_true",
    "p_S",
    "p_P",
    "p_A",
    "p_B",
    "T_P",
    "y_V",
    "y",
]
STEPS = [(0.0, 0.0), (0.2, 0.4), (0.5, -0.4), (0.9, 0.15), (1.3, -0.1), (1.6, 0.0)]
STOP = 2.0
DECIMATE = 5


def input_signal():
    rows = []
    for i, (t0, u) in enumerate(STEPS):
        t1 = STEPS[i + 1][0] if i + 1 < len(STEPS) else STOP
        rows += [(t0, u, 0.0), (t1, u, 0.0)]
    return np.array(rows, dtype=[("time", float), ("u", float), ("F_load", float)])


def simulate(fmu):
    from fmpy import simulate_fmu

    return simulate_fmu(
        str(fmu), fmi_type="CoSimulation", stop_time=STOP, output_interval=1e-3, input=input_signal(), output=COLUMNS
    )


def main():
    from fmpy.util import write_csv

    from servoaxis.paths import FMU_DIR

    fmu = Path(sys.argv[1]) if len(sys.argv) > 1 else FMU_DIR / "HydraulicServoAxis.fmu"
    write_csv(HERE / "HydraulicServoAxis_in.csv", input_signal())
    r = simulate(fmu)
    write_csv(HERE / "HydraulicServoAxis_ref.csv", r[::DECIMATE])
    print(f"wrote {HERE / 'HydraulicServoAxis_ref.csv'} ({len(r[::DECIMATE])} rows)")


if __name__ == "__main__":
    main()
