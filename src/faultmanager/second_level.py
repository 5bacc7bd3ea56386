"""The second-level diagnosis: a sensor fault after the switch to the soft sensor (beyond the paper).

Once y has failed, the five parity models can only be compared with each other. Per
spool direction they are three distinct flow balances (:mod:`.velocity_models`): the
chamber fed by the supply edge, once with p_P and once with p_S (ext: r_1, r_2; ret: r_3,
r_4), and the other chamber through its tank edge (ext: r_3 = r_4 = r_5 models; ret: r_1 =
r_2 = r_5). A second fault makes them disagree in a pattern, as Table 1 does for the first.
The residuals, each a sum over the last ``W`` samples of the corrected increments dyhat_i':

* r_PS, supply sensors: the p_P model minus the p_S model of the fed chamber
  (ext: dyhat_1 - dyhat_2; ret: dyhat_3 - dyhat_4). Only p_P and p_S enter (p_A or p_B
  enter both terms alike);
* r_AB, chambers: chamber A minus chamber B (ext: (dyhat_1 + dyhat_2)/2 - (dyhat_3 + dyhat_4 +
  dyhat_5)/3; ret: (dyhat_1 + dyhat_2 + dyhat_5)/3 - (dyhat_3 + dyhat_4)/2). p_A and p_B enter,
  p_P and p_S through the fed chamber's mean, half as much;
* r_F, the force balance (:mod:`.force`): p_A and p_B with opposite signs.

Each is normalised by its threshold (r_PS, r_AB: c0 + c1 D with D the fused model's travel in
the window; r_F: c0 + c1 |v|), fuzzified like the first level (:func:`.symptoms.memberships5`),
the most deflected value of each memorised per direction since the detection (the direction
kept for ``W`` samples), and the rows of the second-level table (derived by injection,
``servoaxis symptom-table --second-level``, data/second_level.json; the physics default
:data:`PHYSICS_TABLE`) read as min-rules. The spool sensor needs none of this: its own residual
(:mod:`.spool`, the valve command u) diagnoses y_V offsets directly, and a reading that is
non-finite or impossible (:mod:`.plausibility`) or frozen at one value (:class:`FrozenTest`: a
sensor with noise never repeats its reading 20 times) is ``<sensor>_invalid`` at once.

Decision (:func:`decide`, a pure function): a direct class at once; else, while a symptom is
present, ``unknown`` (99) until one class is at ``level`` with every other below it, or leads
by ``margin``, for ``dwell`` samples; then it is latched (one second fault). r_F cannot tell
a load change from an offset of p_A or p_B: a p_A or p_B class counts only once the flow
balances confirm the offset r_F implies (:func:`confirmed`, :mod:`.load_change`), and a
detection they contradict for both chambers while r_PS and r_AB stay normal is withdrawn
as a load change (the force balance then relearns). Once one has been (the axis's load is
known to change), a force change that only r_F shows is reported as no fault while the flows
test it (:func:`reported`).
"""

import json
import os
from collections.abc import Mapping, Sequence
from operator import eq

from .classes import CODE
from .decision import count_candidate, is_clear
from .load_change import CONFIRMED, CONTRADICTED, OffsetTest
from .params import DATA_DIR
from .sums import plain_sum
from .symptoms import direction_of, memberships5, spool_run

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from typing import Any

#: the memberships (memberships5) of one direction's memorised residuals
Mus5 = list[tuple[float, float, float, float, float]]
#: per class code: the (residual, membership index) pattern of each direction (ext, ret)
Rules = dict[int, tuple[tuple[tuple[int, int], ...], ...]]

RESIDUALS = ("r_PS", "r_AB", "r_F")
N_Q = len(RESIDUALS)
#: sensors the second level diagnoses, with their index in Plausibility's order (classes.SENSORS)
SENSORS2 = (("p_S", 0), ("p_P", 1), ("p_A", 2), ("p_B", 3), ("T_P", 4), ("y_V", 5))
#: classes of the second-level table (offsets of the four pressure sensors)
TABLE2_CLASSES = tuple(f"{s}_offset_{sg}" for s in ("p_A", "p_B", "p_P", "p_S") for sg in ("pos", "neg"))
UNKNOWN = 99

