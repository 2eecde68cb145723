"""Faults during a run (issue 9): an FMU returning an error status and a non-finite value
flowing between FMUs stop the run cleanly, name the component and the time, and leave whole,
incomplete results."""
import csv
import dataclasses
import json
import math

import pytest

from navgame.orchestration.engines import created_components
from navgame.orchestration.master import JacobiMaster
from navgame.orchestration.results import summarise, write_results
from navgame.orchestration.scenario import load_scenario, packaged_scenario
from navgame.orchestration.system import TimedEvent, system_from_scenario


def _system(**start_overrides):
    scenario = load_scenario(packaged_scenario("demo_two_ships.toml"))
    system = system_from_scenario(scenario, capacity=20)
    components = tuple(
        dataclasses.replace(c, start_values={**c.start_values, **start_overrides.get(c.name, {})})
        for c in system.components)
    return scenario, dataclasses.replace(system, components=components)


def _run(system, engine, fmu_dir):
    from navgame.fmus.builder import FMU_SPECS
    paths = {s.model_identifier: fmu_dir / f"{s.model_identifier}.fmu" for s in FMU_SPECS}
    with created_components(system, engine, paths, 20) as (components, interfaces):
        return JacobiMaster(system, components, interfaces).run()


@pytest.mark.parametrize("engine", ["fmu", "inprocess"])
def test_fmu_error_status_stops_the_run_naming_component_and_time(tmp_path, fmu_dir, engine):
    scenario, system = _system(crossing={"fault_step_error_time": 100.0})
    recording = _run(system, engine, fmu_dir)
    assert not recording.complete
    assert "'crossing'" in recording.error and "t = 100 s" in recording.error
    assert "injected fault" in recording.error
    assert recording.rows == 101          # t = 0 .. 100 s recorded, nothing after
    summary = summarise(scenario, "demo", recording, engine, 0.1)
    write_results(tmp_path, recording, summary)
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["complete"] is False and "crossing" in saved["error"]
    rows = list(csv.reader((tmp_path / "timeseries.csv").open()))
    assert len(rows) == 102 and float(rows[-1][0]) == 100.0
    assert not list(tmp_path.glob(".*.tmp"))   # no temporary files left behind


@pytest.mark.parametrize("engine", ["fmu", "inprocess"])
def test_non_finite_value_between_fmus_is_refused_by_the_consumer(fmu_dir, engine):
    # a manipulator corrupts what the tracker receives as own course at t = 30 s
    _, system = _system()
    system = dataclasses.replace(system, events=system.events + (
        TimedEvent(30.0, "tracker", "own.course", math.nan),))
    recording = _run(system, engine, fmu_dir)
    assert not recording.complete
    assert "'tracker'" in recording.error and "t = 30 s" in recording.error
    assert "own.course" in recording.error and "not finite" in recording.error
    assert recording.rows == 31
