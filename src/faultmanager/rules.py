"""Rule degrees: one fuzzy AND (minimum) per row of the fault-symptom table (paper, section 3.2, Table 1).

A row gives, per spool direction ("pos": y_V > 0, "neg": y_V < 0), one entry
per residual: -1 decreased, 0 normal, +1 increased, None (not used), and the
*weak* entries +0.5 / -0.5, "increased or normal" / "decreased or normal"
(membership 1 - mu_dec / 1 - mu_inc). A weak entry is where the physics
fixes the sign of a residual's sensitivity but its size against the
threshold depends on the operating point (docs/core.md, "Weak table entries").

A compiled pattern is a tuple of (residual index, membership index) pairs
(membership indices as :mod:`.symptoms`: DEC, NORM, INC, NOT_DEC, NOT_INC).
For every class the table gives

* its pattern per direction;
* the *relaxed* patterns: strong entries turned weak ('-' -> 'not increased',
  '+' -> 'not decreased'), used in a seen direction that raised no symptom;
* its *strong* entries ('-' and '+'): the positive evidence, of which at least
  one must be met in a direction with a symptom ('0' and weak entries alone
  diagnose nothing).

The degrees (all pure functions):

* :func:`rule_degree`: min over a pattern's entries of the current memberships;
* :func:`memory_degree`: the degree from the direction memory, both directions;
* :func:`fit`: the mean fit of a pattern, for the tie-break.
"""

from collections.abc import Iterable, Sequence

from .classes import INDEX, POSITION_SENSOR_CLASSES, TABLE_CLASSES
from .symptoms import DEC, INC, NORM, NOT_DEC, NOT_INC

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from . import memory
    from .tables import Table

#: the pair of classes the paper's Table 1 cannot separate (identical rows); either one counts
#: as an unambiguous diagnosis against the other (both degrees are reported)
AMBIGUOUS = frozenset({"supply_line_congestion", "internal_leakage"})

#: pattern entry -> membership index
_ENTRY_INDEX = {-1: DEC, 0: NORM, 1: INC, 0.5: NOT_DEC, -0.5: NOT_INC}
#: strong membership -> its weak relaxation ('-' -> not increased, '+' -> not decreased)
_RELAX = {DEC: NOT_INC, INC: NOT_DEC}

Pattern = tuple[tuple[int, int], ...]
#: per residual its five memberships (symptoms.DEC ... NOT_INC): the diagnoser's current ones or a memory's
Mus = list[list[float]] | list[tuple[float, float, float, float, float]]


def compile_pattern(pattern: Iterable[float | None]) -> Pattern:
    """A pattern (entries -1, 0, 1, +-0.5, None) as a tuple of (residual, membership index)."""
    out = []
    for i, e in enumerate(pattern):
        if e is None:
            continue
        out.append((i, _ENTRY_INDEX[float(e) if abs(e) == 0.5 else int(e)]))
    return tuple(out)


def relaxed(pattern: Pattern) -> Pattern:
    """The pattern with its strong entries relaxed to weak (a direction without a symptom)."""
    return tuple((i, _RELAX.get(j, j)) for i, j in pattern)


def strong(pattern: Pattern) -> Pattern:
    """The pattern's strong entries ('-' and '+'): the positive evidence it asks for."""
    return tuple((i, j) for i, j in pattern if j in (DEC, INC))


class Rule:
    """One class's rule compiled from its table row (``pos``/``neg`` raw patterns)."""

    __slots__ = ("index", "pos", "neg", "symmetric", "is_position", "partner", "relaxed", "strong", "all_strong")

    def __init__(self, name: str, pos: Sequence[float | None], neg: Sequence[float | None]) -> None:
        self.index = INDEX[name]
        self.pos = compile_pattern(pos)
        self.neg = compile_pattern(neg)
        #: one pattern for both directions: it can be read on the current residuals too
        self.symmetric = tuple(pos) == tuple(neg)
        self.is_position = name in POSITION_SENSOR_CLASSES
        self.partner = INDEX[next(iter(AMBIGUOUS - {name}))] if name in AMBIGUOUS else -1
        self.relaxed = (relaxed(self.pos), relaxed(self.neg))
        self.strong = (strong(self.pos), strong(self.neg))
        #: five strong entries (e.g. '+++++'): read on the current residuals, the shape of a
        #: position-sensor fault
        self.all_strong = len(self.pos) == 5 and all(j in (DEC, INC) for _, j in self.pos)

    def __getstate__(self) -> dict[str, object]:
        return {k: getattr(self, k) for k in self.__slots__}

    def __setstate__(self, state: dict[str, object]) -> None:
        for k, v in state.items():
            setattr(self, k, v)


