"""FaultManager.fmu's facade: maps the FMI variables of modelDescription/FaultManager.xml to the core.

Nothing but the mapping lives here (the FMI machinery is :mod:`.xmlslave`,
the fault management is the ``faultmanager`` core, shipped in the FMU's
private package next to this file):

* inputs ``p_S, p_P, p_A, p_B, T_P, y_V, y`` -> ``Manager.step`` arguments;
* outputs and parameters -> attributes of :class:`faultmanager.Manager` and
  fields of :class:`faultmanager.Params`, through the core's own table
  :mod:`faultmanager.interface` (which the harness's direct mode uses too).
"""
from .faultmanager import Manager
from .faultmanager.interface import OUTPUTS, params_from_interface
from .xmlslave import XmlSlave


class FaultManagerSlave(XmlSlave):
    """FMI facade of :class:`faultmanager.Manager`."""

    INPUT_ARGS = ("p_S", "p_P", "p_A", "p_B", "T_P", "y_V", "y")
    OUTPUTS = OUTPUTS
    SAMPLE_TIME = "T_0"

    def make_core(self, params):
        return Manager(params_from_interface(params))

    def do_step(self, current_time, step_size):
        m = self._core
        before = (m.fault_detected, m.fault_class, m.soft_sensor_active)
        ok = XmlSlave.do_step(self, current_time, step_size)
        after = (m.fault_detected, m.fault_class, m.soft_sensor_active)
        if after != before:
            self.log_event(f"t = {current_time + step_size:.6f} s: fault_detected = {after[0]}, "
                           f"fault_class = {after[1]}, soft_sensor_active = {after[2]}")
        return ok
