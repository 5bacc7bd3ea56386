"""Never harm: when a diagnosed position-sensor fault may hand y_C to the soft sensor (pure functions).

The FaultManager's only authority over the axis is y_C, so it switches only
when the evidence excludes every explanation under which the soft sensor
would be wrong (docs/core.md, "Never harm"). An error of y enters the five
residuals identically; so does, nearly, an error of the flow model that every
residual and the soft sensor share:

* a valve flow off by a fraction eps makes every model travel (1 + eps) times
  the true travel: r = y(k) - y(k - W) - model = -eps/(1 + eps) D_s, with D_s
  the model's signed travel in the window. The residual follows the sign of
  the motion, and so does a gain error of y. A soft sensor integrating that
  model is wrong by the same eps;
* a drift of y adds the same rate whatever the motion: the residual keeps its
  sign in both directions and shows at standstill too. Without the valve
  command u, an offset of the spool sensor y_V does the same (the model's
  flow at rest is no longer zero), so a drift is unambiguous only with u;
* a stuck y gives r = -D_s (|rho| = 1 with rho = r / D_s): no plausible model
  error is that large, so a gross |rho| is unambiguous - over a window in which
  the model travelled far (``D_GROSS``): over a short travel a leakage's creep
  or the model's error at rest is as large as the travel itself - and only while
  y_V is vouched for: without u, an offset of the spool sensor of 5-10 % of its
  range makes the model travel while the piston rests (|rho| near 1; it switched
  y_C and drove a healthy axis 93-109 mm RMS off in the never-harm campaign).
  Without u, a gross deflection switches only when the reading of y repeated
  exactly over the window (a stuck sensor; a live one shows its noise);
* an internal leakage deflects the five residuals nearly together too (the
  chamber-B models A_A / A_B = 1.7 times the chamber-A ones), in the same sign
  in both directions under a steady load, and at standstill: like a drift. So a
  drift-like deflection is never unambiguous (leakage 0.6 switched y_C so);
* a step of y shows its whole size in one sample in all five residuals
  (:func:`faultmanager.symptoms.all_stepped`): unambiguous everywhere.

:class:`PositionEvidence` keeps, for the samples whose residuals show the
equal deflection, the sign of the deflection per motion direction of the model
(extending, retracting, standstill) and the largest |rho|; :func:`kind`
classifies it, :func:`may_switch` decides.
"""

STEP, DRIFT, SCALE, GROSS = "step", "drift", "scale", "gross"

#: |rho| beyond which no plausible error of the flow model explains the deflection (a catalogue
#: valve's flow tolerance is +-10 %, the temperature and the load move it by a few % more)
RHO_GROSS = 0.5
#: [m] the model's travel in the window above which rho counts (stuck y: the loop drives the axis on)
D_GROSS = 2e-3


class PositionEvidence:
    """The equal deflections of the five residuals, per motion direction of the model."""

    def __init__(self) -> None:
        self.sign = {1: 0, -1: 0, 0: 0}  # deflection sign seen while the model extends/retracts/rests
        self.rho_max = 0.0
        self.step = False

    def reset(self) -> None:
        self.__init__()  # type: ignore[misc]  # re-runs this class's own __init__ (no subclass overrides it)

    def update(self, r_mean: float, D_signed: float, still: float, stepped: bool) -> None:
        """One sample whose five residuals deflect together (mean ``r_mean``); ``D_signed``: the
        model's signed travel in the window; ``still``: |D_signed| below it counts as standstill;
        ``stepped``: the five stepped together in this sample."""
        if stepped:
            self.step = True
        s = 1 if r_mean > 0.0 else -1
        if -still < D_signed < still:
            self.sign[0] = s
            return
        direction = 1 if D_signed > 0.0 else -1
        self.sign[direction] = s
        if D_signed >= D_GROSS or D_signed <= -D_GROSS:
            rho = r_mean / D_signed
            rho = rho if rho >= 0.0 else -rho
            if rho > self.rho_max:
                self.rho_max = rho


