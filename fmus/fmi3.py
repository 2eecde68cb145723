"""FMI 3.0 variants of navgame's FMUs: the same slave classes inside a pythonfmu3 shell.

``navgame build-fmus --fmi-version 3`` builds each FMU with pythonfmu3 around an
:class:`Fmi3Shell` subclass whose :attr:`Fmi3Shell.slave_class` is the FMU's FMI 2.0 slave
class (``ShipDynamicsSlave`` ...). The shell holds one instance of it, the *model*, and maps
FMI 3.0 onto it:

* ``fmi3GetFloat64``/``fmi3SetFloat64`` -> the model's Real getters/setters, ``Int32`` ->
  Integer, ``Boolean`` -> Boolean: the same bulk, type-checked calls as FMI 2.0 (a call on a
  variable of another type is refused naming the variable and the fmi3 function to use); navgame
  has no variables of the other FMI 3.0 types, and a call for one is refused;
* ``fmi3EnterInitializationMode``/``ExitInitializationMode``/``DoStep``/``Terminate`` and the
  FMU state functions -> the model's; a refused step returns ``fmi3Error`` (FMI 3.0 §4.2.1:
  the instance cannot go on), where pythonfmu 0.7's FMI 2.0 layer can only say ``fmi2Discard``;
* the model's log messages -> the shell's log queue, as plain messages (FMI 3.0's logger is no
  printf format, so no ``%`` escaping).

The model description is the model's FMI 2.0 one translated element by element
(:func:`fmi3_model_description`): the same variables, value references, units, display units,
start values, ``initial`` and dependencies, in FMI 3.0's spelling (``Float64``/``Int32``,
``Output``/``InitialUnknown`` by value reference). pythonfmu3 0.3.4 would write its own from
registered variables, but without display units and without ``dependencies`` (which a strict
host reads as "depends on every input", issue 18), so the translation is what a strict reader
gets.

One thing pythonfmu3 0.3.4 does not pass on: ``fmi3EnterInitializationMode``'s ``startTime``
(its ``fmi_functions.cpp`` drops the arguments, and ``setup_experiment`` is never called). The
model therefore starts at its default start time 0 s; only the ``Schedule`` FMU reads the
start time (its initial value is the schedule's value at it), so an FMI 3.0 ``Schedule`` started
at a time after its first event gives that event's value one step late. navgame's scenarios all
start at 0 s.
"""
from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

from pythonfmu.variables import Boolean, Integer, Real
from pythonfmu3 import Fmi3Slave
from pythonfmu3 import __version__ as PYTHONFMU3_VERSION
from pythonfmu3.enums import Fmi3Status
from pythonfmu3.fmi3slave import Fmi3StepResult

from navgame.fmus.base import FmuInputError, InvalidState, NavgameSlave

#: variable type -> (getter, setter) of FMI 3.0 (the model's messages name these)
FMI3_FUNCTION_NAMES = {Real: ("fmi3GetFloat64", "fmi3SetFloat64"), Integer: ("fmi3GetInt32", "fmi3SetInt32"),
                       Boolean: ("fmi3GetBoolean", "fmi3SetBoolean")}
#: FMI 2.0 type element -> FMI 3.0 variable element
FMI3_TYPE_ELEMENTS = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
_STEP_OK = Fmi3StepResult(status=Fmi3Status.ok)
_STEP_REFUSED = Fmi3StepResult(status=Fmi3Status.error)


