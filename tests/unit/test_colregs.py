"""COLREG encounter classification (Rules 13-15), the give-way alteration (Rules 8, 16) and the
assessment of recorded runs, on hand-checked geometries, from both vessels' points of view."""
import math

import numpy as np
import pytest

from navgame.models.colregs import (Encounter, classify_encounter, classify_encounters,
                                    give_way_alteration, gives_way, stands_on)
from navgame.models.compliance import ColregAssessment, assess_colregs, path_length, time_lost
from navgame.models.kinematics import cpa
from navgame.models.units import knots_to_mps, nm_to_m

NM = nm_to_m(1.0)
KN = knots_to_mps(1.0)
DS = nm_to_m(1.0)
MIRROR = {Encounter.NONE: Encounter.NONE, Encounter.HEAD_ON: Encounter.HEAD_ON,
          Encounter.CROSSING_GIVE_WAY: Encounter.CROSSING_STAND_ON,
          Encounter.CROSSING_STAND_ON: Encounter.CROSSING_GIVE_WAY,
          Encounter.OVERTAKING: Encounter.OVERTAKEN, Encounter.OVERTAKEN: Encounter.OVERTAKING}


def ship(north_nm, east_nm, course_deg, speed_kn):
    """(north m, east m, course rad, speed m/s) from navigator's units."""
    return north_nm * NM, east_nm * NM, math.radians(course_deg), speed_kn * KN


def at_bearing(range_nm, bearing_deg, course_deg, speed_kn):
    """A ship at ``range_nm`` on true ``bearing_deg`` from the origin."""
    b = math.radians(bearing_deg)
    return ship(range_nm * math.cos(b), range_nm * math.sin(b), course_deg, speed_kn)


def both_views(a, b, **kw):
    """The encounter seen from a (toward b) and from b (toward a)."""
    return classify_encounter(*a, *b, **kw), classify_encounter(*b, *a, **kw)


OWN = ship(0, 0, 0, 10)             # own ship at the origin steering north at 10 kn


# -- classification: hand-checked geometries, both viewpoints ----------------------------------
def test_head_on_both_ways():
    # 6 nm dead ahead on the reciprocal course: each sees the other at 0 deg
    assert both_views(OWN, ship(6, 0, 180, 10)) == (Encounter.HEAD_ON, Encounter.HEAD_ON)
    # 0.1 nm offset: beta = alpha = atan(0.1/6) = 0.95 deg, courses exactly reciprocal
    assert both_views(OWN, ship(6, 0.1, 180, 12)) == (Encounter.HEAD_ON, Encounter.HEAD_ON)
    # nearly reciprocal: other at 3 deg, course 182 deg -> alpha = 183 - 182 = 1 deg, error 2 deg
    assert both_views(OWN, at_bearing(6, 3, 182, 10)) == (Encounter.HEAD_ON, Encounter.HEAD_ON)


def test_crossing_give_way_and_stand_on_are_mirrors():
    # target 4 nm N, 4 nm E steering west: collision course, beta = +45 deg, alpha = -45 deg
    target = ship(4, 4, 270, 10)
    assert both_views(OWN, target) == (Encounter.CROSSING_GIVE_WAY, Encounter.CROSSING_STAND_ON)
    # mirror image: target on the port bow steering east -> I stand on, it gives way
    target = ship(4, -4, 90, 10)
    assert both_views(OWN, target) == (Encounter.CROSSING_STAND_ON, Encounter.CROSSING_GIVE_WAY)
    # target on the starboard beam (beta = 90 deg) steering north-west, closing
    target = ship(0, 3, 315, 10)
    assert both_views(OWN, target) == (Encounter.CROSSING_GIVE_WAY, Encounter.CROSSING_STAND_ON)


def test_crossing_target_dead_ahead_not_head_on():
    # target dead ahead (beta = 0) crossing to the east: it sees me at alpha = 180 - 90 = +90 deg
    # (on its starboard side), so it gives way and I stand on (Rule 15)
    assert both_views(OWN, ship(3, 0, 90, 5)) == (Encounter.CROSSING_STAND_ON,
                                                  Encounter.CROSSING_GIVE_WAY)