def kind(sign: dict[int, int], rho_max: float, step: bool, rho_gross: float = RHO_GROSS) -> str | None:
    """What the evidence shows: STEP, GROSS (|rho| beyond any model error), DRIFT (the same sign in
    both directions, or at standstill), SCALE (the sign follows the motion: a gain of y or a flow
    model off), or None (one direction seen only)."""
    if step:
        return STEP
    if rho_max >= rho_gross:
        return GROSS
    if sign[0] != 0 or (sign[1] != 0 and sign[1] == sign[-1]):
        return DRIFT
    if sign[1] != 0 and sign[-1] != 0:
        return SCALE
    return None


def dead_reading(n_frozen: int, W: int, travel: "list[float]", spool_vouched: bool) -> bool:
    """Whether the reading of y is dead without any model fit: it repeated exactly for the window's
    W samples (``n_frozen``; a live sensor shows its noise) while every one of the five models
    travelled at least D_GROSS the same way in that window (``travel``: their signed travels; a
    piston at rest or held at an end stop gives the models no flow). ``spool_vouched``: the spool
    residual vouches for y_V (u connected, no symptom): an offset of y_V makes the models travel
    while the piston rests, where a quantized healthy y repeats its reading.

    A stuck y is then ``y_invalid`` like a lost one, also where the model does not vouch for the
    residuals (outside the envelope, cold oil before the fit): there the GROSS rule waits for
    ``valid`` and ``fits`` while the loop drives the axis on the frozen reading (77-163 mm RMS off
    in 15 of 20 operating states, docs/results/envelope.md)."""
    if n_frozen < W or not spool_vouched:
        return False
    if travel[0] >= D_GROSS:
        return all(t >= D_GROSS for t in travel)
    if travel[0] <= -D_GROSS:
        return all(t <= -D_GROSS for t in travel)
    return False


def may_switch(
    evidence: str | None,
    invalid_y: bool,
    fits: bool,
    valid: bool,
    u_available: bool,
    inputs_ok: bool,
    y_frozen: bool = False,
) -> bool:
    """Whether y_C may come from the soft sensor now (see the module docstring).

    ``invalid_y``: the reading of y is gone (non-finite or impossible): the soft sensor is the only
    position left. Otherwise the model must have fitted this axis (``fits``) and the soft sensor's
    own inputs must not be in doubt (``inputs_ok``); a step is unambiguous anywhere; a gross
    deflection inside the commissioned envelope (``valid``) when the spool residual vouches for
    y_V (``u_available``) or the reading of y repeated exactly over the window (``y_frozen``: a
    stuck sensor). A drift is never unambiguous: without u an offset of y_V, and with u still an
    internal leakage deflects the residuals the same way."""
    if invalid_y:
        return True
    if not (fits and inputs_ok):
        return False
    if evidence == STEP:
        return True
    return valid and evidence == GROSS and (u_available or y_frozen)


class FitMonitor:
    """Whether the commissioned model has fitted this axis: ``fits`` once it ran ``n_fit`` samples
    inside the envelope with no symptom and the model travelled ``travel_fit`` [m] meanwhile (a
    standing axis shows nothing of its model). A symptom before that starts the stretch again: a model
    that does not fit (another valve, a mismatched plant) never gets there."""

    def __init__(self, n_fit: int, travel_fit: float) -> None:
        self.n_fit = int(n_fit)
        self.travel_fit = float(travel_fit)
        self.n = 0
        self.travel = 0.0
        self.fits = False

    def update(self, valid: bool, quiet: bool, travel: float) -> bool:
        if self.fits:
            return True
        if not quiet:
            self.n, self.travel = 0, 0.0
        elif valid:
            self.n += 1
            self.travel += travel
        self.fits = self.n >= self.n_fit and self.travel >= self.travel_fit
        return self.fits
