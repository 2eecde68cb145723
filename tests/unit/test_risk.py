"""Collision risk (eq. 6) against hand-computed values; the vectorised risk matrix pair by pair."""
import math

import numpy as np
import pytest

from navgame.models.kinematics import cpa
from navgame.models.risk import (MIN_RISK_BRACKET, RiskWeights, TrackedSituation, collision_risk,
                                 risk_matrix)
from navgame.models.strategies import StrategySet, strategy_set
from navgame.models.units import knots_to_mps, minutes_to_s, nm_to_m

DS, TS = nm_to_m(1.0), minutes_to_s(6.0)


# -- eq. (6) ---------------------------------------------------------------------------------
def test_risk_hand_computed_dense_traffic_weights():
    # DCPA 0.5 nm, TCPA 3 min, D_k 2 nm, D_s 1 nm, T_s 6 min:
    # 0.4 * 0.5^2 + 0.4 * 0.5^2 + 0.5 * 2^2 = 0.1 + 0.1 + 2.0 = 2.2  ->  2.2^-1/2 = 0.674199862...
    r = collision_risk(nm_to_m(0.5), minutes_to_s(3.0), nm_to_m(2.0), DS, TS)
    assert float(r) == pytest.approx(0.6741998624632421, rel=1e-12)


def test_risk_hand_computed_open_water_weights():
    # article: c_d = c_t = 0.5, c = 0.1 for greater distances. DCPA 2 nm, TCPA 12 min, D_k 5 nm:
    # 0.5 * 4 + 0.5 * 4 + 0.1 * 25 = 6.5  ->  6.5^-1/2 = 0.392232270...
    r = collision_risk(nm_to_m(2.0), minutes_to_s(12.0), nm_to_m(5.0), DS, TS,
                       RiskWeights(0.5, 0.5, 0.1))
    assert float(r) == pytest.approx(1.0 / math.sqrt(6.5), rel=1e-12)


def test_risk_broadcasts_and_falls_with_dcpa():
    dcpa = np.linspace(0.0, 3.0 * DS, 7)
    r = collision_risk(dcpa[:, None], np.array([[0.0, 600.0]]), 2.0 * DS, DS, TS)
    assert r.shape == (7, 2)
    assert np.all(np.diff(r, axis=0) < 0) and np.all(r[:, 1] < r[:, 0])


def test_collision_now_gives_large_finite_risk():
    r = collision_risk(0.0, 0.0, 0.0, DS, TS)
    assert np.isfinite(r) and float(r) == pytest.approx(MIN_RISK_BRACKET ** -0.5)


@pytest.mark.parametrize("weights,field", [((1.5, 0.4, 0.5), "weight_distance"),
                                           ((0.4, -0.1, 0.5), "weight_time"),
                                           ((0.4, 0.4, math.nan), "weight_range")])
def test_weights_out_of_range_name_the_field(weights, field):
    with pytest.raises(ValueError, match=field):
        RiskWeights(*weights)


def test_all_zero_weights_are_refused():
    with pytest.raises(ValueError, match="all 0"):
        RiskWeights(0.0, 0.0, 0.0)


# -- the risk matrix -------------------------------------------------------------------------
def _situation(targets, own_speed=12.0, own_course=0.0):
    """targets: (speed kn, course deg, distance nm, bearing deg) as in the article's Table 1."""
    a = np.array(targets, dtype=float).reshape(-1, 4)
    return TrackedSituation(
        own_north=0.0, own_east=0.0, own_speed=knots_to_mps(own_speed),
        own_course=math.radians(own_course),
        target_north=nm_to_m(a[:, 2]) * np.cos(np.radians(a[:, 3])),
        target_east=nm_to_m(a[:, 2]) * np.sin(np.radians(a[:, 3])),
        target_speed=knots_to_mps(a[:, 0]), target_course=np.radians(a[:, 1]))


TABLE_1 = [(9, 206, 11.8, 15), (18, 256, 6.0, 37), (12, 180, 7.8, 330), (0, 0, 4.1, 14),
           (6, 33, 6.1, 359), (0, 0, 4.9, 270), (8, 359, 5.0, 85), (18, 334, 8.3, 55),
           (15, 0, 6.4, 72), (13, 3, 6.7, 350), (0, 0, 7.5, 29), (12, 0, 8.3, 34),
           (6, 0, 9.7, 330), (5, 2, 8.7, 6)]


