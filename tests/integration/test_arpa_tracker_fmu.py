"""ArpaTracker.fmu built into a temporary directory and driven through fmpy's FMU2Slave."""
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from navgame.fmus.arpa_tracker_slave import TRACK_REAL_OUTPUTS, ArpaTrackerSlave
from navgame.fmus.builder import DEFAULT_MAX_TARGETS, FMU_SPECS, build_fmu
from navgame.models.units import knots_to_mps, nm_to_m

SPEC = next(spec for spec in FMU_SPECS if spec.model_identifier == "ArpaTracker")
OWN_SPEED = knots_to_mps(11.0)
TARGETS = (  # north0, east0 (m), vnorth, veast (m/s), present from (s)
    (nm_to_m(7.0), nm_to_m(2.0), -4.0, -1.0, 0.0),
    (nm_to_m(2.0), nm_to_m(-5.0), 1.0, 3.5, 30.0),
    (nm_to_m(11.5), 0.0, 10.0, 0.0, 0.0),         # runs out of radar range: coasted, then lost
)
PARAMETERS = {"seed": 11, "detection_probability": 0.95, "gyro_bias": 0.01}


@pytest.fixture(scope="module")
def arpa_fmu(tmp_path_factory):
    # Default capacity: every ArpaTracker FMU loaded in this process shares one entry module.
    return build_fmu(SPEC, tmp_path_factory.mktemp("arpa"), DEFAULT_MAX_TARGETS)


def _inputs(t):
    reals = {"own.north": OWN_SPEED * t, "own.east": 0.0, "own.course": 0.0, "own.speed": OWN_SPEED}
    present = {}
    for k, (n, e, vn, ve, since) in enumerate(TARGETS, start=1):
        reals[f"target[{k}].north"] = n + vn * t
        reals[f"target[{k}].east"] = e + ve * t
        present[f"target[{k}].present"] = t >= since
    return reals, present


def _output_names():
    names = ["own.measured_course", "own.measured_speed"]
    names += [f"track[{k}].{name}" for k in range(1, DEFAULT_MAX_TARGETS + 1)
              for name, *_ in TRACK_REAL_OUTPUTS]
    return names, [f"track[{k}].status" for k in range(1, DEFAULT_MAX_TARGETS + 1)]


def test_fmpy_validate_finds_no_problems(arpa_fmu):
    assert validate_fmu(str(arpa_fmu)) == []
    md = read_model_description(str(arpa_fmu), validate=True)
    names = {v.name: v for v in md.modelVariables}
    assert names["track[20].status"].type == "Integer"
    assert names["track[20].status"].variability == "discrete"
    assert names["target[20].present"].type == "Boolean"
    assert names["track[1].dcpa"].unit == "m" and names["process_noise"].unit == "m2/s3"
    assert md.coSimulation.canGetAndSetFMUstate


def test_build_option_sets_the_slot_capacity(tmp_path):
    md = read_model_description(str(build_fmu(SPEC, tmp_path, max_targets=3)), validate=True)
    names = {v.name for v in md.modelVariables}
    assert {"target[3].present", "track[3].tcpa"} <= names
    assert "target[4].north" not in names and "track[4].status" not in names


class _Fmi:
    """Minimal typed access to one FMU2Slave by variable name."""

    def __init__(self, path):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName="arpa")
        self.fmu.instantiate()

    def start(self, parameters):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in parameters.items():
            setter = self.fmu.setInteger if isinstance(value, int) else self.fmu.setReal
            setter([self.vr[name]], [value])
        self.fmu.exitInitializationMode()

    def set(self, reals, booleans):
        self.fmu.setReal([self.vr[n] for n in reals], list(reals.values()))
        self.fmu.setBoolean([self.vr[n] for n in booleans], list(booleans.values()))

    def outputs(self, real_names, int_names):
        return (self.fmu.getReal([self.vr[n] for n in real_names]),
                self.fmu.getInteger([self.vr[n] for n in int_names]))

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def _inprocess(vr):
    slave = ArpaTrackerSlave(instance_name="ref")
    for name, value in PARAMETERS.items():
        (slave.set_integer if isinstance(value, int) else slave.set_real)([vr[name]], [value])
    slave.exit_initialization_mode()
    return slave


def test_tracking_run_through_fmpy_equals_the_inprocess_slave(arpa_fmu):
    fmi = _Fmi(arpa_fmu)
    fmi.start(PARAMETERS)
    slave = _inprocess(fmi.vr)
    real_names, int_names = _output_names()
    real_vrs, int_vrs = [fmi.vr[n] for n in real_names], [fmi.vr[n] for n in int_names]
    worst, statuses = 0.0, []
    for i in range(300):
        t = float(i)
        reals, booleans = _inputs(t)
        fmi.set(reals, booleans)
        slave.set_real([fmi.vr[n] for n in reals], list(reals.values()))
        slave.set_boolean([fmi.vr[n] for n in booleans], list(booleans.values()))
        fmi.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1.0)
        assert slave.do_step(t, 1.0)
        fmu_reals, fmu_ints = fmi.outputs(real_names, int_names)
        assert fmu_ints == slave.get_integer(int_vrs)
        worst = max(worst, float(np.max(np.abs(np.subtract(fmu_reals, slave.get_real(real_vrs))))))
        statuses.append(fmu_ints[:3])
    fmi.close()
    assert worst <= 1e-9
    final = statuses[-1]
    assert final[0] == 2 and final[1] == 2 and final[2] == 4      # tracked, tracked, lost
    assert 3 in [s[2] for s in statuses]                           # coasted before it was lost
    assert [s[1] for s in statuses][:30] == [0] * 30               # slot 2 empty until t = 30 s


def test_fmi_state_get_set_and_serialisation_restore_the_future(arpa_fmu):
    fmi = _Fmi(arpa_fmu)
    fmi.start(PARAMETERS)
    real_names, int_names = _output_names()

    def run(times):
        out = []
        for t in times:
            fmi.set(*_inputs(float(t)))
            fmi.fmu.doStep(currentCommunicationPoint=float(t), communicationStepSize=1.0)
            out.append(fmi.outputs(real_names, int_names))
        return out

    run(range(0, 40))
    state = fmi.fmu.getFMUstate()
    serialized = fmi.fmu.serializeFMUstate(state)
    first = run(range(40, 80))
    fmi.fmu.setFMUstate(state)
    second = run(range(40, 80))
    restored = fmi.fmu.deSerializeFMUstate(serialized)
    fmi.fmu.setFMUstate(restored)
    third = run(range(40, 80))
    fmi.fmu.freeFMUstate(state)
    fmi.fmu.freeFMUstate(restored)
    fmi.close()
    assert first == second == third


def test_non_finite_input_is_an_fmi_error_not_a_crash(arpa_fmu):
    fmi = _Fmi(arpa_fmu)
    fmi.start(PARAMETERS)
    reals, booleans = _inputs(0.0)
    reals["target[1].north"] = float("nan")
    fmi.set(reals, booleans)
    with pytest.raises(FMICallException):
        fmi.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0)
    fmi.fmu.freeInstance()
