"""SIGINT and SIGTERM stop a run cleanly: exit 130/143, summary.json with complete: false,
every file whole (issue 9)."""
import csv
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("sig,status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_stops_the_run_and_keeps_whole_partial_results(tmp_path, sig, status):
    text = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text()
    scenario = tmp_path / "long.toml"
    scenario.write_text(text.replace("stop_time_s = 5400", "stop_time_s = 400000"))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "navgame.orchestration.cli", "run", str(scenario),
                             "--engine", "inprocess", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(12.0)          # imports and set-up done; the master loop is running (~5 min run)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == status, stderr
    assert "Traceback" not in stderr and "interrupted by" in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and signal.Signals(sig).name in summary["error"]
    rows = list(csv.reader((out / "timeseries.csv").open()))
    assert len(rows) > 2 and all(len(r) == len(rows[0]) for r in rows)
    assert float(rows[-1][0]) == summary["sim_time_s"] < 400000
    assert not list(out.glob(".*.tmp"))
