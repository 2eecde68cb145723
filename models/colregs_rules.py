"""COLREG rules in the own ship's decision (issue 16): which own strategies comply, which target
strategies the game assumes, which targets constrain.

With ``rules = "colregs"`` (:class:`navgame.models.game.ControllerParameters`) every decision
classifies each target from the own ship's point of view (Rules 13–15,
:func:`navgame.models.colregs.classify_encounters`, with this module's sector widths) and, for
the targets with *risk of collision* (Rule 7: on the order in force and the target keeping
course, ``DCPA < D_s`` and ``0 < TCPA <= decision_horizon``), restricts the decision as the
Rules say. Alterations ``Δψ`` are those of the strategy set (relative to the reference course,
so they measure the whole action taken since the route), ``f`` the speed fraction:

=====================  =====================================  ==================================
own ship's role         own strategies that comply             the target's assumed strategies
=====================  =====================================  ==================================
head-on (Rule 14)       readily apparent (Rule 8(b)) and not   the same, and "does not act"
                        to port: ``Δψ >= a_min``, or ``Δψ >=
                        0`` with ``f <= 1 − r_min``
crossing, give way      the same (Rules 15, 16: not to port    keeps course and speed (Rule 17)
(Rule 15)               for a vessel forward of the beam)
overtaking (Rule 13)    readily apparent, either side:         keeps course and speed (Rule 17)
                        ``|Δψ| >= a_min`` or ``f <= 1 − r_min``
crossing, stand on      before the release: keep course and    give way as in the first row, or
(Rule 17)               speed (the order in force); after:     "does not act"
                        anything but a turn to port of the
                        order in force (Rule 17(c))
overtaken (Rule 17)     before the release: keep course and    keep clear either side, or "does
                        speed; after: anything                 not act"
stand on (crossing),    not to port of the route (Rule 17(c)   keeps course and speed
risk gone, CPA ahead    until she is past: ``Δψ >= 0``)
no risk of collision    anything                               keeps course and speed (no rule
                                                               asks it to act)
=====================  =====================================  ==================================

Rule 8(b) also says that "a succession of small alterations of course and/or speed should be
avoided": with the ``min-deviation`` selection, a decision keeps the order in force while it
still complies and keeps D_s and its manoeuvre cost is within ``hold_cost`` (30°) of the
cheapest such strategy's (:func:`navgame.models.game.choose`, ``chosen_by = "held"``). The
order in force also stays *acceptable* while its predicted distances keep ``D_s + margin −
plan_hysteresis`` (0.01 nm; a new strategy needs ``D_s + margin``): with the ARPA's estimates
moving by metres between decisions, a plan on the margin's edge was dropped and taken up again
(``multi_3_starboard`` seed 3 with course-keeping targets: +40°, half speed, +60°, half speed,
+40°, −40° in six decisions, 0.981 nm; held, 1.084 nm; docs/colregs_control.md).

*Release* (Rule 17(a)(ii) and (b)): a stand-on own ship may act once the give-way vessel is
evidently not acting. navgame releases it when the give-way vessel is still on a collision course
(``DCPA < D_s`` + margin on the order in force) with its CPA at most ``stand_on_action_time``
(10 min) ahead although the own ship has stood on for it for ``stand_on_wait`` (3 min, three
decisions) or more: she has had time to act and has not (Rule 17(a)(ii), "as soon as it becomes
apparent"; the wait keeps a ship first seen that close from releasing the own ship at once). Measured
(docs/colregs_control.md, *Stand-on: act when the give-way vessel evidently does not*): the
last-moment release alone left `crossing_stand_on_x045_k15_t20` with a random ship on a collision
course for 13 minutes, 0.406 nm passed. It is also released shortly before the last moment at
which its own action alone can still keep ``D_s``: when, after holding its order for ``release_lookahead``
more (120 s, two decision periods), no own strategy would keep ``D_s`` from the target keeping
course; or, as a backstop, inside ``stand_on_release_range`` once the give-way vessel can no
longer keep ``D_s`` by her own action alone (Rule 17(b), :func:`avoidable_by_give_way`; the range
alone released the own ship at once from a fast overtaking ship 1.9 nm astern, 14 min from its
CPA). With one period the release came
too late on the standard crossing stand-on situations the give-way ship never acts in (0.79 and
0.38 nm in ``crossing_stand_on_x120_k12_t18`` and ``x150_k07_t12``; 1.08 and 1.22 nm with two,
docs/colregs_control.md): the prediction turns the own ship at once, the ship does not. Before
the release a stand-on target does not constrain the acceptability of own strategies (the
give-way vessel is expected to act); after it, it constrains like any target, and G hedges
against its not acting.

*Rule 17(c) until she is past*: once the own ship has stood on for a give-way vessel on its port
side (the crossing stand-on row at some decision), it does not turn to port of its route for her
while her CPA is still ahead, even after the risk of collision has gone (she gave way, or the own
ship's action for another ship opened her CPA): she has acted on the stand-on ship's course and
expects it kept; a turn towards her is the one that meets her alteration (the memory is
:attr:`navgame.models.game.TargetMemory.port_side_give_way`; a ship seen to close has given up her
role and is kept at ``D_s`` alone). Rule 2(b) can still set it aside, and the decision log then
names her. Measured (docs/colregs_control.md, *Rule 17(c) until the port-side ship is past*): the
benchmark's Rule 17(c) failures were port turns made for other ships (a COLREG overtaker's return
to its route read as closing) with no rule of hers in the log.

A target seen to *close* (:func:`closing_manoeuvres`: a course change of ``closing_alteration``
or more between decisions that raises eq. (6)'s risk against the own ship) releases a stand-on
own ship at once: the give-way vessel is evidently not taking appropriate action, it is making
things worse. G then predicts that target as replying at every period
(:mod:`navgame.models.pursuit`, :func:`navgame.models.game.pursued`), holds its order within
``closing_hysteresis`` of the best, and at max-dcpa breaks ties within it by the course-keeping
DCPA (:func:`navgame.models.game.max_dcpa_strategy`).

*Conflicting duties*: give way to one target and stand on for another not yet released. Keeping
course and speed excludes giving way, and the Rules do not rank the two; the give-way duty comes
first (:attr:`RuleConstraints.duty_conflict`): the stand-on targets are treated as released
(Rule 17(c) kept) and constrain with ``D_s`` lowered to their DCPA on the order in force
(:attr:`RuleConstraints.distance_credit`; Rule 8(c), the action must not make that approach worse
than standing on would), except after the own strategies that leave the give-way vessel able to
keep ``D_s`` by her own action alone (:func:`avoidable_by_give_way`, the test of Rule 17(b)):
after those she does not constrain, the rest of the distance being hers to open (Rule 13(a): the
overtaking vessel keeps out of the way "notwithstanding anything contained in the Rules of Part
B"; Rule 16). If she then does not act, the own ship is released from her as before. The order
then sets aside the stand-on targets' rule, not Rule 2(b).

When no complying strategy keeps ``D_s`` (Rule 2(b): the rules give way to the safety of
navigation), :func:`navgame.models.game.choose` takes the acceptable strategy that breaks the
fewest targets' rules, and the decision log records whose rule was set aside.

Defaults and why: ``a_min`` = 30°, ``r_min`` = 0.5 (Rule 8(b) gives no number; 30° is the
alteration commonly taught as readily apparent on radar, and halving the speed the smallest
reduction another ship's ARPA shows within a few minutes); the head-on sector is 15° (bearings
and reciprocity), wider than the 6° of the target behaviour's classification: Rule 14(c), "when
a vessel is in any doubt ... she shall assume that [head-on] does exist", and a crossing at
165° classified head-on only asks both ships to turn to starboard, which the crossing rule
would ask of the give-way ship anyway; the overtaking sector is Rule 13(b)'s 22.5° abaft the
beam (67.5° either side of the stern).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .colregs import Encounter, classify_encounters
from .kinematics import cpa, dcpa_tcpa, velocity
from .metrics import angle_difference
from .risk import RiskWeights, TrackedSituation, collision_risk
from .units import knots_to_mps, nm_to_m

#: How the decision reads the Rules: "article" (none: the article's game) or "colregs".
RULES = ("article", "colregs")
#: A target slower than this (m/s, 0.5 kn) is not under way: no COLREG role, and no course whose
#: change could mean anything (a stationary object's course estimate is noise).
NOT_UNDER_WAY = knots_to_mps(0.5)


@dataclass(frozen=True)
class RuleParameters:
    """Parameters of the COLREG rules in the decision (module docstring; SI units)."""

    head_on_sector: float = math.radians(15.0)
    overtaking_sector: float = math.radians(67.5)
    apparent_alteration: float = math.radians(30.0)
    apparent_speed_reduction: float = 0.5
    stand_on_release_range: float = nm_to_m(2.0)
    hold_cost: float = math.radians(30.0)
    release_lookahead: float = 120.0
    closing_alteration: float = math.radians(10.0)
    closing_hysteresis: float = nm_to_m(0.1)
    departure_gain: float = nm_to_m(0.1)
    plan_hysteresis: float = nm_to_m(0.01)
    stand_on_action_time: float = 600.0
    stand_on_wait: float = 180.0

    def __post_init__(self):
        for name in ("head_on_sector", "overtaking_sector"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 0.5 * math.pi):
                raise ValueError(f"{name} = {value!r} rad must be in [0, pi/2]")
        if not (math.isfinite(self.apparent_alteration) and 0.0 <= self.apparent_alteration <= math.pi):
            raise ValueError(f"apparent_alteration = {self.apparent_alteration!r} rad must be in [0, pi]")
        if not (math.isfinite(self.apparent_speed_reduction) and 0.0 <= self.apparent_speed_reduction <= 1.0):
            raise ValueError(f"apparent_speed_reduction = {self.apparent_speed_reduction!r} must be in [0, 1]")
        if not (math.isfinite(self.stand_on_release_range) and self.stand_on_release_range >= 0.0):
            raise ValueError(f"stand_on_release_range = {self.stand_on_release_range!r} m must be >= 0")
        if not (math.isfinite(self.hold_cost) and self.hold_cost >= 0.0):
            raise ValueError(f"hold_cost = {self.hold_cost!r} rad must be finite and >= 0")
        if not (math.isfinite(self.release_lookahead) and self.release_lookahead > 0.0):
            raise ValueError(f"release_lookahead = {self.release_lookahead!r} s must be finite and > 0")
        if not (math.isfinite(self.closing_hysteresis) and self.closing_hysteresis >= 0.0):
            raise ValueError(f"closing_hysteresis = {self.closing_hysteresis!r} m must be finite and >= 0")
        if not (math.isfinite(self.departure_gain) and self.departure_gain >= 0.0):
            raise ValueError(f"departure_gain = {self.departure_gain!r} m must be finite and >= 0")
        if not (math.isfinite(self.plan_hysteresis) and self.plan_hysteresis >= 0.0):
            raise ValueError(f"plan_hysteresis = {self.plan_hysteresis!r} m must be finite and >= 0")
        for name in ("stand_on_action_time", "stand_on_wait"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 7200.0):
                raise ValueError(f"{name} = {value!r} s must be in [0, 7200]")
        if not (math.isfinite(self.closing_alteration) and 0.0 <= self.closing_alteration <= math.pi):
            raise ValueError(f"closing_alteration = {self.closing_alteration!r} rad must be in [0, pi]"
                             " (0: off)")


@dataclass(frozen=True, eq=False)
class RuleConstraints:
    """What the Rules allow at one decision.

    Attributes
    ----------
    encounters
        (K,) :class:`Encounter` codes, own ship's view; ``NONE`` where there is no risk of
        collision.
    released
        (K,) whether a stand-on own ship is released (Rule 17(a)(ii)/(b)) from that target.
    row_complies
        (I, K) whether own strategy i complies with the rule towards target k.
    column_assumed
        (K, J) which target strategies the game assumes for target k.
    constrains
        (K,) whether target k constrains acceptability (False: stand on, not yet released).
    held_row
        The own strategy in force ("keep course and speed").
    """

    encounters: np.ndarray
    released: np.ndarray
    row_complies: np.ndarray
    column_assumed: np.ndarray
    constrains: np.ndarray
    held_row: int = 0
    #: With conflicting duties (give way to one target, stand on for another not yet released),
    #: the constraints with the stand-on targets released: the give-way duty first, before
    #: Rule 2(b) (:func:`navgame.models.game.choose`); None without a conflict.
    duty_conflict: "RuleConstraints | None" = None
    #: (K,) or (I, K) m added to each target's DCPA in the acceptability test (per own
    #: strategy for the second), or None: in a duty conflict, a stand-on target need only be kept
    #: as far as standing on would keep it, and not at all (inf) after an own strategy that
    #: leaves her able to keep D_s alone
    distance_credit: np.ndarray | None = None
    #: (K,) every target's encounter as classified (an overtaking one kept, Rule 13(d)), with
    #: or without risk of collision: what the next decision remembers (``encounters`` is the
    #: role, ``NONE`` without risk); None: ``encounters``
    classified: np.ndarray | None = None

    @property
    def complying_rows(self) -> np.ndarray:
        """(I,) own strategies that comply with every target's rule."""
        return self.row_complies.all(axis=1)

    def broken_rules(self) -> np.ndarray:
        """(I,) how many targets' rules each own strategy breaks."""
        return np.count_nonzero(~self.row_complies, axis=1)


