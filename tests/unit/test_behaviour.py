"""Target behaviours (navgame.models.behaviour): hand-checked geometries and seeded randomness."""
import math

import numpy as np
import pytest

from navgame.models.behaviour import (BEHAVIOURS, BehaviourParameters, ShipKinematics, TargetBehaviour,
                                      risk_maximising_alteration)
from navgame.models.colregs import Encounter
from navgame.models.kinematics import cpa
from navgame.models.risk import collision_risk
from navgame.models.units import knots_to_mps, nm_to_m

V = knots_to_mps(12.0)
OWN_NORTHBOUND = ShipKinematics(0.0, 0.0, 0.0, V)


def _behaviour(kind, reference_course, **kw):
    return TargetBehaviour(BehaviourParameters(behaviour=kind, reference_course=reference_course, **kw))


def _sail(ship: ShipKinematics, course: float, dt: float) -> ShipKinematics:
    return ShipKinematics(ship.north + ship.speed * math.cos(course) * dt,
                          ship.east + ship.speed * math.sin(course) * dt, course, ship.speed)


def _run(behaviour, target, own, duration, dt=10.0):
    """Kinematic closed loop (instant turns): returns the orders and the closest range."""
    orders, closest = [], math.inf
    for step in range(int(duration / dt)):
        order = behaviour.update(step * dt, target, own)
        orders.append(behaviour.alteration)
        target = _sail(target, order, dt)
        own = _sail(own, own.course, dt)
        closest = min(closest, math.hypot(target.north - own.north, target.east - own.east))
    return np.array(orders), closest


def test_keep_course_never_alters():
    b = _behaviour("keep-course", math.radians(200.0))
    target = ShipKinematics(nm_to_m(6.0), 0.0, math.pi, V)
    orders, _ = _run(b, target, OWN_NORTHBOUND, 1800.0)
    assert not orders.any() and b.course_order == pytest.approx(math.radians(200.0))
    assert b.decision_count == 0


def test_adversarial_takes_the_risk_maximising_strategy_of_the_set():
    p = BehaviourParameters(behaviour="adversarial", reference_course=math.radians(250.0))
    rng = np.random.default_rng(7)
    for _ in range(50):
        target = ShipKinematics(*rng.uniform(-12000, 12000, 2), 0.0, knots_to_mps(rng.uniform(5, 20)))
        own = ShipKinematics(0.0, 0.0, rng.uniform(0, 2 * math.pi), knots_to_mps(rng.uniform(5, 20)))
        chosen = risk_maximising_alteration(target, own, p)
        dcpa, tcpa = cpa(own.north, own.east, own.speed, own.course, target.north, target.east,
                         target.speed, p.reference_course + p.alterations)
        risk = collision_risk(dcpa, tcpa, math.hypot(target.north, target.east), p.safe_distance,
                              p.safe_time, p.weights)
        assert chosen in p.alterations
        k = int(np.flatnonzero(np.isclose(p.alterations, chosen))[0])
        assert risk[k] == pytest.approx(risk.max(), rel=1e-12)


def test_adversarial_target_on_collision_course_keeps_it_and_chases_a_turning_own_ship():
    # head-on, exactly on the own ship's track: course keeping is already the worst case
    b = _behaviour("adversarial", math.pi)
    target = ShipKinematics(nm_to_m(6.0), 0.0, math.pi, V)
    b.update(0.0, target, OWN_NORTHBOUND)
    assert b.alteration == 0.0
    # the own ship turns 60 deg to starboard: the target turns towards its new track (to port)
    b.update(60.0, target, ShipKinematics(0.0, 0.0, math.radians(60.0), V))
    assert b.alteration < 0.0
    assert b.decision_count == 2


def test_adversarial_ties_go_to_course_keeping_once_passed():
    b = _behaviour("adversarial", math.pi)
    target = ShipKinematics(-nm_to_m(3.0), 200.0, math.pi, V)   # astern, moving away
    b.update(0.0, target, OWN_NORTHBOUND)
    assert b.alteration == 0.0


def test_random_alterations_are_seeded_from_the_set_at_exponential_times():
    def sequence(seed):
        b = _behaviour("random", 0.0, seed=seed, random_mean_interval=300.0)
        target = ShipKinematics(nm_to_m(5.0), 0.0, 0.0, V)
        return [b.update(float(t), target, OWN_NORTHBOUND) and b.alteration for t in range(0, 200000, 10)], b
    first, b1 = sequence(3)
    again, _ = sequence(3)
    other, _ = sequence(4)
    assert first == again and first != other
    p = b1.params
    assert set(np.round(first, 12)) <= set(np.round(p.alterations, 12))
    # about 200000 s / 300 s changes (Poisson): within 5 sigma
    assert abs(b1.decision_count - 200000 / 300) < 5 * math.sqrt(200000 / 300)


