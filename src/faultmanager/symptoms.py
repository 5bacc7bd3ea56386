"""From residuals to symptoms: adaptive thresholds, fuzzification, the fusion of the two windows.

Each residual is normalised by its threshold, ``z_i = r_i / thr_i``, with the
adaptive threshold (docs/core.md, "Thresholds")

    thr_i = c0_i + c1_i D                                        (D: model travel in the window)

and fuzzified into the classes of the paper's section 3.2 with smooth
(logistic) membership functions of width ``w``:

    mu_inc(z) = 1 / (1 + exp(-(z - 1)/w)),   mu_dec(z) = mu_inc(-z),
    mu_norm(z) = max(0, 1 - mu_inc(z) - mu_dec(z))

(0.5 exactly at the threshold). The table entries also use the *weak*
memberships "not decreased" ``1 - mu_dec`` and "not increased" ``1 - mu_inc``,
so every residual carries five memberships, in the order of :data:`DEC` ...
:data:`NOT_INC`.

Window fusion (docs/core.md, "Long window"): a residual's symptom is the
stronger of its two normalised deflections, the long window's only while the
spool has kept its direction for the whole long window (otherwise it mixes
both directions' patterns).

Everything here is a pure function of its arguments; the ones that fill
lists do so in place (the diagnoser's preallocated lists, no allocation per
sample).
"""

from collections import deque
from collections.abc import Sequence
from math import exp

from .envelope import at_end

N_RES = 5

#: indices of the five memberships of a residual (the table entries -1, 0, +1, +0.5, -0.5)
DEC, NORM, INC, NOT_DEC, NOT_INC = range(5)


def _sig(x: float) -> float:
    if x > 50.0:
        return 1.0
    if x < -50.0:
        return 0.0
    return 1.0 / (1.0 + exp(-x))


def memberships(z: float, w: float) -> tuple[float, float, float]:
    """(mu_dec, mu_norm, mu_inc) of a normalised residual z."""
    inc = _sig((z - 1.0) / w)
    dec = _sig((-z - 1.0) / w)
    norm = 1.0 - inc - dec
    return dec, (norm if norm > 0.0 else 0.0), inc


def memberships5(z: float, w: float) -> tuple[float, float, float, float, float]:
    """(mu_dec, mu_norm, mu_inc, 1 - mu_dec, 1 - mu_inc): the memberships the entries use."""
    dec, norm, inc = memberships(z, w)
    return dec, norm, inc, 1.0 - dec, 1.0 - inc


def adaptive_thresholds(out: list[float], c0: list[float], c1: list[float], D: float) -> list[float]:
    """thr_i = c0_i + c1_i D for the five residuals, written into ``out`` (returned)."""
    a0, a1, a2, a3, a4 = c0
    b0, b1, b2, b3, b4 = c1
    out[:] = (a0 + b0 * D, a1 + b1 * D, a2 + b2 * D, a3 + b3 * D, a4 + b4 * D)
    return out


def all_stepped(r: list[float], r_prev: list[float], thr: list[float]) -> bool:
    """The signature of a step of y (docs/core.md, "Position sensor"): every residual jumped
    within one sample by more than its threshold, all with the same sign and by the same
    amount within that threshold. An offset of y shows its whole size in one sample, and
    the same size in all five (each residual is a model's position minus y); a process
    fault or a pressure offset builds up over the window at the rate of its flow error.
    The same amount matters where the model cannot vouch for the residuals: cavitating
    chambers (p near vacuum after a pulling load lets go) make them jump together by
    unrelated amounts (6.5 mm in r_1, 0.24 mm in r_5 in one sample of the envelope
    campaign's load steps), which is no step of y."""
    j0 = r[0] - r_prev[0]
    if not abs(j0) > thr[0]:
        return False
    for i in range(1, N_RES):
        ji = r[i] - r_prev[i]
        if (ji > 0.0) != (j0 > 0.0) or abs(ji) <= thr[i] or abs(ji - j0) > thr[i]:
            return False
    return True