def _give_way_actions(alterations: np.ndarray, speeds: np.ndarray, rules: RuleParameters,
                      either_side: bool) -> np.ndarray:
    """Readily apparent actions (Rule 8(b)): a large enough alteration (to starboard unless
    ``either_side``), or a large enough speed reduction without a turn to port."""
    slow = speeds <= 1.0 - rules.apparent_speed_reduction + 1e-12
    tolerance = 1e-9
    if either_side:
        return (np.abs(alterations) >= rules.apparent_alteration - tolerance) | slow
    return (alterations >= rules.apparent_alteration - tolerance) | (slow & (alterations >= -tolerance))


def not_to_port_of(own_alterations: np.ndarray, held_row: int) -> np.ndarray:
    """(I,) the own strategies that do not turn to port of the order in force (Rule 17(c))."""
    return own_alterations >= own_alterations[held_row] - 1e-9


def rule_constraints(encounters: np.ndarray, at_risk: np.ndarray, released: np.ndarray,
                     own_alterations: np.ndarray, own_speeds: np.ndarray, held_row: int,
                     target_alterations: np.ndarray, target_speeds: np.ndarray,
                     course_keeping_index: int, rules: RuleParameters,
                     closing: np.ndarray | None = None,
                     port_side_watch: np.ndarray | None = None) -> RuleConstraints:
    """The table of the module docstring for one decision.

    ``encounters`` (K,) from the own ship's view, ``at_risk`` (K,) risk of collision on the
    order in force, ``released`` (K,) the release of a stand-on own ship; own strategies
    (I,) and target strategies (J,) as alterations and speed fractions; ``held_row`` the own
    strategy in force ("keep course and speed"); ``closing`` (K,) the targets seen to close,
    for which every target strategy is assumed (whatever their role: they do not follow it);
    ``port_side_watch`` (K,) the give-way vessels on the own port side whose risk of collision
    has gone but whose CPA is still ahead: no own strategy to port of the route for them (Rule
    17(c) until she is past, the table's last-but-one row).
    """
    k_count, i_count, j_count = encounters.size, own_alterations.size, target_alterations.size
    roles = np.where(at_risk, encounters, int(Encounter.NONE))
    rows = np.ones((i_count, k_count), dtype=bool)
    columns = np.zeros((k_count, j_count), dtype=bool)
    columns[:, course_keeping_index] = True            # no role: course keeping only
    constrains = np.ones(k_count, dtype=bool)
    starboard = _give_way_actions(own_alterations, own_speeds, rules, either_side=False)
    either = _give_way_actions(own_alterations, own_speeds, rules, either_side=True)
    target_starboard = _give_way_actions(target_alterations, target_speeds, rules, either_side=False)
    target_either = _give_way_actions(target_alterations, target_speeds, rules, either_side=True)
    keep = np.zeros(j_count, dtype=bool)
    keep[course_keeping_index] = True
    hold = np.zeros(i_count, dtype=bool)
    hold[held_row] = True
    not_to_port = not_to_port_of(own_alterations, held_row)
    # the codes as plain ints once: an Enum attribute per target and comparison cost ~5 us each
    head_on, give_way, overtaking, stand_on, overtaken = (
        int(Encounter.HEAD_ON), int(Encounter.CROSSING_GIVE_WAY), int(Encounter.OVERTAKING),
        int(Encounter.CROSSING_STAND_ON), int(Encounter.OVERTAKEN))
    for k, role in enumerate(roles.tolist()):
        if role == head_on:
            rows[:, k], columns[k] = starboard, target_starboard | keep
        elif role == give_way:
            rows[:, k], columns[k] = starboard, keep
        elif role == overtaking:
            rows[:, k], columns[k] = either, keep
        elif role == stand_on:
            rows[:, k] = not_to_port if released[k] else hold
            columns[k] = target_starboard | keep
            constrains[k] = bool(released[k])
        elif role == overtaken:
            rows[:, k] = True if released[k] else hold
            columns[k] = target_either | keep
            constrains[k] = bool(released[k])
    if port_side_watch is not None:
        watched = np.asarray(port_side_watch, dtype=bool) & (roles == int(Encounter.NONE))
        rows[:, watched] = (own_alterations >= -1e-9)[:, None]
    if closing is not None:
        columns[np.asarray(closing, dtype=bool)] = True
    return RuleConstraints(encounters=roles.astype(np.int8), released=np.asarray(released, bool),
                           row_complies=rows, column_assumed=columns, constrains=constrains,
                           held_row=int(held_row), classified=np.asarray(encounters).astype(np.int8))