def test_overtaking_and_overtaken():
    # own 12 kn comes up on a 6 kn ship 2 nm ahead, 0.5 nm to starboard: alpha = 194 - 360 = -166
    own, slow = ship(0, 0, 0, 12), ship(2, 0.5, 0, 6)
    assert both_views(own, slow) == (Encounter.OVERTAKING, Encounter.OVERTAKEN)
    # a faster ship from right astern
    assert both_views(OWN, ship(-2, 0, 0, 15)) == (Encounter.OVERTAKEN, Encounter.OVERTAKING)
    # overtaking on a converging course from the other's starboard quarter (30 deg off)
    assert both_views(OWN, at_bearing(2, 150, 330, 20)) == (Encounter.OVERTAKEN,
                                                            Encounter.OVERTAKING)


def test_receding_or_steady_range_is_none():
    # the target astern, slower, dropping back; a crossing ship that has already passed astern
    assert both_views(OWN, ship(-2, 0, 0, 5)) == (Encounter.NONE, Encounter.NONE)
    assert both_views(OWN, ship(-1, -1, 270, 10)) == (Encounter.NONE, Encounter.NONE)
    # same course and speed: the range never changes (TCPA = 0)
    assert both_views(OWN, ship(1, 1, 0, 10)) == (Encounter.NONE, Encounter.NONE)
    # head-on geometry but opening (both steering away from each other)
    assert both_views(ship(0, 0, 180, 10), ship(6, 0, 0, 10)) == (Encounter.NONE, Encounter.NONE)


def test_exactly_reciprocal_side_by_side_is_head_on_by_rule_14c():
    # parallel reciprocal tracks 1.5 nm apart seen at 20 deg: the tracks never cross, so no
    # crossing role exists; Rule 14(c): in doubt, head-on (both alter to starboard)
    assert both_views(OWN, at_bearing(4, 20, 180, 10)) == (Encounter.HEAD_ON, Encounter.HEAD_ON)
    # a 0.9 nm offset, the reviewer's case: head-on at 8, 5 and 3 nm
    for distance in (8.0, 5.0, 3.0):
        bearing = math.degrees(math.asin(0.9 / distance))
        assert both_views(OWN, at_bearing(distance, bearing, 180, 12)) == (Encounter.HEAD_ON,
                                                                           Encounter.HEAD_ON)


# -- boundaries -------------------------------------------------------------------------------
@pytest.mark.parametrize("angle, expected", [(112.4, Encounter.CROSSING_STAND_ON),
                                             (112.6, Encounter.OVERTAKING)])
def test_boundary_of_the_stern_sector(angle, expected):
    # other at the origin, north at 5 kn; I come up at 15 kn from `angle` deg on its starboard
    # side: more than 112.5 deg (22.5 deg abaft the beam) is overtaking (Rule 13(b)); forward
    # of it I see the other on my port bow -> crossing, I stand on
    other = ship(0, 0, 0, 5)
    me = at_bearing(2, angle, 0, 15)
    assert classify_encounter(*me, *other) is expected
    assert classify_encounter(*other, *me) is MIRROR[expected]


@pytest.mark.parametrize("angle, expected", [(247.6, Encounter.CROSSING_GIVE_WAY),
                                             (247.4, Encounter.OVERTAKING)])
def test_boundary_of_the_stern_sector_port_side(angle, expected):
    # from the other's port quarter: 360 - 247.6 = 112.4 deg forward of the limit -> I have the
    # other on my starboard side and give way; 112.6 deg -> overtaking
    other = ship(0, 0, 0, 5)
    me = at_bearing(2, angle, 0, 15)
    assert classify_encounter(*me, *other) is expected
    assert classify_encounter(*other, *me) is MIRROR[expected]


def test_overtaking_sector_parameter():
    other, me = ship(0, 0, 0, 5), at_bearing(2, 130, 0, 15)     # 130 deg from its heading
    assert classify_encounter(*me, *other) is Encounter.OVERTAKING
    assert classify_encounter(*me, *other,
                              overtaking_sector=math.radians(45.0)) is Encounter.CROSSING_STAND_ON


