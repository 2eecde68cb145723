"""Fixed-step Jacobi master algorithm.

Every communication step, all components step from the outputs of the previous communication
point (Jacobi), the scheme of libcosim's ``fixedStep`` and fmpy's SSP master, so trajectories
can be compared exactly across masters. Connections are resolved once to value references and
positions in one flat buffer; per step each component gets one bulk get and one bulk set per
value type, and no names are looked up. Timed events (manipulators) are applied at the first
communication point at or after their time, after the connections, so they win.

Recording is an observer (:mod:`.recording`): preallocated float arrays, one row per
communication point.
"""
from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError, NavgameError
from .components import VALUE_TYPES, ModelInterface
from .recording import Recording
from .structure import SystemDescription

__all__ = ["JacobiMaster"]


@dataclass
class _Port:
    """Bulk transfer of one value type for one component."""

    kind: str
    vrs: tuple[int, ...]
    indices: tuple[int, ...]          # positions in the flat buffer
    pick: object = None               # operator.itemgetter over the buffer (inputs)


class JacobiMaster:
    """Run a :class:`SystemDescription` on already-created components."""

    def __init__(self, system: SystemDescription, components: dict, interfaces: dict[str, ModelInterface]):
        self.system = system
        self.components = components
        self.interfaces = interfaces
        self._resolve()

    # -- resolution (once) ---------------------------------------------------------------------
    def _var(self, component: str, variable: str):
        if component not in self.interfaces:
            raise InvalidInputError(f"connection or probe names unknown component '{component}'")
        return self.interfaces[component].variable(variable, component)

    def _resolve(self) -> None:
        slots: dict[tuple[str, str], int] = {}
        outputs: dict[str, dict[str, list]] = {c.name: {k: [] for k in VALUE_TYPES}
                                               for c in self.system.components}

        def slot_of(component: str, variable: str) -> int:
            key = (component, variable)
            if key not in slots:
                info = self._var(component, variable)
                if info.causality != "output":
                    raise InvalidInputError(f"'{component}.{variable}' is not an output ({info.causality})")
                slots[key] = len(slots)
                outputs[component][info.type].append((info.value_reference, slots[key]))
            return slots[key]

        inputs: dict[str, dict[str, list]] = {c.name: {k: [] for k in VALUE_TYPES}
                                              for c in self.system.components}
        seen_targets = set()
        for con in self.system.connections:
            src = slot_of(con.source, con.source_variable)
            dst = self._var(con.target, con.target_variable)
            if dst.causality != "input":
                raise InvalidInputError(f"'{con.target}.{con.target_variable}' is not an input")
            if (con.target, con.target_variable) in seen_targets:
                raise InvalidInputError(f"input '{con.target}.{con.target_variable}' is connected twice")
            seen_targets.add((con.target, con.target_variable))
            inputs[con.target][dst.type].append((dst.value_reference, src))
        self.probe_slots = [slot_of(p.component, p.variable) for p in self.system.probes]
        # Renumber so that each (component, value type) output block is contiguous: the step
        # loop then moves a component's outputs into the buffer with one slice assignment.
        renumber, next_slot = {}, 0
        for name in outputs:
            for kind in VALUE_TYPES:
                for _, old in outputs[name][kind]:
                    renumber[old] = next_slot
                    next_slot += 1
        slots = {key: renumber[old] for key, old in slots.items()}
        outputs = {name: {kind: [(vr, renumber[old]) for vr, old in items] for kind, items in per.items()}
                   for name, per in outputs.items()}
        inputs = {name: {kind: [(vr, renumber[old]) for vr, old in items] for kind, items in per.items()}
                  for name, per in inputs.items()}
        self.probe_slots = [renumber[old] for old in self.probe_slots]
        self.n_slots = len(slots)
        self.slot_names = [""] * len(slots)
        for (component, variable), slot in slots.items():
            self.slot_names[slot] = f"{component}.{variable}"

        self._out_ports = {name: [_Port(kind, tuple(vr for vr, _ in items), tuple(s for _, s in items))
                                  for kind, items in per_type.items() if items]
                           for name, per_type in outputs.items()}
        self._in_ports = {}
        for name, per_type in inputs.items():
            ports = []
            for kind, items in per_type.items():
                if items:
                    idx = tuple(s for _, s in items)
                    pick = operator.itemgetter(*idx) if len(idx) > 1 else (lambda b, i=idx[0]: (b[i],))
                    ports.append(_Port(kind, tuple(vr for vr, _ in items), idx, pick))
            self._in_ports[name] = ports

        step = self.system.step
        self._events = []
        for ev in self.system.events:
            info = self._var(ev.component, ev.variable)
            if info.causality not in ("input", "parameter"):
                raise InvalidInputError(f"event sets '{ev.component}.{ev.variable}', which is not an input")
            index = max(0, int(math.ceil((ev.time - self.system.start_time) / step - 1e-9)))
            self._events.append((index, ev.component, info.type, info.value_reference, ev.value))
        self._events.sort(key=lambda e: e[0])

    def _start_values(self, spec):
        interface = self.interfaces[spec.name]
        return [(interface.variable(name, spec.name), value) for name, value in spec.start_values.items()]

    # -- run ----------------------------------------------------------------------------------
    def _prepare_transfers(self) -> None:
        """Bind the step loop's calls once: (read, slice) per output block, (write, pick) per
        input block, one step function per component (``reader``/``writer``/``stepper`` of the
        component when it has them, else its generic ``get_values``/``set_values``)."""
        self._reads, self._writes = [], []
        for name, ports in self._out_ports.items():
            component = self.components[name]
            for port in ports:
                make = getattr(component, "reader", None)
                read = (make(port.kind, port.vrs) if make else
                        (lambda c=component, k=port.kind, v=port.vrs: c.get_values(k, v)))
                self._reads.append((read, slice(port.indices[0], port.indices[-1] + 1)))
        for name, ports in self._in_ports.items():
            component = self.components[name]
            for port in ports:
                make = getattr(component, "writer", None)
                write = (make(port.kind, port.vrs) if make else
                         (lambda values, c=component, k=port.kind, v=port.vrs: c.set_values(k, v, values)))
                self._writes.append((write, port.pick))
        self._steps = []
        for spec in self.system.components:
            component = self.components[spec.name]
            make = getattr(component, "stepper", None)
            self._steps.append(make() if make else component.do_step)

    def _read_outputs(self, buffer: list) -> None:
        for read, block in self._reads:
            buffer[block] = read()

    def _write_inputs(self, buffer: list) -> None:
        for write, pick in self._writes:
            write(pick(buffer))

    def _non_finite_sources(self, buffer: list) -> str:
        """Which outputs hold a non-finite value now (to name the producer of a bad value)."""
        bad = [self.slot_names[i] for i, value in enumerate(buffer)
               if isinstance(value, float) and not math.isfinite(value)]
        return f" (non-finite output(s): {', '.join(bad[:5])})" if bad else ""

    def run(self, progress=None, should_stop=None) -> Recording:
        """Initialise every component and step the system to its stop time.

        ``progress(steps_done)`` is called now and then; ``should_stop()``, polled after the
        initialisation and after every step, returning a reason string interrupts the run
        cleanly (signals). FMI failures end the run with an
        incomplete recording whose ``error`` names the component and time.
        """
        system = self.system
        n = system.n_steps
        columns = [p.column for p in system.probes]
        recording = Recording(columns, np.zeros(n + 1), np.zeros((n + 1, len(columns))))
        buffer = [0.0] * self.n_slots
        probe = operator.itemgetter(*self.probe_slots) if len(self.probe_slots) > 1 else (
            lambda b, i=self.probe_slots[0]: (b[i],))
        values = recording.values
        times = recording.time
        step = system.step
        t0 = system.start_time
        events = self._events
        next_event = 0
        initialised = []
        try:
            for spec in system.components:
                self.components[spec.name].initialize(t0, system.stop_time, self._start_values(spec))
                initialised.append(spec.name)
            self._prepare_transfers()
            steps = self._steps
            read_outputs, write_inputs = self._read_outputs, self._write_inputs
            read_outputs(buffer)
            times[0] = t0
            values[0] = probe(buffer)
            recording.rows = 1
            # polled once before the first step too: a stop asked for while the components
            # loaded is honoured before any step (the caller treats it as a start-up stop)
            reason = should_stop() if should_stop is not None else None
            if reason:
                recording.interrupted_by = reason
                recording.error = f"interrupted by {reason} at t = {t0:g} s"
                return recording
            for i in range(n):
                t = t0 + i * step
                write_inputs(buffer)
                while next_event < len(events) and events[next_event][0] <= i:
                    _, name, kind, vr, value = events[next_event]
                    self.components[name].set_values(kind, (vr,), (value,))
                    next_event += 1
                for do_step in steps:
                    do_step(t, step)
                read_outputs(buffer)
                times[i + 1] = t0 + (i + 1) * step
                values[i + 1] = probe(buffer)
                recording.rows = i + 2
                if progress is not None and (i & 63) == 63:
                    progress(i + 1)
                if should_stop is not None:
                    reason = should_stop()
                    if reason:
                        recording.interrupted_by = reason
                        recording.error = f"interrupted by {reason} at t = {t + step:g} s"
                        return recording
            recording.complete = True
            if progress is not None:
                progress(n)
            return recording
        except NavgameError as exc:
            recording.error = str(exc) + self._non_finite_sources(buffer)
            if isinstance(exc, InvalidInputError):
                raise
            return recording
        except Exception as exc:  # a bug or a host-side failure: still keep what was recorded
            recording.error = f"{type(exc).__name__}: {exc}"
            return recording
        finally:
            for name in initialised:
                self.components[name].terminate()