def test_a_random_target_survives_any_step_and_keeps_its_law_over_a_long_gap():
    """A doStep of 1e300 s hung the TargetBehaviour FMU (fuzzing): at 1e20 s a 600-s interval is
    below the float resolution, and 1e300 s is 1e297 changes. Over more than MAX_RANDOM_GAP mean
    intervals one fresh draw replaces them (the same law: each change draws afresh, and the
    next comes Exp(mean) later); the change after a long gap still falls after it, and ordinary
    steps are the change-by-change sequence (the test above)."""
    from navgame.models.behaviour import MAX_RANDOM_GAP
    target = ShipKinematics(nm_to_m(5.0), 0.0, 0.0, V)
    for big in (1e9, 1e20, 1e300):
        b = _behaviour("random", 0.0, seed=3, random_mean_interval=600.0)
        b.update(1.9, target, OWN_NORTHBOUND)
        b.update(big, target, OWN_NORTHBOUND)
        assert b.decision_count == 1 and b._next_random_change > big
        assert round(b.alteration, 12) in set(np.round(b.params.alterations, 12))
    # just below the gap, change by change: about gap/mean changes
    b = _behaviour("random", 0.0, seed=3, random_mean_interval=1.0)
    b.update(0.0, target, OWN_NORTHBOUND)
    b.update(float(MAX_RANDOM_GAP) / 2, target, OWN_NORTHBOUND)
    assert abs(b.decision_count - MAX_RANDOM_GAP / 2) < 5 * math.sqrt(MAX_RANDOM_GAP / 2)


def test_colregs_give_way_crossing_alters_to_starboard_and_clears_by_ds():
    # target heading west, own ship on its port side?  No: target sails south-west with the own
    # ship on its starboard side -> the target gives way (Rule 15).
    own = ShipKinematics(0.0, 0.0, math.radians(90.0), V)            # own ship heading east
    # target 5 nm north-east heading south: it sees the own ship on its starboard side
    target = ShipKinematics(nm_to_m(5.0), nm_to_m(5.0), math.pi, V)
    dcpa, tcpa = cpa(target.north, target.east, V, math.pi, own.north, own.east, V, own.course)
    assert dcpa < 100.0 and tcpa > 0                                 # on collision course
    b = _behaviour("colregs", math.pi, assessment_range=nm_to_m(8.0))
    orders, closest = _run(b, target, own, 3000.0)
    assert b.encounter in (Encounter.NONE,)                          # released after passing
    assert orders.max() > 0.0 and orders.min() >= 0.0                # starboard only
    assert closest >= nm_to_m(1.0) * 0.98
    assert orders[-1] == 0.0                                         # back on its course


def test_colregs_give_way_held_alteration_that_no_longer_clears_is_increased_not_reversed():
    """Rules 8(d), 16: a give-way target holding 40 deg to starboard now heads straight at the own
    ship 3 nm off (the own ship moved), while no alteration at all would pass at 1.93 nm. It
    takes the smallest larger alteration that keeps D_s (60 deg: 1.03 nm), not the held one
    (DCPA 0) and not a turn back towards port."""
    b = _behaviour("colregs", 0.0)
    b.encounter, b.alteration = Encounter.CROSSING_GIVE_WAY, math.radians(40.0)
    bearing, distance = math.radians(40.0), nm_to_m(3.0)
    own = ShipKinematics(distance * math.cos(bearing), distance * math.sin(bearing), math.pi, 0.0)
    this = ShipKinematics(0.0, 0.0, bearing, V)
    b.update(0.0, this, own)
    assert math.degrees(b.alteration) == pytest.approx(60.0)
    dcpa, _ = cpa(0.0, 0.0, V, b.course_order, own.north, own.east, own.speed, own.course)
    assert dcpa >= nm_to_m(1.0)


def test_colregs_stand_on_keeps_course_until_the_release_range():
    own = ShipKinematics(0.0, 0.0, math.radians(90.0), V)            # heading east
    target = ShipKinematics(-nm_to_m(3.5), nm_to_m(3.5), 0.0, V)     # south-east, heading north
    b = _behaviour("colregs", 0.0, stand_on_release_range=nm_to_m(0.5))
    b.update(0.0, target, own)
    assert b.encounter == Encounter.CROSSING_STAND_ON and b.alteration == 0.0
    orders, closest = _run(_behaviour("colregs", 0.0, stand_on_release_range=0.0), target, own, 2400.0)
    assert not orders.any() and closest < 200.0                      # never released: stands on
    orders, closest = _run(_behaviour("colregs", 0.0, stand_on_release_range=nm_to_m(0.5)),
                           target, own, 2400.0)
    assert orders.max() > 0.0 and orders.min() >= 0.0                # Rule 17(b), to starboard


def test_colregs_head_on_both_to_starboard_and_nothing_outside_the_assessment_range():
    target = ShipKinematics(nm_to_m(7.0), 0.0, math.pi, V)          # TCPA 17.5 min
    far = _behaviour("colregs", math.pi, assessment_range=nm_to_m(4.0))
    far.update(0.0, target, OWN_NORTHBOUND)
    assert far.encounter == Encounter.NONE and far.alteration == 0.0
    near = _behaviour("colregs", math.pi, assessment_range=nm_to_m(12.0))
    near.update(0.0, target, OWN_NORTHBOUND)
    assert near.encounter == Encounter.HEAD_ON and near.alteration > 0.0


@pytest.mark.parametrize("field,value", [("behaviour", "chase"), ("alteration_step", 0.0),
                                         ("decision_period", -1.0), ("max_alteration", 4.0),
                                         ("random_mean_interval", math.inf), ("seed", -1),
                                         ("reference_course", math.nan)])
def test_invalid_parameters_name_the_field(field, value):
    kwargs = {"behaviour": "random", "reference_course": 0.0, field: value}
    with pytest.raises(ValueError, match=field if field != "behaviour" else "behaviour"):
        BehaviourParameters(**kwargs)


def test_every_behaviour_name_is_accepted():
    for kind in BEHAVIOURS:
        TargetBehaviour(BehaviourParameters(behaviour=kind, reference_course=1.0)).update(
            0.0, ShipKinematics(5000.0, 0.0, 1.0, V), OWN_NORTHBOUND)