#: what the models predict (module docstring), per class and direction (pos: y_V > 0, neg: y_V < 0),
#: entries over (r_PS, r_AB, r_F) as the first level's (+-1, 0, +-0.5 weak, None not used)
PHYSICS_TABLE = {
    "p_S_offset_pos": {"pos": (-1, 0.5, 0), "neg": (1, 0.5, 0)},
    "p_S_offset_neg": {"pos": (1, -0.5, 0), "neg": (-1, -0.5, 0)},
    "p_P_offset_pos": {"pos": (1, 0.5, 0), "neg": (-1, 0.5, 0)},
    "p_P_offset_neg": {"pos": (-1, -0.5, 0), "neg": (1, -0.5, 0)},
    "p_A_offset_pos": {"pos": (0, -1, 1), "neg": (0, -1, 1)},
    "p_A_offset_neg": {"pos": (0, 1, -1), "neg": (0, 1, -1)},
    "p_B_offset_pos": {"pos": (0, -1, -1), "neg": (0, -1, -1)},
    "p_B_offset_neg": {"pos": (0, 1, 1), "neg": (0, 1, 1)},
}
_ENTRY = {-1: 0, 0: 1, 1: 2, 0.5: 3, -0.5: 4}  # membership index of memberships5 (DEC NORM INC ...)
#: thresholds (c0, c1) before they are derived: r_PS, r_AB [m, m/m of travel]; r_F [N, N/(m/s)]
DEFAULT_THRESHOLDS = {"r_PS": (1e-4, 0.01), "r_AB": (1.5e-4, 0.015), "r_F": (100.0, 300.0)}
DATA_FILE = DATA_DIR / "second_level.json"


def load(path: str | os.PathLike[str] = DATA_FILE) -> "dict[str, Any]":
    """{"thresholds", "table", ...} of a second-level data file (``servoaxis symptom-table
    --second-level``); the defaults (:data:`DEFAULT_THRESHOLDS`, :data:`PHYSICS_TABLE`) without one."""
    try:
        with open(path) as f:
            data = json.load(f)
    except FileNotFoundError:
        data = {}
    out: dict[str, Any] = {"thresholds": dict(DEFAULT_THRESHOLDS), "table": dict(PHYSICS_TABLE)}
    out.update({k: v for k, v in data.items() if k in ("thresholds", "table", "sigma")})
    return out


def pair_increments(dc: Sequence[float], d: int) -> tuple[float, float]:
    """(r_PS, r_AB) increments of one sample from the corrected increments ``dc`` of the five
    models; ``d``: 0 extending, 1 retracting, -1 at null (no comparison)."""
    if d == 0:
        return dc[0] - dc[1], 0.5 * (dc[0] + dc[1]) - (dc[2] + dc[3] + dc[4]) / 3.0
    if d == 1:
        return dc[2] - dc[3], (dc[0] + dc[1] + dc[4]) / 3.0 - 0.5 * (dc[2] + dc[3])
    return 0.0, 0.0


def faulty_sensor(code: int) -> str | None:
    """The sensor a second-level class blames (None for 0, 99 and classes of no sensor)."""
    name = _NAME.get(code, "")
    for s, _ in SENSORS2:
        if name.startswith(s + "_"):
            return s
    return None


_NAME = {c: n for n, c in CODE.items()}


def is_offset(code: int) -> bool:
    """Whether a second-level class is an offset of its sensor (``<sensor>_offset_pos/neg``)."""
    return "_offset_" in _NAME.get(code, "")


def direct_class(invalid: Sequence[bool], frozen: Sequence[bool], symptom_V: int) -> int | None:
    """The class decided without the table: an invalid or frozen reading of p_S, p_P, p_A, p_B,
    T_P or y_V (in that order; ``<sensor>_invalid``), else the spool residual's symptom
    (``y_V_offset_pos/neg``); None."""
    if any(frozen) or any(invalid[: len(SENSORS2)]):  # (SENSORS2's indices are 0 ... 5, in order)
        for s, i in SENSORS2:
            if invalid[i] or frozen[i]:
                return CODE[s + "_invalid"]
    if symptom_V:
        return CODE["y_V_offset_pos"] if symptom_V > 0 else CODE["y_V_offset_neg"]
    return None


def compile_rows(table: "Mapping[str, Any]") -> Rules:
    """{class code: (pattern ext, pattern ret)} with patterns as ((residual, membership index), ...)."""
    rules: Rules = {}
    for name in TABLE2_CLASSES:
        row = table.get(name)
        if row is None:
            continue
        pats = tuple(
            tuple((i, _ENTRY[float(e) if abs(e) == 0.5 else int(e)]) for i, e in enumerate(row[k]) if e is not None)
            for k in ("pos", "neg")
        )
        rules[CODE[name]] = pats
    return rules


