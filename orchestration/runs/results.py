"""What a run achieved, ``summary.json``, and the writing of a run's result directory.

:func:`summarise` reads the recording in the navigator's units: final deviation from the initial
course line, closest approach to each target, D_s violations, decisions, and whether at the end
every target is past and clear and the own ship back on its course (docs/architecture.md §7).
:func:`write_results` stages the files and commits them together
(:func:`navgame.orchestration.files.staged_directory`), the summary last: a result directory is
whole or as it was, even when a signal cuts the write short.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from navgame.models.kinematics import dcpa_tcpa, velocity
from navgame.models.metrics import angle_difference, closest_approaches, cross_track_deviation, receding
from navgame.models.units import deg_to_rad, m_to_nm, nm_to_m

from ..cosim.recording import Recording, timeseries_csv
from ..files import RESULT_FILES, atomic_write_text, staged_directory
from ..scenario.model import Control, Scenario
from ..scenario.wiring import CONTROLLER, OWN

__all__ = ["BACK_ON_COURSE_TOLERANCE_DEG", "REPLACED_FILES", "summarise", "write_results"]


def _safe_distance_nm(scenario: Scenario) -> float:
    return (scenario.control or Control()).safe_distance_nm


def summarise(scenario: Scenario, scenario_name: str, recording: Recording, engine: str,
              wall_time_s: float) -> dict:
    """The ``summary.json`` dictionary (the stable keys of docs/architecture.md §7 first, then extras)."""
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
    which the final deviation is read (docs/architecture.md §4)."""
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


#: Files of an earlier run in the same ``--out`` that a new run's results replace or remove.
REPLACED_FILES = RESULT_FILES + ("trajectory.png",)


def write_results(out: Path, recording: Recording, summary: dict, decisions: str | None = None) -> None:
    """Write ``timeseries.csv``, ``decisions.csv`` (when given: a run with a controller) and
    ``summary.json`` into ``out`` together: staged, then committed with the summary last (it
    marks a finished write). An earlier run's files that this run does not write
    (:data:`REPLACED_FILES`: its figure, its decision log) are removed in the same commit."""
    with staged_directory(out, last=("summary.json",), replaces=REPLACED_FILES) as staging:
        atomic_write_text(staging / "timeseries.csv", timeseries_csv(recording))
        if decisions is not None:
            atomic_write_text(staging / "decisions.csv", decisions)
        atomic_write_text(staging / "summary.json", json.dumps(summary, indent=2) + "\n")
