"""The paper's three figures (Figs. 7, 8, 9) from a recorded closed-loop result.

Each function takes a result (structured array as from servoaxis.sim.master.simulate)
and a path, draws with matplotlib (Agg, no display) and returns the path.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def valve_characteristic(result, path, true_curve=None, times=(0.5, 1.0, 2.0, 5.0, 10.0), y_V_max=1e-3):
    """Fig. 7: the estimated valve flow coefficient b_V(y_V) of both branches at
    several times, against the plant's true characteristic.

    ``true_curve(y_V) -> b_V`` (array in, array out) draws the plant's truth.
    """
    t = result["time"]
    fig, (ax_curve, ax_time) = plt.subplots(1, 2, figsize=(11, 4.2))
    y_pos = np.linspace(0.0, y_V_max, 101)
    y_neg = -y_pos
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, len(times)))
    for when, color in zip(times, colors):
        k = min(np.searchsorted(t, when), len(t) - 1)
        for branch, y in (("pos", y_pos), ("neg", y_neg)):
            theta = [result[f"theta_{branch}_{i}"][k] for i in range(4)]
            b = sum(c * y**i for i, c in enumerate(theta))
            ax_curve.plot(y * 1e3, b, color=color, label=f"t = {t[k]:g} s" if branch == "pos" else None)
    if true_curve is not None:
        for y in (y_pos, y_neg):
            ax_curve.plot(y * 1e3, true_curve(y), "k--", lw=1.5, label="plant edge (true)" if y is y_pos else None)
    effective = _effective_coefficient(result)
    if effective is not None:
        ax_curve.plot(
            effective[0] * 1e3, effective[1], ".", color="C3", ms=2.5, alpha=0.6, label="plant, effective Q_A/√Δp"
        )
    ax_curve.set_xlabel("y_V [mm]")
    ax_curve.set_ylabel("b_V [m³/(s·√Pa)]")
    ax_curve.set_title("estimated valve flow characteristic")
    ax_curve.legend(fontsize=8)
    ax_curve.grid(True, alpha=0.3)
    # b_V at 30 % spool opening (inside the range the position loop uses) over
    # time shows the convergence of each branch.
    for branch, sign, style in (("pos", 1.0, "-"), ("neg", -1.0, "--")):
        yv = 0.3 * y_V_max * sign
        b = sum(result[f"theta_{branch}_{i}"] * yv**i for i in range(4))
        ax_time.plot(t, b, style, label=f"estimate, y_V = {yv * 1e3:+.2f} mm")
        if true_curve is not None:
            ax_time.axhline(float(true_curve(np.array([yv]))[0]), color="k", ls=style, lw=0.8)
    ax_time.set_xlabel("t [s]")
    ax_time.set_ylabel("b_V [m³/(s·√Pa)]")
    ax_time.set_title("convergence (black: plant edge)")
    ax_time.legend(fontsize=8)
    ax_time.grid(True, alpha=0.3)
    return _save(fig, path)


def _effective_coefficient(result, every=20):
    """The plant's flow into A over the paper's eq. 1 pressure drop (p_S - p_A for
    y_V > 0, p_A to tank for y_V < 0), from the true signals: the coefficient that
    eq. 10/11 can fit, which includes the supply line and fittings that the
    edge coefficient leaves out. None if the result lacks the true signals."""
    names = result.dtype.names
    if not {"Q_A_true", "p_S_true", "p_A_true", "y_V_true"} <= set(names):
        return None
    y_V = result["y_V_true"][::every]
    dp = np.where(y_V > 0.0, result["p_S_true"][::every] - result["p_A_true"][::every], result["p_A_true"][::every])
    ok = (np.abs(y_V) > 5e-5) & (np.abs(dp) > 5e5)
    if "fault_detected" in names:
        ok &= result["fault_detected"][::every] < 0.5
    # Outflow on the negative branch: Q_A < 0 with p_A > 0, so b_V < 0 there, as in eq. 2.
    return y_V[ok], result["Q_A_true"][::every][ok] / (np.sqrt(np.abs(dp[ok])) * np.sign(dp[ok]))


def residuals(result, path, thresholds=None, class_names=None, window=None):
    """Fig. 8: the five residuals with their thresholds, and the diagnosis."""
    t = result["time"]
    if window is not None:
        sel = (t >= window[0]) & (t <= window[1])
        result, t = result[sel], t[sel]
    fig, axes = plt.subplots(6, 1, figsize=(10, 10), sharex=True)
    for i, ax in enumerate(axes[:5], start=1):
        ax.plot(t, result[f"r_{i}"] * 1e3, lw=0.8)
        if thresholds is not None:
            for s in (-1, 1):
                ax.axhline(s * thresholds[i - 1] * 1e3, color="r", lw=0.6)
            # Linear inside the threshold, logarithmic beyond: the fault-free
            # noise and a 20 mm fault both stay readable.
            ax.set_yscale("symlog", linthresh=thresholds[i - 1] * 1e3)
        ax.set_ylabel(f"r_{i} [mm]")
        ax.grid(True, alpha=0.3)
    ax = axes[5]
    cls = result["fault_class"]
    ax.step(t, cls, where="post")
    codes = sorted(set(int(c) for c in np.unique(cls)))
    ax.set_yticks(codes)
    if class_names:
        ax.set_yticklabels([class_names.get(c, str(c)) for c in codes], fontsize=8)
    ax.set_ylabel("diagnosis")
    ax.set_xlabel("t [s]")
    ax.grid(True, alpha=0.3)
    axes[0].set_title("parity-equation residuals and diagnosis")
    return _save(fig, path)


def _position_and_error(t, lines, error, error_label):
    """Two panels over ``t``: positions in mm above (``lines``: (values [m], format, keyword
    arguments of ``plot``) each) and an error in mm below; returns (fig, ax, ax_err)."""
    fig, (ax, ax_err) = plt.subplots(2, 1, figsize=(10, 6), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    for values, fmt, kw in lines:
        ax.plot(t, values * 1e3, fmt, **kw)
    ax.set_ylabel("position [mm]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax_err.plot(t, error * 1e3, "C0", lw=0.8)
    ax_err.set_ylabel(error_label)
    ax_err.set_xlabel("t [s]")
    ax_err.grid(True, alpha=0.3)
    return fig, ax, ax_err


def consolidated_position(result, path):
    """Fig. 9: y_C against the true position and the faulty sensor reading."""
    t = result["time"]
    lines = [
        (result["y"], "-", {"color": "0.6", "lw": 0.8, "label": "y (sensor)"}),
        (result["y_true"], "k", {"lw": 1.0, "label": "y_true"}),
        (result["y_C"], "C0--", {"lw": 1.0, "label": "y_C (consolidated)"}),
    ]
    fig, ax, ax_err = _position_and_error(t, lines, result["y_C"] - result["y_true"], "y_C - y_true [mm]")
    if "soft_sensor_active" in result.dtype.names:
        on = np.flatnonzero(result["soft_sensor_active"] > 0.5)
        if on.size:
            for a in (ax, ax_err):
                a.axvline(t[on[0]], color="r", lw=0.6)
    ax.set_title("consolidated piston position")
    return _save(fig, path)


def tracking(result, path):
    """Position loop only: y_ref, y_true and the tracking error."""
    lines = [
        (result["y_ref"], "k--", {"lw": 1.0, "label": "y_ref"}),
        (result["y_true"], "C0", {"lw": 1.0, "label": "y_true"}),
    ]
    fig, _ax, _ax_err = _position_and_error(
        result["time"], lines, result["y_true"] - result["y_ref"], "y_true - y_ref [mm]"
    )
    return _save(fig, path)
