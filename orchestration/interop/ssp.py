"""Export a system as an SSP 1.0 package (``.ssp``) for SSP tools such as fmpy's ``simulate_ssp``.

The package is a zip archive with

* ``SystemStructure.ssd``: one ``Component`` per system component (``resources/<Model>.fmu``)
  with a ``Connector`` for every connected variable and every recorded (probe) output and an
  inline ``ParameterBinding`` holding its start values (parameters and initial inputs, SSV 1.0
  ``ParameterSet``, variable names as in the FMU), the connections, the units, and the default
  experiment (start and stop time, and libcosim's ``osp:FixedStepAlgorithm`` annotation with
  the base step), and OMSimulator's vendor annotation on the system (its fixed-step master
  and step: OMSimulator loads no SSP system without it);
* ``resources/<Model>.fmu``: the FMUs, unchanged.

libcosim (``CosimExecution.from_ssp_file``) runs the package as it is. What fmpy 0.3's
``simulate_ssp`` does with it (read from its source) and how the export fits:

* It ignores the SSD's ``ParameterBinding`` elements and applies only a ``parameter_set``
  argument with names ``<component>.<variable>``, built from the bindings by
  :func:`fmpy_parameter_set` (the README shows the same four lines without navgame). It
  matches them by ``name.startswith(component_name)``, without a separator, so component
  names in the SSP are made prefix-free (``target_1`` becomes ``target_1_`` when
  ``target_10`` exists; see :func:`prefix_free_names`).
* It sets every input connector to its connector value before each step, and unconnected
  connectors hold 0.0, so only *connected* inputs are connectors; start values of other inputs
  (``course_order`` of a ship that keeps its course, ``target[k].present``) are parameters.
* It reads every Boolean literal of a parameter set as true (``value != 0.0`` on the string),
  so Boolean start values equal to the FMU's own start value are left out (the unused
  ``target[k].present = false`` slots); ``true`` is read correctly.
* SSP has no timed events: each input with events (a ship's manoeuvres) is fed instead by a
  ``Schedule`` FMU that outputs the ordered value by the master's rule (:func:`with_schedules`,
  ``fmus/schedule_slave.py``); an input that has events and is also connected is refused.
* It feeds 0.0 into every connected input for the first step (connector values start at 0.0),
  where navgame's master and libcosim feed the outputs after initialisation; the first radar
  scan therefore differs (see ``tests/crosscheck/test_four_masters.py`` and the README).
"""
from __future__ import annotations

import io
import zipfile
from dataclasses import replace
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, register_namespace

from ..cosim.structure import ComponentSpec, Connection, SystemDescription
from ..errors import InvalidInputError
from ..files import atomic_write_bytes
from .typed import TypedSystem, typed_system, value_text, xml_bytes

#: The name of every component's ``ssv:ParameterSet``: one name that all the start values belong
#: to, so a host that applies one named set to the whole system (ecos: ``init(parameter_set=
#: "start values")``) applies all of them; per-component names left every ship at the origin there.
PARAMETER_SET_NAME = "start values"
#: the model of the components that carry timed events (:func:`with_schedules`)
SCHEDULE_MODEL = "Schedule"

__all__ = ["BASE_UNIT_KEYS", "FMU_MIME_TYPE", "OMS_ANNOTATIONS", "OSP_ANNOTATIONS", "PARAMETER_SET_NAME",
           "SCHEDULE_MODEL", "SSC", "SSD", "SSV", "export_ssp", "fmpy_parameter_set", "prefix_free_names",
           "ssd_xml", "ssp_bytes", "with_schedules", "write_ssp"]

SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
#: libcosim reads the base step of its fixedStep algorithm from this annotation.
OSP_ANNOTATIONS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
#: OMSimulator decides a system's type only from its own vendor annotation on the root system
#: (``Model::getSystemType``): without it, it refuses a standard SSP 1.0 system ("[NewSystem]
#: internal error"). The annotation names its fixed-step master and the step.
OMS_ANNOTATIONS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
FMU_MIME_TYPE = "application/x-fmu-sharedlibrary"
BASE_UNIT_KEYS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
# the conventional prefixes: some SSP readers (libcosim's) match ``ssd:...`` literally
for _prefix, _uri in (("ssc", SSC), ("ssd", SSD), ("ssv", SSV), ("osp", OSP_ANNOTATIONS),
                     ("oms", OMS_ANNOTATIONS)):
    register_namespace(_prefix, _uri)


def _prefix_free(names: list[str]) -> bool:
    return not any(i != j and b.startswith(a) for i, a in enumerate(names) for j, b in enumerate(names))


def prefix_free_names(names: list[str]) -> dict[str, str]:
    """Map names to unique SSP element names of which none is a prefix of another (fmpy's match).

    Names stay as they are where possible; a name that is a prefix of another gets a ``_``
    (``target_1`` -> ``target_1_`` next to ``target_10``); if that still clashes, every name
    gets a fixed-width index (``c02_target_1``), which is prefix-free by construction.
    """
    if _prefix_free(names):
        return {name: name for name in names}
    renamed = [name + "_" if any(o != name and o.startswith(name) for o in names) else name for name in names]
    if _prefix_free(renamed):
        return dict(zip(names, renamed))
    width = len(str(len(names)))
    return {name: f"c{i:0{width}d}_{name}" for i, name in enumerate(names, start=1)}


