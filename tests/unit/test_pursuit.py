"""A target that replies at every period (navgame.models.pursuit) and the closing manoeuvres
that make the controller assume one (navgame.models.colregs_rules.closing_manoeuvres,
GameController's memory): each check is made to come out both ways."""
import math

import numpy as np
import pytest

from navgame.models.behaviour import BehaviourParameters, ShipKinematics, risk_maximising_alteration
from navgame.models.colregs_rules import RuleParameters, closing_manoeuvres
from navgame.models.game import ControllerParameters, GameController, decide, max_dcpa_strategy, pursued
from navgame.models.kinematics import cpa, velocity
from navgame.models.pursuit import pursuit_approach
from navgame.models.risk import RiskMatrix, RiskWeights, TrackedSituation, collision_risk, risk_matrix
from navgame.models.strategies import strategy_set
from navgame.models.units import knots_to_mps, nm_to_m

V = knots_to_mps(12.0)
DS, TS = nm_to_m(1.0), 360.0
ALTERATIONS = np.radians(np.arange(-60.0, 61.0, 5.0))


def _adversary_distance(rel_north, rel_east, own_course, target_speed, route, horizon, dt=10.0):
    """The benchmark's adversarial TargetBehaviour, stepped by hand against an own ship holding
    ``own_course`` (straight lines, no ship dynamics): the smallest distance sampled every dt."""
    params = BehaviourParameters(behaviour="adversarial", reference_course=route,
                                 safe_distance=DS, safe_time=TS)
    on = oe = 0.0
    tn, te = rel_north, rel_east
    ovn, ove = velocity(V, own_course)
    best, alteration = math.hypot(tn, te), 0.0
    for step in range(int(round(horizon / dt))):
        if step % int(round(60.0 / dt)) == 0:
            alteration = risk_maximising_alteration(ShipKinematics(tn, te, 0.0, target_speed),
                                                    ShipKinematics(on, oe, own_course, V), params)
        tvn, tve = velocity(target_speed, route + alteration)
        on, oe, tn, te = on + ovn * dt, oe + ove * dt, tn + tvn * dt, te + tve * dt
        best = min(best, math.hypot(tn - on, te - oe))
    return best


@pytest.mark.parametrize("geometry", [(2000.0, 5000.0, 270.0, 12.0), (-3704.0, 300.0, 0.0, 18.0),
                                      (9000.0, -1500.0, 160.0, 15.0)])
def test_the_prediction_is_what_the_benchmark_adversary_does(geometry):
    """Against an own ship that holds each strategy, pursuit_approach predicts the distance the
    benchmark's adversarial target reaches (same objective, eq. 6, every 60 s about its route)."""
    north, east, route_deg, speed_kn = geometry
    courses = np.radians([0.0, 30.0, -30.0, 60.0, -60.0])
    predicted, _ = pursuit_approach(north, east, (V, 0.0), velocity(V, courses), np.zeros(courses.size),
                                    knots_to_mps(speed_kn), math.radians(route_deg), ALTERATIONS,
                                    3600.0, 60.0, DS, TS)
    simulated = [_adversary_distance(north, east, c, knots_to_mps(speed_kn), math.radians(route_deg), 3600.0)
                 for c in courses]
    np.testing.assert_allclose(predicted, simulated, rtol=0, atol=1e-6)


def test_a_target_with_no_alternative_keeps_its_course():
    """With the course-keeping strategy only, the forced distance is the CPA of course keeping
    (sampled every 10 s: at most a few metres above it), and it can be far from what a pursuer
    with the whole set forces."""
    courses = np.radians([0.0, 60.0, -60.0])
    args = (2000.0, 5000.0, (V, 0.0), velocity(V, courses), np.zeros(3), V, math.radians(270.0))
    kept, _ = pursuit_approach(*args, np.zeros(1), 3600.0, 60.0, DS, TS)
    dcpa, _ = cpa(0.0, 0.0, V, courses, 2000.0, 5000.0, V, math.radians(270.0))
    assert np.all(kept >= dcpa - 1e-6) and np.all(kept <= dcpa + 5.0)
    pursued, _ = pursuit_approach(*args, ALTERATIONS, 3600.0, 60.0, DS, TS)
    assert pursued[1] < 0.1 * dcpa[1]                    # 60 deg to starboard: run down


def test_the_own_ships_lag_counts():
    """The own ship sails its present velocity for its lag before the strategy: a late turn
    towards the pursuer's side is predicted worse than an early one."""
    courses = np.radians([60.0])
    args = (2000.0, 5000.0, (V, 0.0), velocity(V, courses))
    early, _ = pursuit_approach(*args, np.zeros(1), V, math.radians(270.0), ALTERATIONS, 3600.0, 60.0, DS, TS)
    late, _ = pursuit_approach(*args, np.array([600.0]), V, math.radians(270.0), ALTERATIONS, 3600.0, 60.0,
                               DS, TS)
    assert early[0] != late[0]