def chambers_vouch(samples_physical: int, W: int) -> bool:
    """Whether the step test of y may run this sample: both chambers at or above the fit's lowest
    pressure for more than the window's W samples.

    A chamber below it breaks its models' pressure terms, and a piston that moves unmodelled there
    steps every residual, also when that sample leaves the window W samples later. Judging the step
    on the physical chamber alone, with the reading's own jump beyond the commissioned speed, was
    tried and let a healthy axis switch: a plant variant under a 13.6 kN pulling load cavitated
    chamber B, the piston reversed from -1.1 to +0.9 m/s in two samples (the reading moved 1.3 mm in
    one, 2 x the fastest commissioned travel was 0.64 mm) and chamber A's r_1, r_2 stepped with r_3,
    r_4 by 0.6-0.8 mm, all beyond their thresholds. A y offset that starts while a chamber cavitates
    is diagnosed once the chambers are physical again, by the symptoms, not by the step."""
    return samples_physical > W


#: A pulse of the reading counts as a step of y beyond this many times the fastest commissioned
#: travel per sample (:func:`pulse_of_y`; 1.23 mm on the shipped commissioning): the per-chamber
#: rule's bound on the reading's own jump, which a cavitating variant exceeded, now on an isolated
#: pulse, which no motion of the piston makes.
PULSE_FACTOR = 2.0
#: increments on each side of the pulse that must be smooth against it. Sampled sums of up to three
#: damped oscillations (periods 2-40 samples, random phases, amplitudes and decays) on a ramp: with 3,
#: 2 of 5e5 draws passed as a step (with pulses up to 0.23 x their amplitude); with 4, none of 5e5
#: (tests/test_core_symptoms.py draws 2e4 of them and every single period and phase).
PULSE_HALF_WIDTH = 4


def pulse_of_y(dy: Sequence[float], bound: float) -> int:
    """The sign of a step of y seen in the reading alone, or 0: ``dy``, the 2 m + 1 increments of
    the reading, y(j + 1) - y(j), around a sample k (its own, y(k) - y(k-1), in the middle, dy[m]).

    An offset A of y that starts at sample k adds A to dy[m] alone: the pulse
    e = dy[m] - (dy[m-1] + dy[m+1]) / 2 is A, and with it taken out the increments are the
    piston's, whose velocity changes smoothly. So a step is a pulse |e| > bound in a neighbourhood
    that is smooth against it: every change of the velocity in it (dy[m+1] - dy[m-1]) / 2 and
    dy[i] - dy[i-1] beside the pulse below |e| / 4. A single out-and-back of the velocity by more
    than ``bound`` within two samples, and nowhere else in 2 m + 1: no force on a mass does that. A
    load step or a cavitating chamber changes the velocity one way (the pulling-load variant's
    -1.1 to +0.9 m/s within two samples: |e| <= 1 mm with (dy[m+1] - dy[m-1]) / 2 = 1 mm); an oil
    column ringing after a load step does it at every period (a light variant at a quarter of the
    sampling rate, 0.8 m/s: out and back by 0.6 mm in two samples, 0.6-1 mm changes beside it;
    :data:`PULSE_HALF_WIDTH` covers aliased periods); an end-stop impact bounces it, and the caller
    keeps the test out of the end zones, where a stop could ring.

    The test needs no model: the step test of the residuals (:func:`all_stepped`) cannot run while
    a chamber cavitates (:func:`chambers_vouch`), this one can."""
    m = len(dy) // 2
    e = dy[m] - 0.5 * (dy[m - 1] + dy[m + 1])
    if not abs(e) > bound:
        return 0
    smooth = 0.25 * abs(e)
    if not abs(dy[m + 1] - dy[m - 1]) < 2.0 * smooth:
        return 0
    for i in range(1, len(dy)):
        if i != m and i != m + 1 and not abs(dy[i] - dy[i - 1]) < smooth:
            return 0
    return 1 if e > 0.0 else -1


