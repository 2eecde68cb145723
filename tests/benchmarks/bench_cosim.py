"""Co-simulation benchmarks (issue 8), as ratios measured in one process run.

Run: ``python tests/benchmarks/bench_cosim.py [--stop-time 3600] [--out .]`` (or
``make benchmarks``). Writes ``BENCHMARKS.md`` and ``benchmarks.json``:

* Table 1, set E, G, ``--stop-time`` s at 1 s: wall time of the fmu, inprocess and libcosim
  engines and of fmpy's ``simulate_ssp`` on the exported system, ratios, real-time factors;
* one G decision of Table 1 set E against nashpy (from bench_decision.py);
* wall time and peak memory (max RSS of a fresh process) against the number of targets
  (1, 2, 5, 10, 20) for the fmu engine;
* a cProfile of the fmu engine: the top 10 entries by own time.

Timings on a shared machine are noisy: compare the ratios of one run, not absolute seconds.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import math
import pstats
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from navgame.orchestration.run import RunOptions, simulate  # noqa: E402
from navgame.orchestration.scenario import packaged_scenario, scenario_from_dict  # noqa: E402


def table1(stop_time: float, n_targets: int | None = None):
    """Table 1 (set E, G); with ``n_targets`` > 14, extra targets on a ring converge on the own ship."""
    data = tomllib.loads(packaged_scenario("lisowski2023_table1.toml").read_text())
    data["simulation"]["stop_time_s"] = float(stop_time)
    targets = data["targets"]
    if n_targets is not None:
        extra = [{"speed_kn": 8.0 + (k % 5), "course_deg": (180.0 + 17.0 * k) % 360.0,
                  "distance_nm": 10.0 + 0.3 * k, "bearing_deg": (17.0 * k + 3.0) % 360.0}
                 for k in range(max(0, n_targets - len(targets)))]
        targets = (targets + extra)[:n_targets]
    data["targets"] = targets
    return scenario_from_dict(data, "table1_bench")


def time_engine(scenario, engine: str) -> float:
    recording, wall = simulate(scenario, RunOptions(engine=engine, progress=False))
    assert recording.complete, recording.error
    return wall


def time_simulate_ssp(scenario) -> float | None:
    """fmpy's SSP master on the exported system (None if the export is unavailable)."""
    try:
        from fmpy.ssp.simulation import simulate_ssp

        from navgame.orchestration.export_ssp import export_ssp, fmpy_parameter_set
        from navgame.orchestration.fmu_cache import ensure_fmus
        from navgame.orchestration.system import system_from_scenario
    except ImportError:
        return None
    system = system_from_scenario(scenario, capacity=20)
    with tempfile.TemporaryDirectory() as tmp:
        path = export_ssp(system, ensure_fmus(20), tmp, "table1")
        start = time.perf_counter()
        simulate_ssp(str(path), stop_time=system.stop_time, step_size=system.step,
                     parameter_set=fmpy_parameter_set(path))
        return time.perf_counter() - start


