"""TargetBehaviour slave class instantiated directly (no FMI transport)."""
import math

import pytest

from navgame.fmus.target_behaviour_slave import TargetBehaviourSlave
from navgame.models.behaviour import BehaviourParameters, ShipKinematics, TargetBehaviour
from navgame.models.units import knots_to_mps, nm_to_m

V = knots_to_mps(12.0)
OWN = {"own.north": 0.0, "own.east": 0.0, "own.course": 0.0, "own.speed": V}
SHIP = {"ship.north": nm_to_m(6.0), "ship.east": 1500.0, "ship.course": math.pi, "ship.speed": V}


def _slave(**values):
    slave = TargetBehaviourSlave(instance_name="target_1_behaviour")
    vrs = {v.name: vr for vr, v in slave.vars.items()}
    kinds = {v.name: type(v).__name__ for v in slave.vars.values()}
    for name, value in values.items():
        setter = slave.set_integer if kinds[name] == "Integer" else slave.set_real
        setter([vrs[name]], [value])
    return slave, vrs


def _initialised(**values):
    slave, vrs = _slave(**values)
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    return slave, vrs


@pytest.mark.parametrize("code,kind", [(0, "keep-course"), (1, "colregs"), (2, "adversarial"), (3, "random")])
def test_outputs_follow_the_model(code, kind):
    slave, vrs = _initialised(behaviour=code, reference_course=math.pi, seed=5, random_mean_interval=120.0)
    model = TargetBehaviour(BehaviourParameters(behaviour=kind, reference_course=math.pi, seed=5,
                                                random_mean_interval=120.0))
    slave.set_real([vrs[n] for n in OWN], list(OWN.values()))
    slave.set_real([vrs[n] for n in SHIP], list(SHIP.values()))
    for step in range(600):
        assert slave.do_step(float(step), 1.0)
        model.update(float(step), ShipKinematics(*SHIP.values()), ShipKinematics(*OWN.values()))
    assert slave.get_real([vrs["course_order"], vrs["course_alteration"]]) == [model.course_order,
                                                                                model.alteration]
    assert slave.get_integer([vrs["encounter"], vrs["decision_count"]]) == [int(model.encounter),
                                                                             model.decision_count]
    if kind != "keep-course":
        assert model.decision_count > 0


def test_course_order_is_the_reference_course_before_the_first_step():
    slave, vrs = _initialised(behaviour=0, reference_course=1.25)
    assert slave.get_real([vrs["course_order"]]) == [1.25]


@pytest.mark.parametrize("values,needle", [({"behaviour": 7}, "behaviour"),
                                           ({"alteration_step": 0.0}, "alteration_step"),
                                           ({"decision_period": -5.0}, "decision_period"),
                                           ({"weight_distance": 2.0}, "weight_distance")])
def test_invalid_parameter_is_logged_and_refused(values, needle):
    slave, _ = _slave(**values)
    slave.enter_initialization_mode()
    with pytest.raises(ValueError):
        slave.exit_initialization_mode()
    assert needle in slave.log_queue[-1].msg
    assert slave.do_step(0.0, 1.0) is False


def test_non_finite_input_gives_error_status():
    slave, vrs = _initialised(behaviour=2)
    slave.set_real([vrs["own.speed"]], [float("inf")])
    assert slave.do_step(0.0, 1.0) is False
    assert "own.speed" in slave.log_queue[-1].msg


def test_state_round_trip_reproduces_the_random_continuation():
    slave, vrs = _initialised(behaviour=3, seed=11, random_mean_interval=60.0)
    slave.set_real([vrs[n] for n in SHIP], list(SHIP.values()))
    for step in range(100):
        slave.do_step(float(step), 1.0)
    blob = slave._fmu_state_to_bytes(slave._get_fmu_state())
    first = []
    for step in range(100, 1000):
        slave.do_step(float(step), 1.0)
        first.append(slave.get_real([vrs["course_order"]])[0])
    slave._set_fmu_state(slave._fmu_state_from_bytes(blob))
    again = []
    for step in range(100, 1000):
        slave.do_step(float(step), 1.0)
        again.append(slave.get_real([vrs["course_order"]])[0])
    assert first == again and len(set(first)) > 3
