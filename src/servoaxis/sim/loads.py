"""Load force profiles F_load(t) for the plant's input ``F_load`` [N] (positive against extension).

A scenario's ``load`` is a plain dict with ``kind`` and the function's
arguments, like its ``trajectory``; None (the default) leaves F_load at 0.
The chamber pressures carry the load: with the piston at rest,
p_A A_A - p_B A_B = F_load (friction apart).
"""

import numpy as np

from .trajectories import call_kind


def steps(t, levels=(0.0, 2000.0, -2000.0, 0.0), period=2.0, start=1.0):
    """Piecewise-constant force, each level held ``period`` seconds from ``start`` on, cycling."""
    t = np.asarray(t, dtype=float)
    levels = np.asarray(levels, dtype=float)
    index = (np.floor(np.maximum(t - start, 0.0) / period).astype(int)) % len(levels)
    return np.where(t < start, 0.0, levels[index])


def ramp(t, peak=5000.0, rise=5.0, hold=2.0, start=1.0):
    """0 -> ``peak`` [N] over ``rise`` s, held ``hold`` s, back to 0 over ``rise`` s, repeated."""
    t = np.asarray(t, dtype=float)
    tau = np.mod(np.maximum(t - start, 0.0), 2.0 * rise + 2.0 * hold)
    up = np.clip(tau / rise, 0.0, 1.0)
    down = np.clip((tau - rise - hold) / rise, 0.0, 1.0)
    return np.where(t < start, 0.0, peak * (up - down))


def sine(t, amplitude=2000.0, frequency=0.2, offset=0.0):
    """offset + amplitude sin(2 pi f t)."""
    return offset + amplitude * np.sin(2.0 * np.pi * frequency * np.asarray(t, dtype=float))


def constant(t, force=0.0):
    return np.full_like(np.asarray(t, dtype=float), force)


def sequence(t, segments=()):
    """Segments one after the other (each a load dict with its ``duration``), as
    :func:`servoaxis.sim.trajectories.sequence`."""
    t = np.asarray(t, dtype=float)
    out = np.zeros_like(t)
    t0 = 0.0
    for seg in segments:
        seg = dict(seg)
        duration = float(seg.pop("duration"))
        sel = (t >= t0) & (t < t0 + duration)
        f = make(seg, t[sel] - t0)
        out[sel] = 0.0 if f is None else f
        t0 += duration
    return out


KINDS = {f.__name__: f for f in (steps, ramp, sine, constant, sequence)}


def make(spec, t):
    """Evaluate the load ``spec`` (dict with ``kind``, or None: no load) at ``t``."""
    if not spec:
        return None
    return call_kind(KINDS, spec, "steps", "load", t)
