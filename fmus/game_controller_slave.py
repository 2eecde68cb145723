"""``GameController`` FMU: game (G) and non-game (NG) anti-collision control (Lisowski 2023, §3).

The numerics are :class:`navgame.models.game.GameController` (risk matrix of eq. 6, matrix game
by dual linear programming, eq. 7; non-game control, eq. 8); this slave maps FMI variables onto
it. It decides at the first ``doStep`` (t = 0) and every ``decision_period`` after, from the
inputs at the start of that step, and holds its outputs in between.

Variables (SI; the capacity N of track slots is a build option, default 20):

* inputs ``own.course``, ``own.speed``, ``own.north``, ``own.east`` (measured own ship) and per
  slot k = 1 … N the ArpaTracker outputs ``track[k].status`` (Integer: 0 none, 1 acquiring,
  2 tracked, 3 coasting, 4 lost), ``track[k].range``, ``.bearing``, ``.course``, ``.speed``,
  ``.dcpa``, ``.tcpa``, ``.north``, ``.east``. Slots with status 2 or 3 are the targets. Each
  target's position is taken as own position + (range, true bearing) and its velocity from its
  true course and speed over ground; ``dcpa``/``tcpa``/``north``/``east`` are accepted for
  wiring and diagnostics but not used: DCPA and TCPA are recomputed for every strategy pair.
* parameters ``algorithm`` (Integer: 0 = game control G, 1 = non-game control NG),
  ``selection`` (Integer: 0 = min-deviation, 1 = min-risk), ``fallback`` (Integer: what
  fallback (b) orders, 0 = the game solution, 1 = max-dcpa, 2 = latest-conflict,
  3 = time-ordered), ``hedge`` (Integer: what G orders at fallback level 1, 0 = the game
  solution, 1 = robust, 2 = course-keeping), ``horizon_scope`` (Integer: what the decision
  horizon applies to, 0 = pair, 1 = target), the strategy progressions, D_s,
  T_s, the weights of eq. (6), ``decision_period``, ``decision_horizon``, ``reference_course``
  ``advance_time``, ``hysteresis``, ``robust_margin`` and G's way out ``recourse_reaction``,
  ``recourse_range``, ``recourse_band`` (rules = colregs); for the action space beyond the article (issue 16)
  ``own_port_max_alteration``, the speed levels ``own_min_speed``/``own_speed_step`` and
  ``target_min_speed``/``target_speed_step``, ``speed_cost``, ``reference_speed``,
  ``speed_change_rate``, and ``rules`` (Integer: 0 = article, 1 = colregs) with the Rules'
  ``head_on_sector``, ``overtaking_sector``, ``apparent_alteration``,
  ``apparent_speed_reduction``, ``stand_on_release_range``, ``hold_cost``, ``plan_hysteresis``,
  ``release_lookahead``, ``stand_on_action_time``, ``stand_on_wait``, ``closing_alteration``,
  ``closing_hysteresis`` and ``departure_gain``;
  ``closing_confirmations`` (Integer, 0-5, rules = article, G: how many closing manoeuvres make
  a target a pursuer G plays against, 0 = never; rules = colregs: how many confirm a closing
  target, before which G at fallback b first keeps D_s from every target on its course, 0 and 1 = the first).
* outputs ``course_order``, ``speed_order`` (m/s; -1 = no order: connect it to the
  ShipDynamics ``speed_order``, which then keeps its speed), ``course_alteration`` (rad),
  ``game_value``, ``max_risk``,
  ``most_dangerous_target`` (Integer: slot number 1 … N, 0 = none), ``acceptable`` (Boolean),
  ``fallback_level`` (Integer: 0 acceptable strategy found, 1 fallback (a), 2 fallback (b)),
  ``decision_count`` (Integer), and for the decision log ``acceptable_all`` and
  ``acceptable_keeping`` (Integer: how many own strategies were acceptable against every target
  strategy and against course keeping), ``chosen_by`` (Integer: index into
  :data:`navgame.models.game.CHOICES`) and per slot ``track[k].predicted_dcpa`` /
  ``.predicted_tcpa`` (the ordered strategy's DCPA and TCPA with that target keeping course; -1
  when the slot is not a target); with ``rules = colregs`` ``rules_set_aside`` (Boolean) and per
  slot ``track[k].encounter`` (Integer, :class:`navgame.models.colregs.Encounter`),
  ``track[k].released`` and ``track[k].rule_set_aside``; ``track[k].closing`` (Boolean: seen to
  alter towards the own ship; with rules = article set by G only).
"""
from __future__ import annotations