def _units_element(parent: Element, typed: TypedSystem) -> None:
    """``ssd:Units``: the unit definitions of every FMU (connectors and parameters refer to them)."""
    units: dict[str, object] = {}
    for md in typed.model_descriptions.values():
        for unit in md.unitDefinitions:
            units.setdefault(unit.name, unit)
    container = SubElement(parent, f"{{{SSD}}}Units")
    for name, unit in sorted(units.items()):
        unit_el = SubElement(container, f"{{{SSC}}}Unit", name=name)
        base = unit.baseUnit
        attrs = {k: str(getattr(base, k)) for k in BASE_UNIT_KEYS if getattr(base, k)}
        if base.factor != 1.0:
            attrs["factor"] = repr(base.factor)
        if base.offset:
            attrs["offset"] = repr(base.offset)
        SubElement(unit_el, f"{{{SSC}}}BaseUnit", attrs)


def _exported_start_values(typed: TypedSystem, component: str) -> list[tuple[object, object]]:
    """Start values to write: all Real/Integer ones, Booleans only where they differ from the FMU."""
    chosen = []
    for var, value in typed.start_values(component):
        if var.type == "Boolean" and bool(value) == (str(var.start).lower() in ("true", "1")):
            continue
        chosen.append((var, value))
    return chosen


def _parameter_binding(parent: Element, typed: TypedSystem, component: str, set_name: str) -> None:
    """An inline ``ParameterBinding`` with the component's start values (SSV 1.0 ``ParameterSet``)."""
    values = _exported_start_values(typed, component)
    if not values:
        return
    binding = SubElement(SubElement(parent, f"{{{SSD}}}ParameterBindings"), f"{{{SSD}}}ParameterBinding")
    parameter_set = SubElement(SubElement(binding, f"{{{SSD}}}ParameterValues"), f"{{{SSV}}}ParameterSet",
                               version="1.0", name=set_name)
    parameters = SubElement(parameter_set, f"{{{SSV}}}Parameters")
    for var, value in values:
        param = SubElement(parameters, f"{{{SSV}}}Parameter", name=var.name)
        attrs = {"value": value_text(var.type, value)}
        if var.type == "Real" and var.unit:
            attrs["unit"] = var.unit
        SubElement(param, f"{{{SSV}}}{var.type}", attrs)


def _connector_variables(typed: TypedSystem) -> dict[str, list[str]]:
    """Per component: connected variables and probes, in a stable order without repeats."""
    wanted: dict[str, list[str]] = {spec.name: [] for spec in typed.system.components}

    def add(component: str, variable: str) -> None:
        if variable not in wanted[component]:
            wanted[component].append(variable)

    for con in typed.system.connections:
        add(con.source, con.source_variable)
        add(con.target, con.target_variable)
    for probe in typed.system.probes:
        if typed.variable(probe.component, probe.variable).causality == "output":
            add(probe.component, probe.variable)
    return wanted


def ssd_xml(typed: TypedSystem, names: dict[str, str], system_name: str) -> bytes:
    """``SystemStructure.ssd`` (SSP 1.0) of the typed system."""
    system = typed.system
    root = Element(f"{{{SSD}}}SystemStructureDescription", version="1.0", name=system_name,
                   generationTool="navgame")
    sys_el = SubElement(root, f"{{{SSD}}}System", name=system_name)
    elements = SubElement(sys_el, f"{{{SSD}}}Elements")
    for spec in system.components:
        comp = SubElement(elements, f"{{{SSD}}}Component", name=names[spec.name], type=FMU_MIME_TYPE,
                          source=f"resources/{typed.fmu_file_name(spec.model)}")
        variables = _connector_variables(typed)[spec.name]
        if variables:
            connectors = SubElement(comp, f"{{{SSD}}}Connectors")
            for name in variables:
                var = typed.variable(spec.name, name)
                connector = SubElement(connectors, f"{{{SSD}}}Connector", name=name, kind=var.causality)
                # a Schedule's value has the unit of the input it feeds (rad, m/s), not its FMU's
                # placeholder "1": OMSimulator refuses a connection "1" -> rad as a unit mismatch
                declared = var.unit if spec.model != SCHEDULE_MODEL else None
                attrs = {"unit": declared} if var.type == "Real" and declared else {}
                SubElement(connector, f"{{{SSC}}}{var.type}", attrs)
        _parameter_binding(comp, typed, spec.name, PARAMETER_SET_NAME)
    connections = SubElement(sys_el, f"{{{SSD}}}Connections")
    for con in system.connections:
        SubElement(connections, f"{{{SSD}}}Connection", startElement=names[con.source],
                   startConnector=con.source_variable, endElement=names[con.target],
                   endConnector=con.target_variable)
    vendor = SubElement(SubElement(sys_el, f"{{{SSD}}}Annotations"), f"{{{SSC}}}Annotation",
                        type="org.openmodelica")
    information = SubElement(SubElement(vendor, f"{{{OMS_ANNOTATIONS}}}Annotations"),
                             f"{{{OMS_ANNOTATIONS}}}SimulationInformation")
    SubElement(information, f"{{{OMS_ANNOTATIONS}}}FixedStepMaster", description="oms-ma",
               stepSize=repr(float(system.step)), relativeTolerance="0.0001")
    _units_element(root, typed)
    experiment = SubElement(root, f"{{{SSD}}}DefaultExperiment", startTime=repr(float(system.start_time)),
                            stopTime=repr(float(system.stop_time)))
    annotation = SubElement(SubElement(experiment, f"{{{SSD}}}Annotations"), f"{{{SSC}}}Annotation",
                            type="com.opensimulationplatform")
    algorithm = SubElement(annotation, f"{{{OSP_ANNOTATIONS}}}Algorithm")
    SubElement(algorithm, f"{{{OSP_ANNOTATIONS}}}FixedStepAlgorithm", baseStepSize=repr(float(system.step)))
    return xml_bytes(root)


