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
    from navgame.orchestration.cli.main import main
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
    from navgame.orchestration.interop.output_schema import ID_NAMESPACE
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


# --- trafficgen's own output layout (schemaVersion 0.2.0) ----------------------------------------

def tg_ship(ship_id, name, lat, lon, sog, heading, length=150.0, width=25.0):
    """A ship as trafficgen 0.9.1's writer puts it: start only in the waypoints and the heading."""
    end = vreckon(lat, lon, sog * 1852.0 / 2, heading)          # half an hour on
    leg = {"sog": sog}
    return {"initial": {"heading": heading, "navStatus": "Under way using engine"},
            "waypoints": [{"position": {"lon": lon, "lat": lat}, "leg": dict(leg)},
                          {"position": {"lon": float(end[1]), "lat": float(end[0])}, "leg": dict(leg)}],
            "static": {"id": ship_id, "name": name,
                       "dimensions": {"length": length, "width": width, "a": length / 2, "b": length / 2,
                                      "c": width / 2, "d": width / 2}, "shipType": "Cargo"}}


def trafficgen_layout() -> dict:
    """The first Table 1 targets around ORIGIN, in the layout trafficgen itself writes."""
    targets = []
    for k, t in enumerate(TABLE1["targets"][:N_TARGETS], start=1):
        lat, lon = vreckon(*ORIGIN, t["distance_nm"] * 1852.0, t["bearing_deg"])
        targets.append(tg_ship(1 + k, f"target_ship_{k}", float(lat), float(lon), t["speed_kn"], t["course_deg"]))
    return {"trafficgenVersion": "0.9.1", "schemaVersion": "0.2.0", "title": "Table 1 (first targets), trafficgen",
            "description": "hand-written in trafficgen's layout", "ownShip": tg_ship(1, "own_ship", *ORIGIN, 12.0, 0.0),
            "targetShips": targets}


def _shape(node):
    """The keys of a JSON document (list items merged), to compare layouts."""
    if isinstance(node, dict):
        return {key: _shape(value) for key, value in node.items()}
    if isinstance(node, list):
        merged = {}
        for item in node:
            shape = _shape(item)
            merged.update(shape if isinstance(shape, dict) else {"": shape})
        return [merged]
    return type(node).__name__ if not isinstance(node, (int, float)) or isinstance(node, bool) else "number"


def _trafficgen_inputs(folder: Path) -> list[str]:
    """Input files for ``trafficgen gen-situation``: a head-on and a crossing around ORIGIN."""
    (folder / "targets").mkdir(parents=True)
    situation = {"title": "trafficgen CLI test", "description": "head-on and crossing give-way",
                 "ownShip": {"initial": {"position": {"lat": ORIGIN[0], "lon": ORIGIN[1]}, "sog": 12.0,
                                         "cog": 30.0, "heading": 30.0, "navStatus": "Under way using engine"}},
                 "encounters": [{"desiredEncounterType": "head-on", "vectorTime": [12.0, 16.0]},
                                {"desiredEncounterType": "crossing-give-way", "vectorTime": [14.0, 18.0]}]}
    own = {"id": 1, "name": "own_ship", "dimensions": {"length": 160.0, "width": 25.0}, "sogMax": 18.0,
           "shipType": "Cargo"}
    target = {"name": "cargo", "dimensions": {"length": 180.0, "width": 30.0}, "sogMax": 20.0, "shipType": "Cargo"}
    from navgame.orchestration.studies.trafficgen_catalogue import encounter_settings
    files = {"situation.json": situation, "own_ship.json": own, "targets/cargo.json": target,
             "settings.json": encounter_settings()}
    for name, data in files.items():
        (folder / name).write_text(json.dumps(data, indent=1))
    return ["-s", folder / "situation.json", "-os", folder / "own_ship.json", "-t", folder / "targets",
            "-c", folder / "settings.json"]


