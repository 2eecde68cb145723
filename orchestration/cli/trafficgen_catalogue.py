"""``navgame trafficgen-catalogue --out DIR``: regenerate the benchmark's trafficgen situations.

The situations are trafficgen's own output, drawn reproducibly per seed and index
(:mod:`navgame.orchestration.studies.trafficgen_catalogue`); needs the optional dependency
trafficgen 0.9.1 (``pip install 'navgame[trafficgen]'``).
"""
from __future__ import annotations

from ..errors import EXIT_OK, InvalidInputError
from ..signals import POLICY
from .options import non_negative_int, positive_int

__all__ = ["cmd_trafficgen_catalogue", "register"]


def register(sub) -> None:
    """Add the ``trafficgen-catalogue`` subcommand."""
    from ..studies.trafficgen_catalogue import DEFAULT_COUNT, DEFAULT_SEED
    p = sub.add_parser("trafficgen-catalogue",
                       help="regenerate the encounter benchmark's trafficgen situations (needs trafficgen)")
    p.add_argument("--out", required=True, help="output directory (its tg_*.json files are replaced)")
    p.add_argument("--seed", type=non_negative_int, default=DEFAULT_SEED, help=f"catalogue seed (default {DEFAULT_SEED})")
    p.add_argument("--count", type=positive_int, default=DEFAULT_COUNT,
                   help=f"number of situations (default {DEFAULT_COUNT})")
    p.set_defaults(handler=cmd_trafficgen_catalogue)


def cmd_trafficgen_catalogue(args) -> int:
    """Write ``--count`` situations and ``catalogue.json`` into ``--out``."""
    from ..studies.trafficgen_catalogue import MANIFEST, generate_catalogue
    try:
        with POLICY.phase("writing", "defer", cut=True):
            written = generate_catalogue(args.out, args.seed, args.count, progress=True)
    except ImportError as exc:
        raise InvalidInputError(f"{exc.name or exc}: install trafficgen (pip install "
                                "'navgame[trafficgen]')") from None
    print(f"wrote {len(written)} situations and {MANIFEST} to {args.out}")
    return EXIT_OK
