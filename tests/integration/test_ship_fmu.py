"""ShipDynamics.fmu through fmpy: validation, fmpy's own simulate_fmu, equality with in-process."""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from navgame.fmus.ship_dynamics_slave import ShipDynamicsSlave
from navgame.orchestration.cosim.components import FmuComponent, extract_fmu, interface_from_fmu
from navgame.orchestration.errors import FmuStatusError


def test_fmpy_validate_finds_no_problems(fmu_dir):
    assert validate_fmu(str(fmu_dir / "ShipDynamics.fmu")) == []


def test_runs_under_fmpy_simulate_fmu_with_an_input_signal(fmu_dir):
    signal = np.array([(0.0, 0.0), (60.0, 0.0), (60.0, math.radians(30.0)), (900.0, math.radians(30.0))],
                      dtype=[("time", float), ("course_order", float)])
    result = simulate_fmu(str(fmu_dir / "ShipDynamics.fmu"), stop_time=900.0, step_size=1.0,
                          output_interval=1.0, input=signal, output=["course", "rudder_angle", "east"])
    course = np.degrees(result["course"])
    assert course[result["time"] < 60].max() < 1e-9
    assert abs(course[-1] - 30.0) < 0.5
    assert np.abs(result["rudder_angle"]).max() <= math.radians(35.0) + 1e-12


def test_fmu_equals_inprocess_slave_to_1e_9(fmu_dir):
    path = fmu_dir / "ShipDynamics.fmu"
    interface, md = interface_from_fmu(path)
    unzip = extract_fmu(path)
    fmu = FmuComponent("own", path, unzip, md)
    params = [(interface.variables["speed"], 7.0), (interface.variables["initial_course"], 0.3)]
    fmu.initialize(0.0, 600.0, params)
    slave = ShipDynamicsSlave(instance_name="ref")
    slave.set_real([interface.variables["speed"].value_reference], [7.0])
    slave.set_real([interface.variables["initial_course"].value_reference], [0.3])
    slave.exit_initialization_mode()
    outs = tuple(interface.variables[n].value_reference for n in ("north", "east", "course", "yaw_rate"))
    order_vr = (interface.variables["course_order"].value_reference,)
    worst = 0.0
    for i in range(600):
        order = 0.3 + (1.0 if i >= 100 else 0.0) - (2.0 if i >= 350 else 0.0)
        fmu.set_values("Real", order_vr, [order])
        slave.set_real(list(order_vr), [order])
        fmu.do_step(float(i), 1.0)
        slave.do_step(float(i), 1.0)
        worst = max(worst, np.max(np.abs(np.subtract(fmu.get_values("Real", outs), slave.get_real(outs)))))
    fmu.terminate()
    assert worst <= 1e-9


def test_non_finite_input_through_fmi_is_a_typed_error_naming_the_component(fmu_dir):
    path = fmu_dir / "ShipDynamics.fmu"
    interface, md = interface_from_fmu(path)
    fmu = FmuComponent("target_3", path, extract_fmu(path), md)
    fmu.initialize(0.0, 10.0, [])
    fmu.set_values("Real", (interface.variables["course_order"].value_reference,), [float("inf")])
    with pytest.raises(FmuStatusError) as info:
        fmu.do_step(5.0, 1.0)
    fmu.terminate()
    assert "target_3" in str(info.value) and "t = 5" in str(info.value) and "not finite" in str(info.value)


def test_many_instances_in_one_process(fmu_dir):
    path = fmu_dir / "ShipDynamics.fmu"
    interface, md = interface_from_fmu(path)
    unzip = extract_fmu(path)
    for _round in range(3):
        ships = [FmuComponent(f"s{i}", path, unzip, md) for i in range(15)]
        for ship in ships:
            ship.initialize(0.0, 10.0, [(interface.variables["speed"], 5.0)])
            ship.do_step(0.0, 1.0)
        for ship in ships:
            ship.terminate()
