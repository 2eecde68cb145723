"""A timed schedule of values: what a scenario's manoeuvres order, as a function of time.

navgame's master applies a timed event (``[[ships.manoeuvres]]``: a course or speed order at a
time) at the first communication point at or after its time: at ``t_i`` when
``time <= t_i + 1e-9 · step`` (``orchestration/cosim/master.py``). :class:`Schedule` gives the
value a schedule holds at a communication point by the same rule, so that a ``Schedule`` FMU
connected to the ordered input reproduces the master's events exactly (the SSP export, which
has no events, uses it: ``orchestration/interop/ssp.py``).
"""
from __future__ import annotations

import bisect
import math

#: Relative tolerance (of the step) of "at or after its time", the master's.
EVENT_TOLERANCE = 1e-9


class Schedule:
    """``initial`` until the first event, then each event's value from its time on.

    Events are kept in time order (stably, so of two events at one time the later given wins,
    as in the master); a time or value that is not finite raises ``ValueError`` naming it.

    >>> s = Schedule(0.5, [120.0, 60.0], [2.0, 1.0])
    >>> s.value_at(59.0, 1.0), s.value_at(60.0, 1.0), s.value_at(600.0, 1.0)
    (0.5, 1.0, 2.0)
    """

    def __init__(self, initial: float, times: list[float], values: list[float]):
        if not math.isfinite(initial):
            raise ValueError(f"initial_value = {initial!r} must be finite")
        for k, (t, v) in enumerate(zip(times, values), start=1):
            if not math.isfinite(t):
                raise ValueError(f"event[{k}].time = {t!r} must be finite")
            if not math.isfinite(v):
                raise ValueError(f"event[{k}].value = {v!r} must be finite")
        ordered = sorted(zip(times, values), key=lambda event: event[0])
        self.initial = float(initial)
        self.times = [float(t) for t, _ in ordered]
        self.values = [float(v) for _, v in ordered]

    def value_at(self, time: float, step: float) -> float:
        """The value at communication point ``time`` (``step``: the communication step, for the
        master's tolerance): that of the last event at or before ``time + EVENT_TOLERANCE · step``."""
        k = bisect.bisect_right(self.times, time + EVENT_TOLERANCE * step)
        return self.values[k - 1] if k else self.initial
