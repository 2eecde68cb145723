"""One signal policy for the whole life of a command (SIGINT, SIGTERM; docs/architecture.md §8).

A scheduler (SLURM, Kubernetes, a CI timeout) or a user sends SIGINT/SIGTERM at any moment. What
a signal does depends on the *phase* the process is in, and each phase has one of three modes:

=========  ======================================================================================
mode       what a signal does
=========  ======================================================================================
abort      raises :class:`Interrupted` at once. For phases that have written nothing yet
           (start-up: reading input, checking ``--out``, building FMUs) or that write only
           optional or re-creatable files through temporary names (a figure, a sweep waiting for
           its tasks), so unwinding leaves nothing half-made.
flag       is recorded; the master loop polls :meth:`SignalPolicy.stop_poller`'s function once per step and
           ends the run cleanly (the simulation; loading the FMUs, where the poll before the
           first step turns it into a start-up stop).
defer      is recorded and acted on when the phase is over (writing results, closing a cluster,
           teardown). With ``cut=True`` a *second* signal within the phase raises
           :class:`Interrupted`: the writer must then leave its target as it was
           (:func:`navgame.orchestration.files.staged_directory`).
=========  ======================================================================================

The first signal is remembered (:attr:`SignalPolicy.received`); the command line turns it into
exit status 128 + the signal number (130, 143) and a line on stderr that says what was kept.

:data:`POLICY` is the process's one instance. Its handlers are installed by whoever first
enters a phase on the main thread (the command line does at start-up; a library caller of
``run_scenario`` gets them for the run) and restored when that outermost phase ends. Off the
main thread (a Dask worker's task thread) phases only track their name: signals go to whoever
owns the main thread.

``NAVGAME_TRACE_SIGNALS=FILE`` appends one line per phase entered and per signal received
(``<time.monotonic()> phase <name>``, ``<time.monotonic()> signal <NAME> <phase>``): the signal
test derives its moments from these measured phase times.
"""
from __future__ import annotations

import os
import signal
import sys
import threading
import time
from contextlib import contextmanager
from typing import Iterator

__all__ = ["EXIT_STATUS", "Interrupted", "MODES", "POLICY", "SIGNALS", "SignalPolicy",
           "TRACE_ENVIRONMENT", "blocked_signals"]

SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: Exit status of a command stopped by a signal (128 + the signal number).
EXIT_STATUS = {"SIGINT": 130, "SIGTERM": 143}
MODES = ("abort", "flag", "defer")
TRACE_ENVIRONMENT = "NAVGAME_TRACE_SIGNALS"


class Interrupted(BaseException):
    """A signal ended a phase. A ``BaseException`` (like ``KeyboardInterrupt``) so that no
    ``except Exception`` on the way up turns it into a failure of the run."""

    def __init__(self, signal_name: str, phase: str, detail: str = "nothing written"):
        self.signal_name = signal_name
        self.phase = phase
        self.detail = detail
        super().__init__(f"interrupted by {signal_name} during {phase}; {detail}")

    def __reduce__(self):   # across processes (a pool worker's run stopped by a signal)
        return Interrupted, (self.signal_name, self.phase, self.detail)

    @property
    def exit_status(self) -> int:
        return EXIT_STATUS.get(self.signal_name, 130)

    def with_detail(self, detail: str) -> "Interrupted":
        """The same interruption, saying ``detail`` about what was kept."""
        return Interrupted(self.signal_name, self.phase, detail)