def test_boundary_of_the_head_on_sector_bearing():
    # other on bearing b on a course of 185 deg: alpha = b + 180 - 185, course error |b - 5|
    assert both_views(OWN, at_bearing(6, 5.9, 185, 10)) == (Encounter.HEAD_ON, Encounter.HEAD_ON)
    # 6.1 deg: outside the head-on sector; beta = 6.1 > alpha = 1.1 -> I give way
    assert both_views(OWN, at_bearing(6, 6.1, 185, 10)) == (Encounter.CROSSING_GIVE_WAY,
                                                            Encounter.CROSSING_STAND_ON)


def test_boundary_of_the_head_on_sector_courses():
    # dead ahead, course 180 + c: alpha = -c, reciprocity error c
    assert both_views(OWN, ship(6, 0, 185.9, 10)) == (Encounter.HEAD_ON, Encounter.HEAD_ON)
    assert both_views(OWN, ship(6, 0, 186.1, 10)) == (Encounter.CROSSING_GIVE_WAY,
                                                      Encounter.CROSSING_STAND_ON)
    assert both_views(OWN, ship(6, 0, 173.9, 10)) == (Encounter.CROSSING_STAND_ON,
                                                      Encounter.CROSSING_GIVE_WAY)
    # a wider sector makes it head-on again
    wide = {"head_on_sector": math.radians(10.0)}
    assert both_views(OWN, ship(6, 0, 186.1, 10), **wide) == (Encounter.HEAD_ON, Encounter.HEAD_ON)


def test_course_wrap_through_north():
    # own 359 deg, target dead ahead on 179 deg: still head-on
    own = ship(0, 0, 359, 10)
    assert both_views(own, at_bearing(6, 359, 179, 10)) == (Encounter.HEAD_ON, Encounter.HEAD_ON)
    own = ship(0, 0, 359.0 + 360.0, 10)         # courses need not be wrapped
    assert classify_encounter(*own, *at_bearing(6, 359, -181, 10)) is Encounter.HEAD_ON


def test_invalid_sectors_raise():
    with pytest.raises(ValueError, match="head_on_sector"):
        classify_encounter(*OWN, *ship(6, 0, 180, 10), head_on_sector=-0.1)
    with pytest.raises(ValueError, match="overtaking_sector"):
        classify_encounter(*OWN, *ship(6, 0, 180, 10), overtaking_sector=2.0)


# -- vectorised variant, symmetry on random cases ----------------------------------------------
def _random_pairs(n, seed):
    rng = np.random.default_rng(seed)
    a = (rng.uniform(-8, 8, n) * NM, rng.uniform(-8, 8, n) * NM, rng.uniform(-4, 8, n),
         rng.uniform(0, 20, n) * KN)
    b = (rng.uniform(-8, 8, n) * NM, rng.uniform(-8, 8, n) * NM, rng.uniform(-4, 8, n),
         rng.uniform(0, 20, n) * KN)
    return a, b


def test_vectorised_equals_scalar_on_random_cases():
    a, b = _random_pairs(2000, seed=20230417)
    vector = classify_encounters(*a, *b)
    scalar = [classify_encounter(*(x[i] for x in a), *(y[i] for y in b)) for i in range(2000)]
    assert vector.shape == (2000,)
    np.testing.assert_array_equal(vector, np.array(scalar))
    assert set(np.unique(vector)) == set(int(e) for e in Encounter)       # all types occur


def test_vectorised_broadcasts_against_one_own_ship():
    targets = [ship(6, 0, 180, 10), ship(4, 4, 270, 10), ship(-2, 0, 0, 15), ship(-2, 0, 0, 5)]
    columns = [np.array(c) for c in zip(*targets)]
    codes = classify_encounters(*OWN, *columns)
    assert codes.tolist() == [Encounter.HEAD_ON, Encounter.CROSSING_GIVE_WAY, Encounter.OVERTAKEN,
                              Encounter.NONE]
    grid = classify_encounters(*OWN, columns[0][:, None], columns[1][:, None],
                               columns[2][:, None], np.array([[5.0, 10.0]]))
    assert grid.shape == (4, 2)


def test_classification_is_antisymmetric_on_random_cases():
    a, b = _random_pairs(5000, seed=7)
    ab = classify_encounters(*a, *b)
    ba = classify_encounters(*b, *a)
    mirrored = np.array([MIRROR[Encounter(int(code))] for code in ab])
    np.testing.assert_array_equal(ba, mirrored)


