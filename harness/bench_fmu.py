"""Cost of one FaultManager.fmu doStep through fmpy, including the FMI calls of one step.

``bench_fmu()`` (called by ``servoaxis bench``) measures, on a closed-loop-like
input (recorded sensor values of a moving axis, synthetic here so that no plant
FMU is needed):

* ``fmu_us``: per step setReal(7 inputs) + doStep + getReal(all Real outputs)
  + getInteger + getBoolean through fmpy's FMU2Slave (what a Python master pays);
* ``core_us``: Manager.step on the same samples, called directly;
* ``overhead_us``: the difference (ctypes, shim, pythonfmu's runtime, facade);
* percentiles of the per-step time of the FMU (p50, p99, p99.9).
"""
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
INPUTS = ("p_S", "p_P", "p_A", "p_B", "T_P", "y_V", "y")


def _samples(n):
    out = []
    for k in range(n):
        t = k * 1e-3
        s = math.sin(2 * math.pi * 0.5 * t)
        out.append([80e5, 79.5e5, 40e5 + 5e5 * s, 30e5 - 5e5 * s, 313.15, 2e-4 * s,
                    0.15 + 0.05 * math.sin(2 * math.pi * 0.5 * t - 1.0)])
    return out


def _percentile(sorted_values, q):
    i = min(len(sorted_values) - 1, max(0, int(round(q * (len(sorted_values) - 1)))))
    return sorted_values[i]


def bench_fmu(fmu_path=None, steps=20000, warmup=2000):
    """Measure; returns a dict of microseconds per step (see the module docstring)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    fmu_path = Path(fmu_path or ROOT / "build" / "fmus" / "FaultManager.fmu")
    md = read_model_description(str(fmu_path))
    unz = extract(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ins = [vr[n] for n in INPUTS]
    outs = {t: [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == t]
            for t in ("Real", "Integer", "Boolean")}
    data = _samples(warmup + steps)

    f = FMU2Slave(guid=md.guid, unzipDirectory=unz, modelIdentifier="FaultManager", instanceName="bench")
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.exitInitializationMode()
    setReal, doStep, getReal, getInteger, getBoolean = f.setReal, f.doStep, f.getReal, f.getInteger, f.getBoolean
    ro, io, bo = outs["Real"], outs["Integer"], outs["Boolean"]
    clock = time.perf_counter
    per_step = []
    t = 0.0
    for k, u in enumerate(data):
        t0 = clock()
        setReal(ins, u)
        doStep(t, 1e-3)
        getReal(ro)
        getInteger(io)
        getBoolean(bo)
        if k >= warmup:
            per_step.append(clock() - t0)
        t += 1e-3
    f.terminate()
    f.freeInstance()

    sys.path.insert(0, str(ROOT / "fmu_src"))
    from faultmanager import Manager, Params

    m = Manager(Params())
    for u in data[:warmup]:
        m.step(*u)
    t0 = clock()
    for u in data[warmup:]:
        m.step(*u)
    core = (clock() - t0) / steps

    s = sorted(per_step)
    fmu = sum(per_step) / len(per_step)
    return {
        "fmu_us": fmu * 1e6,
        "core_us": core * 1e6,
        "overhead_us": (fmu - core) * 1e6,
        "p50_us": _percentile(s, 0.5) * 1e6,
        "p99_us": _percentile(s, 0.99) * 1e6,
        "p999_us": _percentile(s, 0.999) * 1e6,
        "steps": steps,
        "outputs_read": len(ro) + len(io) + len(bo),
        "fmu": str(fmu_path),
    }


if __name__ == "__main__":
    for k, v in bench_fmu(*sys.argv[1:2]).items():
        print(f"{k:12s} {v:.2f}" if isinstance(v, float) else f"{k:12s} {v}")