def degree(pats: tuple[tuple[tuple[int, int], ...], ...], mus: Sequence[Mus5 | None]) -> float:
    """Min-rule over the directions seen (``mus[d]``: memberships of the memorised values, or None)."""
    dg = 1.0
    seen = False
    for d in (0, 1):
        m = mus[d]
        if m is None:
            continue
        seen = True
        for i, j in pats[d]:
            if m[i][j] < dg:
                dg = m[i][j]
    return dg if seen else 0.0


def confirmed(code: int, verdicts: tuple[int, int]) -> bool:
    """Whether class ``code`` may be diagnosed: a p_A or p_B class only with its hypothesis
    confirmed by the flow balances (``verdicts``: p_A, p_B; :mod:`.load_change`), the others always."""
    s = faulty_sensor(code)
    if s == "p_A":
        return verdicts[0] == CONFIRMED
    if s == "p_B":
        return verdicts[1] == CONFIRMED
    return True


def reported(code: int, flows_deflected: bool, verdicts: tuple[int, int], load_varies: bool) -> int:
    """The class to report for the decision ``code``. On an axis whose load is known to change
    (``load_varies``: a detection was withdrawn as a load change since the switch), a detection
    whose only symptom so far is the force balance's (``flows_deflected`` false: r_PS and r_AB
    within their thresholds) and that the flow balances have not confirmed as an offset of p_A or
    p_B is a change of p_A A_A - p_B A_B under test, the pattern of a load change and of no sensor:
    0, not ``unknown``; the test runs on (the balance frozen, the sums kept). Under a load sine of
    1500 N such detections stood at ``unknown`` 5-6 s of every 10 (campaigns/second_fault_loads.toml)
    and the status told the machine to stop. On an axis whose load has not been seen to change, a
    force change is reported at once: a 1 % FS offset of p_A waits 0.2-1.3 s for the flows' word
    (the trapezoid's dwells: nothing flows), a load step there is rarer than an offset."""
    if load_varies and code == UNKNOWN and not flows_deflected and CONFIRMED not in verdicts:
        return 0
    return code


def held(detected: bool, since: int, n_hold: int) -> bool:
    """A detection holds while a symptom was present within the last ``n_hold`` samples
    (``since``: samples since the last one); a latched class holds for good (elsewhere)."""
    return detected and since < n_hold


def decide(
    latched: bool,
    direct: int | None,
    detected: bool,
    best: int,
    best_deg: float,
    second_deg: float,
    cand: int,
    cand_n: int,
    level: float,
    margin: float,
    dwell: int,
) -> tuple[int | None, bool, int, int]:
    """One sample's second-level decision. Returns (class code or None for "unchanged", latched,
    candidate, samples the candidate has been clear)."""
    if latched:
        return None, True, cand, cand_n
    if direct is not None:
        return direct, True, cand, cand_n
    if not detected:
        return 0, False, -1, 0
    # the first level's rules 5 and 8 (faultmanager.decision), with both directions counted as seen
    clear = is_clear(best_deg, second_deg, level, margin, True, False)
    if not clear:
        return UNKNOWN, False, -1, 0
    _, cand_n = count_candidate(clear, best, cand, cand_n)
    if cand_n >= dwell:
        return best, True, best, cand_n
    return UNKNOWN, False, best, cand_n


class FrozenTest:
    """Per sensor: how many consecutive readings repeated the previous one exactly (stuck)."""

    _counting = True  # some count may be non-zero (class default: states pickled before it existed)

    def __init__(self, n: int = 20, sensors: int = 6) -> None:
        if int(n) < 1:
            raise ValueError("n must be >= 1: a reading that never repeated is not frozen")
        self.n = int(n)
        self.last: list[float | None] = [None] * sensors
        self.count = [0] * sensors
        self.frozen = [False] * sensors

    def update(self, values: Sequence[float]) -> list[bool]:
        last, count, frozen, n = self.last, self.count, self.frozen, self.n
        m = len(last)
        if True not in map(eq, values, last):  # the usual sample, no reading repeated: in bulk
            last[:] = values[:m]
            if self._counting:
                count[:] = [0] * m
                frozen[:] = [False] * m
                self._counting = False
            return frozen
        self._counting = True
        for i in range(m):
            v = values[i]
            if v == last[i]:  # (last[i] holds an equal value: no store)
                c = count[i] = count[i] + 1
                frozen[i] = c >= n
            else:
                last[i] = v
                count[i] = 0
                frozen[i] = False
        return frozen


