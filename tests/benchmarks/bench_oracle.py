"""Cost of the benchmark oracle (orchestration/studies/oracle.py) per (situation, behaviour).

Run: ``python tests/benchmarks/bench_oracle.py [--sample N] [--behaviours keep-course,colregs]``,
or ``--optimisations`` for what the oracle's choices buy on one candidate (not collected by
pytest: pytest's testpaths exclude tests/benchmarks).

In this one process (one core, inprocess engine, strategy set E: 13 candidate runs each), times
:func:`~navgame.orchestration.studies.oracle.oracle_record` on the benchmark's reduced set and
on ``N`` situations of the full set taken at an even stride (so families appear in their
proportions), for each behaviour, on the scenarios the benchmark builds
(:func:`~navgame.orchestration.studies.benchmark.benchmark_scenario`, algorithm G). A first,
untimed call warms the process up (slave classes, caches), as a Dask worker is after its first
task. ``--optimisations`` times one candidate (30 deg) three ways, best of three CPU times:
as the oracle builds it, with every probe of the system recorded, and with the ArpaTracker; and
a keep-course candidate with and without its TargetBehaviour component. Prints each timing (wall and this process's CPU time), the means, and what the full set under
the behaviours costs on one core and on two workers, from the sample's mean CPU times.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time

import numpy as np

from navgame.orchestration.studies.benchmark import BenchmarkConfig, benchmark_scenario
from navgame.orchestration.studies.encounters import all_situations, reduced_set
from navgame.orchestration.runs.engine import run_system
from navgame.orchestration.scenario.model import scenario_from_dict
from navgame.orchestration.scenario.wiring import BEHAVIOUR_SUFFIX, system_from_scenario
from navgame.orchestration.studies.oracle import oracle_record, oracle_scenario, oracle_systems


def _time(situations, behaviours, config, label):
    """Wall and CPU seconds of each oracle record, by behaviour (CPU: this process only, so a
    busy machine shows in the wall time but hardly in the CPU time)."""
    times = {b: [] for b in behaviours}
    cpu = {b: [] for b in behaviours}
    for s in situations:
        for b in behaviours:
            data = benchmark_scenario(s.data, config, "G", b, s.name, config.seeds[0])
            start, start_cpu = time.perf_counter(), time.process_time()
            record = oracle_record(s.name, b, data, config.strategy_set, config.safe_distance_nm)
            times[b].append(time.perf_counter() - start)
            cpu[b].append(time.process_time() - start_cpu)
            steps = data["simulation"]["stop_time_s"] / data["simulation"]["step_s"]
            print(f"{label:8} {s.name:36} {b:12} targets {len(s.data['targets'])}  steps {steps:5.0f}  "
                  f"wall {times[b][-1]:5.2f} s  cpu {cpu[b][-1]:5.2f} s  best {record['best_alteration_deg']:4.0f} deg "
                  f"{record['best_min_distance_nm']:.2f} nm  keeps clear {record['keeps_clear']}")
    for b in behaviours:
        print(f"{label:8} {b:12} wall mean {statistics.mean(times[b]):.2f} s (median "
              f"{statistics.median(times[b]):.2f}, max {max(times[b]):.2f}); cpu mean "
              f"{statistics.mean(cpu[b]):.2f} s (max {max(cpu[b]):.2f}) over {len(times[b])}")
    return cpu


def _cpu(system, repeats=3):
    """Best CPU time of ``repeats`` runs of ``system`` and the recording of the last."""
    best = math.inf
    for _ in range(repeats):
        start = time.process_time()
        recording = run_system(system, "inprocess", None, 20)
        best = min(best, time.process_time() - start)
    return best, recording


def _optimisations(config) -> None:
    alteration = math.radians(30.0)
    for s in (reduced_set()[0], reduced_set()[5]):
        data = benchmark_scenario(s.data, config, "G", "colregs", s.name, config.seeds[0])
        (ours,) = oracle_systems(data, (alteration,))
        candidate = scenario_from_dict(oracle_scenario(data, alteration))
        every_probe = dataclasses.replace(
            ours, probes=system_from_scenario(candidate, capacity=20, with_tracker=False).probes)
        tracked = system_from_scenario(candidate, capacity=20, with_tracker=True)
        run_system(ours, "inprocess", None, 20)                          # warm-up
        times = [_cpu(x)[0] for x in (ours, every_probe, tracked)]
        print(f"{s.name:24} colregs candidate: oracle {times[0]:.3f} s, every probe {times[1]:.3f} s, "
              f"with the tracker {times[2]:.3f} s")
        data = benchmark_scenario(s.data, config, "G", "keep-course", s.name, config.seeds[0])
        (ours,) = oracle_systems(data, (alteration,))
        behaviours = {c.name for c in ours.components if c.name.endswith(BEHAVIOUR_SUFFIX)}
        bare = dataclasses.replace(
            ours, components=tuple(c for c in ours.components if c.name not in behaviours),
            connections=tuple(c for c in ours.connections
                              if c.source not in behaviours and c.target not in behaviours))
        (t_with, r_with), (t_bare, r_bare) = _cpu(ours), _cpu(bare)
        same = np.array_equal(r_with.values[:r_with.rows], r_bare.values[:r_bare.rows])
        print(f"{s.name:24} keep-course candidate: {t_with:.3f} s, without its behaviour components "
              f"{t_bare:.3f} s (trajectories bit-identical: {same})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=20)
    parser.add_argument("--behaviours", default="keep-course,colregs")
    parser.add_argument("--optimisations", action="store_true")
    args = parser.parse_args()
    behaviours = tuple(args.behaviours.split(","))
    config = BenchmarkConfig()
    if args.optimisations:
        _optimisations(config)
        return
    everything = all_situations()
    warm = reduced_set()[0]
    warm_data = benchmark_scenario(warm.data, config, "G", "keep-course", warm.name, config.seeds[0])
    oracle_record(warm.name, "keep-course", warm_data, config.strategy_set, config.safe_distance_nm)
    _time(reduced_set(), behaviours, config, "reduced")
    stride = max(1, len(everything) // args.sample)
    sample = everything[::stride][:args.sample]
    cpu = _time(sample, behaviours, config, "sample")
    total = sum(statistics.mean(v) for v in cpu.values()) * len(everything)
    print(f"full set: {len(everything)} situations x {len(behaviours)} behaviours ~ {total:.0f} CPU s "
          f"({total / 60:.1f} min) on one core, ~{total / 120:.1f} min on two workers "
          f"(sample CPU means {', '.join(f'{b} {statistics.mean(v):.2f} s' for b, v in cpu.items())})")


if __name__ == "__main__":
    main()
