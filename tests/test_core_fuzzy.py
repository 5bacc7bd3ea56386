"""Fuzzy symptoms and the direction-resolved rules of Table 1."""

import pytest

from faultmanager.classes import CODE, INDEX, TABLE_CLASSES
from faultmanager.fuzzy import Diagnoser, memberships, paper_table_undirected, physics_table

THR = [1e-4, 2e-4, 1e-4, 1.5e-4, 1e-4]


def _feed(dg, pattern, y_V, n, scale=3.0):
    r = [scale * e * max(THR) if e is not None else 0.0 for e in pattern]
    for _ in range(n):
        dg.step(r, y_V)
    return r


def test_memberships():
    for z in (-5, -1.2, -1.0, -0.5, 0.0, 0.7, 1.0, 3.0):
        dec, norm, inc = memberships(z, 0.15)
        assert 0.0 <= dec <= 1 and 0.0 <= norm <= 1 and 0.0 <= inc <= 1
        assert dec + norm + inc == pytest.approx(1.0)
    assert memberships(1.0, 0.15)[2] == pytest.approx(0.5)
    assert memberships(-1.0, 0.15)[0] == pytest.approx(0.5)
    assert memberships(0.0, 0.15)[1] > 0.99


def test_fault_free_raises_nothing():
    dg = Diagnoser(THR, physics_table())
    for k in range(1000):
        dg.step([0.3 * t * ((-1) ** k) for t in THR], 3e-4 if (k // 200) % 2 else -3e-4)
    assert not dg.detected and dg.fault_class == 0
    assert dg.degrees[0] > 0.99 and max(dg.degrees[1:]) < 0.01


@pytest.mark.parametrize(
    "name",
    [c for c in TABLE_CLASSES if physics_table()[c]["pos"][0] is not None or physics_table()[c]["pos"][2] is not None],
)
def test_each_class_from_its_two_directions(name):
    table = physics_table()
    dg = Diagnoser(THR, table, settle=50)
    _feed(dg, (0,) * 5, 3e-4, 100)
    _feed(dg, table[name]["pos"], 3e-4, 100)
    _feed(dg, (0,) * 5, -3e-4, 60)  # reversal: the window empties
    _feed(dg, table[name]["neg"], -3e-4, 100)
    assert dg.detected
    assert dg.fault_class == CODE[name], (name, dg.degrees)
    assert dg.degrees[INDEX[name]] > 0.9


def test_one_direction_suffices_where_it_is_unambiguous():
    dg = Diagnoser(THR, physics_table(), settle=50)
    _feed(dg, (0, 0, 0, 0, 0), 3e-4, 60)
    _feed(dg, (0, -1, 0, 0, 0), 3e-4, 60)  # p_S offset + while extending: only r_2
    assert dg.fault_class == CODE["p_S_offset_pos"] and dg.latched
    dg = Diagnoser(THR, physics_table(), settle=50)
    _feed(dg, (0, 0, 0, 0, 0), -3e-4, 60)
    _feed(dg, (0, 0, 0, 1, 0), -3e-4, 60)  # ... and while retracting: only r_4
    assert dg.fault_class == CODE["p_S_offset_pos"]


def test_position_offset_in_the_first_sample_and_needs_equal_residuals():
    dg = Diagnoser(THR, physics_table())
    dg.step([0.0] * 5, 1e-4)
    dg.step([0.02] * 5, 1e-4)
    assert dg.detected and dg.fault_class == CODE["y_offset_pos"] and dg.latched
    dg = Diagnoser(THR, physics_table())
    dg.step([-0.003] * 5, -1e-4)
    assert dg.fault_class == CODE["y_offset_neg"]
    # all increased but very unequal: not the position sensor
    dg = Diagnoser(THR, physics_table())
    dg.step([3e-3, 3e-3, 1e-3, 1e-3, 1e-3], 1e-4)
    assert dg.fault_class != CODE["y_offset_pos"]


def test_unknown_pattern():
    dg = Diagnoser(THR, physics_table(), settle=10)
    _feed(dg, (1, -1, 1, -1, 0), 3e-4, 50)
    assert dg.detected and dg.fault_class == 99
    assert dg.degrees[INDEX["unknown"]] > 0.9


def test_paper_table_reproduces_its_rows():
    dg_rows = paper_table_undirected()
    for name in TABLE_CLASSES:
        dg = Diagnoser(THR, dg_rows, settle=5)
        _feed(dg, dg_rows[name]["pos"], 3e-4, 40)  # settle + dwell
        assert dg.degrees[INDEX[name]] > 0.9
        assert max(range(1, 14), key=lambda i: dg.degrees[i]) in (
            INDEX[name],
            INDEX["supply_line_congestion"],
            INDEX["internal_leakage"],
        )
        if name not in ("supply_line_congestion", "internal_leakage"):
            assert dg.fault_class == CODE[name]
        else:  # the paper's two rows are identical: both degrees high
            assert dg.degrees[INDEX["supply_line_congestion"]] == pytest.approx(dg.degrees[INDEX["internal_leakage"]])


def test_invalid_sensor_class():
    dg = Diagnoser(THR, physics_table())
    dg.step([0.0] * 5, 0.0, direct_class="p_B_invalid")
    assert dg.detected and dg.fault_class == CODE["p_B_invalid"]
    assert dg.degrees[INDEX["p_B_invalid"]] == 1.0


def test_weak_entry_accepts_normal_and_its_sign_but_not_the_opposite():
    """+0.5: "increased or normal" (sign known from physics, size depends on the operating point)."""
    table = {"p_A_offset_pos": {"pos": (0.5, 0.5, 0, 0, 0), "neg": (1, 1, 0, 0, 0.5)}}
    for r1, ok in ((0.9, True), (2.0, True), (0.0, True), (-2.0, False)):
        dg = Diagnoser(THR, table, settle=10, dwell=5)
        _feed(dg, (0,) * 5, 3e-4, 20)
        r = [r1 * THR[0], r1 * THR[1], 0.0, 0.0, 0.0]
        for _ in range(20):
            dg.step(r, 3e-4)
        for _ in range(30):
            dg.step([0.0] * 5, -3e-4)
        for _ in range(30):
            dg.step([2 * THR[0], 2 * THR[1], 0.0, 0.0, 0.96 * THR[4]], -3e-4)  # r_5 just under threshold
        assert dg.detected
        assert (dg.fault_class == CODE["p_A_offset_pos"]) == ok, (r1, dg.degrees)


def test_waits_for_the_direction_that_separates_two_classes():
    """p_B offset + and return-line congestion share the extending pattern (00---): no class is
    reported (99) until the retracting direction has decided."""
    table = physics_table()
    dg = Diagnoser(THR, table, settle=20, dwell=10)
    _feed(dg, (0,) * 5, 3e-4, 30)
    _feed(dg, (0, 0, -1, -1, -1), 3e-4, 200)
    assert dg.detected and dg.fault_class == 99 and not dg.latched
    _feed(dg, (0,) * 5, -3e-4, 30)
    _feed(dg, (0, 0, -1, -1, 0), -3e-4, 60)
    assert dg.fault_class == CODE["p_B_offset_pos"] and dg.latched


def test_position_sensor_without_a_step_waits_for_the_dwell_and_needs_a_small_spread():
    # equal residuals that build up over many samples (y stuck / drift): the position sensor, but
    # only after they stayed equal for dwell samples (no one-sample step of all five)
    dg = Diagnoser(THR, physics_table(), dwell=20, spread=(5e-5, 0.0))
    for k in range(200):
        v = 1e-5 * k
        dg.step([v + 1e-6 * (i % 2) for i in range(5)], 1e-4)
        if dg.detected and dg.fault_class != 99:
            break
    assert dg.fault_class == CODE["y_offset_pos"]
    n_detect = next(k for k in range(200) if 1e-5 * k > 2e-4)  # all five beyond their thresholds
    assert k >= n_detect + 15  # not in the sample the pattern appeared
    # all five increased and growing apart (internal leakage: chamber B models deflect ~1.7 x
    # chamber A): never the position sensor, though the residuals were equal-ish at first
    dg = Diagnoser(THR, physics_table(), dwell=20, spread=(5e-5, 0.0))
    for k in range(300):
        v = 1e-5 * k
        dg.step([v, v, 1.7 * v, 1.7 * v, 1.7 * v], 1e-4)
    assert dg.fault_class not in (CODE["y_offset_pos"], CODE["y_offset_neg"])
    # a step of y: at once, even with a tight spread bound
    dg = Diagnoser(THR, physics_table(), dwell=20, spread=(5e-5, 0.0))
    dg.step([1e-5] * 5, 1e-4)
    dg.step([3e-3 + 1e-5] * 5, 1e-4)
    assert dg.fault_class == CODE["y_offset_pos"] and dg.latched


def _long_cfg(W=100):
    return {"thresholds": THR, "slopes": [0.0] * 5, "spread": (1.0, 0.0), "W": W}


def _swapped_long_table():
    """The physics table with the rows of p_P_offset_pos and p_S_offset_pos swapped: a long table that
    reads a pattern differently from the short one."""
    t = physics_table()
    t["p_P_offset_pos"], t["p_S_offset_pos"] = t["p_S_offset_pos"], t["p_P_offset_pos"]
    return t


def _feed_long(dg, r, rL, y_V, n):
    for _ in range(n):
        dg.step(r, y_V, rL=rL)


def test_long_window_patterns_read_against_the_long_table_when_the_short_window_is_quiet():
    rL = [-3.0 * max(THR), 0.0, 0.0, 0.0, 0.0]  # only the long r_1 beyond threshold, extending
    quiet = [0.0] * 5
    dg = Diagnoser(THR, physics_table(), settle=50, long=_long_cfg(), long_table=_swapped_long_table())
    _feed_long(dg, quiet, [0.0] * 5, 3e-4, 150)
    assert not dg.detected
    _feed_long(dg, quiet, rL, 3e-4, 60)
    assert dg.detected and dg.use_long
    assert dg.fault_class == 99  # long memory alone: waits for the other direction
    _feed_long(dg, quiet, [0.0] * 5, -3e-4, 160)
    assert dg.use_long
    assert dg.fault_class == CODE["p_S_offset_pos"], dg.degrees  # the long table's row
    # without a long table the long memory is not read: detected, but no pattern
    dg = Diagnoser(THR, physics_table(), settle=50, long=_long_cfg())
    _feed_long(dg, quiet, [0.0] * 5, 3e-4, 150)
    _feed_long(dg, quiet, rL, 3e-4, 60)
    assert dg.detected and not dg.use_long and dg.fault_class == 99


@pytest.mark.parametrize("held, alarms", [(0.75, False), (1.5, False), (3.0, True)])
def test_long_window_counts_a_direction_only_with_the_spool_open_beyond_y_V_open(held, alarms):
    # a spool held near its overlap edge (y_V_open = 2 x0, x0 = 30 um) for longer than the long
    # window: the long residual alone deflected. Between x0 and 2 x0 it is no direction (the
    # model's edge may sit on either side of the true one), beyond it it is.
    x0 = 30e-6
    rL = [-3.0 * max(THR)] * 5
    quiet = [0.0] * 5
    dg = Diagnoser(THR, physics_table(), settle=50, long=_long_cfg(), y_V_open=2.0 * x0)
    _feed_long(dg, quiet, rL, -held * x0, 150)
    assert dg.detected is alarms
    # without y_V_open the direction starts at y_V_min (2e-5 m): every case alarms
    dg = Diagnoser(THR, physics_table(), settle=50, long=_long_cfg())
    _feed_long(dg, quiet, rL, -held * x0, 150)
    assert dg.detected


def test_short_window_symptoms_keep_the_short_table_and_a_class_must_fit_both_memories():
    r = [-3.0 * max(THR), 0.0, 0.0, 0.0, 0.0]
    dg = Diagnoser(THR, physics_table(), settle=50, long=_long_cfg(), long_table=_swapped_long_table())
    _feed_long(dg, [0.0] * 5, [0.0] * 5, 3e-4, 150)
    _feed_long(dg, r, [0.0] * 5, 3e-4, 60)  # the long window quiet: the short table decides
    assert not dg.use_long and not dg.both_mem and dg.fault_class == CODE["p_P_offset_pos"], dg.degrees
    # both windows deflected, and the tables disagree on the class (p_P short, p_S long): neither
    dg = Diagnoser(THR, physics_table(), settle=50, long=_long_cfg(), long_table=_swapped_long_table())
    _feed_long(dg, [0.0] * 5, [0.0] * 5, 3e-4, 150)
    _feed_long(dg, r, r, 3e-4, 60)
    assert dg.both_mem and dg.fault_class == 99, dg.degrees
    # ... and agree (the physics table as the long table too): that class
    dg = Diagnoser(THR, physics_table(), settle=50, long=_long_cfg(), long_table=physics_table())
    _feed_long(dg, [0.0] * 5, [0.0] * 5, 3e-4, 150)
    _feed_long(dg, r, r, 3e-4, 60)
    assert dg.both_mem and dg.fault_class == CODE["p_P_offset_pos"], dg.degrees


def _feed_z(dg, z, y_V, n):
    """n samples of residuals at z_i times their thresholds."""
    for _ in range(n):
        dg.step([zi * t for zi, t in zip(z, THR)], y_V)


@pytest.mark.parametrize("level_alone", [0.3, 0.5])
def test_lone_class_near_its_thresholds_is_taken_after_the_longer_dwell(level_alone):
    """p_B offset + near the detection limit: r_3 crosses, r_4 stays just below its threshold in
    both directions (degree mu_dec(-0.95) = 0.42 < level), every other class is contradicted.
    With fuzzy_level_alone 0.3 it is diagnosed, but only after tie_dwell; at 0.5 it stays unknown."""
    dg = Diagnoser(THR, physics_table(), settle=20, dwell=10, tie_dwell=150, level_alone=level_alone)
    _feed_z(dg, (0,) * 5, 3e-4, 30)
    _feed_z(dg, (0, 0, -1.5, -0.95, -1.5), 3e-4, 60)
    _feed_z(dg, (0,) * 5, -3e-4, 30)
    _feed_z(dg, (0, 0, -1.5, -0.95, 0), -3e-4, 100)
    deg = dg.degrees[INDEX["p_B_offset_pos"]]
    assert 0.35 < deg < 0.5
    assert max(d for i, d in enumerate(dg.degrees[1:14], 1) if i != INDEX["p_B_offset_pos"]) < deg - 0.3
    assert dg.detected and dg.fault_class == 99  # 100 - settle samples < tie_dwell
    _feed_z(dg, (0, 0, -1.5, -0.95, 0), -3e-4, 100)
    assert dg.fault_class == (CODE["p_B_offset_pos"] if level_alone < 0.5 else 99)


def test_tie_break_waits_for_the_longer_dwell():
    """Two classes within the margin once both directions are seen: the tie-break (best fit)
    decides only after tie_dwell samples (a newly seen direction may still be deflecting)."""
    table = {
        "supply_line_congestion": {"pos": (-1, -1, 0, 0, 0), "neg": (0, 0, 0, 0, 0)},
        "p_A_offset_neg": {"pos": (-1, -1, 0, 0, 0), "neg": (-1, -1, 0, 0, -1)},
    }

    def run(tie_dwell, n):
        dg = Diagnoser(THR, table, settle=20, dwell=10, tie_dwell=tie_dwell)
        _feed_z(dg, (0,) * 5, 3e-4, 30)
        _feed_z(dg, (-1.5, -1.5, 0, 0, 0), 3e-4, 60)  # the same extending pattern
        _feed_z(dg, (0,) * 5, -3e-4, 20 + n)  # retracting: nothing (yet)
        return dg

    quick = run(10, 15)
    assert quick.fault_class == CODE["supply_line_congestion"]  # the tie-break decided
    slow = run(200, 150)
    assert slow.fault_class == 99 and not slow.latched
    slow = run(200, 205)
    assert slow.fault_class == CODE["supply_line_congestion"]
