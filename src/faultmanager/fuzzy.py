"""Fuzzy symptom evaluation and diagnosis (paper, section 3.2; Table 1).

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
of them in table order being reported. The position-sensor classes (equal
residuals) and invalid sensors are decided in the sample they appear: the
soft sensor must take over at once.

Long window (Params.W_long): its direction memory is read against its own derived table
(``long_table``): alone while the short memory holds no symptom (then both directions seen by the long
window and a lead of ``margin`` are required, no tie-break), and as the minimum of the two degrees per
class once both memories hold a symptom (see docs/core.md).
"""
from math import exp

from .classes import CLASSES, DIRECT_CLASSES, INDEX, PAPER_TABLE, POSITION_SENSOR_CLASSES, TABLE_CLASSES

N_RES = 5

#: the pair of classes the paper's Table 1 cannot separate (identical rows); either one counts
#: as an unambiguous diagnosis against the other (both degrees are reported)
AMBIGUOUS = frozenset({"supply_line_congestion", "internal_leakage"})

#: pattern entry -> index into the 5 memberships (dec, norm, inc, not dec, not inc)
_ENTRY_INDEX = {-1: 0, 0: 1, 1: 2, 0.5: 3, -0.5: 4}


def _compile(pattern):
    """A pattern (entries -1, 0, 1, +-0.5, None) as a tuple of (residual, membership index)."""
    out = []
    for i, e in enumerate(pattern):
        if e is None:
            continue
        out.append((i, _ENTRY_INDEX[float(e) if abs(e) == 0.5 else int(e)]))
    return tuple(out)


def _sig(x):
    if x > 50.0:
        return 1.0
    if x < -50.0:
        return 0.0
    return 1.0 / (1.0 + exp(-x))


def memberships(z, w):
    """(mu_dec, mu_norm, mu_inc) of a normalised residual z."""
    inc = _sig((z - 1.0) / w)
    dec = _sig((-z - 1.0) / w)
    norm = 1.0 - inc - dec
    return dec, (norm if norm > 0.0 else 0.0), inc


def memberships5(z, w):
    """(mu_dec, mu_norm, mu_inc, 1 - mu_dec, 1 - mu_inc): the memberships the entries use."""
    dec, norm, inc = memberships(z, w)
    return dec, norm, inc, 1.0 - dec, 1.0 - inc


def physics_table():
    """The direction-resolved table that the models of parity.py predict (see docs/core.md).

    Used when no derived table (harness/symptom_table.py) is available. Offsets follow
    from which model each sensor enters; process faults from the paper's row, split by
    the direction in which the faulty line carries flow.
    """
    t = {}
    # residual order r1..r5; pos: r1 A/P->A(p_P) r2 A/P->A(p_S) r3,r4,r5 B/B->T
    #                        neg: r1,r2,r5 A/A->T r3 B/P->B(p_P) r4 B/P->B(p_S)
    t["supply_line_congestion"] = {"pos": (-1, -1, 0, 0, 0), "neg": (0, 0, 1, 1, 0)}
    t["return_line_congestion"] = {"pos": (0, 0, -1, -1, -1), "neg": (1, 1, 0, 0, 1)}
    # internal leakage: its sign depends on sign(p_A - p_B), i.e. on the load; no rule without data
    t["internal_leakage"] = {"pos": (None,) * 5, "neg": (None,) * 5}
    t["p_A_offset_pos"] = {"pos": (1, 1, 0, 0, 0), "neg": (1, 1, 0, 0, 1)}
    t["p_A_offset_neg"] = {"pos": (-1, -1, 0, 0, 0), "neg": (-1, -1, 0, 0, -1)}
    t["p_B_offset_pos"] = {"pos": (0, 0, -1, -1, -1), "neg": (0, 0, -1, -1, 0)}
    t["p_B_offset_neg"] = {"pos": (0, 0, 1, 1, 1), "neg": (0, 0, 1, 1, 0)}
    t["p_P_offset_pos"] = {"pos": (-1, 0, 0, 0, 0), "neg": (0, 0, 1, 0, 0)}
    t["p_P_offset_neg"] = {"pos": (1, 0, 0, 0, 0), "neg": (0, 0, -1, 0, 0)}
    t["p_S_offset_pos"] = {"pos": (0, -1, 0, 0, 0), "neg": (0, 0, 0, 1, 0)}
    t["p_S_offset_neg"] = {"pos": (0, 1, 0, 0, 0), "neg": (0, 0, 0, -1, 0)}
    t["y_offset_pos"] = {"pos": (1, 1, 1, 1, 1), "neg": (1, 1, 1, 1, 1)}
    t["y_offset_neg"] = {"pos": (-1, -1, -1, -1, -1), "neg": (-1, -1, -1, -1, -1)}
    return t