def test_gives_way_and_stands_on():
    assert [gives_way(e) for e in Encounter] == [False, True, True, False, True, False]
    assert [stands_on(e) for e in Encounter] == [False, False, False, True, False, True]
    assert gives_way(np.int8(2)) and stands_on(5)


# -- give-way alteration ----------------------------------------------------------------------
def _dcpa(own, other, alteration):
    north, east, course, speed = own
    d, t = cpa(north, east, speed, course + alteration, other[0], other[1], other[3], other[2])
    return float(d), float(t)


@pytest.mark.parametrize("other", [ship(6, 0, 180, 10), ship(4, 4, 270, 10), ship(2, 0.2, 0, 4),
                                   at_bearing(5, 30, 240, 14)])
def test_give_way_alteration_is_sufficient_and_minimal(other):
    step = math.radians(5.0)
    a = give_way_alteration(*OWN, *other, DS, step=step)
    assert 0.0 < a < math.radians(90.0)
    assert a / step == pytest.approx(round(a / step))
    d, t = _dcpa(OWN, other, a)
    assert d >= DS or t <= 0.0
    d, t = _dcpa(OWN, other, a - step)
    assert d < DS and t > 0.0


def test_give_way_alteration_head_on_hand_checked():
    # head-on at 6 nm, equal speeds: after altering by a the relative velocity makes angle a/2
    # with the line of sight (isosceles), so DCPA = 6 sin(a/2) nm >= 1 nm -> a >= 19.19 deg: 20 deg
    a = give_way_alteration(*OWN, *ship(6, 0, 180, 10), DS)
    assert math.degrees(a) == pytest.approx(20.0)


def test_give_way_alteration_zero_when_clear_or_receding():
    assert give_way_alteration(*OWN, *ship(6, 2, 180, 10), DS) == 0.0      # passes at 2 nm
    assert give_way_alteration(*OWN, *ship(-0.5, 0, 180, 10), DS) == 0.0   # close but opening


def test_give_way_alteration_saturates_at_max():
    # 0.3 nm ahead on a reciprocal course: nothing up to 10 deg helps
    a = give_way_alteration(*OWN, *ship(0.3, 0, 180, 10), DS, max_alteration=math.radians(10.0))
    assert a == pytest.approx(math.radians(10.0))


def test_give_way_alteration_tries_a_max_that_is_not_a_multiple_of_step():
    other = ship(6, 0, 180, 10)                                 # needs 19.19 deg
    a = give_way_alteration(*OWN, *other, DS, step=math.radians(15.0),
                            max_alteration=math.radians(25.0))
    assert math.degrees(a) == pytest.approx(25.0)
    a = give_way_alteration(*OWN, *other, DS, step=math.radians(1.0))
    assert math.degrees(a) == pytest.approx(20.0)               # 19 deg gives 0.9905 nm


def test_give_way_alteration_on_random_cases():
    rng = np.random.default_rng(3)
    step, top = math.radians(5.0), math.radians(90.0)
    for _ in range(300):
        other = at_bearing(rng.uniform(1, 8), rng.uniform(0, 360), rng.uniform(0, 360),
                           rng.uniform(0, 20))
        a = give_way_alteration(*OWN, *other, DS, step=step, max_alteration=top)
        for smaller in np.arange(0.0, a - 1e-9, step):
            d, t = _dcpa(OWN, other, smaller)
            assert d < DS and t > 0.0
        if a < top - 1e-12:
            d, t = _dcpa(OWN, other, a)
            assert d >= DS or t <= 0.0


def test_give_way_alteration_rejects_bad_parameters():
    other = ship(6, 0, 180, 10)
    with pytest.raises(ValueError, match="safe_distance"):
        give_way_alteration(*OWN, *other, 0.0)
    with pytest.raises(ValueError, match="step"):
        give_way_alteration(*OWN, *other, DS, step=0.0)
    with pytest.raises(ValueError, match="max_alteration"):
        give_way_alteration(*OWN, *other, DS, max_alteration=4.0)


