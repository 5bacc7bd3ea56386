"""The fault manager of one axis: detection, diagnosis, estimation, soft sensor.

One call of :meth:`Manager.step` per sample (T_0), plain floats in SI units.
Order within a sample:

1. plausibility of the seven inputs: a non-finite or physically impossible
   value marks its sensor invalid (class ``<sensor>_invalid``) and is
   replaced by the sensor's last valid value, so nothing downstream ever
   sees NaN;
2. the five parity residuals (:mod:`.parity`) and the fuzzy diagnosis
   (:mod:`.fuzzy`); residuals raise symptoms only after ``t_startup``
   (0.1 s): the axis starts out of equilibrium (in the plant, the piston
   jumps to 0.7 m/s within 9 ms while p_A falls to 7 bar, where entrained air
   dominates the compressibility), a transient the window of W samples must
   have left before the residuals mean anything;
3. the DSFI estimation (:mod:`.estimator`) on the data of d samples ago;
   it stops for good once a fault is detected (faulty data detected within d
   samples never enter), and with it the switch to the soft sensor;
4. the soft sensor (:mod:`.softsensor`): velocity of eq. (4) with the
   current estimates (before the estimators of a branch are ready, with the
   commissioned r_2 model: chamber A with p_S, as eq. 10), the shift
   register of eq. (13) (which takes no new position once a fault is
   detected), and on a diagnosed position-sensor fault the permanent switch
   y_C = y_hat.

The whole state is plain Python objects: ``pickle`` round trips restore it
bit-identically (the FMU's get/set FMU state relies on this).
"""

from math import nan

from . import commissioning, position, tables
from .after_switch import AfterSwitch
from .classes import CLASSES, INDEX, POSITION_SENSOR_CLASSES, SUSPECT_CLASS
from .compensation import OffsetCompensation, compensable
from .envelope import END_ZONE, Envelope, Validity, at_end
from .estimator import ValveEstimator
from .fuzzy import Diagnoser
from .model import ssqrt
from .params import Params
from .parity import N_BRANCH, ParityBank, opening
from .plausibility import Plausibility
from .regimes import RegimeTracker
from .softsensor import SoftSensor
from .spool import SpoolResidual
from .symptoms import OPEN_FACTOR, PULSE_FACTOR, ReadingPulse, chambers_vouch

_NAME_OF_CODE = {c: n for c, n in CLASSES}
_CODE = {n: c for c, n in CLASSES}
#: codes of the classes that switch y_C to the soft sensor
_POSITION_SENSOR_CODES = frozenset(c for c, n in CLASSES if n in POSITION_SENSOR_CLASSES)
_Y_INVALID = _CODE["y_invalid"]
#: a y class reported as suspect while the switch is refused: code -> (suspect code, its degree's index,
#: the y class's degree index)
_SUSPECT = {_CODE[y]: (_CODE[s], INDEX[s], INDEX[y]) for y, s in SUSPECT_CLASS.items()}
_I_Y = (INDEX["y_offset_pos"], INDEX["y_offset_neg"])
_I_MODEL = INDEX["model_not_valid"]
#: sensors the soft sensor reads (eq. 10/11: chamber A with p_S), by their index in SENSORS
_SOFT_INPUTS = (0, 2, 3, 4, 5)


