"""Matrix game by LP (eq. 7), degenerate games, selection rules of G and NG (eq. 8), controller."""
import math

import numpy as np
import pytest

from navgame.models.game import (_keeping_worst_dcpa, CHOICES, FLAT_CODES, FLAT_REAL_PARAMETERS, ControllerParameters,
                                 GameController, acceptable_strategies, constraining_pairs, decide,
                                 dominated_columns,
                                 first_conflict_times, pure_strategy, solve_matrix_game,
                                 solve_pure_minimax)
from navgame.models.risk import RiskWeights, TrackedSituation, risk_matrix
from navgame.models.strategies import StrategySet, strategy_set
from navgame.models.units import knots_to_mps, nm_to_m

DS = nm_to_m(1.0)


def _check_optimal(matrix, solution, tol=1e-9):
    """Both strategies are probability vectors and optimal: Rᵀp <= v <= Rq, pᵀRq = v."""
    R = np.asarray(matrix, float)
    p, q, v = solution.row_strategy, solution.column_strategy, solution.value
    assert p.sum() == pytest.approx(1.0) and q.sum() == pytest.approx(1.0)
    assert (p >= 0).all() and (q >= 0).all()
    assert (R.T @ p <= v + tol).all() and (R @ q >= v - tol).all()
    assert p @ R @ q == pytest.approx(v, abs=tol)


# -- the LP on small games whose solution is known -------------------------------------------------
def test_matching_pennies_mixes_evenly():
    s = solve_matrix_game([[1.0, -1.0], [-1.0, 1.0]])
    assert s.value == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(s.row_strategy, [0.5, 0.5])
    np.testing.assert_allclose(s.column_strategy, [0.5, 0.5])


def test_known_mixed_game():
    # R = [[4, 1], [2, 3]], row minimises: p = (1/4, 3/4), q = (1/2, 1/2), v = 5/2.
    s = solve_matrix_game([[4.0, 1.0], [2.0, 3.0]])
    assert s.value == pytest.approx(2.5)
    np.testing.assert_allclose(s.row_strategy, [0.25, 0.75])
    np.testing.assert_allclose(s.column_strategy, [0.5, 0.5])


