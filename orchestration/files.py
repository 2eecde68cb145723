"""Files that are whole or absent: atomic writes and the checks made before anything is written.

Every result file is written to a temporary name in its directory and renamed into place
(``os.replace``), so a reader, or a run killed half-way, never sees half a file.
:func:`prepare_output_dir` checks an output directory *before* a run or an export writes
anything into it, so invalid input leaves nothing behind.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from .errors import InvalidInputError

__all__ = ["RESULT_FILES", "atomic_write_bytes", "atomic_write_text", "copy_atomically",
           "prepare_output_dir", "staged_directory"]

#: The files of one run's result directory (``navgame run --out``).
RESULT_FILES = ("summary.json", "timeseries.csv", "decisions.csv")


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file and ``os.replace``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp creates 0600; results are ordinary files (0666 less the umask)
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def prepare_output_dir(out: str | Path, overwrite: bool = False,
                       produced: tuple[str, ...] | list[str] = RESULT_FILES, what: str = "results") -> Path:
    """Check that ``out`` can take the files ``produced`` (without writing anything yet)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {out}: exists and is not a directory")
    if out.is_dir():
        existing = [name for name in produced if (out / name).exists()]
        if existing and not overwrite:
            raise InvalidInputError(f"--out {out}: already holds {what} ({', '.join(existing)}); "
                                    f"choose another directory or pass --overwrite")
        if not os.access(out, os.W_OK | os.X_OK):
            raise InvalidInputError(f"--out {out}: directory is not writable")
    else:
        parent = out.parent
        while not parent.exists():
            parent = parent.parent
        if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
            raise InvalidInputError(f"--out {out}: cannot create it ({parent} is not writable)")
    return out


def copy_atomically(source: Path, target: Path) -> None:
    """Copy ``source`` to ``target`` through a temporary name in the target directory."""
    partial = target.with_name(f".{target.name}.{os.getpid()}.partial")
    shutil.copyfile(source, partial)
    os.replace(partial, target)


@contextmanager
def staged_directory(out: str | Path, last: tuple[str, ...] = (),
                     replaces: tuple[str, ...] = ()) -> Iterator[Path]:
    """Write a set of files that appears in ``out`` whole or not at all.

    The block writes into the staging directory it is given; when it ends normally the files are
    committed: a new ``out`` is the staging directory renamed (one ``rename``); into an existing
    ``out`` each file is moved with ``os.replace`` (the files in ``last`` after the others, in that
    order: the file that marks a finished write goes last), and the files in ``replaces`` that the block
    did not write are removed (a stale figure of an earlier run must not sit beside new results).
    The commit runs with SIGINT/SIGTERM held back (:func:`navgame.orchestration.signals.blocked_signals`).
    When the block raises (a second signal cuts the write short, a full disk), the staging
    directory and any parent it created are removed: ``out`` is as it was.
    """
    from .signals import POLICY, blocked_signals
    out = Path(out)
    created: list[Path] = []
    parent = out.parent
    while not parent.exists():
        created.append(parent)
        parent = parent.parent
    existing = out.is_dir()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-",
                                        dir=out if existing else out.parent))
    except BaseException:
        _remove_empty(created)
        raise
    try:
        yield staging
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes 0700; a result directory is ordinary
        names = sorted(p.name for p in staging.iterdir())
        ordered = [n for n in names if n not in last] + [n for n in last if n in names]
        # held back in this thread, and no cut by a handler run for a signal another thread took
        with blocked_signals(), POLICY.phase("committing", "defer"):
            if not existing:
                staging.rename(out)
                return
            for name in ordered:
                os.replace(staging / name, out / name)
            for name in replaces:
                if name not in names:
                    (out / name).unlink(missing_ok=True)
            staging.rmdir()
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        _remove_empty(created)
        raise


def _remove_empty(directories: list[Path]) -> None:
    """Remove ``directories`` (innermost first) that are empty: parents a cut write created."""
    for directory in directories:
        try:
            directory.rmdir()
        except OSError:
            return
