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

import os
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, replace

from .parity import ParitySet, load_commissioning, nominal_theta

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from typing import Any, TypedDict

    from .envelope import EnvelopeData
    from .fuzzy import PerRegime
    from .params import Params

    class LongWindow(TypedDict):
        """The long window's thresholds (a file commissioned with the Params' W_long)."""

        thresholds: PerRegime
        slopes: PerRegime
        spread: list[tuple[float, float]]  #: (s0, s1) per regime
        W: int

    class SpoolFit(TypedDict):
        """The ``spool`` entry of a commissioning file: the fitted drive and its residual's thresholds."""

        f_V: float
        zeta_V: float
        y_V_max: float
        y_V_threshold: float
        y_V_threshold_slope: float


#: what a commissioning file says it is; a file of another format or version is refused
FORMAT = "servoaxis-commissioning"
VERSION = 2
#: the axis's geometry a file is commissioned for: it must agree with the Params (relative tolerance)
GEOMETRY = ("A_A", "A_B", "V_0A", "V_0B", "stroke", "p_sensor_range", "y_V_max")
GEOMETRY_RTOL = 1e-6


class CommissioningError(ValueError):
    """A commissioning file that this core cannot use; the message names the field."""


def geometry_of(p: "Params") -> dict[str, float]:
    """The geometry fields of Params ``p`` as a commissioning file records them."""
    return {k: float(getattr(p, k)) for k in GEOMETRY}


def check_file(data: "dict[str, Any]", p: "Params", path: str | os.PathLike[str]) -> None:
    """Refuse a file of another format or version, or one whose geometry contradicts ``p``."""
    fmt, version = data.get("format"), data.get("version")
    if fmt != FORMAT or version != VERSION:
        raise CommissioningError(
            f"{path}: format {fmt!r} version {version!r}; this FaultManager reads "
            f"{FORMAT!r} version {VERSION} (commission the axis again with servoaxis commission)"
        )
    geo = data.get("geometry")
    if not isinstance(geo, dict):
        raise CommissioningError(f"{path}: no 'geometry' entry")
    for k in GEOMETRY:
        if k not in geo:
            raise CommissioningError(f"{path}: geometry lacks {k}")
        want, have = float(geo[k]), float(getattr(p, k))
        if abs(want - have) > GEOMETRY_RTOL * max(abs(want), abs(have)):
            raise CommissioningError(
                f"{path}: geometry field {k} = {want!r}, but the FaultManager's parameter "
                f"{k} = {have!r}: set {k} to the file's value (or use the file of this axis)"
            )
    if int(data.get("W", p.W)) != int(p.W) and p.thresholds is None:
        raise CommissioningError(
            f"{path}: commissioned with W = {data['W']}, the parameter W = {p.W}: commission again or give thresholds"
        )


@dataclass
class Commissioned:
    """The model and thresholds the core runs with (see the module docstring)."""

    parity_set: ParitySet
    overlap: float
    thresholds: "PerRegime"  #: per regime once resolve() has applied the Params
    slopes: "PerRegime | None"  #: likewise (None: none given, resolve() makes them zeros)
    spread: list[tuple[float, float]] | None  #: (s0, s1) per regime; None: 2 max thr_i
    long: "LongWindow | None"
    from_file: bool
    envelope: "EnvelopeData | None" = None  #: the region the model was fitted on (faultmanager.envelope)
    spool: "SpoolFit | None" = None  #: the fitted spool drive and its residual's thresholds
    regime_edges: tuple[float, ...] = ()  #: opening classes of the thresholds' regimes (faultmanager.regimes)
    dp_lam: float = 0.0  #: [Pa] the edges' laminar-turbulent transition (0: pure square root)


def spool_params(p: "Params", spool: "SpoolFit | None") -> "Params":
    """Params for the spool residual: the commissioned drive and thresholds where the file has them
    (recorded with u), else the parameters' data-sheet values. The commissioned floor and slope are
    never below the data-sheet ones (y_V_threshold, y_V_threshold_slope): the drive may drift with
    temperature beyond the recordings, and a host may hand over u a sample earlier or later than the
    recording's loop did (a lag shows in proportion to the spool's travel)."""
    if not spool:
        return p
    return replace(
        p,
        f_V=float(spool["f_V"]),
        zeta_V=float(spool["zeta_V"]),
        y_V_max=float(spool["y_V_max"]),
        y_V_threshold=max(float(spool["y_V_threshold"]), p.y_V_threshold),
        y_V_threshold_slope=max(float(spool["y_V_threshold_slope"]), p.y_V_threshold_slope),
    )


