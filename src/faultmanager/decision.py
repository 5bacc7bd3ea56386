"""The diagnosis decision: which class to report, from the degrees of one sample (pure functions).

Evidence accumulation before the decision (docs/core.md, "Evidence
accumulation", "Position sensor", "Weak evidence waits longer", "A lone class
near the detection limit", "Long window"). Per sample the rules give the best
class ``best_i`` with degree ``best`` and the runner-up degree ``second``
(the best class's ambiguity partner apart). The decision, in order:

1. latched: nothing changes (single-fault assumption);
2. a class diagnosed without the rules (an invalid sensor, the spool residual,
   a pulse of the reading of y where the chambers cavitate): reported at once and latched;
3. no symptom: ``fault_free`` (0), or ``model_not_valid`` (98) while the
   commissioned model does not vouch for the operating point (``valid`` false:
   outside the commissioned envelope, or the model has not fitted this axis);
4. a position-sensor class at ``level``, no other class in the running (its
   equal residuals take precedence) and all five residuals stepped together in
   this sample: a step of y, reported at once (:func:`step_of_y`), valid or not
   (a step needs no model);
4a. the model not valid: ``model_not_valid``, the decision waits (the dwell
   count stays where it was);
5. otherwise the best class is *clear* (:func:`is_clear`) when its degree is at
   ``level`` and no other class reaches ``level``, or, both directions seen, it
   leads the runner-up by ``margin``; with the long memory alone, both
   directions seen by the long window and the lead are both required;
6. not clear but both directions seen and two classes within the margin: the
   tie-break (best mean fit, :mod:`.rules`) may make one clear, after the longer
   ``tie_dwell``;
7. not clear, both directions seen, the best class at ``level_alone`` and
   leading every other by ``margin``: a fault near the detection limit, taken
   after ``tie_dwell`` (never a position-sensor class: :func:`near_limit`);
8. a clear class must stay the same for ``dwell`` consecutive samples
   (:func:`count_candidate`), then it is reported and latched; until then the
   diagnosis is ``unknown`` (99).
"""

from collections.abc import Callable

UNKNOWN = 99
FAULT_FREE = 0
MODEL_NOT_VALID = 98


def step_of_y(best_is_position: bool, best: float, second: float, level: float, jump: bool) -> bool:
    """Rule 4: equal residuals at ``level`` that stepped together in one sample."""
    return best_is_position and best >= level and second == 0.0 and jump


def is_clear(best: float, second: float, level: float, margin: float, both_seen: bool, long_alone: bool) -> bool:
    """Rule 5: the best class is unambiguous."""
    if long_alone:
        return best >= level and both_seen and best - second >= margin
    return best >= level and (second < level or (both_seen and best - second >= margin))


def near_limit(
    best: float, second: float, level_alone: float, margin: float, both_seen: bool, best_is_position: bool
) -> bool:
    """Rule 7: the only consistent explanation near the detection limit (every other class is
    contradicted by a crossed threshold, degree <= best - margin)."""
    return both_seen and best >= level_alone and best - second >= margin and not best_is_position


def count_candidate(clear: bool, best_i: int, candidate: int, cand_n: int) -> tuple[int, int]:
    """Rule 8: (candidate, consecutive samples) after this sample; -1/0 when nothing is clear."""
    if not clear:
        return -1, 0
    if best_i == candidate:
        return candidate, cand_n + 1
    return best_i, 1


def decide(
    latched: bool,
    direct_code: int | None,
    detected: bool,
    best_i: int,
    best: float,
    second: float,
    jump: bool,
    both_seen: bool,
    long_alone: bool,
    candidate: int,
    cand_n: int,
    codes: list[int],
    position: list[bool],
    level: float,
    level_alone: float,
    margin: float,
    dwell: int,
    tie_dwell: int,
    latch: bool,
    tie_break: Callable[[], tuple[int, bool]],
    valid: bool = True,
) -> tuple[int | None, bool, int, int]:
    """One sample's decision (rules 1-8 above).

    ``codes[i]``/``position[i]``: the code of class index i and whether it is a position-sensor
    class; ``tie_break()``: (class index, clear) of the tie-break, evaluated only when rule 6
    applies. Returns (fault_class or None for "unchanged", latched, candidate, cand_n)."""
    if latched:
        return None, True, candidate, cand_n
    if direct_code is not None:
        return direct_code, latch, candidate, cand_n
    if not detected:
        return (FAULT_FREE if valid else MODEL_NOT_VALID), False, candidate, cand_n
    best_is_position = best_i >= 0 and position[best_i]
    if step_of_y(best_is_position, best, second, level, jump):
        return codes[best_i], latch, candidate, cand_n
    if not valid:
        return MODEL_NOT_VALID, False, candidate, cand_n
    clear = is_clear(best, second, level, margin, both_seen, long_alone)
    need = dwell
    if not clear and best >= level and both_seen and not long_alone:
        best_i, clear = tie_break()
        need = tie_dwell
    elif not clear and near_limit(best, second, level_alone, margin, both_seen, best_is_position):
        clear = True
        need = tie_dwell
    candidate, cand_n = count_candidate(clear, best_i, candidate, cand_n)
    if clear and cand_n >= need:
        return codes[best_i], latch, candidate, cand_n
    return UNKNOWN, False, candidate, cand_n
