"""``navgame show``: one run's result directory drawn as a figure and, optionally, an animation.

The figure is the run's trajectory chart (:mod:`.figures`' style: nm axes, equal scale, D_s
circles at the closest approaches) with the controller's course changes marked on the own
track, beside two time panels: the ordered alteration as a step line and each target's DCPA
(own ship on its ordered course) with the D_s line. The animation plays the encounter: ships with heading lines,
the tracks so far, a D_s circle around each target, the ordered course as an arrow from the own
ship, and the time and fallback level in a text box.

The controller's decisions come from the run's ``decisions.csv`` when it has one (read by column
name, so columns it does not use or does not know are ignored), otherwise from the recorded
``controller.*`` channels of ``timeseries.csv``; a run without a controller has none.

Everything is checked before anything is written (:class:`~..errors.InvalidInputError`, exit 2,
naming the file and line or the option); outputs are written to a temporary name and renamed,
and the run's own files are never overwritten.
"""
from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import textwrap
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from navgame.models.kinematics import dcpa_tcpa
from navgame.models.units import m_to_nm, rad_to_deg, s_to_minutes, wrap_to_2pi, wrap_to_pi

from ..cosim.recording import Recording, load_recording
from ..errors import InvalidInputError
from ..files import RESULT_FILES
from .figures import ALGORITHM_COLOURS, draw_trajectories, new_figure, save_figure, style_chart

__all__ = ["ANIMATION_SUFFIXES", "DECISIONS_FILE", "DEFAULT_FPS", "Decisions", "FALLBACK_COLOURS",
           "FALLBACK_MARKERS", "FIGURE_FILE", "FIGURE_SUFFIXES", "MAX_GIF_FRAMES", "PROTECTED_FILES", "RunView",
           "ShowResult", "check_output", "decisions_from_recording", "default_speed",
           "draw_show_figure", "frame_times", "load_run", "read_decisions", "show_animation",
           "show_run"]

#: The controller's decision record of a run (written by runs with a game controller).
DECISIONS_FILE = "decisions.csv"
#: The figure's default name in the run directory.
FIGURE_FILE = "show.png"
#: Files of a run directory that ``show`` never writes.
PROTECTED_FILES = (*RESULT_FILES, DECISIONS_FILE, "trajectory.png")
FIGURE_SUFFIXES = (".png",)
ANIMATION_SUFFIXES = (".gif", ".mp4")
DEFAULT_FPS = 10.0
#: A GIF keeps every frame in memory until it is written (PillowWriter): at most this many.
MAX_GIF_FRAMES = 1000
#: Marker colours and shapes of the fallback levels (0 acceptable strategy, 1 fallback (a),
#: 2 fallback (b)); light green and dark red stand out on the NG (green) and G (red) own tracks.
FALLBACK_COLOURS = {0: "#a6db7a", 1: "#ff7f00", 2: "#a50f15"}
FALLBACK_MARKERS = {0: "o", 1: "D", 2: "^"}
FALLBACK_NAMES = {0: "acceptable strategy", 1: "fallback (a)", 2: "fallback (b)"}
#: Columns of decisions.csv that ``show`` needs; the others it uses when present.
REQUIRED_DECISION_COLUMNS = ("time_s", "fallback_level", "alteration_deg")
#: Channels of the own ship and the controller (the instance names of timeseries.csv).
OWN, CONTROLLER = "own", "controller"
#: An ordered course counts as changed when it moves by more than this (deg).
CHANGE_TOLERANCE_DEG = 0.01
#: The figures' resolution (dots per inch) of animation frames.
ANIMATION_DPI = 100


@dataclass(frozen=True)
class Decisions:
    """The controller's decisions in time order; one entry per decision."""

    source: str                            # "decisions.csv" or "timeseries.csv"
    time_s: np.ndarray
    fallback_level: np.ndarray             # 0, 1, 2
    alteration_deg: np.ndarray             # from the reference course, + starboard
    course_order_deg: np.ndarray | None = None
    most_dangerous_target: np.ndarray | None = None   # target number 1..K, 0 none
    chosen_by: tuple[str, ...] | None = None
    dcpa_nm: dict | None = None            # target name -> predicted DCPA (NaN: not tracked)

    def __len__(self) -> int:
        return len(self.time_s)

    def changes(self) -> np.ndarray:
        """Indices of the decisions that changed the ordered course (the first one compared
        with the reference course, alteration 0)."""
        previous = np.concatenate([[0.0], self.alteration_deg[:-1]])
        return np.flatnonzero(np.abs(self.alteration_deg - previous) > CHANGE_TOLERANCE_DEG)

    def index_at(self, t: float) -> int:
        """Index of the last decision taken at or before ``t`` (s); -1 before the first."""
        return int(np.searchsorted(self.time_s, t, side="right")) - 1