# -- assessment of recorded runs --------------------------------------------------------------
DT = 1.0
T = np.arange(0.0, 2400.0 + DT, DT)


def sail(start, course_deg, speed_kn):
    """A recorded track: ``course_deg`` (array over T or scalar) held between samples."""
    course = np.broadcast_to(np.radians(course_deg), T.shape).astype(float)
    speed = np.broadcast_to(np.asarray(speed_kn, float) * KN, T.shape).astype(float)
    north = start[0] * NM + np.concatenate(([0.0], np.cumsum(speed[:-1] * np.cos(course[:-1]) * DT)))
    east = start[1] * NM + np.concatenate(([0.0], np.cumsum(speed[:-1] * np.sin(course[:-1]) * DT)))
    return north, east, course, speed


def turn(at_s, before_deg, after_deg):
    """An instantaneous course change at ``at_s``."""
    return np.where(T < at_s, before_deg, after_deg)


def assess(own, other, **kw):
    return assess_colregs(T, *own, *other, DS, **kw)


CROSSER = sail((4, 4), 270, 10)          # from starboard, collision course at 24 min
PORT_CROSSER = sail((4, -4), 90, 10)     # from port, collision course at 24 min
ONCOMING = sail((6, 0.05), 180, 10)      # head-on, 0.05 nm to starboard


def test_give_way_turning_to_starboard_is_compliant():
    a = assess(sail((0, 0), turn(120, 0, 40), 10), CROSSER)
    assert a.encounter is Encounter.CROSSING_GIVE_WAY and a.first_time == 0.0
    assert math.degrees(a.own_alteration) == pytest.approx(40.0)
    assert (a.starboard_when_give_way, a.no_port_for_starboard_bow, a.stood_on) == (True, True, None)
    assert a.compliant


def test_give_way_turning_to_port_is_not_compliant():
    a = assess(sail((0, 0), turn(120, 0, -40), 10), CROSSER)
    assert a.encounter is Encounter.CROSSING_GIVE_WAY
    assert math.degrees(a.own_alteration) == pytest.approx(-40.0)
    assert a.starboard_when_give_way is False and a.no_port_for_starboard_bow is False
    assert not a.compliant


def test_head_on_starboard_compliant_port_not():
    good = assess(sail((0, 0), turn(60, 0, 30), 10), ONCOMING)
    assert good.encounter is Encounter.HEAD_ON and good.compliant
    assert good.starboard_when_give_way is True and good.no_port_for_starboard_bow is True
    bad = assess(sail((0, 0), turn(60, 0, -30), 10), ONCOMING)
    assert bad.encounter is Encounter.HEAD_ON and not bad.compliant
    assert bad.starboard_when_give_way is False


def test_first_significant_alteration_decides_the_side():
    # 3 deg to port (not significant), then 30 deg to starboard: starboard, but the port 3 deg
    # does not break the no-port check either
    course = np.where(T < 60, 0.0, np.where(T < 120, -3.0, 30.0))
    a = assess(sail((0, 0), course, 10), CROSSER)
    assert a.starboard_when_give_way is True and a.no_port_for_starboard_bow is True
    # 10 deg to port first, then to starboard: the first significant alteration was to port
    course = np.where(T < 60, 0.0, np.where(T < 120, -10.0, 30.0))
    a = assess(sail((0, 0), course, 10), CROSSER)
    assert a.starboard_when_give_way is False and not a.compliant
    assert math.degrees(a.own_alteration) == pytest.approx(30.0)


def test_give_way_without_action():
    # no action and a collision: not compliant (Rule 16)
    a = assess(sail((0, 0), 0, 10), CROSSER)
    assert a.starboard_when_give_way is False and a.own_alteration == 0.0 and not a.compliant
    # no action, but the target turns away and passes clear: nothing was needed
    a = assess(sail((0, 0), 0, 10), sail((4, 4), turn(60, 270, 0), 10))
    assert a.encounter is Encounter.CROSSING_GIVE_WAY
    assert a.starboard_when_give_way is True and a.compliant


