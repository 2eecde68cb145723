"""The ``navgame`` console entry point: the signal policy first, then the command line.

The policy (:mod:`navgame.orchestration.signals`) is installed before the command modules are
imported, so that a signal even while Python loads them ends with a line on stderr and exit
status 130/143 instead of a traceback or a silent kill. Only the interpreter's own start-up
(before this module runs) is outside it.
"""
from __future__ import annotations

import os
import sys

from ..signals import POLICY, Interrupted

__all__ = ["run"]


def run() -> None:
    """Install the signal policy, import the command line and run it (:func:`.main.run_cli`)."""
    try:
        POLICY.enter("start-up", "abort")
        from .main import run_cli
    except Interrupted as exc:
        print(f"navgame: {exc}", file=sys.stderr)
        sys.stderr.flush()
        os._exit(exc.exit_status)
    run_cli()
