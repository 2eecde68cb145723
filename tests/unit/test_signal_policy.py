"""The signal policy's modes and the staged result directory (navgame.orchestration.signals,
files.staged_directory; issue 20). Signals are real: sent to this process with os.kill."""
import os
import signal
import subprocess
import sys

import pytest

from navgame.orchestration.files import staged_directory
from navgame.orchestration.signals import Interrupted, SignalPolicy, blocked_signals


def _kill(sig=signal.SIGTERM):
    os.kill(os.getpid(), sig)


def _let_handlers_run():
    """Python runs a signal's handler at its next check of the eval loop (a call, a backward
    jump), not necessarily before the next comparison."""
    for _ in range(1000):
        pass


def test_abort_raises_at_once_and_names_the_phase():
    policy = SignalPolicy()
    with pytest.raises(Interrupted) as caught:
        with policy.phase("start-up", "abort"):
            _kill()
            for _ in range(1000):   # the handler runs at the next bytecode
                pass
    assert caught.value.exit_status == 143 and "during start-up" in str(caught.value)
    assert policy.received == "SIGTERM" and not policy.installed


def test_flag_records_and_the_poller_reports_it():
    policy = SignalPolicy()
    with policy.phase("loading", "flag"):
        poll = policy.stop_poller("simulation")
        assert poll() is None and policy.current == "simulation"
        _kill(signal.SIGINT)
        assert poll() == "SIGINT"
    assert policy.received_in == "simulation"


def test_defer_with_cut_raises_only_on_the_second_signal():
    policy = SignalPolicy()
    with policy.phase("writing", "defer", cut=True):
        _kill()
        assert policy.received == "SIGTERM"
        with pytest.raises(Interrupted):
            _kill()
            for _ in range(1000):
                pass


def test_no_abort_after_a_phase_that_wrote_something():
    policy = SignalPolicy()
    with policy.phase("start-up", "abort"):
        with policy.phase("loading", "flag"):
            pass
        assert policy.mode == "defer"             # not back to abort: the block's work stays
        _kill()                                   # recorded, not raised
        assert policy.received == "SIGTERM"
        with pytest.raises(Interrupted):          # optional work after a signal is skipped
            with policy.phase("figure", "abort"):
                raise AssertionError("the figure must not be drawn")
        assert policy.mode == "defer"


def test_a_cut_in_the_policy_can_come_out_both_ways():
    """Without the cut a second signal is only recorded: the check above is not vacuous."""
    policy = SignalPolicy()
    with policy.phase("writing", "defer"):
        _kill()
        _kill()
    assert policy.received == "SIGTERM"