import math

import numpy as np
from pythonfmu.variables import Boolean, Integer

from navgame.fmus.base import FmuInputError, NavgameSlave
from navgame.models.game import (CHOICES, CLOSING_CONFIRMATIONS, FLAT_CODES, FLAT_REAL_PARAMETERS,
                                 ControllerParameters, GameController)
from navgame.models.risk import TrackedSituation
from navgame.models.hull import IMO_STOPPING_DECELERATION
from navgame.models.units import minutes_to_s, nm_to_m

STRATEGY_PARAMETERS = (
    ("own_max_alteration", math.radians(60.0),
     "largest own alteration to starboard (Table 2 set E)"),
    ("own_alteration_step", math.radians(5.0), "step of the own alterations 0 ... max"),
    ("target_max_alteration", math.radians(60.0), "largest target alteration either way"),
    ("target_alteration_step", math.radians(5.0), "step of the target alterations -max ... max"),
)
REAL_PARAMETERS = STRATEGY_PARAMETERS + (
    ("safe_distance", nm_to_m(1.0), "safe passing distance D_s (m)"),
    ("safe_distance_margin", 0.0,
     "added to D_s in the acceptability test only, for the ARPA's DCPA error (m)"),
    ("safe_time", minutes_to_s(6.0), "safe time T_s of eq. (6) (s)"),
    ("weight_distance", 0.4, "weight c_d of DCPA in eq. (6)"),
    ("weight_time", 0.4, "weight c_t of TCPA in eq. (6)"),
    ("weight_range", 0.5, "weight c of the range D_k in eq. (6)"),
    ("decision_period", 60.0, "time between decisions, the article's step time t_s (s)"),
    ("decision_horizon", minutes_to_s(20.0), "pairs with TCPA beyond this do not constrain (s)"),
    ("reference_course", 0.0,
     "course to keep when nothing threatens; alterations are relative to it"),
    ("advance_time", 0.0, "own ship keeps its present course this long before the new one (s)"),
    ("hysteresis", -1.0, "at fallback levels 1 and 2 the order in force is kept while still "
                        "a candidate and within this of the best distance score, not against "
                        "a target played as a pursuer (m; 0: off; -1, default: 0.05 nm with "
                        "rules = article, 0 with colregs)"),
    ("own_port_max_alteration", 0.0, "largest own alteration to port (0: starboard only, the article)"),
    ("own_min_speed", 1.0, "lowest own speed level, a fraction of reference_speed (1: constant speed)"),
    ("own_speed_step", 0.25, "step of the own speed levels 1, 1 - step, ..., own_min_speed"),
    ("target_min_speed", 1.0, "lowest target speed level, a fraction of its speed (1: constant)"),
    ("target_speed_step", 0.25, "step of the target speed levels"),
    ("speed_cost", math.radians(60.0), "manoeuvre cost of stopping, in rad of alteration "
                                      "(orders the own strategies)"),
    ("reference_speed", 0.0, "speed the own speed levels are fractions of (m/s); 0: the measured "
                             "own speed, and speed_order -1 (no order) at full speed"),
    ("speed_change_rate", IMO_STOPPING_DECELERATION, "own rate of speed change behind the delay "
                                                       "of a speed strategy (m/s2)"),
    ("head_on_sector", math.radians(15.0), "rules = colregs: half-width of the head-on sector (Rule 14)"),
    ("overtaking_sector", math.radians(67.5), "rules = colregs: half-width of the stern sector (Rule 13)"),
    ("apparent_alteration", math.radians(30.0), "rules = colregs: smallest readily apparent "
                                                "alteration (Rule 8(b))"),
    ("apparent_speed_reduction", 0.5, "rules = colregs: smallest readily apparent speed reduction, "
                                      "a fraction (Rule 8(b))"),
    ("stand_on_release_range", nm_to_m(2.0), "rules = colregs: inside this range a stand-on own "
                                             "ship acts once the give-way vessel alone can no "
                                             "longer keep D_s (Rule 17(b))"),
    ("hold_cost", math.radians(30.0), "rules = colregs: the order in force is kept while it is safe "
                                      "and costs at most this more than the cheapest (rad; Rule 8(b))"),
    ("release_lookahead", 120.0, "rules = colregs: a stand-on own ship is released when, holding "
                                 "its order this much longer, nothing would keep D_s (s; Rule 17)"),
    ("stand_on_action_time", 600.0, "rules = colregs: a stand-on own ship is released from a give-way "
                                    "vessel still on a collision course with its CPA at most this "
                                    "far ahead, once it has stood on for her stand_on_wait (s; Rule "
                                    "17(a)(ii); 0 = off)"),
    ("stand_on_wait", 180.0, "rules = colregs: how long the own ship stands on for a give-way vessel "
                             "on a collision course before stand_on_action_time can release it (s)"),
    ("closing_alteration", math.radians(10.0), "a target whose course changes this much towards "
                                               "the own ship between decisions makes a closing "
                                               "manoeuvre (rad; Rule 17(a)(ii); rules = article: "
                                               "see closing_confirmations; 0 = off)"),
    ("closing_hysteresis", nm_to_m(0.1), "rules = colregs, G with a closing target: the order in "
                                         "force is kept while its predicted distance is within "
                                         "this of the best, and max-dcpa takes, of the strategies "
                                         "within this of the best, the safest against course "
                                         "keeping (m)"),
    ("departure_gain", nm_to_m(0.1), "rules = colregs: Rule 2(b) sets the rules aside only when "
                                     "that raises the smallest predicted distance by this much "
                                     "over the best complying strategy (m; 0 = any gain)"),
    ("plan_hysteresis", nm_to_m(0.01), "rules = colregs: the order in force stays acceptable while "
                                       "its predicted distances keep D_s + margin minus this (a new "
                                       "strategy needs D_s + margin) (m; Rule 8(b))"),
    ("robust_margin", nm_to_m(0.1), "G at fallback level 1: the robust hedge prefers the strategies "
                                     "that keep course-keeping targets this far beyond D_s + margin "
                                     "(m; 0 = every candidate alike)"),
    ("recourse_reaction", 180.0, "rules = colregs, G at level 0: of the candidates within "
                                 "recourse_band of the cheapest, the cheapest that leaves the fewest "
                                 "manoeuvres of a target within recourse_range it could not answer "
                                 "this much later (s; 0 = the cheapest)"),
    ("recourse_range", nm_to_m(6.0), "rules = colregs, G: the targets whose manoeuvres the way out "
                                     "counts are within this range (m)"),
    ("recourse_band", math.radians(30.0), "rules = colregs, G: the way out is taken among the "
                                          "candidates that cost at most this more than the "
                                          "cheapest (rad)"),
)
PARAMETER_UNITS = {"safe_distance": "m", "safe_distance_margin": "m", "safe_time": "s",
                   "decision_period": "s",
                   "decision_horizon": "s", "advance_time": "s", "reference_course": "rad",
                   "hysteresis": "m", "own_port_max_alteration": "rad", "speed_cost": "rad",
                   "reference_speed": "m/s", "speed_change_rate": "m/s2", "head_on_sector": "rad",
                   "overtaking_sector": "rad", "apparent_alteration": "rad",
                   "stand_on_release_range": "m", "hold_cost": "rad", "release_lookahead": "s",
                   "stand_on_action_time": "s", "stand_on_wait": "s",
                   "closing_alteration": "rad", "closing_hysteresis": "m", "departure_gain": "m",
                   "plan_hysteresis": "m", "robust_margin": "m", "recourse_reaction": "s",
                   "recourse_range": "m", "recourse_band": "rad",
                   **{name: "rad" for name, *_ in STRATEGY_PARAMETERS}}
