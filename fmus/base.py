"""Common machinery of navgame's pythonfmu slaves.

A slave declares its variables with :meth:`NavgameSlave.declare`, which records the SI unit and
stores the value in one flat list indexed by value reference, so that bulk ``fmi2GetReal`` /
``fmi2SetReal`` are one list comprehension instead of one Python getter call per variable.

The base class also

* writes FMI ``UnitDefinitions`` (with navigator display units) and ``unit``/``displayUnit``
  attributes into the model description,
* gives every output ``initial="exact"`` with a start value (pythonfmu 0.7 writes no
  ``InitialUnknowns``) and declares Integer/Boolean variables ``discrete``,
* turns any failure in initialisation or stepping into a logged message and an FMI error
  status instead of an exception escaping into the host, and refuses non-finite inputs,
* implements ``fmi2GetFMUstate``/``fmi2SetFMUstate`` and serialisation over *everything* that
  determines the future: the variable values and the model object (filters, RNG, controller
  memory), not only the registered variables.
"""
from __future__ import annotations

import copy
import math
import operator
import pickle
from typing import Any
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability
from pythonfmu.enums import Fmi2Status
from pythonfmu.enums import Fmi2Initial
from pythonfmu.variables import Boolean, Integer, Real

# unit name -> (SI base-unit exponents, display units {name: (factor, offset)})
# display value = factor * SI value + offset (FMI 2.0 §2.2.2).
UNIT_DEFINITIONS: dict[str, tuple[dict[str, int], dict[str, tuple[float, float]]]] = {
    "m": ({"m": 1}, {"nmi": (1.0 / 1852.0, 0.0)}),
    "s": ({"s": 1}, {"min": (1.0 / 60.0, 0.0)}),
    "rad": ({"rad": 1}, {"deg": (180.0 / math.pi, 0.0)}),
    "m/s": ({"m": 1, "s": -1}, {"kn": (3600.0 / 1852.0, 0.0)}),
    "rad/s": ({"rad": 1, "s": -1}, {"deg/s": (180.0 / math.pi, 0.0)}),
    "1/s": ({"s": -1}, {}),
    "m2/s3": ({"m": 2, "s": -3}, {}),   # white-noise acceleration spectral density
    "1": ({}, {}),
}
DEFAULT_DISPLAY_UNIT = {"m": "nmi", "rad": "deg", "m/s": "kn", "rad/s": "deg/s", "s": None}

_CAUSALITY = {
    "parameter": Fmi2Causality.parameter,
    "input": Fmi2Causality.input,
    "output": Fmi2Causality.output,
    "local": Fmi2Causality.local,
}


class FmuInputError(ValueError):
    """An input or parameter value the model cannot work with (non-finite, out of range)."""