def test_table_1_set_e_is_13_x_14_x_25():
    m = risk_matrix(_situation(TABLE_1), strategy_set("E"), 0.0, DS, TS)
    assert m.shape == m.dcpa.shape == m.tcpa.shape == (13, 14, 25)
    assert m.game_matrix().shape == (13, 350) and m.game_matrix(True).shape == (13, 14)
    assert np.isfinite(m.risk).all() and (m.tcpa >= 0).all()


def test_head_on_entries_by_hand():
    # Own 6 m/s on 000, target 10 km dead ahead on 180 at 4 m/s. Closing speed 10 m/s:
    # course keeping: DCPA 0, TCPA 1000 s.  Own alteration 90 deg: v_rel = (-4, -6) m/s,
    # TCPA = 40000/52 s, DCPA = |p x v|/|v| = 60000/sqrt(52) m.
    sit = TrackedSituation(0.0, 0.0, 6.0, 0.0, [10000.0], [0.0], [4.0], [math.pi])
    s = StrategySet(math.pi / 2, math.pi / 2, math.pi / 6, math.pi / 6)
    m = risk_matrix(sit, s, 0.0, DS, TS)
    j0 = s.course_keeping_index
    assert m.dcpa[0, 0, j0] == pytest.approx(0.0, abs=1e-9)
    assert m.tcpa[0, 0, j0] == pytest.approx(1000.0)
    assert m.dcpa[1, 0, j0] == pytest.approx(60000.0 / math.sqrt(52.0))
    assert m.tcpa[1, 0, j0] == pytest.approx(40000.0 / 52.0)
    expected = (0.4 * (1000.0 / TS) ** 2 + 0.5 * (10000.0 / DS) ** 2) ** -0.5
    assert m.risk[0, 0, j0] == pytest.approx(expected, rel=1e-12)


def test_every_entry_matches_the_pair_computed_alone():
    sit = _situation(TABLE_1[:5])
    s = strategy_set("B")
    ref = math.radians(10.0)
    m = risk_matrix(sit, s, ref, DS, TS)
    for i, d0 in enumerate(s.own_alterations):
        for k in range(sit.target_count):
            for j, dk in enumerate(s.target_alterations):
                d, t = cpa(sit.own_north, sit.own_east, sit.own_speed, ref + d0,
                           sit.target_north[k], sit.target_east[k], sit.target_speed[k],
                           sit.target_course[k] + dk)
                r = collision_risk(d, t, sit.ranges[k], DS, TS)
                assert (m.dcpa[i, k, j], m.tcpa[i, k, j], m.risk[i, k, j]) == \
                    pytest.approx((float(d), float(t), float(r)), rel=1e-12, abs=1e-9)


def test_receding_target_is_kept_and_can_turn_into_a_threat():
    # Target 2 nm abeam to starboard running east at 10 kn: it recedes while the own ship keeps
    # 000 (DCPA = range, TCPA = 0), but an own alteration of 60 deg to starboard chases it.
    sit = _situation([(10, 90, 2.0, 90)])
    s = StrategySet.from_degrees(60.0, 60.0, 0.0, 5.0)
    m = risk_matrix(sit, s, 0.0, DS, TS)
    assert m.shape == (2, 1, 1)
    assert m.tcpa[0, 0, 0] == 0.0 and m.dcpa[0, 0, 0] == pytest.approx(nm_to_m(2.0))
    assert m.tcpa[1, 0, 0] > 0.0 and m.dcpa[1, 0, 0] < nm_to_m(2.0)


def test_zero_advance_time_is_the_instant_alteration():
    sit = _situation(TABLE_1)
    a = risk_matrix(sit, strategy_set("D"), 0.0, DS, TS)
    b = risk_matrix(sit, strategy_set("D"), 0.0, DS, TS, advance_time=0.0)
    np.testing.assert_array_equal(a.risk, b.risk)


