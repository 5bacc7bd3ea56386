"""Reference trajectories y_ref(t) for the position loop.

Each function returns y_ref sampled at ``t`` (numpy array, seconds) in metres.
A trajectory is described by a plain dict (from a scenario's TOML) and built
with :func:`make`; ``kind`` picks the function, the other keys are its
arguments.
"""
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
    # Scale over one long period so the same arguments give the same peak on any t.
    grid = np.linspace(0.0, 100.0, 100001)
    def shape(tt):
        return np.sin(2.0 * np.pi * np.multiply.outer(tt, frequencies) + phases).sum(axis=-1)

    peak = np.abs(shape(grid)).max()
    return offset + amplitude * shape(np.asarray(t, dtype=float)) / peak


def constant(t, offset=0.15):
    """Hold one position."""
    return np.full_like(np.asarray(t, dtype=float), offset)


KINDS = {f.__name__: f for f in (sine, triangle, steps, multisine, constant)}


def make(spec, t):
    """Evaluate the trajectory ``spec`` (dict with ``kind`` and arguments) at ``t``."""
    spec = dict(spec or {"kind": "sine"})
    kind = spec.pop("kind", "sine")
    try:
        function = KINDS[kind]
    except KeyError:
        raise ValueError(f"unknown trajectory kind {kind!r}; known: {', '.join(KINDS)}") from None
    return function(np.asarray(t, dtype=float), **spec)
