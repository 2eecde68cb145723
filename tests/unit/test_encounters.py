"""The encounter benchmark's situation catalogue (orchestration/encounters.py, trafficgen_catalogue.py)."""
import doctest
import itertools
import json
import math
import re

import pytest

from navgame.models.kinematics import cpa, position_from_range_bearing
from navgame.models.units import deg_to_rad, knots_to_mps, m_to_nm, nm_to_m
from navgame.orchestration.cli.main import main as cli_main
from navgame.orchestration.interop.maritime_schema import import_traffic_situation
from navgame.orchestration.scenario.model import load_scenario, scenario_from_dict
from navgame.orchestration.studies import encounters, trafficgen_catalogue
from navgame.orchestration.studies.encounters import (FAMILIES, SINGLE_FAMILIES, Situation, all_situations,
                                                      classify, reduced_set, standard_situations,
                                                      trafficgen_files, trafficgen_situations)

SAFE_NAME = re.compile(r"^[a-z0-9_]+$")


@pytest.fixture(scope="module")
def standard():
    return standard_situations()


@pytest.fixture(scope="module")
def generated():
    return trafficgen_situations()


def _state(target):
    north, east = position_from_range_bearing(nm_to_m(target["distance_nm"]), deg_to_rad(target["bearing_deg"]))
    return north, east, knots_to_mps(target["speed_kn"]), deg_to_rad(target["course_deg"])


def _own_cpas(data):
    """(DCPA nm, TCPA min) of each target from the initial state, everyone keeping course."""
    own = data["own_ship"]
    result = []
    for target in data["targets"]:
        d, t = cpa(0.0, 0.0, knots_to_mps(own["speed_kn"]), deg_to_rad(own["course_deg"]), *_state(target))
        result.append((float(m_to_nm(d)), float(t) / 60.0))
    return result


def test_doctests_run():
    assert doctest.testmod(encounters).failed == 0


def test_standard_situations_validate_as_scenarios(standard):
    assert 30 <= len(standard) <= 60
    for s in standard:
        assert isinstance(s, Situation)
        assert "control" not in s.data
        scenario = scenario_from_dict(s.data, s.name)
        assert scenario.simulation.step_s == 1.0
        assert 2400.0 <= scenario.simulation.stop_time_s <= 3600.0
        assert 12.0 <= scenario.own_ship.speed_kn <= 16.0
        assert not scenario.own_ship.manoeuvres
        assert s.source.startswith("generated: ")
        assert len(s.target_families) == len(scenario.targets)


def test_standard_situations_are_deterministic(standard):
    assert standard_situations() == standard


def test_names_are_unique_and_filesystem_safe(standard, generated):
    names = [s.name for s in standard + generated]
    assert len(names) == len(set(names))
    assert all(SAFE_NAME.match(name) for name in names)


def test_every_family_is_present(standard, generated):
    assert {s.family for s in standard + generated} == set(FAMILIES)
    for family in SINGLE_FAMILIES:
        assert sum(s.family == family for s in standard) >= 6
    multi = [s for s in standard if s.family == "multi-ship"]
    assert len(multi) >= 3
    assert all(3 <= len(s.data["targets"]) <= 6 for s in multi)
    assert all(len(set(s.target_families)) >= 2 or len(s.data["targets"]) >= 3 for s in multi)


def test_reduced_set_has_one_per_family(standard, generated):
    reduced = reduced_set()
    assert [s.family for s in reduced] == list(FAMILIES)
    assert reduced == reduced_set()
    known = {s.name: s for s in standard + generated}
    assert all(known[s.name] == s for s in reduced)


def test_standard_situations_are_a_real_collision_risk(standard):
    # Everyone keeping course: each target passes closer than 0.3 nm, 12-20 min from now.
    for s in standard:
        for dcpa, tcpa in _own_cpas(s.data):
            assert dcpa < 0.3, s.name
            assert 12.0 - 1e-3 <= tcpa <= 20.0 + 1e-3, s.name


