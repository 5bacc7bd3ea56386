"""A diagnosed offset of y accommodated by re-referencing the reading (beyond the paper).

The paper replaces a faulty y by the soft sensor for good. For an offset that is more than the
fault asks for: a sensor that stepped by Delta in one sample still measures every motion of the
piston, while the soft sensor integrates model velocities whose error grows without bound (the
loop parks the spool where the models and the valve disagree most, the overlap's edge: 3.5-22 mm
in 10 minutes, docs/results/degraded.md). So when the evidence of the switch is a step
(:data:`.position.STEP`: all five residuals stepped together in one sample) and the class is
``y_offset_pos/neg``, the consolidated position is the reading less the offset,

    y_R(k) = y(k) - Delta_hat,
    Delta_hat = (1/n) sum_{m < n} (y(k_s + m) - y_model(k_s + m)),   n <= N_REF,

with y_model the soft sensor's own estimate (:mod:`.after_switch`), which starts at eq. (13)'s
start value: the position integrated from before the onset, so Delta_hat is the step's size
(averaged over N_REF samples against the sensor's noise).

**The reading must stay what the diagnosis says it is** (an offset and nothing else). y_R is
given up for good, y_C falling back to y_model, on any of

* the reading lost: non-finite, or impossible once re-referenced (y_R beyond the stroke by more
  than the plausibility's margin; the raw reading of an offset sensor at an end stop lies beyond
  it by the offset, which the first level's plausibility calls invalid), or dead: repeated exactly
  over the first level's window while the models travelled (:func:`.position.dead_reading`), or
  over at least :data:`N_FROZEN` samples while the models travelled more than :data:`D_FROZEN`
  (:func:`frozen`; a live sensor shows its noise, a stuck one followed by the loop ran 13 mm off
  before the window's test). Both need the spool sensor vouched for (a y_V fault moves the models
  while the piston rests, where a quantized reading repeats); neither depends on how long ago the
  switch was;
* a further step: the reading's one-sample increment against the models' beyond ``bound`` (the
  first level's pulse bound, :data:`.symptoms.PULSE_FACTOR` times the envelope's fastest travel
  per sample: no motion of the axis is that fast);
* a disagreement with y_model, in sigmas of the two estimates together,

      z(k) = |y_R(k) - y_model(k)| / sqrt(sigma_R^2 + sigma_model(k)^2),

  beyond :data:`Z_HARD` in one sample, or persisting beyond Z_GATE: the one-sided CUSUM
  S(k) = max(0, S(k-1) + z(k) - Z_GATE) beyond :data:`S_TRIP`. sigma_model is the models'
  calibrated 1-sigma (:class:`.drift_bound.Uncertainty`: 3 sigma covers their error in >= 99 % of
  samples), sigma_R the re-referenced reading's. A gain or drift of y that follows the offset, or
  noise added to it, disagrees with the models by more than their own uncertainty; a model
  excursion beyond 3 sigma of a few samples does not. These tests only run while the models can
  vouch (the first level's model valid, no second-level detection, ``soft_sensor_healthy``): a
  second fault takes the reference away, never the reading (no pressure or spool sensor enters
  it).

The uncertainty reported with y_R grows with that disagreement,

    sigma(k) = sqrt(sigma_R^2 + (e(k) / Z_GATE)^2),   e = y_R - y_model,

so that its Z_GATE sigma always reaches the model's estimate: a slow change of the reading that
the tests have not yet caught widens it as the reading departs from the models.

Known limits (docs/core.md): sigma_model grows with the time since the switch, so the disagreement
test catches a slow change of the reading later the longer it has run, and after a latched second
fault it does not run at all; a windowed test of the reading's travel against the models' is the
next step.

The harm it can do is bounded by what it re-references: a switch on a healthy reading (a
misdiagnosis) gives y_C = y minus the models' error at the switch, a constant, where the
integrating soft sensor would drift on.
"""

from math import inf, isfinite, sqrt

from .drift_bound import SIGMA_Y

#: samples after the switch over which Delta_hat is averaged: the sensor's noise (a few um) falls
#: by sqrt(N_REF) while the models' drift over 20 ms stays below a micrometre at the speeds where it
#: is worst (0.6-0.8 mm/s at the overlap's edge)
N_REF = 20
#: the disagreement that counts, in sigmas of the two estimates together (the sigma output's 3-sigma
#: coverage)
Z_GATE = 3.0
#: the CUSUM's trip, in sigma-samples: a disagreement of 4 sigma held for 0.5 s at T_0 = 1 ms (the
#: second level's N_UNKNOWN)
S_TRIP = 500.0
#: a disagreement no excursion of the models reaches within their calibration (twice the coverage's
#: 3 sigma): given up in its sample
Z_HARD = 6.0
#: samples of an exactly repeated reading over which the models' travel is judged (a live sensor's
#: noise of a few um changes the reading nearly every sample)
N_FROZEN = 10
#: [m] the models' travel meanwhile that a repeated reading contradicts: 30 times the sensor's noise
#: (drift_bound.SIGMA_Y), 10 times what the models' error of ~1 % of the travel reaches over it; a
#: fixed local bound, not the models' sigma since the switch, which grows with time (3 sigma: 3.7 mm
#: a minute after the switch)
D_FROZEN = 1e-4


