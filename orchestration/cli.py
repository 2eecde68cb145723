"""The ``navgame`` command line (DESIGN.md §8).

Exit status: 0 success; 2 invalid input (the message names what and where, nothing written);
3 simulation failure (partial results marked ``complete: false``); 130/143 interrupted by
SIGINT/SIGTERM (partial results written).
"""
from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

from .errors import EXIT_INVALID_INPUT, EXIT_OK, EXIT_SIMULATION_FAILURE, InvalidInputError, NavgameError

SIGNAL_EXIT = {"SIGINT": 130, "SIGTERM": 143}


def comma_list(text: str) -> tuple[str, ...]:
    """``a, b,c`` -> ``("a", "b", "c")`` (an argparse type; empty items dropped)."""
    return tuple(part.strip() for part in text.split(",") if part.strip())


def add_sweep_options(p) -> None:
    """The options every Dask sweep command shares (sensitivity, benchmark)."""
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler "
                   "(tcp://host:8786); default: a local cluster")
    p.add_argument("--workers", type=_positive_int, default=2,
                   help="worker processes of the local cluster (1 thread each; default 2)")
    p.add_argument("--engine", choices=["inprocess", "fmu"], default="inprocess",
                   help="co-simulation engine of the runs (same results; default inprocess)")
    p.add_argument("--retries", type=int, default=2, help="retries of a task that raised")
    p.add_argument("--no-progress", action="store_true")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def build_parser() -> argparse.ArgumentParser:
    from navgame.fmus.builder import DEFAULT_MAX_TARGETS
    parser = argparse.ArgumentParser(prog="navgame", description=(
        "Game (G) and non-game (NG) collision-avoidance control of ships as FMI co-simulation "
        "(Lisowski 2023)."))
    sub = parser.add_subparsers(dest="command", required=True)

    build = sub.add_parser("build-fmus", help="build the ShipDynamics, ArpaTracker, GameController and TargetBehaviour FMUs")
    build.add_argument("--out", default="fmus-build", help="output directory (default: fmus-build)")
    build.add_argument("--max-targets", type=_positive_int, default=DEFAULT_MAX_TARGETS,
                       help=f"slot capacity of the tracker and controller (default {DEFAULT_MAX_TARGETS})")

    run = sub.add_parser("run", help="run one scenario")
    run.add_argument("scenario", help="scenario TOML file")
    run.add_argument("--algorithm", choices=["G", "NG"])
    run.add_argument("--strategy-set", choices=["A", "B", "C", "D", "E"])
    run.add_argument("--selection", choices=["min-deviation", "min-risk"])
    run.add_argument("--engine", choices=["fmu", "inprocess", "libcosim"], default="fmu",
                     help="fmu: FMUs through fmpy (default); inprocess: the slave classes without FMI; "
                          "libcosim: the exported OSP system run by libcosim")
    run.add_argument("--seed", type=int)
    run.add_argument("--out", default=None, help="result directory (default: results/<scenario name>)")
    run.add_argument("--overwrite", action="store_true", help="replace results already in --out")
    run.add_argument("--max-targets", type=_positive_int, default=DEFAULT_MAX_TARGETS)
    run.add_argument("--fmu-dir", default=None, help="use prebuilt FMUs from this directory")
    run.add_argument("--no-progress", action="store_true")
    run.add_argument("--set", action="append", default=[], dest="set_values",
                     metavar="COMPONENT.VARIABLE=VALUE",
                     help="override a parameter of a component (own, a target's name, tracker, "
                          "controller) in SI units, e.g. own.fault_step_error_time=30 (repeatable)")
    run.add_argument("--output-schema", default=None, metavar="FILE.json",
                     help="also write the run as DNV maritime-schema OutputSchema JSON")
    run.add_argument("--traffic-situation", default=None, metavar="FILE.json",
                     help="the maritime-schema TrafficSituation the scenario was imported from "
                          "(geographic origin and ship ids of --output-schema)")

    experiment = sub.add_parser("experiment", help="run one of the article's experiments")
    experiment.add_argument("name", choices=["paper"], help="paper: Table 1 x sets A-E x {G, NG}")
    experiment.add_argument("--out", default="results/paper")
    experiment.add_argument("--scenario", default=None, help="default: the packaged Table 1 scenario")
    experiment.add_argument("--workers", type=_positive_int, default=2)
    experiment.add_argument("--engine", choices=["fmu", "inprocess"], default="fmu")
    experiment.add_argument("--max-targets", type=_positive_int, default=DEFAULT_MAX_TARGETS)
    experiment.add_argument("--fmu-dir", default=None)
    experiment.add_argument("--no-progress", action="store_true")
    experiment.add_argument("--control", action="append", default=[], metavar="KEY=VALUE",
                            help="override a [control] key of the scenario for every run, e.g. "
                                 "decision_horizon_min=30 (repeatable; VALUE is TOML)")
    for name, handler in COMMANDS.items():
        sub.choices[name].set_defaults(handler=handler)
    for module_name in COMMAND_MODULES:
        importlib.import_module(module_name).register(sub)
    return parser


