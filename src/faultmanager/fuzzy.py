"""The fuzzy diagnoser (paper, section 3.2; Table 1): symptoms, memory, rule degrees, decision.

The pieces, each a module of its own: :mod:`.symptoms` (thresholds,
fuzzification, window fusion, the step and equality tests), :mod:`.memory`
(per-direction symptom memory), :mod:`.rules` (rule degrees and fits),
:mod:`.decision` (the decision, pure functions), :mod:`.tables` (the
fault-symptom tables). :class:`Diagnoser` runs them once per sample.

Each residual is normalised by its threshold, ``z_i = r_i / thr_i`` with the
adaptive threshold ``thr_i = c0_i + c1_i D`` (D: distance travelled by the
model within the residual window, see parity.py), and
fuzzified with smooth (logistic) membership functions of width ``w``:

    mu_inc(z) = 1 / (1 + exp(-(z - 1)/w)),   mu_dec(z) = mu_inc(-z),
    mu_norm(z) = 1 - mu_inc(z) - mu_dec(z)

(0.5 exactly at the threshold). A rule per row of the fault-symptom table is
the fuzzy AND (minimum) of the memberships its pattern asks for; the degree of
``fault_free`` is the minimum of the mu_norm.

Direction-dependent table. With the models of :mod:`faultmanager.parity`,
a fault shows in a residual only if it enters the model that residual uses in
the current spool direction (e.g. an offset of p_S shows in r_2 while
extending and in r_4 while retracting). The table therefore holds one
pattern per direction ("pos": y_V > 0, "neg": y_V < 0), entries -1/0/+1 or
None (either: the entry is not used). Once a fault is detected, the
diagnoser memorises per direction the most deflected value of each
residual (signed) seen while the spool has kept that direction for at least
``settle`` samples (the whole residual window lies in one direction). The
degree of a class is the minimum over the directions seen so far and over
the residuals; a class whose pattern is the same in both directions is also
evaluated on the current residuals, so a position-sensor offset is
diagnosed in the very sample it is detected. The position-sensor classes
additionally require the five residuals to be equal (an error of y enters
every residual identically through y(k) - y(k-W), while every other fault
deflects the chamber-A and chamber-B models by different amounts).

Entries of a pattern: -1 decreased, 0 normal, +1 increased, None (not
used), and the *weak* entries +0.5 / -0.5: "increased or normal" /
"decreased or normal", membership 1 - mu_dec / 1 - mu_inc. A weak entry is
where the physics fixes the sign of the residual's sensitivity but its size
relative to the threshold depends on the operating point (e.g. an offset of
p_A changes sqrt(p_S - p_A) of the extending model by only ~1.6 % at 1 % FS,
so r_1/r_2 stay below threshold while extending on some trajectories, while
sqrt(p_A) of the retracting model changes by ~4 %): a crisp "+" would reject
the true class whenever that residual peaks just below its threshold; "either"
(None) would give up the sign, which separates e.g. p_A from p_P offsets.

Decision (evidence accumulation). While symptoms exist, the diagnosis stays
``unknown`` (99) until one class is unambiguous: its degree is >= ``level``
and no other class (its ambiguity partner apart, see AMBIGUOUS) reaches
``level``, or, once both directions have been seen, it leads the runner-up
by ``margin``; and this holds for ``dwell`` consecutive samples. Then the
class is latched (single-fault assumption). Classes whose rows differ only
in the direction not yet seen (e.g. p_B offset + and return-line congestion
while extending) therefore wait for the other direction instead of the first
of them in table order being reported. Invalid sensors, and a position-sensor
class whose five residuals stepped together in this sample (a step of y), are
decided in the sample they appear: the soft sensor must take over at once. A
position-sensor class without that step (a stuck or drifting y) waits the
dwell like every other class (faultmanager.decision, rules 2, 4 and 8): on a
0.45 m/s sine a stuck y switched 8 ms after its onset where the deflection per
sample exceeded the thresholds, 51 ms (the dwell) where it did not.

Long window (Params.W_long): its direction memory is read against its own derived table
(``long_table``): alone while the short memory holds no symptom (then both directions seen by the long
window and a lead of ``margin`` are required, no tie-break), and as the minimum of the two degrees per
class once both memories hold a symptom (see docs/core.md).
"""

from collections.abc import Iterable, Sequence

