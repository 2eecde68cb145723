"""The benchmark oracle's pure parts (orchestration/studies/oracle.py): the result's choice of the
best alteration, the candidate scenarios and systems (no simulation), the strategy-set argument."""
import inspect
import math

import pytest

from navgame.fmus.builder import DEFAULT_MAX_TARGETS
from navgame.orchestration.errors import InvalidInputError
from navgame.orchestration.scenario.model import scenario_from_dict
from navgame.orchestration.scenario.wiring import system_from_scenario
from navgame.orchestration.studies.benchmark import BenchmarkConfig, benchmark_scenario
from navgame.orchestration.studies.oracle import (OracleResult, oracle_distance, oracle_record, oracle_run_id,
                                                  oracle_scenario, oracle_strategies, oracle_systems)


def _situation():
    return {"title": "two targets", "simulation": {"stop_time_s": 600.0, "step_s": 1.0, "seed": 1},
            "own_ship": {"name": "own", "speed_kn": 12.0, "course_deg": 340.0},
            "targets": [{"name": "a", "speed_kn": 12.0, "course_deg": 160.0, "distance_nm": 5.0,
                         "bearing_deg": 340.0},
                        {"speed_kn": 8.0, "course_deg": 250.0, "distance_nm": 4.0, "bearing_deg": 30.0}]}


def _run(behaviour="colregs", **config):
    return benchmark_scenario(_situation(), BenchmarkConfig(**config), "G", behaviour, "unit", 1)


def test_best_alteration_is_the_largest_smallest_distance_ties_to_the_smaller():
    r = OracleResult((0.0, 0.1, 0.2, 0.3), (5.0, 900.0, 1900.0, 1900.0),
                     ((5.0, 50.0), (900.0, 950.0), (1900.0, 2500.0), (2000.0, 1900.0)), ("a", "b"), 0.0)
    assert r.best_index == 2 and r.best_alteration == 0.2
    assert r.min_distance == 1900.0 and r.min_distance_by_target == (1900.0, 2500.0)
    assert r.distance_by_alteration == {0.0: 5.0, 0.1: 900.0, 0.2: 1900.0, 0.3: 1900.0}
    assert r.keeps_clear(1900.0) and not r.keeps_clear(1900.001)


def test_result_needs_a_distance_per_alteration():
    with pytest.raises(ValueError):
        OracleResult((0.0, 0.1), (1.0,), ((1.0,),), ("a",), 0.0)
    with pytest.raises(ValueError):
        OracleResult((), (), (), ("a",), 0.0)


def test_candidate_scenario_drops_control_orders_the_alteration_keeps_the_rest():
    run = _run()
    before = repr(run)
    s = oracle_scenario(run, math.radians(35.0), start_time_s=60.0)
    assert repr(run) == before                                     # the run's dict is not changed
    assert "control" not in s and s["behaviour"] == run["behaviour"]
    assert s["simulation"] == run["simulation"] and s["targets"] == run["targets"]
    (m,) = s["own_ship"]["manoeuvres"]
    assert m["time_s"] == 60.0 and m["course_deg"] == pytest.approx(15.0)    # 340 + 35, wrapped
    scenario_from_dict(s)                                          # a valid scenario
    with pytest.raises(InvalidInputError):
        oracle_scenario(run, 0.1, start_time_s=-1.0)


