"""The real ``navgame`` CLI on the demo scenario and on invalid scenario input."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "scenarios" / "demo_two_ships.toml"


def navgame(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=600)


def test_demo_run_writes_results_plot_and_summary(tmp_path, fmu_dir):
    out = tmp_path / "demo"
    proc = navgame("run", DEMO, "--out", out, "--fmu-dir", fmu_dir)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    for key in ("scenario", "algorithm", "strategy_set", "selection", "engine", "complete",
                "final_deviation_nm", "min_distance_nm", "min_distance_by_target_nm",
                "ds_violations", "decisions", "sim_time_s", "wall_time_s"):
        assert key in summary
    assert summary["complete"] is True and summary["engine"] == "fmu"
    assert summary["sim_time_s"] == 1200.0
    # the own ship altered 30 deg to starboard at t = 60 s: it ends well east of its course line
    assert summary["final_deviation_nm"] > 1.0
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["time", "own.north", "own.east"]
    assert (out / "trajectory.png").stat().st_size > 10_000


def test_existing_results_are_not_overwritten_silently(tmp_path, fmu_dir):
    out = tmp_path / "demo"
    assert navgame("run", DEMO, "--out", out, "--fmu-dir", fmu_dir).returncode == 0
    before = (out / "summary.json").read_bytes()
    proc = navgame("run", DEMO, "--out", out, "--fmu-dir", fmu_dir)
    assert proc.returncode == 2 and "already holds results" in proc.stderr
    assert (out / "summary.json").read_bytes() == before


BAD_SCENARIOS = {
    "negative_speed": ("\nspeed_kn = 10", "\nspeed_kn = -10", "targets[1].speed_kn"),
    "missing_key": ("course_deg = 270\n", "", "targets[1].course_deg"),
    "unknown_key": ("seed = 1\n", "seed = 1\nsead = 2\n", "simulation.sead"),
    "bearing_out_of_range": ("bearing_deg = 45", "bearing_deg = 400", "targets[1].bearing_deg"),
    "not_a_number": ("distance_nm = 4.0", 'distance_nm = "four"', "targets[1].distance_nm"),
    "nan": ("distance_nm = 4.0", "distance_nm = nan", "targets[1].distance_nm"),
    "syntax_error": ("[simulation]", "[simulation", "TOML syntax error"),
}


@pytest.mark.parametrize("case", sorted(BAD_SCENARIOS))
def test_invalid_scenario_exits_2_naming_file_and_key_and_writes_nothing(tmp_path, case):
    old, new, expected = BAD_SCENARIOS[case]
    text = DEMO.read_text()
    assert old in text
    bad = tmp_path / f"{case}.toml"
    bad.write_text(text.replace(old, new, 1))
    out = tmp_path / "out"
    proc = navgame("run", bad, "--out", out)
    assert proc.returncode == 2
    assert str(bad) in proc.stderr and expected in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1
    assert not out.exists()


def test_set_overrides_a_parameter_alike_in_both_engines(tmp_path, fmu_dir):
    """``--set crossing.speed=0`` (SI: m/s) stops the crossing target where it starts; the fmu
    and inprocess engines apply the override alike (byte-identical time series)."""
    series = {}
    for engine in ("fmu", "inprocess"):
        out = tmp_path / engine
        proc = navgame("run", DEMO, "--engine", engine, "--fmu-dir", fmu_dir, "--out", out,
                       "--no-progress", "--set", "crossing.speed=0", "--set", "tracker.seed=1")
        assert proc.returncode == 0, proc.stderr
        series[engine] = (out / "timeseries.csv").read_bytes()
    assert series["fmu"] == series["inprocess"]
    lines = series["fmu"].decode().splitlines()
    header = lines[0].split(",")
    north, east = header.index("crossing.north"), header.index("crossing.east")
    positions = {(row.split(",")[north], row.split(",")[east]) for row in lines[1:]}
    assert len(positions) == 1 and len(lines) == 1202
