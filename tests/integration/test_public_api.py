"""The public API (``import navgame``): the calls the README shows, against the CLI's results."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import navgame
from navgame.orchestration.cosim.recording import timeseries_csv
from navgame.orchestration.errors import InvalidInputError

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "scenarios" / "demo_two_ships.toml"


def test_simulate_gives_the_cli_run_column_by_column(tmp_path):
    recording = navgame.simulate(DEMO, engine="inprocess", seed=3,
                                 overrides={"tracker.range_sigma": 50.0})
    assert recording.complete and recording.error is None
    assert recording.columns[:3] == ["own.north", "own.east", "own.course"]
    assert np.array_equal(recording["own.north"], recording.column("own.north"))
    assert len(recording["own.north"]) == len(recording.times)
    with pytest.raises(KeyError, match="no recorded channel"):
        recording["own.nowhere"]
    proc = subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", "run", str(DEMO),
                           "--engine", "inprocess", "--seed", "3", "--set",
                           "tracker.range_sigma=50", "--out", str(tmp_path / "cli"),
                           "--no-progress"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert timeseries_csv(recording) == (tmp_path / "cli" / "timeseries.csv").read_text()


def test_the_fmu_engine_gives_the_same_recording(fmu_dir):
    fmu = navgame.simulate(DEMO, engine="fmu", fmu_dir=fmu_dir)
    inprocess = navgame.simulate(navgame.load_scenario(DEMO), engine="inprocess")
    assert timeseries_csv(fmu) == timeseries_csv(inprocess)


def test_run_scenario_writes_the_result_directory(tmp_path):
    summary = navgame.run_scenario(DEMO, tmp_path / "out", engine="inprocess", figure=False)
    assert summary == json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["complete"] and summary["scenario"] == "demo_two_ships"
    assert (tmp_path / "out" / "timeseries.csv").exists()
    assert not (tmp_path / "out" / "trajectory.png").exists()
    with pytest.raises(InvalidInputError, match="already holds results"):
        navgame.run_scenario(DEMO, tmp_path / "out", engine="inprocess")


@pytest.mark.parametrize("call, words", [
    (lambda: navgame.simulate(DEMO, engine="inprocess", overrides={"own.sped": 3.0}), ["own", "sped"]),
    (lambda: navgame.simulate(DEMO, engine="inprocess", seed=-1), ["--seed -1", "simulation.seed"]),
    (lambda: navgame.simulate(DEMO, engine="warp"), ["--engine", "warp"]),
    (lambda: navgame.simulate(ROOT / "nope.toml"), ["nope.toml", "not found"]),
])
def test_invalid_input_raises_the_clis_error(call, words):
    with pytest.raises(InvalidInputError) as error:
        call()
    assert all(word in str(error.value) for word in words), str(error.value)


def test_one_decision_without_co_simulation():
    # a target dead ahead on a reciprocal course: G alters to starboard, NG too
    situation = navgame.TrackedSituation(own_north=0.0, own_east=0.0, own_speed=6.0, own_course=0.0,
                                         target_north=[3000.0], target_east=[0.0],
                                         target_speed=[5.0], target_course=[np.pi])
    for algorithm in ("G", "NG"):
        decision = navgame.decide(situation, navgame.ControllerParameters(
            algorithm=algorithm, strategies=navgame.strategy_set("E")))
        assert isinstance(decision, navgame.Decision)
        assert decision.course_alteration > 0.0 and decision.fallback_level in (0, 1, 2)


def test_version_and_the_listed_names():
    assert navgame.__version__ and navgame.__version__ != "0+unknown"
    assert set(navgame.__all__) <= set(dir(navgame))
    assert navgame.build_fmus.__module__ == "navgame"
    assert navgame.run_benchmark.__module__ == "navgame.orchestration.studies.benchmark"
