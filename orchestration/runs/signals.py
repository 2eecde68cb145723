"""SIGINT and SIGTERM as a clean stop of a running master: the loop ends at the next step."""
from __future__ import annotations

import signal
from contextlib import contextmanager

__all__ = ["stop_on_signals"]


class _StopFlag:
    """Turns SIGINT/SIGTERM into a clean stop of the master loop."""

    def __init__(self):
        self.reason = None

    def __call__(self):
        return self.reason


@contextmanager
def stop_on_signals():
    """Within the block, SIGINT/SIGTERM set a flag (its name) instead of ending the process;
    the master polls the flag (``should_stop``) once per step. Off the main thread, a no-op."""
    flag = _StopFlag()

    def handler(signum, frame):
        flag.reason = signal.Signals(signum).name

    previous = {}
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, handler)
    except ValueError:  # not the main thread: no signal handling
        previous = {}
    try:
        yield flag
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
