"""The plant's true characteristics, for drawing estimates against them.

The formulas live once, in fmus/HydraulicServoAxis/valve_curve.py
(beside model.c, which they mirror); this module only loads that file.
"""

import importlib.util
from functools import lru_cache

from ..paths import model_dir

VALVE_CURVE = model_dir("HydraulicServoAxis") / "valve_curve.py"


@lru_cache(maxsize=1)
def _valve_module():
    spec = importlib.util.spec_from_file_location("servoaxis_valve_curve", VALVE_CURVE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def valve_curve(plant_parameters=None):
    """b_V(y_V) of chamber A (paper eqs. 1, 2) of the plant with its default
    parameters (overridden by ``plant_parameters``), as a function of y_V."""
    module = _valve_module()
    params = module.load_params(**(plant_parameters or {}))
    return lambda y_V: module.b_VA(y_V, params)