def test_blocked_signals_are_delivered_after_the_block():
    """In a fresh process, for the reason of the next test: in a session with other threads
    alive the kernel may hand the signal to one of them, and its delivery is then not ordered
    with this thread's block."""
    code = ("import os, signal\n"
            "from navgame.orchestration.signals import blocked_signals\n"
            "got = []\n"
            "signal.signal(signal.SIGTERM, lambda *a: got.append(1))\n"
            "with blocked_signals():\n"
            "    os.kill(os.getpid(), signal.SIGTERM)\n"
            "    for _ in range(1000): pass\n"
            "    during = list(got)\n"
            "for _ in range(1000): pass\n"
            "print(during, got)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "[] [1]", result


def test_a_blocked_ignored_sigint_stays_pending_on_linux():
    """What studies.dask_sweep relies on while it starts the workers with SIGINT ignored. In a
    fresh process: with other threads alive (as in a test session) the kernel may hand the signal
    to a thread that does not block it, and there it is ignored."""
    code = ("import os, signal\n"
            "got = []\n"
            "signal.signal(signal.SIGINT, lambda *a: got.append(1))\n"
            "old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})\n"
            "h = signal.signal(signal.SIGINT, signal.SIG_IGN)\n"
            "os.kill(os.getpid(), signal.SIGINT)\n"
            "signal.signal(signal.SIGINT, h)\n"
            "signal.pthread_sigmask(signal.SIG_SETMASK, old)\n"
            "for _ in range(1000): pass\n"
            "print(got)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "[1]", result


def test_staged_directory_appears_whole_or_not_at_all(tmp_path):
    out = tmp_path / "new" / "deeper" / "out"
    with pytest.raises(RuntimeError):
        with staged_directory(out) as staging:
            (staging / "timeseries.csv").write_text("t\n0\n")
            raise RuntimeError("cut short")
    assert not (tmp_path / "new").exists()        # no staging dir, no parent it created
    with staged_directory(out, last=("summary.json",)) as staging:
        (staging / "summary.json").write_text("{}")
        (staging / "timeseries.csv").write_text("t\n0\n")
    assert sorted(p.name for p in out.iterdir()) == ["summary.json", "timeseries.csv"]
    assert oct(out.stat().st_mode & 0o777) != oct(0o700)


def test_staged_directory_into_earlier_results_keeps_them_when_cut(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("old")
    (out / "trajectory.png").write_text("old figure")
    (out / "notes.txt").write_text("the user's")
    with pytest.raises(Interrupted):
        with staged_directory(out, replaces=("trajectory.png",)) as staging:
            (staging / "summary.json").write_text("new")
            raise Interrupted("SIGTERM", "writing")
    assert (out / "summary.json").read_text() == "old" and (out / "trajectory.png").exists()
    with staged_directory(out, last=("summary.json",), replaces=("trajectory.png",)) as staging:
        (staging / "summary.json").write_text("new")
    assert (out / "summary.json").read_text() == "new"
    assert not (out / "trajectory.png").exists() and (out / "notes.txt").read_text() == "the user's"
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "summary.json"]


def test_an_interrupt_inside_an_extensions_import_is_still_an_interrupt(monkeypatch, capsys):
    """A signal during a C extension's initialisation (highspy's, in CI) surfaces as that
    extension's ImportError caused by the Interrupted: the CLI still exits 130 with one line."""
    from navgame.orchestration.cli import main as cli

    def failing_import():
        try:
            raise Interrupted("SIGINT", "start-up")
        except Interrupted as exc:
            raise ImportError("initialization failed") from exc

    monkeypatch.setattr(cli, "build_parser", failing_import)
    assert cli.main(["run", "x.toml"]) == 130
    err = capsys.readouterr().err
    assert err.startswith("navgame: interrupted by SIGINT during start-up") and "Traceback" not in err

    def other_failure():
        raise ImportError("a real import error")

    monkeypatch.setattr(cli, "build_parser", other_failure)
    with pytest.raises(ImportError, match="a real import error"):
        cli.main(["run", "x.toml"])


def test_an_interrupt_swallowed_by_a_callback_is_recorded_without_a_traceback(monkeypatch):
    """A signal whose Interrupted lands in a callback Python cannot raise from (here a weakref
    callback, in CI importlib's module-lock one) goes to ``sys.unraisablehook``, which prints
    "Exception ignored" and a traceback. Within a phase the policy keeps that report back (the
    signal is recorded and the command ends with its status all the same); another exception
    from such a callback still reaches the hook that was there, and so does an Interrupted
    outside any phase."""
    import gc
    import weakref

    reported = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: reported.append(type(u.exc_value).__name__))

    class Thing:
        pass

    def collect(raised):
        thing = Thing()
        ref = weakref.ref(thing, lambda _: (_ for _ in ()).throw(raised))
        del thing
        gc.collect()
        return ref

    policy = SignalPolicy()
    with policy.phase("figure", "abort"):
        collect(Interrupted("SIGTERM", "figure"))
        collect(ValueError("a real fault"))
    assert reported == ["ValueError"]
    collect(Interrupted("SIGTERM", "figure"))
    assert reported == ["ValueError", "Interrupted"]
