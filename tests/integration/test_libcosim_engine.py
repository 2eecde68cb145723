"""``navgame run --engine libcosim``: the exported OSP system run by libcosim, recorded like the others."""
import dataclasses
import glob
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from navgame.orchestration.interop.libcosim_engine import run_libcosim
from navgame.orchestration.runs.engine import ENGINES, run_system
from navgame.orchestration.scenario.model import load_scenario
from navgame.orchestration.scenario.wiring import system_from_scenario

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "scenarios" / "demo_two_ships.toml"
MODELS = ("ShipDynamics", "ArpaTracker", "GameController")


def navgame(*args):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


def demo_system(**own_values):
    system = system_from_scenario(load_scenario(DEMO), capacity=20)
    components = tuple(dataclasses.replace(c, start_values={**c.start_values, **own_values}) if c.name == "own"
                       else c for c in system.components)
    return dataclasses.replace(system, components=components)


def fmus(fmu_dir):
    return {m: fmu_dir / f"{m}.fmu" for m in MODELS}


def test_cli_run_with_libcosim_writes_the_same_results_as_the_fmu_engine(tmp_path, fmu_dir):
    runs = {}
    for engine in ("fmu", "libcosim"):
        out = tmp_path / engine
        proc = navgame("run", DEMO, "--engine", engine, "--out", out, "--fmu-dir", fmu_dir)
        assert proc.returncode == 0, proc.stderr
        runs[engine] = out
    summary = json.loads((runs["libcosim"] / "summary.json").read_text())
    assert summary["engine"] == "libcosim" and summary["complete"] is True and summary["sim_time_s"] == 1200.0
    assert summary["final_deviation_nm"] > 1.0      # the timed 30 deg manoeuvre at t = 60 s happened
    assert (runs["libcosim"] / "timeseries.csv").read_text() == (runs["fmu"] / "timeseries.csv").read_text()


def test_engine_choices_of_the_cli_are_the_engines():
    help_text = navgame("run", "--help").stdout
    assert "{" + ",".join(ENGINES) + "}" in help_text.replace(" ", "").replace("\n", "")


def test_a_failing_step_ends_the_run_incomplete_like_the_fmu_engine(fmu_dir):
    system = demo_system(fault_step_error_time=30.0)
    libcosim = run_libcosim(system, fmus(fmu_dir), 20)
    fmu = run_system(system, "fmu", fmus(fmu_dir), 20)
    assert not libcosim.complete and not fmu.complete
    assert libcosim.rows == fmu.rows == 31
    assert "t = 30 s" in libcosim.error and "own" in libcosim.error
    np.testing.assert_array_equal(libcosim.values[:31], fmu.values[:31])


def test_invalid_parameters_are_an_error_not_a_crash(fmu_dir):
    # libcosim itself would end the process (std::terminate on its worker thread): the preflight
    # initialisation through fmpy turns this into an incomplete run naming the component
    recording = run_libcosim(demo_system(internal_step=0.0), fmus(fmu_dir), 20)
    assert not recording.complete and recording.rows == 0
    assert "'own'" in recording.error and "fmi2ExitInitializationMode" in recording.error


def test_a_stop_request_interrupts_cleanly_and_no_libcosim_files_are_left(fmu_dir):
    pattern = str(Path(tempfile.gettempdir()) / "libcosim_*")
    before = set(glob.glob(pattern))
    polls = []

    def stop_after_the_first_poll():      # the first poll comes before the first step
        polls.append(1)
        return "SIGTERM" if len(polls) > 1 else None
    recording = run_libcosim(demo_system(), fmus(fmu_dir), 20, should_stop=stop_after_the_first_poll)
    assert recording.interrupted_by == "SIGTERM" and not recording.complete
    assert recording.rows == 65 and "t = 64 s" in recording.error     # after the first chunk of 64 steps
    assert recording.column("own.north")[-1] > 0.0
    # a stop asked for while libcosim loaded is honoured before the first step (issue 20)
    early = run_libcosim(demo_system(), fmus(fmu_dir), 20, should_stop=lambda: "SIGTERM")
    assert early.interrupted_by == "SIGTERM" and early.rows == 0 and "t = 0 s" in early.error
    assert set(glob.glob(pattern)) == before
