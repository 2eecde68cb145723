"""``navgame sensitivity SCENARIO --out DIR [--scheduler ADDR] [--workers N]``.

The article's §4.2 sensitivity study as a Dask sweep (:mod:`navgame.orchestration.studies.sensitivity`).
Exit status 0 when every run completed, 3 when some failed (their rows have no dynamic value),
2 on invalid input.
"""
from __future__ import annotations

from .options import add_sweep_options, comma_list, failed_runs_status, progress_wanted

__all__ = ["cmd_sensitivity", "register"]


def register(subparsers) -> None:
    """Add the ``sensitivity`` subcommand."""
    from navgame.models.sensitivity import COMPONENTS
    p = subparsers.add_parser("sensitivity", help="sensitivity of the collision risk to state "
                              "errors (article §4.2, eq. 10) as a Dask sweep")
    p.add_argument("scenario", help="scenario TOML file with a [control] table")
    p.add_argument("--out", default="results/sensitivity", help="output directory; an "
                   "interrupted sweep restarted on it runs only what is missing")
    add_sweep_options(p)
    p.add_argument("--sets", default="ABCDE", help="strategy sets (default ABCDE)")
    p.add_argument("--components", type=comma_list, default=COMPONENTS,
                   help=f"comma-separated subset of {','.join(COMPONENTS)}")
    p.add_argument("--stop-time-s", type=float, default=None,
                   help="override the scenario's stop time (short test sweeps)")
    p.add_argument("--keep-noise", action="store_true",
                   help="keep the random sensor errors on (default: sigmas 0, the bias alone)")
    p.add_argument("--report-only", action="store_true",
                   help="run nothing: rebuild sensitivity.csv, the figures and the report from "
                        "the run files in --out (also when the navgame code changed since)")
    p.set_defaults(handler=cmd_sensitivity)


def cmd_sensitivity(args) -> int:
    """Run (or finish, or report on) the sensitivity sweep into ``--out``; 3 when runs failed."""
    from ..studies.sensitivity import SweepConfig, run_sensitivity
    config = SweepConfig(sets=tuple(args.sets.upper()), components=tuple(args.components),
                         noise=args.keep_noise, stop_time_s=args.stop_time_s,
                         engine=args.engine, retries=args.retries)
    result = run_sensitivity(args.scenario, args.out, config, scheduler=args.scheduler,
                             workers=args.workers, report_only=args.report_only,
                             progress=progress_wanted(args))
    print(f"{len(result.rows)} points, {result.runs_total} runs ({result.runs_reused} reused, "
          f"{result.runs_executed} run now) in {result.wall_time_s:.1f} s; results in {args.out}: "
          f"sensitivity.csv, figure_9..12.png, REPRODUCTION_sensitivity.md, runs/")
    return failed_runs_status(result.failures)
