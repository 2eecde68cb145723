"""``navgame show RUN_DIR``: real runs through the CLI, then their figure and animation.

A shortened Table 1 run (game controller, 14 targets, 15 min) and the demo (no controller) are
run once per module with ``navgame run --engine inprocess``; every test works on its own copy
of a run directory, so that it can add a decisions.csv or break a file.
"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from navgame.orchestration.cli.main import main
from navgame.orchestration.reports.show import default_speed, frame_times, load_run

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "scenarios" / "lisowski2023_table1.toml"
DEMO = ROOT / "scenarios" / "demo_two_ships.toml"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: the columns of decisions.csv before the per-target ones (the controller's format)
DECISION_COLUMNS = ["time_s", "decision", "fallback_level", "acceptable_all", "acceptable_keeping",
                    "alteration_deg", "course_order_deg", "game_value", "max_risk",
                    "most_dangerous_target", "chosen_by"]
#: synthetic decisions at times the recordings have: (time_s, fallback level, alteration, chosen_by)
DECISIONS = [(1.0, 0, 0.0, "min-deviation"), (61.0, 1, 30.0, "game"), (121.0, 2, 30.0, "max-dcpa"),
             (181.0, 1, 45.0, "robust")]


def navgame(*args, env=None):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=600, env=env)


def _run(tmp_path_factory, scenario: Path, name: str) -> Path:
    work = tmp_path_factory.mktemp(name)
    out = work / "run"
    proc = navgame("run", scenario, "--engine", "inprocess", "--out", out, "--no-progress")
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.fixture(scope="module")
def table1_run(tmp_path_factory):
    """Table 1 with the game controller, stopped after 900 s."""
    text = TABLE1.read_text()
    assert "stop_time_s = 5400" in text
    scenario = tmp_path_factory.mktemp("scenario") / "table1_short.toml"
    scenario.write_text(text.replace("stop_time_s = 5400", "stop_time_s = 900", 1))
    return _run(tmp_path_factory, scenario, "table1")


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """The demo: one crossing target, timed own-ship manoeuvre, no controller."""
    return _run(tmp_path_factory, DEMO, "demo")


@pytest.fixture
def table1(table1_run, tmp_path):
    return Path(shutil.copytree(table1_run, tmp_path / "table1"))


@pytest.fixture
def demo(demo_run, tmp_path):
    return Path(shutil.copytree(demo_run, tmp_path / "demo"))


def snapshot(root: Path) -> dict:
    """Every file below ``root`` (hidden ones too) with its size and modification time."""
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(root.rglob("*")) if p.is_file()}


def decisions_csv(targets, rows=DECISIONS, reverse_columns=False) -> str:
    """decisions.csv in the controller's format, plus a column that a later version might add;
    target 1's DCPA is empty (not tracked) in the second row."""
    header = DECISION_COLUMNS + [f"{n}.{c}" for n in targets for c in ("dcpa_nm", "tcpa_min")]
    header.append("later_column")
    lines = []
    for i, (time_s, level, alteration, chosen_by) in enumerate(rows):
        cells = [repr(time_s), str(i + 1), str(level), "true" if level == 0 else "false", "true",
                 repr(alteration), repr(alteration % 360.0), "0.25", "0.5", str(min(i, len(targets))),
                 chosen_by]
        for k in range(len(targets)):
            cells += ["" if (i, k) == (1, 0) else f"{1.0 + 0.1 * k + 0.01 * i:.3f}", f"{12.0 - i:.1f}"]
        cells.append("anything")
        lines.append(cells)
    if reverse_columns:
        header = header[::-1]
        lines = [cells[::-1] for cells in lines]
    return "\n".join(",".join(cells) for cells in [header, *lines]) + "\n"


def assert_png(path: Path, width: tuple[int, int], height: tuple[int, int]) -> None:
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    with Image.open(path) as image:
        image.load()
        assert image.format == "PNG"
        assert width[0] <= image.size[0] <= width[1] and height[0] <= image.size[1] <= height[1], image.size


def assert_only_new(before: dict, after: dict, new: set[str]) -> None:
    """``after`` is ``before`` plus the files ``new`` (no temporary file left, none changed)."""
    assert set(after) - set(before) == new
    assert {name: after[name] for name in before} == before


# ----------------------------------------------------------------------------- the figure