class Fmi3Shell(Fmi3Slave):
    """FMI 3.0 co-simulation slave that runs one navgame FMI 2.0 slave (the model)."""

    #: the navgame slave class this FMU runs (set by the generated entry class)
    slave_class: type[NavgameSlave] = None
    function_names = FMI3_FUNCTION_NAMES

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if self.slave_class is None:
            raise TypeError(f"{type(self).__name__}: no slave_class")
        self.model = self.slave_class(**kwargs, fmi3_shell=self)
        self.modelName = type(self).__name__
        #: the independent variable ``time`` FMI 3.0 requires (§2.4.7.4), after the model's variables
        self.time_vr = len(self.model.vars)
        self.time = 0.0
        self._stepped = False

    # -- messages -----------------------------------------------------------------------------
    def log_from_model(self, msg: str, status, category: str | None = None) -> None:
        """A log message of the model (an ``Fmi2Status``; FMI 3.0 numbers them alike, 0 ... 4)."""
        self.log(msg, Fmi3Status(min(int(status), int(Fmi3Status.fatal))), category)

    # -- values ---------------------------------------------------------------------------------
    def get_float64(self, vrs):
        if self.time_vr in vrs:
            time_vr, time, model = self.time_vr, self.time, self.model
            return [time if vr == time_vr else model.get_real([vr])[0] for vr in vrs]
        return self.model.get_real(vrs)

    def _check_count(self, function: str, vrs, values) -> None:
        """FMI 3.0 passes ``nValues`` apart from ``nValueReferences``; navgame has no arrays, so
        they must be equal (pythonfmu3 builds ``values`` with ``nValues`` items)."""
        if len(values) != len(vrs):
            self._refuse(f"{function}: {len(vrs)} value references but {len(values)} values "
                         f"(this FMU has no array variables)")

    def set_float64(self, vrs, values):
        self._check_count("fmi3SetFloat64", vrs, values)
        if self.time_vr in vrs:
            self._refuse(f"fmi3SetFloat64: time (value reference {self.time_vr}) is the independent "
                         f"variable; it cannot be set")
        self.model.set_real(vrs, values)

    def get_int32(self, vrs):
        return self.model.get_integer(vrs)

    def set_int32(self, vrs, values):
        self._check_count("fmi3SetInt32", vrs, values)
        self.model.set_integer(vrs, values)

    def get_boolean(self, vrs):
        return self.model.get_boolean(vrs)

    def set_boolean(self, vrs, values):
        self._check_count("fmi3SetBoolean", vrs, values)
        self.model.set_boolean(vrs, values)

    def _refuse(self, message: str):
        """Log ``message`` as an error and refuse the call (as the model refuses its own)."""
        self.log(f"{self.instance_name}: {message}", Fmi3Status.error)
        self.model._escape_into_pythonfmu(FmuInputError(message))

    def _no_such_type(self, function: str):
        self._refuse(f"{function}: this FMU has no variables of that type")

    def get_int64(self, vrs):
        self._no_such_type("fmi3GetInt64")

    def set_int64(self, vrs, values):
        self._no_such_type("fmi3SetInt64")

    def get_uint64(self, vrs):
        self._no_such_type("fmi3GetUInt64")

    def set_uint64(self, vrs, values):
        self._no_such_type("fmi3SetUInt64")

    def get_string(self, vrs):
        self._no_such_type("fmi3GetString")

    def set_string(self, vrs, values):
        self._no_such_type("fmi3SetString")

    # -- life cycle -----------------------------------------------------------------------------
    def setup_experiment(self, start_time: float):
        self.time = float(start_time)
        self.model.setup_experiment(start_time, None, None)

    def enter_initialization_mode(self):
        self.model.enter_initialization_mode()

    def exit_initialization_mode(self):
        self.model.exit_initialization_mode()

    def do_step(self, current_time: float, step_size: float) -> Fmi3StepResult:
        if not self._stepped and current_time != self.time:
            # pythonfmu3 0.3.4 does not pass fmi3EnterInitializationMode's startTime (module
            # docstring): say so where it shows, once
            self.log(f"{self.instance_name}: the first step starts at t={current_time:g} s, but the "
                     f"start time did not reach this FMU (pythonfmu3 does not pass it on): it initialised "
                     f"at t={self.time:g} s, and 'time' read {self.time:g} s until now", Fmi3Status.warning)
        self._stepped = True
        if not self.model.do_step(current_time, step_size):
            return _STEP_REFUSED
        self.time = current_time + step_size
        return _STEP_OK

    def terminate(self):
        self.model.terminate()

    # -- state ----------------------------------------------------------------------------------
    def _get_fmu_state(self):
        return {"fmi3_shell": True, "model": self.model._get_fmu_state(), "time": self.time,
                "stepped": self._stepped}

    def _set_fmu_state(self, state):
        if isinstance(state, InvalidState):       # unreadable bytes: the model refuses, naming why
            self.model._set_fmu_state(state)
        if not (isinstance(state, dict) and state.get("fmi3_shell") is True
                and isinstance(state.get("time"), float)):
            self._refuse("fmi3SetFMUState: not a state of this FMI 3.0 FMU (a state of its FMI 2.0 "
                         "variant is not one)")
        self.model._set_fmu_state(state["model"])
        self.time = state["time"]
        self._stepped = state["stepped"]

    _fmu_state_to_bytes = staticmethod(NavgameSlave._fmu_state_to_bytes)
    _fmu_state_from_bytes = staticmethod(NavgameSlave._fmu_state_from_bytes)

    # -- model description ---------------------------------------------------------------------
    def to_xml(self, model_options: dict[str, str] = None) -> Element:
        return fmi3_model_description(self.model.to_xml(model_options or {}), type(self).__name__,
                                      str(self.guid), model_options or {}, self.time_vr)


