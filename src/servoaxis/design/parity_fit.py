"""The parity equations of the core as arrays: regressors, window sums, least-squares fits (commissioning time).

The core (:mod:`faultmanager.parity`) evaluates, once per sample, the bounded
output-error residuals

    r_i(k) = y(k) - [ y(k - W) + sum_{m=k-W+1}^{k} R_i(m) . theta_i ]

with the per-sample regressor row ``R_i(m)`` of 14 columns (the valve cubic
in the opening beyond the overlap x0 on each branch, leakage, compressibility
of the liquid and of entrained air, as :meth:`faultmanager.parity.ParityBank.step` computes them).
Being linear in ``theta_i``, a whole recording's window sums are a matrix
product here: :func:`regressors` gives every ``R_i(m)`` at once (numpy, the
same operations as the core's columns; tests/test_core_parity.py pins them
against the hot path), :func:`fit_theta` the least-squares parameter set of
several runs, :func:`fit_overlap` the overlap x0 that fits best.
"""

import numpy as np

from faultmanager.parity import N_BRANCH, N_RES, N_THETA, P_ATM


def _ssqrt(x):
    return np.sign(x) * np.sqrt(np.abs(x))


def edge_factor(dp, dp_lam=0.0):
    """The valve edge's flow law (faultmanager.parity): sign(dp) sqrt|dp|, or with a transition
    pressure dp_lam > 0, dp / (dp^2 + dp_lam^2)^(1/4) (laminar near zero)."""
    dp = np.asarray(dp, dtype=float)
    if dp_lam == 0.0:
        return _ssqrt(dp)
    return dp / np.sqrt(np.sqrt(dp * dp + dp_lam * dp_lam))


def _inv_abs(p_gauge):
    pa = p_gauge + P_ATM
    return 1.0 / np.where(pa > 1e4, pa, 1e4)


def openings(y_V, x0, y_V_max):
    """faultmanager.parity.opening of every sample: the opening beyond the overlap x0, clamped at
    full opening."""
    y_V = np.asarray(y_V, dtype=float)
    xm = y_V_max - x0
    return np.where(y_V > 0.0, np.clip(y_V - x0, 0.0, xm), np.clip(y_V + x0, -xm, 0.0))


def regressors(y_V, p_S, p_P, p_A, p_B, y, params, x0=0.0, dp_lam=0.0):
    """Per-sample regressor rows R[N, 5, 14] of the increments, ``dyhat_i(m) = R[m, i, :] . theta_i``
    (first sample: zero), exactly the increments of :class:`faultmanager.parity.ParityBank`
    (overlap ``x0``, edge law's transition pressure ``dp_lam``)."""
    p = params
    y_V, p_S, p_P, p_A, p_B, y = (np.asarray(a, dtype=float) for a in (y_V, p_S, p_P, p_A, p_B, y))
    N = len(y)
    T0 = p.T_0
    dp_A = np.diff(p_A, prepend=p_A[0])
    dp_B = np.diff(p_B, prepend=p_B[0])
    dq_A = -np.diff(_inv_abs(p_A), prepend=_inv_abs(p_A[:1]))
    dq_B = -np.diff(_inv_abs(p_B), prepend=_inv_abs(p_B[:1]))
    leak = -T0 * (p_A - p_B)
    V_A = p.V_0A + p.A_A * y
    V_B = p.V_0B + p.A_B * (p.stroke - y)
    cA, cB = -V_A * dp_A, V_B * dp_B
    qA, qB = -V_A * dq_A, V_B * dq_B
    pos, neg = y_V > 0.0, y_V < 0.0
    x = openings(y_V, x0, p.y_V_max)

    # the valve edge's flow factor g of each residual (chamber, edge and supply sensor per branch)
    def f(dp):
        return edge_factor(dp, dp_lam)

    gT_pos = f(p_B - p.p_T) * T0
    gT_neg = f(p_A - p.p_T) * T0
    g = np.zeros((N, N_RES))
    g[:, 0] = np.where(pos, f(p_P - p_A) * T0, np.where(neg, gT_neg, 0.0))
    g[:, 1] = np.where(pos, f(p_S - p_A) * T0, np.where(neg, gT_neg, 0.0))
    g[:, 2] = np.where(pos, gT_pos, np.where(neg, f(p_P - p_B) * T0, 0.0))
    g[:, 3] = np.where(pos, gT_pos, np.where(neg, f(p_S - p_B) * T0, 0.0))
    g[:, 4] = np.where(pos, gT_pos, np.where(neg, gT_neg, 0.0))
    chamber_A = np.zeros((N, N_RES), dtype=bool)  # which chamber's compressibility each residual uses
    chamber_A[:, 0] = chamber_A[:, 1] = True
    chamber_A[:, 4] = neg
    c = np.where(chamber_A, cA[:, None], cB[:, None])
    q = np.where(chamber_A, qA[:, None], qB[:, None])
    off = np.where(neg, N_BRANCH, 0)
    E = np.zeros((N, N_RES, N_THETA))  # flow columns at their branch offset
    C = np.zeros((N, N_RES, N_THETA))  # compressibility columns
    rows = np.arange(N)
    powers = np.stack([np.ones(N), x, x * x, x * x * x], axis=1)
    for i in range(N_RES):
        for j in range(4):
            E[rows, i, off + j] = g[:, i] * powers[:, j]
        E[rows, i, off + 4] = leak
        C[rows, i, off + 5] = c[:, i]
        C[rows, i, off + 6] = q[:, i]
    R = C.copy()
    R[1:] += 0.5 * (E[1:] + E[:-1])
    R[0] = 0.0
    return R


