"""How a target ship steers: keep course, follow the COLREGs, play the worst case, or wander.

The article (Lisowski 2023, §3) lets the own ship's game control assume that every target may
alter its course by any ``Δψₖʲ`` of its strategy set; it never measures what happens when the
targets actually do. :class:`TargetBehaviour` is the course-order logic of one target ship
against the own ship, for the ``TargetBehaviour`` FMU:

``keep-course``
    the target holds its reference course ``ψ_k``.
``colregs``
    Rules 13–17 with respect to the own ship (target–target encounters are not the system under
    test and are ignored). When the own ship is within ``assessment_range`` with risk of
    collision (DCPA < D_s and 0 < TCPA <= ``decision_horizon``, Rule 7), the target classifies
    the encounter from its own point of view once (:func:`navgame.models.colregs.classify_encounter`)
    and keeps that classification until the risk is over. A give-way vessel (head-on, Rule 14;
    crossing with the own ship on its starboard side, Rule 15; overtaking, Rule 13) alters to
    starboard by the smallest multiple of ``alteration_step`` that gives DCPA >= D_s
    (Rules 8 and 16, :func:`navgame.models.colregs.give_way_alteration`), holds it (at each
    decision it takes a larger one when needed, and when the one held no longer keeps D_s the
    smallest larger one that does; never back towards port) and returns
    to ``ψ_k`` once the own ship is past and clear (Rule 8(d): TCPA <= 0 on the present motions,
    and no risk of collision on ``ψ_k``). A
    stand-on vessel keeps course and speed (Rule 17(a)(i)) until the range is below
    ``stand_on_release_range`` (default 2 nm) with risk of collision still there on its course;
    then it takes the give-way alteration to
    starboard (Rule 17(b), and 17(c): not to port for a vessel on its own port side).
``adversarial``
    the target plays, at every decision, its risk-maximising pure strategy of the game the own
    ship solves: the alteration ``Δψₖʲ`` of ``ψ_k + Δψₖʲ`` (j over the target strategy set)
    that maximises the collision risk of eq. (6) against the own ship on its present course and
    speed (its best reply; ties go to the smallest ``|Δψₖʲ|``, port before starboard). This is
    the target's side of the game G solves, played. It is not always the reply that minimises
    the DCPA: eq. (6) also rewards a short TCPA and range, so a target close ahead may turn
    away to bring the CPA nearer in time (own ship 10 kn north, a 5 kn target 2 nm ahead on a
    collision course turns -60 deg, DCPA 0 -> 1.0 nm).
``random``
    at random times (exponential intervals of mean ``random_mean_interval``) the target takes an
    alteration drawn uniformly from its strategy set, from a seeded ``numpy`` generator (PCG64),
    so a seed gives the same alterations at the same times on every machine.

Every course order is ``ψ_k + Δψ`` with ``|Δψ| <= max_alteration`` and is taken at decisions every
``decision_period`` (the first at the start time); ``random`` alters at its own drawn times.

>>> p = BehaviourParameters(behaviour="adversarial", reference_course=math.pi)
>>> b = TargetBehaviour(p)
>>> own = ShipKinematics(0.0, 0.0, 0.0, 6.0)            # own ship heading north at 6 m/s
>>> me = ShipKinematics(10000.0, 2000.0, math.pi, 6.0)   # target ahead, 2 km east, heading south
>>> order = b.update(0.0, me, own)
>>> round(math.degrees(b.alteration))                   # turns towards the own ship's track
20
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .colregs import Encounter, classify_encounter, give_way_alteration, gives_way, keeps_clear, stands_on
from .kinematics import cpa
from .risk import RiskWeights, collision_risk
from .units import nm_to_m

BEHAVIOURS = ("keep-course", "colregs", "adversarial", "random")


@dataclass(frozen=True)
class ShipKinematics:
    """Position (m), course over ground (rad) and speed over ground (m/s) of one ship."""

    north: float
    east: float
    course: float
    speed: float


@dataclass(frozen=True)
class BehaviourParameters:
    """Parameters of one target's behaviour (SI; see the module docstring for their use)."""

    behaviour: str
    reference_course: float
    max_alteration: float = math.radians(60.0)
    alteration_step: float = math.radians(5.0)
    safe_distance: float = nm_to_m(1.0)
    safe_time: float = 360.0
    weights: RiskWeights = field(default_factory=RiskWeights)
    decision_period: float = 60.0
    decision_horizon: float = 1200.0
    assessment_range: float = nm_to_m(8.0)
    stand_on_release_range: float = nm_to_m(2.0)
    random_mean_interval: float = 600.0
    seed: int = 1

    def __post_init__(self):
        if self.behaviour not in BEHAVIOURS:
            raise ValueError(f"behaviour = {self.behaviour!r}: must be one of {', '.join(BEHAVIOURS)}")
        positive = ("alteration_step", "safe_distance", "safe_time", "decision_period",
                    "decision_horizon", "assessment_range", "random_mean_interval")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} = {value!r} must be finite and > 0")
        for name in ("max_alteration", "stand_on_release_range", "reference_course"):
            value = getattr(self, name)
            if not math.isfinite(value) or (name != "reference_course" and value < 0.0):
                raise ValueError(f"{name} = {value!r} must be finite" +
                                 ("" if name == "reference_course" else " and >= 0"))
        if self.max_alteration > math.pi:
            raise ValueError(f"max_alteration = {self.max_alteration!r} must be <= pi")
        if self.max_alteration / self.alteration_step > 180.0 + 1e-9:
            raise ValueError("max_alteration / alteration_step must be <= 180")
        if not 0 <= int(self.seed) < 2 ** 31:
            raise ValueError(f"seed = {self.seed!r} must be in [0, 2^31) (an FMI Integer)")

    @property
    def alterations(self) -> np.ndarray:
        """The target strategy set ``Δψₖʲ``: ``-max ... max`` in ``alteration_step`` (rad)."""
        m = int(math.floor(self.max_alteration / self.alteration_step + 1e-9))
        return (np.arange(2 * m + 1) - m) * self.alteration_step


