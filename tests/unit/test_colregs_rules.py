"""COLREG rules in the decision (issue 16, navgame.models.colregs_rules and game.decide with
rules = "colregs"): each rule is checked against the article's rule-free decision on the same
situation, so that every check can come out both ways."""
import math
from dataclasses import replace

import numpy as np
import pytest

from navgame.models.colregs import Encounter
from navgame.models.colregs_rules import RuleParameters, rule_constraints
from navgame.models.game import ControllerParameters, GameController, _risk_matrix, colregs_constraints, decide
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


def test_a_give_way_vessel_still_on_a_collision_course_near_the_cpa_releases_the_stand_on_ship():
    """Rule 17(a)(ii): a give-way vessel on the port bow on a collision course 9.5 min from the
    CPA (2.7 nm), outside the backstop range and before the own ship's last chance. Released once
    the own ship has stood on for her ``stand_on_wait`` (3 min), not before; not at 12.4 min from
    the CPA however long; not with the test off. The controller counts the decisions it stood on."""
    params = ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs",
                                  reference_speed=OWN_SPEED)
    near, far = _situation([(12, 90, 2.7, -45)]), _situation([(12, 90, 3.5, -45)])

    def released(situation, waited, **rules):
        colregs = replace(params, colregs=RuleParameters(**rules)) if rules else params
        decision = decide(situation, colregs, stood_on_for=np.array([waited]))
        assert decision.encounters.tolist() == [Encounter.CROSSING_STAND_ON]
        return bool(decision.released[0]), _deg(decision)
    assert released(near, 0.0) == (False, 0.0)              # no time to act yet: stand on
    assert released(near, 120.0) == (False, 0.0)
    free, alteration = released(near, 180.0)
    assert free and alteration >= 0.0                       # Rule 17(c): not to port for her
    assert released(far, 3600.0)[0] is False                # 12.4 min from the CPA: she may still act
    assert released(near, 3600.0, stand_on_action_time=0.0)[0] is False   # the test off
    controller = GameController(params)
    flags = [bool(controller.update(t, near).released[0]) for t in (0.0, 60.0, 120.0, 180.0)]
    assert flags == [False, False, False, True]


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
                                         ("stand_on_release_range", float("nan")),
                                         ("plan_hysteresis", -1.0)])
def test_rule_parameters_are_validated(field, value):
    with pytest.raises(ValueError, match=field):
        RuleParameters(**{field: value})
    with pytest.raises(ValueError, match="rules"):
        ControllerParameters(rules="imo")


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_the_order_in_force_stays_acceptable_within_the_plan_hysteresis(algorithm):
    # give way to a crossing ship; then raise the margin until the chosen strategy's predicted
    # DCPA is 5 m short of D_s + margin: a new plan is refused there, the plan in force is not
    target = [(12, 270, 5.0, 45)]
    first = _decide(target, "colregs", algorithm, safe_distance_margin=0.0)
    row = first.strategy_index
    assert row != 0 and not first.rules_set_aside
    margin = float(np.min(first.predicted_dcpa)) - nm_to_m(1.0) + 5.0

    def again(previous, hysteresis):
        params = ControllerParameters(algorithm=algorithm, strategies=COLREGS, rules="colregs",
                                      reference_speed=OWN_SPEED, safe_distance_margin=margin,
                                      colregs=RuleParameters(plan_hysteresis=hysteresis))
        return decide(_situation(target), params, previous=previous).strategy_index

    assert again(row, 10.0) == row              # held: 5 m inside the 10-m hysteresis
    assert again(row, 0.0) != row               # without it the plan is dropped
    assert again(row, 4.0) != row               # and beyond it
    assert again(None, 10.0) != row             # a strategy not in force needs the whole margin