class Manager:
    """Fault management of one hydraulic servo axis (see the module docstring)."""

    # a state pickled before the pulse test existed restores without one (as the other late additions)
    pulse: ReadingPulse | None = None
    compensation: OffsetCompensation | None = None  # a y offset re-referenced after the switch

    def __init__(self, params: Params | None = None) -> None:
        p = params if params is not None else Params()
        self.params = p
        # commissioning: temperature-dependent parity parameters and thresholds
        c = commissioning.resolve(p)
        self.commissioned = c.from_file
        self.spread = c.spread
        self.long = c.long
        self.thresholds = c.thresholds
        self.threshold_slopes = c.slopes
        self.parity = ParityBank(p, c.parity_set, overlap=c.overlap, dp_lam=c.dp_lam)
        self.diagnoser = self._diagnoser(p, c)
        self.estimator = ValveEstimator(p)
        self.soft = SoftSensor(p.T_0, p.d, p.stroke)
        self.spool = SpoolResidual(commissioning.spool_params(p, c.spool)) if p.u_available else None
        self.regimes = RegimeTracker(p.W, p.W_long or p.W, p.y_V_max, c.regime_edges)
        # never harm: the commissioned envelope, whether the model has fitted this axis, and what the
        # equal deflections of a position-sensor pattern show (faultmanager.envelope, .position)
        self.envelope = (
            Envelope(c.envelope, p.A_A, p.A_B, p.y_V_max, p.y_V_min) if c.envelope and p.use_envelope else None
        )
        # + 1: a window's first increment reads the sample before the window (its pressure change,
        # its 1/p_abs): a chamber back from cavitation at 1.0 -> 3.2 bar gave the air term 0.5 mm in
        # one increment of a window that lay wholly inside (envelope campaign, load steps, 50 degC)
        self.validity = Validity(max(int(p.W), int(p.W_long)) + 1)
        self.fit = position.FitMonitor(int(round(p.t_fit / p.T_0)), p.fit_travel)
        self.evidence = position.PositionEvidence()
        self.plausibility = Plausibility(p)
        self.after = AfterSwitch(p)  # the soft sensor after the switch (after_switch.py)
        self.invalid = self.plausibility.invalid
        self._p_A_prev: float | None = None
        self._since_unphysical = 1 << 30  # samples since a chamber was below the fit's pressures (step test)
        # the reading's own step test where the residuals' cannot run (a cavitating chamber): its
        # bound is twice the envelope's fastest travel per sample, so only with a commissioned envelope
        env = self.envelope
        self.pulse = (
            ReadingPulse(PULSE_FACTOR * env.D_max / self.parity.W, p.stroke, END_ZONE) if env is not None else None
        )
        self._y_prev: float | None = None
        self._y_raw = 0.0  # this sample's reading of y as handed over (before plausibility)
        self._y_frozen = 0  # samples the reading of y has repeated exactly (a stuck sensor)
        self._y_dead = False  # this sample: y frozen while the models travel (position.dead_reading)
        self._k = 0
        self._n_startup = int(round(p.t_startup / p.T_0))
        # the long window is evaluated once it no longer reaches into the start transient
        self._n_startup_long = self._n_startup + max(0, int(p.W_long) - int(p.W)) if c.long else -1
        self._zeros = [0.0] * 5
        self._init_outputs()

    def _diagnoser(self, p: Params, c: commissioning.Commissioned) -> Diagnoser:
        table, table_long = tables.for_params(p)
        return Diagnoser(
            c.thresholds,
            table,
            level=p.fuzzy_level,
            width=p.fuzzy_width,
            settle=p.direction_settle or p.W,
            latch=p.latch,
            y_V_min=p.y_V_min,
            slopes=c.slopes,
            margin=p.diagnosis_margin,
            dwell=p.diagnosis_dwell or p.W,
            tie_dwell=p.tie_break_dwell or (p.W_long if c.long else 0) or p.W,
            level_alone=p.fuzzy_level_alone,
            spread=c.spread,
            long=c.long,
            long_table=table_long,
            y_V_open=max(p.y_V_min, OPEN_FACTOR * c.overlap),
        )

    def _init_outputs(self) -> None:
        self.y_C = 0.0
        self.y_hat = 0.0
        self.soft_sensor_active = False
        self.fault_detected = False
        self.fault_class = 0
        # the producers' own lists (updated in place every sample; nothing to copy per step)
        self.r = self.parity.r
        self.r_long = self.parity.rL  # the long window's residuals (Params.W_long)
        self.symptoms = self.diagnoser.symptoms
        self.thr = self.diagnoser.thr  # the current (adaptive) thresholds of r_1..r_5
        self.degrees = self.diagnoser.degrees
        self.theta_pos = [0.0] * 4
        self.theta_neg = [0.0] * 4
        self.G_AB_hat = 0.0
        self.kappa_A_hat = 0.0
        self.v_hat = 0.0
        self.r_V = 0.0
        self.symptom_V = 0
        self.model_valid = False  # the model has not fitted this axis yet (FitMonitor)
        self.second_fault_class = 0  # after the switch: the second fault (after_switch.py)
        self.soft_sensor_healthy = True
        self.y_hat_sigma = 0.0
        self.offset_compensated = False  # y_C = y - y_offset_hat (compensation.py)
        self.y_offset_hat = 0.0
        self.switch_refused = False  # a position-sensor class whose evidence is ambiguous

    @property
    def fault_name(self) -> str:
        return _NAME_OF_CODE.get(self.fault_class, "unknown")

    @property
    def spool_in_doubt(self) -> bool:
        """The spool residual (only with the valve command u) flags y_V this sample: the models that
        read y_V then move while the piston may rest."""
        return self.spool is not None and bool(self.symptom_V)

    def _velocity(self, p_S: float, p_A: float, p_B: float, y_V: float, y: float, dp_A: float) -> float:
        """Eq. (4) with the current estimates (fallback: the commissioned r_2 model)."""
        p = self.params
        est = self.estimator
        ym = p.y_V_max
        if y_V > ym:  # ports fully open
            y_V = ym
        elif y_V < -ym:
            y_V = -ym
        if y_V > 0.0:
            if est.ready_pos:
                a, G, kap = est.a_pos, est.G_pos, est.kappa_pos
                q = (a[0] + y_V * (a[1] + y_V * (a[2] + y_V * a[3]))) * ssqrt(p_S - p_A)
                return (q - G * (p_A - p_B)) / p.A_A - kap * (p.V_0A + p.A_A * y) * dp_A / (p.A_A * p.T_0)
            th = self.parity.theta[1]
            off = 0
            g = ssqrt(p_S - p_A)
        elif y_V < 0.0:
            if est.ready_neg:
                a, G, kap = est.a_neg, est.G_neg, est.kappa_neg
                q = (a[0] + y_V * (a[1] + y_V * (a[2] + y_V * a[3]))) * ssqrt(p_A - p.p_T)
                return (q - G * (p_A - p_B)) / p.A_A - kap * (p.V_0A + p.A_A * y) * dp_A / (p.A_A * p.T_0)
            th = self.parity.theta[1]
            off = N_BRANCH
            g = ssqrt(p_A - p.p_T)
        else:
            th = self.parity.theta[1]
            off = 0
            g = 0.0
        # parity theta are already divided by A_A; valve and leakage columns carry T_0, the
        # compressibility column is per sample; their polynomial is in the opening beyond x0
        x = opening(y_V, self.parity.x0, ym)
        q = (th[off] + x * (th[off + 1] + x * (th[off + 2] + x * th[off + 3]))) * g
        return q - th[off + 4] * (p_A - p_B) - th[off + 5] * (p.V_0A + p.A_A * y) * dp_A / p.T_0

    def step(
        self, p_S: float, p_P: float, p_A: float, p_B: float, T_P: float, y_V: float, y: float, u: float = 0.0
    ) -> None:
        """Process one sample of the seven sensors (SI units) and, with ``Params.u_available``, the
        valve command ``u`` of the previous sample (spool residual). Updates the output attributes."""
        # 1. plausibility (the raw reading of y kept for a compensated offset: compensation.py)
        self._y_raw = y
        (p_S, p_P, p_A, p_B, T_P, y_V, y), invalid_class = self.plausibility.check(p_S, p_P, p_A, p_B, T_P, y_V, y)
        # a reading of y that repeats exactly (a stuck sensor; a live one shows its noise)
        self._y_frozen = self._y_frozen + 1 if y == self._y_prev else 0
        self._y_prev = y
        # 2. detection and diagnosis
        k = self._k
        pb = self.parity
        # after the switch y has failed: the models' chamber volumes V_0 + A y (and their output-error
        # window) take the soft sensor's position of the last sample, not the faulty reading
        y_m = self.after.y_hat if self.soft_sensor_active else y
        r = pb.step(p_S, p_P, p_A, p_B, T_P, y_V, y_m)
        direct = self._direct_class(invalid_class, y_V, u, k)
        # start-up: the plant starts out of equilibrium (pressures not balanced); the
        # residuals are evaluated once their window no longer reaches into that transient
        rL = pb.rL if 0 <= self._n_startup_long <= k else None
        reg, reg_long = self.regimes.update(y_V)
        env = self.envelope
        # pb.step has set T_f (None only before the first sample)
        inside = env.inside(p_S, p_A, p_B, pb.T_f, y_V, pb.D) if env is not None else True  # type: ignore[arg-type]
        # no model has the stop's force (envelope docstring); not before the start-up's end, where a
        # host's placeholder 0.0 is no position (as for the invalid sensors, _direct_class)
        if k >= self._n_startup and at_end(y_m, self.params.stroke):
            inside = False
        env_valid = self.validity.update(inside)
        valid = env_valid and self.fit.fits
        step_ok = self._step_test(p_A, p_B)
        dg = self.diagnoser
        pulse = self._pulse_class(y, step_ok, k, dg.detected, valid)
        direct = direct if direct is not None else pulse
        r_eval = r if k >= self._n_startup else self._zeros
        dg.step(r_eval, y_V, direct, pb.D, rL, pb.DL, reg, reg_long, valid, step_ok)
        if k == self._n_startup - 1:
            # the step test of the first evaluated sample compares with the last start-up sample's
            # residuals, not with the zeros fed meanwhile (else every start would look like a step of y)
            dg._r_prev[:] = r
        if k >= max(self._n_startup, self._n_startup_long):
            self.fit.update(env_valid, not dg.any_symptom, pb.D / pb.W)
        self.model_valid = valid
        detected = dg.detected
        fault_class = dg.fault_class
        self.fault_detected = detected
        # the evidence decides the switch (_may_switch); not from a pulse's sample (its residuals are
        # the cavitating chamber's, its own step test judged another sample)
        if detected and pulse is None:
            self._position_evidence(r, pb.sums[1], valid)
        self.degrees[_I_MODEL] = 0.0 if valid else 1.0
        # 3. estimation on d-delayed data; stops at the first detection
        if self.estimator.active:
            self._estimate(detected, p_S, p_A, p_B, y_V, y, k)
        # 4. soft sensor, and the switch to it (never harm)
        self.fault_class = self._soft_step(p_S, p_A, p_B, y_V, y, detected, fault_class, k, valid)
        self._k = k + 1

    def _step_test(self, p_A: float, p_B: float) -> bool:
        """Whether this sample's step test of y may run (faultmanager.symptoms.chambers_vouch): the
        chambers against the fit's lowest pressure over the window."""
        env = self.envelope
        if env is None:
            return True
        physical = p_A >= env.p_min and p_B >= env.p_min
        self._since_unphysical = self._since_unphysical + 1 if physical else 0
        return chambers_vouch(self._since_unphysical, self.parity.W)

    def _pulse_class(self, y: float, step_ok: bool, k: int, detected: bool, valid: bool) -> str | None:
        """y_offset_pos/neg when the reading stepped m samples back (:class:`.symptoms.ReadingPulse`,
        m = its half-width) where the chambers could not vouch for the residuals' step test, else
        None. Fed every sample until a latched detection (its window is the reading's, whatever is
        diagnosed); a class only before the first detection (a step is the onset of a fault), for a
        stepped sample after the start-up, and while the model is not valid: the never-harm rules then refuse the switch
        (:func:`.position.may_switch`; the soft sensor would integrate the models the cavitation
        broke), so it is reported as ``y_suspect_pos/neg`` and y_C stays y."""
        pt = self.pulse
        # after a latched detection no pulse can give a class again (nothing resets the latch): its
        # window is not kept up any more
        if pt is None or (detected and self.diagnoser.latch):
            return None
        sign = pt.update(y, step_ok)
        if sign == 0 or detected or valid or self.soft.active or k - pt.m < self._n_startup:
            return None
        return "y_offset_pos" if sign > 0 else "y_offset_neg"

    def _direct_class(self, invalid_class: str | None, y_V: float, u: float, k: int) -> str | None:
        """The class diagnosed without the parity rules this sample, or None: an invalid sensor, or
        the spool sensor against the valve drive (a y_V fault moves the five residuals like a y fault,
        every model uses y_V, so its own residual decides it, before the rules could switch y_C to
        a soft sensor that itself integrates a model of y_V)."""
        if invalid_class is not None and k < self._n_startup:
            # Held, not yet diagnosed: hosts may hand over placeholder values before the
            # first real sample (fmpy's SSP master sets every connector to 0.0 at t = 0).
            # A sensor still invalid after the start-up time is diagnosed then.
            invalid_class = None
        sp = self.spool
        if sp is None:
            return invalid_class
        sym_V = sp.update(y_V, u)
        self.r_V = sp.r
        self.symptom_V = sym_V
        # this sample's, before any return: _may_switch reads it too
        self._y_dead = k >= self._n_startup and position.dead_reading(
            self._y_frozen, self.parity.W, self.parity.sums, not sym_V
        )
        if sym_V and invalid_class is None and k >= self._n_startup:
            return "y_V_offset_pos" if sym_V > 0 else "y_V_offset_neg"
        if invalid_class is None and self._y_dead and not self.soft.active:
            return "y_invalid"  # stuck: dead like a lost reading (position.dead_reading)
        return invalid_class

    def _estimate(self, detected: bool, p_S: float, p_A: float, p_B: float, y_V: float, y: float, k: int) -> None:
        est = self.estimator
        if detected:
            est.stop()
            self._refresh()
        else:
            est.push(p_S, p_A, p_B, y_V, y)
            if k % self.params.theta_refresh == 0:
                self._refresh()

    def _position_evidence(self, r: list[float], D_signed: float, valid: bool) -> None:
        """A sample with the equal deflection of a position-sensor pattern: what it shows (a step is
        evidence everywhere; the direction and size of the deflection only where the model vouches).
        After the switch nothing reads it."""
        dg = self.diagnoser
        if self.soft.active or not dg.degrees[_I_Y[0]] + dg.degrees[_I_Y[1]] >= dg.level:
            return
        if valid:
            self.evidence.update((r[0] + r[1] + r[2] + r[3] + r[4]) / 5.0, D_signed, min(dg.thr), dg.jump)
        elif dg.jump:
            self.evidence.step = True

    def _may_switch(self, fault_class: int, valid: bool) -> bool:
        """The never-harm decision of faultmanager.position for a diagnosed position-sensor class."""
        ev = self.evidence
        inv = self.invalid
        inputs_ok = not any(inv[i] for i in _SOFT_INPUTS) and not self.spool_in_doubt
        return position.may_switch(
            position.kind(ev.sign, ev.rho_max, ev.step),
            # a reading found dead after a position class was latched (its offset-like start)
            # is as gone as an invalid one
            fault_class == _Y_INVALID or self._y_dead,
            self.fit.fits,
            valid,
            self.spool is not None,
            inputs_ok,
            self._y_frozen >= self.parity.W,
        )

    def _soft_step(
        self,
        p_S: float,
        p_A: float,
        p_B: float,
        y_V: float,
        y: float,
        detected: bool,
        fault_class: int,
        k: int,
        valid: bool,
    ) -> int:
        """The soft sensor's sample; returns the class to report (a refused switch reports the
        position-sensor class as suspect)."""
        soft = self.soft
        a = self.after
        if not a.active:
            # eq. (4) and the paper's integrator; once the fused soft sensor has taken over (the
            # sample after the switch) nothing reads them any more, and they cost ~4 % of a step
            p_A_prev = self._p_A_prev
            if p_A_prev is None:
                p_A_prev = p_A
            dp_A = p_A - p_A_prev
            self._p_A_prev = p_A
            y_model = soft.y_hat if k > 0 else y
            v = self._velocity(p_S, p_A, p_B, y_V, y_model, dp_A)
            self.v_hat = v
            soft.step(y, v, detected)  # after a detection, eq. (13) takes no new (suspect) position
        refused = False
        if not soft.active and fault_class in _POSITION_SENSOR_CODES:
            if self._may_switch(fault_class, valid):
                soft.switch()
                self._compensate(fault_class)
            else:
                refused = True
        self.switch_refused = refused
        active = soft.active
        y_hat = a.step(self, y_V, y, detected, active, soft.y_hat)
        sigma = a.y_hat_sigma
        comp = self.compensation
        compensated = False
        delta = 0.0
        if comp is not None and comp.on and self._compensated(comp, valid):
            compensated, delta = True, comp.delta
            y_hat, sigma = comp.y_R, comp.sigma
        self.offset_compensated = compensated
        self.y_offset_hat = delta
        self.second_fault_class = a.second_fault_class
        self.soft_sensor_healthy = a.soft_sensor_healthy
        self.y_hat_sigma = sigma
        self.soft_sensor_active = active
        self.y_hat = y_hat
        self.y_C = y_hat if active else y
        deg = self.degrees
        for code, (_s, i_s, i_y) in _SUSPECT.items():
            deg[i_s] = deg[i_y] if refused and fault_class == code else 0.0
        if refused and fault_class in _SUSPECT:
            return _SUSPECT[fault_class][0]
        return fault_class

    def _compensate(self, fault_class: int) -> None:
        """At the switch: re-reference the reading if the evidence is a step of y and the class an
        offset (:mod:`.compensation`); not without a commissioned envelope, whose pulse bound is the
        test of a further step."""
        ev = self.evidence
        if self.pulse is None:
            return
        if compensable(position.kind(ev.sign, ev.rho_max, ev.step), _NAME_OF_CODE[fault_class], self._y_frozen):
            p = self.params
            # (the soft sensor after the switch starts from eq. 13's start value, whose sigma is this one)
            self.compensation = OffsetCompensation(self.pulse.bound, p.stroke, self.after.y_hat_sigma, p.y_margin)

    def _compensated(self, comp: OffsetCompensation, valid: bool) -> bool:
        """This sample's tests of the re-referenced reading; whether y_C is still y_R."""
        a = self.after
        sl = a.second
        if sl.detected or sl.latched:
            comp.S = 0.0  # the models' disagreement is the second fault's, not the reading's
        vouched = valid and a.soft_sensor_healthy and a.faulty is None and not (sl.detected or sl.latched)
        # a y_V in doubt moves the models while the piston rests (position.dead_reading)
        spool_ok = a.faulty != "y_V" and not self.spool_in_doubt
        pb = self.parity
        # (the repeats are counted on the plausible reading, which repeats its last valid value while
        # the raw one is implausible: an offset sensor beyond the stroke at a stop is not dead)
        dead = not self.invalid[6] and position.dead_reading(self._y_frozen, pb.W, pb.sums, spool_ok)
        try:
            y_raw = float(self._y_raw)
        except (TypeError, ValueError):
            y_raw = nan  # what a host hands over that is no number is no reading (as for plausibility)
        return comp.step(y_raw, dead, spool_ok, a.y_hat, a.d_F, a.sigma_model, vouched)

    def _refresh(self) -> None:
        est = self.estimator
        # the commissioned fault-free chamber-A model (r_2, eq. 10) at the current temperature
        # is the estimators' prior: it holds the valve curve where the data do not excite it
        est.set_prior(self.parity.theta[1], self.parity.x0)
        est.refresh()
        self.theta_pos = list(est.a_pos)
        self.theta_neg = list(est.a_neg)
        self.G_AB_hat = est.G_AB
        self.kappa_A_hat = est.kappa_A
