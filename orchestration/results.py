"""Result files of a run: ``timeseries.csv`` and ``summary.json``, written atomically.

Every file is written to a temporary name in the same directory and renamed into place, so a
reader (or a run killed half-way) never sees half a file.
"""
from __future__ import annotations

import io
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from navgame.models.metrics import closest_approaches, cross_track_deviation
from navgame.models.units import deg_to_rad, m_to_nm

from .errors import InvalidInputError
from .master import Recording
from .scenario import Scenario
from .system import CONTROLLER, OWN

SUMMARY_KEYS = ("scenario", "algorithm", "strategy_set", "selection", "engine", "complete",
                "final_deviation_nm", "min_distance_nm", "min_distance_by_target_nm",
                "ds_violations", "decisions", "sim_time_s", "wall_time_s")
RESULT_FILES = ("summary.json", "timeseries.csv")


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file and ``os.replace``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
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


def prepare_output_dir(out: str | Path, overwrite: bool = False) -> Path:
    """Check that ``out`` can take results (without writing anything yet)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {out}: exists and is not a directory")
    if out.is_dir():
        existing = [name for name in RESULT_FILES if (out / name).exists()]
        if existing and not overwrite:
            raise InvalidInputError(f"--out {out}: already holds results ({', '.join(existing)}); "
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


def timeseries_csv(recording: Recording) -> str:
    """CSV text: ``time`` then every recorded column; full double precision (repr)."""
    buf = io.StringIO()
    buf.write(",".join(["time"] + recording.columns) + "\n")
    rows = recording.rows
    data = np.column_stack([recording.time[:rows], recording.values[:rows]])
    for row in data.tolist():
        buf.write(",".join(map(repr, row)) + "\n")
    return buf.getvalue()


def _safe_distance_nm(scenario: Scenario) -> float:
    from .scenario import Control
    return (scenario.control or Control()).safe_distance_nm


def summarise(scenario: Scenario, scenario_name: str, recording: Recording, engine: str,
              wall_time_s: float) -> dict:
    """The ``summary.json`` dictionary (keys of DESIGN.md §7 first, then extras)."""
    names = scenario.target_names()
    rows = recording.rows
    control = scenario.control
    summary = {
        "scenario": scenario_name,
        "algorithm": control.algorithm if control else None,
        "strategy_set": (control.strategy_set or "custom") if control else None,
        "selection": control.selection if control else None,
        "engine": engine,
        "complete": bool(recording.complete),
        "final_deviation_nm": None,
        "min_distance_nm": None,
        "min_distance_by_target_nm": [],
        "ds_violations": None,
        "decisions": 0,
        "sim_time_s": float(recording.time[rows - 1]) if rows else 0.0,
        "wall_time_s": round(float(wall_time_s), 3),
    }
    if rows:
        own_n, own_e = recording.column(f"{OWN}.north"), recording.column(f"{OWN}.east")
        dev = cross_track_deviation(own_n[-1], own_e[-1], own_n[0], own_e[0],
                                    deg_to_rad(scenario.own_ship.course_deg))
        tn = np.column_stack([recording.column(f"{n}.north") for n in names])
        te = np.column_stack([recording.column(f"{n}.east") for n in names])
        mins, _ = closest_approaches(own_n, own_e, tn, te)
        ds = _safe_distance_nm(scenario)
        mins_nm = [float(m_to_nm(m)) for m in mins]
        summary.update({
            "final_deviation_nm": float(m_to_nm(dev)),
            "min_distance_nm": min(mins_nm),
            "min_distance_by_target_nm": mins_nm,
            "ds_violations": int(sum(m < ds for m in mins_nm)),
        })
        if f"{CONTROLLER}.decision_count" in recording.columns:
            summary["decisions"] = int(recording.column(f"{CONTROLLER}.decision_count")[-1])
    summary.update({
        "title": scenario.title,
        "seed": scenario.simulation.seed,
        "safe_distance_nm": _safe_distance_nm(scenario),
        "targets": names,
        "error": recording.error,
    })
    for key, value in summary.items():
        if isinstance(value, float) and not math.isfinite(value):
            summary[key] = None
    return summary


def write_results(out: Path, recording: Recording, summary: dict) -> None:
    """Write ``timeseries.csv`` then ``summary.json`` (the summary last: it marks a finished write)."""
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "timeseries.csv", timeseries_csv(recording))
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")


def load_recording(run_dir: str | Path) -> Recording:
    """Read a run's ``timeseries.csv`` back into a :class:`Recording` (for figures and reports)."""
    path = Path(run_dir) / "timeseries.csv"
    with open(path, encoding="utf-8") as handle:
        header = handle.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    summary_path = Path(run_dir) / "summary.json"
    complete = json.loads(summary_path.read_text()).get("complete", False) if summary_path.exists() else False
    return Recording(header[1:], data[:, 0].copy(), data[:, 1:].copy(), rows=len(data), complete=complete)
