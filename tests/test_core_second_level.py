"""The second-level diagnosis: residual increments, direct classes, the decision, the memory and rules."""

import random

import pytest

from faultmanager.classes import CODE, SENSORS
from faultmanager.load_change import CONFIRMED, CONTRADICTED, UNDECIDED
from faultmanager.second_level import (
    PHYSICS_TABLE,
    SENSORS2,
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
    reported,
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


def test_frozen_test_equals_the_per_sensor_count_with_and_without_repeats():
    """The bulk path (no reading repeated) and the per-sensor path give the counts of the
    definition: consecutive exact repeats of each sensor's previous reading, frozen at n."""
    rng = random.Random(5)
    f = FrozenTest(n=4, sensors=3)
    last, count = [None] * 3, [0] * 3
    paths = {"bulk": 0, "repeat": 0, "frozen": 0}
    for k in range(3000):
        # runs of repeats of random length on random sensors, among fresh noisy readings
        values = [v if (v is not None and rng.random() < 0.7 and k % 97 > 40) else rng.random() for v in last]
        values.append(rng.random())  # Plausibility.last carries y too: not tested
        paths["bulk" if all(values[i] != last[i] for i in range(3)) else "repeat"] += 1
        got = f.update(values)
        for i in range(3):
            count[i] = count[i] + 1 if values[i] == last[i] else 0
            last[i] = values[i]
        assert f.count == count
        assert got == [c >= 4 for c in count]
        paths["frozen"] += any(got)
    assert min(paths.values()) > 100, paths  # each path, and frozen sensors, were exercised
    with pytest.raises(ValueError):
        FrozenTest(n=0)


def test_direct_class_reads_the_sensors_in_plausibility_order():
    # direct_class's shortcut reads invalid[:6] and frozen as the six sensors of SENSORS2
    assert [i for _, i in SENSORS2] == list(range(len(SENSORS2)))
    assert [s for s, _ in SENSORS2] == list(SENSORS[: len(SENSORS2)])
    none = [False] * 7
    assert direct_class(none, [False] * 6, 0) is None
    for s, i in SENSORS2:
        inv = none[:]
        inv[i] = True
        fr = [False] * 6
        assert direct_class(inv, fr, 0) == CODE[s + "_invalid"]
        fr[i] = True
        assert direct_class(none, fr, 0) == CODE[s + "_invalid"]
    assert direct_class(none, [False] * 6, -1) == CODE["y_V_offset_neg"]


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


def test_outside_the_envelope_the_models_raise_no_symptom_but_a_dead_sensor_does():
    """``valid`` false (the first level's model outside its envelope: a cavitating chamber, a stop):
    the p_A pattern of the test above raises nothing; an invalid reading is still diagnosed."""
    sl = SecondLevel(THR, PHYSICS_TABLE, W=10, dwell=5)
    values = [float(i) for i in range(7)]
    dc = [1e-5 - 3e-5] * 2 + [1e-5] * 3
    for _k in range(60):
        values = [v + 1.0 for v in values]
        assert sl.step(dc, 1e-5, 1e-4, 300.0, 0.1, True, [False] * 7, values, 0, False) == 0
    assert not sl.detected
    values = [v + 1.0 for v in values]
    invalid = [False, False, True, False, False, False, False]  # p_A lost
    assert sl.step(dc, 1e-5, 1e-4, 300.0, 0.1, True, invalid, values, 0, False) == CODE["p_A_invalid"]


def test_a_force_change_alone_is_reported_as_no_fault_until_the_flows_confirm_it():
    """reported(): where loads are known to change, unknown only once r_PS or r_AB deflected or an
    offset hypothesis is confirmed; where not, at once."""
    assert reported(UNKNOWN, False, (UNDECIDED, UNDECIDED), True) == 0
    assert reported(UNKNOWN, False, (UNDECIDED, CONTRADICTED), True) == 0
    assert reported(UNKNOWN, False, (CONFIRMED, CONTRADICTED), True) == UNKNOWN
    assert reported(UNKNOWN, True, (UNDECIDED, UNDECIDED), True) == UNKNOWN
    assert reported(UNKNOWN, False, (UNDECIDED, UNDECIDED), False) == UNKNOWN
    code = CODE["p_A_offset_pos"]
    assert reported(code, False, (CONFIRMED, CONTRADICTED), True) == code
    assert reported(0, False, (UNDECIDED, UNDECIDED), True) == 0


def test_a_withdrawn_load_change_makes_the_next_force_change_a_test():
    """The first force change on an axis is reported (unknown) until withdrawn as a load change;
    the next one, with the flows as quiet, is under test and reported 0."""
    sl = SecondLevel(THR, PHYSICS_TABLE, W=10, dwell=5)
    values = [float(i) for i in range(7)]
    codes = []
    for k in range(400):
        values = [v + 1.0 for v in values]
        step = 300.0 if 20 <= k < 150 or k >= 250 else 0.0  # two load steps; the flows see nothing
        hyp = (-3e-6, 1.5e-5) if step else (0.0, 0.0)  # what each offset would have made r_AB see
        codes.append(sl.step([1e-5] * 5, 1e-5, 1e-4, step, 0.1, True, [False] * 7, values, 0, hyp=hyp))
    assert UNKNOWN in codes[20:150] and sl.load_varies  # the first: unknown, then withdrawn
    assert UNKNOWN not in codes[250:] and sl.detected  # the second: a test, reported 0


def test_second_level_under_test_then_confirmed():
    """r_F deflected, r_AB following the p_A hypothesis but within its threshold: detected (the
    balance is frozen) and reported 0 while the load-change test cannot decide; unknown once the
    test confirms the offset (the table still wants r_AB's symptom for the class)."""
    sl = SecondLevel(THR, PHYSICS_TABLE, W=10, dwell=5)
    sl.load_varies = True  # a load change withdrawn before
    values = [float(i) for i in range(7)]
    codes, detected = [], []
    for k in range(100):
        values = [v + 1.0 for v in values]
        on = k >= 20
        dc = [1e-5 - (3e-6 if on else 0.0)] * 2 + [1e-5] * 3  # r_AB -3e-6 per sample: z = -0.3
        r_F = 300.0 if on else 0.0
        codes.append(sl.step(dc, 1e-5, 1e-4, r_F, 0.1, True, [False] * 7, values, 0, hyp=(-3e-6, 1e-7)))
        detected.append(sl.detected)
    first = codes.index(UNKNOWN)
    assert codes[:first] == [0] * first and all(detected[20:first]) and first > 40  # under test
    assert sl.verdicts[0] == CONFIRMED and codes[-1] == UNKNOWN and not sl.flows_deflected