def test_standard_families_follow_the_colreg_classification(standard):
    for s in standard:
        own = s.data["own_ship"]
        seen = [classify(own["course_deg"], t["course_deg"], t["bearing_deg"]) for t in s.data["targets"]]
        assert tuple(seen) == s.target_families, s.name
        if s.family != "multi-ship":
            assert s.target_families == (s.family,)


def test_classification_agrees_with_trafficgen(standard, generated):
    encounter = pytest.importorskip("trafficgen.encounter")
    names = {"overtaking-stand-on": "overtaken", "overtaking-give-way": "overtaking", "head-on": "head-on",
             "crossing-give-way": "crossing-give-way", "crossing-stand-on": "crossing-stand-on"}
    limits = (math.radians(67.5), math.radians(5.0), math.radians(5.0), [math.radians(112.5), math.radians(247.5)])
    for s in standard + generated[:60]:
        own = s.data["own_ship"]
        for t in s.data["targets"]:
            beta = math.radians((t["bearing_deg"] - own["course_deg"]) % 360.0)
            alpha = math.radians((t["bearing_deg"] + 180.0 - t["course_deg"] + 180.0) % 360.0 - 180.0)
            theirs = names.get(encounter.determine_colreg(alpha, beta, *limits).value)
            assert theirs == classify(own["course_deg"], t["course_deg"], t["bearing_deg"]), s.name


def test_multi_ship_targets_do_not_meet_each_other(standard):
    for s in (s for s in standard if s.family == "multi-ship"):
        for a, b in itertools.combinations(s.data["targets"], 2):
            d, _ = cpa(*_state(a), *_state(b))
            assert m_to_nm(float(d)) >= 0.2, s.name


def test_trafficgen_catalogue_imports_and_validates(generated):
    assert len(generated) >= 300
    assert len(generated) == len(trafficgen_files())
    requested = set()
    for s in generated:
        assert s.family == "trafficgen"
        assert s.name.startswith("tg_")
        assert "control" not in s.data
        scenario = scenario_from_dict(s.data, s.source)
        assert scenario.simulation.stop_time_s >= 1800.0
        assert len(s.target_families) == len(scenario.targets) >= 1
        requested.update(s.target_families)
        # the file name records what trafficgen was asked for
        kind = s.name[3:].rsplit("_", 1)[0].replace("_", "-")
        assert kind == "multi-ship" or s.target_families == (kind,)
    assert requested == set(SINGLE_FAMILIES)


def test_trafficgen_situations_are_what_was_requested(generated):
    # Measured property of the stored catalogue: trafficgen's meeting points lie within 0.25 nm,
    # and every target is of the encounter type it was asked for at the start.
    for s in generated:
        own = s.data["own_ship"]
        for target, family, (dcpa, tcpa) in zip(s.data["targets"], s.target_families, _own_cpas(s.data)):
            assert dcpa < 0.5 and tcpa > 0.0, s.name
            assert classify(own["course_deg"], target["course_deg"], target["bearing_deg"]) == family, s.name


def test_the_catalogue_stores_trafficgens_own_output():
    # the files are what trafficgen writes (schemaVersion 0.2.0: lat/lon, integer ids, the start
    # position, speed and course not in "initial"); what was asked for is in catalogue.json
    files = trafficgen_files()
    manifest = _stored_manifest()
    assert [r["file"] for r in manifest["situations"]] == [p.name for p in files]
    for path, record in zip(files, manifest["situations"]):
        data = json.loads(path.read_text())
        assert data["schemaVersion"] == manifest["schemaVersion"] == "0.2.0", path.name
        assert data["trafficgenVersion"] == manifest["trafficgenVersion"], path.name
        assert "generator" not in data
        ships = [data["ownShip"]] + data["targetShips"]
        assert all(isinstance(ship["static"]["id"], int) for ship in ships), path.name
        assert all(set(ship["initial"]) == {"heading", "navStatus"} for ship in ships), path.name
        assert all(set(w["position"]) == {"lat", "lon"} for ship in ships for w in ship["waypoints"])
        assert record["targetShipIds"] == [t["static"]["id"] for t in data["targetShips"]], path.name
        assert record["index"] == int(path.stem.rsplit("_", 1)[1])


