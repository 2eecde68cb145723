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

from navgame.models.kinematics import dcpa_tcpa, velocity
from navgame.models.metrics import angle_difference, closest_approaches, cross_track_deviation, receding
from navgame.models.units import deg_to_rad, m_to_nm, nm_to_m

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
        summary.update(_end_state(scenario, recording, names))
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


#: "Back on the reference course": within this of it at the end of the run.
BACK_ON_COURSE_TOLERANCE_DEG = 1.0


def _end_state(scenario: Scenario, recording: Recording, names: list[str]) -> dict:
    """Whether, at the end, every target is past and clear (opening, or its CPA on the present
    courses at least D_s) and the own ship is back on its reference course: the condition under
    which DESIGN.md §4 reads the final deviation."""
    def last(column):
        return float(recording.column(column)[-1])
    own_n, own_e, own_course = last(f"{OWN}.north"), last(f"{OWN}.east"), last(f"{OWN}.course")
    own_vn, own_ve = velocity(last(f"{OWN}.speed_over_ground"), own_course)
    dt = recording.times[-1] - recording.times[-2] if recording.rows > 1 else 0.0
    safe = nm_to_m(_safe_distance_nm(scenario))
    clear = []
    for name in names:
        # the target's velocity from its last two samples (it may have manoeuvred)
        n, e = recording.column(f"{name}.north"), recording.column(f"{name}.east")
        vn, ve = ((n[-1] - n[-2]) / dt, (e[-1] - e[-2]) / dt) if dt > 0 else (0.0, 0.0)
        opening = bool(receding(own_n, own_e, own_vn, own_ve, n[-1], e[-1], vn, ve))
        dcpa, _ = dcpa_tcpa(n[-1] - own_n, e[-1] - own_e, vn - own_vn, ve - own_ve)
        clear.append(opening or float(dcpa) >= safe)
    reference = deg_to_rad(scenario.own_ship.course_deg)
    off = float(np.degrees(abs(angle_difference(own_course, reference))))
    return {"all_targets_clear": all(clear), "back_on_course": off <= BACK_ON_COURSE_TOLERANCE_DEG,
            "final_course_deg": float(np.degrees(own_course))}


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
