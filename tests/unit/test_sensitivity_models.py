"""Numerics of the sensitivity study (models/sensitivity.py): eq. (10), erroneous data, static
decisions on hand-checkable situations, and the true risk met over sampled tracks."""
import math

import numpy as np
import pytest

from navgame.models.game import ControllerParameters, decide
from navgame.models.kinematics import range_bearing
from navgame.models.risk import RiskWeights, TrackedSituation, collision_risk
from navgame.models.sensitivity import (COMPONENTS, StateError, erroneous_data, max_true_risk,
                                        risk_history, sailed, sensitivity, static_risk,
                                        static_sensitivity, strategy_true_risk,
                                        velocity_from_positions)
from navgame.models.strategies import StrategySet, strategy_set
from navgame.models.units import knots_to_mps, nm_to_m

W = RiskWeights()
DS, TS = nm_to_m(1.0), 360.0


def situation(**kw):
    data = dict(own_north=0.0, own_east=0.0, own_speed=6.0, own_course=0.0,
                target_north=[5000.0, 3000.0], target_east=[1000.0, -4000.0],
                target_speed=[4.0, 0.0], target_course=[math.pi, 0.5])
    data.update(kw)
    return TrackedSituation(**data)


def single_strategy(**kw):
    """Own ship and targets with one strategy each: the game value is max_k r_k directly."""
    return ControllerParameters(strategies=StrategySet(0.0, 0.1, 0.0, 0.1), **kw)


def head_on(distance, own_speed=6.0, target_speed=4.0):
    return TrackedSituation(0.0, 0.0, own_speed, 0.0, [distance], [0.0], [target_speed], [math.pi])


# -- eq. (10) ------------------------------------------------------------------------------------
def test_sensitivity_is_the_relative_change_of_eq_10():
    assert sensitivity(1.25, 1.0) == pytest.approx(0.25)
    assert sensitivity(0.5, 2.0) == pytest.approx(-0.75)
    assert sensitivity(1.0, 1.0) == 0.0
    assert math.isnan(sensitivity(1.0, 0.0))
    np.testing.assert_allclose(sensitivity([2.0, 3.0], [1.0, 2.0]), [1.0, 0.5])


# -- erroneous data --------------------------------------------------------------------------
def test_speed_and_course_errors_move_only_their_component():
    s, p = situation(), ControllerParameters()
    seen, used = erroneous_data(s, p, StateError("V0", 0.5))
    assert seen.own_speed == 6.5 and used == p
    seen, _ = erroneous_data(s, p, StateError("V0", -10.0))
    assert seen.own_speed == 0.0                                        # a log never reads < 0
    seen, _ = erroneous_data(s, p, StateError("Vk", -1.0))
    np.testing.assert_allclose(seen.target_speed, [3.0, 0.0])
    seen, _ = erroneous_data(s, p, StateError("psik", 0.1))
    np.testing.assert_allclose(seen.target_course, [math.pi + 0.1, 0.6])
    np.testing.assert_array_equal(seen.target_north, s.target_north)
    seen, used = erroneous_data(s, p, StateError("psi0", 0.01))
    assert used.reference_course == pytest.approx(0.01) and seen.own_course == pytest.approx(0.01)


def test_range_error_keeps_bearings_and_bearing_error_keeps_ranges():
    s, p = situation(own_north=100.0, own_east=-50.0), ControllerParameters()
    r0, b0 = range_bearing(s.target_north - s.own_north, s.target_east - s.own_east)
    seen, _ = erroneous_data(s, p, StateError("Dk", 92.6))
    r, b = range_bearing(seen.target_north - s.own_north, seen.target_east - s.own_east)
    np.testing.assert_allclose(r, r0 + 92.6)
    np.testing.assert_allclose(b, b0)
    seen, _ = erroneous_data(s, p, StateError("Nk", math.radians(0.25)))
    r, b = range_bearing(seen.target_north - s.own_north, seen.target_east - s.own_east)
    np.testing.assert_allclose(r, r0)
    np.testing.assert_allclose(b, b0 + math.radians(0.25))


def test_control_parameter_errors():
    s, p = situation(), ControllerParameters(safe_distance=1000.0, decision_period=60.0)
    assert erroneous_data(s, p, StateError("Ds", 1.0))[1].safe_distance == 2000.0
    assert erroneous_data(s, p, StateError("Ds", -0.4))[1].safe_distance == pytest.approx(600.0)
    assert erroneous_data(s, p, StateError("ts", -30.0))[1].decision_period == 30.0
    with pytest.raises(ValueError, match="safe distance"):
        erroneous_data(s, p, StateError("Ds", -1.0))
    with pytest.raises(ValueError, match="decision_period"):
        erroneous_data(s, p, StateError("ts", -60.0))
    with pytest.raises(ValueError, match="component"):
        StateError("Xk", 1.0)


def test_sailed_moves_every_ship_on_a_straight_line():
    s = situation()
    later = sailed(s, math.pi / 2, 100.0)
    assert later.own_north == pytest.approx(0.0, abs=1e-9) and later.own_east == pytest.approx(600.0)
    np.testing.assert_allclose(later.target_north, [5000.0 - 400.0, 3000.0])
    np.testing.assert_allclose(later.target_east, [1000.0, -4000.0], atol=1e-9)


# -- static sensitivity ------------------------------------------------------------------------
@pytest.mark.parametrize("component", COMPONENTS)
def test_no_error_means_no_sensitivity(component):
    r = static_sensitivity(situation(), ControllerParameters(strategies=strategy_set("C")),
                           StateError(component, 0.0))
    assert r.game_value == 0.0 and r.true_risk == 0.0


