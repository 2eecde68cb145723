"""Strategy sets of the own ship and the encountered objects (Lisowski 2023, §3.1 and Table 2).

The own ship's strategies are course alterations ``Δψ₀ⁱ`` (i = 1 … I) *relative to the reference
course*, to starboard (positive, docs/architecture.md §3), so the alteration 0 returns the ship to its
course. Every target's strategies are course alterations ``Δψₖʲ`` (j = 1 … J) from its present
course, symmetric about 0 (course keeping). Both are arithmetic progressions, which is how every
set of the article's Table 2 is written and how they fit scalar FMU parameters::

    own:     Δψ₀ⁱ = (i − 1) · own_alteration_step,       i = 1 … I,
             I = own_max_alteration / own_alteration_step + 1
    targets: Δψₖʲ = (j − 1 − m) · target_alteration_step,  j = 1 … J = 2m + 1,
             m = target_max_alteration / target_alteration_step

Table 2 of the article (degrees):

=====  ==================  ====================  =========
set    own Δψ₀             target Δψₖ            n = i + j
=====  ==================  ====================  =========
A      0, 60               −30, 0, 30            5
B      0 … 60 step 30      −30, 0, 30            6
C      0 … 60 step 20      −30, 0, 30            7
D      0 … 60 step 5       −30, 0, 30            16
E      0 … 60 step 5       −60 … 60 step 5       38
=====  ==================  ====================  =========

>>> s = strategy_set("C")
>>> [round(float(a), 6) for a in np.rad2deg(s.own_alterations)]
[0.0, 20.0, 40.0, 60.0]
>>> s.own_count, s.target_count, s.strategy_count
(4, 3, 7)
>>> float(s.target_alterations[s.course_keeping_index])
0.0
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Relative tolerance for "max is a whole number of steps" (radians from degrees are inexact).
WHOLE_STEPS_RTOL = 1e-6
#: Most steps of one progression: 1 deg steps over the largest alteration, 180 deg. The risk
#: matrix of a decision has I x K x J entries (I own, J target strategies, K targets): with
#: this bound at most 181 x 20 x 361, where an unbounded step (say 1e-9 rad) asks for more
#: memory than any host has and a decision that never ends.
MAX_STEPS = 180


def _step_count(max_name: str, max_value: float, step_name: str, step_value: float) -> int:
    """Number of steps ``max_value / step_value``; ``ValueError`` naming the field at fault."""
    for name, value in ((max_name, max_value), (step_name, step_value)):
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value!r} must be finite")
    if not 0.0 <= max_value <= math.pi:
        raise ValueError(f"{max_name} = {max_value!r} rad must be in [0, pi]")
    if step_value <= 0.0:
        raise ValueError(f"{step_name} = {step_value!r} rad must be > 0")
    if max_value == 0.0:
        return 0
    ratio = max_value / step_value
    if ratio > MAX_STEPS + 0.5:
        raise ValueError(f"{max_name} = {max_value!r} rad is {ratio:.6g} steps of {step_name} = "
                         f"{step_value!r} rad: at most {MAX_STEPS} steps (1 deg steps over "
                         f"180 deg), finer sets make every decision's risk matrix too large")
    count = round(ratio)
    if count < 1 or abs(ratio - count) > WHOLE_STEPS_RTOL * max(1.0, ratio):
        raise ValueError(f"{max_name} = {max_value!r} rad must be a whole number of "
                         f"{step_name} = {step_value!r} rad (got {ratio:.6g} steps)")
    return count


@dataclass(frozen=True)
class StrategySet:
    """Own and target course-alteration strategies as arithmetic progressions (radians).

    Parameters
    ----------
    own_max_alteration, own_alteration_step
        Own alterations ``0, step, …, max`` to starboard of the reference course.
    target_max_alteration, target_alteration_step
        Target alterations ``−max, …, 0, …, max`` from each target's course;
        ``target_max_alteration = 0`` leaves course keeping as the only target strategy.
    name
        Label for reports ("A"–"E" for Table 2, "custom" otherwise).

    Raises
    ------
    ValueError
        Naming the field: non-finite, a maximum outside [0, pi], a step <= 0, a maximum that
        is not a whole number of steps, or more than :data:`MAX_STEPS` steps.
    """

    own_max_alteration: float
    own_alteration_step: float
    target_max_alteration: float
    target_alteration_step: float
    name: str = "custom"

    def __post_init__(self):
        self._own_steps()
        self._target_steps()

    def _own_steps(self) -> int:
        return _step_count("own_max_alteration", self.own_max_alteration,
                           "own_alteration_step", self.own_alteration_step)

    def _target_steps(self) -> int:
        return _step_count("target_max_alteration", self.target_max_alteration,
                           "target_alteration_step", self.target_alteration_step)

    @classmethod
    def from_degrees(cls, own_max_deg: float, own_step_deg: float, target_max_deg: float,
                     target_step_deg: float, name: str = "custom") -> "StrategySet":
        """A strategy set from progressions in degrees (scenario files, CLI)."""
        return cls(math.radians(own_max_deg), math.radians(own_step_deg),
                   math.radians(target_max_deg), math.radians(target_step_deg), name)

    @property
    def own_count(self) -> int:
        """Number ``I`` of own strategies."""
        return self._own_steps() + 1

    @property
    def target_count(self) -> int:
        """Number ``J`` of strategies of each target."""
        return 2 * self.course_keeping_index + 1

    @property
    def strategy_count(self) -> int:
        """The article's ``n = i + j`` (Table 2, last column)."""
        return self.own_count + self.target_count

    @property
    def course_keeping_index(self) -> int:
        """Index ``j₀`` of the target strategy 0 (course keeping) in :attr:`target_alterations`."""
        return self._target_steps()

    @property
    def own_alterations(self) -> np.ndarray:
        """Own alterations ``Δψ₀ⁱ`` (rad), ascending from 0."""
        return np.arange(self.own_count) * self.own_alteration_step

    @property
    def target_alterations(self) -> np.ndarray:
        """Target alterations ``Δψₖʲ`` (rad), ascending; exactly 0 at index ``j₀``."""
        m = self.course_keeping_index
        return (np.arange(2 * m + 1) - m) * self.target_alteration_step


def _table2(name: str, own_max_deg: float, own_step_deg: float, target_max_deg: float,
            target_step_deg: float) -> StrategySet:
    return StrategySet.from_degrees(own_max_deg, own_step_deg, target_max_deg, target_step_deg,
                                    name)


#: The strategy sets of the article's Table 2.
STRATEGY_SETS: dict[str, StrategySet] = {
    s.name: s for s in (
        _table2("A", 60.0, 60.0, 30.0, 30.0),
        _table2("B", 60.0, 30.0, 30.0, 30.0),
        _table2("C", 60.0, 20.0, 30.0, 30.0),
        _table2("D", 60.0, 5.0, 30.0, 30.0),
        _table2("E", 60.0, 5.0, 60.0, 5.0),
    )
}


def strategy_set(name: str) -> StrategySet:
    """Table 2 set ``name`` ("A"–"E", case-insensitive); ``ValueError`` for any other name."""
    try:
        return STRATEGY_SETS[name.strip().upper()]
    except (KeyError, AttributeError):
        raise ValueError(f"strategy_set = {name!r}: must be one of "
                         f"{', '.join(STRATEGY_SETS)}") from None
