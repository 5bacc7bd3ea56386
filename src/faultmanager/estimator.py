"""On-line estimation of the valve and chamber A model, eqs. (10) and (11).

Per spool branch one :class:`~faultmanager.dsfi.DSFI` estimates

    A_A ydot = sum_j a_j y_V^j ssqrt(dp) - G_AB (p_A - p_B) - kappa_A (V_0A + A_A y) pdot_A

with ``dp = p_S - p_A`` for ``y_V > 0`` (eq. 10, theta_pos = a_02 ... a_32) and
``dp = p_A - p_T`` for ``y_V < 0`` (eq. 11, theta_neg = a_01 ... a_31), and
G_AB and kappa_A in both. The derivatives come from a state-variable filter
``F(s) = w0^2/(s + w0)^2`` (zero-order-hold discretisation, in closed form once at
construction); every regressor and the output pass through the
same filter, so the linear-in-parameters relation holds for the filtered
signals too (kappa term: the filtered pdot_A times the filtered V_A, exact up
to the slow variation of V_A within the filter's memory).

The filter has memory: right after the spool changes sign its output still
carries the other branch. A branch is updated only once ``y_V`` has kept its
sign for ``settle = ceil(8 / (w0 T_0))`` samples (the filter's impulse
response has decayed to < 0.3 %).

Near null, ``|y_V| <= y_V_min``, the samples enter without forgetting
(``DSFI.update6(..., forget=False)``). There the axis rests: the spool sits
just beyond its overlap (15-20 um from centre), where the edge flow balances
the null leakage and ydot = 0. This is the one operating point these data
show, and the one that matters most to the soft sensor: on a position-sensor
fault the closed loop parks the spool wherever eq. (4) gives zero velocity,
so the axis creeps at the true velocity of that point. Leaving these samples
out (the former freeze) left the rest point to the cubic's extrapolation from
larger openings, about 1 mm/s off, and y_C drifted by mm in every hold of a
step trajectory. They carry no information about the open valve, though, so
they must not age out what the motions taught: forgetting is applied only to
samples with the valve open (excitation-dependent forgetting, the standard
guard against estimator wind-up at standstill).

Prior (regularised forgetting, :mod:`.dsfi`): the commissioned fault-free
chamber-A model with p_S (the parity model of r_2, the same equation at the
current fluid temperature) enters each branch as pseudo-measurements of its
valve curve: b_V,0(y_V) at ``N_PRIOR`` = 20 openings evenly over the branch
(y_V = +-i/N_PRIOR y_V_max, i = 1..N_PRIOR), pseudo-measurements of the size of a
data pair at the nominal pressure drop p_S/2, each with weight 1/N_PRIOR: the
whole prior weighs ONE data pair against the 1/(1 - lambda) = 2000 of the
forgetting memory. Minimum information, not a second data set: its job is only
to keep the directions the data do not excite from winding up (any P_0 > 0
does), and the commissioned curve has its own error against the running plant
(~20 % at 40 um where the overlap kink is, ~4 % mid-range and up to 13 % at full
opening of the retracting branch), which shows wherever the data are weak.
Measured: the triangle held equally (0.16-0.25 mm RMS) with a prior of 1 ... 200
data pairs; from 20 on the rest point of the steps trajectory moved (soft-sensor
error up to 3.7 x) and on multisine the weakly excited curvature (a_2, a_3; data
eigenvalue 0.04 against O(100) of a 20-pair prior) took the prior's shape (neg
branch 3.9 % off the plant's curve at 5 s, 1.3 % with one pair, 1.0 % without).
Why a prior: with forgetting the information decays in every
direction the data stop exciting. On a constant-speed motion each branch sees
essentially one opening (triangle: 137 um extending, 168 um retracting): the
value of the curve there is determined, its shape is not, and the cubic came
out wild (a_3 ~ 2e5, not monotonic: 50 mm/s at 75 um where the plant gives
22 mm/s); the soft sensor's loop then found that second solution and y_C ran
away by tens of mm. With the prior the data still set the curve where they
excite it (they outweigh the prior there by orders) and the commissioned shape
holds elsewhere (at switch on triangle, 20 degC: b_V(75 um) 1.62e-8 against the
plant's 1.66e-8, was 3.6e-8). G_AB and kappa_A get no prior (the pressure transients excite
them; the parity model's kappa is split with an entrained-air term the
estimator does not have).

The data reach the estimator delayed by ``d`` samples (a shift register), so
that a fault detected within ``d`` samples of its onset never enters the
estimates; the manager stops the estimator once a fault is detected.

Internally the columns are scaled to order one (flows by ``Q_ref``, the
spool travel by ``y_V_max``...); :meth:`refresh` returns SI values.
"""