def risk_maximising_alteration(this: ShipKinematics, own: ShipKinematics,
                               params: BehaviourParameters) -> float:
    """The alteration of ``this`` ship that maximises eq. (6)'s risk against ``own``'s present motion.

    ``r(Δψ) = [c_d (DCPA/D_s)² + c_t (TCPA/T_s)² + c (D/D_s)²]^(-1/2)`` with DCPA and TCPA of the
    pair (own on its course, this ship on ``ψ_k + Δψ``), Lisowski 2023 eq. (6). Evaluated for the
    whole strategy set in one vectorised call; among equal risks the smallest ``|Δψ|`` wins.
    """
    alterations = params.alterations
    dcpa, tcpa = cpa(own.north, own.east, own.speed, own.course,
                     this.north, this.east, this.speed, params.reference_course + alterations)
    range_ = math.hypot(this.north - own.north, this.east - own.east)
    risk = collision_risk(dcpa, tcpa, range_, params.safe_distance, params.safe_time, params.weights)
    order = np.argsort(np.abs(alterations), kind="stable")        # ties: smallest |alteration|
    best = order[int(np.argmax(risk[order] > risk.max() * (1.0 - 1e-12)))]
    return float(alterations[best])


def _later(time: float, interval: float) -> float:
    """``time + interval``, and strictly later than ``time`` even where the interval is below
    the float resolution there (at 1e20 s a 600-s interval vanishes and the change loop hung)."""
    later = time + interval
    return later if later > time else math.nextafter(time, math.inf)


#: A ``random`` target skips a gap of more than this many mean intervals in one draw
#: (:meth:`TargetBehaviour.update`).
MAX_RANDOM_GAP = 10 ** 5