def test_figure_of_a_game_run_marks_the_controllers_decisions(table1):
    before = snapshot(table1)
    proc = navgame("show", table1)
    assert proc.returncode == 0, proc.stderr
    decisions = json.loads((table1 / "summary.json").read_text())["decisions"]
    assert decisions > 1
    # the run's own decision log, one row per decision
    assert (table1 / "decisions.csv").exists()
    assert f"{decisions} decisions from decisions.csv" in proc.stdout
    assert_png(table1 / "show.png", width=(1400, 2400), height=(750, 1300))
    assert_only_new(before, snapshot(table1), {"show.png"})


def test_figure_of_a_run_without_controller(demo, tmp_path):
    out = tmp_path / "figures" / "demo.png"
    out.parent.mkdir()
    proc = navgame("show", demo, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "no controller decisions" in proc.stdout
    assert_png(out, width=(1400, 2400), height=(750, 1300))
    assert sorted(p.name for p in out.parent.iterdir()) == ["demo.png"]
    assert not (demo / "show.png").exists()


@pytest.mark.parametrize("reverse_columns", [False, True], ids=["format_order", "reversed_columns"])
def test_decisions_csv_is_read_by_column_name(table1, reverse_columns):
    view = load_run(table1)
    (table1 / "decisions.csv").write_text(decisions_csv(view.targets, reverse_columns=reverse_columns))
    before = snapshot(table1)
    proc = navgame("show", table1)
    assert proc.returncode == 0, proc.stderr
    assert "4 decisions from decisions.csv, 2 course changes" in proc.stdout
    assert_png(table1 / "show.png", width=(1400, 2400), height=(750, 1300))
    assert_only_new(before, snapshot(table1), {"show.png"})

    decisions = load_run(table1).decisions
    assert decisions.source == "decisions.csv"
    assert decisions.time_s.tolist() == [1.0, 61.0, 121.0, 181.0]
    assert decisions.fallback_level.tolist() == [0, 1, 2, 1]
    assert decisions.changes().tolist() == [1, 3]
    assert decisions.chosen_by == ("min-deviation", "game", "max-dcpa", "robust")
    assert decisions.most_dangerous_target.tolist() == [0, 1, 2, 3]
    first = decisions.dcpa_nm[view.targets[0]]
    assert np.isnan(first[1]) and first[[0, 2, 3]].tolist() == [1.0, 1.02, 1.03]


def test_without_decisions_csv_the_recorded_controller_channels_are_used(table1, demo):
    (table1 / "decisions.csv").unlink()          # a run directory from before the decision log
    view = load_run(table1)
    count = view.recording.column("controller.decision_count")
    assert view.decisions.source == "timeseries.csv"
    assert len(view.decisions) == int(count[-1])
    assert load_run(demo).decisions is None


# ----------------------------------------------------------------------------- the animation

def test_animation_gif_has_frames_of_the_encounter(table1, tmp_path):
    (table1 / "decisions.csv").write_text(decisions_csv(load_run(table1).targets))
    out = tmp_path / "anim"
    out.mkdir()
    proc = navgame("show", table1, "--animate", out / "encounter.gif", "--speed", 30, "--fps", 5)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["encounter.gif"]      # no temporary file left
    with Image.open(out / "encounter.gif") as gif:
        assert gif.format == "GIF"
        assert gif.n_frames > 10
        assert gif.n_frames == 31                                          # 0, 30, ..., 900 s
        assert gif.info["duration"] == 200                                 # 5 fps
        assert f"({gif.n_frames} frames, 30 s per frame at 5 fps)" in proc.stdout
        first, last = np.asarray(gif.convert("RGB")), None
        gif.seek(gif.n_frames - 1)
        last = np.asarray(gif.convert("RGB"))
        assert (first != last).any()                                       # the ships moved
    assert (table1 / "show.png").exists()


def test_animation_of_a_run_without_controller(demo, tmp_path):
    proc = navgame("show", demo, "--animate", tmp_path / "demo.gif", "--speed", 60)
    assert proc.returncode == 0, proc.stderr
    with Image.open(tmp_path / "demo.gif") as gif:
        assert gif.n_frames == 21                                          # 0, 60, ..., 1200 s


@pytest.mark.parametrize("duration", [300.0, 900.0, 1200.0, 3600.0, 5400.0, 7200.0, 20000.0])
def test_default_speed_gives_150_to_300_frames(duration):
    times = np.arange(0.0, duration + 1.0)
    frames = frame_times(times, default_speed(duration, 1.0))
    assert 150 <= len(frames) <= 300
    assert frames[0] == 0.0 and frames[-1] == duration


def test_default_speed_of_the_runs(table1, demo):
    for run in (table1, demo):
        times = load_run(run).recording.times
        assert 150 <= len(frame_times(times, default_speed(times[-1] - times[0], 1.0))) <= 300


def test_mp4_without_ffmpeg_exits_2_naming_ffmpeg(demo, tmp_path):
    empty = tmp_path / "bin"
    empty.mkdir()
    before = snapshot(tmp_path)
    proc = navgame("show", demo, "--animate", tmp_path / "demo.mp4",
                   env={**os.environ, "PATH": str(empty)})
    assert proc.returncode == 2
    assert "ffmpeg" in proc.stderr and ".gif" in proc.stderr and "demo.mp4" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1
    assert snapshot(tmp_path) == before


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed")
def test_mp4_with_ffmpeg(demo, tmp_path):
    proc = navgame("show", demo, "--animate", tmp_path / "demo.mp4", "--speed", 60)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "demo.mp4").read_bytes()[4:8] == b"ftyp"
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_file()) == ["demo.mp4"]