def test_stand_on_keeping_course_stood_on():
    a = assess(sail((0, 0), 0, 10), PORT_CROSSER)
    assert a.encounter is Encounter.CROSSING_STAND_ON
    assert a.stood_on is True and a.starboard_when_give_way is None
    assert a.no_port_for_starboard_bow is None          # the target is on the port bow
    assert a.compliant


def test_stand_on_turning_early_did_not_stand_on():
    # at 120 s the range is about 5.2 nm, beyond the 2 nm release range
    a = assess(sail((0, 0), turn(120, 0, 30), 10), PORT_CROSSER)
    assert a.encounter is Encounter.CROSSING_STAND_ON
    assert a.stood_on is False and not a.compliant


def test_stand_on_acting_inside_the_release_range_stood_on():
    # the range closes at 14.1 kn from 5.66 nm: 2 nm after about 932 s; act at 1000 s
    a = assess(sail((0, 0), turn(1000, 0, 30), 10), PORT_CROSSER)
    assert a.stood_on is True and a.compliant
    # the same with a 0.5 nm release range counts as not standing on
    a = assess(sail((0, 0), turn(1000, 0, 30), 10), PORT_CROSSER, stand_on_release_range=0.5 * NM)
    assert a.stood_on is False


def test_stand_on_ship_acting_does_not_turn_to_port_for_the_ship_on_its_port_side():
    """Rule 17(c): released at 1000 s, a stand-on ship alters to starboard (passes) or to port
    (fails); without an alteration the check does not apply."""
    starboard = assess(sail((0, 0), turn(1000, 0, 30), 10), PORT_CROSSER)
    port = assess(sail((0, 0), turn(1000, 0, -30), 10), PORT_CROSSER)
    kept = assess(sail((0, 0), 0, 10), PORT_CROSSER)
    assert starboard.encounter is port.encounter is Encounter.CROSSING_STAND_ON
    assert (starboard.no_port_for_port_side, port.no_port_for_port_side, kept.no_port_for_port_side) \
        == (True, False, None)
    # a give-way encounter is not a Rule 17(c) one
    assert assess(sail((0, 0), turn(120, 0, -40), 10), CROSSER).no_port_for_port_side is None


def test_overtaken_ship_standing_on():
    # 3.5 nm astern, closing at 6 kn: inside the 2 nm release range after 900 s
    faster = sail((-3.5, 0.1), 0, 16)
    a = assess(sail((0, 0), 0, 10), faster)
    assert a.encounter is Encounter.OVERTAKEN and a.stood_on is True and a.compliant
    a = assess(sail((0, 0), turn(300, 0, 20), 10), faster)
    assert a.stood_on is False and not a.compliant


def test_overtaking_may_pass_on_either_side():
    # overtaking a slow ship fine on the starboard bow by turning to port: Rule 13 allows it
    a = assess(sail((0, 0), turn(60, 0, -20), 16), sail((2, 0.05), 0, 6))
    assert a.encounter is Encounter.OVERTAKING
    assert a.starboard_when_give_way is None and a.no_port_for_starboard_bow is None
    assert a.compliant


def test_first_time_waits_for_the_assessment_range():
    # head-on from 12 nm, closing at 20 kn: inside 8 nm after 4 nm / 20 kn = 720 s
    a = assess(sail((0, 0), 0, 10), sail((12, 0.05), 180, 10))
    assert a.encounter is Encounter.HEAD_ON
    assert a.first_time == pytest.approx(720.0, abs=DT)
    a = assess(sail((0, 0), 0, 10), sail((12, 0.05), 180, 10), assessment_range=12.5 * NM)
    assert a.first_time == 0.0


def test_no_risk_is_vacuously_compliant():
    a = assess(sail((0, 0), 0, 10), sail((6, 3), 180, 10))      # passes 3 nm off
    assert a.encounter is Encounter.NONE and math.isnan(a.first_time)
    assert math.isnan(a.own_alteration)
    assert (a.starboard_when_give_way, a.no_port_for_starboard_bow, a.stood_on) == (None, None, None)
    assert a.compliant and isinstance(a, ColregAssessment)


