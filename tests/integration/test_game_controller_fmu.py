"""GameController.fmu built with pythonfmu and driven through fmpy's FMU2Slave."""
import math
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from navgame.fmus.builder import FMU_SPECS, build_fmu
from navgame.orchestration.cosim.components import FmuComponent, Fmu3Component, extract_fmu, interface_from_fmu
from navgame.orchestration.errors import FmuStatusError
from navgame.fmus.game_controller_slave import GameControllerSlave
from navgame.models.kinematics import range_bearing, velocity
from navgame.models.units import knots_to_mps, nm_to_m

SPEC = next(s for s in FMU_SPECS if s.model_identifier == "GameController")
REAL_OUTPUTS = ("course_order", "course_alteration", "game_value", "max_risk")
INT_OUTPUTS = ("most_dangerous_target", "fallback_level", "decision_count")
# Targets of the demo kind: head-on and crossing from starboard (speed kn, course deg, nm, deg).
TARGETS = ((12.0, 180.0, 6.0, 0.0), (10.0, 270.0, 5.0, 45.0), (0.0, 0.0, 4.0, 330.0))
SLOTS = (2, 5, 11)


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    path = build_fmu(SPEC, tmp_path_factory.mktemp("gc"))
    unzip = extract(str(path))
    yield path, unzip, read_model_description(str(path), validate=True)
    shutil.rmtree(unzip, ignore_errors=True)


def _instance(fmu, name):
    path, unzip, md = fmu
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    slave.instantiate()
    return slave


def test_fmpy_validation_finds_no_problems(fmu):
    path, _, md = fmu
    assert validate_fmu(str(path)) == []
    names = {v.name: v for v in md.modelVariables}
    assert names["course_order"].causality == "output" and names["course_order"].unit == "rad"
    assert names["acceptable"].type == "Boolean" and names["acceptable"].variability == "discrete"
    assert names["track[20].status"].type == "Integer" and "track[21].status" not in names
    assert names["algorithm"].causality == "parameter" and names["algorithm"].type == "Integer"
    assert names["decision_horizon"].unit == "s" and names["own.speed"].unit == "m/s"


def _inputs_at(t):
    """Own ship on 000 at 12 kn from the origin; targets on their courses: the FMU inputs."""
    own_n, own_e = knots_to_mps(12.0) * t, 0.0
    reals = {"own.course": 0.0, "own.speed": knots_to_mps(12.0), "own.north": own_n,
             "own.east": own_e}
    for slot, (speed, course, dist, brg) in zip(SLOTS, TARGETS):
        vn, ve = velocity(knots_to_mps(speed), math.radians(course))
        n = nm_to_m(dist) * math.cos(math.radians(brg)) + vn * t
        e = nm_to_m(dist) * math.sin(math.radians(brg)) + ve * t
        rng, brg_now = range_bearing(n - own_n, e - own_e)
        reals.update({f"track[{slot}].range": float(rng), f"track[{slot}].bearing": float(brg_now),
                      f"track[{slot}].course": math.radians(course),
                      f"track[{slot}].speed": knots_to_mps(speed),
                      f"track[{slot}].north": n, f"track[{slot}].east": e})
    return reals


def _drive(set_real, set_int, step, read, stop=900.0, h=10.0):
    rows = []
    set_int({f"track[{slot}].status": 2 for slot in SLOTS})
    for i in range(int(stop / h)):
        set_real(_inputs_at(i * h))
        step(i * h, h)
        rows.append(read())
    return rows


def test_fmu_equals_the_inprocess_slave(fmu):
    _, _, md = fmu
    vr = {v.name: v.valueReference for v in md.modelVariables}
    params = {"decision_period": 30.0, "algorithm": 0, "selection": 0}
    fmi = _instance(fmu, "gc_fmu")
    fmi.setupExperiment(startTime=0.0)
    fmi.enterInitializationMode()
    fmi.setReal([vr["decision_period"]], [params["decision_period"]])
    fmi.setInteger([vr["algorithm"], vr["selection"]], [0, 0])
    fmi.exitInitializationMode()

    def read_fmi():
        return (tuple(fmi.getReal([vr[n] for n in REAL_OUTPUTS]))
                + tuple(fmi.getInteger([vr[n] for n in INT_OUTPUTS]))
                + tuple(fmi.getBoolean([vr["acceptable"]])))

    fmu_rows = _drive(lambda d: fmi.setReal([vr[k] for k in d], list(d.values())),
                      lambda d: fmi.setInteger([vr[k] for k in d], list(d.values())),
                      lambda t, h: fmi.doStep(t, h), read_fmi)
    fmi.terminate()
    fmi.freeInstance()

    ref = GameControllerSlave(instance_name="gc_ref")
    ref.set_real([vr["decision_period"]], [30.0])
    ref.exit_initialization_mode()

    def read_ref():
        return (tuple(ref.get_real([vr[n] for n in REAL_OUTPUTS]))
                + tuple(ref.get_integer([vr[n] for n in INT_OUTPUTS]))
                + tuple(ref.get_boolean([vr["acceptable"]])))

    ref_rows = _drive(lambda d: ref.set_real([vr[k] for k in d], list(d.values())),
                      lambda d: ref.set_integer([vr[k] for k in d], list(d.values())),
                      lambda t, h: ref.do_step(t, h), read_ref)
    assert fmu_rows == ref_rows
    orders = np.array([row[0] for row in fmu_rows])
    assert orders.max() > 0.0                       # it did manoeuvre for the head-on target
    columns = REAL_OUTPUTS + INT_OUTPUTS + ("acceptable",)
    assert fmu_rows[-1][columns.index("decision_count")] == 30      # 900 s / 30 s decisions
    assert {row[columns.index("most_dangerous_target")] for row in fmu_rows} <= {0, *SLOTS}


