"""``navgame seeds [SCENARIO] --seeds 1-20 --out DIR``: a controlled scenario over many seeds (Dask).

Every strategy set x variant of the paper experiment, once per seed with the ARPA's errors on
(:mod:`navgame.orchestration.studies.seeds`). Exit status 0 when every run completed, 3 when
some failed, 2 on invalid input.
"""
from __future__ import annotations

from ..errors import InvalidInputError
from .options import add_sweep_options, comma_list, failed_runs_status, progress_wanted

__all__ = ["cmd_seeds", "register"]


def _sets(text: str) -> tuple[str, ...]:
    """``--sets``: Table 2 letters ("ABCDE"), or "colregs" (the COLREG action space)."""
    return ("colregs",) if text.strip().lower() == "colregs" else tuple(text.upper())


def register(sub) -> None:
    """Add the ``seeds`` subcommand."""
    p = sub.add_parser("seeds", help="a controlled scenario (default Table 1) over many seeds: "
                       "every strategy set and variant, safety with the spread (Dask)")
    p.add_argument("scenario", nargs="?", default=None,
                   help="scenario TOML file with a [control] table (default: the packaged Table 1)")
    p.add_argument("--out", default="results/seeds", help="output directory; a sweep restarted on "
                   "it runs only what is missing")
    p.add_argument("--seeds", default="1-20", help="seeds: ranges and lists, e.g. 1-20 or 1,2,5 "
                   "(default 1-20)")
    p.add_argument("--sets", default="ABCDE", help="strategy sets: letters of Table 2's, or "
                   "'colregs' for the action space with both sides and speed (default ABCDE)")
    p.add_argument("--variants", type=comma_list, default=None,
                   help="comma-separated subset of NG, G, G-min-risk, G-article, G-article-min-risk "
                        "(default all)")
    p.add_argument("--control", action="append", default=[], metavar="KEY=VALUE",
                   help="override a [control] key for every run (repeatable; VALUE is TOML)")
    add_sweep_options(p)
    p.set_defaults(handler=cmd_seeds)


def cmd_seeds(args) -> int:
    """Run (or finish) the seed sweep into ``--out``; 3 when runs failed."""
    from ..scenario.overrides import parse_control_overrides
    from ..studies.paper import VARIANT_NAMES, VARIANTS
    from ..studies.seeds import SeedsConfig, parse_seeds, run_seeds
    unknown = [v for v in args.variants or () if v not in VARIANT_NAMES]
    if unknown or args.variants == ():
        raise InvalidInputError(f"--variants {','.join(args.variants)}: each must be one of "
                                f"{', '.join(VARIANT_NAMES)}")
    variants = tuple(VARIANT_NAMES[v] for v in dict.fromkeys(args.variants)) if args.variants else VARIANTS
    config = SeedsConfig(seeds=parse_seeds(args.seeds), sets=_sets(args.sets), variants=variants,
                         engine=args.engine, retries=args.retries,
                         control_overrides=parse_control_overrides(args.control))
    result = run_seeds(args.out, config, scenario_path=args.scenario, scheduler=args.scheduler,
                       workers=args.workers, progress=progress_wanted(args))
    print(f"{result.runs_total} runs ({result.runs_reused} reused, {result.runs_executed} run now) "
          f"in {result.wall_time_s:.1f} s; results in {args.out}: SEEDS.md, seeds.csv, runs/")
    return failed_runs_status(result.failures)