def with_schedules(system: SystemDescription, fmu_paths: dict[str, Path]) -> SystemDescription:
    """``system`` without timed events: each input that has them is fed instead by a
    ``Schedule`` component (``schedule_<component>_<variable>``) whose ``value`` takes the
    events' values at the master's communication points (``fmus/schedule_slave.py``), starting
    from the input's start value: the system's, else the FMU's declared one (a ship's
    ``speed_order`` starts at -1, "no order", not at 0, "stop"). An input that is already
    connected cannot take one."""
    if not system.events:
        return system
    # imported here: the slave module loads pythonfmu, which only an SSP export with events needs
    from navgame.fmus.schedule_slave import SCHEDULE_CAPACITY
    typed = typed_system(system, fmu_paths)
    groups: dict[tuple[str, str], list] = {}
    for event in system.events:
        groups.setdefault((event.component, event.variable), []).append(event)
    connected = {(c.target, c.target_variable) for c in system.connections}
    specs = {spec.name: spec for spec in system.components}
    components, connections = list(system.components), list(system.connections)
    for (component, variable), events in groups.items():
        if (component, variable) in connected:
            raise InvalidInputError(f"timed events set '{component}.{variable}', which is also "
                                    f"connected: an SSP system cannot override a connected input")
        if len(events) > SCHEDULE_CAPACITY:
            raise InvalidInputError(f"'{component}.{variable}' has {len(events)} timed events; the "
                                    f"SSP export's Schedule holds at most {SCHEDULE_CAPACITY}")
        name = f"schedule_{component}_{variable}"
        declared = typed.variable(component, variable).start
        start = {"initial_value": float(specs[component].start_values.get(variable, declared)),
                 "event_count": len(events)}
        for k, event in enumerate(events, start=1):
            start[f"event[{k}].time"] = float(event.time)
            start[f"event[{k}].value"] = float(event.value)
        components.append(ComponentSpec(name, SCHEDULE_MODEL, start))
        connections.append(Connection(name, "value", component, variable))
    return replace(system, components=tuple(components), connections=tuple(connections), events=())


def ssp_bytes(system: SystemDescription, fmu_paths: dict[str, Path], system_name: str) -> bytes:
    """The ``.ssp`` archive of ``system`` in memory (timed events become ``Schedule``
    components, :func:`with_schedules`)."""
    system = with_schedules(system, fmu_paths)
    typed = typed_system(system, fmu_paths)
    names = prefix_free_names([spec.name for spec in system.components])
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("SystemStructure.ssd", ssd_xml(typed, names, system_name))
        for model in sorted(typed.model_descriptions):
            archive.write(fmu_paths[model], f"resources/{fmu_paths[model].name}")
    return buffer.getvalue()


def write_ssp(data: bytes, out_dir: str | Path, system_name: str) -> Path:
    """Write an ``.ssp`` archive as ``<out_dir>/<system_name>.ssp`` atomically; returns its path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{system_name}.ssp"
    atomic_write_bytes(target, data)
    return target


def export_ssp(system: SystemDescription, fmu_paths: dict[str, Path], out_dir: str | Path,
               system_name: str) -> Path:
    """Write ``<out_dir>/<system_name>.ssp`` of ``system`` and return its path."""
    return write_ssp(ssp_bytes(system, fmu_paths, system_name), out_dir, system_name)


def fmpy_parameter_set(ssp_path: str | Path):
    """The start values of an exported ``.ssp`` as the one ``parameter_set`` fmpy's ``simulate_ssp`` takes.

    The component-level parameter sets with their names prefixed ``<component>.``: what fmpy's
    ``set_parameters`` matches (the same four lines are in the README for use without navgame).
    """
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd
    ssd = read_ssd(str(ssp_path))
    return ParameterSet(name="start values", parameters=[
        Parameter(name=f"{element.name}.{p.name}", type=p.type, value=p.value, unit=p.unit)
        for element in ssd.system.elements for binding in element.parameterBindings
        for values in binding.parameterValues for p in values.parameters])
