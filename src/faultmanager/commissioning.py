"""The commissioned model of one axis: what a commissioning file gives the core, with Params' overrides.

The paper (section 2): "For the parity equation itself, different sets of
system parameters for different fluid temperatures have been determined by
measurements at the time of the initiation of the hydraulic servo axis."
A commissioning file (``servoaxis commission``; the core ships
``data/commissioning.json``) holds those parameter sets (per temperature,
per residual, :mod:`.parity`), the spool overlap, the adaptive thresholds of
the short and the long window and the bound of the residual spread.

:func:`resolve` applies ``Params``: thresholds given there replace the
file's (and with them the file's spread bound and long window, which belong
to the file's thresholds); without a file the nominal model and wide
thresholds are used, with a warning.
"""
import warnings
from dataclasses import dataclass

from .parity import ParitySet, load_commissioning, nominal_theta


@dataclass
class Commissioned:
    """The model and thresholds the core runs with (see the module docstring)."""

    parity_set: ParitySet
    overlap: float
    thresholds: list
    slopes: list
    spread: tuple | None
    long: dict | None
    from_file: bool


def _from_file(data, p, path):
    if int(data.get("W", p.W)) != int(p.W) and p.thresholds is None:
        raise ValueError(f"{path} was commissioned with W = {data['W']}, Params.W = {p.W}: "
                         "commission again or give thresholds")
    spread = (data["spread_threshold"], data.get("spread_slope", 0.0)) if "spread_threshold" in data else None
    long = None             # the long window's thresholds (only from a file commissioned with W_long)
    if p.W_long and int(data.get("W_long", 0)) == int(p.W_long) and "long_thresholds" in data:
        long = {"thresholds": data["long_thresholds"], "slopes": data["long_threshold_slopes"],
                "spread": (data["long_spread_threshold"], data["long_spread_slope"]),
                "W": int(p.W_long)}
    return Commissioned(ParitySet(data["temperatures"], data["theta"]), float(data.get("y_V_overlap", 0.0)),
                        data["thresholds"], data.get("threshold_slopes"), spread, long, True)


def _nominal(p):
    warnings.warn("no commissioning data: nominal parity parameters and thresholds", stacklevel=3)
    return Commissioned(ParitySet([313.15], [nominal_theta(p)]), 0.0, [1e-3 * p.W / 50.0] * 5, [0.2] * 5,
                        None, None, False)


def resolve(p) -> Commissioned:
    """The commissioned model for ``Params`` p: its file (or the packaged one), then p's overrides."""
    path = p.commissioning_path()
    try:
        data = load_commissioning(path)
    except FileNotFoundError:
        if p.commissioning_file:
            raise
        data = None
    c = _from_file(data, p, path) if data is not None else _nominal(p)
    if p.thresholds is not None:
        c.thresholds = list(p.thresholds)
        c.slopes = None
        c.spread = None       # the commissioned spread bound belongs to the commissioned thresholds
        c.long = None
    if p.threshold_slopes is not None:
        c.slopes = list(p.threshold_slopes)
    if p.spread_threshold > 0.0:
        c.spread = (p.spread_threshold, p.spread_slope)
    c.thresholds = [float(t) for t in c.thresholds]
    c.slopes = [float(t) for t in c.slopes] if c.slopes is not None else [0.0] * 5
    return c