def fmi3_model_description(fmi2: Element, model_identifier: str, token: str,
                           model_options: dict[str, str], time_vr: int) -> Element:
    """The FMI 3.0 ``fmiModelDescription`` of a navgame FMI 2.0 one (``fmi2``, as written by
    :meth:`NavgameSlave.to_xml`): same variables and structure, FMI 3.0 elements (FMI 3.0 §2.4).

    FMI 2.0 ``ModelStructure`` indices (1-based positions in ``ModelVariables``) become value
    references; ``ScalarVariable`` + type element become one ``Float64``/``Int32``/``Boolean``;
    the independent variable ``time`` (value reference ``time_vr``) is added, which FMI 3.0
    requires and FMI 2.0 leaves implicit.
    """
    root = Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": model_identifier, "instantiationToken": f"{{{token}}}",
        "generationTool": f"navgame with PythonFMU3 {PYTHONFMU3_VERSION}",
        "generationDateAndTime": fmi2.get("generationDateAndTime"),
        "variableNamingConvention": fmi2.get("variableNamingConvention", "structured")})
    for key in ("description", "author", "version", "copyright", "license"):
        if fmi2.get(key):
            root.set(key, fmi2.get(key))
    cosim2 = fmi2.find("CoSimulation")
    cosim = SubElement(root, "CoSimulation", {
        "modelIdentifier": model_identifier,
        "needsExecutionTool": cosim2.get("needsExecutionTool", "true"),
        "canBeInstantiatedOnlyOncePerProcess": cosim2.get("canBeInstantiatedOnlyOncePerProcess", "false"),
        "canGetAndSetFMUState": cosim2.get("canGetAndSetFMUstate", "false"),
        "canSerializeFMUState": cosim2.get("canSerializeFMUstate", "false"),
        "canHandleVariableCommunicationStepSize": cosim2.get("canHandleVariableCommunicationStepSize", "true"),
    })
    for option, value in model_options.items():   # the builder's options, FMI 3.0 spelling
        if option in cosim.attrib:
            cosim.set(option, str(value).lower())
    units = fmi2.find("UnitDefinitions")
    if units is not None:
        root.append(units)      # same elements and attributes in FMI 3.0
    categories = SubElement(root, "LogCategories")
    for name, description in Fmi3Slave.log_categories.items():
        SubElement(categories, "Category", name=name, description=description)
    experiment = fmi2.find("DefaultExperiment")
    if experiment is not None:
        root.append(experiment)
    variables2 = list(fmi2.find("ModelVariables"))
    variables = SubElement(root, "ModelVariables")
    for sv in variables2:
        typed = sv[0]
        attrib = {key: sv.get(key) for key in ("name", "valueReference", "description", "causality",
                                              "variability", "initial") if sv.get(key) is not None}
        attrib.update(typed.attrib)
        SubElement(variables, FMI3_TYPE_ELEMENTS[typed.tag], attrib)
    SubElement(variables, "Float64", name="time", valueReference=str(time_vr), causality="independent",
               variability="continuous", description="simulation time", unit="s")
    vr_of_index = {str(i + 1): sv.get("valueReference") for i, sv in enumerate(variables2)}

    def references(indices: str | None) -> str:
        return " ".join(vr_of_index[i] for i in (indices or "").split())

    structure = SubElement(root, "ModelStructure")
    structure2 = fmi2.find("ModelStructure")
    for tag2, tag in (("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")):
        for unknown in structure2.findall(f"{tag2}/Unknown"):
            attrib = {"valueReference": vr_of_index[unknown.get("index")]}
            if unknown.get("dependencies") is not None:
                attrib["dependencies"] = references(unknown.get("dependencies"))
            SubElement(structure, tag, attrib)
    return root
