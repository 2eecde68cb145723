"""What the OSP and SSP exports share: the system typed against the FMUs' model descriptions.

A :class:`~navgame.orchestration.cosim.structure.SystemDescription` names variables; an export file has to
say their FMI type (``Real``, ``Integer``, ``Boolean``) and write their values as text.
:func:`typed_system` resolves every start value, connection, event and probe once against the
model descriptions of the FMUs that will be shipped, and refuses what no co-simulation tool
could run (unknown variables, connections between different value types, outputs fed into
outputs), so the writers only format.
"""
from __future__ import annotations

from dataclasses import dataclass
from io import BytesIO
from pathlib import Path
from xml.etree.ElementTree import Element, ElementTree, indent

from fmpy import read_model_description

from ..cosim.components import FMI3_TYPES
from ..cosim.structure import SystemDescription
from ..errors import InvalidInputError

__all__ = ["TypedSystem", "typed_system", "value_text", "xml_bytes"]


def value_text(kind: str, value) -> str:
    """``value`` as the lexical form of an XML Schema double, int or boolean."""
    if kind == "Real":
        return repr(float(value))
    if kind == "Integer":
        return str(int(value))
    if kind == "Boolean":
        return "true" if value else "false"
    raise InvalidInputError(f"cannot export a value of type {kind}")


@dataclass(frozen=True)
class TypedSystem:
    """A system with the model description of every model it uses."""

    system: SystemDescription
    fmu_paths: dict[str, Path]
    model_descriptions: dict[str, object]

    def model_of(self, component: str) -> str:
        for spec in self.system.components:
            if spec.name == component:
                return spec.model
        raise InvalidInputError(f"system has no component '{component}'")

    def variable(self, component: str, name: str):
        """The fmpy ``ScalarVariable`` ``name`` of ``component``."""
        model = self.model_of(component)
        for var in self.model_descriptions[model].modelVariables:
            if var.name == name:
                return var
        raise InvalidInputError(f"component '{component}' ({model}) has no variable '{name}'")

    def start_values(self, component: str) -> list[tuple[object, object]]:
        """``(variable, value)`` of the component's start values, in the system's order."""
        spec = next(s for s in self.system.components if s.name == component)
        return [(self.variable(component, name), value) for name, value in spec.start_values.items()]

    def fmu_file_name(self, model: str) -> str:
        return self.fmu_paths[model].name


def typed_system(system: SystemDescription, fmu_paths: dict[str, Path]) -> TypedSystem:
    """Resolve ``system`` against the FMUs; :class:`InvalidInputError` names what does not fit."""
    missing = sorted(system.models() - set(fmu_paths))
    if missing:
        raise InvalidInputError(f"no FMU given for model(s) {', '.join(missing)}")
    descriptions = {}
    for model in sorted(system.models()):
        try:
            descriptions[model] = read_model_description(str(fmu_paths[model]), validate=True)
        except Exception as exc:  # fmpy raises several kinds for foreign or broken archives
            raise InvalidInputError(f"{fmu_paths[model]}: not a usable FMU ({exc})") from None
        for var in descriptions[model].modelVariables:
            # an FMI 3.0 variant's Float64/Int32 are the SSP 1.0 (SSC/SSV) types Real/Integer
            var.type = FMI3_TYPES.get(var.type, var.type)
    typed = TypedSystem(system, dict(fmu_paths), descriptions)
    for spec in system.components:
        for var, _ in typed.start_values(spec.name):
            if var.causality not in ("parameter", "input"):
                raise InvalidInputError(f"start value for '{spec.name}.{var.name}', which is a "
                                        f"{var.causality}, not a parameter or input")
    for con in system.connections:
        src = typed.variable(con.source, con.source_variable)
        dst = typed.variable(con.target, con.target_variable)
        if src.causality != "output" or dst.causality != "input":
            raise InvalidInputError(f"connection {con.source}.{con.source_variable} -> "
                                    f"{con.target}.{con.target_variable} must go from an output "
                                    f"to an input")
        if src.type != dst.type:
            raise InvalidInputError(f"connection {con.source}.{con.source_variable} ({src.type}) -> "
                                    f"{con.target}.{con.target_variable} ({dst.type}) joins "
                                    f"different value types")
    for event in system.events:
        typed.variable(event.component, event.variable)
    for probe in system.probes:
        typed.variable(probe.component, probe.variable)
    return typed


def xml_bytes(root: Element) -> bytes:
    """Indented UTF-8 XML document with declaration."""
    tree = ElementTree(root)
    indent(tree, space="  ")
    buffer = BytesIO()
    tree.write(buffer, encoding="UTF-8", xml_declaration=True)
    return buffer.getvalue() + b"\n"
