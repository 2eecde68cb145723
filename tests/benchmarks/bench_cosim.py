"""Co-simulation benchmarks (issue 8), as ratios measured in one process run.

Run: ``python tests/benchmarks/bench_cosim.py [--stop-time 3600] [--out .]`` (or
``make benchmarks``). Writes ``BENCHMARKS.md`` and ``benchmarks.json``:

* Table 1, set E, G, ``--stop-time`` s at 1 s: wall time of the fmu, inprocess and libcosim
  engines and of fmpy's ``simulate_ssp`` on the exported system, ratios, real-time factors;
* one G decision of Table 1 set E against nashpy (from bench_decision.py);
* wall time and peak memory (max RSS of a fresh process) against the number of targets
  (1, 2, 5, 10, 20) for the fmu engine;
* a cProfile of the fmu engine: the top 10 entries by own time;
* with ``--baseline REV`` (a git revision, e.g. the commit before an optimisation): the same
  fmu/inprocess timings and profile of that revision's code, measured in the same run (a git
  worktree put first on ``PYTHONPATH`` in a subprocess), so "before" and "after" share the
  machine's load.

Engine wall times are the minimum of ``--repeats`` runs (alternating engines): the minimum is the
least disturbed by other load. Timings on a shared machine are noisy: compare the ratios of one
run, not absolute seconds.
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



def _first_module(*names):
    """The first of ``names`` that imports: ``--baseline`` runs this file on older revisions,
    whose orchestration modules had other names (flat, before the subpackages)."""
    import importlib
    for name in names:
        try:
            return importlib.import_module(name)
        except ModuleNotFoundError:
            continue
    raise ModuleNotFoundError(names[0])


_run = _first_module("navgame.orchestration.runs.run", "navgame.orchestration.run")
_scenario = _first_module("navgame.orchestration.scenario.model", "navgame.orchestration.scenario")
RunOptions, simulate = _run.RunOptions, _run.simulate
packaged_scenario, scenario_from_dict = _scenario.packaged_scenario, _scenario.scenario_from_dict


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

        from navgame.orchestration.cosim.fmu_cache import ensure_fmus
        from navgame.orchestration.interop.ssp import export_ssp, fmpy_parameter_set
        from navgame.orchestration.scenario.wiring import system_from_scenario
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
    """Wall time of a warm fmu-engine run (the second in a fresh process: the first pays the
    FMU extraction and the embedded interpreter's start) and the process's max RSS."""
    code = (f"import sys, json, resource; sys.path.insert(0, {str(HERE)!r});"
            f"from bench_cosim import table1, time_engine;"
            f"scenario = table1({stop_time}, {n_targets}); time_engine(scenario, 'fmu');"
            f"wall = time_engine(scenario, 'fmu');"
            f"print(json.dumps({{'wall_s': wall, 'max_rss_mb': "
            f"resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}), flush=True);"
            f"import os; os._exit(0)")    # skip finalisation: pythonfmu can abort there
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


def transport_floor(calls: int = 20000) -> dict:
    """Cost of one FMI call through pythonfmu against the same slave method called directly.

    One ShipDynamics instance: ``fmi2GetReal`` of its 6 outputs via the raw ctypes function (as
    the fmu engine calls it) against the slave's ``get_real`` in Python (as the inprocess engine
    does), ``calls`` times each; microseconds per call. The difference is the transport's floor
    per call, paid ~40 times per communication step on Table 1.
    """
    from navgame.orchestration.cosim.components import (FmuComponent, InprocessComponent, extract_fmu,
                                                        interface_from_fmu)
    from navgame.orchestration.cosim.fmu_cache import ensure_fmus
    path = ensure_fmus(20)["ShipDynamics"]
    interface, md = interface_from_fmu(path)
    vrs = [interface.variable(n, "ship").value_reference
           for n in ("north", "east", "course", "yaw_rate", "rudder_angle", "speed_over_ground")]
    fmu = FmuComponent("ship", path, extract_fmu(path), md)
    fmu.initialize(0.0, 10.0, [])
    from navgame.fmus.ship_dynamics_slave import ShipDynamicsSlave
    direct = InprocessComponent("ship", ShipDynamicsSlave)
    direct.initialize(0.0, 10.0, [])
    result = {}
    for name, component in (("fmu", fmu), ("inprocess", direct)):
        read = component.reader("Real", vrs)
        step = component.stepper()
        start = time.perf_counter()
        for _ in range(calls):
            read()
        result[f"{name}_get_us"] = 1e6 * (time.perf_counter() - start) / calls
        start = time.perf_counter()
        for i in range(calls):
            step(float(i), 0.1)
        result[f"{name}_step_us"] = 1e6 * (time.perf_counter() - start) / calls
    fmu.terminate()
    return result


def engine_walls(scenario, engines, repeats: int) -> dict:
    """Minimum wall time per engine over ``repeats`` alternating runs."""
    best = {engine: math.inf for engine in engines}
    for _ in range(repeats):
        for engine in engines:
            best[engine] = min(best[engine], time_engine(scenario, engine))
    return best


def measure_core(stop_time: float, repeats: int) -> dict:
    """fmu and inprocess walls (min of ``repeats``) and the fmu profile of the code on the path."""
    scenario = table1(stop_time)
    time_engine(scenario, "fmu")          # build/cache the FMUs and warm imports
    walls = engine_walls(scenario, ("fmu", "inprocess"), repeats)
    return {"wall_s": walls, "profile": profile_fmu(scenario)}


def baseline_core(revision: str, stop_time: float, repeats: int) -> dict:
    """:func:`measure_core` of git ``revision``'s code, in a subprocess on a temporary worktree."""
    root = Path(subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=HERE, check=True,
                               capture_output=True, text=True).stdout.strip())
    commit = subprocess.run(["git", "rev-parse", "--short", revision], cwd=root, check=True,
                            capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="navgame_baseline_") as tmp:
        tree, package = Path(tmp) / "tree", Path(tmp) / "path" / "navgame"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), commit], cwd=root, check=True)
        try:
            package.mkdir(parents=True)
            for name in ("models", "fmus", "orchestration", "scenarios"):
                (package / name).symlink_to(tree / name, target_is_directory=True)
            code = (f"import sys, json; sys.path.insert(0, {str(HERE)!r});"
                    f"from bench_cosim import measure_core;"
                    f"print(json.dumps(measure_core({stop_time}, {repeats})), flush=True);"
                    f"import os; os._exit(0)")   # skip finalisation: pythonfmu can abort there
            env = {**__import__("os").environ, "PYTHONPATH": str(package.parent)}
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 check=True, env=env, cwd=tmp)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=root)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    result["revision"] = commit
    return result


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
    parser.add_argument("--repeats", type=int, default=3, help="runs per engine (minimum taken)")
    parser.add_argument("--baseline", default=None, metavar="REV",
                        help="also measure this git revision's code (before/after in one run)")
    args = parser.parse_args(argv)
    scenario = table1(args.stop_time)
    time_engine(scenario, "fmu")   # build/cache the FMUs and warm imports outside the timings
    baseline = baseline_core(args.baseline, args.stop_time, args.repeats) if args.baseline else None
    walls = engine_walls(scenario, ("fmu", "inprocess"), args.repeats)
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
    floor = transport_floor()
    results = {"stop_time_s": args.stop_time, "repeats": args.repeats, "wall_s": walls,
               "ratios": ratios, "real_time_factor": rtf, "targets_scaling": scaling,
               "decision": decision, "baseline": baseline, "transport_floor": floor}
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
    scaling = results["targets_scaling"]
    for n, v in scaling.items():
        lines.append(f"| {n} | {v['wall_s']:.2f} | {v['max_rss_mb']:.0f} |")
    ns = sorted(scaling, key=int)
    if len(ns) >= 2:
        lo, hi = scaling[ns[0]]["wall_s"], scaling[ns[-1]]["wall_s"]
        lines += ["", f"From {ns[0]} to {ns[-1]} targets the wall time grows {hi / lo:.2f}x for "
                  f"{int(ns[-1]) / int(ns[0]):.0f}x the targets (linear growth would be at most "
                  f"{int(ns[-1]) / int(ns[0]):.0f}x; the fixed cost of the own ship, tracker and "
                  "controller keeps it below)."]
    d = results.get("decision")
    if d:
        lines += ["", "## One G decision (Table 1, set E) against nashpy", "",
                  f"navgame {d['navgame_ms']:.2f} ms, nashpy {d['nashpy_ms']:.2f} ms: "
                  f"ratio {d['ratio']:.1f}x, largest game-value difference {d['max_value_difference']:.1e}."]
    f = results.get("transport_floor")
    if f:
        lines += ["", "## The FMI transport's floor (one ShipDynamics, per call)", "",
                  "| call | through pythonfmu (fmu engine) | slave method directly (inprocess) | difference |",
                  "|---|---|---|---|",
                  f"| get 6 Reals | {f['fmu_get_us']:.1f} us | {f['inprocess_get_us']:.1f} us | "
                  f"{f['fmu_get_us'] - f['inprocess_get_us']:.1f} us |",
                  f"| doStep 0.1 s | {f['fmu_step_us']:.1f} us | {f['inprocess_step_us']:.1f} us | "
                  f"{f['fmu_step_us'] - f['inprocess_step_us']:.1f} us |", "",
                  "Table 1 makes about 20 gets, 4 sets and 17 doSteps per communication step; at "
                  "these differences the transport alone costs "
                  f"{(20 * (f['fmu_get_us'] - f['inprocess_get_us']) + 17 * (f['fmu_step_us'] - f['inprocess_step_us'])) * 1e-6 * results['stop_time_s']:.2f} s "
                  "of the run."]
    b = results.get("baseline")
    if b:
        bw = b["wall_s"]
        lines += ["", f"## Before and after: revision {b['revision']} against this code (same run)", "",
                  "| code | fmu (s) | inprocess (s) | fmu / inprocess | real-time factor (fmu) |",
                  "|---|---|---|---|---|",
                  f"| {b['revision']} (before) | {bw['fmu']:.2f} | {bw['inprocess']:.2f} | "
                  f"{bw['fmu'] / bw['inprocess']:.2f} | {results['stop_time_s'] / bw['fmu']:.0f} |",
                  f"| this code (after) | {w['fmu']:.2f} | {w['inprocess']:.2f} | "
                  f"{w['fmu'] / w['inprocess']:.2f} | {results['stop_time_s'] / w['fmu']:.0f} |",
                  "", f"fmu engine speed-up: {bw['fmu'] / w['fmu']:.2f}x.", "",
                  f"### Profile before ({b['revision']}, fmu engine, top 10 by own time)", "",
                  "```", b["profile"], "```"]
    lines += ["", "## Profile of the fmu engine (top 10 by own time)", "", "```", profile, "```", ""]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
