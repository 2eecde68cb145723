"""A timed schedule of values: what a scenario's manoeuvres order, as a function of time.

navgame's master applies a timed event (``[[ships.manoeuvres]]``: a course or speed order at a
time) at the first communication point at or after its time: at ``t_i`` when
``time <= t_i + 1e-9 · step`` (``orchestration/cosim/master.py``). :func:`scheduled_value` gives
the value a schedule holds at a communication point by the same rule, so that a ``Schedule``
FMU connected to the ordered input reproduces the master's events exactly (the SSP export,
which has no events, uses it: ``orchestration/interop/ssp.py``).
"""
from __future__ import annotations

import math

#: Relative tolerance (of the step) of "at or after its time", the master's.
EVENT_TOLERANCE = 1e-9


def scheduled_value(initial: float, times: list[float], values: list[float], time: float,
                    step: float) -> float:
    """The value at communication point ``time``: that of the last event (in the given order,
    which the master keeps for events that fall on one point) whose time is at most
    ``time + EVENT_TOLERANCE · step``; ``initial`` before the first.

    >>> scheduled_value(0.5, [60.0, 120.0], [1.0, 2.0], 59.0, 1.0)
    0.5
    >>> scheduled_value(0.5, [60.0, 120.0], [1.0, 2.0], 60.0, 1.0)
    1.0
    >>> scheduled_value(0.5, [60.0, 120.0], [1.0, 2.0], 600.0, 1.0)
    2.0
    """
    limit = time + EVENT_TOLERANCE * step
    value = initial
    for event_time, event_value in sorted(zip(times, values), key=lambda e: e[0]):
        if event_time <= limit:
            value = event_value
    return value


def validate_schedule(times: list[float], values: list[float]) -> None:
    """Raise ``ValueError`` naming the first event whose time or value is not finite."""
    for k, (t, v) in enumerate(zip(times, values), start=1):
        if not math.isfinite(t):
            raise ValueError(f"event[{k}].time = {t!r} must be finite")
        if not math.isfinite(v):
            raise ValueError(f"event[{k}].value = {v!r} must be finite")