def test_rule_17c_holds_until_the_port_side_give_way_vessel_is_past():
    """Rule 17(c) after the risk: a give-way vessel from the port side has turned away and passes
    clear (2.7 nm at best) with her CPA 4-7 min ahead; a slow ship 1.5 nm ahead is to be
    overtaken (Rule 13: either side). The cheapest overtaking turn is to port, towards her: not
    while the own ship stood on for her and she is not past; to port again once she is past, or
    without the memory. The controller keeps that memory from the decision she was a stand-on
    target on."""
    params = ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs", reference_speed=OWN_SPEED)
    gave_way = _situation([(4, 0, 1.5, 3), (12, 150, 3.0, -60)])
    watched = np.array([False, True])
    free = decide(gave_way, params)
    assert free.encounters.tolist() == [Encounter.OVERTAKING, Encounter.NONE] and _deg(free) < 0.0
    kept = decide(gave_way, params, port_side_give_way=watched)
    assert _deg(kept) >= 0.0 and not kept.rules_set_aside
    assert kept.predicted_dcpa.min() >= nm_to_m(1.0)
    past = _situation([(4, 0, 1.5, 3), (12, 200, 2.0, -100)])        # her CPA is behind
    assert _deg(decide(past, params, port_side_give_way=watched)) < 0.0
    matrix = _risk_matrix(gave_way, params)
    port = matrix.own_alterations < 0.0
    rows = colregs_constraints(gave_way, params, matrix, 0, port_side_give_way=watched).row_complies
    assert not rows[port, 1].any() and rows[~port, 1].all()
    closing = colregs_constraints(gave_way, params, matrix, 0, closing=np.array([False, True]),
                                  port_side_give_way=watched)
    assert closing.row_complies[:, 1].all()                         # seen to close: D_s alone
    controller = GameController(params)
    ids = np.array([1, 2])
    stand_on = controller.update(0.0, replace(_situation([(4, 0, 4.0, 3), (12, 90, 4.0, -45)]),
                                              target_ids=ids))
    assert stand_on.encounters[1] == Encounter.CROSSING_STAND_ON and controller.targets[2].port_side_give_way
    assert _deg(controller.update(60.0, replace(gave_way, target_ids=ids))) >= 0.0
    assert controller.targets[2].port_side_give_way                  # her CPA still ahead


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


def test_an_overtaking_encounter_is_remembered_through_a_decision_without_risk():
    """Rule 13(d) while her CPA is ahead, risk or not: the own ship overtaking a slow ship; at
    the second decision she is 1.5 nm on the port bow, passing clear (no risk, role NONE) and the
    geometry alone says crossing; at the third the risk is back. The memory keeps the
    classification, not the role: overtaking throughout (it was lost with the role before)."""
    ctrl = GameController(ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs",
                                               reference_speed=OWN_SPEED))
    ids = np.array([7])
    params = ctrl.params
    assert decide(_situation([(6, 0, 1.5, -70)]), params).classified[0] == Encounter.CROSSING_STAND_ON
    roles = []
    for time, target in ((0.0, (6, 0, 2.0, -20)), (60.0, (6, 0, 1.5, -70)), (120.0, (6, 0, 1.0, -70))):
        decision = ctrl.update(time, replace(_situation([target]), target_ids=ids))
        roles.append((int(decision.encounters[0]), int(decision.classified[0]), ctrl.targets[7].encounter))
    overtaking = int(Encounter.OVERTAKING)
    assert roles == [(overtaking,) * 3, (int(Encounter.NONE), overtaking, overtaking), (overtaking,) * 3]


def test_inside_the_backstop_range_the_release_waits_while_the_give_way_vessel_can_still_act():
    """Rule 17(b): released when collision can no longer be avoided by the give-way vessel
    alone. A ship overtaking at 20 kn 1.9 nm astern (6 kn closing, 19 min from her CPA) can still
    turn away: the own ship is not released, though she is inside the 2 nm range; a crossing
    ship 1 nm off on the port bow, on a collision course, cannot: released."""
    overtaker = _decide([(18, 0, 1.9, 180.5)], "colregs", "G")
    assert overtaker.encounters.tolist() == [Encounter.OVERTAKEN]
    assert not bool(overtaker.released[0])
    assert (_deg(overtaker), overtaker.speed_factor) == (0.0, 1.0)        # stands on
    crossing = _decide([(12, 90, 1.0, -45)], "colregs", "G")
    assert crossing.encounters.tolist() == [Encounter.CROSSING_STAND_ON]
    assert bool(crossing.released[0])


