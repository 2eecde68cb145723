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

**Both sides and speed** (issue 16, beyond the article). The own ship may also alter to port,
``Δψ₀ = −own_port_max_alteration … own_max_alteration`` in the same step, and both players may
change speed, to the fractions ``1, 1 − Δ, 1 − 2Δ, …, f_min`` of the speed (own: of the
controller's reference speed; targets: of their present speed), ``Δ = *_speed_step``,
``f_min = *_min_speed`` (1, the default, keeps the speed: Table 2's sets). A strategy is a pair
(alteration, speed fraction); the own strategies are ordered by their *manoeuvre cost*

    c(Δψ, f) = |Δψ| + speed_cost · (1 − f)

(``speed_cost`` = 60°: stopping costs as much as a 60° alteration, halving speed as 30°), ties
to the higher speed (a course alteration is the more apparent action, Rule 8(b)), then to the
smaller alteration, then to starboard, so row 0 is always (0, 1), the route, and "the smallest
alteration" of the decision rules is the cheapest manoeuvre. Target strategies list the
alterations at full speed first (course keeping ``j₀`` in the middle of them), then each lower
speed.

>>> s = StrategySet.from_degrees(20, 10, 0, 10, own_port_max_deg=10, own_min_speed=0.5,
...                              own_speed_step=0.5)
>>> [(round(math.degrees(a)), float(f)) for a, f in zip(s.own_alterations, s.own_speed_factors)]
[(0, 1.0), (10, 1.0), (-10, 1.0), (20, 1.0), (0, 0.5), (10, 0.5), (-10, 0.5), (20, 0.5)]
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

#: Relative tolerance for "max is a whole number of steps" (radians from degrees are inexact).
WHOLE_STEPS_RTOL = 1e-6
#: Most steps of one progression: 1 deg steps over the largest alteration, 180 deg. The risk
#: matrix of a decision has I x K x J entries (I own, J target strategies, K targets): with
#: this bound at most 181 x 20 x 361, where an unbounded step (say 1e-9 rad) asks for more
#: memory than any host has and a decision that never ends.
MAX_STEPS = 180
#: Most speed levels of one player (1 down to 0 in steps of 0.1).
MAX_SPEED_LEVELS = 11
#: Default manoeuvre cost of stopping, in radians of alteration (module docstring).
DEFAULT_SPEED_COST = math.radians(60.0)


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


def _speed_levels(min_name: str, min_value: float, step_name: str, step_value: float) -> np.ndarray:
    """Speed fractions ``1, 1 − step, …, min`` (descending); ``ValueError`` naming the field."""
    for name, value in ((min_name, min_value), (step_name, step_value)):
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value!r} must be finite")
    if not 0.0 <= min_value <= 1.0:
        raise ValueError(f"{min_name} = {min_value!r} must be in [0, 1] (a fraction of the speed)")
    if not 0.0 < step_value <= 1.0:
        raise ValueError(f"{step_name} = {step_value!r} must be in (0, 1]")
    if min_value == 1.0:
        return np.ones(1)
    ratio = (1.0 - min_value) / step_value
    count = round(ratio)
    if count < 1 or abs(ratio - count) > WHOLE_STEPS_RTOL * max(1.0, ratio):
        raise ValueError(f"1 - {min_name} = {1.0 - min_value!r} must be a whole number of "
                         f"{step_name} = {step_value!r} (got {ratio:.6g} steps)")
    if count + 1 > MAX_SPEED_LEVELS:
        raise ValueError(f"{step_name} = {step_value!r} gives {count + 1} speed levels: at most "
                         f"{MAX_SPEED_LEVELS}")
    levels = 1.0 - np.arange(count + 1) * step_value
    levels[-1] = min_value                     # exactly the minimum, e.g. 0 for "stop"
    return levels


@dataclass(frozen=True)
class StrategySet:
    """Own and target strategies as arithmetic progressions (radians, fractions of speed).

    Parameters
    ----------
    own_max_alteration, own_alteration_step
        Own alterations ``0, step, …, max`` to starboard of the reference course.
    target_max_alteration, target_alteration_step
        Target alterations ``−max, …, 0, …, max`` from each target's course;
        ``target_max_alteration = 0`` leaves course keeping as the only target strategy.
    name
        Label for reports ("A"–"E" for Table 2, "custom" otherwise).
    own_port_max_alteration
        Own alterations to port as well, ``−port_max, …, −step`` (0, default: starboard only).
    own_min_speed, own_speed_step, target_min_speed, target_speed_step
        Speed levels ``1, 1 − step, …, min`` of each player (module docstring); ``min = 1``
        (default) keeps the speed.
    speed_cost
        Manoeuvre cost (rad of alteration) of stopping; orders the own strategies.

    Raises
    ------
    ValueError
        Naming the field: non-finite, a maximum outside [0, pi], a step <= 0, a maximum that
        is not a whole number of steps, or more than :data:`MAX_STEPS` steps; a speed fraction
        outside [0, 1] or not reached in whole steps from 1.
    """

    own_max_alteration: float
    own_alteration_step: float
    target_max_alteration: float
    target_alteration_step: float
    name: str = "custom"
    own_port_max_alteration: float = 0.0
    own_min_speed: float = 1.0
    own_speed_step: float = 0.25
    target_min_speed: float = 1.0
    target_speed_step: float = 0.25
    speed_cost: float = DEFAULT_SPEED_COST

    def __post_init__(self):
        self._own_steps()
        self._port_steps()
        self._target_steps()
        self._own_levels()
        self._target_levels()
        if not (math.isfinite(self.speed_cost) and self.speed_cost >= 0.0):
            raise ValueError(f"speed_cost = {self.speed_cost!r} rad must be finite and >= 0")

    def _own_steps(self) -> int:
        return _step_count("own_max_alteration", self.own_max_alteration,
                           "own_alteration_step", self.own_alteration_step)

    def _port_steps(self) -> int:
        return _step_count("own_port_max_alteration", self.own_port_max_alteration,
                           "own_alteration_step", self.own_alteration_step)

    def _own_levels(self) -> np.ndarray:
        return _speed_levels("own_min_speed", self.own_min_speed, "own_speed_step", self.own_speed_step)

    def _target_levels(self) -> np.ndarray:
        return _speed_levels("target_min_speed", self.target_min_speed, "target_speed_step",
                             self.target_speed_step)

    def _target_steps(self) -> int:
        return _step_count("target_max_alteration", self.target_max_alteration,
                           "target_alteration_step", self.target_alteration_step)

    @classmethod
    def from_degrees(cls, own_max_deg: float, own_step_deg: float, target_max_deg: float,
                     target_step_deg: float, name: str = "custom", *, own_port_max_deg: float = 0.0,
                     **speeds) -> "StrategySet":
        """A strategy set from progressions in degrees (scenario files, CLI); ``speeds`` are
        the speed fields (fractions) and ``speed_cost`` (rad)."""
        return cls(math.radians(own_max_deg), math.radians(own_step_deg),
                   math.radians(target_max_deg), math.radians(target_step_deg), name,
                   own_port_max_alteration=math.radians(own_port_max_deg), **speeds)

    @property
    def changes_speed(self) -> bool:
        """Whether the own ship has speed strategies (it then needs a reference speed)."""
        return self.own_min_speed < 1.0

    @property
    def own_count(self) -> int:
        """Number ``I`` of own strategies."""
        return (self._own_steps() + self._port_steps() + 1) * self._own_levels().size

    @property
    def target_count(self) -> int:
        """Number ``J`` of strategies of each target."""
        return (2 * self._target_steps() + 1) * self._target_levels().size

    @property
    def strategy_count(self) -> int:
        """The article's ``n = i + j`` (Table 2, last column)."""
        return self.own_count + self.target_count

    @property
    def course_keeping_index(self) -> int:
        """Index ``j₀`` of the target strategy (0, full speed), course keeping, in
        :attr:`target_alterations`."""
        return self._target_steps()

    @cached_property
    def _own_grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Own (alterations, speed fractions, manoeuvre costs) in the order of the cost, computed
        once per set (read-only: every decision reads them)."""
        steps = np.arange(-self._port_steps(), self._own_steps() + 1)
        levels = self._own_levels()
        k, f = np.meshgrid(steps, levels, indexing="ij")
        k, f = k.ravel(), f.ravel()
        cost = np.abs(k) * self.own_alteration_step + self.speed_cost * (1.0 - f)
        # keys, the last first: cost, then full speed (a course alteration is the more apparent
        # action, Rule 8(b)), the smaller alteration, starboard
        order = np.lexsort((k < 0, np.abs(k), -f, cost))
        grid = (k[order] * self.own_alteration_step, f[order], cost[order])
        for array in grid:
            array.flags.writeable = False
        return grid

    @property
    def own_alterations(self) -> np.ndarray:
        """Own alterations ``Δψ₀ⁱ`` (rad) in the order of the manoeuvre cost, from 0 (for the
        article's sets: ascending from 0)."""
        return self._own_grid[0]

    @property
    def own_costs(self) -> np.ndarray:
        """Manoeuvre cost ``|Δψ| + speed_cost · (1 − f)`` (rad) of each own strategy (ascending)."""
        return self._own_grid[2]

    @property
    def own_speed_factors(self) -> np.ndarray:
        """Own speed fractions (I,) of the reference speed, row by row with :attr:`own_alterations`."""
        return self._own_grid[1]

    @property
    def target_alterations(self) -> np.ndarray:
        """Target alterations ``Δψₖʲ`` (rad): ascending at each speed level, full speed first;
        exactly 0 at index ``j₀``."""
        m = self.course_keeping_index
        return np.tile((np.arange(2 * m + 1) - m) * self.target_alteration_step,
                       self._target_levels().size)

    @property
    def target_speed_factors(self) -> np.ndarray:
        """Target speed fractions (J,) of each target's present speed, with :attr:`target_alterations`."""
        return np.repeat(self._target_levels(), 2 * self.course_keeping_index + 1)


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


#: The action space of ``rules = "colregs"`` (issue 16) when no strategy set is named: own
#: alterations to either side, -60 ... 60 deg in 10 deg steps, at 100/75/50/25 % of the reference
#: speed and stopped (65 strategies); each target -60 ... 60 deg in 10 deg steps at its speed,
#: half of it and stopped (39).
COLREGS_ACTION_SPACE = StrategySet.from_degrees(60.0, 10.0, 60.0, 10.0, "colregs", own_port_max_deg=60.0,
                                                own_min_speed=0.0, own_speed_step=0.25,
                                                target_min_speed=0.0, target_speed_step=0.5)
#: Every named set: Table 2's and the COLREG action space.
NAMED_SETS: dict[str, StrategySet] = {**STRATEGY_SETS, "colregs": COLREGS_ACTION_SPACE}


def strategy_set(name: str) -> StrategySet:
    """Table 2 set ``name`` ("A"–"E", case-insensitive) or ``"colregs"``
    (:data:`COLREGS_ACTION_SPACE`); ``ValueError`` for any other name."""
    try:
        key = name.strip()
        return NAMED_SETS["colregs" if key.lower() == "colregs" else key.upper()]
    except (KeyError, AttributeError):
        raise ValueError(f"strategy_set = {name!r}: must be one of "
                         f"{', '.join(NAMED_SETS)}") from None