def avoidable_by_give_way(rel_north: np.ndarray, rel_east: np.ndarray, own_velocity: tuple[float, float],
                          target_speed: np.ndarray, target_course: np.ndarray, overtaken: np.ndarray,
                          target_alterations: np.ndarray, target_speeds: np.ndarray,
                          required: float, delay: float, rules: RuleParameters) -> np.ndarray:
    """(K,) whether the give-way vessel can still keep ``required`` from a stand-on own ship
    that holds its order, by its own action alone (Rule 17(b)'s test).

    The target keeps its present course for ``delay`` (s: to notice and put the helm over),
    then sails one of its readily apparent give-way strategies (Rule 8(b),
    :func:`_give_way_actions`: to starboard or slowing for a crossing vessel, either side for an
    overtaking one, ``overtaken`` (K,) marks the latter); the own ship keeps ``own_velocity``
    (north, east m/s: scalars, or (K,) arrays, one own velocity per target) throughout.
    Avoidable when some such strategy passes at ``required`` or
    more and the delay leg itself does not come closer. Positions ``rel_*`` (K,) are the
    target's relative to the own ship (m).
    """
    own_vn, own_ve = own_velocity
    target_vn, target_ve = velocity(target_speed, target_course)
    rel_vn, rel_ve = target_vn - own_vn, target_ve - own_ve
    first, time = dcpa_tcpa(rel_north, rel_east, rel_vn, rel_ve)
    clear_first = (first >= required) | (time >= delay)
    north, east = rel_north + rel_vn * delay, rel_east + rel_ve * delay
    starboard = _give_way_actions(target_alterations, target_speeds, rules, either_side=False)
    either = _give_way_actions(target_alterations, target_speeds, rules, either_side=True)
    allowed = np.where(np.asarray(overtaken, bool)[:, None], either[None, :], starboard[None, :])
    new_vn, new_ve = velocity(target_speed[:, None] * target_speeds[None, :],
                              target_course[:, None] + target_alterations[None, :])
    dcpa, _ = dcpa_tcpa(north[:, None], east[:, None], new_vn - np.asarray(own_vn, float)[..., None],
                        new_ve - np.asarray(own_ve, float)[..., None])
    return clear_first & (allowed & (dcpa >= required)).any(axis=1)


