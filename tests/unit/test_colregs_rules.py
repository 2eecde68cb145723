"""COLREG rules in the decision (issue 16, navgame.models.colregs_rules and game.decide with
rules = "colregs"): each rule is checked against the article's rule-free decision on the same
situation, so that every check can come out both ways."""
import math
from dataclasses import replace

import numpy as np
import pytest

from navgame.models.colregs import Encounter
from navgame.models.colregs_rules import RuleParameters, rule_constraints
from navgame.models.game import ControllerParameters, GameController, decide
from navgame.models.risk import TrackedSituation
from navgame.models.strategies import StrategySet, strategy_set
from navgame.models.units import knots_to_mps, nm_to_m

COLREGS = strategy_set("colregs")
OWN_SPEED = knots_to_mps(12.0)


def _situation(targets, own_speed=12.0):
    """targets: (speed kn, course deg, distance nm, bearing deg); own ship at the origin on 000."""
    a = np.array(targets, dtype=float).reshape(-1, 4)
    return TrackedSituation(0.0, 0.0, knots_to_mps(own_speed), 0.0,
                            nm_to_m(a[:, 2]) * np.cos(np.radians(a[:, 3])),
                            nm_to_m(a[:, 2]) * np.sin(np.radians(a[:, 3])),
                            knots_to_mps(a[:, 0]), np.radians(a[:, 1]))


def _decide(targets, rules, algorithm="NG", strategies=COLREGS, **kw):
    params = ControllerParameters(algorithm=algorithm, strategies=strategies, rules=rules,
                                  reference_speed=OWN_SPEED if strategies.changes_speed else 0.0, **kw)
    return decide(_situation(targets), params)


def _deg(decision) -> float:
    return math.degrees(decision.course_alteration)


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_head_on_the_own_ship_alters_to_starboard_readily_apparent(algorithm):
    # a reciprocal target 6 nm ahead, 3 deg on the starboard bow: the cheapest rule-free
    # escape is a port turn; Rule 14 asks for starboard, Rule 8(b) for at least 30 deg
    target = [(12, 180, 6.0, 3)]
    article = _decide(target, "article", "NG")
    assert _deg(article) < 0.0
    decision = _decide(target, "colregs", algorithm)
    assert decision.encounters.tolist() == [Encounter.HEAD_ON]
    assert _deg(decision) >= 30.0 - 1e-9 and not decision.rules_set_aside
    assert decision.predicted_dcpa[0] >= nm_to_m(1.0)


def test_crossing_give_way_never_turns_to_port_and_takes_apparent_action():
    target = [(12, 270, 5.0, 45)]                 # on the starboard bow, crossing to port
    article = _decide(target, "article", "G")
    assert _deg(article) < 0.0                     # the rule-free game turns to port
    decision = _decide(target, "colregs", "G")
    assert decision.encounters.tolist() == [Encounter.CROSSING_GIVE_WAY]
    assert _deg(decision) >= 30.0 - 1e-9 or (decision.speed_factor <= 0.5 and _deg(decision) >= 0.0)


def test_the_stand_on_ship_keeps_course_and_speed_until_released_then_not_to_port():
    far = [(12, 90, 5.0, -45)]                     # give-way vessel on the port bow, 5 nm
    assert _deg(_decide(far, "article", "G")) != 0.0          # rule-free: acts at once
    held = _decide(far, "colregs", "G")
    assert held.encounters.tolist() == [Encounter.CROSSING_STAND_ON]
    assert (_deg(held), held.speed_factor, bool(held.released[0])) == (0.0, 1.0, False)
    near = [(12, 90, 2.2, -45)]                    # she has not acted: one more minute is too late
    released = _decide(near, "colregs", "G")
    assert bool(released.released[0]) and not released.rules_set_aside
    assert _deg(released) >= 0.0                   # Rule 17(c): not to port for her on my port side


def test_the_release_comes_from_the_own_ships_last_chance_not_only_from_the_range():
    """Outside the 2 nm backstop, but after one more period no strategy keeps D_s: released."""
    target = [(20, 90, 2.5, -45)]                  # a fast give-way vessel on the port bow
    no_backstop = RuleParameters(stand_on_release_range=0.0)
    decision = _decide(target, "colregs", "NG", colregs=no_backstop)
    assert decision.encounters.tolist() == [Encounter.CROSSING_STAND_ON]
    assert bool(decision.released[0]) and not decision.rules_set_aside
    assert _deg(decision) >= 0.0 and decision.predicted_dcpa[0] >= nm_to_m(1.0)
    calm = _decide([(20, 90, 4.0, -45)], "colregs", "NG", colregs=no_backstop)
    assert not bool(calm.released[0])


