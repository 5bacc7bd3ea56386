"""Plant variants commissioned from their own recordings: the campaign run function of campaigns/variants.toml.

A user's axis is not the project's plant. For a campaign over plant variants
each variant (a set of plant parameters: valve, fluid, load, geometry) is
commissioned exactly as a user would commission an axis, from its own
recordings alone:

1. the PositionController's gains designed for the variant (``servoaxis
   controller-design`` on the variant's parameters: its flow gain and mass differ);
2. ``servoaxis record``'s commissioning program at three start temperatures
   (20, 40, 60 degC; 92-99 s each by the stroke, so at most 5 minutes of recording);
3. ``servoaxis commission`` on those recordings with the variant's geometry
   (bore, rod, stroke, dead volumes, sensor range) as from its data sheet.

The result is kept under ``out/variants/<key>/`` (key: a hash of the
variant's parameters), made once by whichever worker needs it first (a file
lock), and every run of that variant uses its commissioning file and
controller gains. The variant's own runs use other trajectories and noise
seeds than its recordings.
"""

import fcntl
import functools
import hashlib
import json
import math
import time
from pathlib import Path

from ..campaigns.spec import FAULT_KEYS
from ..paths import OUT

#: plant parameters that are a run's, not the variant's: the fault parameters and the run's seed, start
#: temperature and position
RUN_KEYS = {*FAULT_KEYS, "noise_seed", "T_P_start", "y_start"}
TEMPERATURES_C = (20.0, 40.0, 60.0)
ROOT = OUT / "variants"


def variant_of(plant):
    """The variant's own parameters of a scenario's plant dict."""
    return {k: v for k, v in sorted((plant or {}).items()) if k not in RUN_KEYS}


@functools.lru_cache(maxsize=1)
def _code_hash():
    """A hash of the code a variant's commissioning runs: the core (its parity models, thresholds'
    use) and the design tools that record and commission. A cached commissioning made by other code
    would otherwise be reused silently (a campaign at a new commit got an old commit's files).
    Once per process: a worker's code does not change under it, and every run asks twice."""
    from .. import paths

    h = hashlib.sha256()
    for folder in (paths.ROOT / "src" / "faultmanager", paths.ROOT / "src" / "servoaxis" / "design"):
        for f in sorted(folder.rglob("*.py")):
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def key_of(variant, code=None):
    """The cache key of a variant's commissioning: its parameters and the code that commissions it."""
    code = _code_hash() if code is None else code
    return hashlib.sha256((json.dumps(variant, sort_keys=True) + code).encode()).hexdigest()[:12]


def geometry_of(variant):
    """The geometry a user would take from the data sheets (the plant's defaults where not varied)."""
    g = {"d_piston": 0.050, "d_rod": 0.032, "stroke": 0.300, "V_0A": 1.0e-4, "V_0B": 1.2e-4, "p_sensor_range": 160e5}
    g.update({k: float(v) for k, v in variant.items() if k in g})
    return g


#: [Pa] the usual rated ranges of industrial pressure transducers
STANDARD_RANGES = (100e5, 160e5, 250e5, 400e5, 600e5)


def sensor_range(p_S, d_piston, d_rod):
    """The rated range [Pa] a designer picks for an axis's pressure sensors: the smallest standard
    range at or above the highest working pressure, which is the rod side's: a pulling load held with
    the piston side at supply raises p_B to p_S A_A / A_B (the differential cylinder's
    intensification). A 160-bar sensor on a 118-bar axis with a 1.6 area ratio read 190 bar in its own
    recordings, beyond what the FaultManager takes as plausible (p_max_factor x the range)."""
    peak = p_S * d_piston**2 / (d_piston**2 - d_rod**2)
    return next((r for r in STANDARD_RANGES if r >= peak), STANDARD_RANGES[-1])


def max_force(variant):
    """p_S A_A of the variant [N] (its supply pressure set point and bore)."""
    d = float(variant.get("d_piston", 0.050))
    return float(variant.get("p_S_set", 80e5)) * math.pi / 4.0 * d * d


def commissioned(variant, fmu_dir=None):
    """(commissioning file, controller parameters, info) of a variant, made on first use."""
    from ..paths import FMU_DIR

    key = key_of(variant)
    folder = ROOT / key
    folder.mkdir(parents=True, exist_ok=True)
    done = folder / "variant.json"
    with open(folder / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            _commission(variant, folder, Path(fmu_dir or FMU_DIR))
    info = json.loads(done.read_text())
    return folder / "axis.json", info["controller"], info


def _commission(variant, folder, fmu_dir):
    from .commission import commission
    from .controller_design import design
    from .record import record

    t0 = time.perf_counter()
    plant_fmu = fmu_dir / "HydraulicServoAxis.fmu"
    ctrl = design(plant_fmu, start_values=variant).xml_values()
    t_design = time.perf_counter() - t0
    recs = [
        record(
            plant_fmu,
            folder / f"rec_{int(T)}C.csv",
            T_start=273.15 + T,
            params=dict(variant),
            controller=ctrl,
            seed=int(T),
        )
        for T in TEMPERATURES_C
    ]
    t_record = time.perf_counter() - t0 - t_design
    data = commission(recs, geometry_of(variant), folder / "axis.json", folder / "axis.html", verbose=False)
    info = {
        "variant": variant,
        "controller": ctrl,
        "geometry": geometry_of(variant),
        "recorded_s": sum(r["seconds"] for r in data["recordings"]),
        "seconds": {
            "design": round(t_design, 1),
            "record": round(t_record, 1),
            "commission": data["seconds"],
            "total": round(time.perf_counter() - t0, 1),
        },
    }
    tmp = folder / "variant.json.tmp"
    tmp.write_text(json.dumps(info, indent=1))
    tmp.replace(folder / "variant.json")


def run(scenario, fmu_dir=None):
    """Campaign run function: the scenario with its variant's commissioning and controller."""
    from faultmanager.commissioning import params_from_file

    from ..campaigns.runs import run_scenario

    variant = variant_of(scenario.get("plant"))
    path, ctrl, info = commissioned(variant, fmu_dir)
    p = params_from_file(path)
    fm = dict(scenario.get("fault_manager") or {})
    fm.update(
        {
            "commissioning_file": str(path),
            "A_A": p.A_A,
            "A_B": p.A_B,
            "V_0A": p.V_0A,
            "V_0B": p.V_0B,
            "stroke": p.stroke,
            "p_sensor_range": p.p_sensor_range,
            "y_V_max": p.y_V_max,
            "p_S_nom": p.p_S_nom,
        }
    )
    sc = dict(scenario, fault_manager=fm, controller={**ctrl, **(scenario.get("controller") or {})})
    m = run_scenario(sc, fmu_dir)
    m["variant"] = key_of(variant)
    m["commission_seconds"] = info["seconds"]["total"]
    return m
