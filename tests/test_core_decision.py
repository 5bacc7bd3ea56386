"""The diagnosis decision (faultmanager.decision) against decision tables, one test per rule of docs/core.md.

Each row is one sample's evidence and the state before it; the expected
(fault_class, latched, candidate, cand_n) follows from the rule alone.
"""

import pytest

from faultmanager.classes import CLASSES, CODE, INDEX, POSITION_SENSOR_CLASSES
from faultmanager.decision import UNKNOWN, count_candidate, decide, is_clear, near_limit, step_of_y

CODES = [c for c, _ in CLASSES]
POSITION = [n in POSITION_SENSOR_CLASSES for _, n in CLASSES]
LEVEL, ALONE, MARGIN, DWELL, TIE_DWELL = 0.5, 0.3, 0.3, 3, 6
PA, PB, YP = INDEX["p_A_offset_pos"], INDEX["p_B_offset_pos"], INDEX["y_offset_pos"]


# The keyword defaults below and the call of decide, one argument per line, are written out
# deliberately: each decision-table row names only what it sets. They resemble
# src/servoaxis/campaigns/runner.py's run_campaign signature by shape alone.
def run(
    best_i=PA,
    best=0.9,
    second=0.0,
    *,
    latched=False,
    direct=None,
    detected=True,
    jump=False,
    both=False,
    long_alone=False,
    candidate=-1,
    cand_n=0,
    tie=(-1, False),
    latch=True,
):
    calls = []

    def tie_break():
        calls.append(1)
        return tie

    out = decide(
        latched,
        direct,
        detected,
        best_i,
        best,
        second,
        jump,
        both,
        long_alone,
        candidate,
        cand_n,
        CODES,
        POSITION,
        LEVEL,
        ALONE,
        MARGIN,
        DWELL,
        TIE_DWELL,
        latch,
        tie_break,
    )
    return out, bool(calls)


def test_latched_nothing_changes():
    (code, latched, cand, n), tie = run(latched=True, best=0.0, detected=True, candidate=PB, cand_n=7)
    assert (code, latched, cand, n) == (None, True, PB, 7) and not tie


@pytest.mark.parametrize("latch", [True, False])
def test_a_direct_class_is_reported_at_once(latch):
    (code, latched, cand, n), _ = run(direct=CODE["p_B_invalid"], best=0.0, candidate=PA, cand_n=2, latch=latch)
    assert code == CODE["p_B_invalid"] and latched == latch and (cand, n) == (PA, 2)


def test_no_symptom_is_fault_free_and_keeps_the_candidate():
    (code, latched, cand, n), _ = run(detected=False, candidate=PA, cand_n=2)
    assert (code, latched, cand, n) == (0, False, PA, 2)


@pytest.mark.parametrize(
    "jump, second, best, expect",
    [
        (True, 0.0, 0.9, CODE["y_offset_pos"]),  # equal residuals that stepped: at once
        (False, 0.0, 0.9, UNKNOWN),  # no step (stuck, drift): the dwell like any other class
        (True, 0.4, 0.9, UNKNOWN),  # another class in the running
        (True, 0.0, 0.45, UNKNOWN),  # below level
    ],
)
def test_a_step_of_y_is_decided_in_its_sample(jump, second, best, expect):
    (code, latched, _, _), _ = run(best_i=YP, best=best, second=second, jump=jump)
    assert code == expect and latched == (expect != UNKNOWN)


def test_step_of_y_needs_a_position_class():
    assert step_of_y(True, 0.6, 0.0, LEVEL, True)
    assert not step_of_y(False, 0.9, 0.0, LEVEL, True)


