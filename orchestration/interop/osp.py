"""Export a system as an OSP configuration that libcosim (cosim CLI, libcosimpy) loads.

``export_osp`` writes into one directory

* the FMUs (copied unchanged),
* ``OspSystemStructure.xml`` (libcosim's configuration format, namespace
  ``http://opensimulationplatform.com/MSMI/OSPSystemStructure``, version 0.1): one
  ``Simulator`` per component with the scenario's start values as ``InitialValues``, the base
  step, the ``fixedStep`` algorithm (libcosim's fixed-step Jacobi master, the scheme of our own
  master), and the connections,
* ``<Model>_OspModelDescription.xml`` per FMU (OSP-IS, namespace
  ``https://open-simulation-platform.com/OspModelDescription/1.0.0``): the FMU's unit
  definitions and variable groups: positions (``LinearDisplacement`` of ``north``/``east``),
  angles (``AngularDisplacement``), speeds (``LinearVelocity``), turn rates
  (``AngularVelocity``) and one ``Generic`` group per structured prefix (``track[3]``,
  ``target[2]``, ``own``) whose variables share a causality,
* ``events.json`` when the system has timed events (manoeuvres): a libcosim scenario file
  (``override`` actions, ``end`` at the stop time so libcosim keeps the overrides to the end).

Connections whose variables form matching groups on both sides (a ship's ``position`` into the
tracker's ``target[k].position``, the tracker's ``track[k]`` into the controller's ``track[k]``)
are written as ``VariableGroupConnection`` — so libcosim has to read the OspModelDescription
files to build the system —, all others as ``VariableConnection``. Every connection joins
variables of one value type (Real, Integer ``track[k].status``); Boolean ``target[k].present``
is a start value, not a connection.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

from ..cosim.structure import SystemDescription
from ..files import atomic_write_bytes, copy_atomically, staged_directory
from .typed import TypedSystem, typed_system, value_text, xml_bytes

__all__ = ["EVENTS", "GROUP_KIND_ORDER", "OSP_MODEL_DESCRIPTION_NAMESPACE", "OSP_NAMESPACE",
           "POSITION_PAIRS", "SYSTEM_STRUCTURE", "UNIT_GROUP_KIND", "events_json", "export_osp",
           "exported_files", "group_connections", "model_description_file",
           "osp_model_description_xml", "osp_system_structure_xml", "variable_groups",
           "VariableGroup"]

OSP_NAMESPACE = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
OSP_MODEL_DESCRIPTION_NAMESPACE = "https://open-simulation-platform.com/OspModelDescription/1.0.0"
SYSTEM_STRUCTURE = "OspSystemStructure.xml"
EVENTS = "events.json"
#: Element order of OSP-IS ``VariableGroupsType`` (an xs:sequence) for the kinds used here.
GROUP_KIND_ORDER = ("Generic", "LinearVelocity", "AngularVelocity", "LinearDisplacement",
                    "AngularDisplacement")
#: FMI unit -> OSP-IS group kind of a single input or output of that unit.
UNIT_GROUP_KIND = {"rad": "AngularDisplacement", "m/s": "LinearVelocity", "rad/s": "AngularVelocity"}
#: (leaf names, group leaf name): pairs of variables that form a position.
POSITION_PAIRS = ((("north", "east"), "position"), (("initial_north", "initial_east"), "initial_position"))
_PREFIX = re.compile(r"^(.*\.)([^.]+)$")


@dataclass(frozen=True)
class VariableGroup:
    """One OSP-IS variable group: its element name (kind), name and variables in order."""

    kind: str
    name: str
    variables: tuple[str, ...]


def model_description_file(model_name: str) -> str:
    """Where libcosim looks for a model's OSP-IS description (next to the FMU)."""
    return f"{model_name}_OspModelDescription.xml"


def _split(name: str) -> tuple[str, str]:
    match = _PREFIX.match(name)
    return (match.group(1), match.group(2)) if match else ("", name)


