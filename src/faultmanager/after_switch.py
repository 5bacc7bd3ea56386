"""The soft sensor after the switch (beyond the paper): fused models, a second fault, the drift bound.

The paper's soft sensor integrates eq. (4) of chamber A with the estimates frozen at the
detection, and nothing watches it (sine, 40 degC: 17.5 mm off 300 s after the switch; a
second sensor fault takes it away). From the switch on this component gives ``y_hat``
(= ``y_C``) instead:

1. **models** (:mod:`.velocity_models`, :mod:`.rest`): the increments of the five parity
   models, each with the velocity correction learned before the first detection, inside
   the spool's overlap the closed-valve models; the soft sensor integrates the mean of the
   healthy ones from eq. (13)'s start value,

       y_hat(k) = y_hat(k-1) + fuse(dyhat'(k), healthy(direction)),   clipped to the stroke;

2. **second fault** (:mod:`.second_level`, :mod:`.force`): the models compared with each
   other and the force balance; once a second fault is diagnosed the models that read the
   faulty sensor leave the fusion (:func:`.velocity_models.healthy`), a faulty chamber
   pressure is replaced in the other chamber's leakage terms by the force balance's value,
   a faulty y_V by the spool drive's model of it (needs the valve command u), and y_hat is
   recomputed from before the fault's onset with the healthy models alone (a rewind over the
   stored increments, as eq. 13 does for the first). No healthy model left (y_V faulty without
   u), a second fault that stays unknown (held until it is diagnosed or has long cleared:
   :func:`undecided`), or a held end-stop contact that y_hat contradicts by more than its bound
   (:func:`.drift_bound.accept`: the pressures say the piston is at a stop where the estimate is
   not): ``soft_sensor_healthy`` = false;

3. **drift bound** (:mod:`.drift_bound`): end-stop contacts re-reference y_hat; ``y_hat_sigma``
   says how far it may be off.

Until the switch it only learns (the correction, the rest models, the force balance) and
leaves every output of the paper's path as it was; ``y_hat_sigma`` is then the uncertainty
of eq. (13)'s start value. Manager calls :meth:`AfterSwitch.step` once per sample from its
soft-sensor step.
"""

from collections.abc import Callable, Sequence

from . import second_level
from .drift_bound import (
    SIGMA_CONTACT,
    EndStops,
    Pin,
    Uncertainty,
    accept,
    advance,
    pinned,
    spread,
    start_sigma,
    unknown_sigma,
)
from .envelope import at_end
from .force import ForceBalance
from .load_change import OffsetEstimate, sensitivities
from .parity import ParityBank
from .rest import N_REST, RestModel, chambers_of, rest_increments
from .sums import plain_sum
from .symptoms import OPEN_FACTOR
from .velocity_models import (
    ALL,
    N_MODELS,
    VelocityCorrection,
    direction,
    fuse,
    healthy,
    latest_increments,
    leak_substitution,
)

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from .manager import Manager
    from .params import Params

#: sensor order of Plausibility.last (faultmanager.classes.SENSORS)
_P_S, _P_P, _P_A, _P_B, _T_P, _Y_V = range(6)
#: samples after the switch before the second level may raise a symptom (windows filled)
N_ARM = 500
#: samples a second fault may stay unknown before the soft sensor is declared unhealthy
N_UNKNOWN = 500
#: samples of motion with the models compared and nothing detected before an unhealthy soft sensor
#: (:data:`N_UNKNOWN`) is healthy again without a diagnosis: both directions of a 0.5-Hz cycle
N_RELEASE = 2000
#: increments kept for the rewind after a second diagnosis [samples]
N_HISTORY = 2048
#: window of the second level's r_PS and r_AB [samples]: a 1 % FS offset of p_S changes the fed
#: chamber's model by ~2 % of its travel, the fault-free difference of the p_P and p_S models is
#: ~47 um + 0.2 % of the travel; over W = 50 samples at 0.05 m/s (2.5 mm) the offset gave z = 0.9
#: (trapezoid and triangle: 8 of 16 such runs not isolated), over 200 samples the travel term
#: dominates the floor
W_SECOND = 200