class NavgameSlave(Fmi2Slave):
    """Base class: declared variables in a flat value list, units, safe stepping, full state."""

    #: Attribute names (besides the value list) that make up the FMU state.
    state_attributes: tuple[str, ...] = ()

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._values: list[Any] = []
        self._units: dict[int, tuple[str, str | None]] = {}
        self._real_inputs: list[int] = []
        self._name_to_vr: dict[str, int] = {}
        self._pick_inputs = None
        self.ready = False
        self._vr_fault_time = self.declare(
            "fault_step_error_time", "parameter", -1.0, unit="s", display_unit=None,
            description="test hook: from this time on doStep fails with an error status "
                        "(negative = never); for fault-injection tests of host tools")

    # -- declaration -------------------------------------------------------------------------
    def declare(self, name: str, causality: str, start: Any, *, unit: str = "1",
                description: str = "", kind: type = Real,
                display_unit: str | None = "default") -> int:
        """Register variable ``name`` and return its value reference.

        ``kind`` is :class:`Real`, :class:`Integer` or :class:`Boolean`; parameters are fixed
        after initialisation, outputs are ``initial="exact"`` with ``start``.
        """
        vr = len(self.vars)
        self._values.append(start)
        values = self._values
        getter = lambda: values[vr]  # noqa: E731 - bound per variable by design

        def setter(value, _vr=vr):
            values[_vr] = value

        kwargs = dict(causality=_CAUSALITY[causality], description=description or None,
                      getter=getter, setter=setter)
        if causality == "parameter":
            kwargs["variability"] = Fmi2Variability.fixed
        elif kind is Real:
            kwargs["variability"] = Fmi2Variability.continuous
        else:
            kwargs["variability"] = Fmi2Variability.discrete
        if causality in ("output", "local"):
            kwargs["initial"] = Fmi2Initial.exact
        var = kind(name, start=start, **kwargs)
        self.register_variable(var, nested=False)
        if kind is Real:
            if unit not in UNIT_DEFINITIONS:
                raise KeyError(f"unknown unit {unit!r} for {name}")
            shown = DEFAULT_DISPLAY_UNIT.get(unit) if display_unit == "default" else display_unit
            self._units[vr] = (unit, shown)
            if causality == "input":
                self._real_inputs.append(vr)
        self._name_to_vr[name] = vr
        return vr

    def value(self, name: str) -> Any:
        """Current value of variable ``name`` (for tests and diagnostics)."""
        return self._values[self._name_to_vr[name]]

    # -- fast bulk access (pythonfmu calls these from fmi2Get*/fmi2Set*) ------------------------
    def get_real(self, vrs):
        values = self._values
        return [float(values[vr]) for vr in vrs]

    def set_real(self, vrs, values):
        store = self._values
        for vr, value in zip(vrs, values):
            store[vr] = value

    def get_integer(self, vrs):
        values = self._values
        return [int(values[vr]) for vr in vrs]

    def set_integer(self, vrs, values):
        store = self._values
        for vr, value in zip(vrs, values):
            store[vr] = int(value)

    def get_boolean(self, vrs):
        values = self._values
        return [bool(values[vr]) for vr in vrs]

    def set_boolean(self, vrs, values):
        store = self._values
        for vr, value in zip(vrs, values):
            store[vr] = bool(value)

    # -- life cycle ------------------------------------------------------------------------
    def exit_initialization_mode(self):
        try:
            self.initialize_model()
            self.ready = True
        except Exception as exc:  # reported through the FMI logger, never raised into the host
            self.ready = False
            self.log(f"{self.instance_name}: invalid parameters: {exc}", Fmi2Status.error)
            raise

    def do_step(self, current_time: float, step_size: float) -> bool:
        if not self.ready:
            self.log(f"{self.instance_name}: doStep at t={current_time:g} s before a successful "
                     f"initialisation", Fmi2Status.error)
            return False
        try:
            fault_time = self._values[self._vr_fault_time]
            if 0.0 <= fault_time <= current_time:
                raise RuntimeError(f"injected fault (fault_step_error_time = {fault_time:g} s)")
            self.check_finite_inputs(current_time)
            self.step(current_time, step_size)
        except Exception as exc:
            self.log(f"{self.instance_name}: t={current_time:g} s: {exc}", Fmi2Status.error)
            return False
        return True

    def check_finite_inputs(self, current_time: float) -> None:
        """Refuse NaN/inf at any Real input: the model never computes with them.

        Fast path: the sum of the inputs is finite when every input is (one C-level pass);
        only when it is not are the inputs searched one by one (an overflowing sum of finite
        values is then let through).
        """
        values = self._values
        vrs = self._real_inputs
        if not vrs:
            return
        if self._pick_inputs is None:
            self._pick_inputs = (operator.itemgetter(*vrs) if len(vrs) > 1
                                 else lambda v, i=vrs[0]: (v[i],))
        if math.isfinite(sum(self._pick_inputs(values))):
            return
        for vr in self._real_inputs:
            value = values[vr]
            if not math.isfinite(value):
                raise FmuInputError(f"input {self.vars[vr].name} = {value!r} is not finite")

    def initialize_model(self) -> None:
        """Build the model object from the parameters (subclasses)."""
        raise NotImplementedError

    def step(self, current_time: float, step_size: float) -> None:
        """Advance the model and write the outputs (subclasses)."""
        raise NotImplementedError

    # -- state ------------------------------------------------------------------------------
    def _get_fmu_state(self) -> dict[str, Any]:
        snapshot = {"values": list(self._values), "ready": self.ready}
        for name in self.state_attributes:
            snapshot[name] = getattr(self, name, None)
        return copy.deepcopy(snapshot)

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        state = copy.deepcopy(state)
        self._values[:] = state.pop("values")
        self.ready = state.pop("ready")
        for name, value in state.items():
            setattr(self, name, value)

    @staticmethod
    def _fmu_state_to_bytes(state: dict[str, Any]) -> bytes:
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def _fmu_state_from_bytes(state: bytes) -> dict[str, Any]:
        return pickle.loads(bytes(state))

    # -- model description ------------------------------------------------------------------
    def to_xml(self, model_options: dict[str, str] = None) -> Element:
        root = super().to_xml(model_options or {})
        used = sorted({unit for unit, _ in self._units.values()})
        unit_defs = Element("UnitDefinitions")
        for name in used:
            base_exponents, displays = UNIT_DEFINITIONS[name]
            unit_el = SubElement(unit_defs, "Unit", name=name)
            SubElement(unit_el, "BaseUnit", {k: str(v) for k, v in base_exponents.items()})
            for display, (factor, offset) in displays.items():
                attrs = {"name": display, "factor": repr(factor)}
                if offset:
                    attrs["offset"] = repr(offset)
                SubElement(unit_el, "DisplayUnit", attrs)
        cosim_index = list(root).index(root.find("CoSimulation"))
        root.insert(cosim_index + 1, unit_defs)
        by_name = {v.name: vr for vr, v in self.vars.items()}
        for sv in root.find("ModelVariables"):
            vr = by_name[sv.get("name")]
            if vr in self._units:
                unit, display = self._units[vr]
                real = sv.find("Real")
                real.set("unit", unit)
                if display:
                    real.set("displayUnit", display)
        return root
