"""``Schedule`` FMU: a scenario's timed orders as an output, for hosts that have no timed events.

An SSP 1.0 system has no events, so the SSP export (``orchestration/interop/ssp.py``) replaces
each ordered input that has timed events (a ship's ``course_order`` or ``speed_order``) with a
connection from one ``Schedule`` instance. Its ``value`` output holds ``initial_value`` and
takes each event's value at the first communication point at or after the event's time, the
rule of navgame's master (:func:`navgame.models.schedule.scheduled_value`), so that the system
runs as with the master's events.

Variables: parameters ``initial_value`` (Real), ``event_count`` (Integer, 0 ... capacity) and
``event[k].time`` (s), ``event[k].value`` for k = 1 ... :attr:`ScheduleSlave.capacity`; output
``value``. The unit of ``value`` is the ordered input's (rad for a course, m/s for a speed).
"""
from __future__ import annotations

import math

from pythonfmu.variables import Integer

from navgame.fmus.base import NavgameSlave
from navgame.models.schedule import scheduled_value, validate_schedule

#: Events per schedule (per ordered input of one ship).
SCHEDULE_CAPACITY = 32


class ScheduleSlave(NavgameSlave):
    """FMI 2.0 co-simulation slave holding a timed schedule of one value."""

    author = "navgame"
    description = "Timed schedule of one value (a ship's course or speed orders) for hosts without events"
    capacity = SCHEDULE_CAPACITY
    state_attributes = ("start_time", "schedule")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.start_time = 0.0
        self.schedule: tuple[float, list[float], list[float]] | None = None
        self.vr_initial = self.declare("initial_value", "parameter", 0.0,
                                       description="value before the first event")
        self.vr_count = self.declare("event_count", "parameter", 0, kind=Integer,
                                     description=f"number of events used, 0 ... {self.capacity}")
        self.vr_times = [self.declare(f"event[{k}].time", "parameter", 0.0, unit="s", display_unit=None,
                                      description=f"time of event {k}")
                         for k in range(1, self.capacity + 1)]
        self.vr_values = [self.declare(f"event[{k}].value", "parameter", 0.0,
                                       description=f"value from event {k} on")
                          for k in range(1, self.capacity + 1)]
        self.vr_value = self.declare("value", "output", 0.0, description="the scheduled value")

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.start_time = float(start_time)
        return super().setup_experiment(start_time, stop_time, tolerance)

    def events(self) -> tuple[float, list[float], list[float]]:
        """``(initial, times, values)`` of the used events (``ValueError`` names a bad one)."""
        values = self._values
        count = int(values[self.vr_count])
        if not 0 <= count <= self.capacity:
            raise ValueError(f"event_count = {count}: must be in 0 ... {self.capacity}")
        initial = float(values[self.vr_initial])
        times = [float(values[vr]) for vr in self.vr_times[:count]]
        levels = [float(values[vr]) for vr in self.vr_values[:count]]
        validate_schedule(times, levels)
        if not math.isfinite(initial):
            raise ValueError(f"initial_value = {initial!r} must be finite")
        return initial, times, levels

    def initialize_model(self) -> None:
        self.schedule = self.events()
        self._publish(self.start_time, 0.0)

    def step(self, current_time: float, step_size: float) -> None:
        self._publish(current_time + step_size, step_size)

    def _publish(self, time: float, step: float) -> None:
        initial, times, levels = self.schedule
        self._values[self.vr_value] = scheduled_value(initial, times, levels, time, step)
