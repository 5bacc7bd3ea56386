"""Bounding the soft sensor's drift: end-stop contacts re-reference it; its own uncertainty (beyond the paper).

The soft sensor integrates model velocities, so its error is a random walk with a drift
(the models' bias after their correction). Two things the axis offers bound it:

**End stops** (the paper: "by driving the piston into the displacement limits, the
integrator can always be reset to a known position value"). The contact shows in the
pressures and the spool position, without y: the spool open towards a stop (|y_V| >
``x_open``) but no flow, so the chamber fed by the supply edge sits at supply pressure and
the other at tank pressure,

    extending (y_V > x_open, stop at y = stroke):  p_sup - p_A < dp_tol  and  p_B < dp_tol,
    retracting (y_V < -x_open, stop at y = 0):     p_sup - p_B < dp_tol  and  p_A < dp_tol,

for ``n_hold`` consecutive samples (:func:`contact`; a condition on a sensor diagnosed faulty
is dropped, one of the two must remain). In normal motion the fed chamber is tens of bar
below supply; only a piston that cannot move gives both conditions at once, so the contact is
accepted only where the soft sensor is near that stop (within 3 sigma + :data:`GATE` of it;
a blocked piston elsewhere is no stop). On contact y_hat is set to the stop and its
uncertainty to :data:`SIGMA_CONTACT` (the stop's compliance under the supply force, 9 kN on
5e8 N/m: 19 um, and the stop's position tolerance).

**Leaving a stop** (:class:`Pin`). The contact ends when the spool turns back through the
overlap, but the piston stays where it is until the net force on it turns: while the chamber
pressures swing (tens of ms) the piston is held by the stop, and what the models integrate then
is their compressibility error, not motion (a 50 mm/s cycle at 60 degC: 0.15 mm at every
departure from the extended stop, where V_A is largest, which a sigma of SIGMA_CONTACT did not
cover). So after a held contact y_hat stays at the stop while

    s (F - F_load) > |F_C|,   F = p_A A_A - p_B A_B,

the hydraulic force still presses the piston against the stop ``s`` by more than the friction
could hold it back (:func:`pinned`; F_load and F_C are the force balance's load and Coulomb terms,
learned away from the stops, :mod:`.force`). A piston that moves under a wrong load estimate shows
model travel: beyond :data:`D_PIN` (three times the departures' error) the pin is taken back and
y_hat continues from the stop plus all the travel since the contact ended, so a wrong pin costs at
most D_PIN of motion it did not see.

**Uncertainty** (:class:`Uncertainty`). 1-sigma of y_hat, a calibrated envelope of the
error since the last reference (the switch, an end-stop contact):

    sigma(k) = sqrt(sigma_0^2 + (c_D D(k) + c_t t(k) + c_Y |Y(k)|)^2 + s(k)^2),

D the fused model's travel since the reference, t the time since it, Y its net displacement
since it (signed sum of the increments), s the spread (standard deviation) of the healthy
models' integrated positions since it (:func:`advance`: a model not healthy in this sample's
direction follows the fusion): the models disagree as they drift apart, a live sign of model error
that the calibrated terms cannot see (a second fault before it is isolated).
c_Y is the models' gain error: a velocity (1 + eps) v integrates to an error eps Y, which a
return stroke takes back, so it is bounded by eps times the stroke where the travel term would
grow without bound. c_D, c_t and c_Y: the set with the least mean sigma among those for which
3 sigma covers 99.5 % of the error of every training run (``servoaxis drift-envelope``, written
into data/second_level.json: c_D = 1.45e-5 /m, c_t = 2e-5 m/s, c_Y = 0.01 /m from 21 runs of 610 s,
two loaded cycles and a full-stroke cycle into both stops among them); :data:`C_D`, :data:`C_T` and
:data:`C_Y` are the defaults without that file. Measured coverage on other runs:
docs/results/degraded.md. Before the switch sigma is that of eq.
(13)'s start value: the sensor's noise and the velocity estimates' error over the last d
samples, sqrt(sigma_y^2 + (k_v T_0 sum |v_hat|)^2).

**No healthy model** (``soft_sensor_healthy`` false: no model left, a second fault that stays
unknown, a held contact y_hat contradicts): nothing bounds the error but the stroke, so sigma is at
least :func:`unknown_sigma` = stroke / 3, whose 3 sigma covers any y_hat in [0, stroke] (the value a
host that gates on y_hat_sigma needs; a sigma of the drift envelope claimed 0.1-1 mm there while
y_hat ran up to 300 mm off, docs/results/degraded.md).
"""

