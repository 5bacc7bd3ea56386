"""FaultManager.fmu's facade: maps the FMI variables of modelDescription/FaultManager.xml to the core.

Nothing but the mapping lives here (the FMI machinery is :mod:`.xmlslave`,
the fault management is the ``faultmanager`` core, shipped in the FMU's
private package next to this file):

* inputs ``p_S, p_P, p_A, p_B, T_P, y_V, y`` -> ``Manager.step`` arguments;
* outputs -> attributes of :class:`faultmanager.Manager`
  (``degree_<name>`` -> ``Manager.degrees`` in the order of
  ``faultmanager.classes.CLASSES``);
* parameters -> fields of :class:`faultmanager.Params` of the same name
  (``lambda`` -> ``lambda_``; ``threshold_1`` ... ``threshold_5`` ->
  ``thresholds``, all zero meaning "from the commissioning data").
"""
from .faultmanager import Manager, Params
from .faultmanager.classes import CLASSES
from .xmlslave import XmlSlave

_RENAMED = {"lambda": "lambda_"}
_THRESHOLDS = tuple(f"threshold_{i}" for i in range(1, 6))


def _outputs():
    out = {"y_C": "m.y_C", "y_hat": "m.y_hat", "soft_sensor_active": "m.soft_sensor_active",
           "fault_detected": "m.fault_detected", "fault_class": "m.fault_class",
           "G_AB_hat": "m.G_AB_hat", "kappa_A_hat": "m.kappa_A_hat"}
    for i in range(5):
        out[f"r_{i + 1}"] = f"m.r[{i}]"
        out[f"symptom_{i + 1}"] = f"m.symptoms[{i}]"
    for k, (_code, name) in enumerate(CLASSES):
        out[f"degree_{name}"] = f"m.degrees[{k}]"
    for j in range(4):
        out[f"theta_pos_{j}"] = f"m.theta_pos[{j}]"
        out[f"theta_neg_{j}"] = f"m.theta_neg[{j}]"
    return out


def params_from_fmi(values):
    """``Params`` from FMI parameter values ``{xml name: value}``."""
    values = dict(values)
    th = [values.pop(n) for n in _THRESHOLDS if n in values]
    kw = {_RENAMED.get(n, n): v for n, v in values.items()}
    if th:
        if all(x == 0.0 for x in th):
            kw["thresholds"] = None
        elif all(x > 0.0 for x in th) and len(th) == 5:
            kw["thresholds"] = tuple(float(x) for x in th)
        else:
            raise ValueError(f"threshold_1..threshold_5 must be all > 0 or all 0 (commissioning data), got {th}")
    return Params(**kw)


class FaultManagerSlave(XmlSlave):
    """FMI facade of :class:`faultmanager.Manager`."""

    INPUT_ARGS = ("p_S", "p_P", "p_A", "p_B", "T_P", "y_V", "y")
    OUTPUTS = _outputs()
    SAMPLE_TIME = "T_0"

    def make_core(self, params):
        return Manager(params_from_fmi(params))

    def do_step(self, current_time, step_size):
        m = self._core
        before = (m.fault_detected, m.fault_class, m.soft_sensor_active)
        ok = XmlSlave.do_step(self, current_time, step_size)
        after = (m.fault_detected, m.fault_class, m.soft_sensor_active)
        if after != before:
            self.log_event(f"t = {current_time + step_size:.6f} s: fault_detected = {after[0]}, "
                           f"fault_class = {after[1]}, soft_sensor_active = {after[2]}")
        return ok
