"""Benchmark: cost of one 1 ms Co-Simulation step of HydraulicServoAxis.fmu.

    python -m servoaxis.bench.plant [build/fmus] [--steps N] [--json FILE]

Calls fmi2DoStep through fmpy's ctypes binding in a loop (valve command
changing every 0.5 s between 0.3, 0, -0.3, 0.05) and subtracts the cost of the
same loop on PositionController.fmu (an almost empty doStep), i.e. the ctypes
call overhead.  Reports the best of several repetitions (the machine is shared).
Not a test: the numbers depend on the machine.
"""

import argparse
import json
import shutil
import time
from pathlib import Path

from ..paths import FMU_DIR


def _slave(path):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(path))
    d = extract(str(path))
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s, md, d


def _loop(s, vr_u, n, t, h=1e-3):
    import ctypes

    do_step = s.fmi2DoStep
    set_real = s.fmi2SetReal
    c = s.component
    vr = (ctypes.c_uint * 1)(vr_u) if vr_u is not None else None
    val = (ctypes.c_double * 1)()
    levels = (0.3, 0.0, -0.3, 0.05)
    t0 = time.perf_counter()
    for k in range(n):
        if vr is not None and k % 500 == 0:
            val[0] = levels[(k // 500) % 4]
            set_real(c, vr, 1, val)
        do_step(c, t, h, 1)
        t += h
    return (time.perf_counter() - t0) / n, t


def bench(fmu_dir: Path, steps: int = 20000, repeats: int = 5) -> dict:
    plant, pmd, pdir = _slave(fmu_dir / "HydraulicServoAxis.fmu")
    ctrl, cmd, cdir = _slave(fmu_dir / "PositionController.fmu")
    vr_u = next(v.valueReference for v in pmd.modelVariables if v.name == "u")
    try:
        t_plant = t_base = float("inf")
        tp = tc = 0.0
        for _ in range(repeats):
            dt, tp = _loop(plant, vr_u, steps, tp)
            t_plant = min(t_plant, dt)
            dt, tc = _loop(ctrl, None, steps, tc)
            t_base = min(t_base, dt)
    finally:
        for s in (plant, ctrl):
            s.terminate()
            s.freeInstance()
        shutil.rmtree(pdir, ignore_errors=True)
        shutil.rmtree(cdir, ignore_errors=True)
    return {
        "plant_step_us": (t_plant - t_base) * 1e6,
        "plant_step_with_call_us": t_plant * 1e6,
        "call_overhead_us": t_base * 1e6,
        "steps": steps,
        "repeats": repeats,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fmu_dir", nargs="?", default=str(FMU_DIR))
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--json")
    a = ap.parse_args()
    r = bench(Path(a.fmu_dir), a.steps)
    print(
        f"HydraulicServoAxis: {r['plant_step_us']:.2f} us per 1 ms step "
        f"({r['plant_step_with_call_us']:.2f} us incl. {r['call_overhead_us']:.2f} us ctypes call overhead)"
    )
    if a.json:
        Path(a.json).write_text(json.dumps(r, indent=2))


if __name__ == "__main__":
    main()