def window_sums(R, W):
    """Sum of R over the window of W samples ending at each sample (partial at the start)."""
    cs = np.cumsum(R, axis=0)
    out = cs.copy()
    out[W:] -= cs[:-W]
    return out


def travel(R, theta, W):
    """The D(k) of ParityBank: window sum of |dyhat_2| (theta: 5 x 14 at one temperature)."""
    return window_sums(np.abs(R[:, 1, :] @ np.asarray(theta[1])), W)


def windowed(rec, params, x0, mask=None, W=None, dp_lam=0.0):
    """(Rw[N, 5, 14], target[N]) of one recording: window-summed regressors and y(k) - y(k - W)
    (default W: the residual window); ``mask``: the samples to keep (e.g. those whose whole window
    lies in the fitting part)."""
    y = np.asarray(rec["y"], float)
    R = regressors(rec["y_V"], rec["p_S"], rec["p_P"], rec["p_A"], rec["p_B"], y, params, x0, dp_lam)
    W = int(W or params.W)
    Rw = window_sums(R, W)
    target = y - np.concatenate([np.full(W, y[0]), y[:-W]])
    keep = np.zeros(len(y), dtype=bool) if mask is None else np.asarray(mask, bool).copy()
    if mask is None:
        keep[W:] = True
    keep[:W] = False
    return Rw[keep], target[keep]


def fit_theta(parts):
    """Least-squares parity parameters (5 x 14) and the fit RMS per residual [m] from a list of
    (Rw, target) parts (column-scaled: the columns differ by orders of magnitude)."""
    from scipy.linalg import lstsq

    Rw = np.concatenate([p[0] for p in parts])
    tgt = np.concatenate([p[1] for p in parts])
    thetas, rms = [], []
    for i in range(N_RES):
        X = Rw[:, i, :]
        scale = np.sqrt(np.mean(X * X, axis=0))
        used = scale > 0
        th = np.zeros(N_THETA)
        sol, *_ = lstsq(X[:, used] / scale[used], tgt)
        th[used] = sol / scale[used]
        thetas.append(th.tolist())
        rms.append(float(np.sqrt(np.mean((tgt - X @ th) ** 2))))
    return thetas, rms


