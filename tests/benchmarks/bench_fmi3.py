"""FMI 3.0 variants against FMI 2.0 on Table 1 (issue 18, item 4), measured in one process run.

Run: ``python tests/benchmarks/bench_fmi3.py [--stop-time 5400] [--repeats 5]``. Table 1, set E,
G, on the fmu engine with the FMI 2.0 FMUs and with their FMI 3.0 variants, alternating; prints
the minimum wall time of each (the least disturbed by other load), their ratio, and the largest
difference between the two recordings over every recorded array (0 when identical).
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from navgame.orchestration.runs.run import RunOptions, simulate
from navgame.orchestration.scenario.model import load_scenario, packaged_scenario
from navgame.orchestration.scenario.overrides import apply_overrides


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop-time", type=float, default=5400.0)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    scenario = apply_overrides(load_scenario(packaged_scenario("lisowski2023_table1.toml")),
                               strategy_set="E")
    scenario = scenario.model_copy(update={"simulation": scenario.simulation.model_copy(
        update={"stop_time_s": args.stop_time})})
    walls = {2: math.inf, 3: math.inf}
    recordings = {}
    for version in (2, 3):      # build or find the FMUs, warm the imports
        recordings[version], _ = simulate(scenario, RunOptions(fmi_version=version, progress=False))
        assert recordings[version].complete, recordings[version].error
    for _ in range(args.repeats):
        for version in (2, 3):
            _, wall = simulate(scenario, RunOptions(fmi_version=version, progress=False))
            walls[version] = min(walls[version], wall)
    two, three = recordings[2], recordings[3]
    assert two.columns == three.columns and two.rows == three.rows
    a, b = two.values[:two.rows], three.values[:three.rows]
    identical = bool(np.array_equal(a, b, equal_nan=True) and (two.times == three.times).all())
    nan_mismatches = int((np.isnan(a) != np.isnan(b)).sum())
    largest = float(np.nanmax(np.abs(a - b))) if nan_mismatches == 0 else math.inf
    print(f"Table 1 set E, G, {scenario.simulation.stop_time_s:g} s: FMI 2.0 {walls[2]:.2f} s, FMI 3.0 {walls[3]:.2f} s "
          f"(min of {args.repeats}), FMI 3.0 / FMI 2.0 = {walls[3] / walls[2]:.3f}; "
          f"recordings identical: {identical} (largest difference {largest:g}, "
          f"NaN in one only: {nan_mismatches})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
