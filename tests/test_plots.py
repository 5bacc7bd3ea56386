"""servoaxis.reports.plots: the paper's figures from a tiny synthetic result (Agg backend, no
display). Each figure is caught before it is closed, and its axes and lines are checked against the
values put into the result (scaled to the figure's units by hand)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from servoaxis.reports import plots  # noqa: E402

DT = 0.01
N = 401  # 0 ... 4 s
T_SWITCH = 2.5
THETA_POS = (1e-8, 2e-5, 0.0, 0.0)  # b_V = 1e-8 + 2e-5 y_V (extending branch)
THETA_NEG = (-1e-8, 3e-5, 0.0, 0.0)


def _result(true_signals=False):
    """Every field the figures read, float64 on a 10 ms grid: known, simple signals."""
    names = ["time", "y_ref", "y", "y_true", "y_C", "soft_sensor_active", "fault_class", "fault_detected"]
    names += [f"r_{i}" for i in range(1, 6)]
    names += [f"theta_{b}_{i}" for b in ("pos", "neg") for i in range(4)]
    if true_signals:
        names += ["Q_A_true", "p_S_true", "p_A_true", "y_V_true"]
    res = np.zeros(N, dtype=[(n, "f8") for n in names])
    t = np.arange(N) * DT
    res["time"] = t
    res["y_ref"] = 0.15 + 0.01 * np.sin(t)
    res["y_true"] = res["y_ref"] + 0.0005
    res["y"] = res["y_true"] + np.where(t >= 2.0, 0.02, 0.0)
    res["y_C"] = np.where(t >= T_SWITCH, res["y_true"] - 0.0002, res["y"])
    res["soft_sensor_active"] = t >= T_SWITCH
    res["fault_class"] = np.where(t >= 2.2, 12, 0)
    res["fault_detected"] = t >= 2.1
    for i in range(1, 6):
        res[f"r_{i}"] = i * 1e-4 * np.cos(t)
    for i in range(4):
        res[f"theta_pos_{i}"] = THETA_POS[i]
        res[f"theta_neg_{i}"] = THETA_NEG[i]
    if true_signals:
        res["y_V_true"] = np.where(t < 2.0, 5e-4, -4e-4)
        res["p_S_true"] = 8e6
        res["p_A_true"] = np.where(t < 2.0, 4e6, 2.25e6)  # dp 4e6 (extending), p_A 2.25e6 (retracting)
        res["Q_A_true"] = np.where(t < 2.0, 2e-4, -3e-4)  # b = 2e-4 / 2000, -3e-4 / 1500
    return res


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions save, in order (still inspectable after plt.close)."""
    caught = []
    save = plots._save

    def catching(fig, path):
        caught.append(fig)
        return save(fig, path)

    monkeypatch.setattr(plots, "_save", catching)
    return caught


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plot functions would save, not rendered to a file (the tests of the lines;
    rendering a PNG is most of a figure's cost and is tested on its own)."""
    caught = []

    def catching(fig, path):
        caught.append(fig)
        plt.close(fig)
        return path

    monkeypatch.setattr(plots, "_save", catching)
    return caught


def _labelled(ax, label):
    return next(line for line in ax.get_lines() if line.get_label() == label)


def _hlines(ax):
    """The y of every horizontal line (axhline) of an axes."""
    return sorted(
        float(line.get_ydata()[0])
        for line in ax.get_lines()
        if len(line.get_ydata()) == 2
        and line.get_ydata()[0] == line.get_ydata()[1]
        and list(line.get_xdata()) == [0, 1]
    )


def _is_png_of(path, width_in, height_in, dpi=110):
    """The file is a PNG of the figure's size at the figures' dpi."""
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    h, w = mpimg.imread(path).shape[:2]
    assert (w, h) == (round(width_in * dpi), round(height_in * dpi))


# --------------------------------------------------------------------------- Fig. 7


def test_valve_characteristic_writes_a_png_into_a_new_folder(tmp_path):
    """The path is returned, its folder created, the file a PNG of 11 x 4.2 in at 110 dpi."""
    path = tmp_path / "deep" / "fig7.png"
    assert plots.valve_characteristic(_result(), path, times=(1.0,)) == path
    _is_png_of(path, 11, 4.2)


def test_valve_characteristic_draws_the_estimated_polynomials_of_both_branches(tmp_path, drawn):
    """Per time one curve per branch: b_V = sum theta_i y_V^i over 0 ... +y_V_max (extending) and
    0 ... -y_V_max (retracting), y_V in mm on the x axis."""
    plots.valve_characteristic(_result(), tmp_path / "f.png", times=(0.5, 1.0), y_V_max=1e-3)
    ax_curve, ax_time = drawn[0].axes
    curves = list(ax_curve.get_lines())
    assert len(curves) == 4
    for line in curves:
        y = np.asarray(line.get_xdata()) * 1e-3
        theta = THETA_POS if y[-1] > 0 else THETA_NEG
        np.testing.assert_allclose(line.get_ydata(), theta[0] + theta[1] * y, rtol=1e-12, atol=1e-20)
    assert {line.get_label() for line in curves if not line.get_label().startswith("_")} == {"t = 0.5 s", "t = 1 s"}
    assert ax_curve.get_xlabel() == "y_V [mm]"


def test_valve_characteristic_time_beyond_the_run_takes_the_last_sample(tmp_path, drawn):
    """A time after the run's end draws the last estimate (labelled with its time)."""
    plots.valve_characteristic(_result(), tmp_path / "f.png", times=(100.0,))
    labels = [line.get_label() for line in drawn[0].axes[0].get_lines()]
    assert "t = 4 s" in labels


def test_valve_characteristic_convergence_panel_at_30_percent_opening(tmp_path, drawn):
    """Right panel: each branch's b_V at +/- 0.3 y_V_max over time; the true curve's value there as
    a horizontal line per branch."""

    def true_curve(y):
        return 5e-8 * np.sign(y)

    plots.valve_characteristic(_result(), tmp_path / "f.png", true_curve=true_curve, times=(1.0,))
    ax_time = drawn[0].axes[1]
    pos = _labelled(ax_time, "estimate, y_V = +0.30 mm")
    neg = _labelled(ax_time, "estimate, y_V = -0.30 mm")
    np.testing.assert_allclose(pos.get_xdata(), np.arange(N) * DT)
    np.testing.assert_allclose(pos.get_ydata(), THETA_POS[0] + THETA_POS[1] * 3e-4, rtol=1e-12)
    np.testing.assert_allclose(neg.get_ydata(), THETA_NEG[0] + THETA_NEG[1] * -3e-4, rtol=1e-12)
    assert _hlines(ax_time) == pytest.approx([-5e-8, 5e-8])
    truth = [line for line in drawn[0].axes[0].get_lines() if line.get_linestyle() == "--"]
    assert len(truth) == 2


def test_effective_coefficient_needs_the_true_signals():
    assert plots._effective_coefficient(_result()) is None


def test_effective_coefficient_is_the_flow_over_the_root_of_the_pressure_drop():
    """Q_A / sqrt(p_S - p_A) extending, Q_A / sqrt(p_A) retracting (negative: outflow), on every
    20th sample, without the samples with fault_detected."""
    y_V, b = plots._effective_coefficient(_result(true_signals=True))
    t = (np.arange(N) * DT)[::20]
    keep = t < 2.1 - 1e-9  # fault_detected from 2.1 s
    np.testing.assert_allclose(y_V, np.where(t < 2.0, 5e-4, -4e-4)[keep])
    np.testing.assert_allclose(b, np.where(t < 2.0, 2e-4 / 2000.0, -3e-4 / 1500.0)[keep], rtol=1e-12)


def test_valve_characteristic_draws_the_effective_points_when_the_result_has_them(tmp_path, drawn):
    plots.valve_characteristic(_result(true_signals=True), tmp_path / "f.png", times=(1.0,))
    dots = _labelled(drawn[0].axes[0], "plant, effective Q_A/√Δp")
    assert dots.get_linestyle() == "None" and dots.get_marker() == "."
    t = (np.arange(N) * DT)[::20]
    kept = t[t < 2.1 - 1e-9]  # up to fault_detected
    np.testing.assert_allclose(dots.get_xdata(), np.where(kept < 2.0, 0.5, -0.4), rtol=1e-12)  # y_V in mm


# --------------------------------------------------------------------------- Fig. 8


def test_residuals_has_five_residual_panels_and_the_diagnosis(tmp_path, figures):
    """Six stacked axes: r_1 ... r_5 in mm, then the diagnosed class as a step line."""
    path = plots.residuals(_result(), tmp_path / "fig8.png")
    _is_png_of(path, 10, 10)
    axes = figures[0].axes
    assert len(axes) == 6
    for i, ax in enumerate(axes[:5], start=1):
        assert ax.get_ylabel() == f"r_{i} [mm]"
        (line,) = ax.get_lines()
        np.testing.assert_allclose(line.get_ydata(), i * 0.1 * np.cos(np.arange(N) * DT), rtol=1e-12)
        assert ax.get_yscale() == "linear"
    assert axes[5].get_ylabel() == "diagnosis"
    assert list(axes[5].get_yticks()) == [0, 12]


def test_residuals_draw_the_thresholds_and_switch_to_symlog(tmp_path, drawn):
    """Given thresholds: +/- threshold in mm on each panel, a symlog axis linear inside it."""
    thresholds = [1e-4, 2e-4, 3e-4, 4e-4, 5e-4]
    plots.residuals(_result(), tmp_path / "fig8.png", thresholds=thresholds)
    for ax, thr in zip(drawn[0].axes[:5], thresholds):
        assert _hlines(ax) == pytest.approx([-thr * 1e3, thr * 1e3])
        assert ax.get_yscale() == "symlog"
        assert ax.yaxis.get_transform().linthresh == pytest.approx(thr * 1e3)


def test_residuals_window_keeps_only_that_time_span(tmp_path, drawn):
    """window=(a, b): every line lies within [a, b]."""
    plots.residuals(_result(), tmp_path / "fig8.png", window=(1.0, 3.0))
    for ax in drawn[0].axes:
        x = np.asarray(ax.get_lines()[0].get_xdata())
        assert x.min() == pytest.approx(1.0) and x.max() == pytest.approx(3.0)


def test_residuals_label_the_diagnosis_axis_with_class_names(tmp_path, drawn):
    plots.residuals(_result(), tmp_path / "fig8.png", class_names={0: "fault_free", 12: "y_offset_pos"})
    labels = [label.get_text() for label in drawn[0].axes[5].get_yticklabels()]
    assert labels == ["fault_free", "y_offset_pos"]


# --------------------------------------------------------------------------- Fig. 9 and tracking


def test_consolidated_position_lines_and_error_in_mm(tmp_path, figures):
    """Top: y, y_true, y_C in mm; bottom: y_C - y_true in mm; a red line at the switch on both."""
    res = _result()
    path = plots.consolidated_position(res, tmp_path / "fig9.png")
    _is_png_of(path, 10, 6)
    ax, ax_err = figures[0].axes
    for label, field in (("y (sensor)", "y"), ("y_true", "y_true"), ("y_C (consolidated)", "y_C")):
        np.testing.assert_allclose(_labelled(ax, label).get_ydata(), res[field] * 1e3, rtol=1e-12)
    error = ax_err.get_lines()[0].get_ydata()
    t = res["time"]
    expected = np.select([t < 2.0, t < T_SWITCH], [0.0, 20.0], -0.2)  # healthy, 2 cm offset, soft sensor
    np.testing.assert_allclose(error, expected, atol=1e-9)
    for a in (ax, ax_err):
        switch = [line for line in a.get_lines() if list(line.get_ydata()) == [0, 1]]
        assert len(switch) == 1 and switch[0].get_xdata()[0] == pytest.approx(T_SWITCH)


def test_consolidated_position_without_a_switch_has_no_switch_line(tmp_path, drawn):
    res = _result()
    res["soft_sensor_active"] = 0.0
    plots.consolidated_position(res, tmp_path / "fig9.png")
    for a in drawn[0].axes:
        assert not [line for line in a.get_lines() if list(line.get_ydata()) == [0, 1]]


def test_tracking_draws_reference_true_position_and_error(tmp_path, figures):
    """y_ref and y_true in mm, and y_true - y_ref (here 0.5 mm throughout)."""
    res = _result()
    path = plots.tracking(res, tmp_path / "tracking.png")
    _is_png_of(path, 10, 6)
    ax, ax_err = figures[0].axes
    np.testing.assert_allclose(_labelled(ax, "y_ref").get_ydata(), res["y_ref"] * 1e3, rtol=1e-12)
    np.testing.assert_allclose(_labelled(ax, "y_true").get_ydata(), res["y_true"] * 1e3, rtol=1e-12)
    np.testing.assert_allclose(ax_err.get_lines()[0].get_ydata(), 0.5, rtol=1e-9)
    assert ax_err.get_ylabel() == "y_true - y_ref [mm]"
