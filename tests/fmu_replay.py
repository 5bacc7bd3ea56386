"""Replay recorded sensor inputs through FaultManager.fmu with fmpy; write every output.

Used by the FaultManager tests in this process and, as a script, in venvs of other Pythons
(``python fmu_replay.py FMU IN.csv OUT.csv``). Output format = fmu_c_host's ``replay``: the
header "time,<outputs in XML order>", the row after initialisation, then one per step,
Reals as repr (exact), Integers and Booleans as ints.
"""

import csv
import sys


def read_inputs(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0][1:], [[float(x) for x in r] for r in rows[1:]]


def write_inputs(path, names, rows):
    """rows: [time, values...] each; times and values as repr (exact round trip)."""
    with open(path, "w") as f:
        f.write(",".join(["time", *names]) + "\n")
        for r in rows:
            f.write(",".join(repr(float(x)) for x in r) + "\n")


def replay(fmu_path, in_path, out_path, h=1e-3):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    names, rows = read_inputs(in_path)
    md = read_model_description(str(fmu_path))
    var = {v.name: v for v in md.modelVariables}
    outs = [v for v in md.modelVariables if v.causality == "output"]
    f = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(fmu_path)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="replay",
    )
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    if "u" in names and "u_available" in var:
        f.setBoolean([var["u_available"].valueReference], [True])
    in_vrs = [var[n].valueReference for n in names]
    getters = {"Real": f.getReal, "Integer": f.getInteger, "Boolean": f.getBoolean}

    def line(t):
        vals = []
        for v in outs:
            x = getters[v.type]([v.valueReference])[0]
            vals.append(repr(float(x)) if v.type == "Real" else str(int(x)))
        return ",".join([repr(t), *vals])

    lines = [",".join(["time", *(v.name for v in outs)])]
    for k, r in enumerate(rows):
        f.setReal(in_vrs, r[1:])
        if k == 0:
            f.exitInitializationMode()
            lines.append(line(r[0]))
        f.doStep(r[0], h)
        lines.append(line(r[0] + h))
    f.terminate()
    f.freeInstance()
    with open(out_path, "w") as fo:
        fo.write("\n".join(lines) + "\n")


def read_outputs(path):
    """[[output values as text...]] per row (the time column dropped)."""
    with open(path) as f:
        rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    return rows[0][1:], [r[1:] for r in rows[1:]]


if __name__ == "__main__":
    replay(*sys.argv[1:4])
