"""ecos (ecospy, from the package index) runs the exported ``.ssp`` as it is (issue 18).

Table 1 (set D, G, seed 1, 1500 s) exported with ``export_ssp``, run by ecos in its own process
(``tests/hosts/ecos_ssp.py``) with ``init(parameter_set="start values")``: the own ship's track
equals navgame's ``fmu`` engine within 1 m (measured 0 m; ecos steps fixed-step Jacobi and feeds
the outputs after initialisation, like navgame's master). The check can fail: without naming the
set ecos applies no start values, every ship starts at the origin, and the track is kilometres
off.
"""
import csv
import subprocess
import sys
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from navgame.fmus.builder import FMU_SPECS
from navgame.orchestration.interop.ssp import PARAMETER_SET_NAME, export_ssp
from navgame.orchestration.runs.run import RunOptions, simulate
from navgame.orchestration.scenario.model import packaged_scenario, scenario_from_dict
from navgame.orchestration.scenario.wiring import system_from_scenario

SCRIPT = Path(__file__).resolve().parents[1] / "hosts" / "ecos_ssp.py"
STOP_TIME_S = 1500
CAPACITY = 20


def table1(algorithm: str):
    data = tomllib.loads(packaged_scenario("lisowski2023_table1.toml").read_text())
    data["simulation"]["stop_time_s"] = STOP_TIME_S
    data["control"].update(strategy_set="D", algorithm=algorithm)
    return scenario_from_dict(data, "table1_set_D")


@pytest.fixture(scope="module")
def table1_ssp(fmu_dir, tmp_path_factory):
    scenario = table1("G")
    recording, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    assert recording.complete
    system = system_from_scenario(scenario, capacity=CAPACITY)
    fmu_paths = {m: fmu_dir / f"{m}.fmu" for m in system.models()}
    ssp = export_ssp(system, fmu_paths, tmp_path_factory.mktemp("ssp"), "table1")
    reference = np.column_stack([recording.column("own.north"), recording.column("own.east")])
    return ssp, reference, tmp_path_factory.mktemp("ecos")


def _ecos_track(ssp, out: Path, parameter_set, stop_time: float = STOP_TIME_S):
    command = [sys.executable, str(SCRIPT), str(ssp), str(out), "--stop-time", str(stop_time)]
    if parameter_set is not None:
        command += ["--parameter-set", parameter_set]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    with open(out) as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r["own.north"]), float(r["own.east"])] for r in rows])


def test_ecos_runs_the_exported_ssp_like_the_fmu_engine(table1_ssp):
    ssp, reference, tmp = table1_ssp
    track = _ecos_track(ssp, tmp / "named.csv", PARAMETER_SET_NAME)
    assert track.shape == reference.shape == (STOP_TIME_S + 1, 2)
    assert np.max(np.hypot(*(track - reference).T)) <= 1.0


def test_without_the_named_set_ecos_applies_no_start_values_and_the_check_fails(table1_ssp):
    ssp, reference, tmp = table1_ssp
    track = _ecos_track(ssp, tmp / "unnamed.csv", None)
    assert np.max(np.hypot(*(track - reference).T)) > 1000.0


def test_the_demo_s_manoeuvres_run_in_ecos_through_the_schedule_fmu(fmu_dir, tmp_path):
    """The demo (own ship's timed course orders) from the ``.ssp``: the Schedule FMU gives the
    orders at the master's communication points, so ecos equals the fmu engine (measured 0 m);
    the same system exported without its events is more than 100 m off (the check can fail)."""
    scenario = scenario_from_dict(tomllib.loads(packaged_scenario("demo_two_ships.toml").read_text()), "demo")
    recording, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    reference = np.column_stack([recording.column("own.north"), recording.column("own.east")])
    system = system_from_scenario(scenario, capacity=CAPACITY)
    assert system.events
    fmu_paths = {spec.model_identifier: fmu_dir / f"{spec.model_identifier}.fmu" for spec in FMU_SPECS}
    tracks = {}
    for label, exported in (("scheduled", system), ("no_events", replace(system, events=()))):
        ssp = export_ssp(exported, fmu_paths, tmp_path / label, "demo")
        tracks[label] = _ecos_track(ssp, tmp_path / f"{label}.csv", PARAMETER_SET_NAME, system.stop_time)
    assert np.max(np.hypot(*(tracks["scheduled"] - reference).T)) <= 1.0
    assert np.max(np.hypot(*(tracks["no_events"] - reference).T)) > 100.0

