"""Write campaigns/variants.toml: 8 plant variants drawn within realistic tolerances (issue 10).

Each variant is commissioned from its own recordings only (servoaxis.design.variants) and then
runs 10 minutes of fault-free operation on trajectories, seeds and temperatures its recordings
did not have (including slow constant-speed moves and load steps of +-30 % of its p_S A_A), a +2 cm
offset on y, and 1 %-of-full-scale offsets on p_A, p_B, p_P, p_S and y, both signs.

    python campaigns/make_variants.py      # rewrites campaigns/variants.toml (seeded: the same file)
    python campaigns/make_variants.py --seed 2027 --name variants_b
                                           # 8 other variants (a hold-out set: nothing was tuned on them)
    python campaigns/make_variants.py --seed 2028 --name variants_c
                                           # drawn after set B had been looked at (a fresh hold-out)
"""

import argparse
import math
from pathlib import Path

import numpy as np

from servoaxis.design.variants import sensor_range

SEED = 2026
N = 8


def draw(rng):
    d = float(rng.uniform(0.040, 0.080))
    p_S = float(rng.uniform(60e5, 120e5))
    fc = float(np.exp(rng.uniform(np.log(0.3), np.log(3.0))))
    return {
        "Q_V_nom": 32.0 / 60000.0 * float(rng.uniform(0.85, 1.15)),
        "x_overlap": 15e-6 + float(rng.uniform(-10e-6, 40e-6)),
        "f_V": float(rng.uniform(50.0, 120.0)),
        "E_liq_40": 1.366e9 * float(rng.uniform(0.7, 1.3)),
        "air_fraction": float(rng.uniform(0.002, 0.02)),
        "m_load": float(np.exp(rng.uniform(np.log(10.0), np.log(400.0)))),
        "F_C": 100.0 * fc,
        "F_S": 150.0 * fc,
        "G_AB_nom": 1e-13 * float(np.exp(rng.uniform(np.log(0.2), np.log(5.0)))),
        "p_S_set": p_S,
        "p_relief": p_S + 15e5,
        "d_piston": d,
        "d_rod": 0.625 * d,
        "stroke": float(rng.uniform(0.2, 0.5)),
        # not drawn: sized from the others as a designer would (draws no random number, so the
        # variants' other parameters stay those of the seed)
        "p_sensor_range": sensor_range(p_S, d, 0.625 * d),
    }


def fmt(v):
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {fmt(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def groups(i, v):
    S = v["stroke"]
    mid = round(0.5 * S, 4)
    F = 0.3 * v["p_S_set"] * math.pi / 4 * v["d_piston"] ** 2
    plant = dict(v, y_start=mid)
    trajs = [
        {"kind": "sine", "offset": mid, "amplitude": round(0.12 * S, 4), "frequency": 0.4},
        {
            "kind": "multisine",
            "offset": mid,
            "amplitude": round(0.2 * S, 4),
            "frequencies": [0.11, 0.37, 0.61, 1.3],
            "seed": 17,
        },
        {"kind": "trapezoid", "offset": mid, "amplitude": round(0.15 * S, 4), "speed": 0.005, "dwell": 1.0},
        {"kind": "trapezoid", "offset": mid, "amplitude": round(0.2 * S, 4), "speed": 0.02, "dwell": 0.5},
        {"kind": "triangle", "offset": mid, "amplitude": round(0.25 * S, 4), "frequency": 0.05},
    ]
    loads = [{"kind": "steps", "levels": [0.0, round(F, 1), round(-F, 1), round(0.5 * F, 1)], "period": 3.0}]
    out = [
        (
            f"v{i}_fault_free",
            {
                "fault_free": True,
                "stop_time": 60.0,
                "trajectories": trajs,
                "temperatures_C": [25.0, 55.0],
                "noise_seeds": [31 + i],
                "plant": plant,
            },
        ),
        (
            f"v{i}_fault_free_load",
            {
                "fault_free": True,
                "stop_time": 60.0,
                "trajectories": trajs[1:2] + trajs[3:4],
                "loads": loads,
                "temperatures_C": [35.0],
                "noise_seeds": [41 + i],
                "plant": plant,
            },
        ),
        (
            f"v{i}_y_2cm",
            {
                "sensors": ["y"],
                "kinds": ["offset"],
                "magnitudes_fs": [round(0.02 / S, 6)],
                "signs": [1],
                "fault_times": [10.0],
                "stop_time": 21.0,
                "trajectories": trajs[:2],
                "temperatures_C": [45.0],
                "noise_seeds": [51 + i],
                "plant": plant,
            },
        ),
        (
            f"v{i}_offsets_1pct",
            {
                "sensors": ["p_A", "p_B", "p_P", "p_S", "y"],
                "kinds": ["offset"],
                "magnitudes_fs": [0.01],
                "signs": [1, -1],
                "fault_times": [8.0],
                "stop_time": 14.0,
                "trajectories": trajs[1:2],
                "temperatures_C": [45.0],
                "noise_seeds": [61 + i],
                "plant": plant,
            },
        ),
    ]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=SEED, help=f"seed of the variants' draw (default {SEED})")
    ap.add_argument("--name", default="variants", help="campaign name and file campaigns/<name>.toml")
    a = ap.parse_args(argv)
    rng = np.random.default_rng(a.seed)
    variants = [draw(rng) for _ in range(N)]
    lines = [
        "# Generated by campaigns/make_variants.py (seeded): 8 plant variants, each commissioned from its own",
        "# recordings (servoaxis.design.variants), then run on conditions its recordings did not have.",
        f"# Seed {a.seed}.",
        f'name = "{a.name}"',
        "seed = 0",
        'use_fault_manager = "core"',
        "retries = 1",
        "timeout = 3600.0",
        'run_function = "servoaxis.design.variants:run"',
        "",
    ]
    for i, v in enumerate(variants):
        for name, g in groups(i, v):
            lines.append("[[group]]")
            lines.append(f'name = "{name}"')
            for k, x in g.items():
                lines.append(f"{k} = {fmt(x)}")
            lines.append("")
    Path(__file__).with_name(f"{a.name}.toml").write_text("\n".join(lines))
    for i, v in enumerate(variants):
        print(i, {k: round(x, 8) for k, x in v.items()})


if __name__ == "__main__":
    main()
