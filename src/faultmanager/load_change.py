"""A chamber-pressure offset or a load change: the flow balances judge the force balance (beyond the paper).

After the switch the force balance (:mod:`.force`) is the only residual that tells a p_A
fault from a p_B fault, and it is blind to the cause of a change of p_A A_A - p_B A_B: a
load step of 3900 N (25 % of p_S A_A) and an offset of 25 bar on p_A shift it alike. The
flow balances are not. An offset of a chamber's sensor changes that chamber's edge flow as
the models compute it, and with it r_AB (:mod:`.second_level`, chamber A minus chamber B);
a real change of the chamber pressures is what the models' own pressures say, and r_AB
stays at zero. With the edge law Q ~ sqrt(dp) a reading off by delta changes a model's
increment by

    d(dyhat_i) = dyhat_i s_i delta / (2 dp_i),

s_i = d(dp_i)/dp the sign of the sensor in the edge's pressure drop (extending: chamber A fed,
dp = p_sup - p_A, s = -1; chamber B to tank, dp = p_B - p_T, s = +1; retracting the other way
round). The force balance gives the offset each hypothesis needs, delta_A = r_F / A_A on p_A
and delta_B = -r_F / A_B on p_B, so each predicts its own r_AB increments

    e_A(k) = g_A(k) delta_A,   e_B(k) = -g_B(k) delta_B,   g = mean_i dyhat_i s_i / (2 dp_i)

over the chamber's models (:func:`sensitivities`; e_B enters r_AB with minus). Summed from
the detection on and set against the r_AB that was seen (:class:`OffsetTest`), a hypothesis
is contradicted when the sums disagree by more than a tolerance, and confirmed when r_AB saw
more than the models' own disagreement and nearer the prediction than zero, the load
change's prediction (:func:`verdict`). A load step at 30-50 mm/s
predicts 1.5-2.5 mm within 0.2 s where r_AB saw nothing; a 1 % FS offset of p_A (1.6 bar, 2
% of the drop of ~50 bar at the edge) is confirmed once about 0.2 mm of the fed chamber's travel
difference has shown, ~30 mm of stroke. At standstill or at a closed valve nothing is
decided (the flows are zero whatever the readings).

The two hypotheses' predictions are proportional, whatever the load: with matched edges (the
valve's four edges alike) the flows in and out are A_A v and A_B v through the same law, so the
drops of the fed and the draining edge stand in the ratio alpha^2 = (A_B / A_A)^2 in both
directions, g_B / g_A = -1 / alpha^2, and e_B / e_A = -1 / alpha^3 (-4.9 on the project's
cylinder; median -4.68, 5-95 % -5.87 ... -3.97 over 140 latches of campaigns/
second_fault_loads.toml at seeds 1911 and 2207). r_AB's course therefore never tells p_A from
p_B: only r_F's sign does, through the sizes delta_A and delta_B. A force level learned at another
load than the present one (a load step while the other direction moved) flips that sign, and the
chamber is swapped (Stop 30 in docs/results/degraded.md); nothing in the flows can catch it.

The linear law is an approximation (the laminar edge near dp = 0 and the compressibility and
leakage terms are left out; a large delta is not small against dp): the tolerance grows with
the prediction (:data:`REL_TOL`) and with the travel (:data:`TRAVEL_TOL`); drops below
:data:`DP_MIN` are read as DP_MIN (a cavitating chamber's sensitivity would be unbounded).
"""

from collections.abc import Sequence

from .velocity_models import USES, fuse

#: [Pa] the smallest edge pressure drop the sensitivity reads (below it: DP_MIN)
DP_MIN = 5e5
#: part of the prediction the sums may miss it by (the linearised edge law, a delta not small)
REL_TOL = 0.3
#: [m/m] fault-free disagreement of the two chambers' models per metre of fused travel
TRAVEL_TOL = 0.01
#: verdicts of :func:`verdict`
CONTRADICTED, UNDECIDED, CONFIRMED = -1, 0, 1


def sensitivities(dc: Sequence[float], d: int, p_sup: float, p_A: float, p_B: float, p_T: float) -> tuple[float, float]:
    """(g_A, g_B): per pascal of an offset of p_A (of p_B), the change of the mean increment of
    chamber A's (B's) models in this sample (module docstring); ``d``: 0 extending, 1
    retracting, -1 at null (0, 0)."""
    if d == 0:  # A fed, B to tank
        dp_A, dp_B = p_sup - p_A, p_B - p_T
        s_A, s_B = -1.0, 1.0
    elif d == 1:  # A to tank, B fed
        dp_A, dp_B = p_A - p_T, p_sup - p_B
        s_A, s_B = 1.0, -1.0
    else:
        return 0.0, 0.0
    # each chamber's models are the ones that read its pressure (velocity_models.USES)
    m_A, m_B = fuse(dc, USES["p_A"][d]), fuse(dc, USES["p_B"][d])
    dp_A = dp_A if dp_A > DP_MIN else DP_MIN
    dp_B = dp_B if dp_B > DP_MIN else DP_MIN
    return s_A * m_A / (2.0 * dp_A), s_B * m_B / (2.0 * dp_B)


