"""The fmu engine (FMUs through fmpy) and the inprocess engine (same slaves, no FMI) agree."""
import numpy as np
import pytest

from navgame.orchestration.runs.run import RunOptions, simulate
from navgame.orchestration.scenario.model import load_scenario, packaged_scenario, scenario_from_dict


def reduced_table1(n_targets=5, stop_time_s=900, strategy_set="D", algorithm="G", rules="article"):
    """Table 1 with its first targets only and a shorter run (for CI)."""
    import tomllib
    data = tomllib.loads(packaged_scenario("lisowski2023_table1.toml").read_text())
    data["targets"] = data["targets"][:n_targets]
    data["simulation"]["stop_time_s"] = stop_time_s
    data["control"]["strategy_set"] = strategy_set
    data["control"]["algorithm"] = algorithm
    data["control"]["rules"] = rules
    return scenario_from_dict(data, "reduced_table1")


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_fmu_and_inprocess_engines_give_the_same_trajectories(fmu_dir, algorithm):
    scenario = reduced_table1(algorithm=algorithm)
    fmu, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    inproc, _ = simulate(scenario, RunOptions(engine="inprocess", progress=False))
    assert fmu.complete and inproc.complete, (fmu.error, inproc.error)
    assert fmu.columns == inproc.columns
    for axis in ("own.north", "own.east"):
        assert np.max(np.abs(fmu.column(axis) - inproc.column(axis))) <= 1e-6
    np.testing.assert_array_equal(fmu.values[:fmu.rows], inproc.values[:inproc.rows])
    # the controller really decided (not a trivially straight run)
    assert fmu.column("controller.decision_count")[-1] >= 14


def test_demo_scenario_engines_agree(fmu_dir):
    scenario = load_scenario(packaged_scenario("demo_two_ships.toml"))
    fmu, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    inproc, _ = simulate(scenario, RunOptions(engine="inprocess", progress=False))
    np.testing.assert_array_equal(fmu.values[:fmu.rows], inproc.values[:inproc.rows])


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_engines_agree_with_the_rules_both_sides_and_speed(fmu_dir, algorithm):
    """rules = colregs over the colregs action space: the speed order reaches the ship through
    the FMUs as in process, and the ship really changed speed."""
    scenario = reduced_table1(n_targets=14, stop_time_s=1200, strategy_set="colregs",
                              algorithm=algorithm, rules="colregs")
    fmu, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    inproc, _ = simulate(scenario, RunOptions(engine="inprocess", progress=False))
    assert fmu.complete and inproc.complete, (fmu.error, inproc.error)
    assert fmu.columns == inproc.columns
    np.testing.assert_array_equal(fmu.values[:fmu.rows], inproc.values[:inproc.rows])
    speed = fmu.column("own.speed_over_ground")
    assert speed.min() < 0.9 * speed[0]
    assert "controller.track[1].encounter" in fmu.columns


@pytest.mark.parametrize("rules", ["colregs", "article"])
@pytest.mark.parametrize("behaviour, closes", [("adversarial", True), ("keep-course", False)])
def test_engines_agree_on_a_closing_target(fmu_dir, behaviour, closes, rules):
    """The controller's memory of its tracks (closing manoeuvres, Rule 17(a)(ii); with the
    article's reading G counts them, closing_confirmations) lives in the GameController FMU as
    in process: the same run to the bit; the adversary that re-aims every minute is flagged,
    the target that keeps its course never is."""
    from navgame.orchestration.studies.benchmark import BenchmarkConfig, benchmark_scenario
    from navgame.orchestration.studies.encounters import all_situations
    name = "overtaken_x000_k14_t14"
    situation = {s.name: s for s in all_situations()}[name]
    data = benchmark_scenario(situation.data, BenchmarkConfig(rules=(rules,)), "G", behaviour, name, 1,
                              rules)
    data["simulation"]["stop_time_s"] = 1200
    scenario = scenario_from_dict(data, name)
    fmu, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    inproc, _ = simulate(scenario, RunOptions(engine="inprocess", progress=False))
    assert fmu.complete and inproc.complete, (fmu.error, inproc.error)
    np.testing.assert_array_equal(fmu.values[:fmu.rows], inproc.values[:inproc.rows])
    assert bool(fmu.column("controller.track[1].closing").max()) is closes
