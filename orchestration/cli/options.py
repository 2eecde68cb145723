"""Options and argument types that several commands share."""
from __future__ import annotations

import argparse
import sys

from ..errors import EXIT_OK, EXIT_SIMULATION_FAILURE

__all__ = ["add_control_options", "add_sweep_options", "comma_list", "control_overrides",
           "failed_runs_status", "non_negative_int", "positive_float", "positive_int", "progress_wanted"]

def comma_list(text: str) -> tuple[str, ...]:
    """``a, b,c`` -> ``("a", "b", "c")`` (an argparse type; empty items dropped)."""
    return tuple(part.strip() for part in text.split(",") if part.strip())


def _whole_number_at_least(minimum: int, name: str):
    """An argparse type: a whole number >= ``minimum``."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} must be >= {minimum}")
        return value
    parse.__name__ = name
    return parse


#: A whole number >= 1 (an argparse type).
positive_int = _whole_number_at_least(1, "positive_int")
#: A whole number >= 0 (an argparse type).
non_negative_int = _whole_number_at_least(0, "non_negative_int")


def positive_float(text: str) -> float:
    """A finite number > 0 (an argparse type)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{value} must be a finite number > 0")
    return value


def add_control_options(p) -> None:
    """``--algorithm``, ``--strategy-set``, ``--selection`` and ``--seed``: the scenario overrides
    of :func:`navgame.orchestration.scenario.overrides.apply_overrides` (run, export)."""
    from navgame.models.game import ALGORITHMS, SELECTIONS
    from navgame.models.strategies import STRATEGY_SETS
    p.add_argument("--algorithm", choices=ALGORITHMS)
    p.add_argument("--strategy-set", choices=tuple(STRATEGY_SETS))
    p.add_argument("--selection", choices=SELECTIONS)
    # checked with the scenario (simulation.seed), so that a file and the option follow one rule
    p.add_argument("--seed", type=int, help="scenario seed, in [0, 2^31)")


def control_overrides(args) -> dict:
    """The keyword arguments of ``apply_overrides`` from :func:`add_control_options`' options."""
    return {"algorithm": args.algorithm, "strategy_set": args.strategy_set,
            "selection": args.selection, "seed": args.seed}


def add_sweep_options(p) -> None:
    """The options every Dask sweep command shares (sensitivity, benchmark)."""
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler "
                   "(tcp://host:8786); default: a local cluster")
    p.add_argument("--workers", type=positive_int, default=2,
                   help="worker processes of the local cluster (1 thread each; default 2)")
    p.add_argument("--engine", choices=["inprocess", "fmu"], default="inprocess",
                   help="co-simulation engine of the runs (same results; default inprocess)")
    p.add_argument("--retries", type=int, default=2, help="retries of a task that raised")
    p.add_argument("--no-progress", action="store_true")


def progress_wanted(args) -> bool:
    """A progress bar unless ``--no-progress`` or stderr is not a terminal."""
    return not args.no_progress and sys.stderr.isatty()


def failed_runs_status(failures: dict[str, str]) -> int:
    """Exit status of a sweep: 0, or 3 after listing the failed runs on stderr."""
    if not failures:
        return EXIT_OK
    print("navgame: failed runs: " + ", ".join(f"{k} ({v})" for k, v in sorted(failures.items())),
          file=sys.stderr)
    return EXIT_SIMULATION_FAILURE