def verdict(seen: float, predicted: float, base: float) -> int:
    """The r_AB ``seen`` against the one a hypothesis ``predicted`` (both summed over the same
    samples), ``base`` the models' own disagreement over them: CONTRADICTED when the two differ by
    more than ``base`` + REL_TOL |predicted|; CONFIRMED when more than ``base`` was seen and it lies
    nearer the prediction than zero (zero: what a load change predicts); else UNDECIDED."""
    miss = abs(seen - predicted)
    if miss > base + REL_TOL * abs(predicted):
        return CONTRADICTED
    return CONFIRMED if abs(seen) > base and miss < abs(seen) else UNDECIDED


class OffsetTest:
    """The sums of :func:`verdict` since a detection began: r_AB seen, r_AB of each hypothesis
    (p_A, p_B offset of the force balance's size), the fused travel."""

    def __init__(self, c0: float) -> None:
        self.c0 = float(c0)  # [m] the noise floor of a sum of r_AB increments (its threshold's c0)
        self.reset()

    def reset(self) -> None:
        self.seen = 0.0
        self.pred_A = 0.0
        self.pred_B = 0.0
        self.travel = 0.0

    def add(self, q_AB: float, e_A: float, e_B: float, travel: float) -> None:
        """One sample: its r_AB increment, each hypothesis's predicted increment, |fused increment|."""
        self.seen += q_AB
        self.pred_A += e_A
        self.pred_B += e_B
        self.travel += travel

    def verdicts(self) -> tuple[int, int]:
        """(p_A hypothesis, p_B hypothesis), each CONTRADICTED, UNDECIDED or CONFIRMED."""
        base = self.c0 + TRAVEL_TOL * self.travel
        return verdict(self.seen, self.pred_A, base), verdict(self.seen, self.pred_B, base)


#: [m] fused travel since the isolation before :class:`OffsetEstimate` stands in for the force
#: balance's substitute: the sums of r_AB then hold more of the offset than of the models' own
#: disagreement (TRAVEL_TOL of the travel against ~2 % of it per 1 % FS of p_A)
TRAVEL_OFFSET = 0.02


class OffsetEstimate:
    """The offset of a chamber-pressure sensor diagnosed offset, from the flows (beyond the paper).

    After the isolation the soft sensor drops the faulty chamber's models, and the leakage terms
    of the others (and the closed-valve models at rest) need that chamber's pressure. The force
    balance's substitute (:meth:`.force.ForceBalance.p_A_substitute`) holds the load it learned
    and follows none that comes after (it cannot learn: it reads the faulty sensor): under a load
    sine the models integrated its error (y stuck, then p_A +3 % FS on the loaded trapezoid: 12.7 mm
    in 60 s, 5.3 mm with the true pressure in its place). An offset sensor still carries every
    change of its pressure, and the flows measure its offset without any load: the faulty
    chamber's models still run, and with the linearised edge law (module docstring) r_AB's
    increments are q_AB(k) = g_A(k) delta (p_A) or -g_B(k) delta (p_B) plus the models' own
    disagreement, so

        delta_hat = sum q_AB / sum g_A   (p_A),   -sum q_AB / sum g_B   (p_B),

    the sums over the samples since the isolation where the second level compared the models
    (g keeps its sign in both directions of motion: the ratio does not cancel), and

        p_hat = p - delta_hat

    once the fused travel reaches TRAVEL_OFFSET. Measured on replays of campaigns/
    second_fault_loads.toml (3 % FS = 4.8 bar): 4.48-5.03 bar from 2.3-7.2 m of travel, whatever
    the load, where the balance's residual gave 4.8-10.7 bar. Only for an offset: a stuck or lost
    reading has no dynamics to keep (its class is ``<sensor>_invalid``)."""

    def __init__(self, sensor: str) -> None:
        if sensor not in ("p_A", "p_B"):
            raise ValueError(f"OffsetEstimate: a chamber pressure, not {sensor!r}")
        self.sensor = sensor
        self.sign = 1.0 if sensor == "p_A" else -1.0
        self.S_q = 0.0  # sum of r_AB's increments
        self.S_g = 0.0  # sum of their sensitivity to this chamber's offset
        self.travel = 0.0  # fused travel over the same samples

    def update(self, q_AB: float, g: float, travel: float) -> None:
        """One compared sample: r_AB's increment, the sensitivity (g_A or g_B of
        :func:`sensitivities`) of this sensor, |fused increment|."""
        self.S_q += q_AB
        self.S_g += g
        self.travel += travel

    @property
    def ready(self) -> bool:
        return self.travel >= TRAVEL_OFFSET and self.S_g != 0.0

    @property
    def delta(self) -> float:
        """delta_hat [Pa] (0 before the first sample)."""
        return self.sign * self.S_q / self.S_g if self.S_g != 0.0 else 0.0

    def value(self, p: float) -> float:
        """The chamber pressure from its offset reading ``p``."""
        return p - self.delta