def test_the_give_way_vessel_can_avoid_alone_until_she_is_too_close():
    """avoidable_by_give_way both ways, on one geometry at two ranges: a crossing ship from
    the port bow, collision course, own ship 12 kn on 000."""
    from navgame.models.colregs_rules import avoidable_by_give_way
    own = (OWN_SPEED, 0.0)
    course = np.array([math.radians(90.0)])
    speed = np.array([OWN_SPEED])

    def avoidable(range_nm):
        bearing = math.radians(-45.0)
        north, east = nm_to_m(range_nm) * math.cos(bearing), nm_to_m(range_nm) * math.sin(bearing)
        return bool(avoidable_by_give_way(np.array([north]), np.array([east]), own, speed, course,
                                          np.array([False]), COLREGS.target_alterations,
                                          COLREGS.target_speed_factors, nm_to_m(1.0), 120.0,
                                          RuleParameters())[0])
    assert avoidable(6.0) and not avoidable(1.5)


def test_with_conflicting_duties_the_own_ship_gives_way_before_setting_the_rules_aside():
    """Give way to a crossing ship on the starboard bow while a far ship on the port bow has to
    give way to the own ship: standing on and giving way exclude each other. The give-way duty
    is kept (a readily apparent action to starboard, or slowing) without Rule 2(b); the log
    names the stand-on target as the one whose rule the order sets aside. Without the conflict
    (the port-side ship gone) the same order complies with everything."""
    targets = [(12, 270, 5.0, 45), (12, 90, 5.5, -45)]
    decision = _decide(targets, "colregs", "G")
    assert decision.encounters.tolist() == [Encounter.CROSSING_GIVE_WAY, Encounter.CROSSING_STAND_ON]
    assert not decision.rules_set_aside
    assert _deg(decision) >= 30.0 - 1e-9 or (decision.speed_factor <= 0.5 and _deg(decision) >= 0.0)
    assert decision.set_aside.tolist() == [False, True]
    assert decision.predicted_dcpa[0] >= nm_to_m(1.0)
    alone = _decide(targets[:1], "colregs", "G")
    assert not alone.rules_set_aside and not alone.set_aside.any()


def _left_and_astern(targets, encounters):
    """left_to_give_way for the second target, and its course-keeping DCPA (nm), per own
    strategy, on the colregs action space."""
    from navgame.models.game import _risk_matrix, left_to_give_way
    params = ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs",
                                  reference_speed=OWN_SPEED)
    situation = _situation(targets)
    matrix = _risk_matrix(situation, params)
    required = params.safe_distance + params.safe_distance_margin
    left = left_to_give_way(situation, params, matrix, np.array([False, True]), np.array(encounters),
                            required)
    assert not left[:, 0].any()                      # only the targets asked for
    return left[:, 1], matrix.dcpa[:, 1, COLREGS.course_keeping_index] / 1852.0


def test_in_a_duty_conflict_the_action_does_not_worsen_an_approach_the_give_way_vessel_cannot_open():
    """The stand-on target constrains with D_s lowered to its DCPA on the order in force, for
    the own strategies after which she could no longer keep D_s by her own action alone: a fast
    ship 1.6 nm astern can open some of the give-way turns and not others. Both kinds lower her
    DCPA below standing on; the credit is infinite (she is left to keep out of the way) exactly
    for the first, and finite for the second."""
    targets = [(12, 270, 5.0, 45), (20, 0, 1.6, 170)]     # give way ahead, a fast ship astern
    left, astern = _left_and_astern(targets, [Encounter.CROSSING_GIVE_WAY, Encounter.OVERTAKEN])
    give_way = COLREGS.own_alterations >= math.radians(30.0) - 1e-9
    below = astern < min(1.0, astern[0]) - 1e-3
    assert (give_way & below & left).any() and (give_way & below & ~left).any()
    params = ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs",
                                  reference_speed=OWN_SPEED)
    situation = _situation(targets)
    matrix = _risk_matrix(situation, params)
    conflict = colregs_constraints(situation, params, matrix, 0).duty_conflict
    credit = conflict.distance_credit / 1852.0
    assert credit.shape == (COLREGS.own_alterations.size, 2) and not credit[:, 0].any()
    assert np.array_equal(np.isinf(credit[:, 1]), left)
    assert np.allclose(credit[~left, 1], max(1.0 - astern[0], 0.0))
    decision = _decide(targets, "colregs", "G")
    assert decision.encounters.tolist() == [Encounter.CROSSING_GIVE_WAY, Encounter.OVERTAKEN]
    assert not decision.rules_set_aside and _deg(decision) >= 30.0 - 1e-9
    assert left[decision.strategy_index] or astern[decision.strategy_index] >= min(1.0, astern[0]) - 1e-6