def test_alteration_through_north_is_unwrapped():
    # own ship on 350 deg turns to 020 deg (30 deg to starboard); the target crosses from
    # starboard on a collision course with the 350 deg track
    own = sail((0, 0), turn(60, 350, 20), 10)
    b = math.radians(350.0)
    # 4 nm ahead along 350 deg and 4 nm to starboard of that (towards 080 deg)
    target = sail((4 * math.cos(b) - 4 * math.sin(b), 4 * math.sin(b) + 4 * math.cos(b)), 260, 10)
    a = assess(own, target)
    assert a.encounter is Encounter.CROSSING_GIVE_WAY
    assert math.degrees(a.own_alteration) == pytest.approx(30.0)
    assert a.starboard_when_give_way is True and a.compliant


def test_assess_rejects_bad_input():
    own = sail((0, 0), 0, 10)
    with pytest.raises(ValueError, match="own_north"):
        assess_colregs(T, own[0][:-1], *own[1:], *CROSSER, DS)
    with pytest.raises(ValueError, match="strictly increasing"):
        assess_colregs(T[::-1], *own, *CROSSER, DS)
    with pytest.raises(ValueError, match="non-finite"):
        assess_colregs(T, own[0], own[1], np.full(T.shape, np.nan), *own[3:], *CROSSER, DS)
    with pytest.raises(ValueError, match="safe_distance"):
        assess_colregs(T, *own, *CROSSER, -1.0)


def test_assess_accepts_constant_scalars():
    own = sail((0, 0), turn(120, 0, 40), 10)
    a = assess_colregs(T, own[0], own[1], own[2], 10 * KN, *CROSSER[:2], math.radians(270),
                       10 * KN, DS)
    assert a == assess(own, CROSSER)


# -- path length and time lost ----------------------------------------------------------------
def test_path_length():
    assert path_length([0.0, 3.0, 3.0], [0.0, 4.0, 10.0]) == pytest.approx(11.0)
    assert path_length([5.0], [5.0]) == 0.0
    north, east, _, _ = sail((0, 0), turn(600, 0, 90), 10)
    assert path_length(north, east) == pytest.approx(10 * KN * T[-1])
    with pytest.raises(ValueError):
        path_length([0.0, 1.0], [0.0])


def test_time_lost_course_keeping_is_zero():
    north, east, _, _ = sail((0, 0), 0, 10)
    assert time_lost(T, north, east, 0.0, 10 * KN) == pytest.approx(0.0, abs=1e-9)


def test_time_lost_detour_hand_checked():
    # 600 s on 60 deg off the course line, then back parallel to it: made good loses
    # 600 * V * (1 - cos 60) = 300 V, i.e. 300 s at V
    north, east, _, _ = sail((0, 0), turn(600, 60, 0), 10)
    assert time_lost(T, north, east, 0.0, 10 * KN) == pytest.approx(300.0)
    # course line 090: a ship steering 090 at half speed loses half the run time
    north, east, _, _ = sail((0, 0), 90, 5)
    assert time_lost(T, north, east, math.pi / 2, 10 * KN) == pytest.approx(T[-1] / 2)


def test_time_lost_against_a_given_reference_distance():
    north, east, _, _ = sail((0, 0), 0, 10)
    made_good = north[-1]
    assert time_lost(T, north, east, 0.0, 10 * KN, reference_distance=made_good + 1852.0) == \
        pytest.approx(1852.0 / (10 * KN))
    with pytest.raises(ValueError, match="speed0"):
        time_lost(T, north, east, 0.0, 0.0)


def _early_turn_run(turn_deg):
    """Own ship 16 kn north turns ``turn_deg`` at t = 60 s; a head-on target at 22.4 kn starts
    12.8 nm ahead with a 0.1 nm offset (the encounter enters 8 nm after the turn)."""
    t = np.arange(0.0, 1500.0, 5.0)
    v_own, v_tgt = 16 * 1852 / 3600, 22.4 * 1852 / 3600
    course = np.where(t < 60.0, 0.0, math.radians(turn_deg))
    n = np.concatenate(([0.0], np.cumsum(v_own * np.cos(course[:-1]) * 5.0)))
    e = np.concatenate(([0.0], np.cumsum(v_own * np.sin(course[:-1]) * 5.0)))
    tn, te = 12.8 * 1852 - v_tgt * t, np.full_like(t, 0.1 * 1852)
    return t, n, e, course, v_own, tn, te, math.pi, v_tgt


