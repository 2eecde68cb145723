"""The studies' run files and the fingerprint of the code behind a run.

A sweep (sensitivity, benchmark) writes one JSON record per run, ``runs/<run_id>.json``,
atomically, from the Dask task that ran it. A record carries its ``format`` (bumped when the
content of a record changes meaning) and a ``fingerprint`` of everything that determines the
run's result, so a restarted sweep reuses exactly the records that are still valid and runs the
rest (:func:`read_runs`).

:func:`code_fingerprint` hashes the code behind a run: ``models/`` and ``fmus/`` as the FMU cache
hashes them (with the pythonfmu version), and the source of the orchestration modules or
packages it is given, found by their import names. A name that does not resolve to source is an
error, not an empty string: after a move, a stale list must fail loudly rather than silently stop
invalidating cached runs.
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

from contextlib import contextmanager
from typing import Iterator

from ..errors import InvalidInputError
from ..files import atomic_write_text
from ..signals import POLICY, Interrupted

__all__ = ["RUN_MODULES", "SweepResult", "code_fingerprint", "module_sources", "open_sweep_dir",
           "read_runs", "run_fingerprint", "sweep_dirs", "writing_report", "write_run_file"]

#: What one run's result depends on besides models/ and fmus/: scenario -> system -> master.
RUN_MODULES = ("navgame.orchestration.scenario", "navgame.orchestration.cosim",
               "navgame.orchestration.runs")


def module_sources(name: str) -> list[Path]:
    """The source files of module or package ``name`` (a package: every ``.py`` below it).

    ``LookupError`` when ``name`` does not resolve to source files.
    """
    try:
        spec = importlib.util.find_spec(name)
    except ModuleNotFoundError:
        spec = None
    if spec is None:
        raise LookupError(f"code fingerprint: no module {name!r}")
    if spec.submodule_search_locations:
        files = sorted(p for location in spec.submodule_search_locations
                       for p in Path(location).rglob("*.py"))
    else:
        files = [Path(spec.origin)] if spec.origin and spec.origin.endswith(".py") else []
    if not files or not all(p.is_file() for p in files):
        raise LookupError(f"code fingerprint: module {name!r} has no source files")
    return files


def code_fingerprint(modules: Iterable[str] = RUN_MODULES) -> str:
    """Hash of the code behind a run: models/ and fmus/ (as the FMU cache hashes them) and the
    source of ``modules`` (import names of modules or packages)."""
    from ..cosim.fmu_cache import source_fingerprint
    digest = hashlib.sha256(source_fingerprint(0).encode())
    for name in modules:
        for path in module_sources(name):
            digest.update(f"{name}:{path.name}\0".encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def write_run_file(runs_dir: Path, record: dict) -> Path:
    """Write ``runs_dir/<run_id>.json`` atomically."""
    path = Path(runs_dir) / f"{record['run_id']}.json"
    atomic_write_text(path, json.dumps(record, indent=2) + "\n")
    return path


def read_runs(runs_dir: Path, run_format: str, run_ids: Iterable[str] | None = None,
              fingerprint: str | Mapping[str, str] | None = None) -> dict[str, dict]:
    """The valid run records of ``runs_dir``, by run id.

    A record is valid when its file is readable JSON of ``run_format`` whose ``run_id`` is the
    file's name, and (when ``fingerprint`` is given) whose fingerprint is ``fingerprint`` (one for
    all) or ``fingerprint[run_id]``. ``run_ids`` limits the search; by default every file counts.
    """
    runs_dir = Path(runs_dir)
    if not runs_dir.is_dir():
        return {}
    ids = sorted(p.stem for p in runs_dir.glob("*.json")) if run_ids is None else list(run_ids)
    found = {}
    for run_id in ids:
        try:
            record = json.loads((runs_dir / f"{run_id}.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if not (isinstance(record, dict) and record.get("format") == run_format
                and record.get("run_id") == run_id):
            continue
        if fingerprint is not None:
            wanted = fingerprint if isinstance(fingerprint, str) else fingerprint.get(run_id)
            if record.get("fingerprint") != wanted:
                continue
        found[run_id] = record
    return found


def run_fingerprint(run_format: str, scenario: dict, engine: str, code: str) -> str:
    """Hash of what determines one run's record: its format, scenario, engine and code. A record
    is reused when its fingerprint matches, whatever else the invocation changes."""
    text = json.dumps({"format": run_format, "scenario": scenario, "engine": engine}, sort_keys=True)
    return hashlib.sha256(f"{text}:{code}".encode()).hexdigest()[:16]


def open_sweep_dir(out: Path, marker: str, what: str, run_format: str | None = None) -> None:
    """Check that ``out`` is new, empty or a sweep of this kind: it holds ``marker`` (the report
    of a finished sweep), or, given ``run_format``, its ``runs/`` holds a run file of that format
    (a sweep interrupted before its report: the rerun resumes it)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {out}: exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not (out / marker).exists() \
            and not (run_format and read_runs(out / "runs", run_format)):
        raise InvalidInputError(f"--out {out}: exists and holds something other than a navgame "
                                f"{what}; choose another directory")


@contextmanager
def sweep_dirs(*directories: Path) -> Iterator[None]:
    """Create ``directories`` (``out``, ``out/runs``, ...) for the block; when the block raises
    (a signal, a failure) those it created and left empty are removed again, so an interrupted
    sweep leaves nothing, or a folder that the same command resumes."""
    created = []
    for directory in directories:
        for path in reversed([Path(directory), *Path(directory).parents]):
            if not path.exists():
                path.mkdir()
                created.append(path)
    try:
        yield
    except BaseException:
        for path in reversed(created):
            try:
                path.rmdir()
            except OSError:
                pass
        raise


@contextmanager
def writing_report(out: Path, runs: str = "every run") -> Iterator[None]:
    """The block writes a study's report after its runs: a first signal waits for it to finish
    (the command then exits 130/143 saying so); a second cuts it short, and
    :class:`~navgame.orchestration.signals.Interrupted` says that the runs are kept and that the
    same command writes the report."""
    try:
        with POLICY.phase("writing the report", "defer", cut=True):
            yield
    except Interrupted as exc:
        raise exc.with_detail(f"{runs} is kept in {Path(out) / 'runs'}; the report was cut short: "
                              f"run the same command again to write it") from None


@dataclass
class SweepResult:
    """What a sweep did: its records in run order, how many were reused or run, what failed."""

    records: list[dict]
    runs_total: int
    runs_reused: int
    runs_executed: int
    failures: dict[str, str]
    wall_time_s: float
