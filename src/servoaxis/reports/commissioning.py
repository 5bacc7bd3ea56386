"""The HTML commissioning report: what the commissioning fitted, on which data, and what it can detect.

Sections: the recordings (length, temperatures, speeds, loads), the fit of each
parity equation per temperature set (RMS of the window fit), the fault-free
margins on the held-out part (largest |r_i| against its threshold), the
smallest offset per sensor the thresholds detect, the spool drive, and the
commissioned envelope with the temperature range it covers (with a warning:
outside it the FaultManager reports ``model_not_valid`` instead of diagnosing).
"""

from pathlib import Path

from .html import page, table

SENSOR_FS = {
    "p_S": "p_sensor_range",
    "p_P": "p_sensor_range",
    "p_A": "p_sensor_range",
    "p_B": "p_sensor_range",
    "y": "stroke",
}


def _um(v):
    return f"{v * 1e6:.1f}"


#: the offsets (fractions of full scale) whose detection rates the report shows
RATE_FS = (0.005, 0.01, 0.02, 0.03)


def _rate(r):
    return "-" if not r else f"{r.get('pos', 0) * 100:.0f} / {r.get('neg', 0) * 100:.0f} %"


def _pct(v):
    from ..design.commission import DETECT_FS

    return f"none up to {max(DETECT_FS) * 100:g} %" if v is None else f"{v * 100:g} %"