def _situation(course_deg, north=nm_to_m(3.0), east=nm_to_m(3.0), speed_kn=12.0):
    return TrackedSituation(0.0, 0.0, V, 0.0, [north], [east], [knots_to_mps(speed_kn)],
                            [math.radians(course_deg)])


def _closing(previous_deg, now_deg, observed=True, threshold_deg=10.0):
    rules = RuleParameters(closing_alteration=math.radians(threshold_deg))
    return bool(closing_manoeuvres(np.radians([previous_deg]), np.array([observed]), _situation(now_deg),
                                   DS, TS, RiskWeights(), rules)[0])


def test_a_turn_towards_the_own_ship_is_closing_and_a_turn_away_is_not():
    """A ship 3 nm on the starboard bow heading 300 deg (passing ahead) turns to 225 deg, onto
    the own ship: closing. The reverse turn, away: not."""
    assert _closing(300.0, 225.0)
    assert not _closing(225.0, 300.0)


def test_a_turn_onto_a_course_that_stops_the_approach_is_not_closing():
    """Eq. (6) squares the TCPA, so a turn that ends the approach can raise the risk. A 14-kn
    ship 1.5 nm on the starboard quarter, closing on 340 deg (DCPA 0.16 nm in 18 min), comes
    round to 005 deg: it no longer closes (TCPA <= 0) and the risk rises (0.46 -> 0.71). Not
    closing. Measured: this flagged a COLREG overtaker that followed the own ship's give-way
    turn (``multi_5_mixed`` seed 1), and G, playing it as a pursuer, turned to port."""
    north, east, speed = nm_to_m(-0.5), nm_to_m(1.4), knots_to_mps(14.0)
    situation = TrackedSituation(0.0, 0.0, V, 0.0, [north], [east], [speed], [math.radians(5.0)])
    risks = []
    for course in (5.0, 340.0):
        dcpa, tcpa = cpa(0.0, 0.0, V, 0.0, north, east, speed, math.radians(course))
        risks.append(float(collision_risk(dcpa, tcpa, situation.ranges, DS, TS, RiskWeights())[0]))
        assert bool(tcpa > 0.0) is (course == 340.0)
    assert risks[0] > risks[1]                      # what the risk test alone flagged

    def flagged(previous_deg, now):
        return bool(closing_manoeuvres(np.radians([previous_deg]), np.array([True]), now, DS, TS,
                                       RiskWeights(), RuleParameters())[0])
    assert not flagged(340.0, situation)
    towards = TrackedSituation(0.0, 0.0, V, 0.0, [north], [east], [speed], [math.radians(330.0)])
    assert flagged(350.0, towards)                  # the check can fail: 350 -> 330 deg closes


def test_a_manoeuvre_is_judged_against_the_own_motion_the_target_saw():
    """An 18-kn ship 2.5 nm on the starboard beam, on a collision course (300 deg, DCPA 0.02 nm)
    with the own ship steering 000, turns to 330 deg: DCPA 1.39 nm, a turn away from the motion
    it saw. Meanwhile the own ship came round to 320 deg; against that new motion the same turn
    reads as closing. Judged against the own motion at the previous decision it is not; the
    reverse turn, onto the old motion, is closing either way."""
    north, east, speed = nm_to_m(0.5), nm_to_m(2.5), knots_to_mps(18.0)
    then = (0.0, V)

    def flagged(previous_deg, now_deg, own_motion_then):
        situation = TrackedSituation(0.0, 0.0, V, math.radians(320.0), [north], [east], [speed],
                                     [math.radians(now_deg)])
        return bool(closing_manoeuvres(np.radians([previous_deg]), np.array([True]), situation, DS,
                                       TS, RiskWeights(), RuleParameters(), own_motion_then)[0])
    assert flagged(300.0, 330.0, None)              # the present motion's reading
    assert not flagged(300.0, 330.0, then)
    assert flagged(330.0, 300.0, then)              # the check can fail: a turn onto it closes


def test_the_controller_remembers_its_own_motion_for_the_next_closing_test():
    ctrl = GameController(ControllerParameters(rules="colregs", decision_period=60.0))
    situation = TrackedSituation(0.0, 0.0, V, math.radians(15.0), [nm_to_m(3.0)], [nm_to_m(3.0)],
                                 [V], [math.radians(225.0)])
    assert ctrl.own_motion is None
    ctrl.update(0.0, situation)
    assert ctrl.own_motion == pytest.approx((math.radians(15.0), V))