def closing_manoeuvres(previous_course: np.ndarray, observed: np.ndarray,
                       situation: TrackedSituation, safe_distance: float, safe_time: float,
                       weights: RiskWeights, rules: RuleParameters,
                       own_motion_then: tuple[float, float] | None = None) -> np.ndarray:
    """(K,) the targets seen to alter *towards* the own ship since the last decision.

    A closing manoeuvre: the target's course changed by at least ``closing_alteration`` since
    the previous decision, and its new course raises the collision risk of eq. (6) (Lisowski
    2023) above that of its old course, from the present positions, against the own ship's
    motion ``own_motion_then`` = (course, speed) at the previous decision (None: its present
    motion). That is the motion the target saw when it manoeuvred: judged against the own
    ship's new motion, a give-way turn made for its old one can read as closing. Measured
    (docs/colregs_control.md, *What the target saw*): in ``multi_3_ho_cgw_otn`` seed 2 a
    COLREG overtaker's give-way turn, made while the own ship turned away to port, was flagged;
    on the 92 adversarial G runs collisions fell 3 -> 1. A give-way
    vessel's action (Rules 8, 16) and a stand-on vessel's last action (Rule 17(b)) lower the
    risk; a vessel that raises it by its own manoeuvre is not taking appropriate action (Rule
    17(a)(ii)) and may do it again. Only targets under way (:data:`NOT_UNDER_WAY`) and
    ``observed`` at two decisions before (their course estimate has settled) count;
    ``previous_course`` is NaN for the others. ``closing_alteration = 0`` turns the test off.
    Measured: without the under-way condition the course estimates of Table 1's three
    stationary objects flagged them, and G on seed 10 passed one at 0.559 nm (0.695 before).
    """
    s = situation
    flags = np.zeros(s.target_count, dtype=bool)
    if rules.closing_alteration <= 0.0 or s.target_count == 0:
        return flags
    previous = np.asarray(previous_course, float)
    settled = np.asarray(observed, bool) & np.isfinite(previous) & (s.target_speed >= NOT_UNDER_WAY)
    previous = np.where(settled, previous, s.target_course)
    change = np.abs(angle_difference(s.target_course, previous))
    candidates = settled & (change >= rules.closing_alteration - 1e-9)
    if not candidates.any():
        return flags
    own_course, own_speed = (s.own_course, s.own_speed) if own_motion_then is None else own_motion_then
    risks, tcpas = [], []
    for course in (s.target_course, previous):
        dcpa, tcpa = cpa(s.own_north, s.own_east, own_speed, own_course, s.target_north,
                         s.target_east, s.target_speed, course)
        risks.append(collision_risk(dcpa, tcpa, s.ranges, safe_distance, safe_time, weights))
        tcpas.append(np.asarray(tcpa))
    # eq. (6) squares the TCPA: a turn onto a course that stops the approach (TCPA <= 0) scores
    # as riskier than a slow approach, but it is a turn away
    return candidates & (tcpas[0] > 0.0) & (risks[0] > risks[1])


def own_encounters(own_north: float, own_east: float, own_course: float, own_speed: float,
                   target_north: np.ndarray, target_east: np.ndarray, target_course: np.ndarray,
                   target_speed: np.ndarray, rules: RuleParameters) -> np.ndarray:
    """(K,) encounter of the own ship with each target, own ship's view (Rules 13–15)."""
    return classify_encounters(own_north, own_east, own_course, own_speed, target_north, target_east,
                               target_course, target_speed, head_on_sector=rules.head_on_sector,
                               overtaking_sector=rules.overtaking_sector)