def second_armed(since_switch: int) -> bool:
    """Whether the second level may diagnose at all: N_ARM samples after the switch (its windows
    filled). A dead, frozen or impossible reading and the spool residual need nothing more
    (:func:`.second_level.direct_class`), at a stop as anywhere."""
    return since_switch > N_ARM


def undecided(state: int, n_unknown: int, code: int, latched: bool, compared: bool) -> int:
    """The undecided second fault's hold on the status (0: none; else 1 + the samples it has
    stayed clear): set after N_UNKNOWN samples of class 99 in a row; released by a diagnosis
    (``latched``) or after N_RELEASE ``compared`` samples (moving, the models compared) with no
    detection. Without the hold a detection that clears for one sample made the status healthy
    again: under a load sine p_B +3 % FS stayed undecided for 8.7 s while class 99 came and went,
    y_C 55 mm off with soft_sensor_healthy true in between (campaigns/second_fault_loads.toml)."""
    if latched:
        return 0
    if n_unknown >= N_UNKNOWN:
        return 1
    if not state:
        return 0
    if code != 0:
        return 1
    if not compared:
        return state
    return 0 if state > N_RELEASE else state + 1


def models_armed(since_switch: int, force_ready: bool, since_contact: int, since_end: int, W: int) -> bool:
    """Whether the models' residuals may raise a symptom: armed (:func:`second_armed`), with a
    fitted force balance, and two windows of ``W`` clear of an end stop, both of a held contact
    (``since_contact``) and of y_hat within END_ZONE of a stop (``since_end``). The stop carries a
    force no model has: an impact at 50 mm/s raised class 99 for ~0.2 s at every arrival at the
    extended stop before the contact's own test held (443 s of alarms in 4 fault-free 5-minute
    cycles, docs/results/degraded.md), as the first level's envelope leaves out the same zone
    (:func:`.envelope.at_end`). (The first level's validity hold covers the zone too with the
    default windows, max(W, W_long) + 1 = 401 >= 2 W; not with a shorter W_long.)"""
    return second_armed(since_switch) and force_ready and since_contact > 2 * W and since_end > 2 * W


class History:
    """Ring of the soft sensor's value before each sample and that sample's corrected increments."""

    def __init__(self, n: int = N_HISTORY) -> None:
        self.n = int(n)
        self.y = [0.0] * self.n
        self.d: list[tuple[float, ...]] = [()] * self.n
        self.dirs = [-1] * self.n
        self.k = 0

    def push(self, y_before: float, dc: Sequence[float], d: int) -> None:
        j = self.k % self.n
        self.y[j] = y_before
        self.d[j] = tuple(dc)
        self.dirs[j] = d
        self.k += 1

    def replay(self, back: int, models_of: Callable[[int], frozenset[int]], lo: float, hi: float) -> float | None:
        """y_hat recomputed over the last ``back`` samples (at most the ring) with the models
        ``models_of(direction)``, from the value stored before the first of them; clipped."""
        back = min(int(back), self.k, self.n)
        if back <= 0:
            return None
        start = self.k - back
        y = self.y[start % self.n]
        for m in range(start, self.k):
            j = m % self.n
            y += fuse(self.d[j], models_of(self.dirs[j]))
            y = lo if y < lo else (hi if y > hi else y)
        return y


#: the sensors whose second fault the rewind takes out of y_hat by dropping their models
#: (AfterSwitch._isolated: a spool fault gets its own bank, T_P no other models)
REWOUND = ("p_S", "p_P", "p_A", "p_B")
#: per spool direction (-1 null, 0 extending, 1 retracting): the healthy models of each of REWOUND,
#: formed once (healthy() builds a new set per call, four per detected sample in Rewind.add)
_REWOUND_MODELS = {d: tuple(healthy(s, d) for s in REWOUND) for d in (-1, 0, 1)}