@pytest.fixture(scope="module")
def trafficgen_cli_file(tmp_path_factory):
    """A situation written by trafficgen's own command line (``trafficgen gen-situation -o``)."""
    pytest.importorskip("trafficgen")
    folder = tmp_path_factory.mktemp("trafficgen")
    # the `trafficgen` console script is `trafficgen.cli:main`; Python's random seeded first so
    # that the draw (trafficgen has no seed option) is the same every run
    script = "import random, sys; random.seed(11); from trafficgen.cli import main; sys.exit(main())"
    proc = subprocess.run([sys.executable, "-c", script, "gen-situation", *map(str, _trafficgen_inputs(folder)),
                           "-o", str(folder / "out")], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    (path,) = sorted((folder / "out").glob("*.json"))
    return path


def test_trafficgens_cli_output_imports_and_runs(trafficgen_cli_file, tmp_path):
    raw = json.loads(trafficgen_cli_file.read_text())
    # it is trafficgen's layout, the one maritime-schema 0.0.7 refuses ...
    assert raw["schemaVersion"] == "0.2.0" and len(raw["targetShips"]) == 2
    assert isinstance(raw["ownShip"]["static"]["id"], int) and "position" not in raw["ownShip"]["initial"]
    assert _shape(raw) == _shape(trafficgen_layout())          # ... and the one the other tests write by hand
    scenario = tmp_path / "imported.toml"
    proc = navgame("import", trafficgen_cli_file, "--out", scenario, "--stop-time-s", "120")
    assert proc.returncode == 0, proc.stderr
    data = tomllib.loads(scenario.read_text())
    own = raw["ownShip"]
    start = own["waypoints"][0]["position"]
    assert data["own_ship"] == {"speed_kn": own["waypoints"][0]["leg"]["sog"], "course_deg": own["initial"]["heading"]}
    assert (start["lat"], start["lon"]) == ORIGIN
    for imported, ship in zip(data["targets"], raw["targetShips"]):
        position = ship["waypoints"][0]["position"]
        distance, bearing = vdist(*ORIGIN, position["lat"], position["lon"])
        assert imported["distance_nm"] == pytest.approx(float(distance) / 1852.0, abs=1e-9)
        assert imported["bearing_deg"] == pytest.approx(float(bearing), abs=1e-9)
        assert imported["speed_kn"] == ship["waypoints"][0]["leg"]["sog"]
        assert imported["course_deg"] == ship["initial"]["heading"]
        assert "manoeuvres" not in imported                     # a straight route: no course orders
    assert data["simulation"]["stop_time_s"] == 120.0
    text = scenario.read_text()
    assert "trafficgen TrafficSituation" in text and "'target_ship_1', id 2" in text
    output = tmp_path / "output.json"
    proc = navgame("run", scenario, "--engine", "inprocess", "--out", tmp_path / "run", "--output-schema", output,
                   "--traffic-situation", trafficgen_cli_file)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["complete"] is True
    document = OutputSchema.model_validate_json(output.read_text())
    first = document.simulation_data.time_series_data[0]
    assert first.own_ship.id == uuid.UUID(int=1)                # trafficgen's id 1
    assert [t.id for t in first.target_ships] == [uuid.UUID(int=2), uuid.UUID(int=3)]
    assert document.simulation_data.time_series_data[-1].time == 120


def test_a_hand_written_trafficgen_layout_matches_trafficgens_model():
    types = pytest.importorskip("trafficgen.types")
    situation = types.TrafficSituation.model_validate(trafficgen_layout())
    assert situation.own_ship.static.id == 1 and len(situation.target_ships) == N_TARGETS


def test_trafficgen_layout_gives_the_same_scenario_as_maritime_schema(tmp_path):
    tg, ms = tmp_path / "tg.json", tmp_path / "ms.json"
    tg.write_text(json.dumps(trafficgen_layout(), indent=4))
    ms.write_text(json.dumps(situation()))
    for source in (tg, ms):
        assert navgame("import", source, "--out", source.with_suffix(".toml")).returncode == 0
    a, b = (tomllib.loads(p.with_suffix(".toml").read_text()) for p in (tg, ms))
    assert a["own_ship"] == b["own_ship"] and a["control"] == b["control"]
    for x, y in zip(a["targets"], b["targets"], strict=True):
        assert x == pytest.approx(y, abs=1e-9)
    assert a["simulation"] == b["simulation"]


def test_trafficgen_layout_imports_without_trafficgen_installed(tmp_path, capsys, monkeypatch):
    path = tmp_path / "tg.json"
    path.write_text(json.dumps(trafficgen_layout()))
    with_it, without = tmp_path / "with.toml", tmp_path / "without.toml"
    assert navgame_here(capsys, "import", path, "--out", with_it)[0] == 0
    for name in [n for n in sys.modules if n == "trafficgen" or n.startswith("trafficgen.")] + ["trafficgen"]:
        monkeypatch.setitem(sys.modules, name, None)            # `import trafficgen...` raises ImportError
    code, stderr = navgame_here(capsys, "import", path, "--out", without)
    assert code == 0, stderr
    assert without.read_text() == with_it.read_text()
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(trafficgen_layout()).replace('"id": 3,', '"id": "three",'))
    code, stderr = navgame_here(capsys, "import", bad, "--out", tmp_path / "never.toml")
    assert code == 2 and f"{bad}: " in stderr and "targetShips[2].static.id" in stderr


