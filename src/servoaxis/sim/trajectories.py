"""Reference trajectories y_ref(t) for the position loop.

Each function returns y_ref sampled at ``t`` (numpy array, seconds) in metres.
A trajectory is described by a plain dict (from a scenario's TOML) and built
with :func:`make`; ``kind`` picks the function, the other keys are its
arguments.
"""

import functools

import numpy as np


def sine(t, offset=0.15, amplitude=0.0375, frequency=0.5, phase=0.0):
    """offset + amplitude sin(2 pi f t + phase)."""
    return offset + amplitude * np.sin(2.0 * np.pi * frequency * t + phase)


def triangle(t, offset=0.15, amplitude=0.05, frequency=0.25):
    """Constant-speed sweeps between offset -/+ amplitude (speed 4 A f)."""
    phase = (t * frequency) % 1.0
    tri = np.where(phase < 0.5, 4.0 * phase - 1.0, 3.0 - 4.0 * phase)
    return offset + amplitude * tri


def steps(t, levels=(0.10, 0.20, 0.15, 0.05, 0.25), period=2.0):
    """Piecewise-constant set points, each held for ``period`` seconds, cycling."""
    levels = np.asarray(levels, dtype=float)
    index = (np.floor(t / period).astype(int)) % len(levels)
    return levels[index]


def multisine(t, offset=0.15, amplitude=0.05, frequencies=(0.13, 0.31, 0.57, 1.1), seed=0):
    """Sum of sines with random phases, scaled so that the peak is ``amplitude``.

    Persistently exciting over both spool branches: what parameter estimation wants.
    """
    frequencies = np.asarray(frequencies, dtype=float)
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, len(frequencies))
    peak = _multisine_peak(tuple(frequencies.tolist()), seed)
    return offset + amplitude * _multisine_shape(np.asarray(t, dtype=float), frequencies, phases) / peak


def _multisine_shape(t, frequencies, phases):
    return np.sin(2.0 * np.pi * np.multiply.outer(t, frequencies) + phases).sum(axis=-1)


@functools.lru_cache(maxsize=64)
def _multisine_peak(frequencies, seed):
    """The peak of the unit multisine over one long grid, so the same arguments give the same
    peak on any t. Cached: 100 001 points x the frequencies cost about 25 ms, which was a tenth
    of a 1-s campaign run (the same few trajectories recur in every run of a campaign)."""
    f = np.asarray(frequencies, dtype=float)
    phases = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, len(f))
    return float(np.abs(_multisine_shape(np.linspace(0.0, 100.0, 100001), f, phases)).max())


def constant(t, offset=0.15):
    """Hold one position."""
    return np.full_like(np.asarray(t, dtype=float), offset)


def trapezoid(t, offset=0.15, amplitude=0.08, speed=0.05, dwell=1.0, start=0.5):
    """A machine cycle: hold, move at constant ``speed`` [m/s] to offset + amplitude, hold ``dwell``
    seconds, move back to offset - amplitude, hold, and so on (the first move after ``start`` s,
    from offset). Constant-speed moves with dwells: the operation of a press or a handling axis."""
    t = np.asarray(t, dtype=float)
    ramp = 2.0 * amplitude / speed  # one move from one end to the other
    period = 2.0 * (ramp + dwell)
    tau = np.mod(np.maximum(t - start, 0.0) + 0.5 * ramp, period)  # phase: the cycle starts mid-move
    up = np.clip(tau / ramp, 0.0, 1.0)
    down = np.clip((tau - ramp - dwell) / ramp, 0.0, 1.0)
    y = offset - amplitude + 2.0 * amplitude * (up - down)
    return np.where(t < start, offset, y)


def ramp(t, start_position=0.05, end_position=0.25, speed=0.01, start=0.5):
    """One constant-speed move from ``start_position`` to ``end_position`` (either direction) at
    ``speed`` [m/s], starting at ``start`` s, then hold: the slow feed of a machine axis."""
    t = np.asarray(t, dtype=float)
    sign = 1.0 if end_position >= start_position else -1.0
    travel = np.clip(np.maximum(t - start, 0.0) * speed, 0.0, abs(end_position - start_position))
    return start_position + sign * travel


def sequence(t, segments=(), blend=0.0):
    """Segments one after the other: each a trajectory dict with its ``duration`` [s], evaluated
    on its own time axis (starting at 0 where the segment starts); the last one holds on.
    ``blend`` [s]: each segment fades in from where the previous one ended (a linear blend over
    that time), so the set point has no jump between segments."""
    if not segments:
        raise ValueError("a sequence trajectory needs at least one segment")
    t = np.asarray(t, dtype=float)
    out = np.empty_like(t)
    t0 = 0.0
    last = None
    for i, seg in enumerate(segments):
        seg = dict(seg)
        duration = float(seg.pop("duration"))
        sel = (t >= t0) & ((t < t0 + duration) | (i == len(segments) - 1))
        local = t[sel] - t0
        y = make(dict(seg), local)
        if blend > 0.0 and last is not None:
            w = np.clip(local / blend, 0.0, 1.0)
            y = (1.0 - w) * last + w * y
        out[sel] = y
        if blend > 0.0:  # where this segment ends: the start of the next one's blend
            # its value just before `duration` (the left limit): at `duration` itself a steps segment
            # of whole periods is already on its next cycle's first level
            end = float(make(dict(seg), np.array([duration * (1.0 - 1e-12)]))[0])
            w_end = min(duration / blend, 1.0)
            last = end if last is None else (1.0 - w_end) * last + w_end * end
        t0 += duration
    out[t < 0.0] = out[t >= 0.0][0] if np.any(t >= 0.0) else 0.0
    return out


KINDS = {f.__name__: f for f in (sine, triangle, steps, multisine, constant, trapezoid, ramp, sequence)}


def call_kind(kinds, spec, default, what, t):
    """``kinds[kind](t, **arguments)`` of the dict ``spec`` (its ``kind``, ``default`` without one; the
    rest are the arguments); an unknown kind is a ValueError naming ``what`` and the known ones."""
    spec = dict(spec)
    kind = spec.pop("kind", default)
    try:
        function = kinds[kind]
    except KeyError:
        raise ValueError(f"unknown {what} kind {kind!r}; known: {', '.join(kinds)}") from None
    return function(np.asarray(t, dtype=float), **spec)


def make(spec, t):
    """Evaluate the trajectory ``spec`` (dict with ``kind`` and arguments) at ``t``."""
    return call_kind(KINDS, spec or {"kind": "sine"}, "sine", "trajectory", t)
