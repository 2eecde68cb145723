"""The sensitivity sweep on a real Dask cluster on loopback: a ``dask scheduler`` and two
``dask worker`` processes started here, one worker killed mid-sweep, every result exactly once;
then a restart that reuses the run files, a refused restart under other code and a report rebuilt
from the runs; then the CLI on its default local cluster."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from navgame.orchestration.errors import InvalidInputError
from navgame.orchestration.scenario.model import packaged_scenario
from navgame.orchestration.studies import sensitivity
from navgame.orchestration.studies.sensitivity import SweepConfig, run_sensitivity

TABLE1 = packaged_scenario("lisowski2023_table1.toml")
DASK = Path(sys.executable).with_name("dask")
#: 2 sets x (baseline + 3 errors) = 8 runs of 20 simulated minutes (~1-2 s each).
CONFIG = SweepConfig(sets=("A", "E"), components=("V0", "Dk"), stop_time_s=1200.0,
                     deltas={"V0": (-0.5, 0.0, 0.5), "Dk": (0.0, 0.05)})
RUN_IDS = {f"{s}_{rid}" for s in "AE" for rid in ("baseline", "V0_-0.5kn", "V0_+0.5kn", "Dk_+0.05nm")}
POINTS = 2 * (3 + 2)


def _start(args, log):
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    return subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env,
                            start_new_session=True)


def _stop(proc):
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=15)


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two single-threaded workers (no nanny: a killed worker stays dead)."""
    from distributed import Client
    scheduler_file = tmp_path / "scheduler.json"
    log = open(tmp_path / "dask.log", "w")
    procs = [_start([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                     "--no-dashboard", "--scheduler-file", str(scheduler_file)], log)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert scheduler_file.exists(), (tmp_path / "dask.log").read_text()
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        workers = [_start([str(DASK), "worker", address, "--nthreads", "1", "--no-nanny",
                           "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{i}"], log)
                   for i in (1, 2)]
        procs += workers
        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
            pids = client.run(os.getpid)                       # worker address -> pid
            assert sorted(pids.values()) == sorted(p.pid for p in workers)
            yield address, client, pids, {p.pid: p for p in workers}
    finally:
        for proc in reversed(procs):
            _stop(proc)
        log.close()


def _files(runs: Path) -> dict[str, dict]:
    return {p.stem: json.loads(p.read_text()) for p in runs.glob("*.json")}


def test_a_worker_killed_mid_sweep_loses_and_duplicates_nothing(tmp_path, cluster, monkeypatch):
    address, client, pids, workers = cluster
    out = tmp_path / "sweep"
    result = {}
    sweep = threading.Thread(target=lambda: result.update(r=run_sensitivity(
        TABLE1, out, CONFIG, scheduler=address, progress=False)))
    sweep.start()
    # kill a worker while it holds a task, after the first result is in
    victim = interrupted = None
    deadline = time.monotonic() + 120
    while victim is None and time.monotonic() < deadline and sweep.is_alive():
        done = set(_files(out / "runs")) if (out / "runs").is_dir() else set()
        busy = {a: keys for a, keys in client.processing().items() if keys}
        if done and busy:
            address_busy, keys = next(iter(busy.items()))
            victim = pids[address_busy]
            os.kill(victim, signal.SIGKILL)
            workers[victim].wait(timeout=30)
            after = set(_files(out / "runs"))
            prefix = f"navgame-sensitivity-{json.loads((out / 'sweep.json').read_text())['fingerprint']}-"
            interrupted = {k[len(prefix):] for k in keys} - after
        time.sleep(0.05)
    sweep.join(timeout=300)
    assert victim is not None, "no worker was busy while the sweep ran"
    assert not sweep.is_alive() and "r" in result
    assert interrupted, "the killed worker held no unfinished task"
    survivor = next(pid for pid in workers if pid != victim)

    r = result["r"]
    assert r.failures == {} and r.runs_total == r.runs_executed == len(RUN_IDS)
    files = _files(out / "runs")
    assert set(files) == RUN_IDS                                   # every run, no stray file
    assert all(f["complete"] and f["run_id"] == rid for rid, f in files.items())
    for rid in interrupted:                                        # redone by the survivor
        assert files[rid]["worker"]["pid"] == survivor
    with open(out / "sensitivity.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == POINTS
    assert len({(row["component"], row["delta"], row["n"]) for row in rows}) == POINTS
    assert {row["run_id"] for row in rows} == RUN_IDS
    assert all(row["s_dynamic"] != "" and row["s_static"] != "" for row in rows)
    assert all(float(row["s_dynamic"]) == 0.0 for row in rows if row["run_id"].endswith("baseline"))
    for k in (9, 11):
        assert (out / f"figure_{k}.png").is_file()
    assert "## The article's conclusions" in (out / "REPRODUCTION_sensitivity.md").read_text()

    # restart: every run file is reused untouched; a deleted one is run again, alone
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    again = run_sensitivity(TABLE1, out, CONFIG, scheduler=address, progress=False)
    assert (again.runs_reused, again.runs_executed) == (len(RUN_IDS), 0)
    assert stamps == {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.json")}
    (out / "runs" / "E_Dk_+0.05nm.json").unlink()
    third = run_sensitivity(TABLE1, out, CONFIG, scheduler=address, progress=False)
    assert (third.runs_reused, third.runs_executed) == (len(RUN_IDS) - 1, 1)
    assert set(_files(out / "runs")) == RUN_IDS
    assert _files(out / "runs")["E_Dk_+0.05nm"]["worker"]["pid"] == survivor
    history = json.loads((out / "sensitivity.json").read_text())["invocations"]
    assert [h["executed"] for h in history] == [len(RUN_IDS), 0, 1]

    # other navgame code: its runs are not mixed with new ones, but the report can be rebuilt
    monkeypatch.setattr(sensitivity, "code_fingerprint", lambda: "0000000000000000")
    with pytest.raises(InvalidInputError, match="other navgame code"):
        run_sensitivity(TABLE1, out, CONFIG, scheduler=address, progress=False)
    (out / "sensitivity.csv").unlink()
    rebuilt = run_sensitivity(TABLE1, out, CONFIG, progress=False, report_only=True)
    assert (rebuilt.runs_reused, rebuilt.runs_executed, rebuilt.failures) == (len(RUN_IDS), 0, {})
    assert len(list(csv.DictReader(open(out / "sensitivity.csv", newline="")))) == POINTS
    assert "report rebuilt from 8 run files" in (out / "REPRODUCTION_sensitivity.md").read_text()
    with pytest.raises(InvalidInputError, match="no sensitivity sweep"):
        run_sensitivity(TABLE1, tmp_path / "empty", CONFIG, progress=False, report_only=True)


def navgame(*args):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


def test_cli_on_its_default_local_cluster(tmp_path):
    out = tmp_path / "cli"
    proc = navgame("sensitivity", TABLE1, "--out", out, "--workers", "2", "--sets", "A",
                   "--components", "Ds", "--stop-time-s", "300")
    assert proc.returncode == 0, proc.stderr
    assert "9 points, 9 runs (0 reused, 9 run now)" in proc.stdout
    rows = list(csv.DictReader(open(out / "sensitivity.csv", newline="")))
    assert [float(r["delta"]) for r in rows] == [-40, -30, -20, -10, 0, 25, 50, 75, 100]
    assert len(list((out / "runs").glob("*.json"))) == 9 and (out / "figure_12.png").is_file()
    # a scenario that cannot be swept: exit 2, nothing written
    bad = navgame("sensitivity", Path(__file__).parents[2] / "scenarios" / "demo_two_ships.toml",
                  "--out", tmp_path / "bad")
    assert bad.returncode == 2 and "[control]" in bad.stderr and "Traceback" not in bad.stderr
    assert not (tmp_path / "bad").exists()
    other = navgame("sensitivity", TABLE1, "--out", out, "--keep-noise", "--sets", "A",
                    "--components", "Ds", "--stop-time-s", "300")
    assert other.returncode == 2 and "another scenario or configuration" in other.stderr