@dataclass(frozen=True)
class RunView:
    """What ``show`` draws of one run directory."""

    run_dir: Path
    recording: Recording
    targets: list[str]
    safe_distance_nm: float | None
    summary: dict
    decisions: Decisions | None

    @property
    def colour(self) -> str:
        return ALGORITHM_COLOURS.get(self.summary.get("algorithm"), "tab:blue")

    @property
    def own_label(self) -> str:
        algorithm = self.summary.get("algorithm")
        return f"own ship ({algorithm})" if algorithm else "own ship"


@dataclass(frozen=True)
class ShowResult:
    """What :func:`show_run` wrote."""

    figure: Path
    animation: Path | None
    frames: int
    speed: float | None
    decisions: Decisions | None


# --------------------------------------------------------------------------- reading the run dir

def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidInputError(f"{path}: cannot be read: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise InvalidInputError(f"{path}: cannot be read: {exc.strerror or exc}") from None


def _read_summary(run_dir: Path) -> dict:
    path = run_dir / "summary.json"
    if not path.exists():
        return {}
    try:
        summary = json.loads(_read_text(path))
    except json.JSONDecodeError as exc:
        raise InvalidInputError(f"{path}: line {exc.lineno}: not valid JSON ({exc.msg})") from None
    if not isinstance(summary, dict):
        raise InvalidInputError(f"{path}: not a JSON object")
    return summary


def _csv_problem(path: Path, header: list[str]) -> str | None:
    """The first line of ``path`` that is not a row of ``len(header)`` numbers, as a message."""
    with open(path, encoding="utf-8", newline="") as handle:
        reader = csv.reader(handle)
        next(reader, None)
        for row in reader:
            line = reader.line_num
            if len(row) != len(header):
                return f"{path}: line {line}: {len(row)} fields, the header has {len(header)}"
            for name, cell in zip(header, row):
                try:
                    float(cell)
                except ValueError:
                    return f"{path}: line {line}, column {name}: {cell.strip()!r} is not a number"
    return None


def _read_timeseries(run_dir: Path) -> Recording:
    path = run_dir / "timeseries.csv"
    if not path.exists():
        raise InvalidInputError(f"RUN_DIR {run_dir}: no timeseries.csv (not a navgame run directory)")
    try:
        with open(path, encoding="utf-8") as handle:
            header = handle.readline().strip().split(",")
            first_row = handle.readline()
    except UnicodeDecodeError:
        raise InvalidInputError(f"{path}: line 1: cannot be read: not UTF-8 text") from None
    except OSError as exc:
        raise InvalidInputError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    if header[0] != "time":
        raise InvalidInputError(f"{path}: line 1: the header does not start with 'time'")
    for name in (f"{OWN}.north", f"{OWN}.east"):
        if name not in header:
            raise InvalidInputError(f"{path}: line 1: no column {name}")
    if not first_row.strip():
        raise InvalidInputError(f"{path}: line 2: no data rows")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            recording = load_recording(run_dir)
    except (ValueError, OSError) as exc:
        raise InvalidInputError(_csv_problem(path, header) or f"{path}: cannot be read: {exc}") from None
    if recording.values.shape[1] != len(recording.columns):
        raise InvalidInputError(_csv_problem(path, header) or
                                f"{path}: the rows do not have the header's {len(header)} fields")
    if recording.rows < 2:
        raise InvalidInputError(f"{path}: one data row; nothing to show")
    steps = np.diff(recording.times)
    if not np.all(steps > 0):
        row = int(np.flatnonzero(~(steps > 0))[0]) + 1
        raise InvalidInputError(f"{path}: line {row + 2}: time {recording.times[row]!r} does not "
                                f"follow {recording.times[row - 1]!r}")
    return recording


def _check_finite(path: Path, recording: Recording, names: list[str]) -> None:
    for name in names:
        bad = np.flatnonzero(~np.isfinite(recording.column(name)))
        if bad.size:
            raise InvalidInputError(f"{path}: line {int(bad[0]) + 2}, column {name}: not a finite number")


def _target_names(path: Path, recording: Recording, summary: dict) -> list[str]:
    columns = set(recording.columns)
    if "targets" in summary:
        targets = summary["targets"]
        if not isinstance(targets, list) or not all(isinstance(t, str) for t in targets):
            raise InvalidInputError(f"{path.with_name('summary.json')}: 'targets' is not a list of names")
    else:   # no summary: every ship with a position that is not the own ship
        targets = [c[:-len(".north")] for c in recording.columns if c.endswith(".north")
                   and "." not in c[:-len(".north")] and c[:-len(".north")] != OWN
                   and c[:-len(".north")] + ".east" in columns]
    for name in targets:
        for axis in ("north", "east"):
            if f"{name}.{axis}" not in columns:
                raise InvalidInputError(f"{path}: line 1: no column {name}.{axis} (summary.json "
                                        f"lists the target {name!r})")
    return targets


def _safe_distance(run_dir: Path, summary: dict) -> float | None:
    value = summary.get("safe_distance_nm")
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InvalidInputError(f"{run_dir / 'summary.json'}: safe_distance_nm {value!r} is not a "
                                f"positive number")
    return float(value)


def _cell_float(path: Path, line: int, column: str, cell: str, empty_ok: bool = False) -> float:
    cell = cell.strip()
    if not cell and empty_ok:
        return math.nan
    try:
        value = float(cell)
    except ValueError:
        raise InvalidInputError(f"{path}: line {line}, column {column}: {cell!r} is not a number") from None
    if not empty_ok and not math.isfinite(value):
        raise InvalidInputError(f"{path}: line {line}, column {column}: {cell!r} is not a finite number")
    return value


def _cell_int(path: Path, line: int, column: str, cell: str, allowed: range) -> int:
    value = _cell_float(path, line, column, cell)
    if value != int(value) or int(value) not in allowed:
        raise InvalidInputError(f"{path}: line {line}, column {column}: {cell.strip()!r} is not a "
                                f"whole number from {allowed.start} to {allowed.stop - 1}")
    return int(value)


def read_decisions(path: str | Path, targets: list[str],
                   time_range: tuple[float, float] | None = None) -> Decisions:
    """Read a run's ``decisions.csv`` by column name (unknown columns are ignored).

    Needs ``time_s``, ``fallback_level`` and ``alteration_deg``; uses ``course_order_deg``,
    ``most_dangerous_target``, ``chosen_by`` and ``<target>.dcpa_nm`` when present. Rows must
    be in time order and, with ``time_range``, within it (s).

    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp()) / "decisions.csv"
    >>> _ = d.write_text("time_s,fallback_level,alteration_deg,later\\n0,0,0,x\\n60,1,30,y\\n")
    >>> decisions = read_decisions(d, [])
    >>> decisions.alteration_deg.tolist(), decisions.changes().tolist()
    ([0.0, 30.0], [1])
    """
    path = Path(path)
    text = _read_text(path)
    reader = csv.reader(io.StringIO(text, newline=""))
    header = [name.strip() for name in next(reader, [])]
    if not any(header):
        raise InvalidInputError(f"{path}: line 1: no header row")
    missing = [name for name in REQUIRED_DECISION_COLUMNS if name not in header]
    if missing:
        raise InvalidInputError(f"{path}: line 1: no column {', '.join(missing)} (the header has "
                                f"{', '.join(header)})")
    where = {name: header.index(name) for name in header}
    count = len(targets)
    rows: dict[str, list] = {name: [] for name in ("time_s", "fallback_level", "alteration_deg",
                                                    "course_order_deg", "most_dangerous_target",
                                                    "chosen_by")}
    dcpa: dict[str, list] = {name: [] for name in targets if f"{name}.dcpa_nm" in where}
    for row in reader:
        line = reader.line_num
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise InvalidInputError(f"{path}: line {line}: {len(row)} fields, the header has {len(header)}")

        def cell(name):
            return row[where[name]]

        rows["time_s"].append(_cell_float(path, line, "time_s", cell("time_s")))
        rows["fallback_level"].append(_cell_int(path, line, "fallback_level", cell("fallback_level"),
                                                range(0, 3)))
        rows["alteration_deg"].append(_cell_float(path, line, "alteration_deg", cell("alteration_deg")))
        if "course_order_deg" in where:
            rows["course_order_deg"].append(_cell_float(path, line, "course_order_deg",
                                                        cell("course_order_deg")))
        if "most_dangerous_target" in where:
            rows["most_dangerous_target"].append(_cell_int(
                path, line, "most_dangerous_target", cell("most_dangerous_target"), range(0, count + 1)))
        if "chosen_by" in where:
            rows["chosen_by"].append(cell("chosen_by").strip())
        for name in dcpa:
            dcpa[name].append(_cell_float(path, line, f"{name}.dcpa_nm", cell(f"{name}.dcpa_nm"),
                                          empty_ok=True))
        times = rows["time_s"]
        if len(times) > 1 and times[-1] < times[-2]:
            raise InvalidInputError(f"{path}: line {line}, column time_s: {times[-1]!r} is earlier "
                                    f"than the row before ({times[-2]!r})")
        if time_range is not None and not (time_range[0] - 1e-6 <= times[-1] <= time_range[1] + 1e-6):
            raise InvalidInputError(f"{path}: line {line}, column time_s: {times[-1]!r} is outside "
                                    f"the recording ({time_range[0]:g} to {time_range[1]:g} s)")

    def array(name, dtype=float):
        return np.asarray(rows[name], dtype=dtype) if name in where else None

    return Decisions(source=DECISIONS_FILE, time_s=array("time_s"),
                     fallback_level=array("fallback_level", int),
                     alteration_deg=array("alteration_deg"),
                     course_order_deg=array("course_order_deg"),
                     most_dangerous_target=array("most_dangerous_target", int),
                     chosen_by=tuple(rows["chosen_by"]) if "chosen_by" in where else None,
                     dcpa_nm={name: np.asarray(values) for name, values in dcpa.items()} or None)


def decisions_from_recording(recording: Recording) -> Decisions | None:
    """The decisions seen in the recorded ``controller.*`` channels: a row where
    ``decision_count`` grows is a decision, with that row's fallback level and alteration.
    ``None`` when the channels were not recorded or no decision was taken."""
    names = [f"{CONTROLLER}.{v}" for v in ("decision_count", "fallback_level", "course_alteration")]
    if not all(name in recording.columns for name in names):
        return None
    count, level, alteration = (recording.column(name) for name in names)
    rows = np.flatnonzero(np.diff(count, prepend=0.0) > 0)
    if rows.size == 0:
        return None
    order = f"{CONTROLLER}.course_order"
    most = f"{CONTROLLER}.most_dangerous_target"
    return Decisions(
        source="timeseries.csv", time_s=recording.times[rows].copy(),
        fallback_level=np.rint(level[rows]).astype(int),
        alteration_deg=rad_to_deg(alteration[rows]),
        course_order_deg=rad_to_deg(recording.column(order)[rows]) if order in recording.columns else None,
        most_dangerous_target=(np.rint(recording.column(most)[rows]).astype(int)
                               if most in recording.columns else None))


def load_run(run_dir: str | Path) -> RunView:
    """Read and check a run directory: ``timeseries.csv`` (needed), ``summary.json`` (target
    names and D_s; without it the targets are the recorded ships other than ``own``) and
    ``decisions.csv`` (else the recorded ``controller.*`` channels)."""
    run_dir = Path(run_dir)
    if not run_dir.exists():
        raise InvalidInputError(f"RUN_DIR {run_dir}: does not exist")
    if not run_dir.is_dir():
        raise InvalidInputError(f"RUN_DIR {run_dir}: is not a directory")
    summary = _read_summary(run_dir)
    recording = _read_timeseries(run_dir)
    series = run_dir / "timeseries.csv"
    targets = _target_names(series, recording, summary)
    _check_finite(series, recording, [f"{ship}.{axis}" for ship in [OWN, *targets]
                                      for axis in ("north", "east")])
    safe_distance = _safe_distance(run_dir, summary)
    decisions_path = run_dir / DECISIONS_FILE
    if decisions_path.exists():
        decisions = read_decisions(decisions_path, targets,
                                   (float(recording.times[0]), float(recording.times[-1])))
        decisions = decisions if len(decisions) else None
    else:
        decisions = decisions_from_recording(recording)
    return RunView(run_dir, recording, targets, safe_distance, summary, decisions)


# --------------------------------------------------------------------------- output checks

def check_output(option: str, path: str | Path, suffixes: tuple[str, ...], run_dir: str | Path) -> Path:
    """Check that ``path`` may be written by ``show`` (nothing is written here): not one of the
    run's own files, a known suffix, an existing writable directory."""
    path = Path(path)
    run_dir = Path(run_dir)
    for name in PROTECTED_FILES:
        own = run_dir / name
        if path.resolve() == own.resolve() or (path.exists() and own.exists() and os.path.samefile(path, own)):
            raise InvalidInputError(f"{option} {path}: is the run's own {name}; show never overwrites "
                                    f"it, choose another file")
    if path.suffix.lower() not in suffixes:
        raise InvalidInputError(f"{option} {path}: unknown suffix {path.suffix or '(none)'!r}, "
                                f"use {' or '.join(suffixes)}")
    parent = path.parent
    if not parent.exists():
        raise InvalidInputError(f"{option} {path}: directory {parent} does not exist")
    if not parent.is_dir():
        raise InvalidInputError(f"{option} {path}: {parent} is not a directory")
    if path.is_dir():
        raise InvalidInputError(f"{option} {path}: is a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidInputError(f"{option} {path}: directory {parent} is not writable")
    return path


def default_speed(duration_s: float, step_s: float = 0.0) -> float:
    """Simulated seconds per frame for about 170-250 frames: ``duration / 250`` rounded up to
    1, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten, and at least one recording step.

    >>> default_speed(900.0), default_speed(1200.0), default_speed(5400.0)
    (4.0, 5.0, 25.0)
    >>> default_speed(10.0, step_s=1.0)
    1.0
    """
    raw = duration_s / 250.0
    if raw <= 0:
        return max(step_s, 1.0)
    decade = 10.0 ** math.floor(math.log10(raw))
    nice = next(m * decade for m in (1, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 10) if m * decade >= raw * (1 - 1e-12))
    return max(float(nice), step_s)


def frame_times(times: np.ndarray, speed: float) -> np.ndarray:
    """Simulated times (s) of the animation frames: every ``speed`` s from the first recorded
    time, and the last recorded time.

    >>> frame_times(np.arange(0.0, 11.0), 4.0).tolist()
    [0.0, 4.0, 8.0, 10.0]
    """
    start, end = float(times[0]), float(times[-1])
    frames = start + speed * np.arange(int(math.floor((end - start) / speed + 1e-9)) + 1)
    return frames if frames[-1] >= end - 1e-9 else np.append(frames, end)


# --------------------------------------------------------------------------- the figure

def _positions_nm(view: RunView, ship: str) -> tuple[np.ndarray, np.ndarray]:
    recording = view.recording
    return m_to_nm(recording.column(f"{ship}.east")), m_to_nm(recording.column(f"{ship}.north"))


def _courses(view: RunView, ship: str) -> np.ndarray:
    """The recorded course (rad), or the direction of the track where it was not recorded."""
    recording = view.recording
    if f"{ship}.course" in recording.columns:
        return recording.column(f"{ship}.course")
    t = recording.times
    return wrap_to_2pi(np.arctan2(np.gradient(recording.column(f"{ship}.east"), t),
                                  np.gradient(recording.column(f"{ship}.north"), t)))


def _ordered_course(view: RunView) -> np.ndarray | None:
    """The own ship's ordered course (rad) at every recorded row: the recorded
    ``controller.course_order``, else the last decision's ``course_order_deg``; ``None`` when
    neither is known."""
    recording, decisions = view.recording, view.decisions
    channel = f"{CONTROLLER}.course_order"
    if channel in recording.columns:
        return recording.column(channel)
    if decisions is None or decisions.course_order_deg is None:
        return None
    index = np.searchsorted(decisions.time_s, recording.times, side="right") - 1
    present = _courses(view, OWN)
    ordered = np.radians(decisions.course_order_deg)[np.maximum(index, 0)]
    return np.where(index >= 0, ordered, present)


def _dcpa_nm(view: RunView) -> np.ndarray:
    """Each target's DCPA (nm) with the target on its present motion (its track's time
    derivative) and the own ship at its speed on the ordered course (its present course where
    no order is known): what keeping the present order leads to, not disturbed by the turn
    towards it. A receding target's DCPA is its range (models.kinematics)."""
    recording, t = view.recording, view.recording.times
    on, oe = recording.column(f"{OWN}.north"), recording.column(f"{OWN}.east")
    speed_channel = f"{OWN}.speed_over_ground"
    speed = (recording.column(speed_channel) if speed_channel in recording.columns
             else np.hypot(np.gradient(on, t), np.gradient(oe, t)))
    ordered = _ordered_course(view)
    course = _courses(view, OWN) if ordered is None else ordered
    ovn, ove = speed * np.cos(course), speed * np.sin(course)
    result = np.empty((recording.rows, len(view.targets)))
    for k, name in enumerate(view.targets):
        tn, te = recording.column(f"{name}.north"), recording.column(f"{name}.east")
        dcpa, _ = dcpa_tcpa(tn - on, te - oe, np.gradient(tn, t) - ovn, np.gradient(te, t) - ove)
        result[:, k] = m_to_nm(dcpa)
    return result


def _target_colour(k: int):
    from matplotlib import colormaps
    return colormaps["tab20"](k % 20)


def _draw_decision_marks(ax, view: RunView) -> None:
    """Markers on the own track where the ordered course changed, coloured by fallback level,
    each labelled with the new alteration."""
    decisions = view.decisions
    changes = decisions.changes()
    t = view.recording.times
    own_e, own_n = _positions_nm(view, OWN)
    e, n = np.interp(decisions.time_s[changes], t, own_e), np.interp(decisions.time_s[changes], t, own_n)
    levels = decisions.fallback_level[changes]
    for level in sorted(set(levels.tolist())):
        here = levels == level
        ax.scatter(e[here], n[here], s=55, color=FALLBACK_COLOURS[level], marker=FALLBACK_MARKERS[level],
                   edgecolor="black", linewidth=0.7, zorder=5,
                   label=f"course change, level {level}: {FALLBACK_NAMES[level]}")
    if len(changes) <= 12:
        for m, (i, x, y) in enumerate(zip(changes, e, n)):   # sides alternate: marks are close
            ax.annotate(f"{decisions.alteration_deg[i]:+.0f}°", (x, y), xytext=(-7, 4) if m % 2 else (7, -4),
                        textcoords="offset points", fontsize=7, ha="right" if m % 2 else "left",
                        va="bottom" if m % 2 else "top", zorder=6)


def _draw_alteration_panel(ax, view: RunView) -> None:
    """The ordered alteration over time as a step line, every decision a dot coloured by its
    fallback level."""
    decisions = view.decisions
    t = view.recording.times
    end_min = s_to_minutes(t[-1])
    course = _courses(view, OWN)
    turned = rad_to_deg(wrap_to_pi(course - course[0]))
    ax.plot(s_to_minutes(t), turned, color="0.55", lw=0.9, label="own course - initial course")
    ax.set_ylabel("alteration (deg, + stbd)", fontsize=8)
    ax.grid(True, lw=0.3)
    if decisions is None:
        ax.text(0.02, 0.95, "no controller decisions recorded", transform=ax.transAxes,
                ha="left", va="top", fontsize=8, color="0.3")
        low, high = min(0.0, turned.min()), max(0.0, turned.max())
        pad = max(5.0, 0.1 * (high - low))
        ax.set_ylim(low - pad, high + pad)
        ax.legend(loc="lower right", fontsize=7)
        return
    x = np.append(s_to_minutes(decisions.time_s), end_min)
    y = np.append(decisions.alteration_deg, decisions.alteration_deg[-1])
    x, y = np.insert(x, 0, s_to_minutes(view.recording.times[0])), np.insert(y, 0, 0.0)
    ax.step(x, y, where="post", color=view.colour, lw=1.4, label="ordered alteration")
    for level in sorted(set(decisions.fallback_level.tolist())):
        here = decisions.fallback_level == level
        ax.scatter(s_to_minutes(decisions.time_s[here]), decisions.alteration_deg[here], s=16,
                   color=FALLBACK_COLOURS[level], marker=FALLBACK_MARKERS[level], edgecolor="black",
                   linewidth=0.4, zorder=4, label=f"decision, level {level}")
    low, high = min(0.0, y.min(), turned.min()), max(0.0, y.max(), turned.max())
    pad = max(5.0, 0.1 * (high - low))
    ax.set_ylim(low - pad, high + pad)
    changes = len(decisions.changes())
    ax.set_title(f"{len(decisions)} decisions from {decisions.source}, "
                 f"{changes} course change{'' if changes == 1 else 's'}", fontsize=8)
    ax.legend(loc="best", fontsize=7)


def _draw_distance_panel(ax, view: RunView) -> None:
    """Each target's DCPA over time (own ship on its ordered course, targets on their present
    motions), its closest approach (x), the predicted DCPA of decisions.csv (dots) and the D_s
    line."""
    t_min = s_to_minutes(view.recording.times)
    dcpa = _dcpa_nm(view)
    own_e, own_n = _positions_nm(view, OWN)
    for k, name in enumerate(view.targets):
        colour = _target_colour(k)
        ax.plot(t_min, dcpa[:, k], color=colour, lw=1.0, label=f"{k + 1} {name}")
        te, tn = _positions_nm(view, name)
        distance = np.hypot(te - own_e, tn - own_n)
        i = int(np.argmin(distance))
        ax.plot(t_min[i], distance[i], "x", color=colour, ms=6, mew=1.5)
    decisions = view.decisions
    if decisions is not None and decisions.dcpa_nm:
        for k, name in enumerate(view.targets):
            if name in decisions.dcpa_nm:
                ax.plot(s_to_minutes(decisions.time_s), decisions.dcpa_nm[name], ".",
                        color=_target_colour(k), ms=4)
    top = float(np.nanmax(dcpa)) * 1.05 if dcpa.size else 1.0
    if view.safe_distance_nm:
        ax.axhline(view.safe_distance_nm, color="crimson", ls="--", lw=1.2,
                   label=f"D_s = {view.safe_distance_nm:g} nm")
        top = min(top, 5.0 * view.safe_distance_nm)
        top = max(top, 2.0 * view.safe_distance_nm)
    ax.set_ylim(0.0, top)
    ax.set_xlabel("time (min)")
    ax.set_ylabel("DCPA, own ship on its ordered course (nm)" if _ordered_course(view) is not None
                  else "DCPA on present motions (nm)", fontsize=8)
    ax.set_title("x: closest approach" + (", dots: DCPA predicted at each decision"
                                          if decisions is not None and decisions.dcpa_nm else ""),
                 fontsize=8)
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7,
              ncol=2 if len(view.targets) > 12 else 1, title="target", title_fontsize=7)


def draw_show_figure(view: RunView):
    """The run's figure: on the left the trajectory chart (own track, target tracks numbered
    1..K, D_s circles at the closest approaches) with the course changes marked by fallback
    level; on the right the ordered alteration over time above each target's DCPA over time
    with the D_s line. Returns the matplotlib ``Figure`` (not saved)."""
    fig, axes = new_figure(2, 2, figsize=(14.0, 7.5),
                           gridspec_kw={"width_ratios": [1.0, 1.0], "height_ratios": [1.0, 1.4]})
    grid = axes[0, 0].get_gridspec()
    for ax in axes[:, 0]:
        ax.remove()
    chart = fig.add_subplot(grid[:, 0])
    alteration_ax, distance_ax = axes[0, 1], axes[1, 1]
    distance_ax.sharex(alteration_ax)
    alteration_ax.tick_params(labelbottom=False)

    recording = view.recording
    draw_trajectories(chart, recording, view.targets, view.safe_distance_nm or 0.0,
                      colour=view.colour, label=view.own_label,
                      show_targets=bool(view.targets) and view.safe_distance_nm is not None)
    if view.targets and view.safe_distance_nm is None:   # tracks without D_s circles
        for k, name in enumerate(view.targets):
            te, tn = _positions_nm(view, name)
            chart.plot(te, tn, color="0.45", lw=0.9)
            chart.plot(te[0], tn[0], "s", color="0.3", ms=3)
            chart.annotate(str(k + 1), (te[0], tn[0]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    if view.decisions is not None and len(view.decisions.changes()):
        _draw_decision_marks(chart, view)
    style_chart(chart, recording, view.targets)
    chart.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=2, fontsize=8, frameon=False)
    _draw_alteration_panel(alteration_ax, view)
    _draw_distance_panel(distance_ax, view)

    summary = view.summary
    control = " ".join(str(summary[key]) for key in ("algorithm", "strategy_set", "selection")
                       if summary.get(key))
    title = summary.get("title") or view.run_dir.name
    where = f"; {view.run_dir.name}" if title != view.run_dir.name else ""
    fig.suptitle(f"{title}\n{control or 'no controller'}{where}", fontsize=10)
    fig.set_layout_engine("constrained")
    return fig


# --------------------------------------------------------------------------- the animation

@contextlib.contextmanager
def _temporary_beside(path: Path):
    """A temporary name beside ``path`` (same suffix, so writers know the format), renamed to
    ``path`` when the block succeeds and removed when it fails."""
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        yield tmp
        tmp.replace(path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def _movie_writer(path: Path, fps: float):
    from matplotlib.animation import FFMpegWriter, PillowWriter
    if path.suffix.lower() == ".mp4":
        return FFMpegWriter(fps=fps)

    class _PaletteGifWriter(PillowWriter):
        """PillowWriter keeping each frame in GIF's palette mode (one byte a pixel) rather than
        RGB: the frames wait in memory until the file is written."""

        def grab_frame(self, **savefig_kwargs):
            super().grab_frame(**savefig_kwargs)
            frames = getattr(self, "_frames", None)
            if frames and frames[-1].mode == "RGB":
                from PIL import Image
                frames[-1] = frames[-1].convert("P", palette=Image.Palette.ADAPTIVE)

    return _PaletteGifWriter(fps=fps)


def _check_animation_writer(path: Path) -> None:
    if path.suffix.lower() == ".mp4":
        from matplotlib.animation import FFMpegWriter
        if not FFMpegWriter.isAvailable():
            raise InvalidInputError(f"--animate {path}: MP4 needs ffmpeg, which is not on PATH; "
                                    f"install ffmpeg or write a .gif")


def show_animation(view: RunView, path: str | Path, fps: float = DEFAULT_FPS,
                   speed: float | None = None) -> int:
    """Write the encounter as an animation (GIF through PillowWriter, MP4 through FFMpegWriter),
    one frame every ``speed`` simulated seconds: own ship and targets as markers with a heading
    line, the tracks so far, a D_s circle around each target (orange around the most dangerous
    one, red while the own ship is inside it), the ordered course as an arrow from the own ship,
    and the time, decision and fallback level in a text box. One figure whose artists are
    updated frame by frame. Returns the number of frames."""
    from matplotlib.patches import Circle

    path = Path(path)
    recording, targets, decisions = view.recording, view.targets, view.decisions
    t = recording.times
    speed = speed or default_speed(float(t[-1] - t[0]), float(np.median(np.diff(t))))
    frames = frame_times(t, speed)

    fig, ax = new_figure(figsize=(7.0, 7.3))
    fig.subplots_adjust(left=0.1, right=0.97, top=0.86, bottom=0.14)
    style_chart(ax, recording, targets)
    (xlo, xhi), (ylo, yhi) = ax.get_xlim(), ax.get_ylim()
    span = max(xhi - xlo, yhi - ylo)
    heading_nm, order_nm = 0.04 * span, 0.15 * span

    own_e, own_n = _positions_nm(view, OWN)
    own_course = _courses(view, OWN)
    colour = view.colour
    order = _ordered_course(view)

    own_track, = ax.plot([], [], color=colour, lw=1.6, label=view.own_label)
    own_heading, = ax.plot([], [], color=colour, lw=2.2)
    own_marker, = ax.plot([], [], "o", color=colour, mec="black", ms=7, zorder=5)
    arrow = ax.annotate("", xy=(0, 0), xytext=(0, 0), zorder=4,
                        arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.4, "ls": "--"})
    arrow.set_visible(False)
    ships = []
    for k, name in enumerate(targets):
        te, tn = _positions_nm(view, name)
        track, = ax.plot([], [], color="0.45", lw=0.9)
        heading, = ax.plot([], [], color="0.2", lw=1.6)
        marker, = ax.plot([], [], "s", color="0.3", ms=5, zorder=5)
        label = ax.text(0, 0, str(k + 1), fontsize=7, zorder=6)
        circle = None
        if view.safe_distance_nm:
            circle = Circle((te[0], tn[0]), view.safe_distance_nm, fill=False, color="0.6", lw=0.7, ls="--")
            ax.add_patch(circle)
        ships.append((te, tn, _courses(view, name), track, heading, marker, label, circle))
    # legend entries for what the frames show
    ax.plot([], [], "s", color="0.3", ms=5, label="targets 1..K, tracks")
    if order is not None:
        ax.plot([], [], color=colour, ls="--", lw=1.4, label="ordered course")
    if view.safe_distance_nm:
        ax.plot([], [], color="0.6", ls="--", lw=0.7, label=f"D_s = {view.safe_distance_nm:g} nm")
        if decisions is not None and decisions.most_dangerous_target is not None:
            ax.plot([], [], color="darkorange", lw=1.3, label="most dangerous target")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3, fontsize=7, frameon=False)
    text = fig.text(0.03, 0.975, "", va="top", ha="left", fontsize=9, family="monospace",
                    bbox={"boxstyle": "round", "facecolor": "white", "edgecolor": "0.5"})
    title = textwrap.fill(view.summary.get("title") or view.run_dir.name, 42)
    fig.text(0.97, 0.975, title, va="top", ha="right", fontsize=8)

    def heading_line(e, n, course, length):
        return [e, e + length * math.sin(course)], [n, n + length * math.cos(course)]

    def update(ft: float) -> None:
        i = int(np.searchsorted(t, ft, side="right")) - 1
        own_track.set_data(own_e[:i + 1], own_n[:i + 1])
        own_marker.set_data([own_e[i]], [own_n[i]])
        own_heading.set_data(*heading_line(own_e[i], own_n[i], own_course[i], heading_nm))
        j = decisions.index_at(t[i]) if decisions is not None else -1
        ordered = float(order[i]) if order is not None else None
        if ordered is not None:
            (e0, e1), (n0, n1) = heading_line(own_e[i], own_n[i], ordered, order_nm)
            arrow.xy, arrow.xyann = (e1, n1), (e0, n0)
        arrow.set_visible(ordered is not None)
        dangerous = (int(decisions.most_dangerous_target[j]) if j >= 0 and
                     decisions.most_dangerous_target is not None else 0)
        for k, (te, tn, course, track, heading, marker, label, circle) in enumerate(ships):
            track.set_data(te[:i + 1], tn[:i + 1])
            marker.set_data([te[i]], [tn[i]])
            heading.set_data(*heading_line(te[i], tn[i], course[i], heading_nm))
            label.set_position((te[i] + 0.01 * span, tn[i] + 0.01 * span))
            if circle is not None:
                circle.center = (te[i], tn[i])
                inside = math.hypot(te[i] - own_e[i], tn[i] - own_n[i]) < view.safe_distance_nm
                circle.set_edgecolor("red" if inside else "darkorange" if dangerous == k + 1 else "0.6")
                circle.set_linewidth(1.3 if inside or dangerous == k + 1 else 0.7)
        lines = [f"t = {s_to_minutes(t[i]):.1f} min ({t[i]:.0f} s), {speed:g} s/frame"]
        if j >= 0:
            level = int(decisions.fallback_level[j])
            chosen = f" ({decisions.chosen_by[j]})" if decisions.chosen_by and decisions.chosen_by[j] else ""
            lines.append(f"decision {j + 1}{chosen}, level {level}: {FALLBACK_NAMES[level]}")
            lines.append(f"alteration {decisions.alteration_deg[j]:+.1f}°" +
                         (f", ordered course {math.degrees(ordered) % 360:05.1f}°" if ordered is not None else ""))
            text.get_bbox_patch().set_edgecolor(FALLBACK_COLOURS[level])
        else:
            lines.append("no decision yet" if decisions is not None else "no controller decisions")
        text.set_text("\n".join(lines))

    writer = _movie_writer(path, fps)
    with _temporary_beside(path) as tmp:
        with writer.saving(fig, str(tmp), dpi=ANIMATION_DPI):
            for ft in frames:
                update(float(ft))
                writer.grab_frame()
    return len(frames)


# --------------------------------------------------------------------------- the command

def show_run(run_dir: str | Path, out: str | Path | None = None, animate: str | Path | None = None,
             fps: float = DEFAULT_FPS, speed: float | None = None) -> ShowResult:
    """``navgame show``: check everything, then write the figure (``out``, default
    ``RUN_DIR/show.png``) and, with ``animate``, the animation."""
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise InvalidInputError(f"--fps {fps}: must be a number > 0")
    if speed is not None and not (math.isfinite(speed) and speed > 0):
        raise InvalidInputError(f"--speed {speed}: must be a number > 0 (simulated seconds per frame)")
    run_dir = Path(run_dir)
    out = Path(out) if out is not None else run_dir / FIGURE_FILE
    if run_dir.is_dir():     # the output checks first only where RUN_DIR can hold its files
        check_output("--out", out, FIGURE_SUFFIXES, run_dir)
        if animate is not None:
            check_output("--animate", animate, ANIMATION_SUFFIXES, run_dir)
    view = load_run(run_dir)
    if animate is not None:
        animate = Path(animate)
        _check_animation_writer(animate)
        t = view.recording.times
        used = speed or default_speed(float(t[-1] - t[0]), float(np.median(np.diff(t))))
        count = len(frame_times(t, used))
        if animate.suffix.lower() == ".gif" and count > MAX_GIF_FRAMES:
            raise InvalidInputError(f"--speed {used:g}: the GIF would have {count} frames, at most "
                                    f"{MAX_GIF_FRAMES}; choose a larger --speed or an .mp4")
        speed = used
    fig = draw_show_figure(view)
    save_figure(fig, out)
    frames = show_animation(view, animate, fps, speed) if animate is not None else 0
    return ShowResult(out, animate, frames, speed if animate is not None else None, view.decisions)