from collections.abc import Sequence, Set
from math import sqrt

#: a contact is accepted where the soft sensor is within 3 sigma + GATE of the stop [m]
GATE = 1e-3
#: uncertainty of the position at an end-stop contact [m]
SIGMA_CONTACT = 5e-5
#: noise of the position sensor, the start value's floor [m] (DOMAIN.md: a few um)
SIGMA_Y = 3e-6
#: relative error of the velocity estimates of eq. (13)'s shift register
K_V = 0.02
#: envelope of the drift, per metre of model travel and per second: defaults, not calibrated (module docstring)
C_D = 2e-4
C_T = 5e-6
#: ... and per metre of net displacement (a 1 % gain error of the models)
C_Y = 1e-2
#: the most model travel a piston pinned at a stop may show before the pin is taken back [m]
D_PIN = 5e-4


def contact(
    y_V: float, p_sup: float, p_A: float, p_B: float, x_open: float, dp_tol: float, ok_A: bool = True, ok_B: bool = True
) -> int:
    """+1 (the piston pushed against the extended stop), -1 (the retracted one) or 0, this sample
    (module docstring). ``ok_A``/``ok_B``: the chamber pressure sensor may be used."""
    if y_V > x_open:
        d, feed, drain, ok_feed, ok_drain = 1, p_A, p_B, ok_A, ok_B
    elif y_V < -x_open:
        d, feed, drain, ok_feed, ok_drain = -1, p_B, p_A, ok_B, ok_A
    else:
        return 0
    if not (ok_feed or ok_drain):
        return 0
    if ok_feed and not p_sup - feed < dp_tol:
        return 0
    if ok_drain and not drain < dp_tol:
        return 0
    return d


def accept(stop: int, y_hat: float, sigma: float, stroke: float) -> float | None:
    """The stop's position if a contact at ``stop`` (+1/-1) is plausible for the estimate, else None."""
    y_stop = stroke if stop > 0 else 0.0
    return y_stop if abs(y_hat - y_stop) <= 3.0 * sigma + GATE else None


class EndStops:
    """Counts consecutive contact samples; :meth:`update` gives the stop (+1/-1) once held."""

    def __init__(self, x_open: float, dp_tol: float = 2e5, n_hold: int = 20) -> None:
        self.x_open = float(x_open)
        self.dp_tol = float(dp_tol)
        self.n_hold = int(n_hold)
        self.last = 0
        self.n = 0
        self.since = 10**9  # samples since the last contact sample

    def update(self, y_V: float, p_sup: float, p_A: float, p_B: float, ok_A: bool = True, ok_B: bool = True) -> int:
        c = contact(y_V, p_sup, p_A, p_B, self.x_open, self.dp_tol, ok_A, ok_B)
        if c and c == self.last:
            self.n += 1
        else:
            self.n = 1 if c else 0
        self.last = c
        self.since = 0 if c else self.since + 1
        return c if self.n >= self.n_hold else 0


def pinned(stop: int, F: float, F_load: float, F_C: float) -> bool:
    """True while the hydraulic force ``F`` (= p_A A_A - p_B A_B) still presses the piston against
    ``stop`` (+1 extended, -1 retracted) by more than the Coulomb friction ``F_C`` beyond the load
    ``F_load`` (module docstring, "Leaving a stop")."""
    return stop * (F - F_load) > (F_C if F_C >= 0.0 else -F_C)