def fit_overlap(recs_masks, params, bounds=(0.0, 60e-6), dp_lam=0.0):
    """The spool overlap x0 that minimises the parity fit over the recordings (scipy
    minimize_scalar, bounded): the cubic in the opening cannot follow the kink at the overlap."""
    from scipy.optimize import minimize_scalar

    def cost(x0):
        return float(np.sum(fit_theta([windowed(r, params, x0, m, dp_lam=dp_lam) for r, m in recs_masks])[1]))

    res = minimize_scalar(cost, bounds=bounds, method="bounded", options={"xatol": 0.5e-6})
    return float(res.x)


#: [Pa] the range searched for the edges' laminar-turbulent transition pressure (0: pure square root)
DP_LAM_BOUNDS = (0.0, 10e5)


def fit_transition(recs_masks, params, x0, bounds=DP_LAM_BOUNDS):
    """The edges' transition pressure dp_lam that minimises the parity fit (bounded scalar search;
    0 at the lower bound: the recordings show no laminar range, the paper's pure square root). The
    fit cost is the sum of the five residuals' fit RMS, as for the overlap."""
    from scipy.optimize import minimize_scalar

    def cost(dp_lam):
        return float(np.sum(fit_theta([windowed(r, params, x0, m, dp_lam=dp_lam) for r, m in recs_masks])[1]))

    res = minimize_scalar(cost, bounds=bounds, method="bounded", options={"xatol": 2e3})
    best = float(res.x)
    # the bounded search never evaluates the bound itself: keep the pure square root if it fits as well
    return 0.0 if cost(0.0) <= cost(best) else best


#: [m] of model travel in a window below which an error is taken as floor, not as a relative error
D_SLOPE_MIN = 1e-3


def floor_and_slope(absr, D, q_large=0.5, D_min=D_SLOPE_MIN, floor=0.0):
    """The threshold line c0 + c1 D of a residual as its two physical parts: the slope c1, the
    model's relative flow error, the largest share of |r| above ``floor`` (the error at rest: the
    sensors' noise) per metre of travel among the windows with the larger travels (the upper
    ``1 - q_large`` of D, and at least ``D_min``: over a smaller travel an error is noise, not a
    relative error), and the floor c0, the largest |r| - c1 D of all. A line above every point by
    construction; the relative error measured at the largest travels carries over to larger ones,
    where a least line fitted to the bulk of the data would not hold (held-out data of one regime are
    few at its largest travels)."""
    absr = np.asarray(absr, float)
    D = np.asarray(D, float)
    if not len(D):
        return floor, 0.0
    large = (D >= float(np.quantile(D, q_large))) & (D >= D_min)
    c1 = float(np.max((absr[large] - floor) / D[large])) if large.any() else 0.0
    c1 = max(c1, 0.0)
    c0 = float(np.max(absr - c1 * D))
    return max(c0, floor), c1


def envelope_line(absr, D, bins=400):
    """Smallest line c0 + c1 D (c0, c1 >= 0, least mean over the data) above all |r| (linprog)."""
    from scipy.optimize import linprog

    absr = np.asarray(absr)
    D = np.asarray(D)
    edges = np.linspace(0.0, D.max() * (1 + 1e-12) + 1e-12, bins + 1)
    idx = np.clip(np.searchsorted(edges, D, side="right") - 1, 0, bins - 1)
    pts = []
    for b in range(bins):
        sel = idx == b
        if np.any(sel):
            j = np.argmax(np.where(sel, absr, -1.0))
            pts.append((D[j], absr[j]))
    pts = np.array(pts)
    A_ub = -np.column_stack([np.ones(len(pts)), pts[:, 0]])
    b_ub = -pts[:, 1]
    sc = max(pts[:, 1].max(), 1e-12)
    res = linprog(
        [1.0, float(np.mean(D))], A_ub=A_ub / sc, b_ub=b_ub / sc, bounds=[(0, None), (0, None)], method="highs"
    )
    c0, c1 = res.x
    return float(c0), float(c1)
