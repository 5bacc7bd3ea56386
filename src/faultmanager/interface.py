"""The Manager's outputs and parameters under the names of the project's
interface (INTERFACE.md), for every host of the core: the FMU facade and the
harness's direct mode both map through here, so the two cannot disagree.
"""

from collections.abc import Callable, Iterable, Mapping

from .classes import CLASSES
from .params import Params

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing at run time
if TYPE_CHECKING:
    from typing import Any

    from .manager import Manager

#: output name -> expression on the Manager ``m`` that gives its value, in
#: the order the harness records them
OUTPUTS = {
    "y_C": "m.y_C",
    "y_hat": "m.y_hat",
    "soft_sensor_active": "m.soft_sensor_active",
    "fault_detected": "m.fault_detected",
    "fault_class": "m.fault_class",
}
OUTPUTS.update({f"r_{i + 1}": f"m.r[{i}]" for i in range(5)})
OUTPUTS.update({f"symptom_{i + 1}": f"m.symptoms[{i}]" for i in range(5)})
OUTPUTS.update({f"degree_{name}": f"m.degrees[{k}]" for k, (_code, name) in enumerate(CLASSES)})
OUTPUTS.update({f"theta_pos_{j}": f"m.theta_pos[{j}]" for j in range(4)})
OUTPUTS.update({f"theta_neg_{j}": f"m.theta_neg[{j}]" for j in range(4)})
OUTPUTS.update({"G_AB_hat": "m.G_AB_hat", "kappa_A_hat": "m.kappa_A_hat"})
OUTPUTS.update({"r_V": "m.r_V", "symptom_V": "m.symptom_V"})
OUTPUTS.update({"model_valid": "m.model_valid"})
OUTPUTS.update(
    {
        "second_fault_class": "m.second_fault_class",
        "soft_sensor_healthy": "m.soft_sensor_healthy",
        "y_hat_sigma": "m.y_hat_sigma",
        "offset_compensated": "m.offset_compensated",
        "y_offset_hat": "m.y_offset_hat",
    }
)

_RENAMED = {"lambda": "lambda_"}
_THRESHOLDS = tuple(f"threshold_{i}" for i in range(1, 6))


def output_getter(names: Iterable[str]) -> Callable[["Manager"], tuple[float, ...]]:
    """A function ``m -> tuple`` of the outputs ``names`` (compiled once, one call per sample)."""
    # eval gives Any: the lambda compiled from OUTPUTS returns the named Real/Integer/Boolean outputs
    return eval(  # type: ignore[no-any-return]  # noqa: S307 - our own table
        "lambda m: (" + ", ".join(OUTPUTS[n] for n in names) + ",)"
    )


def params_from_interface(values: "Mapping[str, Any]") -> Params:
    """``Params`` from parameter values under the interface's names ``{name: value}``
    (``lambda`` -> ``lambda_``; ``threshold_1`` ... ``threshold_5`` -> ``thresholds``,
    all zero meaning "from the commissioning data")."""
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