def test_in_a_duty_conflict_the_give_way_vessel_astern_is_left_to_keep_out_of_the_way():
    """Rule 14 (a ship ahead, head-on: alter to starboard) while a fast ship 1.8 nm on the
    starboard quarter overtakes (Rule 13: she keeps out of the way). Every starboard turn brings
    her closer than standing on would, but she can still keep D_s by her own action after any
    of them: the own ship turns to starboard and complies. With the credit alone (no strategy
    left to her, as before) it set the rules aside and turned to port for the head-on ship;
    measured on multi_6_mixed with COLREG targets (docs/colregs_control.md, *Left to the
    give-way vessel*)."""
    import navgame.models.game as game
    targets = [(12, 180, 5.0, 10), (20, 0, 1.8, 160)]
    left, astern = _left_and_astern(targets, [Encounter.HEAD_ON, Encounter.OVERTAKEN])
    decision = _decide(targets, "colregs", "G")
    assert decision.encounters.tolist() == [Encounter.HEAD_ON, Encounter.OVERTAKEN]
    assert not decision.rules_set_aside and decision.set_aside.tolist() == [False, True]
    assert _deg(decision) >= 30.0 - 1e-9
    assert astern[decision.strategy_index] < astern[0] and left[decision.strategy_index]
    original = game.left_to_give_way
    try:
        game.left_to_give_way = lambda situation, *a: np.zeros(
            (COLREGS.own_alterations.size, situation.target_count), dtype=bool)
        credit_only = _decide(targets, "colregs", "G")
    finally:
        game.left_to_give_way = original
    assert credit_only.rules_set_aside and _deg(credit_only) < 0.0


def test_avoidable_by_give_way_takes_one_own_velocity_per_target():
    """left_to_give_way asks for every (own strategy, target) pair in one call: per-target own
    velocities give what one call per own velocity gives."""
    from navgame.models.colregs_rules import avoidable_by_give_way
    from navgame.models.kinematics import velocity
    rng = np.random.default_rng(16)
    n = 40
    bearing, rng_m = rng.uniform(-math.pi, math.pi, n), nm_to_m(rng.uniform(0.8, 4.0, n))
    north, east = rng_m * np.cos(bearing), rng_m * np.sin(bearing)
    speed, course = knots_to_mps(rng.uniform(5, 22, n)), rng.uniform(0, 2 * math.pi, n)
    overtaken = rng.random(n) < 0.5
    own_vn, own_ve = velocity(knots_to_mps(rng.uniform(3, 15, n)), rng.uniform(0, 2 * math.pi, n))
    args = (COLREGS.target_alterations, COLREGS.target_speed_factors, nm_to_m(1.0), 120.0, RuleParameters())
    together = avoidable_by_give_way(north, east, (own_vn, own_ve), speed, course, overtaken, *args)
    one_by_one = [bool(avoidable_by_give_way(north[[k]], east[[k]], (float(own_vn[k]), float(own_ve[k])),
                                             speed[[k]], course[[k]], overtaken[[k]], *args)[0])
                  for k in range(n)]
    assert together.tolist() == one_by_one and 0 < together.sum() < n


def test_against_ships_that_close_fallback_b_takes_the_largest_dcpa_not_the_latest_conflict():
    """A pursuer renews its conflict every period, so postponing it (time-ordered's
    latest-conflict branch) gains nothing: with closing targets G's default fallback (b) is
    max-dcpa on the pursuit prediction. A fallback named explicitly is kept."""
    situation = _situation([(17, 157, 1.6, 55), (17, 351, 4.0, -96)])
    closing = np.ones(2, dtype=bool)

    def decided(**kw):
        params = ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs",
                                      reference_speed=OWN_SPEED, **kw)
        return decide(situation, params, closing=closing)
    default, largest, latest = decided(), decided(fallback="max-dcpa"), decided(fallback="latest-conflict")
    assert default.fallback_level == 2 and default.chosen_by == "max-dcpa"
    assert default.strategy_index == largest.strategy_index
    assert latest.chosen_by == "latest-conflict" and latest.strategy_index != default.strategy_index


