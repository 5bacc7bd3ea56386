"""servoaxis.design.symptom_table: how injections become the fault-symptom table the diagnosis reads.

The pure parts on tiny hand-made inputs: the quantisation of a residual's extreme (sign_of, combine),
the table built from runs (table_from_runs), the extraction of per-direction extremes from a run
(patterns, with a scripted stand-in for the Manager), the markdown; two short closed-loop runs check
patterns() against the physics the module's PHYSICS text states."""

import json
from types import SimpleNamespace

import numpy as np
import pytest

from faultmanager.classes import SENSORS, TABLE_CLASSES
from faultmanager.fuzzy import physics_table
from faultmanager.params import DATA_DIR
from servoaxis.design import symptom_table as st

# --------------------------------------------------------------------------- sign_of, combine


@pytest.mark.parametrize("z, sign", [(1.5, 1), (1.0, 0), (0.3, 0), (0.0, 0), (-1.0, 0), (-1.01, -1)])
def test_sign_of_is_a_symptom_only_beyond_the_threshold(z, sign):
    """z = r / threshold: a symptom (+1 / -1) only strictly beyond |z| = 1."""
    assert st.sign_of(z) == sign


@pytest.mark.parametrize(
    "values, entry",
    [
        ([1.2, 3.0, 1.01], 1),  # beyond the threshold in every run
        ([-1.2, -7.0], -1),
        ([0.3, -0.5, 0.89], 0),  # below ZERO_BELOW in every run: normal
        ([2.0, 0.95, 0.2], 0.5),  # the sign holds (no run below -WEAK_FLOOR), the size not
        ([2.0, -0.49], 0.5),
        ([-2.0, -0.95, 0.4], -0.5),
        ([2.0, -0.6], None),  # the sign changes between runs
        ([1.5, -1.5], None),
        ([], None),  # nothing seen
    ],
    ids=["all+", "all-", "normal", "weak+", "weak+floor", "weak-", "mixed", "conflict", "empty"],
)
def test_combine_gives_the_entry_of_the_runs(values, entry):
    assert st.combine(values) == entry


def test_combine_zero_and_weak_bounds_are_the_module_constants():
    """|z| just below ZERO_BELOW is normal, at it already weak; a run at -WEAK_FLOOR breaks a weak '+'."""
    assert st.combine([st.ZERO_BELOW - 1e-9, 0.1]) == 0
    assert st.combine([st.ZERO_BELOW, 0.1]) == 0.5
    assert st.combine([1.5, -st.WEAK_FLOOR]) is None


# --------------------------------------------------------------------------- table_from_runs


def _run(cls, pos=None, neg=None, first=0.1, pos_long=None, neg_long=None, first_long=None, long=True):
    r = {"class": cls, "first_symptom_s": first, "extreme_z": {"pos": pos, "neg": neg}}
    if long:
        r["first_symptom_long_s"] = first_long
        r["extreme_z_long"] = {"pos": pos_long, "neg": neg_long}
    return r


def test_table_entry_is_the_combination_per_residual_and_direction():
    """Two detected runs of one class: each residual and direction combined on its own."""
    runs = [
        _run("p_B_offset_pos", pos=[0.2, 0.1, -2.0, -1.5, -1.2], neg=[0.1, 0.3, -1.3, -1.1, 1.3]),
        _run("p_B_offset_pos", pos=[-0.3, 0.2, -3.0, -1.1, -0.95], neg=[0.2, -0.1, -1.8, -2.5, -0.6]),
    ]
    row = st.table_from_runs(runs)["p_B_offset_pos"]
    assert row["pos"] == [0, 0, -1, -1, -0.5]
    assert row["neg"] == [0, 0, -1, -1, None]


def test_table_ignores_runs_in_which_the_fault_raised_no_symptom():
    """An undetected injection (first_symptom_s None) says nothing about the pattern: its 0.95 would
    have turned a '0' into a weak entry."""
    runs = [
        _run("p_P_offset_pos", pos=[-2.0, 0.1, 0.1, 0.1, 0.1], neg=[0.1, 0.1, 2.0, 0.1, 0.1]),
        _run("p_P_offset_pos", pos=[-0.5, 0.95, 0.95, 0.95, 0.95], neg=[0.95] * 5, first=None),
    ]
    row = st.table_from_runs(runs)["p_P_offset_pos"]
    assert row["pos"] == [-1, 0, 0, 0, 0]
    assert row["neg"] == [0, 0, 1, 0, 0]