class ReadingPulse:
    """The pulse test of :func:`pulse_of_y` over the stream of readings of y: each sample it judges
    the one ``half_width`` samples back (it needs the increments after it), if the step test of
    the residuals could not there (``step_ok`` false) and no reading of the window lies within
    ``zone`` of an end stop."""

    def __init__(self, bound: float, stroke: float, zone: float, half_width: int = PULSE_HALF_WIDTH) -> None:
        self.bound = float(bound)
        self.stroke, self.zone = float(stroke), float(zone)
        self.m = int(half_width)
        self._y: deque[float] = deque(maxlen=2 * self.m + 2)  # the last readings, oldest first
        # bit i: the step test could not run in sample k - 1 - i (of the last m samples before this)
        self._flags = 0
        self._mask = (1 << self.m) - 1

    def update(self, y: float, step_ok: bool) -> int:
        """Take this sample's reading; returns the sign of a step of y ``half_width`` samples back, or 0."""
        ys = self._y
        ys.append(y)
        flags = self._flags
        self._flags = ((flags << 1) | (not step_ok)) & self._mask
        if not (flags >> (self.m - 1)) & 1 or len(ys) < 2 * self.m + 2:  # bit m - 1: sample k - m
            return 0
        stroke, zone = self.stroke, self.zone
        for v in ys:
            if at_end(v, stroke, zone):
                return 0
        y_list = list(ys)
        return pulse_of_y([b - a for a, b in zip(y_list, y_list[1:])], self.bound)


#: the spool is clearly open beyond twice its commissioned overlap x0: the commissioned x0 is the
#: fit's, and on the project's plant and the four variants checked it came out 5.5-7.3 um above the
#: plant's own overlap (docs/results/commissioning.md), so between x0 and the true edge the model
#: says "closed" while oil flows. A spool held there (against leakage or a load) is no direction.
OPEN_FACTOR = 2.0


def spool_run(run: int, y_V: float, y_V_min: float) -> int:
    """How long the spool has kept its direction: samples with y_V > y_V_min counted
    positive, y_V < -y_V_min negative, 0 near null (no direction)."""
    if y_V > y_V_min:
        return run + 1 if run > 0 else 1
    if y_V < -y_V_min:
        return run - 1 if run < 0 else -1
    return 0


def direction_of(run: int, settle: int) -> int:
    """The direction whose symptoms may be memorised: 0 extending (y_V > 0), 1 retracting,
    -1 none (the spool has not kept its direction for ``settle`` samples, so the residual
    window still mixes both directions' patterns)."""
    if run >= settle:
        return 0
    if -run >= settle:
        return 1
    return -1


def fuzzify(
    r: list[float],
    thr: list[float],
    zL: list[float] | None,
    one_dir: bool,
    w: float,
    z: list[float],
    zm: list[float],
    mus: list[list[float]],
    sym: list[int],
) -> tuple[bool, float, bool]:
    """Fuzzify the five residuals; returns (any symptom, degree of fault_free, fused).

    In place: ``zm`` the short window's z_i = r_i / thr_i, ``z`` the fused deflection (the
    long window's z_L,i where ``one_dir`` and it is the stronger one), ``mus`` the five
    memberships of each fused z_i, ``sym`` its symptom -1/0/+1 (beyond the threshold).
    The degree of fault_free is the minimum of the mu_norm (fuzzy AND). ``fused``: the long
    window supplied at least one residual's deflection."""
    iw = 1.0 / w
    any_sym = False
    ff = 1.0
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
        # memberships5(zi, w), written out (five per residual every sample)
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
    return any_sym, ff, fused


def equality_degree(r: list[float], smax: float, iw: float, rL: list[float] | None = None, smaxL: float = 1.0) -> float:
    """Degree to which the five residuals are equal (the position sensor's signature, docs/core.md):
    1 - spread / bound fuzzified with the logistic of width 1/iw, where spread = max(r) - min(r)
    and ``smax`` its fault-free bound; with the long window, the smaller of its own degree and
    the short window's (a y fault enters the long residuals identically too)."""
    a = (1.0 - (max(r) - min(r)) / smax) * iw
    if rL is not None:
        aL = (1.0 - (max(rL) - min(rL)) / smaxL) * iw
        if aL < a:
            a = aL
    return 1.0 if a > 50.0 else (0.0 if a < -50.0 else 1.0 / (1.0 + exp(-a)))