def params_from_file(path: str | os.PathLike[str], **overrides: object) -> "Params":
    """Params whose geometry (and T_0) are those of the commissioning file ``path``."""
    from .params import Params

    data = load_commissioning(path)
    p = Params(commissioning_file=str(path), T_0=float(data.get("T_0", 1e-3)))
    values: dict[str, Any] = {k: float(v) for k, v in data.get("geometry", {}).items() if k in GEOMETRY}
    values.update(overrides)
    return replace(p, **values)


def _from_file(data: "dict[str, Any]", p: "Params", path: str | os.PathLike[str]) -> Commissioned:
    check_file(data, p, path)
    spread = (
        list(zip(_flat(data["spread_threshold"]), _flat(data.get("spread_slope", 0.0))))
        if "spread_threshold" in data
        else None
    )
    long: LongWindow | None = None  # the long window's thresholds (only from a file commissioned with W_long)
    if p.W_long and int(data.get("W_long", 0)) == int(p.W_long) and "long_thresholds" in data:
        long = {
            "thresholds": data["long_thresholds"],
            "slopes": data["long_threshold_slopes"],
            "spread": list(zip(_flat(data["long_spread_threshold"]), _flat(data["long_spread_slope"]))),
            "W": int(p.W_long),
        }
    return Commissioned(
        ParitySet(data["temperatures"], data["theta"]),
        float(data.get("y_V_overlap", 0.0)),
        data["thresholds"],
        data.get("threshold_slopes"),
        spread,
        long,
        True,
        data.get("envelope"),
        data.get("spool"),
        tuple(data.get("regime_edges", ())),
        float(data.get("dp_lam", 0.0)),
    )


def _nominal(p: "Params") -> Commissioned:
    warnings.warn("no commissioning data: nominal parity parameters and thresholds", stacklevel=3)
    return Commissioned(
        ParitySet([313.15], [nominal_theta(p)]), 0.0, [1e-3 * p.W / 50.0] * 5, [0.2] * 5, None, None, False
    )


def resolve(p: "Params") -> Commissioned:
    """The commissioned model for ``Params`` p: its file (or the packaged one), then p's overrides."""
    path = p.commissioning_path()
    try:
        data: dict[str, Any] | None = load_commissioning(path)
    except FileNotFoundError:
        if p.commissioning_file:
            raise
        data = None
    c = _from_file(data, p, path) if data is not None else _nominal(p)
    if p.thresholds is not None:
        # given thresholds hold for every window (one regime); the commissioned spread bound and long
        # window belong to the commissioned thresholds
        c.thresholds, c.slopes, c.spread, c.long, c.regime_edges = [list(p.thresholds)], None, None, None, ()
    if p.threshold_slopes is not None:
        c.slopes = [list(p.threshold_slopes)] * len(_rows(c.thresholds))
    if p.spread_threshold > 0.0:
        c.spread = [(p.spread_threshold, p.spread_slope)] * len(_rows(c.thresholds))
    c.thresholds = _rows(c.thresholds)
    if min(min(row) for row in c.thresholds) <= 0.0:
        raise CommissioningError("every threshold floor must be positive (thresholds)")
    c.slopes = _rows(c.slopes) if c.slopes is not None else [[0.0] * 5 for _ in c.thresholds]
    if len(c.thresholds) != len(c.regime_edges) + 1:
        raise CommissioningError(f"{len(c.thresholds)} threshold rows for {len(c.regime_edges) + 1} regimes")
    return c


def _flat(v: float | list[float] | tuple[float, ...]) -> list[float]:
    """A per-regime list of floats (a single float is one regime)."""
    return [float(x) for x in v] if isinstance(v, (list, tuple)) else [float(v)]


def _rows(values: "Iterable[Any]") -> list[list[float]]:
    """Per-regime rows of 5 floats (a flat list of 5 is one row)."""
    values = list(values)
    if values and not isinstance(values[0], (list, tuple)):
        values = [values]
    return [[float(v) for v in row] for row in values]