def test_the_catalogue_files_validate_with_trafficgens_own_model():
    types = pytest.importorskip("trafficgen.types")
    for path in trafficgen_files()[:30]:
        situation = types.TrafficSituation.model_validate_json(path.read_text())
        assert situation.own_ship.waypoints and situation.target_ships


def test_the_catalogue_is_read_without_catalogue_json_too(tmp_path, generated):
    # the families come from catalogue.json; the situations themselves need only the files
    path = trafficgen_files()[0]
    (tmp_path / path.name).write_bytes(path.read_bytes())
    alone = trafficgen_situations(tmp_path)
    stored = generated[0]
    assert [s.data for s in alone] == [stored.data] and alone[0].target_families == ()


def test_navgame_import_reads_the_catalogue_files(tmp_path):
    for path in trafficgen_files()[:6]:
        scenario, out = import_traffic_situation(path, tmp_path / f"{path.stem}.toml")
        assert load_scenario(out) == scenario
        assert scenario.control is not None


def test_missing_catalogue_directory_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="no trafficgen catalogue"):
        trafficgen_situations(tmp_path / "nowhere")


def _stored_manifest():
    return json.loads((trafficgen_files()[0].parent / trafficgen_catalogue.MANIFEST).read_text())


@pytest.fixture(scope="module")
def trafficgen_as_stored():
    pytest.importorskip("trafficgen")
    manifest = _stored_manifest()
    if trafficgen_catalogue.trafficgen_version() != manifest["trafficgenVersion"]:
        pytest.skip(f"the catalogue was generated by trafficgen {manifest['trafficgenVersion']}")
    return manifest


def test_regenerating_with_the_seed_gives_identical_files(tmp_path, trafficgen_as_stored):
    # The whole catalogue takes a few seconds to regenerate.
    stored = trafficgen_files()[0].parent
    assert cli_main(["trafficgen-catalogue", "--out", str(tmp_path), "--seed", str(trafficgen_as_stored["seed"]),
                     "--count", str(trafficgen_as_stored["count"])]) == 0
    names = sorted(p.name for p in stored.glob("*.json"))
    assert sorted(p.name for p in tmp_path.glob("*.json")) == names
    for name in names:
        assert (tmp_path / name).read_bytes() == (stored / name).read_bytes(), name


def test_any_subset_regenerates_on_its_own(tmp_path, trafficgen_as_stored):
    stored = trafficgen_files()[0].parent
    seed, count = trafficgen_as_stored["seed"], trafficgen_as_stored["count"]
    written = trafficgen_catalogue.generate_catalogue(tmp_path, seed, count, indices=[count, 6, 1])
    assert [p.name for p in written] == [trafficgen_catalogue.file_name(i) for i in (1, 6, count)]
    for path in written:
        assert path.read_bytes() == (stored / path.name).read_bytes()
    other = trafficgen_catalogue.generate_situation(1, seed + 1)
    assert other.text != (stored / written[0].name).read_text()


def test_generation_leaves_the_callers_random_state_alone(trafficgen_as_stored):
    import random

    import numpy as np
    random.seed(7)
    np.random.seed(7)
    expected = (random.random(), np.random.random())
    random.seed(7)
    np.random.seed(7)
    trafficgen_catalogue.generate_situation(2, trafficgen_as_stored["seed"])
    assert (random.random(), np.random.random()) == expected


def test_all_situations_is_standard_then_trafficgen(standard, generated):
    assert all_situations() == standard + generated