class Pin:
    """y_hat held at a stop after a held contact until the force releases it (module docstring)."""

    def __init__(self, d_max: float = D_PIN) -> None:
        self.d_max = float(d_max)
        self.stop = 0  # +1/-1 while pinned
        self.travel = 0.0  # the models' travel since the contact ended

    def start(self, stop: int) -> None:
        """A held contact at ``stop`` re-referenced y_hat this sample."""
        self.stop = stop
        self.travel = 0.0

    def hold(self, d_F: float, still_pressed: bool) -> float | None:
        """One sample after the contact: None while the piston stays pinned; on release the
        increment y_hat takes from the stop (this sample's ``d_F``; all the travel since the contact
        ended if it outgrew ``d_max``, a piston that was moving under a wrong pin)."""
        self.travel += d_F
        t = self.travel
        if (t if t >= 0.0 else -t) > self.d_max:
            self.stop = 0
            return t
        if still_pressed:
            return None
        self.stop = 0
        return d_F


class Uncertainty:
    """sigma of y_hat after the switch (module docstring)."""

    def __init__(self, c_D: float = C_D, c_t: float = C_T, c_Y: float = C_Y) -> None:
        self.c_D = float(c_D)
        self.c_t = float(c_t)
        self.c_Y = float(c_Y)
        self.reset(0.0)

    def reset(self, sigma_0: float) -> None:
        """A new reference (the switch, a contact) with its own uncertainty."""
        self.sigma_0 = float(sigma_0)
        self.D = 0.0
        self.t = 0.0
        self.Y = 0.0

    def add(self, sigma_add: float) -> None:
        """An extra, independent error (e.g. the part of a second fault's onset a rewind cannot undo)."""
        self.sigma_0 = sqrt(self.sigma_0 * self.sigma_0 + sigma_add * sigma_add)

    def step(self, d_fused: float, T_0: float, spread: float) -> float:
        self.D += d_fused if d_fused >= 0.0 else -d_fused
        self.Y += d_fused
        self.t += T_0
        Y = self.Y
        g = self.c_D * self.D + self.c_t * self.t + self.c_Y * (Y if Y >= 0.0 else -Y)
        return sqrt(self.sigma_0 * self.sigma_0 + g * g + spread * spread)


def start_sigma(v_abs_sum: float, T_0: float) -> float:
    """sigma of eq. (13)'s start value: sqrt(sigma_y^2 + (k_v T_0 sum |v_hat|)^2) over the last d samples."""
    e = K_V * T_0 * v_abs_sum
    return sqrt(SIGMA_Y * SIGMA_Y + e * e)


def unknown_sigma(stroke: float) -> float:
    """sigma of a position known only to lie in [0, stroke]: 3 sigma spans the stroke."""
    return stroke / 3.0


def advance(pos: list[float], dc: Sequence[float], d_F: float, models: Set[int]) -> None:
    """Each model's position since the reference, one sample on (in place): its own increment
    ``dc[i]`` where it is one of the healthy ``models``, the fused increment ``d_F`` where it is not.

    A model that reads the faulty sensor in one direction only (after a p_A fault r_5: chamber B
    while extending, chamber A while retracting) would otherwise carry the faulty direction's travel
    into :func:`spread` whenever the healthy direction counts it: after p_A +3 % FS on a trapezoid the
    spread read 15-30 mm in every extension and ~1 mm in every retraction, with y_hat 4-9 mm off
    throughout. Following the fusion where it is not used, a model departs from it only by its own
    error where it is."""
    for i in range(len(pos)):
        pos[i] += dc[i] if i in models else d_F


def spread(x: Sequence[float]) -> float:
    """Standard deviation of the values ``x`` (population); 0.0 for fewer than two."""
    n = len(x)
    if n < 2:
        return 0.0
    m = 0.0
    for v in x:
        m += v
    m /= n
    s = 0.0
    for v in x:
        s += (v - m) * (v - m)
    return sqrt(s / n)