class TargetBehaviour:
    """The course orders of one target ship (see the module docstring)."""

    def __init__(self, params: BehaviourParameters):
        self.params = params
        self.alteration = 0.0
        self.encounter = Encounter.NONE
        self.decision_count = 0
        self._next_decision = -math.inf
        self._rng = np.random.Generator(np.random.PCG64(int(params.seed)))
        self._next_random_change: float | None = None

    @property
    def course_order(self) -> float:
        """``ψ_k + Δψ`` wrapped to [0, 2π)."""
        return (self.params.reference_course + self.alteration) % (2.0 * math.pi)

    def update(self, time: float, this: ShipKinematics, own: ShipKinematics) -> float:
        """Advance to ``time`` with both ships' present motion; return the course order."""
        kind = self.params.behaviour
        if kind == "random":
            self._random_update(time)
        elif kind != "keep-course" and time >= self._next_decision - 1e-9:
            self._next_decision = time + self.params.decision_period
            self.decision_count += 1
            if kind == "adversarial":
                self.alteration = risk_maximising_alteration(this, own, self.params)
            else:
                self._colregs_update(this, own)
        return self.course_order

    # -- random ----------------------------------------------------------------------------
    def _random_update(self, time: float) -> None:
        p = self.params
        if self._next_random_change is None:
            self._next_random_change = time + float(self._rng.exponential(p.random_mean_interval))
        alterations = p.alterations
        if time - self._next_random_change > MAX_RANDOM_GAP * p.random_mean_interval:
            # a gap of more than MAX_RANDOM_GAP mean intervals (a 1e300-s step hung the FMU,
            # fuzzing): the changes are a Poisson process and each draws its alteration afresh,
            # so the one in force at `time` is a fresh draw and, memoryless, the next change comes
            # Exp(mean) after `time`. The same law as change by change; the gap counts as one
            # change in decision_count (the loop below takes it)
            self._next_random_change = time
        while time >= self._next_random_change - 1e-9:
            # the draws of Generator.choice(alterations), 5x faster: a step of 10^9 s takes
            # 1.7 million changes (fuzzing found it over the 60-s case limit)
            self.alteration = float(alterations[self._rng.integers(len(alterations))])
            self.decision_count += 1
            self._next_random_change = _later(self._next_random_change,
                                              float(self._rng.exponential(p.random_mean_interval)))

    # -- COLREGs ---------------------------------------------------------------------------
    def _risk_of_collision(self, this: ShipKinematics, own: ShipKinematics, course: float) -> bool:
        """Rule 7 with the CPA of ``this`` on ``course``: DCPA < D_s and 0 < TCPA <= horizon."""
        dcpa, tcpa = cpa(this.north, this.east, this.speed, course,
                         own.north, own.east, own.speed, own.course)
        return bool(dcpa < self.params.safe_distance and 0.0 < tcpa <= self.params.decision_horizon)

    def _keeps_clear(self, this: ShipKinematics, own: ShipKinematics, course: float) -> bool:
        """:func:`navgame.models.colregs.keeps_clear` of ``this`` on ``course`` against ``own``."""
        return bool(keeps_clear(this.north, this.east, course, this.speed, own.north, own.east,
                                own.course, own.speed, self.params.safe_distance))

    def _colregs_update(self, this: ShipKinematics, own: ShipKinematics) -> None:
        p = self.params
        range_ = math.hypot(own.north - this.north, own.east - this.east)
        risk_on_reference = self._risk_of_collision(this, own, p.reference_course)
        if self.encounter is not Encounter.NONE:
            _, tcpa_now = cpa(this.north, this.east, this.speed, this.course,
                              own.north, own.east, own.speed, own.course)
            if float(tcpa_now) <= 0.0 and not risk_on_reference:        # Rule 8(d): past and clear
                self.encounter, self.alteration = Encounter.NONE, 0.0
                return
        if self.encounter is Encounter.NONE:
            if range_ > p.assessment_range or not risk_on_reference:
                return
            self.encounter = Encounter(classify_encounter(
                this.north, this.east, p.reference_course, this.speed,
                own.north, own.east, own.course, own.speed))
            if self.encounter is Encounter.NONE:
                return
        act = gives_way(self.encounter) or (
            stands_on(self.encounter) and risk_on_reference and range_ < p.stand_on_release_range)
        if act:
            needed = give_way_alteration(this.north, this.east, p.reference_course, this.speed,
                                         own.north, own.east, own.course, own.speed,
                                         p.safe_distance, step=p.alteration_step,
                                         max_alteration=p.max_alteration)
            held = self.alteration
            if needed <= held and not self._keeps_clear(this, own, p.reference_course + held):
                # the alteration held no longer keeps clear (the own ship has moved) although a
                # smaller one would: the smallest larger one that does (Rules 8(d), 16), still
                # never back towards port. Measured (docs/colregs_control.md, *A COLREG target
                # keeps clear*): overtaken_x020_k15_t12 s2 passed G at 1.023 nm, now 1.389 nm
                extra = give_way_alteration(this.north, this.east, p.reference_course + held, this.speed,
                                            own.north, own.east, own.course, own.speed,
                                            p.safe_distance, step=p.alteration_step,
                                            max_alteration=p.max_alteration - held)
                if self._keeps_clear(this, own, p.reference_course + held + extra):
                    needed = held + extra
            self.alteration = max(held, float(needed))                  # never back towards port