def test_table_direction_counts_only_the_runs_with_a_symptom_in_that_direction():
    """A small offset that shows only while retracting: its extending extremes (below threshold)
    do not weaken the extending entries of a larger offset that shows there."""
    runs = [
        _run("p_A_offset_pos", pos=[1.8, 1.3, 0.1, 0.1, 0.1], neg=[2.0, 2.0, 0.1, 0.1, 1.5]),
        _run("p_A_offset_pos", pos=[0.95, -0.7, 0.1, 0.1, 0.1], neg=[1.4, 1.2, 0.1, 0.1, 1.1]),
    ]
    row = st.table_from_runs(runs)["p_A_offset_pos"]
    assert row["pos"] == [1, 1, 0, 0, 0]
    assert row["neg"] == [1, 1, 0, 0, 1]


def test_table_direction_without_any_symptom_is_combined_from_all_detected_runs():
    """No run has a symptom while extending: the extending entries come from every detected run
    (normal or weak), not from none."""
    runs = [
        _run("internal_leakage", pos=[0.95, 0.2, 0.3, 0.1, 0.1], neg=[1.5, 1.5, 1.5, 1.5, 1.5]),
        _run("internal_leakage", pos=[0.5, 0.3, -0.2, 0.1, 0.1], neg=[1.2, 1.2, 1.2, 1.2, 1.2]),
    ]
    assert st.table_from_runs(runs)["internal_leakage"]["pos"] == [0.5, 0, 0, 0, 0]


def test_table_direction_never_seen_is_all_either():
    """A direction no run reached (extremes None): None in every entry (the rule ignores it)."""
    runs = [_run("return_line_congestion", pos=[-1.5, -1.5, -2.0, -2.0, -2.0], neg=None)]
    assert st.table_from_runs(runs)["return_line_congestion"]["neg"] == [None] * 5


def test_table_has_every_class_and_a_class_without_runs_is_all_either():
    """Every class of FAULTS is a row; none of the analysis-only EXTRA classes."""
    table = st.table_from_runs([_run("p_S_offset_neg", pos=[0.1, 2.0, 0.1, 0.1, 0.1], neg=None)])
    assert set(table) == set(st.FAULTS)
    assert set(TABLE_CLASSES) <= set(table)
    assert not set(st.EXTRA) & set(table)
    assert table["supply_line_congestion"] == {"pos": [None] * 5, "neg": [None] * 5}


def test_table_position_sensor_rows_are_the_physics_rows_whatever_the_runs():
    """The y offset rows are not derived (symmetric: every residual alike): physics_table's rows."""
    runs = [_run("y_offset_pos", pos=[-3.0] * 5, neg=[-3.0] * 5)]
    table = st.table_from_runs(runs)
    phys = physics_table()
    for name in ("y_offset_pos", "y_offset_neg"):
        assert table[name] == {k: list(v) for k, v in phys[name].items()}


def test_long_table_reads_the_long_extremes_of_runs_detected_by_either_window():
    """window 'long': extreme_z_long; a run detected only by the long window counts, a run detected
    by neither does not, a run without long extremes (an older runs file) is left out."""
    runs = [
        _run(
            "p_A_offset_neg",
            pos=[0.1] * 5,
            neg=[0.1] * 5,
            first=None,
            first_long=2.0,
            pos_long=[-1.5, -1.5, 1.2, 1.3, 0.2],
            neg_long=[-2.0, -2.0, 0.1, 0.1, -1.1],
        ),
        _run(
            "p_A_offset_neg",
            first=None,
            first_long=None,
            pos_long=[0.95, 0.95, -0.95, -0.95, 0.95],
            neg_long=[0.95] * 5,
        ),
        _run("p_A_offset_neg", pos=[5.0] * 5, neg=[5.0] * 5, long=False),
    ]
    row = st.table_from_runs(runs, "long")["p_A_offset_neg"]
    assert row["pos"] == [-1, -1, 1, 1, 0]
    assert row["neg"] == [-1, -1, 0, 0, -1]


def test_the_shipped_table_is_what_its_own_runs_combine_to():
    """src/faultmanager/data/symptom_table.json keeps its runs beside the table: recombining them
    (servoaxis symptom-table --from-runs) must give the table the diagnosis reads, short and long,
    or the file was edited by hand or written by another version of the combination."""
    data = json.loads((DATA_DIR / "symptom_table.json").read_text())
    assert st.table_from_runs(data["runs"]) == data["table"]
    assert st.table_from_runs(data["runs"], "long") == data["table_long"]


# --------------------------------------------------------------------------- patterns (scripted Manager)