def test_range_error_on_a_head_on_target_matches_eq_6_by_hand():
    # head on: DCPA = 0, TCPA = D/(V0+Vk); r = [c_t (TCPA/T_s)^2 + c (D/D_s)^2]^-1/2 is prop. to 1/D
    d, delta = 9000.0, 185.2
    r = static_sensitivity(head_on(d), single_strategy(), StateError("Dk", delta))
    assert r.game_value == pytest.approx(d / (d + delta) - 1.0, rel=1e-9)
    assert r.true_risk == 0.0              # one strategy: the decision cannot change


def test_own_speed_error_on_a_head_on_target_matches_eq_6_by_hand():
    d, v0, vk, dv = 9000.0, 6.0, 4.0, knots_to_mps(0.5)

    def risk(speed):
        return (W.time * (d / speed / TS) ** 2 + W.range * (d / DS) ** 2) ** -0.5
    r = static_sensitivity(head_on(d, v0, vk), single_strategy(), StateError("V0", dv))
    assert r.game_value == pytest.approx(risk(v0 + vk + dv) / risk(v0 + vk) - 1.0, rel=1e-9)
    assert r.game_value > 0.0               # overestimating the own speed raises the risk


def test_bearing_error_on_a_head_on_target_opens_the_dcpa_by_hand():
    d, delta = 9000.0, math.radians(2.0)
    r = static_sensitivity(head_on(d), single_strategy(), StateError("Nk", delta))
    # the target seen off the bow by delta, still coming south: DCPA = D sin(delta)
    expected = collision_risk(d * math.sin(delta), d * math.cos(delta) / 10.0, d, DS, TS)
    assert r.erroneous.game_value == pytest.approx(float(expected), rel=1e-9)
    assert r.game_value < 0.0


def test_true_risk_is_the_true_risk_of_the_strategy_chosen_from_erroneous_data():
    # a target 6 nm off, bearing 020, crossing from starboard: a +100 % D_s (2 nm) makes the
    # controller alter more than 1 nm does (25 deg -> 40 deg)
    n0, e0 = nm_to_m(6.0) * math.cos(math.radians(20.0)), nm_to_m(6.0) * math.sin(math.radians(20.0))
    s = TrackedSituation(0.0, 0.0, 6.0, 0.0, [n0], [e0], [5.0], [math.radians(250.0)])
    p = ControllerParameters(strategies=strategy_set("D"))
    chosen = decide(s, p)
    erroneous = static_risk(s, p, StateError("Ds", 1.0))
    assert (chosen.strategy_index, erroneous.strategy_index) == (5, 8)
    own = p.strategies.own_alterations[erroneous.strategy_index]
    vn, ve = 5.0 * math.cos(math.radians(250.0)) - 6.0 * math.cos(own), \
        5.0 * math.sin(math.radians(250.0)) - 6.0 * math.sin(own)
    t = max(0.0, -(n0 * vn + e0 * ve) / (vn * vn + ve * ve))
    dcpa = math.hypot(n0 + vn * t, e0 + ve * t)
    # evaluated with the true D_s = 1 nm, not the erroneous 2 nm
    assert erroneous.true_risk == pytest.approx(
        float(collision_risk(dcpa, t, nm_to_m(6.0), nm_to_m(1.0), p.safe_time)), rel=1e-9)
    assert erroneous.true_risk == pytest.approx(strategy_true_risk(s, p, erroneous.strategy_index))


def test_step_time_static_is_the_second_decision_after_sailing_the_first():
    s, p = head_on(9000.0), single_strategy(decision_period=60.0)
    r = static_sensitivity(s, p, StateError("ts", 30.0))
    # closing at 10 m/s: after 60 s the range is 8400 m, after 90 s 8100 m (risk prop. to 1/D)
    assert r.game_value == pytest.approx(8400.0 / 8100.0 - 1.0, rel=1e-9)


# -- the risk actually met -----------------------------------------------------------------------
def test_velocity_from_positions_is_exact_on_straight_lines():
    t = np.arange(0.0, 10.0, 0.5)
    north = np.column_stack([3.0 * t + 1.0, -2.0 * t])
    vn, ve = velocity_from_positions(t, north, 0.5 * north)
    np.testing.assert_allclose(vn, np.tile([3.0, -2.0], (t.size, 1)))
    np.testing.assert_allclose(ve, np.tile([1.5, -1.0], (t.size, 1)))
    with pytest.raises(ValueError):
        velocity_from_positions([0.0], [1.0], [1.0])


def test_max_true_risk_is_met_at_the_closest_approach_of_a_passing_target():
    # own north at 6 m/s; target south at 4 m/s, 800 m to starboard; CPA at t = 900 s
    t = np.arange(0.0, 1801.0, 1.0)
    own_n, own_e = 6.0 * t, np.zeros_like(t)
    far_n = np.column_stack([9000.0 - 4.0 * t, np.full_like(t, -30000.0)])
    far_e = np.column_stack([np.full_like(t, 800.0), np.zeros_like(t)])
    m = max_true_risk(t, own_n, own_e, far_n, far_e, DS, TS, W)
    assert (m.sample, m.target) == (900, 0)
    assert m.risk == pytest.approx(((W.distance + W.range) * (800.0 / DS) ** 2) ** -0.5, rel=1e-9)
    history = risk_history(own_n, own_e, 6.0 + 0 * t, 0 * t, far_n, far_e,
                           np.column_stack([-4.0 + 0 * t, 0 * t]), 0 * far_e, DS, TS, W)
    assert history.shape == (t.size, 2) and history.max() == pytest.approx(m.risk)