# ----------------------------------------------------------------------------- bad input

def _replace_line(path: Path, line: int, edit) -> None:
    lines = path.read_text().splitlines(keepends=True)
    lines[line - 1] = edit(lines[line - 1])
    path.write_text("".join(lines))


def _set_field(path: Path, line: int, column: str, value: str) -> None:
    header = path.read_text().splitlines()[0].split(",")
    j = header.index(column)

    def edit(text):
        cells = text.rstrip("\n").split(",")
        cells[j] = value
        return ",".join(cells) + "\n"
    _replace_line(path, line, edit)


def _with_decisions(run: Path) -> Path:
    path = run / "decisions.csv"
    path.write_text(decisions_csv(["crossing"]))
    return path


def _write(path: Path, data: bytes) -> None:
    path.write_bytes(data)


#: case -> (prepare(run dir, tmp_path) -> extra CLI arguments or a replacement RUN_DIR, words the
#: one stderr line names)
BAD_INPUT = {
    "run_dir_missing": (lambda run, tmp: [tmp / "no_such_run"], ["no_such_run", "does not exist"]),
    "run_dir_is_a_file": (lambda run, tmp: (_write(tmp / "file.txt", b"x"), [tmp / "file.txt"])[1],
                          ["file.txt", "not a directory"]),
    "no_timeseries": (lambda run, tmp: ((run / "timeseries.csv").unlink(), [])[1],
                      ["timeseries.csv", "demo"]),
    "timeseries_not_a_number": (lambda run, tmp: (_set_field(run / "timeseries.csv", 5, "own.east", "abc"), [])[1],
                                ["timeseries.csv", "line 5", "own.east", "abc"]),
    "timeseries_short_row": (lambda run, tmp: (_replace_line(run / "timeseries.csv", 7,
                                                             lambda t: t.rsplit(",", 1)[0] + "\n"), [])[1],
                             ["timeseries.csv", "line 7", "fields"]),
    "timeseries_not_text": (lambda run, tmp: (_write(run / "timeseries.csv", b"\xff\xfe\x00\x01\x89PNG"), [])[1],
                            ["timeseries.csv", "UTF-8"]),
    "timeseries_header_only": (lambda run, tmp: (_write(run / "timeseries.csv", (run / "timeseries.csv")
                                                        .read_bytes().split(b"\n")[0] + b"\n"), [])[1],
                               ["timeseries.csv", "no data rows"]),
    "timeseries_not_finite": (lambda run, tmp: (_set_field(run / "timeseries.csv", 9, "crossing.north", "nan"), [])[1],
                              ["timeseries.csv", "line 9", "crossing.north", "finite"]),
    "summary_not_json": (lambda run, tmp: (_write(run / "summary.json", (run / "summary.json").read_bytes()[:-20]), [])[1],
                         ["summary.json", "line", "JSON"]),
    "decisions_not_a_number": (lambda run, tmp: (_set_field(_with_decisions(run), 3, "alteration_deg", "thirty"), [])[1],
                               ["decisions.csv", "line 3", "alteration_deg", "thirty"]),
    "decisions_missing_column": (lambda run, tmp: (_write(run / "decisions.csv", decisions_csv(["crossing"])
                                                          .replace("fallback_level,", "level,", 1).encode()), [])[1],
                                 ["decisions.csv", "line 1", "fallback_level"]),
    "decisions_fallback_level_3": (lambda run, tmp: (_set_field(_with_decisions(run), 4, "fallback_level", "3"), [])[1],
                                   ["decisions.csv", "line 4", "fallback_level"]),
    "decisions_short_row": (lambda run, tmp: (_replace_line(_with_decisions(run), 2,
                                                            lambda t: t.split(",", 1)[1]), [])[1],
                            ["decisions.csv", "line 2", "fields"]),
    "decisions_time_outside_the_run": (lambda run, tmp: (_set_field(_with_decisions(run), 5, "time_s", "99999"), [])[1],
                                       ["decisions.csv", "line 5", "time_s", "outside"]),
    "decisions_not_in_time_order": (lambda run, tmp: (_set_field(_with_decisions(run), 3, "time_s", "500"), [])[1],
                                    ["decisions.csv", "line 4", "time_s", "earlier"]),
    "out_unknown_suffix": (lambda run, tmp: ["--out", tmp / "figure.jpg"], ["--out", "figure.jpg", "suffix"]),
    "out_without_suffix": (lambda run, tmp: ["--out", tmp / "figure"], ["--out", "suffix"]),
    "animate_unknown_suffix": (lambda run, tmp: ["--animate", tmp / "movie.avi"], ["--animate", "movie.avi", "suffix"]),
    "out_directory_missing": (lambda run, tmp: ["--out", tmp / "missing" / "x.png"], ["--out", "missing", "does not exist"]),
    "animate_directory_missing": (lambda run, tmp: ["--animate", tmp / "missing" / "x.gif"],
                                  ["--animate", "missing", "does not exist"]),
    "out_under_a_file": (lambda run, tmp: (_write(tmp / "file.txt", b"x"), ["--out", tmp / "file.txt" / "x.png"])[1],
                         ["--out", "file.txt", "not a directory"]),
    "out_is_a_directory": (lambda run, tmp: ((tmp / "dir.png").mkdir(), ["--out", tmp / "dir.png"])[1],
                           ["--out", "dir.png", "is a directory"]),
    "out_is_the_runs_trajectory": (lambda run, tmp: ["--out", run / "trajectory.png"],
                                   ["--out", "trajectory.png", "never overwrites"]),
    "animate_is_the_runs_timeseries": (lambda run, tmp: ["--animate", run / "timeseries.csv"],
                                       ["--animate", "timeseries.csv", "never overwrites"]),
    "out_is_the_runs_decisions": (lambda run, tmp: (_with_decisions(run), ["--out", run / "decisions.csv"])[1],
                                  ["--out", "decisions.csv", "never overwrites"]),
    "out_links_to_the_runs_trajectory": (lambda run, tmp: ((tmp / "link.png").symlink_to(run / "trajectory.png"),
                                                           ["--out", tmp / "link.png"])[1],
                                         ["--out", "link.png", "trajectory.png"]),
    "fps_zero": (lambda run, tmp: ["--animate", tmp / "a.gif", "--fps", "0"], ["--fps", "0"]),
    "fps_negative": (lambda run, tmp: ["--animate", tmp / "a.gif", "--fps", "-2"], ["--fps", "-2"]),
    "speed_zero": (lambda run, tmp: ["--animate", tmp / "a.gif", "--speed", "0"], ["--speed", "0"]),
    "speed_negative": (lambda run, tmp: ["--animate", tmp / "a.gif", "--speed", "-5"], ["--speed", "-5"]),
    "gif_with_too_many_frames": (lambda run, tmp: ["--animate", tmp / "a.gif", "--speed", "0.5"],
                                 ["--speed", "frames"]),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUT))