def test_fmu_state_save_restore_and_serialisation(fmu):
    _, _, md = fmu
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmi = _instance(fmu, "gc_state")
    fmi.setupExperiment(startTime=0.0)
    fmi.enterInitializationMode()
    fmi.exitInitializationMode()
    fmi.setInteger([vr[f"track[{slot}].status"] for slot in SLOTS], [2] * len(SLOTS))
    outs = [vr[n] for n in REAL_OUTPUTS]

    def run(t0, n):
        rows = []
        for i in range(n):
            t = t0 + 60.0 * i
            d = _inputs_at(t)
            fmi.setReal([vr[k] for k in d], list(d.values()))
            fmi.doStep(t, 60.0)
            rows.append(tuple(fmi.getReal(outs)) + tuple(fmi.getInteger([vr["decision_count"]])))
        return rows

    run(0.0, 3)
    state = fmi.getFMUstate()
    blob = fmi.serializeFMUstate(state)
    first = run(180.0, 5)
    fmi.setFMUstate(state)
    second = run(180.0, 5)
    fmi.setFMUstate(fmi.deSerializeFMUstate(blob))
    third = run(180.0, 5)
    fmi.freeFMUstate(state)
    fmi.terminate()
    fmi.freeInstance()
    assert first == second == third and first[-1][-1] == 8


def test_non_finite_input_is_an_fmi_error_not_a_crash(fmu):
    _, _, md = fmu
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmi = _instance(fmu, "gc_nan")
    fmi.setupExperiment(startTime=0.0)
    fmi.enterInitializationMode()
    fmi.exitInitializationMode()
    fmi.setReal([vr["own.speed"]], [float("nan")])
    with pytest.raises(FMICallException, match="fmi2DoStep"):
        fmi.doStep(0.0, 1.0)
    fmi.freeInstance()


@pytest.mark.parametrize("fmi_version", [2, 3])
def test_a_getter_or_setter_of_the_wrong_type_is_refused_naming_the_variable(request, fmi_version):
    """Through fmpy on the built FMU (issue 18), FMI 2.0 and its FMI 3.0 variant:
    fmi2SetReal (fmi3SetFloat64) on the Integer input ``track[1].status`` is refused with a log
    message naming the variable, its type and the function to use, and the instance still
    answers typed calls afterwards. The status is fmi2Fatal (fmi3Fatal), not the error status
    FMI has for a refused call: pythonfmu 0.7's C++ layer, and pythonfmu3 0.3.4's, turn every
    Python exception from a getter or setter into Fatal (PySlaveInstance.cpp,
    ``handle_py_exception``)."""
    path = request.getfixturevalue("fmu_dir" if fmi_version == 2 else "fmu3_dir") / "GameController.fmu"
    interface, md = interface_from_fmu(path)
    component = FmuComponent if fmi_version == 2 else Fmu3Component
    fmu = component(f"controller{fmi_version}", path, extract_fmu(path), md)
    fmu.initialize(0.0, 60.0, [])
    assert interface.variables["track[1].status"].type == "Integer"
    status = interface.variables["track[1].status"].value_reference
    for call in (lambda: fmu.set_values("Real", (status,), [2.0]),
                 lambda: fmu.get_values("Real", (status,))):
        before = len(fmu.messages)
        with pytest.raises(FmuStatusError) as info:
            call()
        assert info.value.status == 4
        logged = " ".join(fmu.messages[before:])
        assert "track[1].status" in logged, logged
        assert f"is an Integer variable; use fmi{fmi_version}" in logged, logged
    fmu.set_values("Integer", (status,), [0])
    assert fmu.get_values("Integer", (status,)) == [0]
    fmu.do_step(0.0, 1.0)
    fmu.terminate()
