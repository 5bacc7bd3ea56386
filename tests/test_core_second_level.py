"""The second-level diagnosis: residual increments, direct classes, the decision, the memory and rules."""

import pytest

from faultmanager.classes import CODE
from faultmanager.second_level import (
    PHYSICS_TABLE,
    UNKNOWN,
    FrozenTest,
    SecondLevel,
    compile_rows,
    decide,
    degree,
    direct_class,
    faulty_sensor,
    held,
    pair_increments,
)
from faultmanager.symptoms import memberships5

THR = {"r_PS": (1e-4, 0.0), "r_AB": (1e-4, 0.0), "r_F": (100.0, 0.0)}


def test_pair_increments():
    dc = [1.0, 3.0, 5.0, 7.0, 9.0]
    assert pair_increments(dc, 0) == (1.0 - 3.0, 2.0 - 7.0)  # ext: p_P - p_S; A - B
    assert pair_increments(dc, 1) == (5.0 - 7.0, 13.0 / 3.0 - 6.0)  # ret
    assert pair_increments(dc, -1) == (0.0, 0.0)
    assert pair_increments([2.0] * 5, 0) == (0.0, 0.0)  # models that agree: nothing


def test_direct_classes_in_sensor_order():
    none = [False] * 7
    assert direct_class(none, none, 0) is None
    inv = list(none)
    inv[2] = True  # p_A
    assert direct_class(inv, none, 1) == CODE["p_A_invalid"]  # before the spool residual
    fro = list(none)
    fro[5] = True  # y_V frozen
    assert direct_class(none, fro, 0) == CODE["y_V_invalid"]
    assert direct_class(none, none, -1) == CODE["y_V_offset_neg"]
    assert direct_class(none, none, 1) == CODE["y_V_offset_pos"]


def test_faulty_sensor_of_a_class():
    assert faulty_sensor(CODE["p_A_offset_pos"]) == "p_A"
    assert faulty_sensor(CODE["p_P_invalid"]) == "p_P"
    assert faulty_sensor(CODE["y_V_offset_neg"]) == "y_V"
    assert faulty_sensor(CODE["T_P_invalid"]) == "T_P"
    assert faulty_sensor(0) is None and faulty_sensor(UNKNOWN) is None


@pytest.mark.parametrize(
    "args, expect",
    [
        # latched, direct, detected, best, best_deg, second_deg, cand, cand_n -> (code, latched, cand, n)
        ((True, 16, True, 4, 1.0, 0.0, -1, 0), (None, True, -1, 0)),  # latched: unchanged
        ((False, 16, True, 4, 1.0, 0.0, -1, 0), (16, True, -1, 0)),  # direct class at once
        ((False, None, False, 4, 1.0, 0.0, 4, 5), (0, False, -1, 0)),  # no symptom
        ((False, None, True, 4, 0.4, 0.0, -1, 0), (UNKNOWN, False, -1, 0)),  # below the level
        ((False, None, True, 4, 0.7, 0.6, -1, 0), (UNKNOWN, False, -1, 0)),  # ambiguous
        ((False, None, True, 4, 0.95, 0.6, -1, 0), (UNKNOWN, False, 4, 1)),  # clear by the margin: counting
        ((False, None, True, 4, 0.9, 0.1, 4, 18), (UNKNOWN, False, 4, 19)),
        ((False, None, True, 4, 0.9, 0.1, 4, 19), (4, True, 4, 20)),  # the dwell reached: latched
        ((False, None, True, 6, 0.9, 0.1, 4, 19), (UNKNOWN, False, 6, 1)),  # another class: counts anew
    ],
)
def test_decide(args, expect):
    assert decide(*args, level=0.5, margin=0.3, dwell=20) == expect


def test_held():
    assert held(True, 0, 50) and held(True, 49, 50)
    assert not held(True, 50, 50) and not held(False, 0, 50)


def test_frozen_test_needs_n_exact_repeats():
    f = FrozenTest(n=3, sensors=2)
    for v in ([1.0, 2.0], [1.0, 2.5], [1.0, 2.6], [1.0, 2.7]):
        fr = f.update(v)
    assert fr == [True, False]


def test_rules_read_the_memory_of_each_seen_direction():
    rules = compile_rows(PHYSICS_TABLE)
    a_pos = rules[CODE["p_A_offset_pos"]]
    mus = [[memberships5(z, 0.15) for z in (0.1, -2.0, 2.5)], None]  # extending only: 0 - +
    assert degree(a_pos, mus) > 0.9
    assert degree(rules[CODE["p_B_offset_pos"]], mus) < 0.1  # needs r_F '-'
    assert degree(a_pos, [None, None]) == 0.0


def test_second_level_isolates_a_pattern_after_the_dwell():
    """Synthetic increments: the chamber-A models slower than chamber B and the force up (p_A +)."""
    sl = SecondLevel(THR, PHYSICS_TABLE, W=10, dwell=5)
    values = [float(i) for i in range(7)]
    codes = []
    for k in range(80):
        values = [v + 1.0 for v in values]  # nothing frozen
        bad = k >= 30
        dc = [1e-5 - (3e-5 if bad else 0.0)] * 2 + [1e-5] * 3
        codes.append(sl.step(dc, 1e-5, 1e-4, 300.0 if bad else 0.0, 0.1, True, [False] * 7, values, 0))
    assert codes[29] == 0
    assert UNKNOWN in codes[30:45]
    assert codes[-1] == CODE["p_A_offset_pos"] and sl.latched


def test_second_level_unarmed_and_cleared_detection():
    sl = SecondLevel(THR, PHYSICS_TABLE, W=10, dwell=50)
    vals = [0.0] * 7
    for _k in range(30):  # unarmed: nothing, whatever the residuals
        vals = [v + 1.0 for v in vals]
        assert sl.step([1e-3, 0, 0, 0, 0], 1e-5, 1e-4, 0.0, 0.0, False, [False] * 7, vals, 0) == 0
    for _k in range(10):  # the window empties
        vals = [v + 1.0 for v in vals]
        sl.step([0.0] * 5, 1e-5, 1e-4, 0.0, 0.0, False, [False] * 7, vals, 0)
    # one sample's symptom that clears without a diagnosis: the detection and the memory go
    vals = [v + 1.0 for v in vals]
    assert sl.step([5e-4, 0, 0, 0, 0], 1e-5, 1e-4, 0.0, 0.0, True, [False] * 7, vals, 0) == UNKNOWN
    for _k in range(40):
        vals = [v + 1.0 for v in vals]
        code = sl.step([0.0] * 5, 1e-5, 1e-4, 0.0, 0.0, True, [False] * 7, vals, 0)
    assert code == 0 and not sl.detected and sl.mem == [None, None]