class SecondLevel:
    """Residuals, symptoms, memory and decision of the second level (module docstring)."""

    flows_deflected = False  # (class defaults: states pickled before they existed)
    load_varies = False

    def __init__(
        self,
        thresholds: "Mapping[str, Sequence[float]]",
        table: "Mapping[str, Any]",
        W: int = 50,
        level: float = 0.5,
        width: float = 0.15,
        margin: float = 0.3,
        dwell: int = 20,
    ) -> None:
        self.W = int(W)
        th = thresholds
        self.c0 = [float(th["r_PS"][0]), float(th["r_AB"][0]), float(th["r_F"][0])]
        self.c1 = [float(th["r_PS"][1]), float(th["r_AB"][1]), float(th["r_F"][1])]
        self.rules = compile_rows(table)
        self.level, self.w, self.margin, self.dwell = float(level), float(width), float(margin), int(dwell)
        self.ring = [[0.0] * self.W for _ in range(3)]  # r_PS, r_AB increments; |fused increment|
        self.sums = [0.0, 0.0, 0.0]
        self.k = 0
        self.run = 0  # spool direction and how long it has lasted (+ ext, - ret)
        self.z = [0.0] * N_Q
        self.mem: list[list[float] | None] = [None, None]  # per direction: the most deflected z of each residual
        self.mus: list[Mus5 | None] = [None, None]
        self.frozen = FrozenTest()
        self.q_AB = 0.0  # this sample's r_AB increment
        self.test = OffsetTest(self.c0[1])  # p_A or p_B offset, or a load change (load_change)
        self.verdicts = (0, 0)
        self.load_change = False  # this sample withdrew a detection as a load change
        self.flows_deflected = False  # r_PS or r_AB deflected since the detection began (reported)
        self.load_varies = False  # a detection was withdrawn as a load change since the switch
        self.detected = False
        self.since = 10**9  # samples since the last symptom
        self.n_detected = 0  # samples since the detection began
        self.latched = False
        self.fault_class = 0
        self.cand = -1
        self.cand_n = 0

    def residuals(self, dc: Sequence[float], d_fused: float, d: int, r_F: float, v: float) -> list[float]:
        """Window sums of this sample; returns the normalised residuals z (list of N_Q)."""
        W = self.W
        j = self.k % W
        self.k += 1
        qps, qab = pair_increments(dc, d)
        self.q_AB = qab
        trav = d_fused if d_fused >= 0.0 else -d_fused
        s = self.sums
        ring_PS, ring_AB, ring_D = self.ring
        s[0] += qps - ring_PS[j]
        ring_PS[j] = qps
        s[1] += qab - ring_AB[j]
        ring_AB[j] = qab
        s[2] += trav - ring_D[j]
        ring_D[j] = trav
        if j == W - 1:  # fresh sums once per turn: no round-off drift
            for c in range(3):
                s[c] = plain_sum(self.ring[c])
        D = s[2]
        z = self.z
        z[0] = s[0] / (self.c0[0] + self.c1[0] * D)
        z[1] = s[1] / (self.c0[1] + self.c1[1] * D)
        z[2] = r_F / (self.c0[2] + self.c1[2] * (v if v >= 0.0 else -v))
        return z

    def step(
        self,
        dc: Sequence[float],
        d_fused: float,
        y_V: float,
        r_F: float,
        v: float,
        armed: bool,
        invalid: Sequence[bool],
        values: Sequence[float],
        symptom_V: int,
        valid: bool = True,
        hyp: tuple[float, float] | None = None,
        compare: bool = True,
    ) -> int:
        """One sample after the switch; returns the second-level class (0, 99 or a code).
        ``armed``: any diagnosis at all; ``valid``: the models may raise a symptom (the first
        level's model is valid, Manager.model_valid, and clear of the stops, after_switch); else
        only the direct classes (invalid, frozen, spool) are diagnosed.
        ``hyp``: the r_AB increments an offset of p_A and of p_B of the force balance's size
        predict (:mod:`.load_change`); with it a p_A or p_B class latches only once the flow
        balances confirm it, and a detection both contradict while r_PS and r_AB stay normal is
        withdrawn as a load change (``load_change`` true for that sample). None: no test.
        ``compare``: the models' corrections have data at this spool position; where not, their
        differences are no evidence: out of r_PS's and r_AB's windows, read as zero, not tested."""
        d = (0 if y_V > 0.0 else (1 if y_V < 0.0 else -1)) if compare else -1
        z = self.residuals(dc, d_fused, d, r_F, v)
        if not compare:
            z[0] = z[1] = 0.0
        frozen = self.frozen.update(values)
        direct = direct_class(invalid, frozen, symptom_V) if armed else None
        self._symptoms(z, armed and valid, direct is not None)
        self.run = spool_run(self.run, y_V, 0.0)  # the spool's direction, no dead band
        best, best_deg, second_deg = -1, 0.0, 0.0
        self.load_change = False
        if self.detected and not self.latched and direct is None:
            self._memorise(z)
            best, best_deg, second_deg = self._best()
            if hyp is not None:
                if self._offset_test(hyp, d_fused, compare):
                    return self.fault_class  # a load change, withdrawn
                if not confirmed(best, self.verdicts):
                    best_deg = 0.0  # not yet a diagnosis: unknown while the detection lasts
        code, self.latched, self.cand, self.cand_n = decide(
            self.latched,
            direct,
            self.detected,
            best,
            best_deg,
            second_deg,
            self.cand,
            self.cand_n,
            self.level,
            self.margin,
            self.dwell,
        )
        if code is not None:
            self.fault_class = reported(code, self.flows_deflected, self.verdicts, self.load_varies)
        return self.fault_class

    def _symptoms(self, z: Sequence[float], models: bool, direct: bool) -> None:
        """This sample's symptoms into the detection (``models``: the models may raise one,
        ``direct``: a direct class); whether r_PS or r_AB was among them (:func:`reported`)."""
        flows = abs(z[0]) > 1.0 or abs(z[1]) > 1.0
        any_sym = models and (flows or abs(z[2]) > 1.0)
        self._detection(any_sym or direct)
        if any_sym and flows:
            self.flows_deflected = True

    def _detection(self, now: bool) -> None:
        """Detected while a symptom was present within the last W samples (or a class is latched);
        a detection that clears without a diagnosis forgets its memory."""
        self.since = 0 if now else self.since + 1
        was = self.detected
        self.detected = self.latched or held(True, self.since, self.W)
        self.n_detected = self.n_detected + 1 if self.detected else 0
        if was and not self.detected:
            self._forget()

    def _forget(self) -> None:
        self.flows_deflected = False
        self.mem = [None, None]
        self.mus = [None, None]
        self.test.reset()
        self.verdicts = (0, 0)

    def _offset_test(self, hyp: tuple[float, float], d_fused: float, compare: bool) -> bool:
        """This sample into the load-change test (:mod:`.load_change`), its verdicts; True when the
        detection was withdrawn as a load change."""
        if compare:
            self.test.add(self.q_AB, hyp[0], hyp[1], d_fused if d_fused >= 0.0 else -d_fused)
        self.verdicts = self.test.verdicts()
        if self.verdicts == (CONTRADICTED, CONTRADICTED) and self._only_F():
            self._withdraw()
            return True
        return False

    def _only_F(self) -> bool:
        """Only the force balance's residual is deflected in the memory (r_PS, r_AB within +-1)."""
        return all(m is None or (abs(m[0]) <= 1.0 and abs(m[1]) <= 1.0) for m in self.mem)

    def _withdraw(self) -> None:
        """The detection was a load change: no symptom, no memory (the balance relearns, AfterSwitch)."""
        self._forget()
        self.detected = False
        self.since = 10**9
        self.n_detected = 0
        self.cand, self.cand_n = -1, 0
        self.fault_class = 0
        self.load_change = True
        self.load_varies = True

    def _memorise(self, z: Sequence[float]) -> None:
        d = direction_of(self.run, self.W)
        if d < 0:
            return
        mem = self.mem[d]
        if mem is None:
            mem = self.mem[d] = [0.0] * N_Q
        changed = self.mus[d] is None
        for i in range(N_Q):
            if abs(z[i]) > abs(mem[i]):
                mem[i] = z[i]
                changed = True
        if changed:
            self.mus[d] = [memberships5(x, self.w) for x in mem]

    def _best(self) -> tuple[int, float, float]:
        best, b, second = -1, 0.0, 0.0
        for code, pats in self.rules.items():
            dg = degree(pats, self.mus)
            if dg > b:
                best, b, second = code, dg, b
            elif dg > second:
                second = dg
        return best, b, second


#: the second level's data: the packaged file, read when the core is imported (the FMU's resources
#: exist then)
DATA = load()