class _ScriptedManager:
    """Stands in for faultmanager.Manager in patterns(): thresholds 1 (so z = r), the residuals of
    each step from a script; direction settle 3 samples, long window 6 samples, y_V_min 1e-5."""

    def __init__(self, script):
        self.script = script
        self.params = SimpleNamespace(W=2, W_long=6, direction_settle=3, y_V_min=1e-5)
        self.long = True
        self.diagnoser = SimpleNamespace(thrL=[1.0] * 5)
        self._n_startup_long = 0
        self.thr = [1.0] * 5
        self.k = -1

    def step(self, *values):
        self.k += 1
        self.r = list(self.script["r"][self.k])
        self.r_long = list(self.script["r_long"][self.k])


def _patterns(monkeypatch, y_V, r, r_long=None, t_fault=0.0, dt=0.01):
    """patterns() on a run of len(y_V) samples with the given residuals (n x 5)."""
    n = len(y_V)
    r = np.asarray(r, float)
    script = {"r": r, "r_long": np.asarray(r_long if r_long is not None else np.zeros((n, 5)), float)}
    monkeypatch.setattr(st, "Manager", lambda params: _ScriptedManager(script))
    res = np.zeros(n, dtype=[("time", "f8")] + [(s, "f8") for s in SENSORS])
    res["time"] = np.arange(n) * dt
    res["y_V"] = y_V
    return st.patterns(res, t_fault)


UP, DOWN = 1e-4, -1e-4


def _quiet(n, level=0.1):
    return np.full((n, 5), level)


def test_patterns_keeps_the_signed_extreme_per_direction(monkeypatch):
    """Extending then retracting: each direction keeps the largest |z| of each residual, with its sign."""
    y_V = [UP] * 10 + [DOWN] * 10
    r = _quiet(20)
    r[5] = [2.5, -0.5, 0.1, 0.1, 0.1]
    r[6] = [-1.5, 0.1, 0.1, 0.1, 0.1]
    r[15] = [-3.0, 0.1, 0.7, 0.1, 0.1]
    ext, _, _, _ = _patterns(monkeypatch, y_V, r)
    assert ext[0] == [2.5, -0.5, 0.1, 0.1, 0.1]
    assert ext[1] == [-3.0, 0.1, 0.7, 0.1, 0.1]


def test_patterns_ignores_samples_before_the_onset(monkeypatch):
    """A deflection before the fault's onset (0.06 s: sample 6) is not the fault's."""
    r = _quiet(12)
    r[4] = [5.0] * 5
    r[8] = [1.5, 0.1, 0.1, 0.1, 0.1]
    ext, first, _, _ = _patterns(monkeypatch, [UP] * 12, r, t_fault=0.06)
    assert ext[0] == [1.5, 0.1, 0.1, 0.1, 0.1]
    assert first == pytest.approx(0.02)


def test_patterns_waits_for_the_direction_to_settle_after_a_reversal(monkeypatch):
    """After a reversal the first samples (fewer than direction_settle = 3 in the new direction)
    belong to no direction; the third one counts."""
    y_V = [UP] * 6 + [DOWN] * 6
    r = _quiet(12)
    r[6] = [-4.0, 0.1, 0.1, 0.1, 0.1]  # 1st sample retracting
    r[7] = [0.1, -4.0, 0.1, 0.1, 0.1]  # 2nd
    r[8] = [0.1, 0.1, -2.0, 0.1, 0.1]  # 3rd: settled
    ext, _, _, _ = _patterns(monkeypatch, y_V, r)
    assert ext[1] == [0.1, 0.1, -2.0, 0.1, 0.1]
    assert ext[0] == [0.1] * 5


def test_patterns_spool_near_null_is_no_direction(monkeypatch):
    """|y_V| <= y_V_min: no direction; a direction never reached is None."""
    r = _quiet(10)
    r[5] = [3.0] * 5
    ext, first, extL, _ = _patterns(monkeypatch, [0.0] * 5 + [5e-6] * 5, r)
    assert ext == [None, None]
    assert extL == [None, None]
    assert first == pytest.approx(0.05), "the first symptom is timed whatever the direction"


def test_patterns_first_symptom_is_the_first_z_beyond_1_after_the_onset(monkeypatch):
    """Seconds from the onset to the first |z| > 1 of any residual, even in an unsettled direction;
    None if none."""
    y_V = [UP] * 6 + [DOWN] * 6
    r = _quiet(12)
    r[3] = [0.1, 0.1, 0.1, 0.1, 1.0]  # at the threshold: not beyond
    r[6] = [0.1, 0.1, 0.1, -1.2, 0.1]  # beyond, the first retracting sample
    _, first, _, _ = _patterns(monkeypatch, y_V, r, t_fault=0.02)
    assert first == pytest.approx(0.04)
    _, none, _, _ = _patterns(monkeypatch, y_V, _quiet(12))
    assert none is None


