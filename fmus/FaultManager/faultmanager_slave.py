"""FaultManager.fmu's facade: maps the FMI variables of modelDescription/FaultManager.xml to the core.

Nothing but the mapping lives here (the FMI machinery is :mod:`.xmlslave`,
the fault management is the ``faultmanager`` core, shipped in the FMU's
private package next to this file):

* inputs ``p_S, p_P, p_A, p_B, T_P, y_V, y`` and ``u`` -> ``Manager.step`` arguments;
* outputs and parameters -> attributes of :class:`faultmanager.Manager` and
  fields of :class:`faultmanager.Params`, through the core's own table
  :mod:`faultmanager.interface` (which the harness's direct mode uses too).
"""

from pathlib import Path

from .faultmanager import Manager
from .faultmanager.interface import OUTPUTS, params_from_interface
from .xmlslave import XmlSlave


class FaultManagerSlave(XmlSlave):
    """FMI facade of :class:`faultmanager.Manager`."""

    INPUT_ARGS = ("p_S", "p_P", "p_A", "p_B", "T_P", "y_V", "y", "u")
    OUTPUTS = OUTPUTS
    SAMPLE_TIME = "T_0"
    EVENTS = ("m.fault_detected", "m.fault_class", "m.soft_sensor_active")
    #: before the first step the consolidated position (and the soft sensor, not yet started)
    #: is the measured one: a master that reads y_C before stepping feeds its controller y,
    #: not 0 (modelDescription.xml: InitialUnknowns y_C, y_hat depend on y)
    INITIAL = {"y_C": "y", "y_hat": "y"}

    def make_core(self, params):
        p = params_from_interface(params)
        # the packaged commissioning data and symptom table from this instance's own resources
        # location: the core's module (shared by every instance of this build in a process) may
        # have been imported from another extraction of the FMU, since deleted - its default path
        # would then silently fall back to nominal parameters
        data = Path(self.resources) / __package__ / "faultmanager" / "data"
        if not p.commissioning_file:
            p.commissioning_file = str(data / "commissioning.json")
        if not p.symptom_table_file:
            p.symptom_table_file = str(data / "symptom_table.json")
        return Manager(p)
