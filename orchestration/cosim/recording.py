"""What a run produced: the recorded channels over time, and how the run ended.

A :class:`Recording` is filled by a master (navgame's :class:`~.master.JacobiMaster` or the
libcosim engine) into preallocated arrays, one row per communication point. Its CSV form,
``timeseries.csv`` (``time`` then one column per probe, full double precision), is what a run
directory keeps; :meth:`Recording.from_csv` reads it back for figures and reports.
"""
from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SimulationError

__all__ = ["Recording", "check_finite", "load_recording", "timeseries_csv"]


@dataclass
class Recording:
    """What a run produced: time, recorded channels, and how it ended."""

    columns: list[str]
    time: np.ndarray
    values: np.ndarray          # shape (rows, len(columns)); rows beyond ``rows`` unused
    rows: int = 0
    complete: bool = False
    error: str | None = None
    interrupted_by: str | None = None
    extra: dict = field(default_factory=dict)

    def column(self, name: str) -> np.ndarray:
        """The recorded values of channel ``name`` (``component.variable``), one per row."""
        if name not in self.columns:
            raise KeyError(f"no recorded channel {name!r} (channels: {', '.join(self.columns[:8])}, ...)")
        return self.values[:self.rows, self.columns.index(name)]

    __getitem__ = column

    @property
    def times(self) -> np.ndarray:
        return self.time[:self.rows]


def check_finite(recording: Recording) -> None:
    """Raise :class:`SimulationError` if a recorded value is not finite (defensive)."""
    bad = ~np.isfinite(recording.values[:recording.rows])
    if bad.any():
        row, col = map(int, np.argwhere(bad)[0])
        raise SimulationError(f"non-finite value in '{recording.columns[col]}' at t = "
                              f"{recording.time[row]:g} s")


def timeseries_csv(recording: Recording) -> str:
    """CSV text: ``time`` then every recorded column; full double precision (repr)."""
    buf = io.StringIO()
    buf.write(",".join(["time"] + recording.columns) + "\n")
    rows = recording.rows
    data = np.column_stack([recording.time[:rows], recording.values[:rows]])
    for row in data.tolist():
        buf.write(",".join(map(repr, row)) + "\n")
    return buf.getvalue()


def load_recording(run_dir: str | Path) -> Recording:
    """Read a run's ``timeseries.csv`` back into a :class:`Recording` (for figures and reports);
    ``complete`` comes from the run's ``summary.json`` when there is one."""
    path = Path(run_dir) / "timeseries.csv"
    with open(path, encoding="utf-8") as handle:
        header = handle.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    summary_path = Path(run_dir) / "summary.json"
    complete = json.loads(summary_path.read_text()).get("complete", False) if summary_path.exists() else False
    return Recording(header[1:], data[:, 0].copy(), data[:, 1:].copy(), rows=len(data), complete=complete)
