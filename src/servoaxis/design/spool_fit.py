"""The spool drive from recordings with the valve command u (commissioning of the spool residual).

The core's spool residual (:mod:`faultmanager.spool`) compares y_V with the
second-order valve drive

    y_V'' = w_V^2 (y_V_max sat(u) - y_V) - 2 zeta_V w_V y_V',   w_V = 2 pi f_V,

discretised exactly for u held over the sample. Its linear discrete transfer
function from the target c = sat(u(k-1)) to y_V is a second-order IIR filter, so
for given (f_V, zeta_V) the whole recorded response is one ``lfilter`` call and
the gain y_V_max the least-squares scale of it; (f_V, zeta_V) minimise the
error over the fitting part (Nelder-Mead from the data-sheet values).
"""

import numpy as np

from faultmanager.spool import SpoolResidual, discretise

from . import parity_fit


def _response(u, T_0, f_V, zeta_V):
    """y_V / y_V_max of the drive for the commands u (u[k - 1] acts before sample k)."""
    from scipy.signal import lfilter

    (a00, a01), (a10, a11) = discretise(f_V, zeta_V, T_0)[0]
    b0, b1 = 1.0 - a00, -a10
    den = [1.0, -(a00 + a11), a00 * a11 - a01 * a10]
    num = [0.0, b0, a01 * b1 - a11 * b0]
    # the numerator's leading zero is the sample from command to effect: y_V(k) answers u(k - 1)
    c = np.clip(np.nan_to_num(np.asarray(u, float)), -1.0, 1.0)
    return lfilter(num, den, c)


def fit_drive(recs, masks, params):
    """(f_V, zeta_V, y_V_max) of the drive, fitted on the fitting part of every recording."""
    from scipy.optimize import minimize

    data = [(r["u"], r["y_V"], masks[id(r)][0]) for r in recs]

    def scale_and_cost(f, z):
        num = den = 0.0
        resp = []
        for u, yv, m in data:
            g = _response(u, params.T_0, f, z)
            resp.append(g)
            num += float(np.dot(g[m], yv[m]))
            den += float(np.dot(g[m], g[m]))
        ymax = num / den if den > 0 else params.y_V_max
        cost = sum(float(np.sum((yv[m] - ymax * g[m]) ** 2)) for (u, yv, m), g in zip(data, resp))
        return ymax, cost

    res = minimize(
        lambda x: scale_and_cost(abs(x[0]), abs(x[1]))[1],
        [params.f_V, params.zeta_V],
        method="Nelder-Mead",
        options={"xatol": 1e-3, "fatol": 1e-14, "maxiter": 200},
    )
    f, z = abs(float(res.x[0])), abs(float(res.x[1]))
    return f, z, scale_and_cost(f, z)[0]


def residual_thresholds(recs, masks, params, f_V, zeta_V, y_V_max, margin):
    """(c0, c1) of the spool residual's threshold: margin times the least line above the held-out
    |r_V| against the model's spool travel in the window (the core's own residual)."""
    from .commission import inner

    p = type(params)(**{**params.__dict__, "f_V": f_V, "zeta_V": zeta_V, "y_V_max": y_V_max})
    r_all, d_all = [], []
    for rec in recs:
        sp = SpoolResidual(p)
        r = np.empty(len(rec.time))
        d = np.empty(len(rec.time))
        u = rec["u"].tolist()
        for k, yv in enumerate(rec["y_V"].tolist()):
            sp.update(yv, u[k - 1] if k else 0.0)
            r[k], d[k] = sp.r, sp.dsum
        keep = inner(masks[id(rec)][1], params.W, params.W)
        r_all.append(r[keep])
        d_all.append(d[keep])
    c0, c1 = parity_fit.envelope_line(np.abs(np.concatenate(r_all)), np.concatenate(d_all))
    return margin * c0, margin * c1