from .classes import CLASSES, DIRECT_CLASSES, INDEX
from .decision import decide
from .memory import DirectionMemory
from .rules import AMBIGUOUS, compile_table, current_degree, fit, memory_degree, memory_fit
from .symptoms import (
    N_RES,
    adaptive_thresholds,
    all_stepped,
    direction_of,
    equality_degree,
    fuzzify,
    memberships,
    memberships5,
    spool_run,
)
from .tables import Table, paper_table_undirected, physics_table

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from typing import Any, TypedDict

    from .commissioning import LongWindow

    class LongConfig(TypedDict):
        """The long window as the diagnoser reads it (:func:`_long_config`)."""

        thr0: list[list[float]]
        thr1: list[list[float]]
        spread: list[tuple[float, float]] | None  #: not None: a long window has its spread bound
        W: int


__all__ = ["AMBIGUOUS", "Diagnoser", "memberships", "memberships5", "paper_table_undirected", "physics_table"]

#: thresholds (floors or slopes) of r_1 ... r_5, or spread bounds (s0, s1): one flat row (one regime for
#: all windows) or one row per regime (faultmanager.regimes); :func:`per_regime` makes it per regime
PerRegime = Sequence[float] | Sequence[Sequence[float]]

_CODES = [c for c, _ in CLASSES]
_UNKNOWN = INDEX["unknown"]


def per_regime(values: "Iterable[Any]", n: int = N_RES) -> list[list[float]]:
    """Thresholds per regime (faultmanager.regimes): a list of lists of ``n`` floats; one flat list
    of ``n`` floats is one regime for all windows."""
    values = list(values)
    if values and not isinstance(values[0], (list, tuple)):
        values = [values]
    return [[float(v) for v in row] for row in values]


def _spreads(spread: PerRegime | None) -> list[tuple[float, float]] | None:
    """The spread bound (s0, s1) per regime, or None (the old bound 2 max_i thr_i)."""
    if spread is None:
        return None
    return [(float(a), float(b)) for a, b in per_regime(spread, 2)]


def _long_config(long: "LongWindow | None") -> "LongConfig | None":
    """The long window (parity.py): None, or a dict with thresholds/slopes (thr_L = c0 + c1 D_L)
    and spread (s0, s1), each per regime of the long window, and W_long (the direction must have
    lasted that long before a long deflection enters the direction memory)."""
    if long is None:
        return None
    return {
        "thr0": per_regime(long["thresholds"]),
        "thr1": per_regime(long["slopes"]),
        "spread": _spreads(long["spread"]),
        "W": int(long["W"]),
    }