def test_when_no_complying_strategy_keeps_ds_safety_wins_and_the_log_says_whose_rule():
    # Give way to a crossing target on the starboard bow, but a stationary ship close on the
    # starboard side blocks every starboard alteration; no speed levels: only a port turn is safe.
    strategies = StrategySet.from_degrees(60, 10, 0, 10, own_port_max_deg=60)
    targets = [(12, 270, 4.0, 45), (0, 0, 1.5, 60)]
    decision = _decide(targets, "colregs", "NG", strategies=strategies)
    assert decision.rules_set_aside and _deg(decision) < 0.0
    assert decision.set_aside.tolist() == [True, False]
    assert decision.predicted_dcpa.min() >= nm_to_m(1.0)
    plain = _decide(targets[:1], "colregs", "NG", strategies=strategies)    # without the blocker
    assert not plain.rules_set_aside and _deg(plain) >= 30.0 - 1e-9


def test_g_assumes_the_stand_on_target_keeps_course_and_the_give_way_target_may_not_act():
    give_way = _decide([(12, 270, 5.0, 45)], "colregs", "G")
    mix = np.asarray(give_way.target_strategy)[0]
    j0 = COLREGS.course_keeping_index
    assert mix[j0] == pytest.approx(1.0)           # she stands on: course keeping only
    constraints = rule_constraints(np.array([Encounter.CROSSING_STAND_ON]), np.array([True]),
                                   np.array([True]), COLREGS.own_alterations, COLREGS.own_speed_factors,
                                   0, COLREGS.target_alterations, COLREGS.target_speed_factors, j0,
                                   RuleParameters())
    assumed = constraints.column_assumed[0]
    assert assumed[j0]                             # "does not act" is hedged against
    port = COLREGS.target_alterations < 0
    assert not assumed[port & (COLREGS.target_speed_factors == 1.0)].any()


def test_without_risk_of_collision_the_rules_leave_the_decision_alone():
    quiet = [(12, 180, 6.0, 120)]                  # abaft the starboard beam, opening
    a, c = _decide(quiet, "article", "G"), _decide(quiet, "colregs", "G")
    assert c.encounters.tolist() == [0] and c.strategy_index == a.strategy_index


def test_speed_order_is_the_chosen_fraction_of_the_reference_speed():
    decision = _decide([(12, 270, 5.0, 45)], "colregs", "NG")
    assert decision.speed_order == pytest.approx(decision.speed_factor * OWN_SPEED)
    article = decide(_situation([(12, 270, 5.0, 45)]),
                     ControllerParameters(strategies=strategy_set("E")))
    assert article.speed_factor == 1.0 and article.speed_order == -1.0     # no order: keep speed


def test_the_controller_holds_the_order_in_force_as_stand_on_vessel():
    ctrl = GameController(ControllerParameters(algorithm="NG", strategies=COLREGS, rules="colregs",
                                               reference_speed=OWN_SPEED))
    ctrl.update(0.0, _situation([(12, 90, 5.0, -45)]))
    assert ctrl.last_decision.strategy_index == 0 and ctrl.speed_order == OWN_SPEED


@pytest.mark.parametrize("field,value", [("head_on_sector", -0.1), ("apparent_speed_reduction", 1.5),
                                         ("stand_on_release_range", float("nan"))])
def test_rule_parameters_are_validated(field, value):
    with pytest.raises(ValueError, match=field):
        RuleParameters(**{field: value})
    with pytest.raises(ValueError, match="rules"):
        ControllerParameters(rules="imo")


def test_an_overtaking_encounter_stays_overtaking_until_past_and_clear():
    """Rule 13(d): drawing abeam, an overtaken ship on the port side is no crossing ship. Without
    the encounter of the previous decision the geometry alone says crossing (stand-on); with it,
    overtaking is kept while the CPA is ahead, and dropped once the target is past."""
    params = ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs", reference_speed=OWN_SPEED)
    abeam = _situation([(6, 0, 1.0, -70)])
    assert decide(abeam, params).encounters[0] == Encounter.CROSSING_STAND_ON
    kept = decide(abeam, params, previous_encounters=np.array([int(Encounter.OVERTAKING)]))
    assert kept.encounters[0] == Encounter.OVERTAKING
    past = _situation([(6, 0, 1.0, -150)])
    dropped = decide(past, params, previous_encounters=np.array([int(Encounter.OVERTAKING)]))
    assert dropped.encounters[0] != Encounter.OVERTAKING
    # a crossing encounter is not latched: the geometry decides
    assert decide(abeam, params, previous_encounters=np.array([int(Encounter.HEAD_ON)])).encounters[0] \
        == Encounter.CROSSING_STAND_ON


def test_the_controller_remembers_an_overtaking_encounter_between_decisions():
    ctrl = GameController(ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs",
                                               reference_speed=OWN_SPEED))
    ahead = replace(_situation([(6, 0, 2.0, -20)]), target_ids=np.array([7]))
    assert ctrl.update(0.0, ahead).encounters[0] == Encounter.OVERTAKING
    abeam = replace(_situation([(6, 0, 1.0, -70)]), target_ids=np.array([7]))
    assert ctrl.update(60.0, abeam).encounters[0] == Encounter.OVERTAKING
    assert ctrl.targets[7].encounter == Encounter.OVERTAKING