def test_candidate_systems_keep_the_runs_behaviour_parameters_and_nothing_else():
    run = _run(safe_distance_nm=1.5, safe_time_min=8.0, decision_horizon_min=15.0)
    reference = system_from_scenario(scenario_from_dict(run), capacity=20)
    by_name = {c.name: c for c in reference.components}
    alterations = (0.0, math.radians(30.0))
    systems = oracle_systems(run, alterations, start_time_s=120.0)
    assert len(systems) == 2
    for alteration, system in zip(alterations, systems):
        assert {c.name for c in system.components} == {"own", "a", "target_2", "a_behaviour",
                                                       "target_2_behaviour"}
        for c in system.components:          # ships as in the run; behaviours with the run's D_s etc.
            if c.name != "own":
                assert c.start_values == by_name[c.name].start_values, c.name
        assert system.components[0].start_values == by_name["own"].start_values
        assert system.components[3].start_values["safe_distance"] == pytest.approx(1.5 * 1852.0)
        (event,) = system.events
        assert (event.time, event.component, event.variable) == (120.0, "own", "course_order")
        assert event.value == pytest.approx(math.radians((340.0 + math.degrees(alteration)) % 360.0))
        assert {p.column for p in system.probes} == {"own.north", "own.east", "a.north", "a.east",
                                                     "target_2.north", "target_2.east"}
        assert (system.step, system.n_steps) == (reference.step, reference.n_steps)
        # behaviours are wired exactly as in the run (own ship's true motion), no tracker or controller
        assert set(system.connections) == {c for c in reference.connections
                                           if {c.source, c.target} <= {x.name for x in system.components}}


def test_strategy_sets_by_name_or_progressions_in_degrees():
    assert [round(math.degrees(a)) for a in oracle_strategies("E").own_alterations] == list(range(0, 61, 5))
    assert [round(math.degrees(a)) for a in oracle_strategies([60, 30, 30, 30]).own_alterations] == [0, 30, 60]
    for bad in ("F", (60, 7, 30, 30), (60, 30)):
        with pytest.raises(InvalidInputError):
            oracle_strategies(bad)


def test_capacity_default_is_the_fmus_and_run_ids_sit_beside_the_benchmarks():
    for function in (oracle_systems, oracle_distance, oracle_record):
        assert inspect.signature(function).parameters["capacity"].default == DEFAULT_MAX_TARGETS
    assert oracle_run_id("head_on_x180_k10_t15", "colregs") == "head_on_x180_k10_t15__oracle__colregs"
    assert oracle_run_id("x", "random", 7) == "x__oracle__random__s7"


def test_a_candidate_at_reduced_speed_orders_the_speed_and_the_system_carries_it():
    run = _run()
    s = oracle_scenario(run, math.radians(-20.0), start_time_s=60.0, speed_factor=0.5)
    assert s["own_ship"]["manoeuvres"] == [{"time_s": 60.0, "course_deg": 320.0, "speed_kn": 6.0}]
    assert "speed_kn" not in oracle_scenario(run, 0.0)["own_ship"]["manoeuvres"][0]
    system = system_from_scenario(scenario_from_dict(s), capacity=DEFAULT_MAX_TARGETS)
    speed = [e for e in system.events if e.variable == "speed_order"]
    assert [(e.time, e.component, round(e.value, 6)) for e in speed] == [(60.0, "own", round(6.0 * 1852 / 3600, 6))]


def test_the_benchmark_repeats_each_run_per_rules_and_names_the_controllers():
    from navgame.orchestration.studies.benchmark import controller_label, oracle_specs, run_specs
    from navgame.orchestration.studies.encounters import reduced_set
    config = BenchmarkConfig(rules=("article", "colregs"), behaviours=("keep-course",))
    situations = reduced_set()[:1]
    specs = run_specs(situations, config)
    assert [s.algorithm for s in specs] == ["G", "NG", "G-colregs", "NG-colregs"]
    assert {s.rules for s in specs} == {"article", "colregs"}
    colregs = [s for s in specs if s.rules == "colregs"]
    assert all(s.scenario["control"]["rules"] == "colregs" and s.scenario["control"]["strategy_set"] == "colregs"
               for s in colregs)
    assert "rules" not in specs[0].scenario["control"]                 # the article's runs as before
    assert config.labels == ("G", "NG", "G-colregs", "NG-colregs") and controller_label("G", "article") == "G"
    oracles = oracle_specs(situations, config)
    assert sorted(o.action_space or "article" for o in oracles) == ["article", "colregs"]
    with pytest.raises(InvalidInputError, match="--rules"):
        BenchmarkConfig(rules=("imo",))
