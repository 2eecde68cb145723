"""A signal at any moment of ``navgame run`` loses nothing (issue 20; issue 9 for the simulation).

The moments come from the run's own phase times: a calibration run writes its phase trace
(``NAVGAME_TRACE_SIGNALS``), and each interrupted run gets its signal a fraction of the measured
phase duration after its own trace says the phase began. The invariant, whatever the moment:
exit 0 with all results, or 130/143 with one message on stderr (no traceback) and either no
output directory or a consistent one (``complete`` true only with the whole time series; no
staging or temporary file left). Which phase a signal really hit is read from the trace; the
count per phase is printed (``pytest -s``) and every phase longer than 50 ms must be hit.
"""
import csv
import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
STOP_TIME_S = 1200
#: The phases of ``navgame run`` in order (navgame.orchestration.signals; runs/run.py).
#: "committing" is the rename of the staged results into --out, signals blocked (files.py).
PHASES = ("start-up", "loading", "simulation", "teardown", "writing", "committing", "figure", "exit")
FRACTIONS = (0.0, 0.5)
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}
#: Phases shorter than this (s) may end before a signal sent from outside arrives.
HIT_REQUIRED_S = 0.05
#: further tries, at its start, of a phase that lasts HIT_REQUIRED_S or more and no signal hit
RETRIES = 4


def _scenario(tmp_path: Path) -> Path:
    text = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text()
    assert "stop_time_s = 5400" in text
    path = tmp_path / "table1_20min.toml"
    path.write_text(text.replace("stop_time_s = 5400", f"stop_time_s = {STOP_TIME_S}"))
    return path


