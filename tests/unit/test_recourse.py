"""A way out (navgame.models.recourse): the count of target manoeuvres an own strategy could not
answer, checked against a sampled simulation of the same legs, and G's use of it at level 0
(each check made to come out both ways)."""
import math
from dataclasses import replace

import numpy as np
import pytest

from navgame.models.game import ControllerParameters, decide
from navgame.models.kinematics import velocity
from navgame.models.recourse import unanswerable_manoeuvres
from navgame.models.risk import TrackedSituation
from navgame.models.strategies import StrategySet, strategy_set
from navgame.models.units import knots_to_mps, nm_to_m

U = knots_to_mps(12.0)
DS = nm_to_m(1.0)
HORIZON = 1200.0
RATE = 0.0123


def _ship(range_nm, bearing_deg, course_deg, speed_kn):
    """Own ship at the origin heading north at 12 kn, one target at range/bearing."""
    b = math.radians(bearing_deg)
    r = nm_to_m(range_nm)
    return TrackedSituation(0.0, 0.0, U, 0.0, [r * math.cos(b)], [r * math.sin(b)],
                            [knots_to_mps(speed_kn)], [math.radians(course_deg)])


def _sampled_min(p_n, p_e, legs, dt=1.0):
    """Smallest distance of a relative motion given as legs [(duration, v_n, v_e)], the last
    one run for 3 h: sampled every dt (the closed form's independent check)."""
    best = math.hypot(p_n, p_e)
    for duration, v_n, v_e in legs:
        steps = int(round(duration / dt))
        t = np.arange(1, steps + 1) * dt
        if steps:
            best = min(best, float(np.min(np.hypot(p_n + v_n * t, p_e + v_e * t))))
        p_n, p_e = p_n + v_n * duration, p_e + v_e * duration
    return best, p_n, p_e


def _sampled_count(situation, strategies, row, reaction, scope):
    """The module docstring's test for one own strategy, by sampling (one target, no others)."""
    speeds = U * strategies.own_speed_factors
    own_n, own_e = velocity(speeds, strategies.own_alterations)
    rel_n = situation.target_north[0] - situation.own_north
    rel_e = situation.target_east[0] - situation.own_east
    if math.hypot(rel_n, rel_e) > scope:
        return 0
    missed = 0
    for alteration, factor in zip(strategies.target_alterations, strategies.target_speed_factors):
        t_n, t_e = velocity(situation.target_speed[0] * factor, situation.target_course[0] + alteration)
        first, _, _ = _sampled_min(rel_n, rel_e, [(reaction, t_n - own_n[row], t_e - own_e[row])])
        early = min(abs(speeds[row] - U) / (2 * RATE), reaction)
        at_n = U * early + own_n[row] * (reaction - early)          # own course north: v_now = (U, 0)
        at_e = own_e[row] * (reaction - early)
        p_n, p_e = rel_n + t_n * reaction - at_n, rel_e + t_e * reaction - at_e
        answered = False
        for answer in range(strategies.own_count):
            delay = abs(speeds[answer] - speeds[row]) / (2 * RATE)
            legs = [(delay, t_n - own_n[row], t_e - own_e[row]),
                    (HORIZON, t_n - own_n[answer], t_e - own_e[answer])]
            d, _, _ = _sampled_min(p_n, p_e, legs)
            if d >= DS - 2.0:               # the sampling's resolution (1 s at ~10 m/s)
                answered = True
                break
        missed += not (first >= DS and answered)
    return missed


SMALL = StrategySet.from_degrees(60.0, 30.0, 60.0, 60.0, "small", own_port_max_deg=60.0,
                                 own_min_speed=0.0, own_speed_step=0.5,
                                 target_min_speed=1.0, target_speed_step=1.0)


# the last one comes inside D_s within the first leg for some of her strategies, and holding the
# candidate opens the range again afterwards: only the first leg's test makes those unanswerable
@pytest.mark.parametrize("geometry", [(2.3, 6.0, 237.4, 8.7), (1.6, 40.0, 260.0, 10.0),
                                      (3.0, -30.0, 120.0, 12.0), (1.1, 60.0, 250.0, 12.0)])
def test_the_count_agrees_with_a_sampled_simulation_of_the_legs(geometry):
    situation = _ship(*geometry)
    rows = np.arange(SMALL.own_count)
    counts = unanswerable_manoeuvres(situation, SMALL, 0.0, U, rows, DS, 1e9, 180.0, nm_to_m(6.0), RATE)
    sampled = [_sampled_count(situation, SMALL, row, 180.0, nm_to_m(6.0)) for row in rows]
    assert counts.tolist() == sampled
    assert counts.max() > 0                 # the geometries are chosen so that some cannot answer


def test_a_target_beyond_the_scope_range_counts_for_nothing():
    situation = _ship(2.3, 6.0, 237.4, 8.7)
    rows = np.arange(SMALL.own_count)
    assert unanswerable_manoeuvres(situation, SMALL, 0.0, U, rows, DS, HORIZON, 180.0, nm_to_m(6.0)).any()
    assert not unanswerable_manoeuvres(situation, SMALL, 0.0, U, rows, DS, HORIZON, 180.0,
                                       nm_to_m(2.0)).any()


def test_g_takes_the_cheapest_candidate_that_leaves_a_way_out():
    # a ship 2.3 nm fine on the starboard bow crossing to port: 30 deg to starboard keeps
    # D_s + margin from her as she is, but a turn of hers onto the own ship then cannot be
    # answered; 60 deg leaves an answer to every one of her strategies
    situation = _ship(2.3, 6.0, 237.4, 8.7)
    params = ControllerParameters(algorithm="G", rules="colregs", strategies=strategy_set("colregs"),
                                  reference_speed=U, safe_distance_margin=nm_to_m(0.05))
    off = replace(params, recourse_reaction=0.0)
    cheapest = decide(situation, off)
    chosen = decide(situation, params)
    assert cheapest.fallback_level == chosen.fallback_level == 0
    assert math.degrees(cheapest.course_alteration) == pytest.approx(30.0)
    assert math.degrees(chosen.course_alteration) == pytest.approx(60.0)
    s = params.strategies
    counts = unanswerable_manoeuvres(situation, s, 0.0, U, np.array([cheapest.strategy_index,
                                                                     chosen.strategy_index]),
                                     DS, params.decision_horizon, params.recourse_reaction,
                                     params.recourse_range, params.speed_change_rate)
    assert counts[0] > 0 and counts[1] == 0
    assert chosen.chosen_by == "way-out"
    # NG plays no target strategy: it keeps the cheapest
    ng = decide(situation, replace(params, algorithm="NG"))
    assert math.degrees(ng.course_alteration) == pytest.approx(30.0)
    # within a band too narrow for the 60-deg answer, G takes the best answer in it (40 deg
    # leaves fewer than 30); with no band, the cheapest
    narrow = decide(situation, replace(params, recourse_band=math.radians(20.0)))
    assert math.degrees(narrow.course_alteration) == pytest.approx(40.0)
    assert decide(situation, replace(params, recourse_band=0.0)).strategy_index == cheapest.strategy_index


def test_the_parameters_are_checked():
    for name, value in (("recourse_reaction", -1.0), ("recourse_range", float("nan")),
                        ("recourse_band", -0.1)):
        with pytest.raises(ValueError, match=name):
            ControllerParameters(**{name: value})