def test_with_the_own_plan_an_early_manoeuvre_neither_hides_nor_retypes_the_encounter():
    for turn, compliant in ((20.0, True), (-30.0, False)):
        t, n, e, c, v, tn, te, tc, tv = _early_turn_run(turn)
        planned = assess_colregs(t, n, e, c, v, tn, te, tc, tv, 1852.0, own_plan=(0.0, v))
        assert planned.encounter == Encounter.HEAD_ON
        assert planned.own_alteration == pytest.approx(math.radians(turn))
        assert planned.starboard_when_give_way is compliant and planned.compliant is compliant
    # without the plan the port turn removed the risk before 8 nm: never assessed
    t, n, e, c, v, tn, te, tc, tv = _early_turn_run(-30.0)
    assert assess_colregs(t, n, e, c, v, tn, te, tc, tv, 1852.0).encounter == Encounter.NONE


# -- speed and Rule 8(b) in the assessment (issue 16) -------------------------------------------
def test_a_speed_reduction_is_a_give_way_action_and_apparent_only_when_large_enough():
    halved = assess(sail((0, 0), 0, turn(120, 10, 5)), CROSSER)
    assert halved.encounter is Encounter.CROSSING_GIVE_WAY
    assert halved.starboard_when_give_way is True and halved.give_way_apparent is True
    eased = assess(sail((0, 0), 0, turn(120, 10, 8)), CROSSER)          # 20 %: not apparent
    assert eased.give_way_apparent is False
    small_turn = assess(sail((0, 0), turn(120, 0, 15), 10), CROSSER)
    assert small_turn.starboard_when_give_way is True and small_turn.give_way_apparent is False
    big_turn = assess(sail((0, 0), turn(120, 0, 40), 10), CROSSER)
    assert big_turn.give_way_apparent is True


def test_a_halved_speed_order_approached_exponentially_counts_as_apparent():
    """The surge response approaches its order exponentially: within 1 % of the speed of the
    ordered half it counts as reached (SPEED_REACHED); 2 % short of it does not."""
    nearly = assess(sail((0, 0), 0, turn(120, 10, 5.04)), CROSSER)      # 49.6 % reduction
    assert nearly.give_way_apparent is True
    short = assess(sail((0, 0), 0, turn(120, 10, 5.2)), CROSSER)        # 48 %
    assert short.give_way_apparent is False


def test_a_stand_on_ship_that_slows_early_did_not_stand_on_unless_released():
    slowed = sail((0, 0), 0, turn(120, 10, 5))
    early = assess(slowed, PORT_CROSSER)
    assert early.encounter is Encounter.CROSSING_STAND_ON and early.stood_on is False
    kept = assess(sail((0, 0), 0, 10), PORT_CROSSER)
    assert kept.stood_on is True
    released = assess(slowed, PORT_CROSSER, release_time=100.0)       # the controller's release
    assert released.stood_on is True


def _gradual_turn(at_s, to_deg, rate_deg_s=0.25):
    """A course ramping from 0 at ``at_s`` to ``to_deg`` at ``rate_deg_s`` (a ship's turn)."""
    return np.sign(to_deg) * np.clip((T - at_s) * rate_deg_s, 0.0, abs(to_deg))


def test_a_give_way_turn_still_developing_at_the_closest_approach_is_measured_to_its_end():
    """Overtaking a slower ship 0.5 nm ahead and 0.4 nm to starboard, the own ship turns away to
    port; the range is smallest 47 s into the turn (12 deg of it), so the window (to the closest
    approach) holds only part of it. Rule 8(b) asks whether the action is apparent to the other vessel, which
    sees the whole turn (``overtaking_x340_k07_t16``: 30 deg ordered, 18 deg reached at the
    closest approach)."""
    slow_ahead = sail((0.5, 0.4), 0, 7)
    for to, apparent in ((-30.0, True), (-20.0, False)):
        a = assess(sail((0, 0), _gradual_turn(120, to), 14), slow_ahead)
        assert a.encounter is Encounter.OVERTAKING
        assert abs(a.own_alteration) < math.radians(15.0)     # the closest approach is mid-turn
        assert a.give_way_apparent is apparent