def _one_target_matrix(dcpa_m):
    """Three own strategies (-10, 0, +10 deg) against one target, course keeping only, every
    approach 10 min ahead."""
    dcpa = np.asarray(dcpa_m, float).reshape(3, 1, 1)
    return RiskMatrix(risk=np.zeros_like(dcpa), dcpa=dcpa, tcpa=np.full_like(dcpa, 600.0),
                      ranges=np.array([nm_to_m(3.0)]), own_alterations=np.radians([-10.0, 0.0, 10.0]),
                      target_alterations=np.zeros(1), course_keeping_index=0)


def test_max_dcpa_breaks_near_ties_of_the_pursuit_by_the_course_the_ship_is_on():
    """Against a pursuer every strategy predicts a close approach (200, 150, 60 m): the pursuit
    ranks them by metres. Of those within the tolerance of the best, the one safest if the ship
    just holds its course (1500 m) is taken; outside the tolerance the pursuit decides."""
    pursuit, keeping = _one_target_matrix([200.0, 150.0, 60.0]), _one_target_matrix([300.0, 1500.0, 900.0])
    horizon = 1200.0
    assert max_dcpa_strategy(pursuit, horizon) == 0
    assert max_dcpa_strategy(pursuit, horizon, keeping=keeping, tolerance=nm_to_m(0.1)) == 1
    assert max_dcpa_strategy(pursuit, horizon, keeping=keeping, tolerance=60.0) == 1
    assert max_dcpa_strategy(pursuit, horizon, keeping=keeping, tolerance=10.0) == 0


def test_a_ship_not_under_way_has_no_course_to_change():
    """A stationary object's course estimate is noise: a 75 deg jump of it is not closing."""
    rules = RuleParameters()
    for speed_kn, flagged in ((0.3, False), (12.0, True)):
        situation = _situation(225.0, speed_kn=speed_kn)
        assert bool(closing_manoeuvres(np.radians([300.0]), np.array([True]), situation, DS, TS,
                                       RiskWeights(), rules)[0]) is flagged


def test_closing_needs_a_large_settled_change_and_can_be_turned_off():
    assert not _closing(230.0, 225.0)                    # 5 deg: within the tracker's noise
    assert not _closing(300.0, 225.0, observed=False)    # course estimate not settled yet
    assert not _closing(300.0, 225.0, threshold_deg=0.0)  # off
    assert _closing(300.0, 225.0, threshold_deg=60.0)
    assert not _closing(300.0, 225.0, threshold_deg=80.0)


def test_the_controller_remembers_a_closing_target():
    """A ship that keeps course is never flagged; one that turns onto the own ship is flagged
    at the first decision that sees the turn (its course seen at two decisions before), and
    stays flagged while it is tracked; a target no longer tracked is forgotten. The article's
    reading keeps no such memory."""
    def run(courses, ids=None):
        controller = GameController(ControllerParameters(algorithm="G", rules="colregs",
                                                         strategies=strategy_set("colregs"),
                                                         reference_speed=V))
        flags = []
        for n, course in enumerate(courses):
            situation = _situation(course)
            if ids is not None:
                situation = TrackedSituation(0.0, 0.0, V, 0.0, situation.target_north, situation.target_east,
                                             situation.target_speed, situation.target_course, [ids[n]])
            flags.append(bool(controller.update(60.0 * n, situation).closing[0]))
        return flags

    assert run([300.0] * 6) == [False] * 6
    assert run([300.0, 300.0, 300.0, 225.0, 225.0, 300.0]) == [False, False, False, True, True, True]
    assert run([300.0, 300.0, 225.0]) == [False, False, True]
    assert run([300.0, 225.0]) == [False, False]                # course not settled at the turn
    # slot 2 is a new target: its first course is not a turn of slot 1's
    assert run([300.0, 300.0, 300.0, 225.0], ids=[1, 1, 1, 2]) == [False] * 4


def _article_closing_flags(courses, **params):
    controller = GameController(ControllerParameters(**params))
    return [controller.update(60.0 * n, _situation(course)).closing.tolist()
            for n, course in enumerate(courses)]


