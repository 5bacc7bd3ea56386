"""Co-simulation regression: the reference scenarios through the three FMUs match
their committed results in a tight tube (servoaxis/regression.py states the band)."""

import numpy as np
import pytest
from fmpy.util import validate_result

from servoaxis import regression

SCENARIOS = regression.scenarios()


@pytest.fixture(scope="module")
def results():
    return {}


def _result(results, path):
    if path.stem not in results:
        results[path.stem] = regression.run(path)
    return results[path.stem]


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_scenario_matches_its_reference(path, results):
    reference = regression.load_reference(path)
    differences = regression.compare(_result(results, path), reference)
    assert differences == {}, f"{path.stem} left its reference tube: {differences}"


def test_references_cover_every_output(results):
    path = SCENARIOS[0]
    reference = regression.load_reference(path)
    for needed in ("y_C", "y_hat", "fault_class", "r_1", "r_5", "theta_pos_0", "y_true", "u"):
        assert needed in reference.dtype.names


@pytest.mark.parametrize("change", [0.05, 0.002])
def test_the_band_catches_small_changes(change, results):
    """A change of y_C by 0.2 % (or 5 %) of its range fails; fmpy's default
    validate_result would pass the 5 % offset, which is why it is not used."""
    path = SCENARIOS[0]
    reference = regression.load_reference(path)
    changed = reference.copy()
    changed["y_C"] = changed["y_C"] + change * np.ptp(reference["y_C"])
    assert "y_C" in regression.compare(changed, reference)
    if change == 0.05:
        assert validate_result(changed, reference) == 0.0


def test_the_band_catches_a_diagnosis_one_sample_late(results):
    path = next(p for p in SCENARIOS if p.stem == "paper_short")
    reference = regression.load_reference(path)
    changed = reference.copy()
    k = int(np.flatnonzero(reference["fault_class"] > 0)[0])
    changed["fault_class"][k] = reference["fault_class"][k - 1]
    assert "fault_class" in regression.compare(changed, reference)