INTEGER_PARAMETERS = (
    ("algorithm", 0, "0 = game control G (all target strategies), 1 = non-game control NG"),
    ("selection", 0, "0 = min-deviation (smallest acceptable alteration), 1 = min-risk"),
    ("fallback", 3, "fallback (b), no strategy acceptable even against course keeping: "
                    "0 = game solution, 1 = max-dcpa (largest smallest DCPA), "
                    "2 = latest-conflict (latest first violation of D_s), 3 = time-ordered "
                    "(latest-conflict where it clears max-dcpa's first conflict, else max-dcpa; "
                    "default)"),
    ("hedge", 1, "G at fallback level 1 (safe against course keeping only): 0 = game solution, "
                 "1 = robust (largest smallest DCPA over every target strategy, default), "
                 "2 = course-keeping (smallest such alteration, NG's choice)"),
    ("horizon_scope", 1, "what decision_horizon applies to: 0 = pair (only strategy-target pairs "
                         "with TCPA within it constrain), 1 = target (also every approach to a "
                         "target the route meets within it; default)"),
    ("rules", 0, "0 = article (the article's game), 1 = colregs (Rules 8, 13-17 in the decision)"),
    ("closing_confirmations", 2, "rules = article, G: after this many closing manoeuvres "
                                 "(closing_alteration) of a target G plays against its reply "
                                 "every period (0 = never, the article read literally); rules = "
                                 "colregs: this many confirm a closing target, before which G at "
                                 "fallback b first keeps D_s from every target on its course (0, 1 = the "
                                 f"first; {min(CLOSING_CONFIRMATIONS)}-{max(CLOSING_CONFIRMATIONS)})"),
)
OWN_INPUTS = (
    ("own.course", "rad", "measured own course over ground"),
    ("own.speed", "m/s", "measured own speed"),
    ("own.north", "m", "measured own north position"),
    ("own.east", "m", "measured own east position"),
)
TRACK_FIELDS = (
    ("range", "m", "range D_k"),
    ("bearing", "rad", "true bearing N_k"),
    ("course", "rad", "true course over ground"),
    ("speed", "m/s", "speed over ground"),
    ("dcpa", "m", "DCPA on present courses (not used)"),
    ("tcpa", "s", "TCPA on present courses (not used)"),
    ("north", "m", "north position (not used)"),
    ("east", "m", "east position (not used)"),
)
USED_TRACK_FIELDS = ("range", "bearing", "course", "speed")
TRACK_STATUSES = range(5)          # 0 none, 1 acquiring, 2 tracked, 3 coasting, 4 lost
USED_TRACK_STATUSES = (2, 3)       # tracked or coasting: the controller acts on these