def test_against_a_ship_seen_to_close_once_every_ship_on_its_course_is_kept_at_d_s_first():
    """A 20-kn ship 3 nm on the port bow, seen to close once, can force a close approach
    whatever the own ship does (fallback level 2 on the pursuit prediction); a ship 2.5 nm ahead
    keeps her course. Confirmed (a second manoeuvre, ``closing_confirmations``), max-dcpa over
    every target holds the pursuer's worst case at 0.78 nm and brings the ship ahead to 0.86 nm.
    A single closing manoeuvre may be a COLREG ship re-planning its give-way: the own ship first
    keeps D_s from every ship on its present course (the pursuer's too), and of those
    strategies takes the one the pursuer can be held farthest from, at the cost of her worst
    case. Both sides are asserted."""
    from navgame.models.game import _risk_matrix
    situation = _situation([(20, 170, 3.0, -60), (12, 140, 2.5, 0)])
    params = ControllerParameters(algorithm="G", strategies=COLREGS, rules="colregs",
                                  reference_speed=OWN_SPEED)
    course_keeping = _risk_matrix(situation, params).dcpa[:, :, COLREGS.course_keeping_index]
    closing = np.array([True, False])
    once = decide(situation, params, closing=closing, confirmed=np.array([False, False]))
    twice = decide(situation, params, closing=closing, confirmed=closing)
    assert once.fallback_level == 2 and twice.fallback_level == 2
    assert (course_keeping[once.strategy_index] >= nm_to_m(1.0)).all()   # every ship on its course
    assert course_keeping[twice.strategy_index, 1] < nm_to_m(0.9)        # the check can fail
    assert twice.predicted_dcpa[0] > once.predicted_dcpa[0]              # the pursuer's worst case
    assert decide(situation, params, closing=closing).strategy_index == once.strategy_index


def test_safe_first_in_a_duty_conflict_sets_aside_the_stand_on_rule_for_the_give_way_duty_only():
    """Three own strategies (-10, 0, +10 deg); a pursuer seen to close once (0) and a stand-on
    target in a duty conflict (1). On the pursuit prediction nothing is acceptable (fallback level
    2); on the ships' courses only +10 deg keeps D_s + margin from both, so safe-first takes it.
    It breaks "keep course and speed" towards 1, which the give-way duty sets aside (+10 deg
    complies once 1 is treated as released, Rule 17(c)): logged in ``set_aside``, not as Rule
    2(b)'s ``rules_set_aside``, as for the other orders of a duty conflict."""
    from navgame.models.colregs_rules import RuleConstraints
    from navgame.models.game import choose
    from navgame.models.risk import RiskMatrix

    def matrix(pursuer_dcpa):
        dcpa = np.array([pursuer_dcpa, [500.0, 800.0, 2000.0]]).T.reshape(3, 2, 1)
        return RiskMatrix(risk=np.zeros_like(dcpa), dcpa=dcpa, tcpa=np.full_like(dcpa, 600.0),
                          ranges=np.full(2, nm_to_m(3.0)), own_alterations=np.radians([-10.0, 0.0, 10.0]),
                          target_alterations=np.zeros(1), course_keeping_index=0)

    def constraints(stand_on_complies, conflict=None):
        return RuleConstraints(encounters=np.array([0, int(Encounter.CROSSING_STAND_ON)]),
                               released=np.array([True, conflict is None]),
                               row_complies=np.array([[True, ok] for ok in stand_on_complies]),
                               column_assumed=np.ones((2, 1), dtype=bool),
                               constrains=np.array([True, conflict is None]), held_row=1,
                               duty_conflict=conflict)
    released = constraints([False, True, True])                 # Rule 17(c): no port turn
    rules = constraints([False, True, False], conflict=released)  # keep course and speed
    params = ControllerParameters(algorithm="G", rules="colregs")
    decision = choose(matrix([300.0, 200.0, 100.0]), params, 1, rules,
                      keeping=matrix([1500.0, 1500.0, 2500.0]), pursuers=np.array([True, False]))
    assert decision.fallback_level == 2 and _deg(decision) == pytest.approx(10.0)
    assert decision.set_aside.tolist() == [False, True]
    assert not decision.rules_set_aside
    # the check can fail: without the conflict the same order sets the stand-on rule aside
    alone = replace(rules, duty_conflict=None, released=np.array([True, True]),
                    constrains=np.array([True, True]))
    decision = choose(matrix([300.0, 200.0, 100.0]), params, 1, alone,
                      keeping=matrix([1500.0, 1500.0, 2500.0]), pursuers=np.array([True, False]))
    assert _deg(decision) == pytest.approx(10.0) and decision.rules_set_aside


