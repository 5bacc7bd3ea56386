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
from math import isfinite
import warnings

from .classes import CLASSES, INVALID_CLASS, POSITION_SENSOR_CLASSES, SENSORS
from .estimator import ValveEstimator
from .fuzzy import Diagnoser, physics_table
from .model import ssqrt
from .parity import ParityBank, ParitySet, load_commissioning, nominal_theta
from .params import Params
from .softsensor import SoftSensor
from .spool import SpoolResidual

_NAME_OF_CODE = {c: n for c, n in CLASSES}
#: codes of the classes that switch y_C to the soft sensor
_POSITION_SENSOR_CODES = frozenset(c for c, n in CLASSES if n in POSITION_SENSOR_CLASSES)
_ALL_VALID = (False,) * 7


def _load_table(path):
    """(short-window table, long-window table or None) of a symptom-table file."""
    import json

    with open(path) as f:
        data = json.load(f)
    table = data.get("table", data)

    def rows(t):
        return {name: {"pos": tuple(row["pos"]), "neg": tuple(row["neg"])} for name, row in t.items()}

    long = data.get("table_long") if "table" in data else None
    return rows(table), (rows(long) if long else None)


class Manager:
    """Fault management of one hydraulic servo axis (see the package docstring)."""

    _limits_finite = False      # set in __init__ (a state pickled without it takes the per-sensor path)

    def __init__(self, params=None):
        p = params if params is not None else Params()
        self.params = p
        # commissioning: temperature-dependent parity parameters and thresholds
        path = p.commissioning_path()
        thresholds = None
        spread = None
        long = None             # the long window's thresholds (only from a file commissioned with W_long)
        self.commissioned = False
        try:
            data = load_commissioning(path)
        except FileNotFoundError:
            data = None
        if data is not None:
            if int(data.get("W", p.W)) != int(p.W) and p.thresholds is None:
                raise ValueError(f"{path} was commissioned with W = {data['W']}, Params.W = {p.W}: "
                                 "commission again or give thresholds")
            pset = ParitySet(data["temperatures"], data["theta"])
            overlap = float(data.get("y_V_overlap", 0.0))
            thresholds = data["thresholds"]
            slopes = data.get("threshold_slopes")
            if "spread_threshold" in data:
                spread = (data["spread_threshold"], data.get("spread_slope", 0.0))
            if p.W_long and int(data.get("W_long", 0)) == int(p.W_long) and "long_thresholds" in data:
                long = {"thresholds": data["long_thresholds"], "slopes": data["long_threshold_slopes"],
                        "spread": (data["long_spread_threshold"], data["long_spread_slope"]),
                        "W": int(p.W_long)}
            self.commissioned = True
        else:
            if p.commissioning_file:
                raise FileNotFoundError(path)
            warnings.warn("no commissioning data: nominal parity parameters and thresholds", stacklevel=2)
            pset = ParitySet([313.15], [nominal_theta(p)])
            overlap = 0.0
            thresholds = [1e-3 * p.W / 50.0] * 5
            slopes = [0.2] * 5
        if p.thresholds is not None:
            thresholds = list(p.thresholds)
            slopes = None
            spread = None       # the commissioned spread bound belongs to the commissioned thresholds
            long = None
        if p.threshold_slopes is not None:
            slopes = list(p.threshold_slopes)
        if p.spread_threshold > 0.0:
            spread = (p.spread_threshold, p.spread_slope)
        self.spread = spread
        self.long = long
        self.thresholds = [float(t) for t in thresholds]
        self.threshold_slopes = [float(t) for t in slopes] if slopes is not None else [0.0] * 5
        tpath = p.symptom_table_path()
        table = None
        table_long = None
        if tpath is not None:
            try:
                table, table_long = _load_table(tpath)
            except FileNotFoundError:
                if p.symptom_table_file:
                    raise
        if table is None:
            table = physics_table()
        self.parity = ParityBank(p, pset, overlap=overlap)
        self.diagnoser = Diagnoser(self.thresholds, table, level=p.fuzzy_level, width=p.fuzzy_width,
                                   settle=p.direction_settle or p.W, latch=p.latch, y_V_min=p.y_V_min,
                                   slopes=self.threshold_slopes, margin=p.diagnosis_margin,
                                   dwell=p.diagnosis_dwell or p.W,
                                   tie_dwell=p.tie_break_dwell or (p.W_long if long else 0) or p.W,
                                   level_alone=p.fuzzy_level_alone,
                                   spread=spread, long=long,
                                   long_table=table_long)
        self.estimator = ValveEstimator(p)
        self.soft = SoftSensor(p.T_0, p.d, p.stroke)
        self.spool = SpoolResidual(p) if p.u_available else None
        # plausibility limits and last valid values
        pmax = p.p_max_factor * p.p_sensor_range
        ymin, ymax = -p.y_margin, p.stroke + p.y_margin
        yvm = p.y_V_factor * p.y_V_max
        self._limits = ((p.p_min, pmax), (p.p_min, pmax), (p.p_min, pmax), (p.p_min, pmax),
                        (p.T_P_min, p.T_P_max), (-yvm, yvm), (ymin, ymax))
        self._last = [p.p_S_nom, p.p_S_nom, 0.5 * p.p_S_nom, 0.5 * p.p_S_nom, 313.15, 0.0, 0.5 * p.stroke]
        self._first_valid = [False] * 7
        # the fast path of the plausibility test needs finite limits (see step)
        self._limits_finite = all(isfinite(b) for lim in self._limits for b in lim)
        self.invalid = [False] * 7
        self._p_A_prev = None
        self._k = 0
        self._n_startup = int(round(p.t_startup / p.T_0))
        # the long window is evaluated once it no longer reaches into the start transient
        self._n_startup_long = self._n_startup + max(0, int(p.W_long) - int(p.W)) if long else -1
        self._zeros = [0.0] * 5
        # outputs
        self.y_C = 0.0
        self.y_hat = 0.0
        self.soft_sensor_active = False
        self.fault_detected = False
        self.fault_class = 0
        # the producers' own lists (updated in place every sample; nothing to copy per step)
        self.r = self.parity.r
        self.r_long = self.parity.rL          # the long window's residuals (Params.W_long)
        self.symptoms = self.diagnoser.symptoms
        self.thr = self.diagnoser.thr         # the current (adaptive) thresholds of r_1..r_5
        self.degrees = self.diagnoser.degrees
        self.theta_pos = [0.0] * 4
        self.theta_neg = [0.0] * 4
        self.G_AB_hat = 0.0
        self.kappa_A_hat = 0.0
        self.v_hat = 0.0
        self.r_V = 0.0
        self.symptom_V = 0

    @property
    def fault_name(self):
        return _NAME_OF_CODE.get(self.fault_class, "unknown")

    def _velocity(self, p_S, p_A, p_B, y_V, y, dp_A):
        """Eq. (4) with the current estimates (fallback: the commissioned r_2 model)."""
        p = self.params
        est = self.estimator
        ym = p.y_V_max
        if y_V > ym:            # ports fully open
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
            off = 7
            g = ssqrt(p_A - p.p_T)
        else:
            th = self.parity.theta[1]
            off = 0
            g = 0.0
        # parity theta are already divided by A_A; valve and leakage columns carry T_0, the
        # compressibility column is per sample
        q = (th[off] + y_V * (th[off + 1] + y_V * (th[off + 2] + y_V * th[off + 3]))) * g
        return q - th[off + 4] * (p_A - p_B) - th[off + 5] * (p.V_0A + p.A_A * y) * dp_A / p.T_0

    def step(self, p_S, p_P, p_A, p_B, T_P, y_V, y, u=0.0):
        """Process one sample of the seven sensors (SI units) and, with ``Params.u_available``, the
        valve command ``u`` of the previous sample (spool residual). Updates the output attributes."""
        # 1. plausibility. Fast path: all seven convert to float and lie within their (finite)
        # limits, which is the per-sensor test below (a NaN fails every comparison, an infinity
        # the finite bounds); anything else goes through the per-sensor loop.
        invalid_class = None
        try:
            a0 = float(p_S)
            a1 = float(p_P)
            a2 = float(p_A)
            a3 = float(p_B)
            a4 = float(T_P)
            a5 = float(y_V)
            a6 = float(y)
            fast = self._limits_finite
        except (TypeError, ValueError):
            fast = False
        if fast:
            (l0, h0), (l1, h1), (l2, h2), (l3, h3), (l4, h4), (l5, h5), (l6, h6) = self._limits
            fast = (l0 <= a0 <= h0 and l1 <= a1 <= h1 and l2 <= a2 <= h2 and l3 <= a3 <= h3
                    and l4 <= a4 <= h4 and l5 <= a5 <= h5 and l6 <= a6 <= h6)
        if fast:
            p_S, p_P, p_A, p_B, T_P, y_V, y = a0, a1, a2, a3, a4, a5, a6
            self._last[:] = (a0, a1, a2, a3, a4, a5, a6)
            self.invalid[:] = _ALL_VALID
        else:
            vals = [p_S, p_P, p_A, p_B, T_P, y_V, y]
            last = self._last
            lim = self._limits
            inv = self.invalid
            for i in range(7):
                v = vals[i]
                try:
                    v = float(v)
                    ok = isfinite(v) and lim[i][0] <= v <= lim[i][1]
                except (TypeError, ValueError):
                    ok = False
                if ok:
                    last[i] = v
                    vals[i] = v
                    inv[i] = False
                else:
                    vals[i] = last[i]
                    inv[i] = True
                    if invalid_class is None:
                        invalid_class = INVALID_CLASS[SENSORS[i]]
            p_S, p_P, p_A, p_B, T_P, y_V, y = vals

        # 2. detection and diagnosis
        pb = self.parity
        r = pb.step(p_S, p_P, p_A, p_B, T_P, y_V, y)
        dg = self.diagnoser
        k = self._k
        if invalid_class is not None and k < self._n_startup:
            # Held, not yet diagnosed: hosts may hand over placeholder values before the
            # first real sample (fmpy's SSP master sets every connector to 0.0 at t = 0).
            # A sensor still invalid after the start-up time is diagnosed then.
            invalid_class = None
        # start-up: the plant starts out of equilibrium (pressures not balanced); the
        # residuals are evaluated once their window no longer reaches into that transient
        rL = pb.rL if 0 <= self._n_startup_long <= k else None
        # the spool sensor against the valve drive: a y_V fault moves the five residuals like a
        # y fault (every model uses y_V), so its own residual decides it, before the rules could
        # switch y_C to a soft sensor that itself integrates a model of y_V
        direct = invalid_class
        sp = self.spool
        if sp is not None:
            sym_V = sp.update(y_V, u)
            self.r_V = sp.r
            self.symptom_V = sym_V
            if sym_V and direct is None and k >= self._n_startup:
                direct = "y_V_offset_pos" if sym_V > 0 else "y_V_offset_neg"
        dg.step(r if k >= self._n_startup else self._zeros, y_V, direct, pb.D, rL, pb.DL)
        detected = dg.detected
        fault_class = dg.fault_class
        self.fault_detected = detected
        self.fault_class = fault_class

        # 3. estimation on d-delayed data; stops at the first detection
        est = self.estimator
        if est.active:
            if detected:
                est.stop()
                self._refresh()
            else:
                est.push(p_S, p_A, p_B, y_V, y)
                if k % self.params.theta_refresh == 0:
                    self._refresh()

        # 4. soft sensor
        p_A_prev = self._p_A_prev
        if p_A_prev is None:
            p_A_prev = p_A
        dp_A = p_A - p_A_prev
        self._p_A_prev = p_A
        soft = self.soft
        y_model = soft.y_hat if k > 0 else y
        v = self._velocity(p_S, p_A, p_B, y_V, y_model, dp_A)
        self.v_hat = v
        soft.step(y, v, detected)      # after a detection, eq. (13) takes no new (suspect) position
        if not soft.active and fault_class in _POSITION_SENSOR_CODES:
            soft.switch()
        active = soft.active
        y_hat = soft.y_hat
        self.soft_sensor_active = active
        self.y_hat = y_hat
        self.y_C = y_hat if active else y
        self._k = k + 1

    def _refresh(self):
        est = self.estimator
        # the commissioned fault-free chamber-A model (r_2, eq. 10) at the current temperature
        # is the estimators' prior: it holds the valve curve where the data do not excite it
        est.set_prior(self.parity.theta[1], self.parity.x0)
        est.refresh()
        self.theta_pos = list(est.a_pos)
        self.theta_neg = list(est.a_neg)
        self.G_AB_hat = est.G_AB
        self.kappa_A_hat = est.kappa_A
