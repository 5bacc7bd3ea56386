"""faultmanager: fault management of a hydraulic servo axis (the pure core, no FMI).

Implements "Displacement Sensor Fault Tolerance for Hydraulic Servo Axis":
five parity equations (:mod:`.parity`), fuzzy diagnosis (:mod:`.fuzzy`),
DSFI parameter estimation (:mod:`.dsfi`, :mod:`.estimator`) of the physical
model (:mod:`.model`), and the soft sensor (:mod:`.softsensor`), combined
per axis by :class:`Manager` with its :class:`Params`.
"""

from typing import TYPE_CHECKING, Any

from .classes import CLASSES

if TYPE_CHECKING:
    from .manager import Manager
    from .params import Params

__all__ = ["Manager", "Params", "CLASSES"]


def __getattr__(name: str) -> Any:
    """Manager and Params on first use (PEP 562): a process that only needs the class table
    (a campaign worker running the FMU, which carries its own core) skips the core's import."""
    if name == "Manager":
        from .manager import Manager

        return Manager
    if name == "Params":
        from .params import Params

        return Params
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