def write_report(data, path):
    """Write the report of a commissioning file's dict ``data`` to ``path``; returns the path."""
    path = Path(path)
    geo = data["geometry"]
    body = [
        f"<p>Commissioned in {data['seconds']} s from {len(data['recordings'])} recording(s); "
        f"margin {data['margin']:g} on the held-out residuals; W = {data['W']}, W_long = {data['W_long']} "
        f"samples at T_0 = {data['T_0'] * 1e3:g} ms.</p>"
    ]
    body.append("<h2>Geometry</h2>" + table([[k, f"{v:.6g}"] for k, v in geo.items()], ["field", "value [SI]"]))
    body.append(
        "<h2>Recordings</h2>"
        + table(
            [
                [
                    r["source"],
                    f"{r['seconds']:.1f}",
                    f"{r['T_P_C'][0]:.1f} .. {r['T_P_C'][1]:.1f}",
                    f"{r['speed_m_s'][0] * 1e3:.0f} .. {r['speed_m_s'][1] * 1e3:.0f}",
                    "-" if r["F_load_N"] is None else f"{r['F_load_N'][0]:.0f} .. {r['F_load_N'][1]:.0f}",
                    "yes" if r["has_u"] else "no",
                ]
                for r in data["recordings"]
            ],
            ["recording", "s", "T_P [degC]", "speed [mm/s]", "F_load [N]", "u"],
        )
    )
    rows = []
    for T, rms in zip(data["temperatures"], data["fit_rms"]):
        rows.append([f"{T - 273.15:.1f}"] + [_um(v) for v in rms])
    body.append(
        "<h2>Fit of the parity equations</h2><p>RMS of the window fit y(k) - y(k - W) against the "
        "model's travel [um], per temperature set.</p>" + table(rows, ["set [degC]"] + [f"r_{i}" for i in range(1, 6)])
    )
    mx = data["fault_free_max_abs_r"]
    edges = [0.0, *data["regime_edges"], None]
    rows = []
    for j, (c0, c1) in enumerate(zip(data["thresholds"], data["threshold_slopes"])):
        reach = (
            f"{edges[j] * 100:g} .. {edges[j + 1] * 100:g} %"
            if edges[j + 1] is not None
            else f">= {edges[j] * 100:g} %"
        )
        rows.append([reach, data["regime_samples"][j]] + [f"{_um(a)} + {b * 100:.2f} % D" for a, b in zip(c0, c1)])
    body.append(
        "<h2>Thresholds by regime (held-out part)</h2><p>The regime of a residual window is the largest "
        "spool opening within it (of y_V_max); thresholds thr_i = c0 + c1 D, D the model's travel in the "
        "window.</p>"
        + table(rows, ["regime", "held-out samples"] + [f"r_{i}" for i in range(1, 6)])
        + "<p>Largest fault-free |r_i| of the held-out part [um]: "
        + " ".join(_um(v) for v in mx)
        + "</p>"
    )
    det = data.get("detectable_fs", {})
    from ..design.detectability import rate_key

    shown = [rate_key(f) for f in RATE_FS if any(rate_key(f) in v.get("rates", {}) for v in det.values())]
    rows = [
        [
            s,
            _pct(v.get("pos")),
            _pct(v.get("neg")),
            f"{(v.get('pos') or 0) * geo[SENSOR_FS[s]]:.4g}" if v.get("pos") else "-",
            v.get("chunks"),
        ]
        + [_rate(v.get("rates", {}).get(f)) for f in shown]
        for s, v in det.items()
    ]
    body.append(
        "<h2>Smallest detectable offsets</h2><p>Detected within a held-out chunk of 3 s in at least "
        "95 % of the chunks (an offset added to the recorded sensor; for y a step). A pressure offset "
        "is judged on the chunks with motion only (the model travelled 2 mm or more over some 0.4 s): "
        "at rest no pressure offset shows in the flow balances.</p>"
        + table(
            rows,
            ["sensor", "+ [% FS]", "- [% FS]", "+ [SI]", "chunks"]
            + [f"detected at {float(f) * 100:g} % FS (+ / -)" for f in shown],
        )
    )
    sp = data.get("spool")
    if sp:
        body.append(
            f"<h2>Spool drive</h2><p>f_V = {sp['f_V']:.1f} Hz, zeta_V = {sp['zeta_V']:.3f}, y_V_max = "
            f"{sp['y_V_max'] * 1e3:.4f} mm; spool residual threshold {_um(sp['y_V_threshold'])} um + "
            f"{sp['y_V_threshold_slope'] * 100:.2f} % of the model's spool travel.</p>"
        )
    else:
        body.append(
            "<h2>Spool drive</h2><p>Not commissioned: the recordings have no valve command u. Without u "
            "a spool-sensor offset cannot be told from a drift of y (no switch on such patterns).</p>"
        )
    env = data["envelope"]
    T_lo, T_hi = env["T_P"][0] - 273.15, env["T_P"][1] - 273.15
    body.append(
        "<h2>Commissioned envelope</h2>"
        f"<p><b>Temperature range covered: {T_lo:.1f} .. {T_hi:.1f} degC.</b> Outside it, and outside the "
        "pressure drops and load pressures of the table below, the FaultManager reports "
        "<code>model_valid = false</code> and class 98 <code>model_not_valid</code> instead of diagnosing "
        "from the residuals; record more operating conditions to widen it.</p>"
        f"<p>Load pressure p_L {env['p_L'][0] / 1e5:.1f} .. {env['p_L'][1] / 1e5:.1f} bar.</p>" + _cells_table(env)
    )
    if T_hi - T_lo < 25.0:
        body.insert(
            0,
            f"<p style='color:#a00'><b>Warning:</b> the recordings cover only {T_lo:.0f} .. {T_hi:.0f} "
            "degC; at other fluid temperatures the model is not valid.</p>",
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page("servoaxis commissioning report", "\n".join(body)))
    return path


def _cells_table(env):
    edges = [0.0, *env["opening_edges"]]
    rows = []
    for j in range(len(edges)):
        label = f"{edges[j] * 100:g} .. {edges[j + 1] * 100:g} %" if j + 1 < len(edges) else f">= {edges[j] * 100:g} %"
        row = [label]
        for key in ("pos", "neg"):
            c = env["cells"][key][j]
            row += (
                ["-", "-"]
                if c is None
                else [f"{c[0] / 1e5:.0f} .. {c[1] / 1e5:.0f}", f"{c[2] / 1e5:.0f} .. {c[3] / 1e5:.0f}"]
            )
        rows.append(row)
    return table(
        rows,
        [
            "opening of y_V_max",
            "ext: inlet drop [bar]",
            "ext: outlet drop [bar]",
            "ret: inlet drop [bar]",
            "ret: outlet drop [bar]",
        ],
    )
