"""faultmanager: fault management of a hydraulic servo axis (the pure core, no FMI).

Implements "Displacement Sensor Fault Tolerance for Hydraulic Servo Axis":
five parity equations (:mod:`.parity`), fuzzy diagnosis (:mod:`.fuzzy`),
DSFI parameter estimation (:mod:`.dsfi`, :mod:`.estimator`) of the physical
model (:mod:`.model`), and the soft sensor (:mod:`.softsensor`), combined
per axis by :class:`Manager` with its :class:`Params`.
"""

from .classes import CLASSES
from .manager import Manager
from .params import Params

__all__ = ["Manager", "Params", "CLASSES"]