class Rewind:
    """Since a second-level detection began: the travel the models not reading each sensor would
    have given, and the travel y_hat took (beyond the paper).

    :class:`History` replays the last N_HISTORY samples exactly; a fault isolated later than that
    kept the faulty models' travel of before the ring in y_hat (campaigns/second_fault_loads.toml:
    p_B +3 % FS under a load sine, isolated 8.7 and 8.9 s after its onset, 55 and 58 mm off while
    soft_sensor_healthy read true again after the isolation; 3.4 mm with these sums). The sums are
    additive, so for any length

        y_hat + sum fuse(dc, healthy(s, d)) - sum d_F

    is the position the models not reading ``s`` would have given (unclipped). A contact that
    re-references y_hat starts the sums again (:meth:`reset`)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.used = 0.0  # sum of the increments y_hat took
        self.alt = [0.0] * len(REWOUND)  # per sensor of REWOUND: the sum of its healthy models' increments
        self.n = 0

    def add(self, dc: Sequence[float], d: int, d_used: float) -> None:
        """One sample: its corrected increments, the spool's direction, the increment y_hat took."""
        self.used += d_used
        alt = self.alt
        for i, models in enumerate(_REWOUND_MODELS[d]):
            alt[i] += fuse(dc, models)
        self.n += 1

    def correction(self, sensor: str) -> float:
        """How far y_hat moves when the models reading ``sensor`` are taken out since the start."""
        return self.alt[REWOUND.index(sensor)] - self.used