def test_rule_2b_departs_from_the_rules_only_for_a_real_gain_in_distance():
    """When no complying strategy is acceptable, the rule-breaking acceptable one is taken only
    if it raises the smallest course-keeping DCPA by ``departure_gain`` (0.1 nm) or more over
    the best complying one. Measured: a complying strategy a few metres short of the margin made
    ``multi_3_ho_cgw_otn`` seed 1 turn +50, -60, +40, -50 deg (0.831 nm); with the gain it holds
    +50 and passes at 1.069 nm."""
    near = [(12, 300, 3.16, -30), (15, 230, 1.71, 30)]    # port turn buys less than 0.1 nm
    departed = _decide(near, "colregs", "G", colregs=RuleParameters(departure_gain=0.0))
    assert departed.rules_set_aside and _deg(departed) < 0.0
    kept = _decide(near, "colregs", "G")
    assert not kept.rules_set_aside and not kept.set_aside.any() and _deg(kept) > 0.0
    assert kept.fallback_level == 2 and kept.chosen_by == "max-dcpa"
    gap = departed.predicted_dcpa.min() - kept.predicted_dcpa.min()
    assert 0.0 < gap < nm_to_m(0.1)
    far = [(12, 230, 1.67, 60)]                          # close on the starboard bow: port pays
    for gain_nm in (0.0, 0.1):
        decision = _decide(far, "colregs", "G", colregs=RuleParameters(departure_gain=nm_to_m(gain_nm)))
        assert decision.rules_set_aside and _deg(decision) < 0.0
    with pytest.raises(ValueError, match="departure_gain"):
        RuleParameters(departure_gain=-1.0)


def test_the_held_plans_hysteresis_keeps_the_route_deciding_which_targets_constrain():
    """horizon_scope = "target": a target the route meets within the horizon constrains every
    strategy, however late that strategy meets it. A plan in force that only postpones the
    approach (DCPA 500 m, 25 min ahead; the route meets it in 10 min) stays unacceptable
    under the hysteresis: judged on its own row alone it escaped the horizon."""
    from navgame.models.game import _plan_kept_acceptable
    from navgame.models.risk import RiskMatrix
    dcpa = np.array([0.0, 500.0]).reshape(2, 1, 1)
    matrix = RiskMatrix(risk=np.zeros_like(dcpa), dcpa=dcpa, tcpa=np.array([600.0, 1500.0]).reshape(2, 1, 1),
                        ranges=np.array([nm_to_m(3.0)]), own_alterations=np.radians([0.0, 60.0]),
                        target_alterations=np.zeros(1), course_keeping_index=0)
    params = ControllerParameters(algorithm="NG", rules="colregs", decision_horizon=1200.0,
                                  safe_distance_margin=nm_to_m(0.05))
    none = np.zeros(2, dtype=bool)
    keeping, every = _plan_kept_acceptable(matrix, params, 1, none, none)
    assert not keeping[1] and not every[1]
    # and the same plan 1 m short of D_s + margin, inside the hysteresis, is kept
    matrix.dcpa[1] = nm_to_m(1.05) - 1.0
    keeping, every = _plan_kept_acceptable(matrix, params, 1, none, none)
    assert keeping[1] and every[1]
