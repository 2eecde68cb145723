"""``navgame seeds``: Table 1 over seeds through the real CLI on a local Dask cluster.

The safety test runs the whole 90-min Table 1 (set E) on five seeds with the ARPA's noise on:
navgame's G and NG pass every target at no less than D_s, while G under the article's rule read
literally does not (seed 2: targets 7 and 11 at 0.52 and 0.63 nm), so the check can fail.
"""
import csv
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from navgame.orchestration.errors import InvalidInputError
from navgame.orchestration.studies.seeds import parse_seeds

ROOT = Path(__file__).resolve().parents[2]
NAVGAME = [sys.executable, "-m", "navgame.orchestration.cli"]


def navgame(*args, timeout=1200):
    return subprocess.run([*NAVGAME, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def _reduced_table1(tmp_path):
    text = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text()
    head, *blocks = text.split("[[targets]]")
    path = tmp_path / "reduced.toml"
    path.write_text(head.replace("stop_time_s = 5400", "stop_time_s = 600")
                    + "".join("[[targets]]" + b for b in blocks[:4]))
    assert len(tomllib.loads(path.read_text())["targets"]) == 4
    return path


def test_parse_seeds():
    assert parse_seeds("1-3,7") == (1, 2, 3, 7)
    assert parse_seeds(" 5 ") == (5,)
    for bad in ("", "x", "3-1", "1,1", "-1", "2147483648"):
        with pytest.raises(InvalidInputError, match="--seeds"):
            parse_seeds(bad)


def test_a_sweep_writes_every_run_and_a_restart_reuses_them(tmp_path):
    scenario, out = _reduced_table1(tmp_path), tmp_path / "sweep"
    proc = navgame("seeds", scenario, "--seeds", "1-2", "--sets", "A", "--out", out, "--workers", "2")
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.DictReader((out / "seeds.csv").open()))
    assert len(rows) == 10                         # 1 set x 5 variants x 2 seeds
    assert {(r["algorithm"], r["selection"], r["rule"]) for r in rows} == {
        ("NG", "min-deviation", "navgame"), ("G", "min-deviation", "navgame"), ("G", "min-risk", "navgame"),
        ("G", "min-deviation", "article"), ("G", "min-risk", "article")}
    assert {r["seed"] for r in rows} == {"1", "2"} and all(r["complete"] == "True" for r in rows)
    report = (out / "SEEDS.md").read_text()
    assert "Complete: **10 of 10**" in report and "| A | G | min-deviation | navgame | 2/2 |" in report
    again = navgame("seeds", scenario, "--seeds", "1-2", "--sets", "A", "--out", out, "--workers", "1")
    assert again.returncode == 0 and "10 reused, 0 run now" in again.stdout
    assert json.loads((out / "seeds.json").read_text())["reused"] == 10


@pytest.mark.parametrize("args, words", [
    (("--seeds", "1,x"), ["--seeds"]),
    (("--sets", "AF"), ["--sets"]),
    (("--control", "decision_horizon_min=-1"), ["control.decision_horizon_min"]),
])
def test_bad_options_exit_2_and_write_nothing(tmp_path, args, words):
    out = tmp_path / "never"
    proc = navgame("seeds", _reduced_table1(tmp_path), "--out", out, *args)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert all(w in proc.stderr for w in words), proc.stderr
    assert not out.exists()


def test_table1_over_seeds_navgame_g_and_ng_keep_d_s_the_article_rule_does_not(tmp_path):
    out = tmp_path / "t1"
    proc = navgame("seeds", "--seeds", "1-5", "--sets", "E", "--out", out, "--workers", "2")
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.DictReader((out / "seeds.csv").open()))
    assert len(rows) == 25 and all(r["complete"] == "True" for r in rows)
    navgame_rule = [r for r in rows if r["rule"] == "navgame"]
    assert all(int(r["ds_violations"]) == 0 for r in navgame_rule), \
        [(r["run_id"], r["min_distance_nm"]) for r in navgame_rule if int(r["ds_violations"])]
    article = [r for r in rows if r["rule"] == "article" and r["selection"] == "min-deviation"]
    assert sum(int(r["ds_violations"]) > 0 for r in article) >= 3
