"""ShipDynamics slave class instantiated directly (no FMI transport)."""
import math
import pickle

import pytest

from navgame.fmus.ship_dynamics_slave import ShipDynamicsSlave
from navgame.models.ship import NomotoShip, ShipParameters
from navgame.models.units import knots_to_mps


def _slave(**params):
    slave = ShipDynamicsSlave(instance_name="ship")
    vrs = {v.name: vr for vr, v in slave.vars.items()}
    for name, value in params.items():
        slave.set_real([vrs[name]], [value])
    return slave, vrs


def _initialised(**params):
    slave, vrs = _slave(**params)
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    return slave, vrs


def test_outputs_follow_the_model_exactly():
    slave, vrs = _initialised(speed=knots_to_mps(12.0), initial_course=math.radians(10.0))
    model = NomotoShip(ShipParameters.mariner(knots_to_mps(12.0)))
    model.state.heading = math.radians(10.0)
    slave.set_real([vrs["course_order"]], [math.radians(40.0)])
    for i in range(120):
        assert slave.do_step(float(i), 1.0)
        model.advance(1.0, math.radians(40.0))
    north, east, course = slave.get_real([vrs["north"], vrs["east"], vrs["course"]])
    assert (north, east, course) == (model.state.north, model.state.east, model.state.heading)
    assert slave.get_real([vrs["speed_over_ground"]]) == [pytest.approx(knots_to_mps(12.0))]


def test_non_finite_input_gives_error_status_and_log_message():
    slave, vrs = _initialised()
    slave.set_real([vrs["course_order"]], [float("nan")])
    assert slave.do_step(0.0, 1.0) is False
    assert "course_order" in slave.log_queue[-1].msg and "not finite" in slave.log_queue[-1].msg


@pytest.mark.parametrize("name,value", [("speed", -1.0), ("rudder_limit", 0.0), ("internal_step", -0.1),
                                        ("autopilot_damping", float("inf"))])
def test_invalid_parameter_is_logged_and_refused(name, value):
    slave, _ = _slave(**{name: value})
    slave.enter_initialization_mode()
    with pytest.raises(ValueError):
        slave.exit_initialization_mode()
    assert name in slave.log_queue[-1].msg
    assert slave.do_step(0.0, 1.0) is False


def test_communication_step_must_be_a_multiple_of_internal_step():
    slave, vrs = _initialised()
    assert slave.do_step(0.0, 0.25) is False
    assert "multiple" in slave.log_queue[-1].msg


def test_state_round_trip_reproduces_the_continuation_exactly():
    slave, vrs = _initialised(speed=knots_to_mps(15.0))
    slave.set_real([vrs["course_order"]], [math.radians(60.0)])
    for i in range(30):
        slave.do_step(float(i), 1.0)
    state = slave._get_fmu_state()
    blob = slave._fmu_state_to_bytes(state)
    outs = [vrs[n] for n in ("north", "east", "course", "yaw_rate", "rudder_angle")]
    first = []
    for i in range(30, 90):
        slave.do_step(float(i), 1.0)
        first.append(slave.get_real(outs))
    slave._set_fmu_state(slave._fmu_state_from_bytes(blob))
    second = []
    for i in range(30, 90):
        slave.do_step(float(i), 1.0)
        second.append(slave.get_real(outs))
    assert first == second
    assert isinstance(pickle.loads(blob), dict)


def test_outputs_are_calculated_without_start_values_and_units_declared():
    slave = ShipDynamicsSlave(instance_name="x")
    xml = slave.to_xml()
    for sv in xml.find("ModelVariables"):
        if sv.get("causality") == "output":     # position etc. from the initial_* parameters
            assert sv.get("initial") == "calculated" and sv.find("Real").get("start") is None
        assert sv.find("Real").get("unit") is not None
    assert xml.find("UnitDefinitions") is not None


def test_speed_order_slows_the_ship_and_speed_over_ground_reports_the_actual_speed():
    slave, vrs = _initialised(speed=knots_to_mps(12.0))
    model = NomotoShip(ShipParameters.mariner(knots_to_mps(12.0)))
    assert slave.get_real([vrs["speed_order"]]) == [-1.0]          # no order: hold `speed`
    slave.set_real([vrs["speed_order"]], [knots_to_mps(6.0)])
    for i in range(300):
        assert slave.do_step(float(i), 1.0)
        model.advance(1.0, 0.0, knots_to_mps(6.0))
    reported, north = slave.get_real([vrs["speed_over_ground"], vrs["north"]])
    assert (reported, north) == (model.state.speed, model.state.north)
    assert knots_to_mps(6.0) < reported < knots_to_mps(12.0) - 2.0
    slave.set_real([vrs["speed_order"]], [-1.0])                   # order withdrawn: back to `speed`
    for i in range(300, 2000):
        assert slave.do_step(float(i), 1.0)
    assert slave.get_real([vrs["speed_over_ground"]]) == [knots_to_mps(12.0)]


def test_a_negative_acceleration_limit_is_refused_at_initialisation():
    slave, _ = _slave(acceleration_limit=-0.01)
    slave.enter_initialization_mode()
    with pytest.raises(ValueError):
        slave.exit_initialization_mode()
    assert "acceleration_limit" in slave.log_queue[-1].msg
