"""The calibration of the soft sensor's uncertainty (servoaxis.design.drift_envelope.calibrate)."""

import numpy as np

from servoaxis.design.drift_envelope import C_T_GRID, C_Y_GRID, calibrate, needed_c_D


def _run(n, e, s0=0.0, D=0.0, t=0.0, sp=0.0, Y=0.0):
    return np.column_stack([np.broadcast_to(v, n) for v in (e, s0, D, t, sp, Y)]).astype(float)


def _sigma(S, c_D, c_t, c_Y=0.0):
    _, s0, D, t, sp, Y = S.T
    return np.sqrt(s0**2 + (c_D * D + c_t * t + c_Y * np.abs(Y)) ** 2 + sp**2)


def test_needed_c_D_is_the_closed_form():
    D = np.linspace(0.1, 1.0, 10)
    S = _run(10, 3.0 * (2e-3 * D + 1e-5 * 4.0), D=D, t=4.0)
    np.testing.assert_allclose(needed_c_D(S, 1e-5), 2e-3, rtol=1e-12)
    # the gain term takes its share: 1e-3 per metre of net displacement leaves 1e-3 per metre of travel
    S = _run(10, 3.0 * (2e-3 * D), D=D, Y=-D)
    np.testing.assert_allclose(needed_c_D(S, 0.0, 1e-3), 1e-3, rtol=1e-12)
    # nothing to cover beyond sigma_0 and the spread: any c_D does
    assert np.all(needed_c_D(_run(3, 0.3, s0=0.1, sp=0.05, D=1.0), 0.0) <= 0.0)
    # an error at zero travel and time cannot be covered by c_D
    assert np.isinf(needed_c_D(_run(1, 1e-3), 0.0)).all()


def test_every_run_is_covered_not_only_the_pool():
    rng = np.random.default_rng(0)
    t = np.linspace(1.0, 600.0, 2000)
    # a long drift run: its error grows with time, at most c_t = 2e-5 m/s
    drift = _run(2000, 3.0 * 2e-5 * t * rng.uniform(0.0, 1.0, 2000), D=t * 0.05, t=t)
    # short horizons after contacts: error per travel (1e-3 /m), little time
    D = rng.uniform(0.0, 0.3, 400)
    contacts = _run(400, 3.0 * 1e-3 * D * rng.uniform(0.5, 1.0, 400), s0=5e-5, D=D, t=D / 0.05)
    c_D, c_t, c_Y, _ = calibrate([drift, contacts], coverage=0.995)
    assert c_t in C_T_GRID and c_Y in C_Y_GRID and (c_D > 0.0 or c_Y > 0.0)
    for S in (drift, contacts):
        e = S[:, 0]
        assert np.mean(e <= 3.0 * _sigma(S, c_D, c_t, c_Y)) >= 0.995
    # the pooled quantile would have left the contact run short
    pooled = np.concatenate([drift, contacts])
    c_pool = max(float(np.quantile(needed_c_D(pooled, 2e-5), 0.995)), 0.0)
    assert np.mean(contacts[:, 0] <= 3.0 * _sigma(contacts, c_pool, 2e-5)) < 0.995