def compensable(evidence: str | None, class_name: str, n_frozen: int) -> bool:
    """Whether a switch may re-reference the reading: the evidence is a step of y, the class an
    offset of y, and the reading changed in the switch's sample (``n_frozen``: samples it has
    repeated exactly). A stuck, lost or drifting reading carries no motion, or not only the step;
    a reading that stuck at speed steps against the models as an offset does (the five residuals
    stepped together on a 0.16 m/s sine), and 8 ms later, at the switch, it has repeated."""
    return evidence == "step" and class_name in ("y_offset_pos", "y_offset_neg") and n_frozen == 0


def cusum(S: float, z: float, z_gate: float = Z_GATE) -> float:
    """One step of the one-sided CUSUM of the normalised disagreement ``z`` beyond ``z_gate``."""
    S += z - z_gate
    return S if S > 0.0 else 0.0


def frozen(n_frozen: int, travel: float) -> bool:
    """Whether a reading repeated exactly for ``n_frozen`` >= N_FROZEN samples while y_model moved by
    ``travel`` (over those samples) beyond D_FROZEN."""
    return n_frozen >= N_FROZEN and (travel if travel >= 0.0 else -travel) > D_FROZEN


def stepped(dy: float, d_model: float, bound: float) -> bool:
    """Whether the reading stepped in this sample: its increment ``dy`` against the models'
    ``d_model`` beyond ``bound``."""
    e = dy - d_model
    return e > bound or e < -bound


class OffsetCompensation:
    """y_R = y - Delta_hat and the tests that give it up (see the module docstring)."""

    def __init__(self, bound: float, stroke: float, sigma_0: float, margin: float) -> None:
        self.bound = float(bound) if bound > 0.0 else inf
        self.stroke = float(stroke)
        self.margin = float(margin)  # y_R may leave [0, stroke] by this much (Params.y_margin)
        self.sigma_0 = float(sigma_0)  # y_model's at the switch (eq. 13's start value): Delta_hat carries it
        self.n = 0
        self.delta = 0.0  # Delta_hat
        self._m2 = 0.0  # sum of squared deviations of y - y_model over the reference (Welford)
        self.S = 0.0
        self.on = True
        self.reason = ""  # why it was given up
        self.sigma_R = self.sigma_0  # the re-referenced reading's own
        self.sigma = self.sigma_0  # reported: sigma_R and the disagreement (module docstring)
        self._y_prev: float | None = None
        self._n_frozen = 0
        self._travel_frozen = 0.0  # y_model's travel while the reading repeated

    def step(
        self,
        y: float,
        y_dead: bool,
        spool_vouched: bool,
        y_model: float,
        d_model: float,
        sigma_model: float,
        vouched: bool,
    ) -> bool:
        """One sample after the switch; returns whether y_R (:attr:`y_R`) still holds.

        ``y``: the raw reading (not the plausibility's replacement); ``y_dead``: it is dead this
        sample (:func:`.position.dead_reading`); ``spool_vouched``: no doubt on y_V (the frozen
        test); ``d_model``: y_model's fused increment of this sample; ``vouched``: the models may
        judge the reading (module docstring)."""
        if not self.on:
            return False
        if not isfinite(y):
            return self._give_up("lost")
        if y_dead:
            return self._give_up("dead")
        y_prev, self._y_prev = self._y_prev, y
        if y_prev is not None:
            if stepped(y - y_prev, d_model, self.bound):
                return self._give_up("step")
            if y == y_prev:
                self._n_frozen += 1
                self._travel_frozen += d_model
                if spool_vouched and frozen(self._n_frozen, self._travel_frozen):
                    return self._give_up("frozen")
            else:
                self._n_frozen, self._travel_frozen = 0, 0.0
        e = y - y_model
        if self.n < N_REF:
            self.n += 1
            dev = e - self.delta
            self.delta += dev / self.n
            self._m2 += dev * (e - self.delta)
            var = self._m2 / (self.n - 1) if self.n > 1 else SIGMA_Y * SIGMA_Y
            self.sigma_R = sqrt(self.sigma_0 * self.sigma_0 + max(var, SIGMA_Y * SIGMA_Y) * (1.0 + 1.0 / self.n))
        y_R = y - self.delta
        if not -self.margin <= y_R <= self.stroke + self.margin:
            return self._give_up("lost")
        e -= self.delta
        s_R = self.sigma_R
        self.sigma = sqrt(s_R * s_R + (e / Z_GATE) ** 2)
        if vouched:
            sigma = sqrt(s_R * s_R + sigma_model * sigma_model)
            z = (e if e >= 0.0 else -e) / sigma
            self.S = cusum(self.S, z)
            if z > Z_HARD or self.S > S_TRIP:
                return self._give_up("disagrees with the models")
        return True

    @property
    def y_R(self) -> float:
        """The re-referenced reading, clipped to the stroke (as the soft sensor)."""
        v = (self._y_prev if self._y_prev is not None else 0.0) - self.delta
        return 0.0 if v < 0.0 else (self.stroke if v > self.stroke else v)

    def _give_up(self, reason: str) -> bool:
        self.on = False
        self.reason = reason
        return False
