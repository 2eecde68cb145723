"""A reduced Table 1 (fewer targets, shorter time) through the fmu engine and the real CLI."""
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _reduced_file(tmp_path, n_targets=6, stop_time_s=1800):
    text = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text()
    data = tomllib.loads(text)
    head, *blocks = text.split("[[targets]]")
    path = tmp_path / "table1_reduced.toml"
    path.write_text(head.replace("stop_time_s = 5400", f"stop_time_s = {stop_time_s}")
                    + "".join("[[targets]]" + b for b in blocks[:n_targets]))
    assert len(tomllib.loads(path.read_text())["targets"]) == n_targets
    assert data["simulation"]["stop_time_s"] == 5400
    return path


@pytest.mark.parametrize("algorithm", ["G", "NG"])
def test_reduced_table1_runs_complete_and_safe_through_fmus(tmp_path, fmu_dir, algorithm):
    scenario = _reduced_file(tmp_path)
    out = tmp_path / algorithm
    proc = subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", "run", str(scenario),
                           "--algorithm", algorithm, "--strategy-set", "C", "--out", str(out),
                           "--fmu-dir", str(fmu_dir)], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["algorithm"] == algorithm and summary["strategy_set"] == "C"
    assert summary["ds_violations"] == 0, summary["min_distance_by_target_nm"]
    assert summary["decisions"] == 30
    header = (out / "timeseries.csv").read_text().splitlines()[0]
    assert "tracker.track[1].dcpa" in header and "controller.course_order" in header
