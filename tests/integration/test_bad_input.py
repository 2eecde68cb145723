"""Catalogue of bad inputs through the real CLI (issue 9): each exits with status 2, prints one
clear message naming the file, key or value and the rule, no traceback, and writes nothing."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEMO_TEXT = (ROOT / "scenarios" / "demo_two_ships.toml").read_text()
TABLE1_TEXT = (ROOT / "scenarios" / "lisowski2023_table1.toml").read_text()


def navgame(*args):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def edit(old, new, text=DEMO_TEXT):
    assert old in text, old
    return text.replace(old, new, 1)


EXTRA_TARGET = "\n[[targets]]\nspeed_kn = 5\ncourse_deg = 90\ndistance_nm = 4.0\nbearing_deg = 45\n"

# name: (scenario text, words the message must contain)
SCENARIO_CASES = {
    "toml_syntax": (edit("[simulation]", "[simulation"), ["TOML syntax error"]),
    "string_for_number": (edit("speed_kn = 10", 'speed_kn = "10"'), ["targets[1].speed_kn", "valid number"]),
    "bool_for_number": (edit("speed_kn = 10", "speed_kn = true"), ["targets[1].speed_kn"]),
    "negative_speed": (edit("speed_kn = 12", "speed_kn = -12"), ["own_ship.speed_kn", "greater than or equal to 0"]),
    "bearing_400": (edit("bearing_deg = 45", "bearing_deg = 400"), ["targets[1].bearing_deg", "360"]),
    "negative_course": (edit("course_deg = 270", "course_deg = -10"), ["targets[1].course_deg"]),
    "string_bearing": (edit("bearing_deg = 45", 'bearing_deg = "45"'), ["targets[1].bearing_deg"]),
    "unknown_top_key": ("colour = 'red'\n" + DEMO_TEXT, ["colour", "unknown key"]),
    "unknown_nested_key": (edit("seed = 1", "seed = 1\nsead = 2"), ["simulation.sead", "unknown key"]),
    "missing_key": (edit("distance_nm = 4.0\n", ""), ["targets[1].distance_nm", "missing"]),
    "missing_table": (DEMO_TEXT.replace("[simulation]\nstop_time_s = 1200\nstep_s = 1\nseed = 1\n", ""),
                      ["simulation", "missing"]),
    "empty_target_list": ("targets = []\n" + DEMO_TEXT.split("[[targets]]")[0], ["targets", "at least 1"]),
    "same_position": (DEMO_TEXT + EXTRA_TARGET, ["targets[1] and targets[2]", "same position"]),
    # two targets of one name were run as one component: the other one vanished from the results
    "duplicate_target_name": (DEMO_TEXT + EXTRA_TARGET.replace("distance_nm = 4.0", "distance_nm = 6.0")
                              + 'name = "crossing"\n', ["targets[2]", "'crossing'", "unique"]),
    "default_name_taken": (edit('name = "crossing"', 'name = "target_2"') + EXTRA_TARGET.replace(
        "distance_nm = 4.0", "distance_nm = 6.0"), ["targets[2]", "'target_2'", "unique"]),
    "reserved_target_name": (edit('name = "crossing"', 'name = "tracker"'), ["targets[1].name", "'tracker'", "taken"]),
    "behaviour_suffix_name": (edit('name = "crossing"', 'name = "a_behaviour"'), ["targets[1].name", "taken"]),
    "zero_distance": (edit("distance_nm = 4.0", "distance_nm = 0"), ["targets[1].distance_nm"]),
    "nan_string": (edit("distance_nm = 4.0", 'distance_nm = "nan"'), ["targets[1].distance_nm"]),
    "nan_literal": (edit("distance_nm = 4.0", "distance_nm = nan"), ["targets[1].distance_nm", "finite"]),
    "inf_literal": (edit("speed_kn = 10", "speed_kn = inf"), ["targets[1].speed_kn", "finite"]),
    "step_not_multiple": (edit("step_s = 1", "step_s = 0.25"), ["simulation", "multiple"]),
    "zero_stop_time": (edit("stop_time_s = 1200", "stop_time_s = 0"), ["simulation.stop_time_s"]),
    "negative_manoeuvre_time": (edit("time_s = 60", "time_s = -5"), ["own_ship.manoeuvres[1].time_s"]),
    "huge_seed": (edit("seed = 1", "seed = 99999999999999999999"), ["simulation.seed"]),
    # an FMI Integer is 32-bit signed: 2^31 would wrap to a negative seed inside the FMUs
    "seed_beyond_fmi_integer": (edit("seed = 1", "seed = 2147483648"), ["simulation.seed", "2147483648"]),
    "empty_file": ("", ["title", "missing"]),
    "unknown_algorithm": (edit("algorithm = \"G\"", "algorithm = \"X\"", TABLE1_TEXT), ["control.algorithm"]),
    "unknown_strategy_set": (edit('strategy_set = "E"', 'strategy_set = "F"', TABLE1_TEXT), ["control.strategy_set"]),
    "set_and_custom": (edit('strategy_set = "E"', 'strategy_set = "E"\nown_max_deg = 40', TABLE1_TEXT),
                       ["control", "not both"]),
    "safe_distance_zero": (edit("safe_distance_nm = 1.0", "safe_distance_nm = 0", TABLE1_TEXT),
                           ["control.safe_distance_nm", "greater than 0"]),
    "weights_all_zero": (edit("weights = { distance = 0.4, time = 0.4, range = 0.5 }",
                              "weights = { distance = 0, time = 0, range = 0 }", TABLE1_TEXT),
                         ["control.weights", "> 0"]),
    "too_many_strategies": (edit('strategy_set = "E"', 'own_max_deg = 60\nown_step_deg = 0.25\n'
                                 'target_max_deg = 30\ntarget_step_deg = 30', TABLE1_TEXT),
                            ["control", "at most 180 steps"]),
    "scan_period_too_short": (TABLE1_TEXT.replace("[[targets]]", "[sensors]\nscan_period_s = 0.05\n\n[[targets]]", 1),
                              ["sensors.scan_period_s"]),
    "manoeuvres_with_control": (edit('name = "own"', 'name = "own"\nmanoeuvres = [{ time_s = 5, course_deg = 9 }]',
                                     TABLE1_TEXT), ["own_ship.manoeuvres", "[control]"]),
}


@pytest.mark.parametrize("case", sorted(SCENARIO_CASES))
def test_bad_scenario_is_refused_cleanly(tmp_path, case):
    text, words = SCENARIO_CASES[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    out = tmp_path / "out"
    proc = navgame("run", path, "--out", out, "--engine", "inprocess")
    _assert_refused(proc, [str(path), *words])
    assert not out.exists()


def _assert_refused(proc, words):
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])


def test_non_utf8_bytes(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(DEMO_TEXT.replace("crossing", "cr\xf6ssing").encode("latin-1"))
    proc = navgame("run", path, "--out", tmp_path / "out")
    _assert_refused(proc, [str(path), "not UTF-8"])
    assert not (tmp_path / "out").exists()


def test_missing_file_and_directory_as_file(tmp_path):
    _assert_refused(navgame("run", tmp_path / "nope.toml", "--out", tmp_path / "o"), ["nope.toml", "not found"])
    _assert_refused(navgame("run", tmp_path, "--out", tmp_path / "o"), [str(tmp_path), "is a directory"])
    assert not (tmp_path / "o").exists()


def _demo_file(tmp_path):
    path = tmp_path / "demo.toml"
    path.write_text(DEMO_TEXT)
    return path


def test_out_that_cannot_be_created(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("user data")
    _assert_refused(navgame("run", _demo_file(tmp_path), "--out", blocker / "sub"), ["--out", "not writable"])
    _assert_refused(navgame("run", _demo_file(tmp_path), "--out", blocker), ["--out", "not a directory"])
    assert blocker.read_text() == "user data"


def test_out_holding_results_is_not_overwritten(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("{\"mine\": true}")
    _assert_refused(navgame("run", _demo_file(tmp_path), "--out", out), ["already holds results"])
    assert (out / "summary.json").read_text() == "{\"mine\": true}"


def test_more_targets_than_capacity(tmp_path):
    out = tmp_path / "out"
    _assert_refused(navgame("run", ROOT / "scenarios" / "lisowski2023_table1.toml", "--out", out,
                            "--max-targets", "4", "--engine", "inprocess"),
                    ["14 targets exceed the FMU capacity of 4"])
    assert not out.exists()


def test_bad_cli_values(tmp_path):
    _assert_refused(navgame("run", _demo_file(tmp_path), "--seed", "-3", "--out", tmp_path / "o"), ["--seed"])
    proc = navgame("run", _demo_file(tmp_path), "--max-targets", "0")
    assert proc.returncode == 2 and "--max-targets" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize("damage", ["truncated", "foreign"])
def test_broken_fmu_in_fmu_dir(tmp_path, fmu_dir, damage):
    fmus = tmp_path / "fmus"
    shutil.copytree(fmu_dir, fmus)
    victim = fmus / "ShipDynamics.fmu"
    if damage == "truncated":
        victim.write_bytes(victim.read_bytes()[:5000])
    else:
        import zipfile
        victim.unlink()
        with zipfile.ZipFile(victim, "w") as z:
            z.writestr("hello.txt", "not an FMU")
    out = tmp_path / "out"
    proc = navgame("run", _demo_file(tmp_path), "--fmu-dir", fmus, "--out", out)
    _assert_refused(proc, [str(victim), "not a usable FMU"])
    assert not out.exists()


# ``navgame run --set COMPONENT.VARIABLE=VALUE``: name: (assignment, words the message must contain)
SET_CASES = {
    "set_no_equals": ("own.speed", ["--set 'own.speed'", "COMPONENT.VARIABLE=VALUE"]),
    "set_no_component": ("speed=3", ["--set 'speed=3'", "COMPONENT.VARIABLE=VALUE"]),
    "set_unknown_component": ("ghost.speed=3", ["--set 'ghost.speed=3'", "unknown component 'ghost'",
                                                "own, crossing, tracker"]),
    "set_unknown_variable": ("own.sped=3", ["--set 'own.sped=3'", "'own' (ShipDynamics)",
                                            "no variable 'sped'"]),
    "set_unknown_slot": ("tracker.target[99].present=1", ["no variable 'target[99].present'"]),
    "set_output": ("own.north=5", ["--set 'own.north=5'", "not a parameter", "output"]),
    "set_input": ("own.course_order=1", ["'own.course_order'", "not a parameter", "input"]),
    "set_not_a_number": ("own.speed=fast", ["--set 'own.speed=fast'", "value 'fast'", "not a number"]),
    "set_empty_value": ("own.speed=", ["--set 'own.speed='", "value ''", "not a number"]),
    "set_nan": ("own.speed=nan", ["--set 'own.speed=nan'", "not finite"]),
    "set_inf": ("crossing.initial_north=-inf", ["--set 'crossing.initial_north=-inf'", "not finite"]),
    "set_integer_fraction": ("tracker.seed=1.5", ["--set 'tracker.seed=1.5'", "whole number", "Integer"]),
    "set_integer_overflow": ("tracker.seed=1e12", ["--set 'tracker.seed=1e12'", "32-bit"]),
}


@pytest.mark.parametrize("case", sorted(SET_CASES))
def test_bad_set_is_refused_cleanly(tmp_path, fmu_dir, case):
    assignment, words = SET_CASES[case]
    out = tmp_path / "out"
    proc = navgame("run", _demo_file(tmp_path), "--fmu-dir", fmu_dir, "--out", out, "--set", assignment)
    _assert_refused(proc, words)
    assert not out.exists()


@pytest.mark.parametrize("assignment", ["own.sped=3", "own.north=5", "tracker.seed=x"])
def test_bad_set_is_refused_alike_by_every_engine(tmp_path, fmu_dir, assignment):
    """The check reads the variables the slave classes declare (those of the FMUs' model
    descriptions), before any engine starts: the same message whatever the engine."""
    messages = set()
    for engine in ("fmu", "inprocess", "libcosim"):
        out = tmp_path / engine
        proc = navgame("run", _demo_file(tmp_path), "--engine", engine, "--fmu-dir", fmu_dir,
                       "--out", out, "--set", "own.speed=5", "--set", assignment)
        _assert_refused(proc, [f"--set '{assignment}'"])
        assert not out.exists()
        messages.add(proc.stderr)
    assert len(messages) == 1, messages
