"""``navgame show RUN_DIR``: a run's figure with the controller's decisions, optionally animated."""
from __future__ import annotations

import argparse

from ..errors import EXIT_OK
from ..signals import POLICY

__all__ = ["cmd_show", "register"]


def _number(text: str) -> float:
    """A number (an argparse type); its range is checked by the command, with one message line."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def register(sub) -> None:
    """Add the ``show`` subcommand."""
    show = sub.add_parser("show", help="draw a run directory: trajectories with the controller's "
                                       "decisions, alteration and DCPA over time; optionally an animation")
    show.add_argument("run_dir", metavar="RUN_DIR", help="result directory of 'navgame run'")
    show.add_argument("--out", default=None, metavar="FILE.png",
                      help="the figure (default: RUN_DIR/show.png)")
    show.add_argument("--animate", default=None, metavar="FILE.gif|FILE.mp4",
                      help="also write the encounter as an animation (MP4 needs ffmpeg on PATH)")
    show.add_argument("--fps", type=_number, default=10.0, metavar="N",
                      help="animation frames per second (default 10)")
    show.add_argument("--speed", type=_number, default=None, metavar="X",
                      help="simulated seconds per animation frame (default: about 200 frames)")
    show.set_defaults(handler=cmd_show)


def cmd_show(args) -> int:
    """Check the run directory and the outputs, then write the figure and the animation."""
    from ..reports.show import show_run
    with POLICY.phase("writing", "defer", cut=True):
        result = show_run(args.run_dir, out=args.out, animate=args.animate, fps=args.fps, speed=args.speed)
    decisions = result.decisions
    changes = len(decisions.changes()) if decisions is not None else 0
    what = (f"{len(decisions)} decisions from {decisions.source}, {changes} course "
            f"change{'' if changes == 1 else 's'}" if decisions is not None else "no controller decisions")
    print(f"figure: {result.figure} ({what})")
    if result.animation is not None:
        print(f"animation: {result.animation} ({result.frames} frames, {result.speed:g} s per frame "
              f"at {args.fps:g} fps)")
    return EXIT_OK
