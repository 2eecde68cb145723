"""Strategy sets: Table 2 of Lisowski 2023 exactly, custom progressions validated."""
import math

import numpy as np
import pytest

from navgame.models.strategies import STRATEGY_SETS, StrategySet, strategy_set

# set: (own alterations deg, target alterations deg, n = i + j) from docs/architecture.md §4 /
# article Table 2
TABLE_2 = {
    "A": ([0, 60], [-30, 0, 30], 5),
    "B": ([0, 30, 60], [-30, 0, 30], 6),
    "C": ([0, 20, 40, 60], [-30, 0, 30], 7),
    "D": (list(range(0, 61, 5)), [-30, 0, 30], 16),
    "E": (list(range(0, 61, 5)), list(range(-60, 61, 5)), 38),
}


@pytest.mark.parametrize("name", sorted(TABLE_2))
def test_table_2_sets_exactly(name):
    own_deg, target_deg, n = TABLE_2[name]
    s = strategy_set(name)
    np.testing.assert_allclose(np.rad2deg(s.own_alterations), own_deg, atol=1e-12)
    np.testing.assert_allclose(np.rad2deg(s.target_alterations), target_deg, atol=1e-12)
    assert (s.own_count, s.target_count, s.strategy_count) == (len(own_deg), len(target_deg), n)
    assert s.name == name


@pytest.mark.parametrize("name", sorted(TABLE_2))
def test_zero_alterations_are_exact(name):
    s = strategy_set(name)
    assert s.own_alterations[0] == 0.0
    assert s.target_alterations[s.course_keeping_index] == 0.0
    assert np.all(np.diff(s.own_alterations) > 0) and np.all(np.diff(s.target_alterations) > 0)


def test_set_e_is_13_by_25():
    s = STRATEGY_SETS["E"]
    assert (s.own_count, s.target_count) == (13, 25)


def test_lookup_is_case_insensitive_and_rejects_unknown_names():
    assert strategy_set(" d ") is STRATEGY_SETS["D"]
    with pytest.raises(ValueError, match="strategy_set = 'F'"):
        strategy_set("F")


def test_custom_progression_in_degrees():
    s = StrategySet.from_degrees(90.0, 15.0, 0.0, 10.0)
    np.testing.assert_allclose(np.rad2deg(s.own_alterations), [0, 15, 30, 45, 60, 75, 90])
    assert s.target_count == 1 and s.target_alterations.tolist() == [0.0]   # course keeping only


def test_own_max_zero_leaves_only_the_reference_course():
    s = StrategySet(0.0, math.radians(5.0), math.radians(30.0), math.radians(30.0))
    assert s.own_alterations.tolist() == [0.0]


@pytest.mark.parametrize("fields,name", [
    ((math.radians(60), 0.0, 0.5, 0.5), "own_alteration_step"),
    ((math.radians(60), -0.1, 0.5, 0.5), "own_alteration_step"),
    ((math.radians(60), math.radians(7), 0.5, 0.5), "own_max_alteration"),      # 60/7 not whole
    ((-0.1, 0.1, 0.5, 0.5), "own_max_alteration"),
    ((4.0, 1.0, 0.5, 0.5), "own_max_alteration"),                                # > pi
    ((math.nan, 0.1, 0.5, 0.5), "own_max_alteration"),
    ((0.5, 0.5, 0.5, math.inf), "target_alteration_step"),
    ((0.5, 0.5, 0.5, 0.2), "target_max_alteration"),
    ((0.5, 0.5, 0.5, 0.0), "target_alteration_step"),
])
def test_invalid_progressions_name_the_field(fields, name):
    with pytest.raises(ValueError, match=name):
        StrategySet(*fields)


def test_more_than_180_steps_are_refused_naming_the_field():
    """Found by fuzzing the FMU: own_alteration_step = 5e-324 rad (or 1e-5) asked for 10^5 ...
    10^320 strategies and a decision that never ended; at most 180 steps per progression."""
    from navgame.models.strategies import MAX_STEPS
    assert MAX_STEPS == 180
    finest = StrategySet(math.pi, math.pi / 180, math.pi, math.pi / 180)
    assert (finest.own_count, finest.target_count) == (181, 361)
    for fields, name in (((1.0, 1e-5, 0.5, 0.5), "own_max_alteration"),
                         ((0.5, 0.5, 2.28e-318, 5e-324), "target_max_alteration"),
                         ((math.pi, math.pi / 181, 0.5, 0.5), "own_max_alteration")):
        with pytest.raises(ValueError, match=f"{name}.*at most 180 steps"):
            StrategySet(*fields)


def test_the_colregs_action_space_has_both_sides_and_speed_levels():
    s = strategy_set("colregs")
    assert (s.own_count, s.target_count) == (13 * 5, 13 * 3)
    assert (s.own_alterations[0], s.own_speed_factors[0]) == (0.0, 1.0)        # row 0: the route
    assert s.own_alterations.min() == pytest.approx(-math.radians(60.0))
    assert sorted(set(np.round(s.own_speed_factors, 12))) == [0.0, 0.25, 0.5, 0.75, 1.0]
    j0 = s.course_keeping_index
    assert (s.target_alterations[j0], s.target_speed_factors[j0]) == (0.0, 1.0)
    assert sorted(set(s.target_speed_factors)) == [0.0, 0.5, 1.0]
    pairs = set(zip(np.round(s.own_alterations, 9), s.own_speed_factors))
    assert len(pairs) == s.own_count                                            # no duplicates
    assert s.changes_speed and not strategy_set("E").changes_speed


def test_own_strategies_are_ordered_by_manoeuvre_cost_ties_to_full_speed_then_starboard():
    s = StrategySet.from_degrees(60, 10, 0, 10, own_port_max_deg=60, own_min_speed=0.5, own_speed_step=0.5)
    cost = np.abs(s.own_alterations) + s.speed_cost * (1.0 - s.own_speed_factors)
    assert (np.diff(cost) >= -1e-12).all()
    thirty = [(round(math.degrees(a)), f) for a, f in zip(s.own_alterations, s.own_speed_factors)
              if abs(math.degrees(a) + 60 * (1 - f) - 30) < 1e-6 or abs(-math.degrees(a) + 60 * (1 - f) - 30) < 1e-6]
    assert thirty == [(30, 1.0), (-30, 1.0), (0, 0.5)]


@pytest.mark.parametrize("fields,match", [
    (dict(own_min_speed=0.3, own_speed_step=0.25), "whole number"),
    (dict(own_min_speed=-0.1), "own_min_speed"),
    (dict(target_speed_step=0.0, target_min_speed=0.5), "target_speed_step"),
    (dict(own_min_speed=0.0, own_speed_step=0.05), "at most"),
    (dict(own_port_max_alteration=math.radians(7)), "own_port_max_alteration"),
    (dict(speed_cost=-1.0), "speed_cost"),
])
def test_speed_and_port_fields_are_validated(fields, match):
    with pytest.raises(ValueError, match=match):
        StrategySet(math.radians(60), math.radians(5), math.radians(30), math.radians(30), **fields)