def test_advance_time_dcpa_is_the_minimum_over_both_legs():
    # Sample the two-leg relative track densely and compare its minimum distance.
    sit = _situation([(12, 180, 4.0, 5), (10, 270, 3.0, 40)], own_course=20.0)
    s = strategy_set("C")
    advance = 120.0
    m = risk_matrix(sit, s, 0.0, DS, TS, advance_time=advance)
    t = np.linspace(0.0, 4000.0, 400001)
    for i, d0 in enumerate(s.own_alterations):
        for k in range(2):
            for j, dk in enumerate(s.target_alterations):
                course0 = np.where(t < advance, sit.own_course, d0)
                own_n = np.cumsum(np.r_[0.0, np.diff(t)] * sit.own_speed * np.cos(course0))
                own_e = np.cumsum(np.r_[0.0, np.diff(t)] * sit.own_speed * np.sin(course0))
                ck = sit.target_course[k] + dk
                tn = sit.target_north[k] + sit.target_speed[k] * np.cos(ck) * t
                te = sit.target_east[k] + sit.target_speed[k] * np.sin(ck) * t
                dist = np.hypot(tn - own_n, te - own_e)
                assert m.dcpa[i, k, j] == pytest.approx(dist.min(), abs=1.0)
                assert m.tcpa[i, k, j] == pytest.approx(t[np.argmin(dist)], abs=1.0)


def test_situation_rejects_non_finite_and_ragged_input():
    with pytest.raises(ValueError, match="non-finite"):
        TrackedSituation(0.0, 0.0, 6.0, 0.0, [1.0], [math.nan], [1.0], [0.0])
    with pytest.raises(ValueError, match="one length"):
        TrackedSituation(0.0, 0.0, 6.0, 0.0, [1.0, 2.0], [0.0], [1.0], [0.0])
    with pytest.raises(ValueError, match="own_speed"):
        TrackedSituation(0.0, 0.0, math.inf, 0.0, [], [], [], [])
    with pytest.raises(ValueError, match="target_speed"):
        TrackedSituation(0.0, 0.0, 6.0, 0.0, [1.0], [0.0], [-1.0], [0.0])


def test_two_leg_cpa_computes_the_first_leg_once_per_delay_with_identical_results():
    # cpa_after_delay computes the first leg once per distinct delay when the delay varies only
    # along the own-strategy axis (the colregs action space: one delay per speed level); each
    # element must be bit for bit what the direct broadcast gives.
    from navgame.models.kinematics import velocity
    from navgame.models.risk import _distinct_first_axis, cpa_after_delay
    rng = np.random.default_rng(7)
    s = strategy_set("colregs")
    own_v = velocity(6.0 * s.own_speed_factors[:, None, None], s.own_alterations[:, None, None])
    target_v = velocity(rng.uniform(2, 9, 14)[None, :, None] * s.target_speed_factors[None, None, :],
                        rng.uniform(0, 2 * math.pi, 14)[None, :, None] + s.target_alterations[None, None, :])
    rel_n, rel_e = (rng.uniform(-9000, 9000, 14)[None, :, None] for _ in range(2))
    v_now = velocity(6.0, 0.3)
    delay = 30.0 + np.abs(6.0 * s.own_speed_factors - 6.0)[:, None, None] / (2 * 0.0123)
    delays, rows = _distinct_first_axis(delay, rel_n, rel_e, target_v[0], target_v[1])
    assert delays.shape == (5, 1, 1)            # 65 rows, 5 speed levels
    np.testing.assert_array_equal(delays[rows], delay)
    got = cpa_after_delay(rel_n, rel_e, v_now, own_v, target_v, delay)
    # the direct broadcast: the delay as a full (I, K, J) array has no repeated first-axis rows
    full = np.broadcast_to(delay, got[0].shape).copy()
    full[:, 0, 0] += np.arange(full.shape[0]) * 0.0                   # same values, new array
    assert _distinct_first_axis(full, rel_n, rel_e, target_v[0], target_v[1]) is None
    direct = cpa_after_delay(rel_n, rel_e, v_now, own_v, target_v, full)
    for a, b in zip(got, direct):
        assert a.shape == b.shape == (65, 14, 39)
        np.testing.assert_array_equal(a, b)
    # a delay that varies along another axis than the first is computed directly
    assert _distinct_first_axis(np.ones((3, 2, 1)), rel_n) is None
    assert _distinct_first_axis(np.ones((3, 1, 1)), np.ones((3, 1, 1))) is None
    assert _distinct_first_axis(np.ones((3, 1, 1)), np.ones((2, 1, 1, 1))) is None   # more axes
    assert _distinct_first_axis(np.ones((3, 1, 1)), np.ones((1, 4, 2))) is not None
