"""TargetBehaviour.fmu built with pythonfmu, driven through fmpy, and wired into whole systems."""
import math
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from navgame.models.behaviour import BehaviourParameters, ShipKinematics, TargetBehaviour
from navgame.models.units import knots_to_mps, nm_to_m
from navgame.orchestration.runs.run import RunOptions, simulate
from navgame.orchestration.scenario.model import scenario_from_dict
from navgame.orchestration.scenario.wiring import BEHAVIOUR_MODEL, system_from_scenario

V = knots_to_mps(12.0)


@pytest.fixture(scope="module")
def fmu(fmu_dir):
    path = fmu_dir / "TargetBehaviour.fmu"
    unzip = extract(str(path))
    yield path, unzip, read_model_description(str(path), validate=True)
    shutil.rmtree(unzip, ignore_errors=True)


def test_fmpy_validation_finds_no_problems_and_units_are_declared(fmu):
    path, _, md = fmu
    assert validate_fmu(str(path)) == []
    names = {v.name: v for v in md.modelVariables}
    assert names["course_order"].causality == "output" and names["course_order"].unit == "rad"
    assert names["behaviour"].type == "Integer" and names["behaviour"].causality == "parameter"
    assert names["encounter"].type == "Integer" and names["encounter"].variability == "discrete"
    assert names["own.speed"].unit == "m/s" and names["assessment_range"].unit == "m"


def test_adversarial_orders_through_fmpy_equal_the_model(fmu):
    _, unzip, md = fmu
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier="TargetBehaviour",
                      instanceName="target_1_behaviour")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setInteger([vr["behaviour"]], [2])
    slave.setReal([vr["reference_course"]], [math.pi])
    slave.exitInitializationMode()
    model = TargetBehaviour(BehaviourParameters(behaviour="adversarial", reference_course=math.pi))
    orders = []
    for step in range(300):
        own_course = 0.0 if step < 100 else math.radians(40.0)
        inputs = {"own.north": 10.0 * step, "own.east": 0.0, "own.course": own_course, "own.speed": V,
                  "ship.north": nm_to_m(6.0) - 5.0 * step, "ship.east": 800.0, "ship.course": math.pi,
                  "ship.speed": V}
        slave.setReal([vr[k] for k in inputs], list(inputs.values()))
        slave.doStep(float(step), 1.0)
        expected = model.update(float(step), ShipKinematics(*list(inputs.values())[4:]),
                                ShipKinematics(*list(inputs.values())[:4]))
        got = slave.getReal([vr["course_order"]])[0]
        assert got == expected
        orders.append(got)
    assert len(set(orders)) > 1               # it reacted to the own ship's turn
    slave.terminate()
    slave.freeInstance()


SCENARIO = {
    "title": "behaviours", "simulation": {"stop_time_s": 900.0, "seed": 4},
    "own_ship": {"speed_kn": 12.0, "course_deg": 0.0},
    "targets": [
        {"speed_kn": 12.0, "course_deg": 180.0, "distance_nm": 6.0, "bearing_deg": 3.0},
        {"speed_kn": 10.0, "course_deg": 270.0, "distance_nm": 5.0, "bearing_deg": 45.0,
         "behaviour": "colregs"},
        {"speed_kn": 8.0, "course_deg": 90.0, "distance_nm": 4.0, "bearing_deg": 300.0,
         "behaviour": "random"},
    ],
    "control": {"algorithm": "G", "strategy_set": "D"},
    "behaviour": {"kind": "adversarial", "random_mean_interval_s": 120.0},
}


def test_the_system_has_one_behaviour_component_per_target_driving_its_course_order():
    system = system_from_scenario(scenario_from_dict(SCENARIO), capacity=20)
    behaviours = [c for c in system.components if c.model == BEHAVIOUR_MODEL]
    assert [c.name for c in behaviours] == ["target_1_behaviour", "target_2_behaviour", "target_3_behaviour"]
    assert [c.start_values["behaviour"] for c in behaviours] == [2, 1, 3]
    assert behaviours[0].start_values["max_alteration"] == pytest.approx(math.radians(30.0))  # set D
    driven = {(c.source, c.target) for c in system.connections if c.target_variable == "course_order"}
    assert {("target_1_behaviour", "target_1"), ("target_2_behaviour", "target_2"),
            ("target_3_behaviour", "target_3"), ("controller", "own")} <= driven
    seeds = [c.start_values["seed"] for c in behaviours]
    assert len(set(seeds)) == 3


def test_without_a_behaviour_no_component_is_added():
    data = {**SCENARIO, "targets": [{k: v for k, v in t.items() if k != "behaviour"} for t in SCENARIO["targets"]]}
    data.pop("behaviour")
    system = system_from_scenario(scenario_from_dict(data), capacity=20)
    assert BEHAVIOUR_MODEL not in system.models()


def test_fmu_and_inprocess_engines_agree_with_behaviours(fmu_dir):
    scenario = scenario_from_dict(SCENARIO)
    fmu_run, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    inproc, _ = simulate(scenario, RunOptions(engine="inprocess", progress=False))
    assert fmu_run.complete and inproc.complete, (fmu_run.error, inproc.error)
    np.testing.assert_array_equal(fmu_run.values[:fmu_run.rows], inproc.values[:inproc.rows])
    alterations = fmu_run.column("target_1_behaviour.course_alteration")
    assert np.any(alterations != 0.0)            # the adversarial target did manoeuvre
    assert fmu_run.column("target_3_behaviour.decision_count")[-1] >= 2
    # the target ship followed its behaviour's order
    order = fmu_run.column("target_1_behaviour.course_order")[-1]
    course = fmu_run.column("target_1.course")[-1]
    assert abs(math.remainder(order - course, 2 * math.pi)) < math.radians(10.0)


def test_a_target_with_manoeuvres_and_a_behaviour_is_refused():
    from navgame.orchestration.errors import ScenarioError
    data = {**SCENARIO, "targets": [{**SCENARIO["targets"][0],
                                     "manoeuvres": [{"time_s": 60.0, "course_deg": 90.0}]}]}
    with pytest.raises(ScenarioError, match=r"targets\[1\]\.manoeuvres cannot be combined"):
        scenario_from_dict(data)
