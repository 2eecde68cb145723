"""``navgame experiment paper``: the article's §4.1 experiment (Table 1 x sets A-E x G/NG)."""
from __future__ import annotations

import sys

from ..errors import EXIT_OK, EXIT_SIMULATION_FAILURE
from .options import positive_int, progress_wanted

__all__ = ["cmd_experiment", "register"]


def register(sub) -> None:
    """Add the ``experiment`` subcommand."""
    from navgame.fmus.builder import DEFAULT_MAX_TARGETS
    experiment = sub.add_parser("experiment", help="run one of the article's experiments")
    experiment.add_argument("name", choices=["paper"], help="paper: Table 1 x sets A-E x {G, NG}")
    experiment.add_argument("--out", default="results/paper")
    experiment.add_argument("--scenario", default=None, help="default: the packaged Table 1 scenario")
    experiment.add_argument("--workers", type=positive_int, default=2)
    experiment.add_argument("--engine", choices=["fmu", "inprocess"], default="fmu")
    experiment.add_argument("--max-targets", type=positive_int, default=DEFAULT_MAX_TARGETS)
    experiment.add_argument("--fmu-dir", default=None)
    experiment.add_argument("--no-progress", action="store_true")
    experiment.add_argument("--seeds", default="1-5",
                            help="seeds, e.g. 1-5 (default) or 1,2,7: every run is repeated per seed "
                                 "(one realisation of the ARPA noise each), the tables and verdicts "
                                 "give the spread")
    experiment.add_argument("--no-free-choices", action="store_true",
                            help="do not re-run NG, G and the article's reading at the other decision "
                                 "horizon and safe-distance margin (the verdict table's free choices)")
    experiment.add_argument("--control", action="append", default=[], metavar="KEY=VALUE",
                            help="override a [control] key of the scenario for every run, e.g. "
                                 "decision_horizon_min=30 (repeatable; VALUE is TOML)")
    experiment.set_defaults(handler=cmd_experiment)


def cmd_experiment(args) -> int:
    """Run the paper experiment into ``--out``: 0, or 3 when a run is incomplete."""
    from ..scenario.overrides import parse_control_overrides
    from ..studies.paper import run_paper_experiment
    from ..studies.seeds import parse_seeds
    overrides = parse_control_overrides(args.control)
    seeds = parse_seeds(args.seeds)
    rows = run_paper_experiment(args.out, scenario_path=args.scenario, workers=args.workers,
                                control_overrides=overrides, seeds=seeds,
                                free_choices=not args.no_free_choices,
                                engine=args.engine, fmu_dir=args.fmu_dir, capacity=args.max_targets,
                                progress=progress_wanted(args))
    failed = [r["run"] for r in rows if not r["complete"]]
    print(f"{len(rows)} runs; results in {args.out}: results.csv, REPRODUCTION.md, figure_set_*.png, "
          f"deviation_vs_strategies.png, runs/")
    if failed:
        print(f"navgame: incomplete runs: {', '.join(failed)}", file=sys.stderr)
        return EXIT_SIMULATION_FAILURE
    return EXIT_OK