def variable_groups(model_description) -> list[VariableGroup]:
    """The variable groups of one FMU, derived from its variable names, causalities and units."""
    variables = model_description.modelVariables
    by_name = {v.name: v for v in variables}
    groups: list[VariableGroup] = []
    prefixes: dict[str, list] = {}
    for var in variables:
        prefix, _ = _split(var.name)
        if prefix:
            prefixes.setdefault(prefix, []).append(var)
    for prefix, members in prefixes.items():
        if len({v.causality for v in members}) == 1 and members[0].causality in ("input", "output"):
            groups.append(VariableGroup("Generic", prefix[:-1], tuple(v.name for v in members)))
    grouped = set()
    for var in variables:
        prefix, leaf = _split(var.name)
        for (first, second), group_leaf in POSITION_PAIRS:
            partner = by_name.get(prefix + second)
            if leaf == first and partner is not None and partner.causality == var.causality:
                groups.append(VariableGroup("LinearDisplacement", prefix + group_leaf,
                                            (var.name, partner.name)))
                grouped.update((var.name, partner.name))
    for var in variables:
        kind = UNIT_GROUP_KIND.get(var.unit)
        if kind and var.causality in ("input", "output") and var.name not in grouped:
            groups.append(VariableGroup(kind, var.name, (var.name,)))
    names = [g.name for g in groups]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ValueError(f"{model_description.modelName}: variable group names not unique: {duplicates}")
    return sorted(groups, key=lambda g: GROUP_KIND_ORDER.index(g.kind))


def osp_model_description_xml(model_description) -> bytes:
    """``<Model>_OspModelDescription.xml``: unit definitions and variable groups of one FMU."""
    root = Element("OspModelDescription", {"xmlns": OSP_MODEL_DESCRIPTION_NAMESPACE, "version": "1.0"})
    units = SubElement(root, "UnitDefinitions")
    for unit in model_description.unitDefinitions:
        unit_el = SubElement(units, "Unit", name=unit.name)
        base = unit.baseUnit
        attrs = {k: str(getattr(base, k)) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
                 if getattr(base, k)}
        if base.factor != 1.0:
            attrs["factor"] = repr(base.factor)
        if base.offset:
            attrs["offset"] = repr(base.offset)
        SubElement(unit_el, "BaseUnit", attrs)
        for display in unit.displayUnits:
            d_attrs = {"name": display.name, "factor": repr(display.factor)}
            if display.offset:
                d_attrs["offset"] = repr(display.offset)
            SubElement(unit_el, "DisplayUnit", d_attrs)
    groups_el = SubElement(root, "VariableGroups")
    units_of = {v.name: v.unit for v in model_description.modelVariables}
    for group in variable_groups(model_description):
        group_el = SubElement(groups_el, group.kind, name=group.name)
        for name in group.variables:
            attrs = {"ref": name}
            if units_of.get(name):
                attrs["unit"] = units_of[name]
            SubElement(group_el, "Variable", attrs)
    return xml_bytes(root)


def group_connections(typed: TypedSystem) -> tuple[list[tuple], list]:
    """Split the system's connections into group connections and the remaining single ones.

    A group connection ``(source, source_group, target, target_group)`` replaces the
    connections ``source_group.variables[i] -> target_group.variables[i]`` when all of them are
    in the system; groups of one variable stay single connections.
    """
    groups = {model: [g for g in variable_groups(md) if len(g.variables) > 1]
              for model, md in typed.model_descriptions.items()}
    remaining = {(c.source, c.source_variable, c.target, c.target_variable): c
                 for c in typed.system.connections}
    pairs = sorted({(c.source, c.target) for c in typed.system.connections})
    found = []
    for source, target in pairs:
        candidates = [(gs, gt) for gs in groups[typed.model_of(source)]
                      for gt in groups[typed.model_of(target)]
                      if gs.kind == gt.kind and len(gs.variables) == len(gt.variables)]
        candidates.sort(key=lambda p: -len(p[0].variables))
        for gs, gt in candidates:
            keys = [(source, a, target, b) for a, b in zip(gs.variables, gt.variables)]
            if all(k in remaining for k in keys):
                for k in keys:
                    del remaining[k]
                found.append((source, gs.name, target, gt.name))
    return found, list(remaining.values())