def test_bad_input_exits_2_with_one_line_and_writes_nothing(demo, tmp_path, case):
    prepare, words = BAD_INPUT[case]
    extra = prepare(demo, tmp_path)
    args = extra if extra and not str(extra[0]).startswith("--") else [demo, *extra]
    before = snapshot(tmp_path)
    proc = navgame("show", *args)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1, proc.stderr
    for word in words:
        assert word in proc.stderr, (word, proc.stderr)
    assert snapshot(tmp_path) == before


def test_an_unwritable_output_directory_exits_2(demo, tmp_path, monkeypatch, capsys):
    # as root every directory is writable for os.access, so the check is shown its answer
    locked = tmp_path / "locked"
    locked.mkdir()
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda path, mode, **kw: Path(path) != locked and real_access(path, mode, **kw))
    for option, name in (("--out", "x.png"), ("--animate", "x.gif")):
        before = snapshot(tmp_path)
        assert main(["show", str(demo), option, str(locked / name)]) == 2
        err = capsys.readouterr().err
        assert option in err and "not writable" in err and str(locked) in err
        assert snapshot(tmp_path) == before


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any directory")
def test_a_read_only_directory_exits_2(demo, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        proc = navgame("show", demo, "--out", locked / "x.png")
        assert proc.returncode == 2 and "not writable" in proc.stderr
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(0o755)
