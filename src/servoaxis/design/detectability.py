"""The smallest sensor offsets the commissioned thresholds detect, by adding them to the held-out recordings.

A sensor offset changes nothing of the motion in closed loop when the
controller does not read that sensor (the pressures), so adding it to a
recording of fault-free operation is exact. For each held-out chunk (3 s of
operation) an offset counts as detected if some residual of the short or the
long window crosses its adaptive threshold within the chunk; the smallest
detectable offset of a sensor and sign is the smallest tested fraction of full
scale detected in at least :data:`RATE` of the chunks (and every larger one).
An offset of y is a step at the chunk's start (it shows in all five residuals
for one window), judged on every chunk. A pressure offset is judged on the
chunks *with motion* only (the model travelled at least :data:`D_MOVING` over a
long window): a pressure enters the residuals through the flow it drives, so at
rest no offset of it shows, and counting the chunks at rest made every
pressure "undetectable" at any tested size in every commissioning.
"""

import numpy as np

from faultmanager.parity import ParitySet
from faultmanager.regimes import window_regimes

from . import parity_fit

RATE = 0.95
PRESSURES = ("p_S", "p_P", "p_A", "p_B")
#: [m] a chunk moves if the model travelled this far over some long window in it (5 mm/s)
D_MOVING = 2e-3


def _chunks(mask, min_len):
    """(start, stop) of the runs of True in mask at least ``min_len`` samples long."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return [(a, b) for a, b in zip(edges[::2], edges[1::2]) if b - a >= min_len]


def _theta(sets_T, sets_theta, T):
    return np.array(ParitySet(sets_T, sets_theta).at(float(T)))


def _windowed(sig, params, law, theta, W):
    """Residuals and travel of the window W; ``law``: the valve law (overlap, transition pressure)."""
    R = parity_fit.regressors(sig["y_V"], sig["p_S"], sig["p_P"], sig["p_A"], sig["p_B"], sig["y"], params, *law)
    dy = sig["y"] - np.concatenate([np.full(W, sig["y"][0]), sig["y"][:-W]])
    r = dy[:, None] - np.einsum("nij,ij->ni", parity_fit.window_sums(R, W), theta)
    return r, parity_fit.window_sums(np.abs(R[:, 1, :] @ theta[1]), W)


def _threshold(c0, c1, D, reg):
    """thr[k, i] = c0[reg[k]][i] + c1[reg[k]][i] D[k] (thresholds per regime)."""
    return np.asarray(c0)[reg] + np.asarray(c1)[reg] * D[:, None]


def _detected(chunk, params, law, theta, thr, sensor, delta):
    """Whether an offset ``delta`` on ``sensor`` shows beyond some threshold in this chunk."""
    sig = {k: np.asarray(v, float).copy() for k, v in chunk.items()}
    skip = params.W_long + 1
    if sensor == "y":
        W = params.W
        r, D = _windowed(sig, params, law, theta, W)
        seg = slice(skip, skip + W)  # a step at sample ``skip`` shows in the short window for W samples
        t = _threshold(thr["c0"], thr["c1"], D, window_regimes(sig["y_V"], W, params.y_V_max))[seg]
        return bool(np.any(np.abs(r[seg] + delta) > t))
    sig[sensor] = sig[sensor] + delta
    for W, c0, c1 in ((params.W, thr["c0"], thr["c1"]), (params.W_long, thr["L0"], thr["L1"])):
        r, D = _windowed(sig, params, law, theta, W)
        t = _threshold(c0, c1, D, window_regimes(sig["y_V"], W, params.y_V_max))
        if np.any(np.abs(r[skip:]) > t[skip:]):
            return True
    return False


def smallest_offsets(recs, val, sets_T, sets_theta, params, law, fractions):
    """{sensor: {"pos": fs or None, "neg": fs or None, "chunks": n}} (see the module docstring);
    ``law``: (overlap, transition pressure dp_lam) of the valve edges."""
    thr = {
        "c0": val["thresholds"]["thresholds"],
        "c1": val["thresholds"]["threshold_slopes"],
        "L0": val["thresholds"]["long_thresholds"],
        "L1": val["thresholds"]["long_threshold_slopes"],
    }
    chunks, moving = [], []
    for rec, (_r, _D, _rL, _DL, vs, _vl) in zip(recs, val["cache"]):
        mask = np.zeros(len(rec.time), dtype=bool)
        mask[:] = vs
        for a, b in _chunks(mask, 2 * params.W_long + params.W):
            c = {k: rec[k][max(0, a - params.W) : b] for k in ("p_S", "p_P", "p_A", "p_B", "y_V", "y", "T_P")}
            chunk = (c, _theta(sets_T, sets_theta, float(np.mean(c["T_P"]))))
            chunks.append(chunk)
            if _moves(c, params, law, chunk[1]):
                moving.append(chunk)
    out = {}
    for sensor in (*PRESSURES, "y"):
        fs = params.p_sensor_range if sensor in PRESSURES else params.stroke
        judged = moving if sensor in PRESSURES else chunks
        out[sensor] = {"chunks": len(judged), "rates": {}}
        for sign, key in ((1.0, "pos"), (-1.0, "neg")):
            rates = _rates(judged, params, law, thr, sensor, sign * fs, fractions)
            out[sensor][key] = smallest_at(rates, fractions)
            for f, rate in zip(fractions, rates):
                out[sensor]["rates"].setdefault(rate_key(f), {})[key] = rate
    return out


def rate_key(fraction):
    """The key of a tested fraction of full scale in ``rates`` (a JSON object's key: a string)."""
    return f"{fraction:g}"


def smallest_at(rates, fractions, rate=RATE):
    """The smallest fraction detected at ``rate`` or more, and at every larger one (None if none)."""
    best = None
    for f, r in zip(reversed(fractions), reversed(rates)):
        if r < rate:
            break
        best = f
    return best


def _moves(chunk, params, law, theta):
    """Whether the model travelled at least D_MOVING over some long window of the chunk."""
    _r, D = _windowed(chunk, params, law, theta, params.W_long)
    return bool(np.max(D[params.W_long + 1 :], initial=0.0) >= D_MOVING)


def _rates(chunks, params, law, thr, sensor, scale, fractions):
    """The share of ``chunks`` in which each fraction (of ``scale``) is detected. An offset a chunk
    shows is shown by every larger one of the same sign (the residual's deflection grows with it), so
    a chunk detected at a fraction is not re-tested at the larger ones."""
    hits = [0] * len(fractions)
    for c, th in chunks:
        for j, f in enumerate(fractions):
            if _detected(c, params, law, th, thr, sensor, f * scale):
                for jj in range(j, len(fractions)):
                    hits[jj] += 1
                break
    return [h / len(chunks) if chunks else 0.0 for h in hits]