class SignalPolicy:
    """The process's signal state: the phase, its mode and the first signal received."""

    def __init__(self):
        self.current = "not started"
        self.mode = "abort"
        self.cut = False
        self.received: str | None = None
        self.received_in: str | None = None
        self._in_phase = 0
        self._previous: dict | None = None
        self._unraisable = None

    # -- installation ------------------------------------------------------------------------
    @property
    def installed(self) -> bool:
        return self._previous is not None

    def _install(self) -> bool:
        if self.installed or threading.current_thread() is not threading.main_thread():
            return False
        previous = {}
        for sig in SIGNALS:
            previous[sig] = signal.signal(sig, self._handler)
        self._previous = previous
        self._unraisable = sys.unraisablehook
        sys.unraisablehook = self._unraisable_hook
        return True

    def _uninstall(self) -> None:
        for sig, old in (self._previous or {}).items():
            signal.signal(sig, old)
        self._previous = None
        if getattr(self, "_unraisable", None) is not None:
            sys.unraisablehook = self._unraisable
            self._unraisable = None

    def _unraisable_hook(self, unraisable) -> None:
        """An :class:`Interrupted` raised by the handler while Python ran a callback that cannot
        raise (a weakref or finaliser callback, e.g. importlib's module-lock one during an import
        of the figure phase) is reported by Python as "Exception ignored" with a traceback and
        the phase goes on. The signal is already recorded (:attr:`received`) and the handler has
        left the phase in ``defer``, so the command ends with the signal's status and message
        all the same: the report is noise, and is not printed. Anything else goes to the hook
        that was there before."""
        if isinstance(unraisable.exc_value, Interrupted):
            return
        (self._unraisable or sys.__unraisablehook__)(unraisable)

    def reset(self) -> None:
        """Forget a received signal (a new command in the same process, e.g. a test)."""
        self.received = self.received_in = None
        self._in_phase = 0

    # -- the handler -------------------------------------------------------------------------
    def _handler(self, signum, frame) -> None:
        name = signal.Signals(signum).name
        if self.received is None:
            self.received, self.received_in = name, self.current
        self._in_phase += 1
        _trace(f"signal {name} {self.current}")
        if self.mode == "abort" or (self.mode == "defer" and self.cut and self._in_phase > 1):
            phase = self.current
            self.mode, self.cut = "defer", False   # one raise is enough: let the unwinding finish
            raise Interrupted(name, phase)

    # -- phases ------------------------------------------------------------------------------
    @contextmanager
    def phase(self, name: str, mode: str, cut: bool = False) -> Iterator["SignalPolicy"]:
        """Be in phase ``name`` with ``mode`` (:data:`MODES`) within the block; the previous
        phase is restored after it, except that a block that is not an abort, entered from an
        abort phase, leaves ``defer`` behind (what it ran or wrote must not be lost to a signal
        that comes a moment later). Entering an ``abort`` phase after a signal was received
        raises :class:`Interrupted` at once (the work it guards is skipped)."""
        _check_mode(mode)
        owner = self._install()
        saved = (self.current, self.mode, self.cut, self._in_phase)
        self.current, self.mode, self.cut, self._in_phase = name, mode, cut, 0
        _trace(f"phase {name}")
        try:
            if mode == "abort" and self.received is not None:
                raise Interrupted(self.received, name, "skipped")
            yield self
        finally:
            if owner:
                self._uninstall()
                self.current, self.mode, self.cut, self._in_phase = saved
            elif saved[1] == "abort" and mode != "abort":
                # the block has run or written something: never back to an abort after it
                self.current, self.mode, self.cut, self._in_phase = f"after {self.current}", "defer", False, 0
            else:
                self.current, self.mode, self.cut, self._in_phase = saved

    def enter(self, name: str, mode: str) -> None:
        """Move to phase ``name`` with ``mode`` without a block (the command line's start-up and
        teardown, whose end is the process's end); installs the handlers when nobody has."""
        _check_mode(mode)
        self._install()
        if self.current != name or self.mode != mode:
            self.current, self.mode, self.cut, self._in_phase = name, mode, False, 0
            _trace(f"phase {name}")
        if mode == "abort" and self.received is not None:
            raise Interrupted(self.received, name, "skipped")

    def mark(self, name: str) -> None:
        """Rename the current phase, keeping its mode (a step within it: the master's loop has
        started, the components are being unloaded)."""
        if self.current != name:
            self.current, self._in_phase = name, 0
            _trace(f"phase {name}")

    def stop_poller(self, running_phase: str = "simulation"):
        """A ``should_stop`` for a master: the first poll (components loaded and initialised,
        before the first step) moves the phase to ``running_phase``."""
        state = {"first": True}

        def should_stop():
            if state["first"]:
                state["first"] = False
                self.mark(running_phase)
            return self.received
        return should_stop


#: The process's signal policy.
POLICY = SignalPolicy()


@contextmanager
def blocked_signals() -> Iterator[None]:
    """SIGINT and SIGTERM held back (``pthread_sigmask``) within the block, delivered after it:
    for the few renames that commit a result directory, which must not be cut in the middle."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _check_mode(mode: str) -> None:
    if mode not in MODES:
        raise ValueError(f"signal mode {mode!r}: choose one of {', '.join(MODES)}")


def _trace(event: str) -> None:
    path = os.environ.get(TRACE_ENVIRONMENT)
    if not path:
        return
    try:
        with open(path, "a", encoding="utf-8") as handle:
            handle.write(f"{time.monotonic():.6f} {os.getpid()} {event}\n")
    except OSError:
        pass
