"""The commissioned envelope: the operating region whose data the commissioned model was fitted on.

The parity models are fitted (commissioning) on recordings of one axis; outside the
region those recordings covered they extrapolate, and their residuals then say
nothing about faults: a load the recordings never had moves the pressure drops
over the edges to values the valve curve was never fitted at, a cold start
selects the parameter set of the coldest recording, a saturated valve leaves
the cubic's range. The envelope (``envelope`` of a commissioning file, written
by ``servoaxis commission``) holds, for the region covered:

* the fluid temperature range ``T_P`` [K] (low-passed as the parity sets are
  selected, :mod:`.parity`);
* per spool direction ("pos" y_V > 0, "neg" y_V < 0) and opening bin (fractions
  of y_V_max, :data:`OPENING_EDGES`; the last bin is the saturated valve), the
  ranges of the pressure drops over the inlet edge (p_S - p_A extending,
  p_S - p_B retracting) and the outlet edge (p_B extending, p_A retracting);
  an empty cell was never visited; and the largest travel D of the model within a
  residual window seen in that cell;
* the range of the load pressure p_L = p_A - (A_B / A_A) p_B [Pa];
* the largest travel D of the model within a residual window [m] (the piston's
  speed as the flow model sees it, D / (W T_0); taken from the model, so a fault of
  y does not move it): faster motion than recorded leaves the fitted range;
* the lowest chamber pressure min(p_A, p_B) [Pa]: below a few bar the entrained air
  dominates the compressibility and an overrunning load cavitates the chamber, where
  no flow balance holds (the commissioning leaves such windows out of the fit).

Beyond the recordings, and whatever they covered: no sample with the piston within
:data:`END_ZONE` of an end stop is inside (:func:`at_end`). No model has the stop's force: an impact
decelerates the piston within a few samples and bounces it, a shock the flow balance reads as a
fault (an impact at 20-30 mm/s latched a detection in 2 of 50 fault-free full-stroke cycles,
docs/results/envelope.md, "End-stop impacts"), and a held contact is no operating point of the fit.

A sample is *inside* when each of its features lies within its range widened
by the margins of :func:`widen`; but the lowest chamber pressure (the fit's own
exclusion limit) and the temperature: at most ``T_COLD_MARGIN`` below the coldest
recorded (a start at it), at most ``T_MARGIN`` above the warmest. With the spool near null (|y_V| <= y_V_min) no
edge carries modelled flow and only the temperature and load pressure count.
The residuals integrate over their windows, so the model vouches for a residual
only when every sample its window's increments read was inside: :class:`Validity` holds
``model_valid`` false for W_long + 1 samples after the last sample outside (an increment reads
the sample before it too: its pressure change and 1/p_abs).
"""

from collections.abc import Iterable, Sequence

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from typing import TypedDict

    class EnvelopeData(TypedDict):
        """The ``envelope`` entry of a commissioning file (:func:`record`)."""

        T_P: list[float]  #: [lo, hi]
        p_L: list[float]  #: [lo, hi]
        p_chamber_min: float
        travel_max: float
        #: per direction and opening bin: [inlet lo, inlet hi, outlet lo, outlet hi, largest D] or None
        cells: dict[str, list[list[float] | None]]
        opening_edges: list[float]
        rule: str


OPENING_EDGES = (0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 0.9, 0.98)
N_BINS = len(OPENING_EDGES) + 1
#: widening of every recorded range: a fraction of its span, and at least the absolute margin
REL_MARGIN = 0.1
P_MARGIN = 2e5  # [Pa]
T_MARGIN = 2.0  # [K]
#: below the coldest recorded temperature only a start at that temperature (T_P's noise, 0.07 K, is
#: 0.01 K after the 1-s low-pass), no extrapolation: commissioned from 20 degC, the parity sets reached
#: 1.05 x a threshold at 19.5 degC (1-Hz sine over 0.27 of the stroke), 1.08-1.42 x at 16-18 degC
#: on 2-Hz motion, <= 0.93 x at 20 degC
T_COLD_MARGIN = 0.1  # [K]


def opening_bin(a: float) -> int:
    """Index of the opening a = |y_V| / y_V_max (0 ... N_BINS - 1; the last: saturated)."""
    for j, e in enumerate(OPENING_EDGES):
        if a < e:
            return j
    return N_BINS - 1


def edge_drops(p_S: float, p_A: float, p_B: float, y_V: float) -> tuple[float, float]:
    """(inlet, outlet) pressure drops of the open edges: (p_S - p_A, p_B) for y_V > 0,
    (p_S - p_B, p_A) for y_V < 0 (tank pressure 0, gauge)."""
    if y_V > 0.0:
        return p_S - p_A, p_B
    return p_S - p_B, p_A


def load_pressure(p_A: float, p_B: float, A_A: float, A_B: float) -> float:
    """p_L = p_A - (A_B / A_A) p_B: the load the chambers carry, per piston area."""
    return p_A - A_B / A_A * p_B


def widen(lo: float, hi: float, margin: float) -> tuple[float, float]:
    """[lo, hi] widened by REL_MARGIN of its span and at least ``margin`` on each side."""
    m = max(REL_MARGIN * (hi - lo), margin)
    return lo - m, hi + m


