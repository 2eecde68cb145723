"""``navgame benchmark --out DIR``: the encounter benchmark, G against NG per target behaviour.

Runs :mod:`navgame.orchestration.studies.benchmark` as a Dask sweep (a local cluster, or ``--scheduler``).
``--set reduced`` is the small deterministic subset that CI runs. Exit status 0 when every run
completed, 3 when some failed or stopped early, 2 on invalid input.
"""
from __future__ import annotations

from ..errors import InvalidInputError
from .options import add_sweep_options, comma_list, failed_runs_status, progress_wanted

__all__ = ["SITUATION_SETS", "cmd_benchmark", "register", "selected_situations"]

SITUATION_SETS = ("full", "standard", "trafficgen", "reduced")


def register(subparsers) -> None:
    """Add the ``benchmark`` subcommand."""
    from navgame.models.behaviour import BEHAVIOURS
    from navgame.models.game import FALLBACKS, HEDGES, HORIZON_SCOPES
    p = subparsers.add_parser("benchmark", help="encounter benchmark: G and NG under keep-course, "
                              "COLREG, adversarial and random targets, with COLREG metrics (Dask)")
    p.add_argument("--out", default="results/benchmark", help="output directory; an interrupted "
                   "benchmark restarted on it runs only what is missing")
    p.add_argument("--set", dest="situation_set", choices=SITUATION_SETS, default="full",
                   help="situations: full (standard + trafficgen), standard, trafficgen, or the "
                        "reduced CI subset (default full)")
    p.add_argument("--families", type=comma_list, default=None,
                   help="comma-separated situation families to keep (default all)")
    p.add_argument("--behaviours", type=comma_list, default=BEHAVIOURS,
                   help=f"comma-separated subset of {','.join(BEHAVIOURS)}")
    p.add_argument("--algorithms", type=comma_list, default=("G", "NG"), help="G,NG (default both)")
    p.add_argument("--rules", type=comma_list, default=("article",),
                   help="article,colregs: how the controllers read the Rules; every run is repeated "
                        "per entry, colregs runs over the 'colregs' action space (both sides and "
                        "speed) and are reported as G-colregs, NG-colregs (default article)")
    add_sweep_options(p)
    p.add_argument("--fallback", choices=FALLBACKS, default="time-ordered",
                   help="the own ship's fallback (b) when no strategy is acceptable even against "
                        "course-keeping targets: time-ordered (default), latest-conflict, max-dcpa or the game "
                        "solution (docs/architecture.md §4)")
    p.add_argument("--hedge", choices=HEDGES, default="robust",
                   help="what G orders when its strategies are safe against course-keeping targets "
                        "only: robust (default), the game solution, or course-keeping (NG's choice)")
    p.add_argument("--horizon-scope", choices=HORIZON_SCOPES, default="target",
                   help="what the decision horizon applies to: target (default; also every approach to "
                        "a target the route meets within it constrains) or pair (only pairs within it)")
    p.add_argument("--seeds", type=comma_list, default=("1",),
                   help="base seeds, whole numbers and ranges (1-10, 1,2,5); every situation runs once "
                        "per seed (ARPA noise and random targets differ; default 1)")
    p.add_argument("--oracle", type=comma_list, default=("keep-course", "colregs"),
                   help="behaviours whose situations get the oracle, the best constant own alteration "
                        "against the targets as they actually move (default keep-course,colregs; "
                        "'none' for no oracle)")
    p.add_argument("--oracle-start", type=float, default=None, metavar="SECONDS",
                   help="when the oracle's own ship may first alter (default: the decision period, "
                        "the controller's first decision with tracks; 0 for perfect information "
                        "from the start)")
    p.add_argument("--own-model", choices=("nomoto", "mmg-kvlcc2"), default="nomoto",
                   help="the own ship's model: nomoto (default) or mmg-kvlcc2 (the nonlinear MMG KVLCC2)")
    p.add_argument("--advance-time-s", type=float, default=0.0, metavar="S",
                   help="the controller's advance time: how long a new course takes to be in effect (default 0)")
    p.add_argument("--report-only", action="store_true",
                   help="run nothing: rebuild BENCHMARK.md, the tables and figures from the run "
                        "files in --out (also when the navgame code changed since)")
    p.set_defaults(handler=cmd_benchmark)


def selected_situations(situation_set: str, families):
    """The situations of ``--set`` and ``--families``."""
    from ..studies import encounters
    chosen = {"full": encounters.all_situations, "standard": encounters.standard_situations,
              "trafficgen": encounters.trafficgen_situations,
              "reduced": encounters.reduced_set}[situation_set]()
    if families:
        known = sorted({s.family for s in chosen})
        unknown = [f for f in families if f not in known]
        if unknown:
            raise InvalidInputError(f"--families {','.join(unknown)}: not a family of the "
                                    f"{situation_set} set ({', '.join(known)})")
        chosen = [s for s in chosen if s.family in families]
    return chosen


def _seeds(texts) -> tuple[int, ...]:
    """``--seeds``: whole numbers and ranges, as ``navgame seeds`` takes them (``1-10``,
    ``1,2,5``, ``1-3,7``)."""
    from ..studies.seeds import parse_seeds
    return parse_seeds(",".join(texts))


def cmd_benchmark(args) -> int:
    """Run (or finish, or report on) the benchmark into ``--out``; 3 when runs failed."""
    from ..studies.benchmark import BenchmarkConfig, run_benchmark
    config = BenchmarkConfig(algorithms=tuple(dict.fromkeys(a.upper() for a in args.algorithms)),
                             behaviours=tuple(dict.fromkeys(args.behaviours)), engine=args.engine,
                             seeds=_seeds(args.seeds), retries=args.retries, fallback=args.fallback,
                             hedge=args.hedge, horizon_scope=args.horizon_scope, own_model=args.own_model,
                             advance_time_s=args.advance_time_s,
                             oracle_behaviours=() if args.oracle == ("none",) else tuple(args.oracle),
                             oracle_start_s=args.oracle_start,
                             rules=tuple(dict.fromkeys(args.rules)))
    situations = selected_situations(args.situation_set, args.families)
    result = run_benchmark(situations, args.out, config, scheduler=args.scheduler,
                           workers=args.workers, label=args.situation_set,
                           report_only=args.report_only,
                           progress=progress_wanted(args))
    print(f"{result.runs_total} runs ({result.runs_reused} reused, {result.runs_executed} run now) "
          f"in {result.wall_time_s:.1f} s; results in {args.out}: BENCHMARK.md, table.csv, "
          f"runs.csv, figures, runs/")
    return failed_runs_status(result.failures)
