"""``navgame run --set COMPONENT.VARIABLE=VALUE``: parameters of a system's components from text."""
from __future__ import annotations

import dataclasses
import math

from ..cosim.components import BOOLEAN, INTEGER
from ..cosim.engines import model_interface
from ..cosim.structure import SystemDescription
from ..errors import InvalidInputError

__all__ = ["set_start_values"]

_INT32 = (-2 ** 31, 2 ** 31 - 1)
_BOOLEANS = {"true": True, "false": False, "1": True, "0": False}


def _parse_start_value(option: str, column: str, kind: str, text: str):
    """The value of ``--set`` in the variable's FMI type (Real finite, Integer int32)."""
    if kind == BOOLEAN:
        if text.strip().lower() not in _BOOLEANS:
            raise InvalidInputError(f"{option}: value {text!r} is not a Boolean ({column} is a "
                                    f"Boolean parameter: true, false, 1 or 0)")
        return _BOOLEANS[text.strip().lower()]
    try:
        value = float(text)
    except ValueError:
        raise InvalidInputError(f"{option}: value {text!r} is not a number ({column} is "
                                f"{'an' if kind == INTEGER else 'a'} {kind} parameter)") from None
    if not math.isfinite(value):
        raise InvalidInputError(f"{option}: value {text!r} is not finite")
    if kind != INTEGER:
        return value
    if not value.is_integer() or not _INT32[0] <= value <= _INT32[1]:
        raise InvalidInputError(f"{option}: value {text!r} is not a whole number in the 32-bit "
                                f"range ({column} is an Integer parameter)")
    return int(value)


def set_start_values(system: SystemDescription, assignments, capacity: int) -> SystemDescription:
    """``system`` with parameters overridden by ``COMPONENT.VARIABLE=VALUE`` texts (``--set``).

    The variable must be a parameter of the component's model; the check uses the model's
    declared variables (:func:`~navgame.orchestration.cosim.engines.model_interface`, the
    variables of its FMU's model description), so the fmu, inprocess and libcosim engines accept
    and refuse the same assignments before anything is built, run or written. VALUE is in the variable's SI unit. A later assignment of the
    same variable wins.
    """
    if not assignments:
        return system
    specs = {spec.name: spec for spec in system.components}
    updates: dict[str, dict] = {}
    for text in assignments:
        option = f"--set {text!r}"
        target, sep, value_text = text.partition("=")
        target = target.strip()
        if not sep or "." not in target:
            raise InvalidInputError(f"{option}: expected COMPONENT.VARIABLE=VALUE")
        # component names may themselves hold dots (target names): the longest one that fits
        matches = [name for name in specs if target.startswith(name + ".")]
        if not matches:
            raise InvalidInputError(f"{option}: unknown component '{target.partition('.')[0]}' "
                                    f"(components: {', '.join(specs)})")
        name = max(matches, key=len)
        variable = target[len(name) + 1:]
        spec = specs[name]
        info = model_interface(spec.model, capacity).variables.get(variable)
        if info is None:
            raise InvalidInputError(f"{option}: component '{name}' ({spec.model}) has no "
                                    f"variable '{variable}'")
        if info.causality != "parameter":
            raise InvalidInputError(f"{option}: '{name}.{variable}' is not a parameter (causality "
                                    f"{info.causality}); only parameters can be set")
        value = _parse_start_value(option, f"{name}.{variable}", info.type, value_text.strip())
        updates.setdefault(name, {})[variable] = value
    components = tuple(dataclasses.replace(spec, start_values={**spec.start_values, **updates[spec.name]})
                       if spec.name in updates else spec for spec in system.components)
    return dataclasses.replace(system, components=components)