def test_trafficgen_route_turns_become_timed_course_orders(tmp_path):
    data = trafficgen_layout()
    start = vreckon(*ORIGIN, 5 * 1852.0, 90.0)
    turn = vreckon(*start, 2 * 1852.0, 180.0)
    end = vreckon(*turn, 3 * 1852.0, 270.0)
    target = tg_ship(2, "turning", float(start[0]), float(start[1]), 10.0, 180.0)
    target["waypoints"] = [{"position": {"lon": float(p[1]), "lat": float(p[0])}, "leg": {"sog": 10.0}}
                           for p in (start, turn, end)]
    data["targetShips"] = [target]
    path = tmp_path / "turning.json"
    path.write_text(json.dumps(data))
    out = tmp_path / "turning.toml"
    assert navgame("import", path, "--out", out, "--stop-time-s", "900").returncode == 0
    imported = tomllib.loads(out.read_text())["targets"][0]
    assert imported["course_deg"] == 180.0 and len(imported["manoeuvres"]) == 1
    assert imported["manoeuvres"][0]["time_s"] == pytest.approx(2 * 1852.0 / (10.0 * 1852 / 3600), abs=0.01)
    assert imported["manoeuvres"][0]["course_deg"] == pytest.approx(270.0, abs=0.1)


def _tg_target(data, k=1):
    return data["targetShips"][k - 1]


BAD_TRAFFICGEN = {
    "no_own_ship": (lambda d: _drop(d, "ownShip"), "ownShip: Field required"),
    "latitude_text": (lambda d: _set(d, ["ownShip", "waypoints", 0, "position", "lat"], "north"),
                      "ownShip.waypoints[1].position.lat: Input should be a valid number"),
    "latitude_numeric_text": (lambda d: _set(d, ["targetShips", 1, "waypoints", 0, "position", "lat"], "57.6"),
                              "targetShips[2].waypoints[1].position.lat: Input should be a valid number"),
    "latitude_out_of_range": (lambda d: _set(d, ["targetShips", 0, "waypoints", 1, "position", "lat"], 91.0),
                              "targetShips[1].waypoints[2].position.lat"),
    "longitude_missing": (lambda d: _drop(_tg_target(d, 3)["waypoints"][0]["position"], "lon"),
                          "targetShips[3].waypoints[1].position.lon: Field required"),
    "latitude_longitude_keys": (lambda d: _set(d, ["ownShip", "waypoints", 0, "position"],
                                               {"latitude": 57.5, "longitude": 7.5}),
                                "ownShip.waypoints[1].position.lat: Field required"),
    "uuid_id": (lambda d: _set(d, ["targetShips", 0, "static", "id"], str(uuid.uuid4())),
                "targetShips[1].static.id: Input should be a valid integer"),
    "float_id": (lambda d: _set(d, ["targetShips", 0, "static", "id"], 2.5), "targetShips[1].static.id"),
    "boolean_id": (lambda d: _set(d, ["ownShip", "static", "id"], True), "ownShip.static.id"),
    "negative_id": (lambda d: _set(d, ["ownShip", "static", "id"], -1), "ownShip.static.id"),
    "no_static": (lambda d: _drop(_tg_target(d, 2), "static"), "targetShips[2].static: Field required"),
    "negative_leg_sog": (lambda d: _set(d, ["targetShips", 1, "waypoints", 0, "leg", "sog"], -3.0),
                         "targetShips[2].waypoints[1].leg.sog"),
    "no_leg_sog": (lambda d: _drop(_tg_target(d)["waypoints"][0], "leg"),
                   "targetShips[1].waypoints[1].leg.sog: missing"),
    "no_waypoints": (lambda d: _drop(_tg_target(d), "waypoints"), "targetShips[1].waypoints: missing"),
    "no_course": (lambda d: _drop(_tg_target(d)["initial"], "heading") or _tg_target(d)["waypoints"].pop(),
                  "targetShips[1].initial.heading: missing"),
    "heading_out_of_range": (lambda d: _set(d, ["targetShips", 2, "initial", "heading"], 400.0),
                             "targetShips[3].initial.heading"),
    "no_targets": (lambda d: _set(d, ["targetShips"], []), "targetShips: at least one target ship"),
    "unknown_schema_version": (lambda d: _set(d, ["schemaVersion"], "9.9.9"), "schemaVersion: '9.9.9'"),
    "no_schema_version": (lambda d: _drop(d, "schemaVersion"), "schemaVersion: Field required"),
    "no_trafficgen_version": (lambda d: _drop(d, "trafficgenVersion"), "trafficgenVersion: Field required"),
    "too_fast": (lambda d: _set(d, ["targetShips", 2, "waypoints", 0, "leg", "sog"], 75.0), "targets[3].speed_kn"),
}


@pytest.mark.parametrize("case", sorted(BAD_TRAFFICGEN))
def test_bad_trafficgen_layout_files_exit_2_naming_file_and_key_and_write_nothing(tmp_path, capsys, case):
    change, expected = BAD_TRAFFICGEN[case]
    data = trafficgen_layout()
    text = change(data)
    path = tmp_path / f"{case}.json"
    path.write_text(text if isinstance(text, str) else json.dumps(data))
    out = tmp_path / "never.toml"
    code, stderr = navgame_here(capsys, "import", path, "--out", out)
    assert code == 2, stderr
    assert f"{path}: " in stderr and expected in stderr and stderr.count("\n") == 1, stderr
    assert not out.exists()