def peak_memory_run(n_targets: int, stop_time: float) -> dict:
    """Wall time and max RSS of one fmu-engine run in a fresh process."""
    code = (f"import sys, json, resource; sys.path.insert(0, {str(HERE)!r});"
            f"from bench_cosim import table1, time_engine;"
            f"wall = time_engine(table1({stop_time}, {n_targets}), 'fmu');"
            f"print(json.dumps({{'wall_s': wall, 'max_rss_mb': "
            f"resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def profile_fmu(scenario, top: int = 10) -> str:
    profiler = cProfile.Profile()
    profiler.enable()
    simulate(scenario, RunOptions(engine="fmu", progress=False))
    profiler.disable()
    buf = io.StringIO()
    pstats.Stats(profiler, stream=buf).sort_stats("tottime").print_stats(top)
    lines = [line for line in buf.getvalue().splitlines() if line.strip()]
    start = next(i for i, line in enumerate(lines) if line.lstrip().startswith("ncalls"))
    return "\n".join(lines[start:start + top + 1])


def decision_ratio(decisions: int = 30, repeats: int = 3) -> dict:
    """nashpy / navgame time of whole G decisions of Table 1 set E (bench_decision.run)."""
    import bench_decision
    r = bench_decision.run(decisions, repeats)
    return {"navgame_ms": 1e3 * r["decide"] / decisions, "nashpy_ms": 1e3 * r["nashpy"] / decisions,
            "ratio": r["nashpy"] / r["decide"], "max_value_difference": r["worst_diff"]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop-time", type=float, default=3600.0)
    parser.add_argument("--out", default=".")
    args = parser.parse_args(argv)
    scenario = table1(args.stop_time)
    time_engine(scenario, "fmu")   # build/cache the FMUs and warm imports outside the timings
    walls = {engine: time_engine(scenario, engine) for engine in ("fmu", "inprocess")}
    try:
        walls["libcosim"] = time_engine(scenario, "libcosim")
    except Exception as exc:  # engine not available on this machine
        walls["libcosim"] = None
        print(f"libcosim engine not measured: {exc}", file=sys.stderr)
    walls["simulate_ssp"] = time_simulate_ssp(scenario)
    fmu = walls["fmu"]
    ratios = {f"fmu/{k}": (fmu / v if v else None) for k, v in walls.items() if k != "fmu"}
    rtf = {k: (args.stop_time / v if v else None) for k, v in walls.items()}
    scaling = {n: peak_memory_run(n, args.stop_time) for n in (1, 2, 5, 10, 20)}
    profile = profile_fmu(scenario)
    decision = decision_ratio()
    results = {"stop_time_s": args.stop_time, "wall_s": walls, "ratios": ratios,
               "real_time_factor": rtf, "targets_scaling": scaling, "decision": decision}
    out = Path(args.out)
    (out / "benchmarks.json").write_text(json.dumps(results, indent=2) + "\n")
    (out / "BENCHMARKS.md").write_text(report(results, profile))
    print(report(results, profile))
    return 0


def _f(x, spec=".2f"):
    return "n/a" if x is None else format(x, spec)


def report(results: dict, profile: str) -> str:
    w, r, rtf = results["wall_s"], results["ratios"], results["real_time_factor"]
    lines = ["# Benchmarks (generated by `python tests/benchmarks/bench_cosim.py`)", "",
             f"Table 1 (15 ships, ArpaTracker with 14 tracks, GameController G with set E), "
             f"{results['stop_time_s']:g} s at 1 s steps, measured in one process run on this "
             f"2-core machine.", "",
             "| master | wall (s) | real-time factor | fmu engine / this |", "|---|---|---|---|"]
    for name in ("fmu", "inprocess", "libcosim", "simulate_ssp"):
        ratio = "1" if name == "fmu" else _f(r.get(f"fmu/{name}"))
        lines.append(f"| {name} | {_f(w.get(name))} | {_f(rtf.get(name), '.0f')} | {ratio} |")
    lines += ["", "Goals: fmu/inprocess <= 1.25; fmu/libcosim <= 0.5; fmu/simulate_ssp <= 1/3; "
              "real-time factor >= 2000.", "",
              "## Cost against the number of targets (fmu engine, fresh process each)", "",
              "| targets | wall (s) | peak RSS (MB) |", "|---|---|---|"]
    for n, v in results["targets_scaling"].items():
        lines.append(f"| {n} | {v['wall_s']:.2f} | {v['max_rss_mb']:.0f} |")
    d = results.get("decision")
    if d:
        lines += ["", "## One G decision (Table 1, set E) against nashpy", "",
                  f"navgame {d['navgame_ms']:.2f} ms, nashpy {d['nashpy_ms']:.2f} ms: "
                  f"ratio {d['ratio']:.1f}x, largest game-value difference {d['max_value_difference']:.1e}."]
    lines += ["", "## Profile of the fmu engine (top 10 by own time)", "", "```", profile, "```", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