class AfterSwitch:
    """Learns before the switch, estimates the position after it (see the module docstring)."""

    # a state pickled before the re-referenced reading existed restores without it, one pickled
    # before the spread was kept without that
    d_F = 0.0
    spread = 0.0
    undecided = 0
    rewind: Rewind | None = None

    def __init__(self, params: "Params") -> None:
        p = params
        self.p = p
        self.stroke = float(p.stroke)
        self.correction: VelocityCorrection = None  # type: ignore[assignment]  # built at the first step (they need the bank's overlap)
        self.rest: RestModel = None  # type: ignore[assignment]  # (built with correction)
        self.stops: EndStops = None  # type: ignore[assignment]  # (built with correction)
        self.force = ForceBalance(p.A_A, p.A_B, p.T_0)
        data = second_level.DATA
        self.second = second_level.SecondLevel(data["thresholds"], data["table"], W=W_SECOND)
        self.sigma = Uncertainty(**data["sigma"]) if data.get("sigma") else Uncertainty()
        self.history = History()
        self.rewind = Rewind()
        self.pin = Pin()
        self.since_end = 0  # samples since y_hat was last within END_ZONE of a stop
        self._vabs = [0.0] * max(1, int(p.d))  # |v_hat| of the last d samples (eq. 13's start value)
        self._vabs_sum = 0.0
        self._prev: tuple[float, float, float, float] | None = (
            None  # (p_A, p_B, 1/p_A,abs, 1/p_B,abs) of the last sample
        )
        self._d = [0.0] * N_MODELS
        self._dc = [0.0] * N_MODELS
        self._leak = [0.0] * N_MODELS
        self._pos = [0.0] * N_MODELS  # the models' positions since the reference (drift_bound.advance)
        self.spread = 0.0  # their spread over the healthy models this sample (drift_bound.spread)
        self.band_run = 0  # consecutive samples with the spool inside the overlap
        self.k = 0
        self.k_switch = -1
        self.active = False
        self.y_hat = 0.0
        self.d_F = 0.0  # y_hat's increment in this sample (fused, pinned at a stop; 0 at a re-reference)
        self.faulty: str | None = None  # the sensor of the second fault
        self.offset: OffsetEstimate | None = None  # a chamber pressure diagnosed offset (_chamber)
        self._invalid: Sequence[bool] = ()  # the Manager's plausibility flags of this sample
        self.bank2: ParityBank | None = None  # the models with y_V from the spool drive
        self.n_unknown = 0
        self.undecided = 0  # the hold of an undecided second fault on the status (undecided())
        self.second_fault_class = 0
        self.models_valid = False  # this sample the models' residuals could raise a second-level symptom
        self.soft_sensor_healthy = True
        self.contradicted = False  # a held end-stop contact y_hat contradicted (latched)
        self.y_hat_sigma = start_sigma(0.0, p.T_0)
        self.sigma_model = self.y_hat_sigma  # the drift envelope's sigma, before "no healthy model" widens it

    # -- one sample ---------------------------------------------------------------------------
    def step(self, m: "Manager", y_V: float, y: float, detected: bool, switched: bool, y_hat: float) -> float:
        """One sample (after the Manager's parity step and the paper's soft-sensor step).

        ``m``: the Manager (its parity bank, plausible sensor values, spool model, v_hat);
        ``switched``: y_C comes from the soft sensor; ``y_hat``: the paper's soft-sensor value this
        sample (eq. 13 before the switch). Returns the soft sensor's value: ``y_hat`` until the
        switch, this component's after it."""
        if self.correction is None:
            self._build(m.parity)
        self.k += 1
        values = m.plausibility.last
        self._invalid = m.plausibility.invalid
        yv = self._spool(m, y_V)
        bank = self._bank(m, values, yv)
        d = self._increments(bank, values, yv, y, detected)
        if not self.correction.frozen:
            self.correction.learn(y, yv, d, detected)
        at_stop = self._stop(values, yv)
        if not switched:  # learn only: the force balance on the raw models
            at_stop_F = self.stops.since == 0 or at_end(y, self.stroke)
            self.force.step(values[_P_A], values[_P_B], fuse(d, ALL), at_stop_F, True, False)
            self._start_value(abs(m.v_hat))
            return y_hat
        dc = self.correction.correct(yv, d, self._dc)
        if self.faulty in ("p_A", "p_B") and not self.at_rest:  # (at rest: _increments)
            self._substitute(bank, yv, values, dc)
        dd = direction(yv)
        models = self._models(dd)
        d_F = fuse(dc, models)
        # the stop carries a force no balance has: out of its data and its residual both a held
        # contact and the end zone (a piston pressed into the extended stop by 15.7 kN with the spool
        # in the overlap, no held contact, taught the balance a viscous term of -38 kN/(m/s))
        self.since_end = 0 if at_end(self.y_hat, self.stroke) else self.since_end + 1
        at_stop_F = self.stops.since == 0 or self.since_end == 0
        r_F = self.force.step(values[_P_A], values[_P_B], d_F, at_stop_F, not self.second.detected)
        if not self.active:
            return self._start(y_hat)
        faulty, bank2 = self.faulty, self.bank2
        self._second(m, dc, d_F, yv, r_F, values)
        self.history.push(self.y_hat, dc, dd)
        if self.faulty != faulty or self.bank2 is not bank2:  # a second fault isolated this sample
            models = self._models(dd)
            d_F = fuse(dc, models)
        y_hat = self._integrate(dc, d_F, models, at_stop)
        rw = self.rewind
        if rw is None:
            rw = self.rewind = Rewind()
        if self.second.detected and not self.second.latched:
            rw.add(dc, dd, self.d_F)
        elif rw.n:
            rw.reset()
        return y_hat

    def _build(self, bank: ParityBank) -> None:
        p = self.p
        self.correction = VelocityCorrection(p.T_0, p.y_V_max, x0=bank.x0)
        self.rest = RestModel(bank.x0, p.A_A, p.A_B, p.T_0)
        self.stops = EndStops(OPEN_FACTOR * bank.x0)

    def _start_value(self, v_abs: float) -> None:
        """y_hat_sigma before the switch: eq. (13)'s start value over the last d samples."""
        ring = self._vabs
        j = self.k % len(ring)
        self._vabs_sum += v_abs - ring[j]
        ring[j] = v_abs
        if j == len(ring) - 1:  # fresh sum once per turn: no round-off drift
            self._vabs_sum = plain_sum(ring)
        self.y_hat_sigma = start_sigma(self._vabs_sum, self.p.T_0)

    def _start(self, y_hat: float) -> float:
        """The switch sample: y_hat stays eq. (13)'s start value."""
        self.active = True
        self.k_switch = self.k
        self.y_hat = y_hat
        self.sigma.reset(self.y_hat_sigma)
        self.sigma_model = self.y_hat_sigma
        return y_hat

    def _models(self, d: int) -> frozenset[int]:
        return healthy(self.faulty, d, self.bank2 is not None)

    def _spool(self, m: "Manager", y_V: float) -> float:
        """y_V, or the spool drive's model of it once y_V is the second fault."""
        if self.faulty == "y_V" and m.spool is not None and m.spool.x is not None:
            return m.spool.x[0]
        return y_V

    def _bank(self, m: "Manager", values: Sequence[float], yv: float) -> ParityBank:
        """The parity bank whose increments the models take: the Manager's, or (y_V faulty) one fed
        with the spool drive's y_V."""
        b2 = self.bank2
        if b2 is None:
            return m.parity
        b2.step(values[_P_S], values[_P_P], values[_P_A], values[_P_B], values[_T_P], yv, self.y_hat)
        return b2

    # -- the models ---------------------------------------------------------------------------
    @property
    def at_rest(self) -> bool:
        """The closed-valve models (:mod:`.rest`) give this sample's increments: the spool has
        stayed in the overlap band for N_REST samples."""
        return self.band_run >= N_REST

    def _increments(
        self, bank: ParityBank, values: Sequence[float], y_V: float, y: float, detected: bool
    ) -> list[float]:
        """The five models' increments of this sample: the bank's, or once the spool has stayed in
        the overlap band for N_REST samples the closed-valve models (:mod:`.rest`), learned here
        before the first detection."""
        d = latest_increments(bank, self._d)
        p_sup = self._p_sup(values)
        # (p_A, p_B, 1/p_A,abs, 1/p_B,abs) of this sample, as the bank computed them in its step (it
        # was fed the same plausible values); the rest models' pressure terms need the last sample's too
        cur = bank.prev
        prev = self._prev or cur
        self._prev = cur
        p_A, p_B, qa, qb = cur
        rest = self.rest
        self.band_run = self.band_run + 1 if -bank.x0 <= y_V <= bank.x0 else 0
        if not self.at_rest:  # moving, or a reversal passing the overlap
            if not rest.frozen:
                rest.learn(y, False, detected=detected)
            return d
        p = self.p
        T_P = bank.T_f if bank.T_f is not None else values[_T_P]
        y_vol = self.y_hat if self.active else y
        rest_increments(
            bank.theta,
            y_V,
            p.V_0A + p.A_A * y_vol,
            p.V_0B + p.A_B * (p.stroke - y_vol),
            p_A - prev[0],
            p_B - prev[1],
            prev[2] - qa,
            prev[3] - qb,
            d,
        )
        chambers = chambers_of(y_V)
        if not rest.frozen:
            rest.learn(y, True, y_V, p_sup, p_A, p_B, T_P, d[chambers.index("A")], d[chambers.index("B")], detected)
        # a faulty chamber pressure: the closed valve's leakage terms read its substitute (as
        # _substitute does for the parity models' leakage column outside the band)
        if self.faulty == "p_A":
            p_A = self._chamber("p_A", p_A, p_B)
        elif self.faulty == "p_B":
            p_B = self._chamber("p_B", p_B, p_A)
        v_A, v_B = rest.velocities(y_V, p_sup, p_A, p_B, T_P)
        T0 = p.T_0
        for i in range(N_MODELS):
            d[i] += T0 * (v_A if chambers[i] == "A" else v_B)
        return d

    def _p_sup(self, values: Sequence[float]) -> float:
        return values[_P_S] if self.faulty == "p_P" else values[_P_P]

    def _chamber(self, sensor: str, reading: float, other: float) -> float:
        """The faulty chamber's pressure (``sensor`` p_A or p_B; ``other``: the healthy chamber's):
        its offset reading corrected by the flows (:class:`.load_change.OffsetEstimate`) while the
        reading is valid and the estimate has its travel, else the force balance's value."""
        o = self.offset
        if o is not None and o.ready and not self._invalid[_P_A if sensor == "p_A" else _P_B]:
            return o.value(reading)
        return self.force.p_A_substitute(other) if sensor == "p_A" else self.force.p_B_substitute(other)

    def _substitute(self, bank: ParityBank, y_V: float, values: Sequence[float], dc: list[float]) -> None:
        """The faulty chamber pressure (``faulty``: p_A or p_B) replaced in the leakage terms by its
        substitute (:meth:`_chamber`)."""
        f = self.faulty
        p_A, p_B = values[_P_A], values[_P_B]
        if f == "p_A":
            dA, dB = p_A - self._chamber("p_A", p_A, p_B), 0.0
        else:
            dA, dB = 0.0, p_B - self._chamber("p_B", p_B, p_A)
        add = leak_substitution(bank.theta, y_V, self.p.T_0, dA, dB, self._leak)
        for i in range(N_MODELS):
            dc[i] += add[i]

    # -- the drift bound ------------------------------------------------------------------------
    def _stop(self, values: Sequence[float], y_V: float) -> int:
        """An end-stop contact held long enough (+1/-1, 0), with the healthy sensors."""
        f = self.faulty
        return self.stops.update(y_V, self._p_sup(values), values[_P_A], values[_P_B], f != "p_A", f != "p_B")

    def _pressed(self, stop: int) -> bool:
        """The chamber pressures still press the piston against ``stop`` (:func:`.drift_bound.pinned`):
        this sample's p_A A_A - p_B A_B from the force balance, judged with its load and friction;
        False without a fitted balance or with a chamber pressure diagnosed faulty (its substitute
        comes from that balance)."""
        fb = self.force
        if not fb.ready or self.faulty in ("p_A", "p_B"):
            return False
        return pinned(stop, fb.F_now, fb.load, fb.coulomb)

    def _integrate(self, dc: Sequence[float], d_F: float, models: frozenset[int], at_stop: int) -> float:
        """y_hat after this sample's fused increment ``d_F`` of the healthy ``models``, re-referenced at
        a held end-stop contact ``at_stop`` and held there until the force releases the piston; its
        sigma."""
        s = self.stroke
        pin = self.pin
        held = False
        advance(self._pos, dc, d_F, models)  # (this sample's fused increment, before the pin)
        if pin.stop and not at_stop:
            step = pin.hold(d_F, self._pressed(pin.stop))
            if step is None:  # still pressed against the stop: the models' travel is no motion
                held, d_F = True, 0.0
            else:
                d_F = step
        yh = self.y_hat + d_F
        yh = 0.0 if yh < 0.0 else (s if yh > s else yh)
        pos = self._pos
        sig = self.sigma
        # the contact is judged by the models' own sigma: the stroke-wide one of an unhealthy soft
        # sensor would accept any contact and move y_hat to a stop nothing vouches for
        y_stop = accept(at_stop, yh, self.sigma_model, s) if at_stop else None
        if at_stop and y_stop is None:
            # the pressures hold the piston at a stop y_hat does not believe in: one of the two is
            # wrong, and neither can be trusted to steer the axis (a misdiagnosed second fault ran
            # y_hat to the other end of the stroke this way, docs/results/degraded.md)
            self.contradicted = True
            self.soft_sensor_healthy = False
        if y_stop is not None:  # re-referenced at an end stop
            yh = y_stop
            pin.start(at_stop)
            if self.rewind is not None:
                self.rewind.reset()  # the travel before the contact is no longer in y_hat
        if y_stop is not None or held:
            sig.reset(SIGMA_CONTACT)
            for i in range(N_MODELS):
                pos[i] = 0.0
        self.d_F = yh - self.y_hat if y_stop is None else 0.0
        self.y_hat = yh
        # (ALL iterates 0 ... 4 in order: pos itself is the same list)
        sp = self.spread = spread(pos if models is ALL else [pos[i] for i in models])
        sigma = self.sigma_model = sig.step(d_F, self.p.T_0, sp)
        if not self.soft_sensor_healthy:  # nothing bounds y_hat but the stroke (drift_bound docstring)
            sigma = max(sigma, unknown_sigma(s))
        self.y_hat_sigma = sigma
        return yh

    # -- the second fault ---------------------------------------------------------------------
    def _second(
        self, m: "Manager", dc: Sequence[float], d_F: float, y_V: float, r_F: float, values: Sequence[float]
    ) -> None:
        sl = self.second
        since = self.k - self.k_switch
        models = models_armed(since, self.force.ready, self.stops.since, self.since_end, sl.W)
        was_latched = sl.latched
        hyp = None if was_latched else self._hypotheses(dc, y_V, r_F, values)
        # where the correction has no data the models' differences are no evidence, and a force
        # change alone can be neither confirmed nor withdrawn: no model symptom at all (a 10 mm/s
        # cycle whose first retraction came after the detection stood at class 99 for 17 s of
        # every retraction under load steps; the balance meanwhile learns the new load); at rest
        # the models are those of rest, with data of their own (rest.N_REST_LEARNED)
        learned = self.rest.learned(y_V) if self.at_rest else self.correction.learned(y_V)
        # outside the envelope no fault class may show (as on the first level): a fault-free axis
        # whose loop cavitated under a pulling load had p_P_offset_pos latched here, the models
        # then reconfigured for it (campaigns/end_stop_departures.toml)
        self.models_valid = m.model_valid and models and learned
        code = sl.step(
            dc,
            d_F,
            y_V,
            r_F,
            self.force.psi[2],
            second_armed(since),
            m.plausibility.invalid,
            values,
            m.symptom_V if m.spool is not None else 0,
            self.models_valid,
            hyp,
            learned,
        )
        if sl.load_change:
            self.force.relearn()
        elif sl.detected:
            self.force.freeze()
        elif self.force.frozen:
            # cleared undiagnosed: it was no fault (its memory is forgotten, second_level), and a
            # balance frozen for good by the first such detection held a stale load for the rest of
            # the run (campaigns/second_fault_loads.toml: class 99 in every stroke under load steps)
            self.force.resume()
        if self.offset is not None and learned:
            self._offset_sample(self.offset, dc, d_F, y_V, values)
        self.n_unknown = self.n_unknown + 1 if code == second_level.UNKNOWN else 0
        compared = self.models_valid and not self.at_rest  # (at rest nothing flows: no evidence)
        self.undecided = undecided(self.undecided, self.n_unknown, code, sl.latched, compared)
        self.second_fault_class = code
        if sl.latched and not was_latched:
            self._isolated(m, code)
        self.soft_sensor_healthy = self._healthy_left(m) and not self.undecided and not self.contradicted

    def _hypotheses(self, dc: Sequence[float], y_V: float, r_F: float, values: Sequence[float]) -> tuple[float, float]:
        """The r_AB increments of this sample that an offset of p_A, and one of p_B, as large as the
        force balance's residual r_F says would cause (:mod:`.load_change`); none at rest (closed
        valve: no edge flow)."""
        if self.at_rest or r_F == 0.0:
            return 0.0, 0.0
        p = self.p
        g_A, g_B = self._sensitivities(dc, direction(y_V), values)
        return g_A * r_F / p.A_A, g_B * r_F / p.A_B

    def _sensitivities(self, dc: Sequence[float], d: int, values: Sequence[float]) -> tuple[float, float]:
        """(g_A, g_B) of this sample (:func:`.load_change.sensitivities`) with the pressures the
        models read."""
        return sensitivities(dc, d, self._p_sup(values), values[_P_A], values[_P_B], self.p.p_T)

    def _offset_sample(
        self, o: OffsetEstimate, dc: Sequence[float], d_F: float, y_V: float, values: Sequence[float]
    ) -> None:
        """This sample into the offset estimate ``o`` of the diagnosed chamber sensor, where the
        second level compared the models on their edges (moving, the spool off null; not at rest)."""
        d = direction(y_V)
        if self.at_rest or d < 0:
            return
        g_A, g_B = self._sensitivities(dc, d, values)
        o.update(self.second.q_AB, g_A if o.sensor == "p_A" else g_B, d_F if d_F >= 0.0 else -d_F)

    def _isolated(self, m: "Manager", code: int) -> None:
        """A second fault diagnosed: the healthy models take over, from before its onset."""
        self.faulty = second_level.faulty_sensor(code)
        if self.faulty == "y_V":
            if m.spool is not None:
                self.bank2 = ParityBank(self.p, m.parity.set, overlap=m.parity.x0, dp_lam=m.parity.dp_lam)
            return
        if self.faulty in (None, "T_P"):
            return
        if self.faulty in ("p_A", "p_B") and second_level.is_offset(code):
            self.offset = OffsetEstimate(self.faulty)
        back = self.second.n_detected + self.second.W + 10
        if back <= self.history.n or self.rewind is None:
            y = self.history.replay(back, self._models, 0.0, self.stroke)
        else:  # longer than the ring: the sums since the detection began (Rewind)
            y = self.y_hat + self.rewind.correction(self.faulty)
            y = 0.0 if y < 0.0 else (self.stroke if y > self.stroke else y)
        if y is not None:
            self.sigma.add(abs(y - self.y_hat))
            self.y_hat = y

    def _healthy_left(self, m: "Manager") -> bool:
        """False when the models left cannot give a position: y_V faulty without the valve command."""
        return not (self.faulty == "y_V" and m.spool is None)