def test_the_articles_g_takes_a_ship_for_a_pursuer_only_after_its_second_closing_manoeuvre():
    """rules = "article": one turn onto the own ship (300 -> 225 deg) is not enough (a COLREG
    ship returning to its route after giving way makes one); after it turns away and onto the
    own ship again it is a pursuer for as long as it is tracked. ``closing_confirmations`` sets
    the count; 0 (the article read literally) and NG keep no such memory."""
    turns = [300.0, 300.0, 300.0, 225.0, 300.0, 225.0, 300.0]
    assert _article_closing_flags(turns) == [[False]] * 5 + [[True]] * 2
    assert _article_closing_flags(turns, closing_confirmations=1) == [[False]] * 3 + [[True]] * 4
    assert _article_closing_flags([300.0] * 7) == [[False]] * 7
    assert _article_closing_flags(turns, closing_confirmations=0) == [[]] * 7
    assert _article_closing_flags(turns, algorithm="NG") == [[]] * 7
    with pytest.raises(ValueError, match="closing_confirmations"):
        ControllerParameters(closing_confirmations=6)


def test_the_articles_g_turns_away_from_a_pursuer_far_enough_that_re_aiming_cannot_catch_it():
    """A 12-kn ship 6 nm dead ahead on the reciprocal course (head-on, set E). Keeping course
    no own alteration is safe against all its manoeuvres, and G's robust hedge turns 25 deg.
    Taken for a pursuer, G plays against its reply every period: 55 deg, and that row is
    acceptable against the pursuit (fallback level 0)."""
    situation = TrackedSituation(0.0, 0.0, V, 0.0, [nm_to_m(6.0)], [0.0], [V], [math.pi])
    params = ControllerParameters(algorithm="G", safe_distance_margin=nm_to_m(0.05))
    plain, pursuer = (decide(situation, params, closing=np.array([flag]), route_courses=np.array([math.pi]))
                      for flag in (False, True))
    assert (round(math.degrees(plain.course_alteration)), plain.fallback_level) == (25, 1)
    assert (round(math.degrees(pursuer.course_alteration)), pursuer.fallback_level) == (55, 0)
    assert pursuer.closing.tolist() == [True] and plain.closing.tolist() == [False]


def _crossing_stand_on(algorithm, closing):
    """A 12 kn ship 4 nm on the port bow on a collision course (crossing, own ship stands on)."""
    params = ControllerParameters(algorithm=algorithm, rules="colregs", strategies=strategy_set("colregs"),
                                  reference_speed=V)
    bearing = math.radians(-45.0)
    situation = TrackedSituation(0.0, 0.0, V, 0.0, [nm_to_m(4.0) * math.cos(bearing)],
                                 [nm_to_m(4.0) * math.sin(bearing)], [V], [math.radians(90.0)])
    return decide(situation, params, closing=np.array([closing]), route_courses=np.array([math.radians(90.0)]))


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_a_closing_give_way_ship_releases_the_stand_on_own_ship(algorithm):
    """Rule 17(a)(ii): held to its course and speed while the give-way ship may still act,
    released as soon as that ship is seen to close instead."""
    waiting, closing = _crossing_stand_on(algorithm, False), _crossing_stand_on(algorithm, True)
    assert waiting.encounters[0] == 3 and not waiting.released[0]
    assert closing.released[0]


def test_a_closing_ships_strategies_become_the_worse_of_holding_and_replying():
    """pursued(): for the closing target every column holds the smaller of its course-keeping
    CPA and the distance it can force by replying every period; the other target is untouched."""
    strategies = strategy_set("colregs")
    params = ControllerParameters(rules="colregs", strategies=strategies, reference_speed=V)
    situation = TrackedSituation(0.0, 0.0, V, 0.0, [nm_to_m(4.0) * math.cos(math.radians(-45.0)), nm_to_m(6.0)],
                                 [nm_to_m(4.0) * math.sin(math.radians(-45.0)), 0.0], [V, V],
                                 [math.radians(90.0), math.pi])
    plain = risk_matrix(situation, strategies, 0.0, DS, TS, reference_speed=V)
    chased = pursued(plain, situation, params, np.array([0]), np.array([math.radians(90.0)]))
    keeping = plain.dcpa[:, 0, strategies.course_keeping_index]
    np.testing.assert_array_equal(chased.dcpa[:, 1, :], plain.dcpa[:, 1, :])
    column = chased.dcpa[:, 0, :]
    assert np.all(column == column[:, :1]) and np.all(column[:, 0] <= keeping)
    assert np.any(column[:, 0] < keeping - 100.0)          # the replies close some strategies in
    assert np.any(column[:, 0] == keeping)                 # and holding is worse for others


@pytest.mark.parametrize("algorithm, changed", [("G", True), ("NG", False)])
def test_only_g_plays_against_a_closing_ships_replies(algorithm, changed, monkeypatch):
    import navgame.models.game as game
    calls = []
    real = game.pursued
    monkeypatch.setattr(game, "pursued", lambda *a: calls.append(a) or real(*a))
    _crossing_stand_on(algorithm, True)
    assert bool(calls) == changed
