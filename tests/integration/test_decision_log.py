"""``decisions.csv``: the GameController's decision log, the same on the fmu and inprocess engines."""
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _short_table1(tmp_path, stop_time_s=900):
    text = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text()
    path = tmp_path / "t1_short.toml"
    path.write_text(text.replace("stop_time_s = 5400", f"stop_time_s = {stop_time_s}"))
    return path


def _run(scenario, out, *args):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", "run", str(scenario),
                           "--out", str(out), "--no-progress", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def logged(tmp_path_factory, fmu_dir):
    tmp = tmp_path_factory.mktemp("log")
    scenario = _short_table1(tmp)
    runs = {}
    for engine in ("inprocess", "fmu"):
        out = tmp / engine
        proc = _run(scenario, out, "--engine", engine, "--fmu-dir", fmu_dir)
        assert proc.returncode == 0, proc.stderr
        runs[engine] = out
    return runs


def test_one_row_per_decision_with_the_documented_columns(logged):
    out = logged["inprocess"]
    summary = json.loads((out / "summary.json").read_text())
    rows = list(csv.DictReader((out / "decisions.csv").open()))
    assert len(rows) == summary["decisions"] == 15                # t = 0, 60, ..., 840 s
    assert [float(r["time_s"]) for r in rows] == [60.0 * k for k in range(15)]
    assert [int(r["decision"]) for r in rows] == list(range(1, 16))
    header = list(rows[0])
    assert header[:11] == ["time_s", "decision", "fallback_level", "acceptable_all", "acceptable_keeping",
                           "alteration_deg", "course_order_deg", "game_value", "max_risk",
                           "most_dangerous_target", "chosen_by"]
    # G with the article's reading also logs which targets it plays as pursuers
    assert header[11:] == [f"{name}.{q}" for name in summary["targets"]
                           for q in ("dcpa_nm", "tcpa_min", "closing")]
    predicted = [c for c in header[11:] if not c.endswith(".closing")]
    first = rows[0]                         # at t = 0 the tracker has no tracks yet
    assert first["chosen_by"] == "no-threat" and all(first[c] == "" for c in predicted)
    # Table 1's objects keep their courses: none is ever taken for a pursuer
    assert {r[c] for r in rows for c in header[11:] if c.endswith(".closing")} == {"0"}
    later = rows[5]
    assert later["chosen_by"] in ("min-deviation", "robust", "latest-conflict", "game")
    assert int(later["acceptable_all"]) <= int(later["acceptable_keeping"]) <= 13
    assert 0 <= int(later["fallback_level"]) <= 2
    tracked = [c for c in predicted if c.endswith(".dcpa_nm") and later[c] != ""]
    assert len(tracked) >= 10 and all(float(later[c]) >= 0.0 for c in tracked)


def test_the_log_agrees_with_the_recorded_outputs(logged):
    out = logged["inprocess"]
    series = list(csv.DictReader((out / "timeseries.csv").open()))
    by_time = {float(r["time"]): r for r in series}
    for row in csv.DictReader((out / "decisions.csv").open()):
        after = by_time[float(row["time_s"]) + 1.0]       # published at the end of the step
        assert int(float(after["controller.decision_count"])) == int(row["decision"])
        assert int(float(after["controller.fallback_level"])) == int(row["fallback_level"])
        assert math.degrees(float(after["controller.course_alteration"])) == pytest.approx(
            float(row["alteration_deg"]), abs=1e-9)


def test_fmu_and_inprocess_write_the_same_log(logged):
    assert (logged["fmu"] / "decisions.csv").read_bytes() == (logged["inprocess"] / "decisions.csv").read_bytes()


def test_a_run_without_controller_writes_no_log(tmp_path):
    out = tmp_path / "demo"
    proc = _run(ROOT / "scenarios" / "demo_two_ships.toml", out, "--engine", "inprocess")
    assert proc.returncode == 0, proc.stderr
    assert (out / "summary.json").exists() and not (out / "decisions.csv").exists()
