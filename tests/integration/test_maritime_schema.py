"""maritime-schema: TrafficSituation -> scenario TOML -> run -> OutputSchema, and bad input."""
import json
import subprocess
import sys
import tomllib
import uuid
from pathlib import Path

import pytest
from maritime_schema.types.caga import OutputSchema
from pymap3d.vincenty import vdist, vreckon

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = tomllib.loads((ROOT / "scenarios" / "lisowski2023_table1.toml").read_text())
ORIGIN = (57.5, 7.5)                   # Skagerrak
N_TARGETS = 5


def navgame(*args):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


def navgame_here(capsys, *args) -> tuple[int, str]:
    """The CLI's ``main`` in this process (cheaper than a subprocess for the many bad-input cases)."""
    from navgame.orchestration.cli import main
    capsys.readouterr()
    code = main([str(a) for a in args])
    return code, capsys.readouterr().err


def ship(name, lat, lon, sog, cog, waypoints=None):
    data = {"static": {"id": str(uuid.uuid5(uuid.NAMESPACE_DNS, f"navgame.test/{name}")), "name": name,
                       "length": 150.0, "width": 25.0, "shipType": "Cargo"},
            "initial": {"position": {"latitude": lat, "longitude": lon}, "sog": sog, "cog": cog, "heading": cog}}
    if waypoints:
        data["waypoints"] = [{"position": {"latitude": a, "longitude": b}} for a, b in waypoints]
    return data


def situation() -> dict:
    """The first Table 1 targets around ORIGIN, as trafficgen would write them."""
    targets = []
    for k, t in enumerate(TABLE1["targets"][:N_TARGETS], start=1):
        lat, lon = vreckon(*ORIGIN, t["distance_nm"] * 1852.0, t["bearing_deg"])
        targets.append(ship(f"target {k}", float(lat), float(lon), t["speed_kn"], t["course_deg"]))
    return {"title": "Table 1 (first targets) in the Skagerrak", "startTime": "2024-05-01T12:00:00Z",
            "ownShip": ship("own", *ORIGIN, 12.0, 0.0), "targetShips": targets}


@pytest.fixture
def situation_file(tmp_path):
    path = tmp_path / "situation.json"
    path.write_text(json.dumps(situation(), indent=1))
    return path


def test_import_places_targets_by_geodesic_distance_and_bearing(situation_file, tmp_path):
    out = tmp_path / "imported.toml"
    proc = navgame("import", situation_file, "--out", out)
    assert proc.returncode == 0, proc.stderr
    data = tomllib.loads(out.read_text())
    assert data["own_ship"] == {"speed_kn": 12.0, "course_deg": 0.0}
    assert data["control"]["algorithm"] == "G" and data["control"]["strategy_set"] == "E"
    assert data["simulation"]["stop_time_s"] >= 1800.0
    for imported, original in zip(data["targets"], TABLE1["targets"][:N_TARGETS]):
        assert imported["distance_nm"] == pytest.approx(original["distance_nm"], abs=1e-8)   # 0.02 mm
        assert imported["bearing_deg"] == pytest.approx(original["bearing_deg"], abs=1e-8)
        assert imported["speed_kn"] == original["speed_kn"] and imported["course_deg"] == original["course_deg"]
    assert "57.5 N, 7.5 E" in out.read_text()                       # the origin, as a comment


def test_waypoints_after_the_first_leg_become_timed_course_orders(tmp_path):
    data = situation()
    start = vreckon(*ORIGIN, 5 * 1852.0, 90.0)
    turn = vreckon(*start, 2 * 1852.0, 180.0)
    end = vreckon(*turn, 3 * 1852.0, 270.0)
    data["targetShips"] = [ship("turning", float(start[0]), float(start[1]), 10.0, 180.0,
                                waypoints=[tuple(map(float, p)) for p in (start, turn, end)])]
    path = tmp_path / "turning.json"
    path.write_text(json.dumps(data))
    out = tmp_path / "turning.toml"
    assert navgame("import", path, "--out", out, "--stop-time-s", "900").returncode == 0
    target = tomllib.loads(out.read_text())["targets"][0]
    assert target["course_deg"] == 180.0 and len(target["manoeuvres"]) == 1
    order = target["manoeuvres"][0]
    assert order["time_s"] == pytest.approx(2 * 1852.0 / (10.0 * 1852 / 3600), abs=0.01)
    assert order["course_deg"] == pytest.approx(270.0, abs=0.1)


def test_round_trip_to_an_output_schema_that_maritime_schema_validates(situation_file, tmp_path):
    scenario = tmp_path / "imported.toml"
    assert navgame("import", situation_file, "--out", scenario, "--stop-time-s", "600").returncode == 0
    output = tmp_path / "output.json"
    proc = navgame("run", scenario, "--engine", "inprocess", "--out", tmp_path / "run", "--output-schema", output,
                   "--traffic-situation", situation_file)
    assert proc.returncode == 0, proc.stderr
    document = OutputSchema.model_validate_json(output.read_text())
    original = situation()
    first = document.simulation_data.time_series_data[0]
    assert first.time.isoformat() == "2024-05-01T12:00:00+00:00"
    assert str(first.own_ship.id) == original["ownShip"]["static"]["id"]
    assert (first.own_ship.position.latitude, first.own_ship.position.longitude) == pytest.approx(ORIGIN)
    for simulated, given in zip(first.target_ships, original["targetShips"]):
        position = given["initial"]["position"]
        gap, _ = vdist(position["latitude"], position["longitude"], simulated.position.latitude,
                       simulated.position.longitude)
        assert gap < 0.01                                           # positions round-trip to the cm
        assert str(simulated.id) == given["static"]["id"] and simulated.sog == given["initial"]["sog"]
    assert len(document.simulation_data.time_series_data) == 61       # every 10 s, 0 ... 600 s
    last = document.simulation_data.time_series_data[-1].own_ship
    moved, _ = vdist(*ORIGIN, last.position.latitude, last.position.longitude)
    sailed = 600 * 12 * 1852 / 3600                                   # 12 kn for 600 s, turning to avoid
    assert 0.8 * sailed < moved <= 1.001 * sailed
    caga = document.caga_data
    assert len(caga.time_series_data) == 10                           # one entry per decision
    detected = caga.time_series_data[-1].target_ships
    assert len(detected) == N_TARGETS and all(d.dcpa is not None and d.tcpa is not None for d in detected)
    assert {str(d.id) for d in detected} == {t["static"]["id"] for t in original["targetShips"]}
    assert caga.event_data and all(len(e.route) == 2 for e in caga.event_data)   # the course changed
    assert document.traffic_situation.title == original["title"]