from collections.abc import Iterable, Sequence
from math import ceil, exp, pi, sqrt

from .dsfi import DSFI, _rotate_in
from .parity import N_BRANCH, opening

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from .params import Params

#: one raw sample of the shift register: (p_S, p_A, p_B, y_V, y)
Sample = tuple[float, float, float, float, float]


def svf_design(f0: float, T_0: float) -> tuple[tuple[tuple[float, float], tuple[float, float]], tuple[float, float]]:
    """ZOH discretisation of F(s) = w0^2/(s+w0)^2 as x(k+1) = Phi x(k) + Gamma u(k).

    State x = (filtered u, its derivative): A = [[0, 1], [-w0^2, -2 w0]], B = (0, w0^2).
    A has the double eigenvalue -w0, so exp(A T) = e^(-w0 T) (I + (A + w0 I) T) in closed form;
    the steady state of a held u is (u, 0), so Gamma = (I - Phi) (1, 0)^T (unit DC gain by
    construction). Plain ``math``: the FMU needs no numpy or scipy at run time.
    Returns (Phi (2x2 nested tuple), Gamma (2-tuple)).
    """
    w0 = 2.0 * pi * f0
    e = exp(-w0 * T_0)
    wt = w0 * T_0
    phi = ((e * (1.0 + wt), e * T_0), (-e * w0 * wt, e * (1.0 - wt)))
    return phi, (1.0 - phi[0][0], -phi[1][0])


def _triangularise(
    rows: Iterable[Sequence[float]], targets: Iterable[float], n: int
) -> tuple[list[list[float]], list[float]]:
    """(R, Q^T y) of the rows by Givens rotations (the DSFI's own, without forgetting): R upper
    triangular with R^T R = rows^T rows; rows with targets y."""
    S = [[0.0] * n for _ in range(n)]
    b = [0.0] * n
    for r, y in zip(rows, targets):
        _rotate_in(S, b, list(r), float(y), 1.0, n)
    return S, b


N_CH = 11  # filter channels: 4 pos valve columns, 4 neg, leakage, p_A, y
N_PRIOR = 20  # openings per branch at which the commissioned valve curve enters as a prior


