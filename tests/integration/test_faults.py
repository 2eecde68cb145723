"""Faults during a run (issue 9): an FMU returning an error status and a non-finite value
flowing between FMUs stop the run cleanly, name the component and the time, and leave whole,
incomplete results."""
import csv
import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from navgame.orchestration.cosim.engines import created_components
from navgame.orchestration.cosim.master import JacobiMaster
from navgame.orchestration.cosim.structure import TimedEvent
from navgame.orchestration.runs.results import summarise, write_results
from navgame.orchestration.scenario.model import load_scenario, packaged_scenario
from navgame.orchestration.scenario.wiring import system_from_scenario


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


# -- the same faults end to end through the real CLI (``navgame run --set``) -------------------

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "scenarios" / "demo_two_ships.toml"


@pytest.fixture(scope="module")
def controlled_scenario(tmp_path_factory) -> Path:
    """Table 1 cut to 3 targets and 2 minutes, with its [control] table: own ship, targets,
    tracker and controller all in the loop."""
    head, *blocks = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text().split("[[targets]]")
    assert "stop_time_s = 5400" in head and "[control]" in head
    path = tmp_path_factory.mktemp("faults") / "table1_short.toml"
    path.write_text(head.replace("stop_time_s = 5400", "stop_time_s = 120")
                    + "".join("[[targets]]" + block for block in blocks[:3]))
    return path


def _cli_run(scenario, out, engine, fmu_dir, *sets):
    args = [sys.executable, "-m", "navgame.orchestration.cli", "run", str(scenario), "--engine", engine,
            "--out", str(out), "--no-progress"]
    if engine == "fmu":
        args += ["--fmu-dir", str(fmu_dir)]
    for assignment in sets:
        args += ["--set", assignment]
    return subprocess.run(args, capture_output=True, text=True, timeout=600)


def _assert_whole_incomplete_results(out: Path, component: str, fault_time: float) -> list[list[str]]:
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False
    assert f"'{component}'" in summary["error"] and f"t = {fault_time:g} s" in summary["error"]
    assert summary["sim_time_s"] == fault_time
    rows = list(csv.reader((out / "timeseries.csv").open()))
    assert rows[0][0] == "time" and all(len(r) == len(rows[0]) for r in rows)
    times = [float(r[0]) for r in rows[1:]]
    assert times == [float(t) for t in range(int(fault_time) + 1)]   # t = 0 ... fault, 1 s steps
    assert all(math.isfinite(float(v)) for r in rows[1:] for v in r)
    assert not list(out.glob(".*.tmp*"))                              # no temporary files left
    return rows


# (scenario, engine, component, fault time): every model, both engines
CLI_FAULTS = {
    "own_fmu": ("demo", "fmu", "own", 30.0),
    "own_inprocess": ("demo", "inprocess", "own", 30.0),
    "tracker_fmu": ("controlled", "fmu", "tracker", 45.0),
    "tracker_inprocess": ("controlled", "inprocess", "tracker", 45.0),
    "controller_fmu": ("controlled", "fmu", "controller", 60.0),
    "controller_inprocess": ("controlled", "inprocess", "controller", 60.0),
}


@pytest.mark.parametrize("case", sorted(CLI_FAULTS))
def test_cli_fmu_error_status_exits_3_with_whole_incomplete_results(tmp_path, fmu_dir,
                                                                     controlled_scenario, case):
    which, engine, component, fault_time = CLI_FAULTS[case]
    scenario = DEMO if which == "demo" else controlled_scenario
    out = tmp_path / "out"
    proc = _cli_run(scenario, out, engine, fmu_dir, f"{component}.fault_step_error_time={fault_time:g}")
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    message = lines[0]
    assert message.startswith("navgame: simulation failed: ")
    assert f"component '{component}'" in message and f"t = {fault_time:g} s" in message
    assert "injected fault" in message and "complete: false" in message
    _assert_whole_incomplete_results(out, component, fault_time)


@pytest.mark.parametrize("engine", ["fmu", "inprocess"])
def test_cli_non_finite_value_is_stopped_at_its_source(tmp_path, fmu_dir, controlled_scenario, engine):
    """A radar range sigma of 1e300 m overflows the tracker's Kalman filters at its first scan
    (t = 3 s): the tracker refuses the step whose track outputs are not finite, so no NaN ever
    reaches the controller or the results; the run stops, naming the tracker, the time and the
    non-finite outputs."""
    out = tmp_path / "out"
    proc = _cli_run(controlled_scenario, out, engine, fmu_dir, "tracker.range_sigma=1e300")
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr
    # numpy's overflow RuntimeWarnings from inside the model may precede the one message
    messages = [line for line in proc.stderr.splitlines() if line.startswith("navgame:")]
    assert len(messages) == 1, proc.stderr
    message = messages[0]
    assert "component 'tracker'" in message and "t = 3 s" in message
    assert "non-finite output(s) track[" in message and "refusing the result" in message
    rows = _assert_whole_incomplete_results(out, "tracker", 3.0)
    assert "controller.course_order" in rows[0]