def test_output_schema_without_a_traffic_situation_uses_a_stable_frame_and_ids(tmp_path):
    from navgame.orchestration.maritime_output import ID_NAMESPACE
    demo = ROOT / "scenarios" / "demo_two_ships.toml"
    output = tmp_path / "demo.json"
    proc = navgame("run", demo, "--engine", "inprocess", "--out", tmp_path / "run", "--output-schema", output)
    assert proc.returncode == 0, proc.stderr
    document = OutputSchema.model_validate_json(output.read_text())
    first = document.simulation_data.time_series_data[0]
    assert first.time == 0 and (first.own_ship.position.latitude, first.own_ship.position.longitude) == (0.0, 0.0)
    assert first.own_ship.id == uuid.uuid5(ID_NAMESPACE, "demo_two_ships/own")       # the same every run
    assert first.target_ships[0].id == uuid.uuid5(ID_NAMESPACE, "demo_two_ships/crossing")
    assert document.simulation_data.time_series_data[-1].time == 1200
    assert document.caga_data is None                                 # no controller in the demo


BAD_SITUATIONS = {
    "malformed_json": (lambda d: '{"ownShip": [1, 2', "not valid JSON: "),
    "not_an_object": (lambda d: "[1, 2, 3]", "Input should be a valid dictionary"),
    "negative_sog": (lambda d: _set(d, ["targetShips", 1, "initial", "sog"], -3), "targetShips[2].initial.sog"),
    "latitude_text": (lambda d: _set(d, ["ownShip", "initial", "position", "latitude"], "north"),
                      "ownShip.initial.position.latitude"),
    "no_own_ship": (lambda d: _drop(d, "ownShip"), "ownShip: Field required"),
    "no_targets": (lambda d: _set(d, ["targetShips"], []), "at least one target ship"),
    "no_initial": (lambda d: _drop(d["targetShips"][0], "initial"), "targetShips[1].initial: missing"),
    "too_fast": (lambda d: _set(d, ["targetShips", 2, "initial", "sog"], 75.0), "targets[3].speed_kn"),
}


def _set(data, path, value):
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return json.dumps(data)


def _drop(node, key):
    del node[key]
    return None


@pytest.mark.parametrize("case", sorted(BAD_SITUATIONS))
def test_bad_traffic_situations_exit_2_naming_file_and_problem_and_write_nothing(tmp_path, capsys, case):
    change, expected = BAD_SITUATIONS[case]
    data = situation()
    text = change(data)
    path = tmp_path / f"{case}.json"
    path.write_text(text if text is not None else json.dumps(data))
    out = tmp_path / "never.toml"
    code, stderr = navgame_here(capsys, "import", path, "--out", out)
    assert code == 2, stderr
    assert str(path) in stderr and expected in stderr and stderr.count("\n") == 1
    assert not out.exists()


def test_the_real_cli_reports_bad_json_in_one_line_without_traceback(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"ownShip": ')
    proc = navgame("import", path, "--out", tmp_path / "never.toml")
    assert proc.returncode == 2 and proc.stderr.startswith(f"navgame: error: {path}: not valid JSON")
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1
    assert not (tmp_path / "never.toml").exists()


def test_import_does_not_overwrite_and_names_a_missing_file(situation_file, tmp_path, capsys):
    out = tmp_path / "kept.toml"
    out.write_text("# mine\n")
    code, stderr = navgame_here(capsys, "import", situation_file, "--out", out)
    assert code == 2 and "--overwrite" in stderr and out.read_text() == "# mine\n"
    missing = tmp_path / "missing.json"
    code, stderr = navgame_here(capsys, "import", missing, "--out", tmp_path / "x.toml")
    assert code == 2 and f"{missing}: file not found" in stderr


def test_a_traffic_situation_of_another_scenario_is_refused_before_the_run(situation_file, tmp_path, capsys):
    demo = ROOT / "scenarios" / "demo_two_ships.toml"
    out, output = tmp_path / "run", tmp_path / "output.json"
    code, stderr = navgame_here(capsys, "run", demo, "--out", out, "--output-schema", output,
                                "--traffic-situation", situation_file)
    assert code == 2 and str(situation_file) in stderr and "target ships" in stderr
    assert not out.exists() and not output.exists()
    code, stderr = navgame_here(capsys, "run", demo, "--out", out, "--output-schema", tmp_path)
    assert code == 2 and "is a directory" in stderr and not out.exists()
    code, stderr = navgame_here(capsys, "run", demo, "--out", out, "--traffic-situation", situation_file)
    assert code == 2 and "needs --output-schema" in stderr and not out.exists()