def paper_table_undirected():
    """The paper's Table 1 as a direction-free table (the same row for both directions)."""
    return {c: {"pos": PAPER_TABLE[c], "neg": PAPER_TABLE[c]} for c in TABLE_CLASSES}


class Diagnoser:
    """Symptoms, fuzzy degrees of every class, and the diagnosis."""

    def __init__(self, thresholds, table, level=0.5, width=0.15, settle=50, latch=True, y_V_min=2e-5,
                 slopes=None, margin=0.3, dwell=25, spread=None, long=None, long_table=None, tie_dwell=None,
                 level_alone=None):
        # the long window (parity.py): None, or a dict with thresholds/slopes (thr_L = c0 + c1 D_L),
        # spread (s0, s1) and W_long (the direction must have lasted that long before a long
        # deflection enters the direction memory)
        self.long = None
        if long is not None:
            self.long = {"thr0": [float(t) for t in long["thresholds"]],
                         "thr1": [float(t) for t in long["slopes"]],
                         "spread": (float(long["spread"][0]), float(long["spread"][1])),
                         "W": int(long["W"])}
        self.thrL = list(self.long["thr0"]) if self.long else [1.0] * N_RES
        # the long window's own table (harness/symptom_table.py on r_L): the long direction memory is
        # read against it while the short window's memory holds no symptom (see step); None: unused
        self.long_patterns = long_table is not None and self.long is not None
        self.thr0 = [float(t) for t in thresholds]
        self.thr1 = [float(t) for t in slopes] if slopes is not None else [0.0] * N_RES
        self.thr = list(self.thr0)
        # bound of the residual spread max(r) - min(r) for the position-sensor rules: (s0, s1) of
        # s_thr = s0 + s1 D from fault-free data (commissioning); None: the old 2 max_i thr_i
        self.spread = (float(spread[0]), float(spread[1])) if spread is not None else None
        self.level = float(level)
        self.w = float(width)
        self.settle = int(settle)
        self.latch = bool(latch)
        self.y_V_min = float(y_V_min)
        self.margin = float(margin)
        self.dwell = int(dwell)
        self.tie_dwell = int(tie_dwell) if tie_dwell is not None else self.dwell
        self.level_alone = float(level_alone) if level_alone is not None else self.level
        self.candidate = -1         # class index that has been unambiguous ...
        self.cand_n = 0             # ... for this many consecutive samples
        self.rules = []     # (class index, pos pattern, neg pattern, symmetric, is_position, partner)
        self.strong = {}    # class index -> (strong entries pos, strong entries neg): the positive evidence
        self.relaxed = {}   # class index -> (pos, neg) with +/- relaxed to weak: a direction without symptom
        for name in TABLE_CLASSES:
            row = table.get(name)
            if row is None:
                continue
            pos = tuple(row["pos"])
            neg = tuple(row["neg"])
            if all(e is None for e in pos + neg):
                continue            # no evidence for this class: no rule
            partner = -1
            if name in AMBIGUOUS:
                partner = INDEX[next(iter(AMBIGUOUS - {name}))]
            self.rules.append((INDEX[name], _compile(pos), _compile(neg), pos == neg,
                               name in POSITION_SENSOR_CLASSES, partner))
            self.relaxed[INDEX[name]] = tuple(tuple((i, {0: 4, 2: 3}.get(j, j)) for i, j in _compile(row))
                                              for row in (pos, neg))
            self.strong[INDEX[name]] = tuple(tuple((i, j) for i, j in _compile(row) if j in (0, 2))
                                             for row in (pos, neg))
        # before a detection only the rules with one pattern for both directions can give a degree
        # above 0 (the others need the direction memory): the rest is skipped then (see step)
        self._rules_undetected = [rule for rule in self.rules if rule[3]]
        self._zero_undetected = [rule[0] for rule in self.rules if not rule[3]]
        # the long-window table compiled like the short one: class index -> (pos, neg), relaxed, strong
        self.patL, self.relaxedL, self.strongL = {}, {}, {}
        if self.long_patterns:
            for name in TABLE_CLASSES:
                row = long_table.get(name)
                if row is None or name in POSITION_SENSOR_CLASSES:
                    continue
                pos, neg = tuple(row["pos"]), tuple(row["neg"])
                if all(e is None for e in pos + neg):
                    continue
                ci = INDEX[name]
                self.patL[ci] = (_compile(pos), _compile(neg))
                self.relaxedL[ci] = tuple(tuple((i, {0: 4, 2: 3}.get(j, j)) for i, j in _compile(r))
                                          for r in (pos, neg))
                self.strongL[ci] = tuple(tuple((i, j) for i, j in _compile(r) if j in (0, 2)) for r in (pos, neg))
        self.n_classes = len(CLASSES)
        self.degrees = [0.0] * self.n_classes
        self.degrees[0] = 1.0
        self.symptoms = [0] * N_RES
        self.detected = False
        self.fault_class = 0
        self.latched = False
        self.run = 0
        self.mem = [[0.0] * N_RES, [0.0] * N_RES]    # extreme z per direction (0 pos, 1 neg), used
        self.memS = [[0.0] * N_RES, [0.0] * N_RES]   # ... of the short window
        self.memL = [[0.0] * N_RES, [0.0] * N_RES]   # ... of the long window (within one direction)
        self.seen = [False, False]
        self.seenL = [False, False]                  # directions whose long window lay wholly in them
        self._mem_musL = (None, None)
        self._hitL = [False, False]
        self.use_long = False       # this sample: the patterns were read from the long window alone
        self.both_mem = False       # ... from both windows (each against its table)
        self._mus = [[0.0, 1.0, 0.0, 1.0, 1.0] for _ in range(N_RES)]
        self._z = [0.0] * N_RES
        self._zL = [0.0] * N_RES
        self._zm = [0.0] * N_RES
        self._hit = [False, False]
        self._mem_mus = None
        self._r_prev = [0.0] * N_RES
        self.jump = False           # this sample: every residual stepped by more than its threshold
        # the classes diagnosed without the rules (Manager.step): invalid sensors, the spool sensor;
        # consecutive in CLASSES (tests/test_core_classes.py), zeroed every sample in one store
        lo = INDEX[DIRECT_CLASSES[0]]
        self._direct = slice(lo, lo + len(DIRECT_CLASSES))
        self._direct_zeros = [0.0] * len(DIRECT_CLASSES)

    @staticmethod
    def _rule(pattern, mus):
        d = 1.0
        for i, j in pattern:
            m = mus[i][j]
            if m < d:
                d = m
        return d

    @staticmethod
    def _fit(pattern, mus):
        """Mean fit of a pattern (tie-break): strong and '0' entries their membership, a weak
        entry half its 'not opposite' and half its 'same sign' membership, so a residual that
        stays normal fits a '0' better than a weak entry (a p_B offset leaves r_1/r_2 exactly
        normal where internal leakage would deflect them a little)."""
        if mus is None:         # a direction not seen (long window): no fit
            return 0.0, 0
        s = 0.0
        for i, j in pattern:
            m = mus[i]
            if j == 3:
                s += 0.5 * (m[3] + m[2])
            elif j == 4:
                s += 0.5 * (m[4] + m[0])
            else:
                s += m[j]
        return s, len(pattern)

    @staticmethod
    def _mem_degree(pos, neg, rl, st, mem_mus, hit):
        """Degree of a class from a direction memory: the rule of each seen direction (strong entries
        relaxed to weak where that direction raised no symptom), and some strong entry of a direction
        with a symptom met (positive evidence: weak and '0' entries alone diagnose nothing)."""
        # the two rules (Diagnoser._rule) written out: the minimum over both patterns' entries
        d = 1.0
        mm = mem_mus[0]
        if mm is not None:
            for i, j in (pos if hit[0] else rl[0]):
                m = mm[i][j]
                if m < d:
                    d = m
        mm = mem_mus[1]
        if mm is not None:
            for i, j in (neg if hit[1] else rl[1]):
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

    def _tie_break(self, mem_mus, use_long=False, both=False):
        """Among the classes with degree >= level, the best mean fit over both directions, if it
        leads the runner-up's fit by margin / 3. Returns (class index, decided). use_long: the
        long window's memory decides the degrees; use_long or both: the fits of the two memories
        (each against its table) are added."""
        deg = self.degrees
        fits = []
        for ci, pos, neg, symmetric, is_pos, partner in self.rules:
            if is_pos or deg[ci] < self.level:
                continue
            # the short memory's fit counts always (below threshold it still tells '0' from a weak
            # entry: a p_A offset leaves r_3/r_4 normal where internal leakage raises them)
            f, n = 0.0, 0
            if True:
                rl = self.relaxed[ci]
                hit = self._hit
                a, na = self._fit(pos if hit[0] else rl[0], mem_mus[0])
                b, nb = self._fit(neg if hit[1] else rl[1], mem_mus[1])
                f, n = a + b, na + nb
            if (use_long or both) and ci in self.patL:
                pl = self.patL[ci]
                rl = self.relaxedL[ci]
                hit = self._hitL
                mm = self._mem_musL
                a, na = self._fit(pl[0] if hit[0] else rl[0], mm[0])
                b, nb = self._fit(pl[1] if hit[1] else rl[1], mm[1])
                f, n = f + a + b, n + na + nb
            elif use_long:
                continue
            fits.append((f / max(1, n), ci, partner))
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

    def step(self, r, y_V, direct_class=None, D=0.0, rL=None, DL=0.0):
        """One sample: residuals r, spool travel y_V, a class diagnosed without the rules (an
        invalid sensor, the spool sensor's own residual; None: none),
        and D, the distance travelled in the residual window (adaptive thresholds); rL, DL: the
        long window's residuals and travel (None: not evaluated this sample)."""
        thr = self.thr
        a0, a1, a2, a3, a4 = self.thr0
        b0, b1, b2, b3, b4 = self.thr1
        thr[:] = (a0 + b0 * D, a1 + b1 * D, a2 + b2 * D, a3 + b3 * D, a4 + b4 * D)
        # one-sample jump of all five residuals, same sign, each beyond its threshold: the signature
        # of a step of y (an offset shows its whole size within one sample; a process fault or a
        # pressure offset builds up over the window at the rate of the flow error)
        rp = self._r_prev
        j0 = r[0] - rp[0]
        jump = abs(j0) > thr[0]
        if jump:
            for i in range(1, N_RES):
                ji = r[i] - rp[i]
                if (ji > 0.0) != (j0 > 0.0) or abs(ji) <= thr[i]:
                    jump = False
                    break
        self.jump = jump
        rp[:] = r
        # direction of the spool, and how long it has kept it
        run = self.run
        if y_V > self.y_V_min:
            run = run + 1 if run > 0 else 1
        elif y_V < -self.y_V_min:
            run = run - 1 if run < 0 else -1
        else:
            run = 0
        self.run = run
        # the long window: normalised deflections z_L,i = r_L,i / thr_L,i; a residual's symptom is
        # the stronger of its two normalised deflections, the long one only while the spool has kept
        # its direction for the whole long window (otherwise it mixes both directions' patterns; on
        # a busy trajectory the short window sees enough flow anyway)
        lg = self.long
        zL = None
        if lg is not None and rL is not None:
            a0, a1, a2, a3, a4 = lg["thr0"]
            b0, b1, b2, b3, b4 = lg["thr1"]
            thrL = self.thrL
            thrL[:] = t = (a0 + b0 * DL, a1 + b1 * DL, a2 + b2 * DL, a3 + b3 * DL, a4 + b4 * DL)
            zL = self._zL
            zL[:] = (rL[0] / t[0], rL[1] / t[1], rL[2] / t[2], rL[3] / t[3], rL[4] / t[4])
            W_long = lg["W"]
            one_dir = run >= W_long or -run >= W_long
        iw = 1.0 / self.w
        mus = self._mus
        sym = self.symptoms
        any_sym = False
        ff = 1.0
        z = self._z
        zm = self._zm
        fused = False
        for i in range(N_RES):
            zi = r[i] / thr[i]
            zm[i] = zi
            if zL is not None:
                zl = zL[i]
                if one_dir and abs(zl) > abs(zi):
                    zi = zl
                    fused = True
            z[i] = zi
            a = (zi - 1.0) * iw
            inc = 1.0 if a > 50.0 else (0.0 if a < -50.0 else 1.0 / (1.0 + exp(-a)))
            a = (-zi - 1.0) * iw
            dec = 1.0 if a > 50.0 else (0.0 if a < -50.0 else 1.0 / (1.0 + exp(-a)))
            norm = 1.0 - inc - dec
            if norm < 0.0:
                norm = 0.0
            m = mus[i]
            m[0] = dec
            m[1] = norm
            m[2] = inc
            m[3] = 1.0 - dec
            m[4] = 1.0 - inc
            if norm < ff:
                ff = norm
            if zi > 1.0:
                sym[i] = 1
                any_sym = True
            elif zi < -1.0:
                sym[i] = -1
                any_sym = True
            else:
                sym[i] = 0
        detected_now = any_sym or direct_class is not None
        if self.latch:
            detected = self.detected or detected_now
        else:
            detected = detected_now
            if not detected_now and (self.seen[0] or self.seen[1]):
                self.mem = [[0.0] * N_RES, [0.0] * N_RES]
                self.memS = [[0.0] * N_RES, [0.0] * N_RES]
                self.memL = [[0.0] * N_RES, [0.0] * N_RES]
                self.seen = [False, False]
                self.seenL = [False, False]
                self._mem_musL = (None, None)
                self._hitL = [False, False]
                self._mem_mus = None
        self.detected = detected
        deg = self.degrees
        deg[0] = ff
        mem_mus = (None, None)
        hit = self._hit
        if detected:
            direction = 0 if run >= self.settle else (1 if -run >= self.settle else -1)
            changed = self._mem_mus is None
            if direction >= 0:
                # the direction memory holds the short window's extremes and, beside them, the long
                # window's (only while it lies wholly in this direction). Each is read against its own
                # table: the long window's pattern differs (e.g. a p_A offset enters the chamber-B
                # models through the leakage term, 8 x more over W_long: read against the short table,
                # p_A - 1 % became p_P + on the smoke trajectory)
                mem = self.memS[direction]
                for i in range(N_RES):
                    if abs(zm[i]) > abs(mem[i]):
                        mem[i] = zm[i]
                        changed = True
                if zL is not None and one_dir:
                    mem = self.memL[direction]
                    changedL = not self.seenL[direction]
                    self.seenL[direction] = True
                    for i in range(N_RES):
                        if abs(zL[i]) > abs(mem[i]):
                            mem[i] = zL[i]
                            changedL = True
                    if changedL and self.long_patterns:
                        w = self.w
                        self._mem_musL = tuple([memberships5(v, w) for v in self.memL[dd]] if self.seenL[dd]
                                               else None for dd in (0, 1))
                        self._hitL = [self.seenL[dd] and max(abs(v) for v in self.memL[dd]) > 1.0
                                      for dd in (0, 1)]
                if not self.seen[direction]:
                    self.seen[direction] = True
                    changed = True
                if changed:
                    self.mem[direction] = self.memS[direction][:]
            if changed:         # the memberships of the memory change only with the memory
                w = self.w
                self._mem_mus = tuple([memberships5(v, w) for v in self.mem[dd]] if self.seen[dd] else None
                                      for dd in (0, 1))
                # a seen direction in which no residual has crossed its threshold shows the fault
                # too weakly for its strong entries: they count as weak there (as in the derivation
                # of the table, harness/symptom_table.py, whose strong entries hold where the
                # direction raised a symptom)
                self._hit = [self.seen[dd] and max(abs(v) for v in self.mem[dd]) > 1.0 for dd in (0, 1)]
            mem_mus = self._mem_mus
            hit = self._hit
        # the long window's memory against the long table: alone while the short memory holds no
        # symptom (a fault the short window does not see: small offsets on slow trajectories); beside
        # the short one (a class must fit both) once both memories hold a symptom
        long_hit = detected and self.long_patterns and (self._hitL[0] or self._hitL[1])
        short_hit = hit[0] or hit[1]
        use_long = long_hit and not short_hit
        both_mem = long_hit and short_hit
        self.use_long = use_long
        self.both_mem = both_mem
        mem_musL = self._mem_musL
        hitL = self._hitL
        # equality of the residuals (for the position-sensor rules): their spread against its
        # fault-free bound (a y fault leaves the spread alone, a process or pressure fault moves the
        # chamber-A and chamber-B models apart)
        sp = self.spread
        smax = (sp[0] + sp[1] * D) if sp is not None else 2.0 * max(max(thr), 0.0)
        a = (1.0 - (max(r) - min(r)) / smax) * iw
        if zL is not None:      # and the long window's spread against its own bound
            sp = lg["spread"]
            aL = (1.0 - (max(rL) - min(rL)) / (sp[0] + sp[1] * DL)) * iw
            if aL < a:
                a = aL
        mu_eq = 1.0 if a > 50.0 else (0.0 if a < -50.0 else 1.0 / (1.0 + exp(-a)))
        mus_s = [memberships5(v, self.w) for v in zm] if fused else mus
        best = 0.0
        best_i = -1
        best_partner = -1
        second = 0.0
        mem_degree = self._mem_degree
        relaxed = self.relaxed
        strong = self.strong
        level = self.level
        any_seen = self.seen[0] or self.seen[1]
        if detected:
            rules = self.rules
        else:
            rules = self._rules_undetected
            for ci in self._zero_undetected:
                deg[ci] = 0.0
        for ci, pos, neg, symmetric, is_pos, partner in rules:
            d = 0.0
            if symmetric:
                # the position-sensor rules on the short window only (a long-window '+++++' of a
                # small leakage must not switch y_C: leakage 0.1 did on the 126-run sample)
                mm = mus_s if (is_pos and fused) else mus
                d = 1.0             # rule(pos, mm), written out
                for i, j in pos:
                    m = mm[i][j]
                    if m < d:
                        d = m
                if is_pos:
                    if mu_eq < d:
                        d = mu_eq
                elif 1.0 - mu_eq < d and len(pos) == N_RES and all(j in (0, 2) for _, j in pos):
                    d = 1.0 - mu_eq     # five equal residuals are the position sensor's signature
            if detected and not is_pos:
                d_mem = -1.0
                if any_seen and not use_long:
                    d_mem = mem_degree(pos, neg, relaxed[ci], strong[ci], mem_mus, hit)
                if (use_long or both_mem) and ci in self.patL:
                    pl = self.patL[ci]
                    dl = self._mem_degree(pl[0], pl[1], self.relaxedL[ci], self.strongL[ci], mem_musL, hitL)
                    if d_mem < 0.0 or dl < d_mem:
                        d_mem = dl
                if d_mem > d:
                    d = d_mem
            elif d > 1.0 - ff:
                d = 1.0 - ff
            deg[ci] = d
            if is_pos and d >= level:
                d += 1.0                # position-sensor faults take precedence (equal residuals)
            if d > best:
                if best_i != partner or best_i < 0:
                    second = best
                best, best_i, best_partner = d, ci, partner
            elif d > second and ci != best_partner:
                second = d
        # the classes diagnosed without the rules
        deg[self._direct] = self._direct_zeros
        if direct_class is not None:
            deg[INDEX[direct_class]] = 1.0
        if best > 1.0:
            best -= 1.0
            second = 0.0
        deg[-1] = (1.0 - best) if detected and direct_class is None else 0.0
        # decision
        if self.latched:
            return
        if direct_class is not None:
            self.fault_class = CLASSES[INDEX[direct_class]][0]
            self.latched = self.latch
            return
        if not detected:
            self.fault_class = 0
            return
        if best_i >= 0 and CLASSES[best_i][1] in POSITION_SENSOR_CLASSES and best >= self.level \
                and second == 0.0 and jump:
            # equal residuals that stepped together: a step of y, at once. Without the step (drift,
            # stuck, gain building up) the class must stay unambiguous for dwell samples like any
            # other: a process fault that raised all five residuals spreads them apart meanwhile
            self.fault_class = CLASSES[best_i][0]
            self.latched = self.latch
            return
        both = (self.seenL[0] and self.seenL[1]) if use_long else (self.seen[0] and self.seen[1])
        if use_long:
            # the long memory alone: both directions seen by the long window and a lead of margin over
            # the runner-up, no tie-break (its deflections sit near the threshold when only it sees
            # the fault: on smoke, p_A - 1 % read p_P + from a long r_2 at 0.98 of its threshold
            # against r_1 at 1.01; a supply congestion read p_P + from a long r_4 at 0.9 while the
            # other direction was not seen yet)
            clear = best >= self.level and both and best - second >= self.margin
        else:
            clear = best >= self.level and (second < self.level or (both and best - second >= self.margin))
        dwell = self.dwell
        if not clear and best >= self.level and both and not use_long:
            # both directions seen and still two classes within the margin: the one whose pattern
            # explains the memorised residuals more specifically (see _fit). Weaker evidence, so it
            # must hold longer: a direction seen for the first time may still be deflecting (a p_A
            # offset - 2 % on multisine read as supply congestion while r_1/r_2 retracting had
            # reached only half of their final deflection)
            best_i, clear = self._tie_break(mem_mus, use_long, both_mem)
            dwell = self.tie_dwell
        elif not clear and both and best >= self.level_alone and best - second >= self.margin:
            # a fault near the detection limit: its strong entries sit at their thresholds, so its
            # degree stays near or below level, while every other class is contradicted by a
            # crossed threshold (degree <= best - margin). The only consistent explanation under the
            # single-fault assumption, taken after the longer dwell (position-sensor classes never
            # get here: they need equal residuals at level, see above)
            clear = CLASSES[best_i][1] not in POSITION_SENSOR_CLASSES
            dwell = self.tie_dwell
        if clear:
            if best_i == self.candidate:
                self.cand_n += 1
            else:
                self.candidate = best_i
                self.cand_n = 1
        else:
            self.candidate = -1
            self.cand_n = 0
        if clear and self.cand_n >= dwell:
            self.fault_class = CLASSES[best_i][0]
            self.latched = self.latch
        else:
            self.fault_class = 99