def cmd_build_fmus(args) -> int:
    from navgame.fmus.builder import build_all
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {out}: exists and is not a directory")
    paths = build_all(out, args.max_targets)
    for model, path in paths.items():
        print(f"{model}: {path}")
    return EXIT_OK


def cmd_run(args) -> int:
    from .run import RunOptions, apply_overrides, run_scenario
    from .scenario import load_scenario
    scenario = load_scenario(args.scenario)
    if args.seed is not None and not 0 <= args.seed < 2 ** 31:
        raise InvalidInputError(f"--seed {args.seed}: must be in [0, 2^31) (the FMUs take it as "
                                "an FMI Integer)")
    scenario = apply_overrides(scenario, algorithm=args.algorithm, strategy_set=args.strategy_set,
                               selection=args.selection, seed=args.seed)
    name = Path(args.scenario).stem
    out = args.out or str(Path("results") / name)
    options = RunOptions(engine=args.engine, capacity=args.max_targets, fmu_dir=args.fmu_dir,
                         progress=not args.no_progress and sys.stderr.isatty(),
                         set_values=tuple(args.set_values))
    schema_request = None
    if args.output_schema or args.traffic_situation:
        if not args.output_schema:
            raise InvalidInputError("--traffic-situation needs --output-schema FILE.json")
        from .maritime_output import OutputSchemaRequest
        schema_request = OutputSchemaRequest.prepare(args.output_schema, args.traffic_situation, scenario, name)
    summary, recording = run_scenario(scenario, name, out, options, overwrite=args.overwrite)
    if schema_request is not None:
        schema_request.write(scenario, recording)
    def nm(value):
        return "n/a" if value is None else f"{value:.3f} nm"
    print(f"results in {out}: final deviation {nm(summary['final_deviation_nm'])}, "
          f"min distance {nm(summary['min_distance_nm'])}, D_s violations "
          f"{summary['ds_violations']}, wall time {summary['wall_time_s']:.2f} s")
    if "figure_error" in recording.extra:
        print(f"navgame: warning: trajectory.png not drawn ({recording.extra['figure_error']})",
              file=sys.stderr)
    if recording.interrupted_by:
        print(f"navgame: {recording.error}; partial results written (complete: false)", file=sys.stderr)
        return SIGNAL_EXIT.get(recording.interrupted_by, EXIT_SIMULATION_FAILURE)
    if not recording.complete:
        print(f"navgame: simulation failed: {recording.error}; partial results written "
              f"(complete: false)", file=sys.stderr)
        return EXIT_SIMULATION_FAILURE
    return EXIT_OK


def cmd_experiment(args) -> int:
    from .experiment import run_paper_experiment
    from .experiment import parse_control_overrides
    overrides = parse_control_overrides(args.control)
    rows = run_paper_experiment(args.out, scenario_path=args.scenario, workers=args.workers,
                                control_overrides=overrides,
                                engine=args.engine, fmu_dir=args.fmu_dir, capacity=args.max_targets,
                                progress=not args.no_progress and sys.stderr.isatty())
    failed = [r["run"] for r in rows if not r["complete"]]
    print(f"{len(rows)} runs; results in {args.out}: results.csv, REPRODUCTION.md, figure_set_*.png, "
          f"deviation_vs_strategies.png, runs/")
    if failed:
        print(f"navgame: incomplete runs: {', '.join(failed)}", file=sys.stderr)
        return EXIT_SIMULATION_FAILURE
    return EXIT_OK


def failed_runs_status(failures: dict[str, str]) -> int:
    """Exit status of a sweep: 0, or 3 after listing the failed runs on stderr."""
    if not failures:
        return EXIT_OK
    print("navgame: failed runs: " + ", ".join(f"{k} ({v})" for k, v in sorted(failures.items())),
          file=sys.stderr)
    return EXIT_SIMULATION_FAILURE


COMMANDS = {"build-fmus": cmd_build_fmus, "run": cmd_run, "experiment": cmd_experiment}
#: Modules that add further subcommands: each has ``register(subparsers)``, which adds its
#: parser(s) with ``set_defaults(handler=function(args) -> exit status)``.
COMMAND_MODULES: tuple[str, ...] = ("navgame.orchestration.cli_sensitivity",
                                     "navgame.orchestration.cli_interop",
                                     "navgame.orchestration.cli_benchmark")


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.handler(args)
    except InvalidInputError as exc:
        print(f"navgame: error: {exc}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    except NavgameError as exc:
        print(f"navgame: error: {exc}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        print("navgame: interrupted", file=sys.stderr)
        return 130


def run_cli() -> None:
    """Console-script entry point: :func:`main`, then leave without interpreter finalisation.

    pythonfmu 0.7 FMUs embed into the host's interpreter, and its finalisation after they were
    unloaded can abort the process (``free(): corrupted unsorted chunks``, status -6; seen here
    once in about 140 CLI runs with the fmu engine; pythonfmu issues #228/#229). Every result is
    written and closed before :func:`main` returns, so the exit status is made final here with
    ``os._exit`` after flushing the standard streams and the logging handlers.
    """
    import logging
    import os
    code = main()
    logging.shutdown()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(code if isinstance(code, int) else 1)


if __name__ == "__main__":
    run_cli()