class Envelope:
    """The region of a commissioning file's ``envelope`` entry; :meth:`inside` per sample."""

    def __init__(self, data: "EnvelopeData", A_A: float, A_B: float, y_V_max: float, y_V_min: float) -> None:
        # [lo, hi] lists: mypy takes a starred list of unknown length to fill every parameter
        # the temperature: hardly below the coldest recorded (cold oil's viscosity rises steeply, and
        # the parity sets do not extrapolate there: T_COLD_MARGIN), and only T_MARGIN above the
        # warmest (<= 0.96 x a threshold at 63 degC, commissioned to 60 degC: 2 K keeps a margin the
        # +4 K of the span's share would not)
        T_lo, T_hi = data["T_P"]
        self.T = (float(T_lo) - T_COLD_MARGIN, float(T_hi) + T_MARGIN)
        self.p_L = widen(*data["p_L"], P_MARGIN)  # type: ignore[call-arg]
        # not widened: the lowest chamber pressure of the fitted data is the commissioning's own
        # exclusion limit (windows below a few bar were left out of the fit); below it the entrained
        # air dominates and the models' chamber terms are no longer the physics (a pulling load at
        # p_A = 1.0-1.7 bar raised r_1 to its threshold in the envelope campaign with a 2-bar margin)
        self.p_min = float(data["p_chamber_min"])
        self.D_max = float(data["travel_max"]) * (1.0 + REL_MARGIN)
        self.cells: dict[str, list[tuple[float, float, float, float, float] | None]] = {}
        for key in ("pos", "neg"):
            rows = data["cells"][key]
            self.cells[key] = [
                None
                if row is None
                else (*widen(row[0], row[1], P_MARGIN), *widen(row[2], row[3], P_MARGIN), row[4] * (1.0 + REL_MARGIN))
                for row in rows
            ]
        self.ratio = A_B / A_A
        self.y_V_max = y_V_max
        self.y_V_min = y_V_min

    def inside(self, p_S: float, p_A: float, p_B: float, T_f: float, y_V: float, D: float) -> bool:
        """Whether this sample lies inside the commissioned region (see the module docstring);
        ``D``: the model's travel in the residual window."""
        if not (self.T[0] <= T_f <= self.T[1]) or D > self.D_max:
            return False
        p_L = p_A - self.ratio * p_B
        if not (self.p_L[0] <= p_L <= self.p_L[1]) or p_A < self.p_min or p_B < self.p_min:
            return False
        if -self.y_V_min <= y_V <= self.y_V_min:
            return True
        cell = self.cells["pos" if y_V > 0.0 else "neg"][opening_bin(abs(y_V) / self.y_V_max)]
        if cell is None:
            return False
        d_in, d_out = (p_S - p_A, p_B) if y_V > 0.0 else (p_S - p_B, p_A)
        return cell[0] <= d_in <= cell[1] and cell[2] <= d_out <= cell[3] and D <= cell[4]


#: the band at each end of the stroke where no model holds [m]: the stop's position tolerance (the
#: sensor's zero and the cylinder's stroke, ~1 mm) and the approach of the last samples before the
#: impact (0.5 mm at 0.5 m/s over one ms)
END_ZONE = 2e-3


def at_end(y: float, stroke: float, zone: float = END_ZONE) -> bool:
    """Whether the piston position ``y`` lies within ``zone`` of an end stop (0 or ``stroke``)."""
    return y <= zone or y >= stroke - zone


class Validity:
    """``valid``: every sample of the last ``hold`` samples was inside (the residual windows)."""

    def __init__(self, hold: int) -> None:
        self.hold = int(hold)
        self.since_outside = self.hold  # samples since the last one outside (start: valid)
        self.valid = True

    def update(self, inside: bool) -> bool:
        if inside:
            if self.since_outside < self.hold:
                self.since_outside += 1
        else:
            self.since_outside = 0
        self.valid = self.since_outside >= self.hold
        return self.valid


def record(
    samples: Iterable[Sequence[float]], A_A: float, A_B: float, y_V_max: float, y_V_min: float
) -> "EnvelopeData":
    """The envelope entry of a commissioning file from the samples (p_S, p_A, p_B, T_f, y_V, D) the
    model was fitted on (their exact ranges; :class:`Envelope` widens them)."""
    T_lo = p_lo = p_min = float("inf")
    D_max = 0.0
    T_hi = p_hi = -float("inf")
    cells: dict[str, list[list[float] | None]] = {"pos": [None] * N_BINS, "neg": [None] * N_BINS}
    ratio = A_B / A_A
    for p_S, p_A, p_B, T_f, y_V, D in samples:
        T_lo, T_hi = min(T_lo, T_f), max(T_hi, T_f)
        D_max = max(D_max, D)
        p_L = p_A - ratio * p_B
        p_lo, p_hi = min(p_lo, p_L), max(p_hi, p_L)
        p_min = min(p_min, p_A, p_B)
        if -y_V_min <= y_V <= y_V_min:
            continue
        key = "pos" if y_V > 0.0 else "neg"
        j = opening_bin(abs(y_V) / y_V_max)
        d_in, d_out = edge_drops(p_S, p_A, p_B, y_V)
        c = cells[key][j]
        cells[key][j] = (
            [d_in, d_in, d_out, d_out, D]
            if c is None
            else [min(c[0], d_in), max(c[1], d_in), min(c[2], d_out), max(c[3], d_out), max(c[4], D)]
        )
    return {
        "T_P": [T_lo, T_hi],
        "p_L": [p_lo, p_hi],
        "p_chamber_min": p_min,
        "travel_max": D_max,
        "cells": cells,
        "opening_edges": list(OPENING_EDGES),
        "rule": "inside: T_P (low-passed) within T_P, p_L within p_L, p_A and p_B above p_chamber_min, "
        "the model's travel in the window D at most travel_max, "
        "and with the spool open the inlet "
        "and outlet edge drops within the cell of its direction and opening bin and D at most its largest "
        "there; every range "
        f"widened by {REL_MARGIN:g} of its span, at least {P_MARGIN / 1e5:g} bar, "
        "but p_chamber_min (the fit's own exclusion limit) and T_P "
        f"({T_COLD_MARGIN:g} K below the coldest recorded, {T_MARGIN:g} K above the warmest)",
    }
