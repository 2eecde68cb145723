"""Throughput of the sensitivity sweep on a local Dask cluster: 2 workers against 1, in one run.

Run: ``python tests/benchmarks/bench_sensitivity_workers.py [--runs N] [--set E] [--stop-time-s S]``
(not collected by pytest: pytest's testpaths exclude tests/benchmarks).

The same ``N`` closed-loop runs of the article's Table 1 (game control G, the log-bias errors of
the sweep's grid, inprocess engine) are executed as Dask tasks -- exactly what
``navgame sensitivity`` submits (:func:`navgame.orchestration.studies.sensitivity.execute_run`, each
writing its own run file) -- first on a ``LocalCluster`` of 1 worker, then of 2 workers
(processes, 1 thread each). The clock runs from the first submit to the last result; cluster
start-up and the workers' first imports (a warm-up call on every worker) are excluded. Printed:
runs per minute for each cluster, and their ratio: per pair, from the best walls of the
``--repeats`` alternations, and in the pair where other processes used the least CPU. Anything
else running on the machine makes the ratio smaller, so each measurement also prints the CPU time
other processes used meanwhile (machine busy time from /proc/stat minus the workers' and this
process's own CPU time); trust a ratio only when that is near 0. Last, the same for plain
Python (a fixed loop in 1 and in 2 processes): what the machine itself delivers at that time.
"""
from __future__ import annotations

import argparse
import importlib
import os
import tempfile
import time
from pathlib import Path

from navgame.orchestration.scenario.model import load_scenario, packaged_scenario
from navgame.orchestration.studies.dask_sweep import Task, dask_client, run_tasks
from navgame.orchestration.studies.sensitivity import (SweepConfig, execute_run, fingerprint, run_specs,
                                                       sweep_base)


def _warm_up() -> int:
    importlib.import_module("navgame.orchestration.runs.run")
    importlib.import_module("navgame.fmus.game_controller_slave")
    return os.getpid()


def _spin(iterations: int) -> float:
    """Fixed pure-Python work; returns its wall time (s)."""
    start = time.perf_counter()
    x = 0
    for i in range(iterations):
        x += i * i % 7
    return time.perf_counter() - start


def machine_scaling(iterations: int = 30_000_000) -> float:
    """Work done by 2 concurrent processes over that of 1 in the same time (2.0 = ideal)."""
    import multiprocessing
    context = multiprocessing.get_context("spawn")
    with context.Pool(2) as pool:
        pool.map(_spin, [1000, 1000])                           # start both processes
        one = pool.apply(_spin, (iterations,))
        two = max(pool.map(_spin, [iterations, iterations], chunksize=1))
    return 2.0 * one / two


def _busy_cpu_seconds() -> float:
    """CPU time (s) the whole machine has spent busy since boot (/proc/stat, all CPUs)."""
    fields = [int(x) for x in open("/proc/stat").readline().split()[1:]]
    idle = fields[3] + fields[4]                              # idle + iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def throughput(workers: int, specs, out: Path, label: str) -> tuple[float, float, float, float]:
    """(wall s, summed run time s, CPU s of our processes, CPU s used by *other* processes
    meanwhile) of ``specs`` on a local cluster of ``workers``."""
    runs_dir = out / label
    runs_dir.mkdir(parents=True)
    tasks = [Task(f"bench-{label}-{spec.run_id}", execute_run,
                  (spec, str(runs_dir), "benchmark", "inprocess")) for spec in specs]
    with dask_client(None, workers) as client:
        client.run(_warm_up)
        ours0 = sum(client.run(time.process_time).values()) + time.process_time()
        busy0 = _busy_cpu_seconds()
        start = time.perf_counter()
        outcomes = run_tasks(client, tasks, retries=0)
        wall = time.perf_counter() - start
        ours = sum(client.run(time.process_time).values()) + time.process_time() - ours0
        foreign = _busy_cpu_seconds() - busy0 - ours
    failed = [o.key for o in outcomes if not o.ok or not o.result["complete"]]
    if failed:
        raise SystemExit(f"runs failed: {failed}")
    return wall, sum(o.result["wall_time_s"] for o in outcomes), ours, max(0.0, foreign)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--set", default="E")
    parser.add_argument("--stop-time-s", type=float, default=None)
    parser.add_argument("--repeats", type=int, default=1, help="alternate 1 and 2 workers this "
                        "often; the best wall time of each counts")
    args = parser.parse_args()
    deltas = tuple(sorted({0.0, *[0.5 * (i + 1) / args.runs for i in range(args.runs - 1)]}))
    config = SweepConfig(sets=(args.set,), components=("V0",), stop_time_s=args.stop_time_s,
                         deltas={"V0": deltas})
    base = sweep_base(load_scenario(packaged_scenario("lisowski2023_table1.toml")), config)
    specs = run_specs(base, config)
    print(f"{len(specs)} runs of Table 1, set {args.set}, stop time {base.simulation.stop_time_s:g} s, "
          f"fingerprint {fingerprint(base)}; load average before: {os.getloadavg()[0]:.2f}")
    pairs = []
    with tempfile.TemporaryDirectory() as tmp:
        for repeat in range(args.repeats):
            pair = {}
            for workers in (1, 2):
                wall, busy, ours, foreign = throughput(workers, specs, Path(tmp),
                                                       f"{repeat}_{workers}")
                pair[workers] = (wall, foreign)
                print(f"{workers} worker(s): {wall:6.1f} s wall, {busy:6.1f} s summed run time, "
                      f"{60.0 * len(specs) / wall:5.1f} runs/min; CPU-s: ours {ours:5.1f}, other "
                      f"processes {foreign:5.1f}")
            pairs.append(pair)
            print(f"  pair {repeat + 1}: 2 workers / 1 worker = {pair[1][0] / pair[2][0]:.2f}x")
        scaling = machine_scaling()
    best = {w: min(p[w][0] for p in pairs) for w in (1, 2)}
    quiet = min(pairs, key=lambda p: p[1][1] + p[2][1])
    print(f"throughput 2 workers / 1 worker: {best[1] / best[2]:.2f}x (best walls of "
          f"{args.repeats}); in the quietest pair ({quiet[1][1] + quiet[2][1]:.1f} CPU-s used by "
          f"other processes): {quiet[1][0] / quiet[2][0]:.2f}x; load average after: "
          f"{os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")
    print(f"the machine itself, right after: 2 processes of pure Python do {scaling:.2f}x the work "
          f"of 1 (2.00 = two free cores)")


if __name__ == "__main__":
    main()