class Diagnoser:
    """Symptoms, fuzzy degrees of every class, and the diagnosis."""

    def __init__(
        self,
        thresholds: PerRegime,
        table: Table,
        level: float = 0.5,
        width: float = 0.15,
        settle: int = 50,
        latch: bool = True,
        y_V_min: float = 2e-5,
        slopes: PerRegime | None = None,
        margin: float = 0.3,
        dwell: int = 25,
        spread: PerRegime | None = None,
        long: "LongWindow | None" = None,
        long_table: Table | None = None,
        tie_dwell: int | None = None,
        level_alone: float | None = None,
        y_V_open: float | None = None,
    ):
        # thresholds thr_i = c0_i + c1_i D of the short window per regime of the window (faultmanager.regimes),
        # and the bound of the residual spread max(r) - min(r) for the position-sensor rules: (s0, s1) of
        # s_thr = s0 + s1 D per regime from fault-free data (commissioning); None: 2 max_i thr_i
        self.thr0 = per_regime(thresholds)
        self.thr1 = per_regime(slopes) if slopes is not None else [[0.0] * N_RES for _ in self.thr0]
        self.thr = list(self.thr0[0])
        self.spread = _spreads(spread)
        self.long = _long_config(long)
        self.thrL = list(self.long["thr0"][0]) if self.long else [1.0] * N_RES
        self.level = float(level)
        self.w = float(width)
        self.settle = int(settle)
        self.latch = bool(latch)
        self.y_V_min = float(y_V_min)
        # the long window's direction counts only an open spool (symptoms.OPEN_FACTOR); None: y_V_min
        self.y_V_open = float(y_V_open) if y_V_open is not None else self.y_V_min
        self.margin = float(margin)
        self.dwell = int(dwell)
        self.tie_dwell = int(tie_dwell) if tie_dwell is not None else self.dwell
        self.level_alone = float(level_alone) if level_alone is not None else self.level
        self.rules = compile_table(table)
        # before a detection only the rules with one pattern for both directions can give a degree
        # above 0 (the others need the direction memory): the rest is skipped then (see step)
        self._rules_undetected = [rule for rule in self.rules if rule.symmetric]
        self._zero_undetected = [rule.index for rule in self.rules if not rule.symmetric]
        # the long window's own table (servoaxis symptom-table on r_L): the long direction memory is read against it
        # while the short window's memory holds no symptom; None: unused (long_patterns implies one; mypy cannot see it)
        self.long_patterns = long_table is not None and self.long is not None
        self.rulesL = (
            {rule.index: rule for rule in compile_table(long_table, skip_position=True)}  # type: ignore[arg-type]
            if self.long_patterns
            else {}
        )
        self._init_state()

    def _init_state(self) -> None:
        """The per-sample state and outputs, as before the first sample."""
        self._position = [False] * len(CLASSES)
        for rule in self.rules:
            self._position[rule.index] = rule.is_position
        self.degrees = [0.0] * len(CLASSES)
        self.degrees[0] = 1.0
        self.symptoms = [0] * N_RES
        self.detected = False
        self.fault_class = 0
        self.latched = False
        self.candidate = -1  # class index that has been unambiguous ...
        self.cand_n = 0  # ... for this many consecutive samples
        self.run = 0  # spool direction and how long it has lasted (symptoms.spool_run)
        self.run_open = 0  # ... the same with the spool open beyond y_V_open (the long window's direction)
        self.memory = DirectionMemory(self.w)
        self.use_long = False  # this sample: the patterns were read from the long window alone
        self.both_mem = False  # ... from both windows (each against its table)
        self._mus = [[0.0, 1.0, 0.0, 1.0, 1.0] for _ in range(N_RES)]
        self._z = [0.0] * N_RES
        self._zL = [0.0] * N_RES
        self._zm = [0.0] * N_RES
        self._r_prev = [0.0] * N_RES
        self.jump = False  # this sample: every residual stepped by more than its threshold
        self.any_symptom = False  # this sample: some residual beyond its threshold
        self.valid = True  # this sample: the commissioned model vouched for the residuals
        # the classes diagnosed without the rules (Manager.step): invalid sensors, the spool sensor;
        # consecutive in CLASSES (tests/test_core_classes.py), zeroed every sample in one store
        lo = INDEX[DIRECT_CLASSES[0]]
        self._direct = slice(lo, lo + len(DIRECT_CLASSES))
        self._direct_zeros = [0.0] * len(DIRECT_CLASSES)

    # ------------------------------------------------------------------ one sample
    def step(
        self,
        r: list[float],
        y_V: float,
        direct_class: str | None = None,
        D: float = 0.0,
        rL: list[float] | None = None,
        DL: float = 0.0,
        regime: int = 0,
        regime_long: int = 0,
        valid: bool = True,
        step_ok: bool = True,
    ) -> None:
        """One sample: residuals r, spool travel y_V, a class diagnosed without the rules (an
        invalid sensor, the spool sensor's own residual, a pulse of the reading of y; None: none),
        and D, the distance travelled in the residual window (adaptive thresholds); rL, DL: the
        long window's residuals and travel (None: not evaluated this sample); the regimes of the
        two windows (their thresholds, faultmanager.regimes); ``valid``: the commissioned model
        vouches for the residuals (faultmanager.envelope). While it does not, only what needs no
        model is evidence: a class diagnosed without the rules, and five residuals that stepped
        together (a step of y); the symptom memory takes nothing and the decision waits. The step
        test of y runs only with ``step_ok`` (:func:`.symptoms.chambers_vouch`: not while a chamber
        was below the fit's pressures within the window)."""
        thr = adaptive_thresholds(self.thr, self.thr0[regime], self.thr1[regime], D)
        self.jump = step_ok and all_stepped(r, self._r_prev, thr)
        self._r_prev[:] = r
        self.run = run = spool_run(self.run, y_V, self.y_V_min)
        self.run_open = spool_run(self.run_open, y_V, self.y_V_open)
        zL, one_dir = self._long_deflections(rL, DL, self.run_open, regime_long)
        any_sym, ff, fused = fuzzify(r, thr, zL, one_dir, self.w, self._z, self._zm, self._mus, self.symptoms)
        self.any_symptom = any_sym
        self.valid = valid
        evidence = (any_sym if valid else self.jump) or direct_class is not None
        detected = self._detection(evidence)
        self.degrees[0] = ff
        if detected and valid:
            self.memory.update(direction_of(run, self.settle), self._zm, zL if one_dir else None, self.long_patterns)
        mem = self.memory
        long_hit = detected and self.long_patterns and (mem.hitL[0] or mem.hitL[1])
        short_hit = mem.hit[0] or mem.hit[1]
        self.use_long = long_hit and not short_hit
        self.both_mem = long_hit and short_hit
        mu_eq = equality_degree(
            r,
            self._spread_bound(D, regime),
            1.0 / self.w,
            rL if zL is not None else None,
            self._long_spread_bound(DL, regime_long),
        )
        best_i, best, second = self._class_degrees(detected, ff, fused, mu_eq)
        deg = self.degrees
        deg[self._direct] = self._direct_zeros
        if direct_class is not None:
            deg[INDEX[direct_class]] = 1.0
        deg[_UNKNOWN] = (1.0 - best) if detected and direct_class is None else 0.0
        self._decide(direct_class, detected, best_i, best, second)

    def _long_deflections(
        self, rL: list[float] | None, DL: float, run: int, regime: int
    ) -> tuple[list[float] | None, bool]:
        """(z_L or None, the long window lies wholly in one direction) of this sample."""
        lg = self.long
        if lg is None or rL is None:
            return None, False
        t = adaptive_thresholds(self.thrL, lg["thr0"][regime], lg["thr1"][regime], DL)
        zL = self._zL
        zL[:] = (rL[0] / t[0], rL[1] / t[1], rL[2] / t[2], rL[3] / t[3], rL[4] / t[4])
        W_long = lg["W"]
        return zL, run >= W_long or -run >= W_long

    def _detection(self, detected_now: bool) -> bool:
        """Latched (single-fault assumption) or the current symptoms; without latch a detection
        that clears forgets the direction memory."""
        if self.latch:
            detected = self.detected or detected_now
        else:
            detected = detected_now
            if not detected_now and self.memory.any_seen:
                self.memory.reset()
        self.detected = detected
        return detected

    def _spread_bound(self, D: float, regime: int) -> float:
        sp = self.spread
        if sp is None:
            return 2.0 * max(max(self.thr), 0.0)
        s0, s1 = sp[regime]
        return s0 + s1 * D

    def _long_spread_bound(self, DL: float, regime: int) -> float:
        if self.long is None:
            return 1.0
        # the long window's spread is never None (LongWindow.spread is a list, _spreads keeps it one)
        s0, s1 = self.long["spread"][regime]  # type: ignore[index]
        return s0 + s1 * DL

    def _class_degrees(self, detected: bool, ff: float, fused: bool, mu_eq: float) -> tuple[int, float, float]:
        """Every rule's degree into self.degrees; returns (best class index, its degree, the
        runner-up's degree; its ambiguity partner apart). A position-sensor class at level takes
        precedence over every other (equal residuals): it is ranked one above them."""
        # written out per rule (13 rules every sample); pinned by the decision tables of
        # tests/test_core_decision.py and the bit-identical regression (tests/test_regression.py)
        deg = self.degrees
        mus = self._mus
        mus_s = [memberships5(v, self.w) for v in self._zm] if fused else mus
        if detected:
            rules = self.rules
            mem_deg: list[float] | None = self._memory_degrees()
        else:
            rules = self._rules_undetected
            mem_deg = None
            for ci in self._zero_undetected:
                deg[ci] = 0.0
        level = self.level
        best = second = 0.0
        best_i = best_partner = -1
        for rule in rules:
            ci = rule.index
            d = current_degree(rule, mus, mus_s, fused, mu_eq) if rule.symmetric else 0.0
            if mem_deg is not None and not rule.is_position:
                if mem_deg[ci] > d:
                    d = mem_deg[ci]
            elif d > 1.0 - ff:
                d = 1.0 - ff
            deg[ci] = d
            if rule.is_position and d >= level:
                d += 1.0
            if d > best:
                if best_i != rule.partner or best_i < 0:
                    second = best
                best, best_i, best_partner = d, ci, rule.partner
            elif d > second and ci != best_partner:
                second = d
        if best > 1.0:
            best -= 1.0
            second = 0.0
        return best_i, best, second

    def _memory_degrees(self) -> list[float]:
        """Per class index the degree from the direction memories (-1: none): the short memory
        against the table, the long memory against the long table while only it holds a symptom,
        and the minimum of both once both hold one (docs/core.md, "Long window").

        A pure function of the memories' memberships and of which memories are in use, which
        change only on memory events (a new extreme, a direction seen): cached under the memory's
        version and the two flags, and recomputed only then (about 20 times per sample before,
        40 % of a step after a detection). The cache is not part of the state (pickle)."""
        mem = self.memory
        use_long, both_mem = self.use_long, self.both_mem
        key = (mem.version, use_long, both_mem)
        if key == self._mem_key:
            return self._mem_cache  # type: ignore[return-value]  # set together with _mem_key (below)
        out = [-1.0] * len(self.degrees)
        for rule in self.rules:
            if rule.is_position:
                continue
            ci = rule.index
            d_mem = -1.0
            if mem.any_seen and not use_long:
                # mem.mus: computed by the memory's first update, so not None once a direction is seen
                d_mem = memory_degree(rule.pos, rule.neg, rule.relaxed, rule.strong, mem.mus, mem.hit)  # type: ignore[arg-type]
            if use_long or both_mem:
                rL = self.rulesL.get(ci)
                if rL is not None:
                    dl = memory_degree(rL.pos, rL.neg, rL.relaxed, rL.strong, mem.musL, mem.hitL)
                    if d_mem < 0.0 or dl < d_mem:
                        d_mem = dl
            out[ci] = d_mem
        self._mem_key, self._mem_cache = key, out
        return out

    # the cache of _memory_degrees is derived data: not pickled, rebuilt on first use
    _mem_key: tuple[int, bool, bool] | None = None
    _mem_cache: list[float] | None = None

    def __getstate__(self) -> dict[str, object]:
        state = self.__dict__.copy()
        state.pop("_mem_key", None)
        state.pop("_mem_cache", None)
        return state

    def _decide(self, direct_class: str | None, detected: bool, best_i: int, best: float, second: float) -> None:
        mem = self.memory
        both = (mem.seenL[0] and mem.seenL[1]) if self.use_long else (mem.seen[0] and mem.seen[1])
        code, latched, self.candidate, self.cand_n = decide(
            self.latched,
            None if direct_class is None else _CODES[INDEX[direct_class]],
            detected,
            best_i,
            best,
            second,
            self.jump,
            both,
            self.use_long,
            self.candidate,
            self.cand_n,
            _CODES,
            self._position,
            self.level,
            self.level_alone,
            self.margin,
            self.dwell,
            self.tie_dwell,
            self.latch,
            self._tie_break,
            self.valid,
        )
        if code is not None:
            self.fault_class = code
            self.latched = latched

    def _tie_break(self) -> tuple[int, bool]:
        """Among the classes with degree >= level, the best mean fit over both directions, if it
        leads the runner-up's fit by margin / 3. Returns (class index, decided). With the long
        window's memory in use (both memories), the fits of the two memories (each against its
        table) are added."""
        deg = self.degrees
        mem = self.memory
        both = self.both_mem
        fits = []
        for rule in self.rules:
            ci = rule.index
            if rule.is_position or deg[ci] < self.level:
                continue
            # the short memory's fit counts always (below threshold it still tells '0' from a weak
            # entry: a p_A offset leaves r_3/r_4 normal where internal leakage raises them)
            # mem.mus is not None: the tie-break runs only with both directions seen (decide, rule 6)
            f, n = memory_fit(rule.pos, rule.neg, rule.relaxed, mem.mus, mem.hit)  # type: ignore[arg-type]
            rL = self.rulesL.get(ci) if both else None
            if rL is not None:  # f + a + b in this order (the sums of the fits are compared)
                hit = mem.hitL
                a, na = fit(rL.pos if hit[0] else rL.relaxed[0], mem.musL[0])
                b, nb = fit(rL.neg if hit[1] else rL.relaxed[1], mem.musL[1])
                f, n = f + a + b, n + na + nb
            fits.append((f / max(1, n), ci, rule.partner))
        if not fits:
            return -1, False
        fits.sort(reverse=True)
        f0, c0, p0 = fits[0]
        f1 = 0.0
        for f, c, _ in fits[1:]:
            if c != p0:
                f1 = f
                break
        return c0, f0 - f1 >= self.margin / 3.0
