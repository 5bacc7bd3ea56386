"""Params.thresholds_for_plot: what the residual figure (servoaxis demo, Fig. 8) draws."""

import json

from faultmanager import Params


def _commissioning_with(tmp_path, thresholds):
    """The packaged commissioning file with its ``thresholds`` entry replaced."""
    data = json.loads(Params().commissioning_path().read_text())
    data["thresholds"] = thresholds
    path = tmp_path / "axis.json"
    path.write_text(json.dumps(data))
    return Params(commissioning_file=str(path))


def test_plot_thresholds_of_the_packaged_commissioning_are_five_positive_floats():
    """The packaged file holds one row per opening regime; the plot needs one number per residual
    (a list of rows made ``servoaxis demo`` fail in plots.residuals)."""
    floors = Params().thresholds_for_plot()
    assert len(floors) == 5
    assert all(isinstance(x, float) and x > 0.0 for x in floors)


def test_plot_thresholds_are_the_lowest_floor_of_each_residual_over_the_regimes(tmp_path):
    """Per residual the smallest floor of any regime: the tightest bound the residual is held to."""
    rows = [[5.0, 1.0, 3.0, 4.0, 9.0], [2.0, 6.0, 3.5, 1.5, 8.0]]
    assert _commissioning_with(tmp_path, rows).thresholds_for_plot() == [2.0, 1.0, 3.0, 1.5, 8.0]


def test_plot_thresholds_of_a_single_row_file_are_that_row(tmp_path):
    """A file of one regime (a flat list of five) is drawn as it is."""
    row = [1.0, 2.0, 3.0, 4.0, 5.0]
    assert _commissioning_with(tmp_path, row).thresholds_for_plot() == row


def test_plot_thresholds_given_as_parameters_take_precedence():
    """Thresholds set on Params override the file (as in the core's resolve())."""
    assert Params(thresholds=(1e-4,) * 5).thresholds_for_plot() == [1e-4] * 5