def compile_table(table: "Table", skip_position: bool = False) -> list[Rule]:
    """The rules of a direction-resolved table ``{class: {"pos": row, "neg": row}}``, in table
    order; a class whose row has no entry at all gives no rule (no evidence for it)."""
    rules = []
    for name in TABLE_CLASSES:
        row = table.get(name)
        if row is None or (skip_position and name in POSITION_SENSOR_CLASSES):
            continue
        pos, neg = tuple(row["pos"]), tuple(row["neg"])
        if all(e is None for e in pos + neg):
            continue
        rules.append(Rule(name, pos, neg))
    return rules


def rule_degree(pattern: Pattern, mus: Mus) -> float:
    """Fuzzy AND (minimum) of the memberships the pattern asks for; 1 for an empty pattern."""
    d = 1.0
    for i, j in pattern:
        m = mus[i][j]
        if m < d:
            d = m
    return d


def current_degree(rule: Rule, mus: Mus, mus_s: Mus, fused: bool, mu_eq: float) -> float:
    """Degree of a rule with one pattern for both directions on the current residuals.

    ``mus``: the memberships of the fused deflections, ``mus_s`` those of the short window
    alone; ``mu_eq``: the degree of equal residuals (:func:`~faultmanager.symptoms.equality_degree`).
    A position-sensor rule reads the short window only (a long-window '+++++' of a small leakage
    must not switch y_C: leakage 0.1 did on the 126-run sample) and needs equal residuals; any
    other rule of five strong entries is contradicted by them (the position sensor's signature)."""
    d = rule_degree(rule.pos, mus_s if (rule.is_position and fused) else mus)
    if rule.is_position:
        return mu_eq if mu_eq < d else d
    if rule.all_strong and 1.0 - mu_eq < d:
        return 1.0 - mu_eq
    return d


def memory_degree(
    pos: Pattern,
    neg: Pattern,
    rl: tuple[Pattern, Pattern],
    st: tuple[Pattern, Pattern],
    mem_mus: "memory.Mus",
    hit: Sequence[bool],
) -> float:
    """Degree of a class from a direction memory: the rule of each seen direction (strong entries
    relaxed to weak where that direction raised no symptom), and some strong entry of a direction
    with a symptom met (positive evidence: weak and '0' entries alone diagnose nothing)."""
    # the two rules (rule_degree) written out: the minimum over both patterns' entries; the
    # negative direction's block repeats the positive one's deliberately (no loop over the two
    # directions: this runs for every class every sample)
    d = 1.0
    mm = mem_mus[0]
    if mm is not None:
        for i, j in pos if hit[0] else rl[0]:
            m = mm[i][j]
            if m < d:
                d = m
    mm = mem_mus[1]
    if mm is not None:
        for i, j in neg if hit[1] else rl[1]:
            m = mm[i][j]
            if m < d:
                d = m
    ev = 0.0
    for dd in (0, 1):
        mm = mem_mus[dd]
        if mm is not None and hit[dd]:
            for i, j in st[dd]:
                if mm[i][j] > ev:
                    ev = mm[i][j]
    return ev if ev < d else d


def fit(pattern: Pattern, mus: Mus | None) -> tuple[float, int]:
    """Sum of the fit of a pattern's entries and their number (tie-break): strong and '0'
    entries their membership, a weak entry half its 'not opposite' and half its 'same sign'
    membership, so a residual that stays normal fits a '0' better than a weak entry (a p_B
    offset leaves r_1/r_2 exactly normal where internal leakage would deflect them a little)."""
    if mus is None:  # a direction not seen (long window): no fit
        return 0.0, 0
    s = 0.0
    for i, j in pattern:
        m = mus[i]
        if j == NOT_DEC:
            s += 0.5 * (m[NOT_DEC] + m[INC])
        elif j == NOT_INC:
            s += 0.5 * (m[NOT_INC] + m[DEC])
        else:
            s += m[j]
    return s, len(pattern)


def memory_fit(
    rule_pos: Pattern, rule_neg: Pattern, rl: tuple[Pattern, Pattern], mem_mus: "memory.Mus", hit: Sequence[bool]
) -> tuple[float, int]:
    """The fit of a class over both directions of a memory (relaxed where a direction raised no
    symptom, as in :func:`memory_degree`)."""
    a, na = fit(rule_pos if hit[0] else rl[0], mem_mus[0])
    b, nb = fit(rule_neg if hit[1] else rl[1], mem_mus[1])
    return a + b, na + nb