def osp_system_structure_xml(typed: TypedSystem) -> bytes:
    """``OspSystemStructure.xml`` of the typed system (FMUs referenced by file name)."""
    system = typed.system
    root = Element("OspSystemStructure", {"xmlns": OSP_NAMESPACE, "version": "0.1"})
    SubElement(root, "StartTime").text = repr(float(system.start_time))
    SubElement(root, "BaseStepSize").text = repr(float(system.step))
    SubElement(root, "Algorithm").text = "fixedStep"
    simulators = SubElement(root, "Simulators")
    for spec in system.components:
        sim = SubElement(simulators, "Simulator", name=spec.name, source=typed.fmu_file_name(spec.model),
                         stepSize=repr(float(system.step)))
        values = typed.start_values(spec.name)
        if values:
            initial = SubElement(sim, "InitialValues")
            for var, value in values:
                item = SubElement(initial, "InitialValue", variable=var.name)
                SubElement(item, var.type, value=value_text(var.type, value))
    connections = SubElement(root, "Connections")
    grouped, single = group_connections(typed)
    for con in single:
        el = SubElement(connections, "VariableConnection")
        SubElement(el, "Variable", simulator=con.source, name=con.source_variable)
        SubElement(el, "Variable", simulator=con.target, name=con.target_variable)
    for source, source_group, target, target_group in grouped:
        el = SubElement(connections, "VariableGroupConnection")
        SubElement(el, "VariableGroup", simulator=source, name=source_group)
        SubElement(el, "VariableGroup", simulator=target, name=target_group)
    return xml_bytes(root)


def events_json(system: SystemDescription) -> bytes:
    """A libcosim scenario file with the system's timed events (``override`` actions)."""
    events = [{"time": float(e.time - system.start_time), "model": e.component, "variable": e.variable,
               "action": "override", "value": float(e.value)} for e in system.events]
    document = {"description": "navgame timed events (manoeuvres)", "events": events,
                "end": float(system.stop_time - system.start_time)}
    return (json.dumps(document, indent=2) + "\n").encode("utf-8")


def exported_files(system: SystemDescription, fmu_paths: dict[str, Path]) -> list[str]:
    """Names of the files :func:`export_osp` writes for ``system``."""
    typed = typed_system(system, fmu_paths)
    names = [fmu_paths[m].name for m in sorted(typed.model_descriptions)]
    names += [model_description_file(md.modelName) for _, md in sorted(typed.model_descriptions.items())]
    names.append(SYSTEM_STRUCTURE)
    if system.events:
        names.append(EVENTS)
    return names


def export_osp(system: SystemDescription, fmu_paths: dict[str, Path], out_dir: str | Path) -> Path:
    """Write the OSP configuration of ``system`` into ``out_dir``; returns the structure file.

    The files are staged and committed together, the structure file last
    (:func:`navgame.orchestration.files.staged_directory`): an export cut short leaves
    ``out_dir`` as it was."""
    typed = typed_system(system, fmu_paths)
    out_dir = Path(out_dir)
    structure = osp_system_structure_xml(typed)
    with staged_directory(out_dir, last=(SYSTEM_STRUCTURE,)) as staging:
        for model, md in sorted(typed.model_descriptions.items()):
            copy_atomically(fmu_paths[model], staging / fmu_paths[model].name)
            atomic_write_bytes(staging / model_description_file(md.modelName), osp_model_description_xml(md))
        if system.events:
            atomic_write_bytes(staging / EVENTS, events_json(system))
        atomic_write_bytes(staging / SYSTEM_STRUCTURE, structure)
    return out_dir / SYSTEM_STRUCTURE