@pytest.mark.parametrize("reduce", [True, False])
def test_saddle_point(reduce):
    # Row maxima 3, 4 -> minimiser's upper value 3 (row 0); column minima 1, 3 -> lower value 3
    # (column 1): saddle point (0, 1), value 3, both pure.
    R = [[1.0, 3.0], [2.0, 4.0]]
    s = solve_matrix_game(R, reduce=reduce)
    assert s.value == pytest.approx(3.0)
    np.testing.assert_allclose(s.row_strategy, [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(s.column_strategy, [0.0, 1.0], atol=1e-12)


@pytest.mark.parametrize("reduce", [True, False])
def test_dominated_row_gets_no_weight(reduce):
    # Row 1 >= row 0 everywhere: the minimiser never plays it; rows 0 and 2 form
    # [[1, 2], [2, 1]] with value 1.5 and p = (1/2, 0, 1/2).
    R = [[1.0, 2.0], [3.0, 4.0], [2.0, 1.0]]
    s = solve_matrix_game(R, reduce=reduce)
    assert s.value == pytest.approx(1.5)
    np.testing.assert_allclose(s.row_strategy, [0.5, 0.0, 0.5], atol=1e-12)
    _check_optimal(R, s)


@pytest.mark.parametrize("reduce", [True, False])
def test_one_row_game(reduce):
    # 1 x n: the own ship has one strategy; the targets pick the largest risk.
    R = [[0.2, 0.7, 0.4, 0.7]]
    s = solve_matrix_game(R, reduce=reduce)
    assert s.value == pytest.approx(0.7)
    assert s.row_strategy.tolist() == [1.0]
    assert s.column_strategy[[0, 2]].sum() == pytest.approx(0.0, abs=1e-12)
    _check_optimal(R, s)


@pytest.mark.parametrize("reduce", [True, False])
def test_one_column_game(reduce):
    # n x 1 (one target keeping course: eq. 8 with K = 1): the smallest risk.
    R = [[0.5], [0.3], [0.9]]
    s = solve_matrix_game(R, reduce=reduce)
    assert s.value == pytest.approx(0.3)
    np.testing.assert_allclose(s.row_strategy, [0.0, 1.0, 0.0], atol=1e-12)
    assert s.column_strategy.tolist() == [1.0]


@pytest.mark.parametrize("reduce", [True, False])
def test_identical_columns_change_nothing(reduce):
    # A stationary target gives J identical columns (its course does not matter).
    base = np.array([[4.0, 1.0], [2.0, 3.0]])
    R = base[:, [0, 0, 1, 1, 1]]
    s = solve_matrix_game(R, reduce=reduce)
    assert s.value == pytest.approx(2.5)
    np.testing.assert_allclose(s.row_strategy, [0.25, 0.75])
    assert s.column_strategy[:2].sum() == pytest.approx(0.5)
    _check_optimal(R, s)


def test_constant_matrix():
    s = solve_matrix_game(np.full((3, 4), 0.25))
    assert s.value == pytest.approx(0.25)
    _check_optimal(np.full((3, 4), 0.25), s)


def test_reduction_is_exact_on_random_games():
    rng = np.random.default_rng(20231)
    for _ in range(50):
        R = rng.random((int(rng.integers(1, 8)), int(rng.integers(1, 30))))
        R[:, rng.integers(0, R.shape[1])] = R.max() + 0.1 * rng.random(R.shape[0])
        a, b = solve_matrix_game(R), solve_matrix_game(R, reduce=False)
        assert a.value == pytest.approx(b.value, abs=1e-12)
        _check_optimal(R, a)


def test_reduction_is_exact_on_wide_games_beyond_the_pairwise_limit():
    rng = np.random.default_rng(7)
    for _ in range(5):
        R = rng.random((6, 300))                      # most columns survive the first pass
        a, b = solve_matrix_game(R), solve_matrix_game(R, reduce=False)
        assert a.value == pytest.approx(b.value, abs=1e-12)
        _check_optimal(R, a)


def test_dominated_columns_mask():
    R = np.array([[1.0, 2.0, 2.0, 0.0, 3.0],
                  [1.0, 1.0, 1.0, 5.0, 0.5]])
    # col 0 <= col 1 (strictly in row 0); col 2 duplicates col 1 (later index dropped);
    # cols 1, 3 and 4 are not comparable with each other.
    assert dominated_columns(R).tolist() == [True, False, True, False, False]


def test_invalid_matrices_are_refused():
    with pytest.raises(ValueError, match="non-finite"):
        solve_matrix_game([[1.0, math.nan]])
    with pytest.raises(ValueError, match="non-empty"):
        solve_matrix_game(np.zeros((0, 3)))


def test_pure_strategy_ties_go_to_the_smaller_alteration():
    candidates = np.array([True, True, True, True])
    assert pure_strategy(np.array([0.1, 0.4, 0.4, 0.1]), candidates) == 1
    assert pure_strategy(np.array([0.1, 0.4 - 1e-12, 0.4, 0.1]), candidates) == 1
    assert pure_strategy(np.array([0.1, 0.4, 0.4, 0.1]), np.array([True, False, True, True])) == 2


# -- selection rules on situations -----------------------------------------------------------------
def _situation(targets, own_speed=12.0):
    """targets: (speed kn, course deg, distance nm, bearing deg); own ship at the origin on 000."""
    a = np.array(targets, dtype=float).reshape(-1, 4)
    return TrackedSituation(
        0.0, 0.0, knots_to_mps(own_speed), 0.0,
        nm_to_m(a[:, 2]) * np.cos(np.radians(a[:, 3])),
        nm_to_m(a[:, 2]) * np.sin(np.radians(a[:, 3])),
        knots_to_mps(a[:, 0]), np.radians(a[:, 1]))


HEAD_ON_6NM = [(12, 180, 6.0, 0)]                 # reciprocal course, dead ahead, TCPA 15 min
HEAD_ON_AND_CROSSING = [(12, 180, 6.0, 0), (10, 270, 5.0, 45)]


def _params(**kw):
    kw.setdefault("strategies", strategy_set("D"))
    return ControllerParameters(**kw)


def test_no_target_keeps_the_reference_course():
    d = decide(_situation([]), _params(reference_course=math.radians(30.0)))
    assert d.course_alteration == 0.0 and d.course_order == pytest.approx(math.radians(30.0))
    assert d.acceptable and d.fallback_level == 0 and d.most_dangerous is None


@pytest.mark.parametrize("algorithm", ["G", "NG"])
@pytest.mark.parametrize("targets", [
    [(12, 180, 30.0, 0)],     # head-on but 30 nm away: TCPA 75 min, beyond the 20 min horizon
    [(15, 180, 3.0, 180)],    # astern and running away: DCPA = range 3 nm > D_s under any pair
    [(12, 0, 3.0, 90)],       # abeam, same course and speed: distance stays 3 nm
])
def test_no_threat_means_no_alteration(algorithm, targets):
    # Every row is acceptable, so min-deviation takes the smallest alteration: 0.
    d = decide(_situation(targets), _params(algorithm=algorithm))
    assert d.course_alteration == 0.0 and d.acceptable and d.fallback_level == 0


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_head_on_target_gives_a_starboard_alteration(algorithm):
    # Keeping course, the reciprocal target passes at DCPA 0 in 15 min (inside the horizon), so
    # alteration 0 is not acceptable; the smallest acceptable alteration is to starboard and
    # passes the target at no less than D_s under every assumed target strategy (course keeping
    # for NG, all of them for G), while the next smaller alteration fails for some of them.
    sit = _situation(HEAD_ON_6NM)
    params = _params(algorithm=algorithm)
    d = decide(sit, params)
    assert d.course_alteration > 0.0 and d.acceptable and d.fallback_level == 0
    m = risk_matrix(sit, params.strategies, 0.0, params.safe_distance, params.safe_time)
    keeping_only = algorithm == "NG"
    dcpa = m.assumed(m.dcpa, keeping_only)
    constraining = m.assumed(m.tcpa, keeping_only) <= params.decision_horizon
    assert (dcpa[d.strategy_index][constraining[d.strategy_index]] >= DS).all()
    previous = d.strategy_index - 1
    assert (dcpa[previous][constraining[previous]] < DS).any()
    assert m.dcpa[0, 0, m.course_keeping_index] == pytest.approx(0.0, abs=1e-6)
    assert d.course_order == pytest.approx(d.course_alteration)
    assert d.most_dangerous == 0 and d.max_risk == pytest.approx(
        m.game_matrix(algorithm == "NG")[d.strategy_index].max())


@pytest.mark.parametrize("set_name", "ABCDE")
@pytest.mark.parametrize("targets", [HEAD_ON_6NM, HEAD_ON_AND_CROSSING])
def test_game_control_alters_at_least_as_much_as_non_game(set_name, targets):
    # G's candidates (acceptable against every target strategy, else against course keeping)
    # are a subset of NG's acceptable set, so the smallest / game-chosen one is >= NG's choice.
    sit = _situation(targets)
    g = decide(sit, _params(algorithm="G", strategies=strategy_set(set_name)))
    ng = decide(sit, _params(algorithm="NG", strategies=strategy_set(set_name)))
    assert ng.fallback_level == 0
    assert g.course_alteration >= ng.course_alteration
    assert g.fallback_level in (0, 1)


def test_fallback_a_stays_safe_against_course_keeping_targets():
    # Head-on at 3 nm with set D: every own strategy can be met by some target alteration of
    # +-30 deg inside D_s, so nothing is acceptable against all columns; G falls back to the
    # strategies acceptable against course-keeping targets and plays the game among them.
    sit = _situation([(12, 180, 3.0, 0)])
    params = _params(algorithm="G", hedge="game")       # the article's rule: the game at level 1
    m = risk_matrix(sit, params.strategies, 0.0, params.safe_distance, params.safe_time)
    assert not acceptable_strategies(m, DS, params.decision_horizon, False).any()
    keeping = acceptable_strategies(m, DS, params.decision_horizon, True)
    d = decide(sit, params)
    assert (d.fallback_level, d.acceptable) == (1, False)
    assert keeping[d.strategy_index] and d.candidates.tolist() == keeping.tolist()
    assert d.own_strategy[~keeping].sum() == 0.0
    assert d.strategy_index == pure_strategy(d.own_strategy, keeping)
    ng = decide(sit, _params(algorithm="NG"))
    assert ng.fallback_level == 0 and d.course_alteration >= ng.course_alteration


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_fallback_b_when_already_inside_the_safe_distance(algorithm):
    # 0.5 nm ahead on a reciprocal course: no alteration passes at D_s = 1 nm any more.
    d = decide(_situation([(12, 180, 0.5, 0)]), _params(algorithm=algorithm, fallback="game"))
    assert (d.fallback_level, d.acceptable) == (2, False)
    assert d.candidates.all() and d.strategy_index == pure_strategy(d.own_strategy, d.candidates)


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_min_risk_plays_the_game_solution_on_the_acceptable_set(algorithm):
    sit = _situation(HEAD_ON_AND_CROSSING)
    d = decide(sit, _params(algorithm=algorithm, selection="min-risk"))
    assert d.strategy_index == pure_strategy(d.own_strategy, d.candidates)
    assert d.candidates[d.strategy_index]
    dev = decide(sit, _params(algorithm=algorithm))
    assert d.course_alteration >= dev.course_alteration   # min-deviation takes the smallest
    assert d.fallback_level == dev.fallback_level


def test_non_game_control_is_eq_8_min_max_over_targets():
    # NG: one column per target (course keeping). With one target the game is n x 1, so the
    # value is min_i r_k exactly, and min-risk plays that row.
    sit = _situation([(10, 270, 5.0, 45)])
    params = _params(algorithm="NG", selection="min-risk")
    m = risk_matrix(sit, params.strategies, 0.0, params.safe_distance, params.safe_time)
    R = m.game_matrix(course_keeping_only=True)
    assert R.shape == (13, 1)
    d = decide(sit, params)
    acceptable = acceptable_strategies(m, DS, params.decision_horizon, True)
    assert d.game_value == pytest.approx(R[acceptable, 0].min())
    assert d.strategy_index == np.flatnonzero(acceptable)[np.argmin(R[acceptable, 0])]
    assert d.target_strategy.shape == (1, 1)


@pytest.mark.parametrize("selection", ["min-risk", "min-deviation"])
def test_non_game_value_is_eq_8_in_pure_strategies(selection):
    # NG with two targets present at once: the risk of row i is that of its most dangerous
    # target, and the value is min_i max_k r_k over the candidates (no mixing against targets
    # that simply keep course). The mixed value of the same matrix can only be smaller.
    sit = _situation(HEAD_ON_AND_CROSSING)
    params = _params(algorithm="NG", selection=selection)
    d = decide(sit, params)
    m = risk_matrix(sit, params.strategies, 0.0, params.safe_distance, params.safe_time)
    R = m.game_matrix(True)[d.candidates]
    assert d.game_value == pytest.approx(R.max(axis=1).min(), rel=1e-15)
    assert solve_matrix_game(R).value <= d.game_value + 1e-12
    assert d.own_strategy.max() == 1.0 and d.target_strategy.shape == (2, 1)
    if selection == "min-risk":
        assert d.max_risk == pytest.approx(d.game_value)


def test_pure_minimax_ties_go_to_the_smaller_alteration():
    s = solve_pure_minimax([[0.5, 0.3], [0.2, 0.5], [0.5, 0.1]])   # every row max is 0.5
    assert s.value == 0.5 and s.row_strategy.tolist() == [1.0, 0.0, 0.0]
    assert s.column_strategy.tolist() == [1.0, 0.0]


def test_course_order_wraps_around_north():
    d = decide(_situation(HEAD_ON_6NM), _params(reference_course=math.radians(350.0)))
    assert 0.0 <= d.course_order < 2 * math.pi
    assert d.course_order == pytest.approx(math.radians(350.0) + d.course_alteration - 2 * math.pi)


def test_most_dangerous_target_is_the_largest_risk_of_the_chosen_row():
    sit = _situation(HEAD_ON_AND_CROSSING + [(12, 0, 9.0, 180)])
    params = _params(algorithm="G")
    d = decide(sit, params)
    m = risk_matrix(sit, params.strategies, 0.0, params.safe_distance, params.safe_time)
    row = m.risk[d.strategy_index]                       # (K, J)
    assert d.most_dangerous == int(np.unravel_index(np.argmax(row), row.shape)[0])
    assert d.max_risk == pytest.approx(row.max())


# -- parameters and the multi-stage controller -------------------------------------------------
@pytest.mark.parametrize("field,value", [("algorithm", "X"), ("selection", "fastest"),
                                         ("safe_distance", 0.0), ("safe_time", -1.0),
                                         ("decision_period", math.nan),
                                         ("decision_horizon", 0.0), ("advance_time", -5.0),
                                         ("reference_course", math.inf)])
def test_invalid_parameters_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        ControllerParameters(**{field: value})


def test_controller_decides_every_period_and_holds_in_between():
    ctrl = GameController(_params(decision_period=60.0))
    sit = _situation(HEAD_ON_6NM)
    assert ctrl.course_order == 0.0 and ctrl.last_decision is None
    decided = [t for t in range(0, 181) if ctrl.update(float(t), sit) is not None]
    assert decided == [0, 60, 120, 180] and ctrl.decision_count == 4
    assert ctrl.course_order == pytest.approx(ctrl.last_decision.course_alteration)


def test_controller_grid_tolerates_accumulated_step_round_off():
    ctrl = GameController(_params(decision_period=1.0))
    sit = _situation([])
    t, decided = 0.0, []
    for _ in range(31):
        if ctrl.update(t, sit) is not None:
            decided.append(round(t, 6))
        t += 0.1                                          # 10 * 0.1 != 1.0 in binary
    assert decided == [0.0, 1.0, 2.0, 3.0]


def test_controller_skips_missed_grid_points_without_catching_up():
    ctrl = GameController(_params(decision_period=60.0))
    sit = _situation([])
    assert [ctrl.update(t, sit) is not None for t in (0.0, 250.0, 260.0, 300.0)] == \
        [True, True, False, True]


def test_custom_weights_change_the_game_value():
    sit = _situation(HEAD_ON_6NM)
    a = decide(sit, _params())
    b = decide(sit, _params(weights=RiskWeights(0.5, 0.5, 0.1)))
    assert b.game_value > a.game_value                   # smaller range weight -> larger risk


def test_custom_strategy_set_is_used():
    s = StrategySet.from_degrees(90.0, 30.0, 0.0, 5.0)
    d = decide(_situation(HEAD_ON_6NM), _params(strategies=s))
    assert round(math.degrees(d.course_alteration)) in (30, 60, 90)
    assert d.own_strategy.shape == (4,)


def test_safe_distance_margin_tightens_acceptability_only():
    # A stationary target 1.02 nm to starboard of the track, 4 nm ahead: keeping course passes at
    # 1.02 nm, acceptable for D_s = 1 nm; with a 0.05 nm margin it is not, so NG alters. The
    # risk of eq. (6) is the same either way (it uses D_s).
    situation = TrackedSituation(0.0, 0.0, knots_to_mps(12.0), 0.0,
                                 [nm_to_m(4.0)], [nm_to_m(1.02)], [0.0], [0.0])
    plain = decide(situation, ControllerParameters(algorithm="NG", strategies=strategy_set("D")))
    margin = decide(situation, ControllerParameters(algorithm="NG", strategies=strategy_set("D"),
                                                    safe_distance_margin=nm_to_m(0.05)))
    assert plain.course_alteration == 0.0 and plain.acceptable
    assert margin.course_alteration > 0.0 and margin.acceptable
    assert math.isfinite(margin.max_risk)
    with pytest.raises(ValueError, match="safe_distance_margin"):
        ControllerParameters(safe_distance_margin=-1.0)


def test_margin_does_not_apply_to_a_receding_target_already_past():
    # A target 1.02 nm abeam and opening: its DCPA is the present range (TCPA = 0), which no
    # alteration can improve; with the margin applied to it every strategy would be refused.
    situation = TrackedSituation(0.0, 0.0, knots_to_mps(12.0), 0.0,
                                 [-nm_to_m(0.2)], [nm_to_m(1.02)], [0.0], [0.0])
    decision = decide(situation, ControllerParameters(algorithm="NG", strategies=strategy_set("D"),
                                                      safe_distance_margin=nm_to_m(0.05)))
    assert decision.acceptable and decision.course_alteration == 0.0


# -- fallback (b): the game solution or max-dcpa ---------------------------------------------------
OWN_COURSE_0134 = math.radians(269.0)


def _trafficgen_0134():
    """The start of tg_crossing_give_way_0134 (own ship 15.8 kn on 269 deg; a 22 kn target
    3.96 nm off on true bearing 3.15 deg, course 227.81 deg, DCPA 0.08 nm, TCPA 16.4 min): no
    starboard alteration (set E: 0-60 deg) reaches D_s."""
    b = math.radians(3.1493)
    r = nm_to_m(3.9634)
    return TrackedSituation(0.0, 0.0, knots_to_mps(15.8), OWN_COURSE_0134, np.array([r * math.cos(b)]),
                            np.array([r * math.sin(b)]), np.array([knots_to_mps(22.0)]),
                            np.array([math.radians(227.81)]))


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_max_dcpa_fallback_takes_the_strategy_with_the_largest_smallest_dcpa(algorithm):
    sit = _trafficgen_0134()
    kw = dict(algorithm=algorithm, strategies=strategy_set("E"), reference_course=OWN_COURSE_0134,
              safe_distance_margin=nm_to_m(0.05))
    game = decide(sit, _params(fallback="game", **kw))
    safe = decide(sit, _params(fallback="max-dcpa", **kw))
    assert game.fallback_level == safe.fallback_level == 2
    matrix = risk_matrix(sit, strategy_set("E"), OWN_COURSE_0134, DS, 360.0, RiskWeights())
    dcpa = matrix.assumed(matrix.dcpa, True).min(axis=1)
    assert dcpa[safe.strategy_index] == pytest.approx(dcpa.max(), abs=1.0)
    # the game solution holds (nearly) the course onto the target; max-dcpa turns away
    assert dcpa[safe.strategy_index] > dcpa[game.strategy_index] + 100.0
    assert safe.course_alteration > game.course_alteration


def test_fallback_is_validated():
    with pytest.raises(ValueError, match="fallback"):
        ControllerParameters(fallback="pray")


# -- navgame's rule when nothing is acceptable against every target strategy ----------------------
#: Table 1 (seed 2) after 10 min under NG with the max-dcpa fallback, as the ArpaTracker saw it:
#: own ship (north, east m; speed m/s; course rad), then the tracked targets k: north, east,
#: speed, course. No alteration 0-60 deg keeps D_s against the course-keeping targets.
TABLE1_SEED2_T600 = ((3127.2, 1803.8, 6.1672, 0.70827), {
    1: (18624.8, 4449.5, 4.4875, 3.57978), 2: (7530.4, 1299.4, 9.1985, 4.46936),
    3: (8809.1, -7218.1, 6.1529, 3.13392), 4: (7358.9, 1838.1, 0.1296, 3.17386),
    5: (12852.5, 808.5, 3.1344, 0.5634), 6: (-7.6, -9065.2, 0.146, 2.4631),
    7: (3269.7, 9179.7, 4.015, 6.26206), 8: (13809.3, 10149.6, 9.2706, 5.82499),
    9: (8302.9, 11281.2, 7.8021, 6.28142), 10: (16224.4, -1942.4, 6.6536, 0.06259),
    11: (12152.6, 6739.8, 0.079, 1.90314), 12: (16450.0, 8593.9, 6.2148, 6.27952),
    13: (17399.3, -8977.1, 3.0398, 0.01436), 14: (17564.8, 1750.3, 2.5977, 0.05746)})


def _table1_t600():
    own, targets = TABLE1_SEED2_T600
    rows = np.array(list(targets.values()))
    return TrackedSituation(*own, rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3])


def _table1_params(**kw):
    return ControllerParameters(**{**dict(algorithm="NG", strategies=strategy_set("E"),
                                          safe_distance_margin=nm_to_m(0.05),
                                          decision_horizon=1800.0), **kw})


def test_latest_conflict_clears_the_imminent_target_before_the_far_one():
    # The mechanism of G's and NG's Table 1 violations under max-dcpa (docs/safe_game_control.md):
    # max-dcpa weighs the stationary target 4 (conflict in ~11 min) like target 11 (~28 min away)
    # and turns 20 deg, leaving target 4 at 0.75 nm; latest-conflict clears target 4 first.
    sit = _table1_t600()
    latest = decide(sit, _table1_params(fallback="latest-conflict"))
    max_dcpa = decide(sit, _table1_params(fallback="max-dcpa"))
    assert latest.fallback_level == max_dcpa.fallback_level == 2
    assert (latest.chosen_by, max_dcpa.chosen_by) == ("latest-conflict", "max-dcpa")
    target4 = list(TABLE1_SEED2_T600[1]).index(4)
    assert max_dcpa.predicted_dcpa[target4] < nm_to_m(0.8)
    assert latest.predicted_dcpa[target4] >= DS
    matrix = risk_matrix(sit, strategy_set("E"), 0.0, DS, 360.0, RiskWeights())
    first = first_conflict_times(matrix, DS, nm_to_m(0.05))
    assert first[latest.strategy_index] >= first.max() - 60.0 > 25 * 60.0
    assert first[max_dcpa.strategy_index] < 12 * 60.0


def test_latest_conflict_takes_the_largest_distance_among_equally_urgent_strategies():
    # 0.5 nm ahead on a reciprocal course: every strategy is in conflict now (TCPA within one
    # decision period), so the rule falls to the largest smallest DCPA, like max-dcpa
    sit = _situation([(12, 180, 0.5, 0)])
    latest, max_dcpa = (decide(sit, _params(fallback=f)) for f in ("latest-conflict", "max-dcpa"))
    assert latest.fallback_level == 2 and latest.strategy_index == max_dcpa.strategy_index


def test_robust_hedge_takes_the_largest_worst_case_distance_of_the_safe_strategies():
    # head-on at 3 nm, set D: nothing is safe against every +-30 deg target manoeuvre (level 1)
    sit = _situation([(12, 180, 3.0, 0)])
    params = _params(algorithm="G")
    robust = decide(sit, params)
    assert (robust.fallback_level, robust.chosen_by) == (1, "robust")
    m = risk_matrix(sit, params.strategies, 0.0, params.safe_distance, params.safe_time)
    keeping = acceptable_strategies(m, DS, params.decision_horizon, True)
    constraining = constraining_pairs(m.tcpa, params.decision_horizon)
    worst = np.where(constraining, m.dcpa, np.inf).min(axis=(1, 2))
    assert keeping[robust.strategy_index]
    assert worst[robust.strategy_index] == pytest.approx(worst[keeping].max(), abs=1.0)
    others = {h: decide(sit, _params(algorithm="G", hedge=h)) for h in ("game", "course-keeping")}
    assert others["course-keeping"].strategy_index == int(np.flatnonzero(keeping)[0])
    assert all(worst[robust.strategy_index] >= worst[d.strategy_index] for d in others.values())


def test_robust_hedge_prefers_strategies_with_room_against_course_keeping_targets():
    # a fast target 5 nm ahead, 20 deg to starboard, on a reciprocal course (level 1 in set D):
    # with robust_margin the hedge chooses among the candidates whose smallest DCPA against
    # course keeping clears D_s + margin by that much, among all when none does
    sit = _situation([(16, 180, 5.0, 20)])
    loose = decide(sit, _params(algorithm="G", robust_margin=0.0))
    assert (loose.fallback_level, loose.chosen_by) == (1, "robust")
    m = risk_matrix(sit, strategy_set("D"), 0.0, DS, 360.0, RiskWeights())
    keeping_worst = _keeping_worst_dcpa(m, ControllerParameters().decision_horizon)
    room = keeping_worst[loose.strategy_index] - DS
    wider = loose.candidates & (keeping_worst > DS + room + 1.0)
    assert room > 1.0 and wider.any()     # a candidate with more room than the loose choice
    kept = decide(sit, _params(algorithm="G", robust_margin=room - 0.5))
    assert (kept.strategy_index, kept.chosen_by) == (loose.strategy_index, "robust")
    narrower = decide(sit, _params(algorithm="G", robust_margin=room + 0.5))
    assert narrower.chosen_by == "robust" and narrower.strategy_index != loose.strategy_index
    assert wider[narrower.strategy_index]
    none = decide(sit, _params(algorithm="G", robust_margin=1e6))    # no candidate has the room
    assert (none.strategy_index, none.chosen_by) == (loose.strategy_index, "robust")
    with pytest.raises(ValueError, match="robust_margin"):
        ControllerParameters(robust_margin=-1.0)


def _crossing_from_port(tcpa_s: float):
    """Own ship on 000 at 13 kn; a target 1.3 x faster on 075 meeting it at CPA 0 after ``tcpa_s``
    (the benchmark's crossing_stand_on_x075_k13_t20 a minute in, turned to 000)."""
    own_v = np.array([knots_to_mps(13.0), 0.0])
    target_v = knots_to_mps(16.9) * np.array([math.cos(math.radians(75.0)), math.sin(math.radians(75.0))])
    north, east = -(target_v - own_v) * tcpa_s
    return TrackedSituation(0.0, 0.0, knots_to_mps(13.0), 0.0, np.array([north]), np.array([east]),
                            np.array([knots_to_mps(16.9)]), np.array([math.radians(75.0)]))


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_an_alteration_that_only_postpones_a_close_approach_is_not_acceptable(algorithm):
    # The route meets the target in 19 min (inside the 20-min horizon). A small starboard
    # alteration slows the closing until its TCPA is past the horizon, DCPA still far below D_s:
    # with horizon_scope "pair" that counts as acceptable (and the own ship creeps 5 deg a
    # minute into the encounter); with "target" (default) it does not, and the own ship takes
    # the alteration that passes furthest.
    sit, strategies = _crossing_from_port(19 * 60.0), strategy_set("E")
    horizon = 20 * 60.0
    pair = decide(sit, ControllerParameters(algorithm=algorithm, horizon_scope="pair", strategies=strategies))
    chosen = pair.strategy_index
    assert pair.fallback_level == 0 and 0 < chosen
    assert pair.predicted_dcpa[0] < 0.5 * DS and pair.predicted_tcpa[0] > horizon
    target = decide(sit, ControllerParameters(algorithm=algorithm, strategies=strategies))
    m = risk_matrix(sit, strategies, 0.0, DS, 360.0)
    keeping = m.dcpa[:, 0, m.course_keeping_index]
    assert target.fallback_level == 2 and target.chosen_by == "max-dcpa"
    assert target.predicted_dcpa[0] == pytest.approx(keeping.max(), abs=1.0)
    assert target.predicted_dcpa[0] > max(0.7 * DS, 1.5 * pair.predicted_dcpa[0])


def test_a_decision_reports_what_the_log_needs():
    sit = _situation(HEAD_ON_AND_CROSSING)
    for algorithm in ("G", "NG"):
        params = _params(algorithm=algorithm)
        d = decide(sit, params)
        m = risk_matrix(sit, params.strategies, 0.0, params.safe_distance, params.safe_time)
        assert d.acceptable_keeping == int(acceptable_strategies(m, DS, params.decision_horizon, True).sum())
        assert d.acceptable_all == (int(acceptable_strategies(m, DS, params.decision_horizon, False).sum())
                                    if algorithm == "G" else d.acceptable_keeping)
        j0 = params.strategies.course_keeping_index
        assert d.predicted_dcpa.tolist() == m.dcpa[d.strategy_index, :, j0].tolist()
        assert d.predicted_tcpa.tolist() == m.tcpa[d.strategy_index, :, j0].tolist()
        assert d.chosen_by in CHOICES and d.chosen_by == "min-deviation"
    assert decide(_situation([]), _params()).chosen_by == "no-threat"


def test_flat_parameters_round_trip_with_codes_from_the_choice_tuples():
    values = {name: 0.5 for name in FLAT_REAL_PARAMETERS}
    values.update(own_max_alteration=math.radians(60), own_alteration_step=math.radians(5),
                  target_max_alteration=math.radians(30), target_alteration_step=math.radians(30),
                  safe_distance=DS, safe_time=360.0, decision_period=60.0, decision_horizon=1200.0,
                  own_port_max_alteration=math.radians(30), own_min_speed=0.5, own_speed_step=0.25,
                  target_min_speed=1.0, target_speed_step=0.25, reference_speed=6.0,
                  stand_on_release_range=3704.0, hold_cost=0.5,
                  release_lookahead=120.0)
    for name, choices in FLAT_CODES.items():
        for code, choice in enumerate(choices):
            params = ControllerParameters.from_flat({**values, **{n: 0 for n in FLAT_CODES}, name: code})
            assert getattr(params, name) == choice
    with pytest.raises(ValueError, match="hedge = 3"):
        ControllerParameters.from_flat({**values, **{n: 0 for n in FLAT_CODES}, "hedge": 3})
    assert ControllerParameters().fallback == "time-ordered" and ControllerParameters().hedge == "robust"


def test_time_ordered_keeps_max_dcpa_when_latest_conflict_only_delays_the_same_conflict():
    # One crossing target that no starboard alteration clears (tg_crossing_give_way_0134): the
    # conflict cannot be solved, only delayed. latest-conflict delays it by holding the course
    # onto the target (DCPA 0.08 nm, 16 min later); time-ordered keeps max-dcpa's 60 deg turn.
    kw = dict(algorithm="NG", strategies=strategy_set("E"), reference_course=OWN_COURSE_0134,
              safe_distance_margin=nm_to_m(0.05))
    sit = _trafficgen_0134()
    ordered, max_dcpa, latest = (decide(sit, _params(fallback=f, **kw))
                                 for f in ("time-ordered", "max-dcpa", "latest-conflict"))
    assert ordered.fallback_level == 2 and ordered.chosen_by == "max-dcpa"
    assert ordered.strategy_index == max_dcpa.strategy_index
    assert latest.predicted_dcpa[0] < nm_to_m(0.1) < nm_to_m(0.8) < ordered.predicted_dcpa[0]
    assert ControllerParameters().fallback == "time-ordered"


def test_time_ordered_takes_latest_conflict_where_it_clears_the_imminent_target():
    # Table 1 at 10 min: latest-conflict's strategy clears target 4, max-dcpa's first conflict
    sit = _table1_t600()
    ordered = decide(sit, _table1_params())
    latest = decide(sit, _table1_params(fallback="latest-conflict"))
    assert ordered.chosen_by == "latest-conflict" and ordered.strategy_index == latest.strategy_index
    target4 = list(TABLE1_SEED2_T600[1]).index(4)
    assert ordered.predicted_dcpa[target4] >= DS


def test_hysteresis_keeps_the_order_in_force_while_it_is_nearly_as_good():
    # head-on at 3 nm, set D: G is at level 1 (robust); another strategy safe against course
    # keeping, held from the previous decision, is kept exactly when its worst-case DCPA is within
    # the hysteresis of the robust strategy's
    sit = _situation([(12, 180, 3.0, 0)])
    base = _params(algorithm="G", hysteresis=0.0)
    robust = decide(sit, base)
    assert (robust.fallback_level, robust.chosen_by) == (1, "robust")
    m = risk_matrix(sit, base.strategies, 0.0, base.safe_distance, base.safe_time)
    worst = np.where(constraining_pairs(m.tcpa, base.decision_horizon), m.dcpa, np.inf).min(axis=(1, 2))
    others = [i for i in np.flatnonzero(robust.candidates) if worst[i] < worst[robust.strategy_index] - 2.0]
    assert others, "the situation must offer a worse candidate to hold"
    previous = others[0]
    gap = worst[robust.strategy_index] - worst[previous]
    held = decide(sit, _params(algorithm="G", hysteresis=gap + 1.0), previous=previous)
    assert (held.strategy_index, held.chosen_by, held.fallback_level) == (previous, "held", 1)
    moved = decide(sit, _params(algorithm="G", hysteresis=gap - 1.0), previous=previous)
    assert (moved.strategy_index, moved.chosen_by) == (robust.strategy_index, "robust")
    assert decide(sit, _params(algorithm="G", hysteresis=0.0), previous=previous).chosen_by == "robust"
    # a previous order that is no longer safe against course keeping is never held
    unsafe = int(np.flatnonzero(~robust.candidates)[0])
    assert decide(sit, _params(algorithm="G", hysteresis=1e6), previous=unsafe).strategy_index == robust.strategy_index
    # level 0 takes the smallest acceptable alteration whatever was in force
    far = _situation(HEAD_ON_6NM)
    assert decide(far, _params(algorithm="NG", hysteresis=1e6), previous=3).chosen_by == "min-deviation"


def test_the_hysteresis_default_depends_on_the_rules_and_is_off_against_a_pursuer():
    """Unset, the hysteresis is 0.05 nm with the article's reading and 0 with the Rules (the
    flat form's -1 asks for that default); given, it is kept. Against a target played as a
    pursuer the order in force is not held: the same previous row that a 1e6-m hysteresis
    holds against the head-on ship is dropped once the ship is taken for a pursuer."""
    assert ControllerParameters().hysteresis == pytest.approx(nm_to_m(0.05))
    assert ControllerParameters(rules="colregs").hysteresis == 0.0
    assert ControllerParameters(hysteresis=0.0).hysteresis == 0.0
    flat = {name: 0.5 for name in FLAT_REAL_PARAMETERS} | {name: 0 for name in FLAT_CODES}
    flat |= {"own_max_alteration": math.radians(60), "own_alteration_step": math.radians(5),
             "target_max_alteration": math.radians(30), "target_alteration_step": math.radians(30),
             "safe_distance": DS, "safe_time": 360.0, "decision_period": 60.0, "decision_horizon": 1200.0,
             "own_min_speed": 1.0, "target_min_speed": 1.0, "stand_on_release_range": 3704.0,
             "release_lookahead": 120.0, "own_port_max_alteration": 0.0, "own_speed_step": 0.25,
             "target_speed_step": 0.25}
    assert ControllerParameters.from_flat(flat | {"hysteresis": -1.0}).hysteresis == pytest.approx(nm_to_m(0.05))
    assert ControllerParameters.from_flat(flat | {"hysteresis": 10.0}).hysteresis == 10.0
    sit = _situation([(12, 180, 3.0, 0)])
    params = _params(algorithm="G", hysteresis=1e6)
    robust = decide(sit, params)
    previous = int(next(i for i in np.flatnonzero(robust.candidates) if i != robust.strategy_index))
    route = np.array([math.pi])
    assert decide(sit, params, previous=previous, closing=np.array([False]),
                  route_courses=route).chosen_by == "held"
    assert decide(sit, params, previous=previous, closing=np.array([True]),
                  route_courses=route).chosen_by != "held"


def test_the_controller_holds_from_its_own_previous_decision_only_after_a_threat(monkeypatch):
    import navgame.models.game as game
    seen, real = [], game.decide

    def spy(situation, params, previous=None, held_row=None, *args):
        seen.append(previous)
        return real(situation, params, previous, held_row, *args)

    monkeypatch.setattr(game, "decide", spy)
    ctrl = GameController(_params(algorithm="G"))
    ctrl.update(0.0, TrackedSituation(0.0, 0.0, 6.0, 0.0, [], [], [], []))     # no threat
    first = ctrl.update(60.0, _situation([(12, 180, 3.0, 0)]))
    ctrl.update(120.0, _situation([(12, 180, 2.9, 0)]))
    assert seen == [None, None, first.strategy_index]   # nothing is held after "no-threat"
    with pytest.raises(ValueError, match="hysteresis"):
        ControllerParameters(hysteresis=-1.0)
