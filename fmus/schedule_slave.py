"""``Schedule`` FMU: a scenario's timed orders as an output, for hosts that have no timed events.

An SSP 1.0 system has no events, so the SSP export (``orchestration/interop/ssp.py``) replaces
each ordered input that has timed events (a ship's ``course_order`` or ``speed_order``) with a
connection from one ``Schedule`` instance. Its ``value`` output holds ``initial_value`` and
takes each event's value at the first communication point at or after the event's time, the
rule of navgame's master (:class:`navgame.models.schedule.Schedule`), so that the system
runs as with the master's events.

Variables: parameters ``initial_value`` (Real), ``event_count`` (Integer, 0 ... capacity) and
``event[k].time`` (s), ``event[k].value`` for k = 1 ... :attr:`ScheduleSlave.capacity`; output
``value``. The unit of ``value`` is the ordered input's (rad for a course, m/s for a speed).
"""
from __future__ import annotations

from pythonfmu.variables import Integer

from navgame.fmus.base import NavgameSlave
from navgame.models.schedule import Schedule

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
        self.schedule: Schedule | None = None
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

    def events(self) -> Schedule:
        """The schedule of the used events (``ValueError`` names a bad parameter)."""
        values = self._values
        count = int(values[self.vr_count])
        if not 0 <= count <= self.capacity:
            raise ValueError(f"event_count = {count}: must be in 0 ... {self.capacity}")
        return Schedule(float(values[self.vr_initial]),
                        [float(values[vr]) for vr in self.vr_times[:count]],
                        [float(values[vr]) for vr in self.vr_values[:count]])

    def initialize_model(self) -> None:
        self.schedule = self.events()
        self._values[self.vr_value] = self.schedule.value_at(self.start_time, 0.0)

    def step(self, current_time: float, step_size: float) -> None:
        self._values[self.vr_value] = self.schedule.value_at(current_time + step_size, step_size)