def test_patterns_long_window_only_after_the_spool_kept_its_direction_for_w_long(monkeypatch):
    """The long window's extremes are taken only once the direction has held W_long = 6 samples
    (the diagnosis memorises them so), with their own first-symptom time."""
    y_V = [UP] * 10 + [DOWN] * 10
    r_long = np.zeros((20, 5))
    r_long[4] = [9.0] * 5  # 5th sample extending: too early
    r_long[5] = [0.1, 1.5, 0.1, 0.1, 0.1]  # 6th: counts
    r_long[14] = [-9.0] * 5  # 5th retracting: too early
    r_long[16] = [0.1, 0.1, 0.1, 0.1, -0.5]  # 7th: counts
    _, _, extL, firstL = _patterns(monkeypatch, y_V, _quiet(20), r_long)
    assert extL[0] == [0.1, 1.5, 0.1, 0.1, 0.1]
    assert extL[1] == [0.1, 0.1, 0.1, 0.1, -0.5]
    assert firstL == pytest.approx(0.05)


# --------------------------------------------------------------------------- patterns on the plant (closed loop)


P_A_OFFSET_3FS = {
    "fault_sensor": 3,
    "fault_kind": 1,
    "fault_magnitude": 0.03 * st.FS,
    "fault_time": 4.0,
    "noise_seed": 3,
}


def test_patterns_of_a_fault_free_run_stay_below_the_thresholds():
    """Without a fault no residual reaches its threshold in either window (the commissioning margin
    puts the fault-free |z| near 1 / 1.5): no symptom, no first-symptom time."""
    res = st.simulate({"kind": "triangle"}, 8.0, {"noise_seed": 3})
    ext, first, extL, firstL = st.patterns(res, 4.0)
    assert first is None and firstL is None
    for z in (*ext, *extL):
        assert z is not None and max(abs(v) for v in z) < 1.0


def test_patterns_of_a_p_A_offset_while_retracting_deflect_the_A_to_T_models_upward():
    """+3 % FS on p_A (PHYSICS["p_A_offset_pos"]): while retracting, sqrt(p_A) of the A->T models
    r_1, r_2, r_5 rises (a faster predicted retraction, '+'); r_3 / r_4 see p_A only through the
    leakage term: normal."""
    res = st.simulate({"kind": "triangle"}, 8.0, P_A_OFFSET_3FS)
    ext, first, _, _ = st.patterns(res, 4.0)
    retracting = ext[1]
    assert first is not None
    assert [st.sign_of(z) for z in retracting] == [1, 1, 0, 0, 1]
    assert max(abs(retracting[2]), abs(retracting[3])) < st.ZERO_BELOW


# --------------------------------------------------------------------------- write_markdown


def test_markdown_rows_show_the_entries_in_the_table_notation(tmp_path):
    """'+' '-' '0' '(+)' '(-)' 'x' for 1 -1 0 0.5 -0.5 None; a direction a run never saw is 'not seen'."""
    table = {name: {"pos": [None] * 5, "neg": [None] * 5} for name in TABLE_CLASSES}
    table["p_B_offset_pos"] = {"pos": [0, 0.5, -1, -0.5, None], "neg": [1, 0, 0, 0, 0]}
    runs = [
        dict(
            _run("p_B_offset_pos", pos=[0.1, 0.95, -2.0, -0.95, 0.1], neg=None, pos_long=[0.1, 0.95, -2.0, -0.95, 0.1]),
            trajectory="sine",
            plant={"fault_sensor": 4, "fault_magnitude": 1.6e5, "fault_time": 5.0},
            pattern={"pos": [0, 0, -1, 0, 0], "neg": None},
        )
    ]
    path = tmp_path / "table.md"
    st.write_markdown(table, runs, path, table_long=table)
    text = path.read_text()
    assert "| p_B_offset_pos | 0 0 - - - | 0 (+) - (-) x | + 0 0 0 0 |" in text
    assert "| p_B_offset_pos | 0 (+) - (-) x | + 0 0 0 0 |" in text, "the long window's table"
    run_row = next(line for line in text.splitlines() if line.startswith("| p_B_offset_pos | sine |"))
    assert "fault_sensor=4, fault_magnitude=160000" in run_row and "fault_time" not in run_row
    assert run_row.endswith("| 0 0 - 0 0 | not seen | 0 0 - 0 0 | not seen |")