class GameControllerSlave(NavgameSlave):
    """FMI 2.0 co-simulation slave of the game / non-game anti-collision controller."""

    author = "navgame"
    description = ("Anti-collision course controller: collision-risk matrix game by dual linear "
                   "programming (G) or non-game control (NG), Lisowski 2023")
    capacity = 20
    state_attributes = ("controller",)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.controller: GameController | None = None
        for name, start, text in REAL_PARAMETERS:
            self.declare(name, "parameter", start, unit=PARAMETER_UNITS.get(name, "1"),
                         description=text)
        for name, start, text in INTEGER_PARAMETERS:
            self.declare(name, "parameter", start, kind=Integer, description=text)
        self.vr_own = [self.declare(name, "input", 0.0, unit=unit, description=text)
                       for name, unit, text in OWN_INPUTS]
        self.vr_status = []
        self.vr_track: dict[str, list[int]] = {name: [] for name, *_ in TRACK_FIELDS}
        for k in range(1, self.capacity + 1):
            self.vr_status.append(self.declare(
                f"track[{k}].status", "input", 0, kind=Integer,
                description="0 none, 1 acquiring, 2 tracked, 3 coasting, 4 lost"))
            for name, unit, text in TRACK_FIELDS:
                self.vr_track[name].append(self.declare(f"track[{k}].{name}", "input", 0.0,
                                                        unit=unit, description=text))
        self._declare_outputs()

    def _declare_outputs(self) -> None:
        out = self.declare
        self.vr_course_order = out("course_order", "output", 0.0, unit="rad",
                                   description="ordered course, reference course + alteration")
        self.vr_course_alteration = out("course_alteration", "output", 0.0, unit="rad",
                                        description="chosen alteration from the reference course")
        self.vr_game_value = out("game_value", "output", 0.0,
                                 description="value of the risk game on the candidate strategies")
        self.vr_max_risk = out("max_risk", "output", 0.0,
                               description="risk of the most dangerous target, chosen strategy")
        self.vr_most_dangerous = out("most_dangerous_target", "output", 0, kind=Integer,
                                     description="track slot of the most dangerous target, 0 none")
        self.vr_acceptable = out("acceptable", "output", True, kind=Boolean,
                                 description="a strategy acceptable against every assumed "
                                             "target strategy existed")
        self.vr_fallback = out("fallback_level", "output", 0, kind=Integer,
                               description="0 acceptable found, 1 fallback (a), 2 fallback (b)")
        self.vr_decision_count = out("decision_count", "output", 0, kind=Integer,
                                     description="decisions taken so far")
        self.vr_acceptable_all = out("acceptable_all", "output", 0, kind=Integer,
                                     description="own strategies acceptable against every assumed "
                                                 "target strategy, last decision")
        self.vr_acceptable_keeping = out("acceptable_keeping", "output", 0, kind=Integer,
                                         description="own strategies acceptable against "
                                                     "course-keeping targets, last decision")
        self.vr_chosen_by = out("chosen_by", "output", 0, kind=Integer,
                                description="what chose the order: " + ", ".join(
                                    f"{i} {name}" for i, name in enumerate(CHOICES)))
        self.vr_speed_order = out("speed_order", "output", -1.0, unit="m/s",
                                  description="ordered speed, the chosen fraction of reference_speed; "
                                              "-1 = no order (keep the speed)")
        self.vr_rules_set_aside = out("rules_set_aside", "output", False, kind=Boolean,
                                      description="rules = colregs: no complying strategy kept D_s, "
                                                  "the order breaks a rule (Rule 2(b))")
        self.vr_encounter = [out(f"track[{k}].encounter", "output", 0, kind=Integer,
                                 description="rules = colregs: own ship's encounter with this target "
                                             "where there is risk of collision: 0 none, 1 head-on, "
                                             "2 crossing give-way, 3 crossing stand-on, "
                                             "4 overtaking, 5 overtaken")
                             for k in range(1, self.capacity + 1)]
        self.vr_released = [out(f"track[{k}].released", "output", False, kind=Boolean,
                                description="rules = colregs: the stand-on own ship is released "
                                            "from this target (Rule 17(a)(ii))")
                            for k in range(1, self.capacity + 1)]
        self.vr_set_aside = [out(f"track[{k}].rule_set_aside", "output", False, kind=Boolean,
                                 description="rules = colregs: the order breaks the rule towards "
                                             "this target (Rule 2(b))")
                             for k in range(1, self.capacity + 1)]
        self.vr_closing = [out(f"track[{k}].closing", "output", False, kind=Boolean,
                               description="this target was seen to alter towards the own ship "
                                           "(Rule 17(a)(ii); rules = article: G only, "
                                           "closing_confirmations times); G assumes it replies "
                                           "every period")
                           for k in range(1, self.capacity + 1)]
        self.vr_predicted = {name: [out(f"track[{k}].predicted_{name}", "output", -1.0, unit=unit,
                                        description=f"predicted {name.upper()} of the ordered "
                                                    "strategy with this target keeping course; "
                                                    "-1 when the slot is not a target")
                                    for k in range(1, self.capacity + 1)]
                             for name, unit in (("dcpa", "m"), ("tcpa", "s"))}

    # -- parameters ------------------------------------------------------------------------
    def controller_parameters(self) -> ControllerParameters:
        """Validated model parameters from the FMU parameters (``ValueError`` names the field)."""
        return ControllerParameters.from_flat(
            {name: self.value(name) for name in (*FLAT_REAL_PARAMETERS, *FLAT_CODES)})

    def initialize_model(self) -> None:
        self.controller = GameController(self.controller_parameters())
        self.publish()

    # -- stepping --------------------------------------------------------------------------
    def tracked_slots(self) -> list[int]:
        """0-based slots whose track status is tracked or coasting (error on an unknown status)."""
        values = self._values
        slots = []
        for k, vr in enumerate(self.vr_status):
            status = int(values[vr])
            if status not in TRACK_STATUSES:
                raise FmuInputError(f"input track[{k + 1}].status = {status} is not 0 ... 4")
            if status in USED_TRACK_STATUSES:
                slots.append(k)
        return slots

    def situation(self, slots: list[int]) -> TrackedSituation:
        """The tracked situation from the current inputs (targets in ``slots``, in order)."""
        values = self._values
        field = {name: np.array([values[self.vr_track[name][k]] for k in slots], dtype=float)
                 for name in USED_TRACK_FIELDS}
        for name in ("range", "speed"):
            bad = np.flatnonzero(field[name] < 0.0)
            if bad.size:
                raise FmuInputError(f"input track[{slots[bad[0]] + 1}].{name} = "
                                    f"{field[name][bad[0]]!r} is negative")
        course, speed, north, east = (float(values[vr]) for vr in self.vr_own)
        return TrackedSituation(
            own_north=north, own_east=east, own_speed=speed, own_course=course,
            target_north=north + field["range"] * np.cos(field["bearing"]),
            target_east=east + field["range"] * np.sin(field["bearing"]),
            target_speed=field["speed"], target_course=field["course"], target_ids=slots)

    def step(self, current_time: float, step_size: float) -> None:
        if not self.controller.is_due(current_time):
            return                                                   # hold the last order
        slots = self.tracked_slots()
        decision = self.controller.update(current_time, self.situation(slots))
        self.publish(slots if decision.most_dangerous is not None else None)

    def publish(self, slots: list[int] | None = None) -> None:
        """Copy the controller's order and last decision to the outputs."""
        values = self._values
        ctrl = self.controller
        decision = ctrl.last_decision
        values[self.vr_course_order] = ctrl.course_order
        values[self.vr_speed_order] = ctrl.speed_order
        values[self.vr_decision_count] = ctrl.decision_count
        if decision is None:
            return
        values[self.vr_course_alteration] = decision.course_alteration
        values[self.vr_game_value] = decision.game_value
        values[self.vr_max_risk] = decision.max_risk
        values[self.vr_most_dangerous] = (0 if slots is None
                                          else slots[decision.most_dangerous] + 1)
        values[self.vr_acceptable] = bool(decision.acceptable)
        values[self.vr_fallback] = decision.fallback_level
        values[self.vr_acceptable_all] = decision.acceptable_all
        values[self.vr_acceptable_keeping] = decision.acceptable_keeping
        values[self.vr_chosen_by] = CHOICES.index(decision.chosen_by)
        values[self.vr_rules_set_aside] = bool(decision.rules_set_aside)
        for vrs, per_target, empty in ((self.vr_encounter, decision.encounters, 0),
                                       (self.vr_released, decision.released, False),
                                       (self.vr_set_aside, decision.set_aside, False),
                                       (self.vr_closing, decision.closing, False)):
            for vr in vrs:
                values[vr] = empty
            for index, slot in enumerate((slots or ()) if per_target.size else ()):
                values[vrs[slot]] = type(empty)(per_target[index])
        for name, predicted in (("dcpa", decision.predicted_dcpa), ("tcpa", decision.predicted_tcpa)):
            vrs = self.vr_predicted[name]
            for vr in vrs:
                values[vr] = -1.0
            for index, slot in enumerate(slots or ()):
                values[vrs[slot]] = float(predicted[index])
