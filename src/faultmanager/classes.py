"""Fault classes of the diagnosis, in output order.

Codes 0-13 and 99 are the rows of the paper's Table 1 (INTERFACE.md); 98,
``model_not_valid``, says that the commissioned model does not vouch for the
operating point (no sensor or process fault is diagnosed from residuals while
it holds; docs/core.md, "Commissioned envelope"); 23/24 ``y_suspect_pos/neg``
report a pattern of a position-sensor fault that does not exclude every
explanation under which the soft sensor would be wrong (no switch; docs/core.md,
"Never harm"). Codes
14-22 go beyond the paper and are diagnosed directly, without the parity
equations' rules: a sensor whose value is non-finite (NaN, inf) or
physically impossible (outside the plausibility range of ``Params``) as
``<sensor>_invalid`` (``y_invalid`` is a position-sensor fault and switches
to the soft sensor); a spool-sensor fault, seen by the spool residual of
:mod:`.spool` when the host gives the valve command u, as
``y_V_offset_pos`` / ``y_V_offset_neg`` (sign of the windowed y_V error).

Faults of kinds the paper does not treat (drift, gain, stuck, added noise) are
not separate classes: their residual pattern is the pattern of an offset of
the same sign (see docs/core.md), so a drifting, stuck or wrongly scaled
position sensor is diagnosed as ``y_offset_pos`` or ``y_offset_neg`` and
the soft sensor takes over just the same.
"""

CLASSES = [
    (0, "fault_free"),
    (1, "supply_line_congestion"),
    (2, "return_line_congestion"),
    (3, "internal_leakage"),
    (4, "p_A_offset_pos"),
    (5, "p_A_offset_neg"),
    (6, "p_B_offset_pos"),
    (7, "p_B_offset_neg"),
    (8, "p_P_offset_pos"),
    (9, "p_P_offset_neg"),
    (10, "p_S_offset_pos"),
    (11, "p_S_offset_neg"),
    (12, "y_offset_pos"),
    (13, "y_offset_neg"),
    (14, "p_S_invalid"),
    (15, "p_P_invalid"),
    (16, "p_A_invalid"),
    (17, "p_B_invalid"),
    (18, "T_P_invalid"),
    (19, "y_V_invalid"),
    (20, "y_invalid"),
    (21, "y_V_offset_pos"),
    (22, "y_V_offset_neg"),
    (99, "unknown"),
    # appended after unknown (the output order of the degree_* variables; value references stay)
    (98, "model_not_valid"),
    (23, "y_suspect_pos"),
    (24, "y_suspect_neg"),
]

CODES = [c for c, _ in CLASSES]
NAMES = [n for _, n in CLASSES]
CODE = {n: c for c, n in CLASSES}
INDEX = {n: i for i, n in enumerate(NAMES)}

#: The rule-based classes (rows of Table 1 apart from fault_free).
TABLE_CLASSES = NAMES[1:14]

#: Sensor order of Manager.step and the ``<sensor>_invalid`` classes.
SENSORS = ("p_S", "p_P", "p_A", "p_B", "T_P", "y_V", "y")
INVALID_CLASS = {s: s + "_invalid" for s in SENSORS}

#: Classes only decided without the fault-symptom rules (Diagnoser.step's ``direct_class``; that
#: also carries y_offset_pos/neg from a pulse of the reading, Manager._pulse_class, which the rules
#: decide too and which therefore are not among these).
DIRECT_CLASSES = tuple(n for n in NAMES if n.endswith("_invalid") or n.startswith("y_V_offset_"))

#: The position-sensor classes reported instead while the switch is refused (ambiguous evidence).
SUSPECT_CLASS = {"y_offset_pos": "y_suspect_pos", "y_offset_neg": "y_suspect_neg"}

#: Classes that mean "the piston position sensor is faulty": switch to the soft sensor.
POSITION_SENSOR_CLASSES = frozenset({"y_offset_pos", "y_offset_neg", "y_invalid"})

#: The paper's Table 1 (reference; columns r_1 ... r_5; -1 decreased, 0 normal, +1 increased).
PAPER_TABLE = {
    "fault_free": (0, 0, 0, 0, 0),
    "supply_line_congestion": (-1, -1, 1, 1, 0),
    "return_line_congestion": (1, 1, -1, -1, 1),
    "internal_leakage": (-1, -1, 1, 1, 0),
    "p_A_offset_pos": (1, 1, 0, 0, 1),
    "p_A_offset_neg": (-1, -1, 0, 0, -1),
    "p_B_offset_pos": (0, 0, -1, -1, -1),
    "p_B_offset_neg": (0, 0, 1, 1, 1),
    "p_P_offset_pos": (-1, 0, 1, 0, 0),
    "p_P_offset_neg": (1, 0, -1, 0, 0),
    "p_S_offset_pos": (0, -1, 0, 1, 0),
    "p_S_offset_neg": (0, 1, 0, -1, 0),
    "y_offset_pos": (1, 1, 1, 1, 1),
    "y_offset_neg": (-1, -1, -1, -1, -1),
}
