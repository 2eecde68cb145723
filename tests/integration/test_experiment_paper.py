"""``navgame experiment paper`` end to end on a reduced Table 1 (the real CLI, fmu engine):
two seeds and the free choices, the report with its spread and verdicts, a refused foreign
folder, and an experiment stopped by SIGTERM and resumed to the same results (issue 20)."""
import csv
import json
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_paper_experiment_writes_table_figures_and_report(tmp_path, fmu_dir):
    text = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text()
    head, *blocks = text.split("[[targets]]")
    scenario = tmp_path / "reduced.toml"
    scenario.write_text(head.replace("stop_time_s = 5400", "stop_time_s = 600")
                        + "".join("[[targets]]" + b for b in blocks[:4]))
    assert len(tomllib.loads(scenario.read_text())["targets"]) == 4
    out = tmp_path / "paper"
    proc = subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", "experiment", "paper",
                           "--scenario", str(scenario), "--out", str(out), "--fmu-dir", str(fmu_dir),
                           "--control", "decision_horizon_min=25", "--seeds", "1,2"],
                          capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.DictReader((out / "results.csv").open()))
    # navgame's rule for NG and both G selections, and G under the article's rule read literally,
    # per seed; then NG, navgame's G and the article's reading at the other horizon and margin
    assert len(rows) == 25 * 2 + 3 * 5 * 2 * 2
    main = [r for r in rows if r["choice"] == ""]
    assert {(r["strategy_set"], r["algorithm"], r["selection"], r["rule"], r["seed"]) for r in main} == {
        (s, a, sel, rule, seed) for s in "ABCDE" for seed in "12" for a, sel, rule in (
            ("NG", "min-deviation", "navgame"), ("G", "min-deviation", "navgame"),
            ("G", "min-risk", "navgame"), ("G", "min-deviation", "article"), ("G", "min-risk", "article"))}
    assert {r["choice"] for r in rows} == {"", "decision_horizon_min=20", "safe_distance_margin_nm=0"}
    assert {(r["algorithm"], r["selection"], r["rule"]) for r in rows if r["choice"]} == {
        ("NG", "min-deviation", "navgame"), ("G", "min-deviation", "navgame"), ("G", "min-risk", "article")}
    assert all(r["complete"] == "True" for r in rows)
    # the seeds differ (ARPA noise), so the spread is a real spread
    by_seed = {r["seed"]: r["min_distance_nm"] for r in main if r["run"].startswith("E_G_min-deviation_s")}
    assert len(set(by_seed.values())) == 2
    assert {r["n_strategies"] for r in rows} == {"5", "6", "7", "16", "38"}
    for s in "ABCDE":
        assert (out / f"figure_set_{s}.png").stat().st_size > 20_000
    assert (out / "deviation_vs_strategies.png").exists()
    report = (out / "REPRODUCTION.md").read_text()
    assert "decision_horizon_min = 25" in report and "G deviates 200-300 % more" in report
    assert "Seeds 1, 2" in report and "## Verdicts against the free choices" in report
    assert "### the article's reading (G, min-risk, article's rule)" in report
    assert "at horizon 20 min" in report and "at margin 0 nm" in report
    assert "(2 of 2 seeds)" in report or "holds in 1 of 2 seeds" in report
    # a second experiment into the same folder is refused, the first is kept
    again = subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", "experiment", "paper",
                            "--scenario", str(scenario), "--out", str(out), "--fmu-dir", str(fmu_dir)],
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 2 and "already holds an experiment" in again.stderr
    assert len(list(csv.DictReader((out / "results.csv").open()))) == len(rows)

    # the same experiment (seed 1, no free choices) stopped by SIGTERM (sent to the command
    # alone) and resumed
    command = [sys.executable, "-m", "navgame.orchestration.cli", "experiment", "paper",
               "--scenario", str(scenario), "--out", str(tmp_path / "stopped"), "--fmu-dir", str(fmu_dir),
               "--control", "decision_horizon_min=25", "--workers", "1", "--no-progress",
               "--seeds", "1", "--no-free-choices"]
    stopped = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    records = tmp_path / "stopped" / "runs"
    deadline = time.monotonic() + 600
    while stopped.poll() is None and len(list(records.glob("*.json"))) < 3:
        assert time.monotonic() < deadline
        time.sleep(0.05)
    stopped.send_signal(signal.SIGTERM)
    _, stderr = stopped.communicate(timeout=300)
    assert stopped.returncode == 143 and "Traceback" not in stderr, stderr
    kept = len(list(records.glob("*.json")))
    assert 3 <= kept < 25 and f"{kept} of 25 runs finished and are kept" in stderr, stderr
    assert "run the same command again to resume" in stderr
    assert not (tmp_path / "stopped" / "results.csv").exists()
    resumed = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert resumed.returncode == 0, resumed.stderr
    meta = json.loads((tmp_path / "stopped" / "experiment.json").read_text())
    assert (meta["reused"], meta["executed"]) == (kept, 25 - kept)

    def results(folder):
        return [{k: v for k, v in row.items() if k != "wall_time_s"}
                for row in csv.DictReader((folder / "results.csv").open())
                if row["seed"] == "1" and row["choice"] == ""]
    assert len(results(tmp_path / "stopped")) == 25
    assert results(tmp_path / "stopped") == results(out)