class ValveEstimator:
    """Two-branch DSFI estimation of eqs. (10)/(11) on d-delayed, SVF-filtered data."""

    def __init__(self, params: "Params") -> None:
        p = params
        self.A_A = p.A_A
        self.V_0A = p.V_0A
        self.p_T = p.p_T
        self.d = int(p.d)
        self.y_V_max = p.y_V_max
        self.y_V_min = p.y_V_min
        # scales
        self.Q_ref = p.A_A * 0.1  # 0.1 m/s piston speed
        self.b_ref = 32.0 / 60000.0 / sqrt(10e5)  # 32 l/min at 10 bar, full opening
        self.g_ref = 1.0  # valve column: ssqrt(dp) * b_ref / Q_ref
        self.G_ref = 1e-12
        self.kappa_ref = 1.0 / 1.4e9
        self.p_ref = p.p_S_nom
        self._k_valve = self.b_ref / self.Q_ref  # valve columns: ssqrt(dp) * b_ref / Q_ref
        w0 = 2.0 * pi * p.f_svf
        self.settle = int(ceil(8.0 / (w0 * p.T_0)))
        (self._p11, self._p12), (self._p21, self._p22) = svf_design(p.f_svf, p.T_0)[0]
        self._g1, self._g2 = svf_design(p.f_svf, p.T_0)[1]
        self.pos = DSFI(6, p.lambda_, n_min=p.n_min)
        self.neg = DSFI(6, p.lambda_, n_min=p.n_min)
        self._prior_design(p)
        self.x = [0.0] * (2 * N_CH)  # filter states, channel c at 2c, 2c+1
        self.started = False
        self.delay: list[Sample | None] = [None] * max(self.d, 1)  # shift register of the last d raw samples
        self.k = 0
        self.run = 0  # consecutive delayed samples with the same y_V sign (+ pos, - neg)
        self.active = True
        self.a_pos = [0.0] * 4
        self.a_neg = [0.0] * 4
        self.G_pos = self.G_neg = 0.0
        self.kappa_pos = self.kappa_neg = 0.0
        self.ready_pos = self.ready_neg = False
        self.G_AB = self.kappa_A = 0.0

    # -- shift register -------------------------------------------------
    def push(self, p_S: float, p_A: float, p_B: float, y_V: float, y: float) -> None:
        """Enter the current sample; process the one of d samples ago (if active)."""
        if not self.active:
            return
        d = self.d
        if d == 0:
            self._process(p_S, p_A, p_B, y_V, y)
            return
        k = self.k
        reg = self.delay
        i = k % d
        old = reg[i]  # the sample of k - d
        reg[i] = (p_S, p_A, p_B, y_V, y)
        self.k = k + 1
        if old is not None:
            self._process(*old)

    def stop(self) -> None:
        """Stop estimation for good (switch to the soft sensor, or a detected fault)."""
        self.active = False

    # -- one delayed sample ---------------------------------------------
    def _process(self, p_S: float, p_A: float, p_B: float, y_V: float, y: float) -> None:
        # Runs every sample: the 11 filter channels are written out (no input list, no loop);
        # the arithmetic is that of the plain loop, in the same order (same bits).
        # A written-out hot path, pinned against that loop by
        # tests/test_core_estimator.py::test_written_out_filter_equals_the_plain_loop.
        ym = self.y_V_max
        x = 1.0 if y_V > ym else (-1.0 if y_V < -ym else y_V / ym)  # ports fully open beyond y_V_max
        u0 = u1 = u2 = u3 = u4 = u5 = u6 = u7 = 0.0
        run = self.run
        if y_V > 0.0:
            dp = p_S - p_A
            g = (sqrt(dp) if dp >= 0.0 else -sqrt(-dp)) * self._k_valve  # ssqrt(dp) * b_ref / Q_ref
            u0 = g
            g *= x
            u1 = g
            g *= x
            u2 = g
            u3 = g * x
            run = run + 1 if run > 0 else 1
        elif y_V < 0.0:
            dp = p_A - self.p_T
            g = (sqrt(dp) if dp >= 0.0 else -sqrt(-dp)) * self._k_valve
            u4 = g
            g *= x
            u5 = g
            g *= x
            u6 = g
            u7 = g * x
            run = run - 1 if run < 0 else -1
        else:
            run = 0
        self.run = run
        Q_ref = self.Q_ref
        u8 = -(p_A - p_B) * self.G_ref / Q_ref
        u9 = p_A
        u10 = y
        xs = self.x
        if not self.started:
            # start the filters in steady state (no derivative transient)
            xs[0::2] = (u0, u1, u2, u3, u4, u5, u6, u7, u8, u9, u10)
            xs[1::2] = (0.0,) * N_CH
            self.started = True
            return
        p11, p12, p21, p22, g1, g2 = self._p11, self._p12, self._p21, self._p22, self._g1, self._g2
        (a0, b0, a1, b1, a2, b2, a3, b3, a4, b4, a5, b5, a6, b6, a7, b7, a8, b8, a9, b9, a10, b10) = xs
        xs[0] = p11 * a0 + p12 * b0 + g1 * u0
        xs[1] = p21 * a0 + p22 * b0 + g2 * u0
        xs[2] = p11 * a1 + p12 * b1 + g1 * u1
        xs[3] = p21 * a1 + p22 * b1 + g2 * u1
        xs[4] = p11 * a2 + p12 * b2 + g1 * u2
        xs[5] = p21 * a2 + p22 * b2 + g2 * u2
        xs[6] = p11 * a3 + p12 * b3 + g1 * u3
        xs[7] = p21 * a3 + p22 * b3 + g2 * u3
        xs[8] = p11 * a4 + p12 * b4 + g1 * u4
        xs[9] = p21 * a4 + p22 * b4 + g2 * u4
        xs[10] = p11 * a5 + p12 * b5 + g1 * u5
        xs[11] = p21 * a5 + p22 * b5 + g2 * u5
        xs[12] = p11 * a6 + p12 * b6 + g1 * u6
        xs[13] = p21 * a6 + p22 * b6 + g2 * u6
        xs[14] = p11 * a7 + p12 * b7 + g1 * u7
        xs[15] = p21 * a7 + p22 * b7 + g2 * u7
        xs[16] = p11 * a8 + p12 * b8 + g1 * u8
        xs[17] = p21 * a8 + p22 * b8 + g2 * u8
        xs[18] = p11 * a9 + p12 * b9 + g1 * u9
        xs[19] = p21 * a9 + p22 * b9 + g2 * u9
        xs[20] = p11 * a10 + p12 * b10 + g1 * u10
        xs[21] = p21 * a10 + p22 * b10 + g2 * u10

        settle = self.settle
        if run >= settle:
            est, off = self.pos, 0
        elif -run >= settle:
            est, off = self.neg, 8
        else:
            return
        # at rest (spool near null) the data refine the rest point but do not discount the past
        forget = y_V > self.y_V_min or y_V < -self.y_V_min
        A_A = self.A_A
        V_A = self.V_0A + A_A * xs[20]
        est.update6(
            xs[off],
            xs[off + 2],
            xs[off + 4],
            xs[off + 6],
            xs[16],
            -V_A * xs[19] * self.kappa_ref / Q_ref,
            A_A * xs[21] / Q_ref,
            forget,
        )

    # -- prior ------------------------------------------------------------
    def _prior_design(self, p: "Params") -> None:
        """Pseudo-measurement rows of the valve prior, compressed by the DSFI's Givens rotations.

        Row i (opening x_i = y_V,i / y_V_max, weight w = 1/N_PRIOR, scaled as the data):
        sqrt(w) g [1, x_i, x_i^2, x_i^3, 0, 0] theta = sqrt(w) g b_V,0(y_V,i) / b_ref
        with g = sqrt(p_S/2) b_ref / Q_ref: a data pair of eq. (10)/(11) without the leakage
        and compressibility terms. Rotated into an empty square root (:func:`_triangularise`)
        they give R_0 and c_0 = Q^T y: the DSFI gets the 4 rows of R_0 (the rest of the
        pseudo-residual does not depend on theta), so the prior costs 4 rotations per branch
        and refresh instead of N_PRIOR. The rows are fixed; c_0 is rotated anew whenever the
        commissioned curve changes (:meth:`set_prior`, when T_P moves)."""
        sw = sqrt(1.0 / N_PRIOR)  # all N_PRIOR rows together: one data pair
        g = sw * sqrt(0.5 * p.p_S_nom) * self._k_valve
        self._prior_scale = sw * sqrt(0.5 * p.p_S_nom) / self.Q_ref  # b_V [SI] -> target
        self._prior_y = [(i + 1) / N_PRIOR * p.y_V_max for i in range(N_PRIOR)]
        self._prior: dict[float, list[tuple[float, float, float, float]]] = {}
        for sign in (1.0, -1.0):
            rows = []
            for yv in self._prior_y:
                x = sign * yv / p.y_V_max
                rows.append((g, g * x, g * x * x, g * x * x * x))
            self._prior[sign] = rows
        self._prior_src: Sequence[float] | None = None

    def set_prior(self, theta: Sequence[float], x0: float = 0.0) -> None:
        """The valve prior from a parity parameter vector of chamber A (r_2: 14 values, divided by
        A_A, polynomial in the opening beyond the overlap x0; parity.py) for both branches."""
        if theta is self._prior_src:  # parity re-selects its parameters only when T_P moves
            return
        self._prior_src = theta
        A = self.A_A
        ym = self.y_V_max
        sc = self._prior_scale
        for sign, est, off in ((1.0, self.pos, 0), (-1.0, self.neg, N_BRANCH)):
            a0, a1, a2, a3 = theta[off : off + 4]
            y = []
            for yv in self._prior_y:
                x = opening(sign * yv, x0, ym)
                y.append((a0 + x * (a1 + x * (a2 + x * a3))) * A * sc)
            R, c = _triangularise(self._prior[sign], y, 4)
            est.set_prior([r + [0.0, 0.0] for r in R], c)

    # -- results -----------------------------------------------------------
    def _unscale(self, th: Sequence[float]) -> tuple[list[float], float, float]:
        b = self.b_ref
        ym = self.y_V_max
        a = [th[0] * b, th[1] * b / ym, th[2] * b / (ym * ym), th[3] * b / (ym * ym * ym)]
        return a, th[4] * self.G_ref, th[5] * self.kappa_ref

    def refresh(self) -> None:
        """Back substitution of both branches; updates a_pos, a_neg, G_*, kappa_*, ready_* and
        G_AB, kappa_A (the mean over the ready branches), all SI."""
        self.ready_pos = self.pos.ready
        self.ready_neg = self.neg.ready
        self.a_pos, self.G_pos, self.kappa_pos = self._unscale(self.pos.theta)
        self.a_neg, self.G_neg, self.kappa_neg = self._unscale(self.neg.theta)
        G = [g for g, r in ((self.G_pos, self.ready_pos), (self.G_neg, self.ready_neg)) if r]
        K = [g for g, r in ((self.kappa_pos, self.ready_pos), (self.kappa_neg, self.ready_neg)) if r]
        # plain loops, not sum(): Python 3.12's float sum() is compensated (other last bits)
        self.G_AB = _mean(G)
        self.kappa_A = _mean(K)


def _mean(values: list[float]) -> float:
    """The mean of a short list (0.0 if empty), left to right as in every Python version."""
    if not values:
        return 0.0
    s = 0.0
    for v in values:
        s += v
    return s / len(values)