def _launch(scenario: Path, out: Path, trace: Path, *extra: str) -> subprocess.Popen:
    env = dict(os.environ, NAVGAME_TRACE_SIGNALS=str(trace))
    return subprocess.Popen([sys.executable, "-m", "navgame.orchestration.cli", "run", str(scenario),
                             "--out", str(out), "--no-progress", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _events(trace: Path) -> list[tuple[float, str, list[str]]]:
    if not trace.exists():
        return []
    events = []
    for line in trace.read_text().splitlines():
        stamp, _pid, kind, *rest = line.split(" ", 3)
        events.append((float(stamp), kind, rest[0].split(" ") if rest else []))
    return events


def _phase_started(trace: Path, phase: str) -> bool:
    return any(kind == "phase" and " ".join(words) == phase for _, kind, words in _events(trace))


def _signal_phase(trace: Path) -> str | None:
    """The phase the first signal hit, from the trace; None when none arrived."""
    hits = [" ".join(words[1:]) for _, kind, words in _events(trace) if kind == "signal"]
    return hits[0] if hits else None


def _calibrate(scenario: Path, tmp_path: Path) -> dict[str, float]:
    """Measured duration (s) of every phase of one uninterrupted run."""
    trace = tmp_path / "calibration.trace"
    proc = _launch(scenario, tmp_path / "calibration", trace)
    _, stderr = proc.communicate(timeout=300)
    ended = time.monotonic()
    assert proc.returncode == 0, stderr
    starts = {}
    for stamp, kind, words in _events(trace):
        if kind == "phase":
            starts.setdefault(" ".join(words), stamp)
    assert list(starts) == list(PHASES), starts
    bounds = [starts[p] for p in PHASES] + [ended]
    return {p: bounds[i + 1] - bounds[i] for i, p in enumerate(PHASES)}


def check_invariant(returncode: int, stderr: str, out: Path, sig: signal.Signals, hit: str | None) -> None:
    """Exit 0 with all results, or the signal's status, a message and no or a consistent ``out``."""
    assert "Traceback" not in stderr, stderr
    leftovers = [p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")]
    assert not leftovers, leftovers
    if returncode == 0:
        assert hit is None, (hit, stderr)
        summary = json.loads((out / "summary.json").read_text())
        assert summary["complete"] is True and (out / "trajectory.png").is_file()
        return
    assert returncode == STATUS[sig], (returncode, stderr)
    lines = [line for line in stderr.splitlines() if line.startswith("navgame:")]
    assert len(lines) == 1 and sig.name in lines[0], stderr
    if hit in ("start-up", "loading"):
        assert not out.exists(), (hit, sorted(os.listdir(out)))
        assert "nothing written" in lines[0]
        return
    assert out.is_dir(), (hit, stderr)
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]
    summary = json.loads((out / "summary.json").read_text())
    rows = list(csv.reader((out / "timeseries.csv").open()))
    assert len(rows) > 1 and all(len(r) == len(rows[0]) for r in rows)
    assert float(rows[-1][0]) == summary["sim_time_s"]
    assert summary["complete"] is (summary["sim_time_s"] == STOP_TIME_S)
    assert (out / "decisions.csv").is_file()
    if hit == "simulation":
        assert summary["complete"] is False and sig.name in summary["error"]
        assert "partial results" in lines[0]
    else:   # the simulation had finished: results whole
        assert summary["complete"] is True, (hit, lines[0])
        assert "written whole" in lines[0] or "nothing was skipped" in lines[0], lines[0]


def test_a_signal_at_any_moment_of_a_run_loses_nothing(tmp_path):
    scenario = _scenario(tmp_path)
    durations = _calibrate(scenario, tmp_path)
    hits: dict[str, Counter] = {s.name: Counter() for s in STATUS}
    tried = 0

    def signal_during(sig, phase, fraction, attempt=0):
        nonlocal tried
        tried += 1
        work = tmp_path / f"{sig.name}_{phase}_{fraction}_{attempt}"
        work.mkdir()
        out, trace = work / "out", work / "trace"
        proc = _launch(scenario, out, trace)
        deadline = time.monotonic() + 300
        while proc.poll() is None and not _phase_started(trace, phase):
            assert time.monotonic() < deadline
            time.sleep(0.001)
        if proc.poll() is None:
            time.sleep(fraction * durations[phase])
            proc.send_signal(sig)
        _, stderr = proc.communicate(timeout=300)
        hit = _signal_phase(trace)
        hits[sig.name][hit or "after the end"] += 1
        check_invariant(proc.returncode, stderr, out, sig, hit)

    for sig in STATUS:
        for phase in PHASES:
            for fraction in FRACTIONS:
                signal_during(sig, phase, fraction)
    # a phase of a few tens of ms can end before the signal arrives on a loaded machine (CI on
    # 60e03dc: 'exit', 61 ms, missed twice): try it again at its start before judging coverage
    for sig in STATUS:
        for phase, duration in durations.items():
            for attempt in range(1, RETRIES + 1):
                if duration < HIT_REQUIRED_S or hits[sig.name][phase] >= 1:
                    break
                signal_during(sig, phase, 0.0, attempt)
    print(f"\nphase durations (s): {({p: round(d, 3) for p, d in durations.items()})}")
    print(f"{tried} moments tried; phase hit per signal: {({s: dict(c) for s, c in hits.items()})}")
    for phase, duration in durations.items():
        if duration >= HIT_REQUIRED_S:
            for name, counter in hits.items():
                assert counter[phase] >= 1, (phase, name, dict(counter))


def test_a_second_signal_while_writing_leaves_the_earlier_results(tmp_path):
    """--overwrite onto earlier results; two signals while the new ones are written: the
    directory holds the earlier run's results or the new ones, each whole."""
    scenario = _scenario(tmp_path)
    out = tmp_path / "out"
    first = _launch(scenario, out, tmp_path / "first.trace")
    assert first.wait(timeout=300) == 0
    before = (out / "summary.json").read_text()
    trace = tmp_path / "second.trace"
    proc = _launch(scenario, out, trace, "--overwrite")
    while proc.poll() is None and not _phase_started(trace, "writing"):
        time.sleep(0.001)
    proc.send_signal(signal.SIGTERM)
    time.sleep(0.002)
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 143 and "Traceback" not in stderr, stderr
    summary = json.loads((out / "summary.json").read_text())
    rows = list(csv.reader((out / "timeseries.csv").open()))
    assert float(rows[-1][0]) == summary["sim_time_s"] == STOP_TIME_S and summary["complete"]
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]
    kept = "earlier" if (out / "summary.json").read_text() == before else "new"
    print(f"\nsecond signal while writing: the {kept} results are in --out")


@pytest.mark.parametrize("sig,status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_stops_a_long_simulation_and_keeps_whole_partial_results(tmp_path, sig, status):
    text = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text()
    scenario = tmp_path / "long.toml"
    scenario.write_text(text.replace("stop_time_s = 5400", "stop_time_s = 400000"))
    out, trace = tmp_path / "out", tmp_path / "trace"
    proc = _launch(scenario, out, trace, "--engine", "inprocess")
    while proc.poll() is None and not _phase_started(trace, "simulation"):
        time.sleep(0.01)
    time.sleep(1.0)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == status, stderr
    assert "Traceback" not in stderr and "interrupted by" in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and signal.Signals(sig).name in summary["error"]
    rows = list(csv.reader((out / "timeseries.csv").open()))
    assert len(rows) > 2 and all(len(r) == len(rows[0]) for r in rows)
    assert float(rows[-1][0]) == summary["sim_time_s"] < 400000
    assert not list(out.glob(".*.tmp"))