@pytest.mark.parametrize(
    "best, second, both, long_alone, clear",
    [
        (0.9, 0.4, False, False, True),  # alone at level
        (0.9, 0.6, False, False, False),  # two at level, one direction seen: wait for the other
        (0.9, 0.6, True, False, True),  # both seen and a lead of margin
        (0.8, 0.6, True, False, False),  # both seen, lead below margin
        (0.9, 0.4, False, True, False),  # long memory alone: both directions are required ...
        (0.9, 0.65, True, True, False),  # ... and the lead
        (0.9, 0.55, True, True, True),
        (0.45, 0.0, True, False, False),  # below level
    ],
)
def test_clear_classes(best, second, both, long_alone, clear):
    assert is_clear(best, second, LEVEL, MARGIN, both, long_alone) == clear


def test_a_clear_class_is_latched_after_the_dwell():
    state = (-1, 0)
    for k in range(1, DWELL + 1):
        (code, latched, *state), _ = run(best=0.9, candidate=state[0], cand_n=state[1])
        assert code == (CODE["p_A_offset_pos"] if k == DWELL else UNKNOWN) and latched == (k == DWELL)
    assert state == [PA, DWELL]


def test_the_dwell_restarts_when_the_clear_class_changes_or_clears():
    assert count_candidate(True, PB, PA, 2) == (PB, 1)
    assert count_candidate(False, PA, PA, 2) == (-1, 0)
    assert count_candidate(True, PA, PA, 2) == (PA, 3)


def test_without_latch_a_decision_is_reported_but_not_latched():
    (code, latched, _, _), _ = run(best=0.9, candidate=PA, cand_n=DWELL - 1, latch=False)
    assert code == CODE["p_A_offset_pos"] and not latched


@pytest.mark.parametrize(
    "both, long_alone, best, called",
    [
        (True, False, 0.8, True),  # both seen, within the margin: tie-break
        (False, False, 0.8, False),  # one direction: no tie-break, wait
        (True, True, 0.8, False),  # the long memory alone: never a tie-break
        (True, False, 0.45, False),  # below level: no tie-break
    ],
)
def test_the_tie_break_is_asked_only_when_both_directions_are_seen(both, long_alone, best, called):
    _, tie = run(best=best, second=0.7, both=both, long_alone=long_alone, tie=(PB, True))
    assert tie == called


def test_weak_evidence_waits_the_longer_tie_dwell():
    state = (-1, 0)
    codes = []
    for _ in range(TIE_DWELL):
        (code, _, *state), _ = run(best=0.8, second=0.7, both=True, tie=(PB, True), candidate=state[0], cand_n=state[1])
        codes.append(code)
    assert codes == [UNKNOWN] * (TIE_DWELL - 1) + [CODE["p_B_offset_pos"]]


def test_an_undecided_tie_break_stays_unknown():
    (code, latched, cand, n), tie = run(best=0.8, second=0.7, both=True, tie=(PB, False), candidate=PB, cand_n=9)
    assert tie and code == UNKNOWN and not latched and (cand, n) == (-1, 0)


@pytest.mark.parametrize(
    "best, second, both, position, alone",
    [
        (0.4, 0.05, True, False, True),  # a lone class near the detection limit
        (0.4, 0.15, True, False, False),  # another class within the margin
        (0.4, 0.05, False, False, False),  # one direction seen
        (0.25, 0.0, True, False, False),  # below level_alone
        (0.4, 0.05, True, True, False),  # never a position-sensor class
    ],
)
def test_a_lone_class_near_the_detection_limit(best, second, both, position, alone):
    assert near_limit(best, second, ALONE, MARGIN, both, position) == alone


def test_a_lone_class_is_taken_after_the_tie_dwell():
    state = (-1, 0)
    for k in range(1, TIE_DWELL + 1):
        (code, *_s), _ = run(best_i=PB, best=0.4, second=0.05, both=True, candidate=state[0], cand_n=state[1])
        state = _s[1:]
        assert code == (CODE["p_B_offset_pos"] if k == TIE_DWELL else UNKNOWN)


def test_a_position_class_near_the_limit_is_never_taken():
    (code, _, cand, n), _ = run(best_i=YP, best=0.4, second=0.0, both=True, candidate=YP, cand_n=100)
    assert code == UNKNOWN and (cand, n) == (-1, 0)
