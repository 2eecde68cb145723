"""A co-simulation system as data: components, connections, timed events and probes.

The master, the engines and the exports read only this: which model instances there are with
their start values (SI), which output feeds which input, which value is forced at which time
(a manipulator), and which channels are recorded. Nothing here knows about scenario files,
ships or studies; :mod:`navgame.orchestration.scenario.wiring` builds a system from a scenario.
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["ComponentSpec", "Connection", "Probe", "SystemDescription", "TimedEvent"]


@dataclass(frozen=True)
class ComponentSpec:
    """One model instance with its start values (parameters and initial inputs, SI)."""

    name: str
    model: str
    start_values: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """Output ``source_variable`` of ``source`` feeds input ``target_variable`` of ``target``."""

    source: str
    source_variable: str
    target: str
    target_variable: str


@dataclass(frozen=True)
class TimedEvent:
    """At ``time`` (s) set ``variable`` of ``component`` to ``value`` (a manipulator)."""

    time: float
    component: str
    variable: str
    value: float


@dataclass(frozen=True)
class Probe:
    """A recorded channel: column ``component.variable`` of the time series."""

    component: str
    variable: str

    @property
    def column(self) -> str:
        return f"{self.component}.{self.variable}"


@dataclass(frozen=True)
class SystemDescription:
    """Everything a master needs to run a system from ``start_time`` for ``n_steps`` of ``step`` s."""

    components: tuple[ComponentSpec, ...]
    connections: tuple[Connection, ...]
    events: tuple[TimedEvent, ...]
    probes: tuple[Probe, ...]
    step: float
    n_steps: int
    start_time: float = 0.0

    @property
    def stop_time(self) -> float:
        return self.start_time + self.n_steps * self.step

    def models(self) -> set[str]:
        return {c.model for c in self.components}
