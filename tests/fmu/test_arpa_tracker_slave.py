"""ArpaTracker slave class instantiated directly (no FMI transport)."""
import math
from xml.etree.ElementTree import tostring

import numpy as np
import pytest
from pythonfmu.enums import Fmi2Causality, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real

from navgame.fmus.arpa_tracker_slave import TRACK_REAL_OUTPUTS, ArpaTrackerSlave
from navgame.models.sensors import SensorParameters
from navgame.models.tracking import ArpaTracker, ShipFix, TrackerParameters
from navgame.models.units import knots_to_mps, nm_to_m

OWN_SPEED = knots_to_mps(12.0)
TARGETS = (  # north0, east0 (m), vnorth, veast (m/s)
    (nm_to_m(6.0), nm_to_m(1.0), -4.0, 0.0),
    (nm_to_m(3.0), nm_to_m(-4.0), 0.0, 3.0),
    (nm_to_m(-2.0), nm_to_m(9.0), 2.0, -5.0),
)


def _slave(capacity=None, **params):
    cls = ArpaTrackerSlave if capacity is None else type("ArpaTrackerTest", (ArpaTrackerSlave,),
                                                          {"capacity": capacity})
    slave = cls(instance_name="t")
    vrs = {v.name: vr for vr, v in slave.vars.items()}
    for name, value in params.items():
        if isinstance(slave.vars[vrs[name]], Integer):
            slave.set_integer([vrs[name]], [value])
        else:
            slave.set_real([vrs[name]], [value])
    return slave, vrs


def _initialised(capacity=None, **params):
    slave, vrs = _slave(capacity, **params)
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    return slave, vrs


def _inputs(t):
    own = [OWN_SPEED * t, 0.0, 0.0, OWN_SPEED]
    north = [n + vn * t for n, _, vn, _ in TARGETS]
    east = [e + ve * t for _, e, _, ve in TARGETS]
    return own, north, east


def _set_inputs(slave, vrs, t, present=(True, True, True)):
    own, north, east = _inputs(t)
    slave.set_real([vrs[f"own.{n}"] for n in ("north", "east", "course", "speed")], own)
    slave.set_real([vrs[f"target[{k + 1}].north"] for k in range(3)], north)
    slave.set_real([vrs[f"target[{k + 1}].east"] for k in range(3)], east)
    slave.set_boolean([vrs[f"target[{k + 1}].present"] for k in range(3)], list(present))


def _output_vrs(slave, vrs):
    reals = [vrs["own.measured_course"], vrs["own.measured_speed"]]
    reals += [vrs[f"track[{k}].{name}"] for k in range(1, slave.capacity + 1)
              for name, *_ in TRACK_REAL_OUTPUTS]
    ints = [vrs[f"track[{k}].status"] for k in range(1, slave.capacity + 1)]
    return reals, ints


def _outputs(slave, vrs):
    reals, ints = _output_vrs(slave, vrs)
    return slave.get_real(reals), slave.get_integer(ints)


def _run(slave, vrs, times):
    history = []
    for t in times:
        _set_inputs(slave, vrs, t)
        assert slave.do_step(float(t), 1.0), slave.log_queue[-1].msg
        history.append(_outputs(slave, vrs))
    return history


def test_variables_names_causalities_and_types():
    slave, vrs = _slave(capacity=3)
    by_name = {v.name: v for v in slave.vars.values()}
    for name in ("own.north", "own.east", "own.course", "own.speed", "target[3].north",
                 "target[3].east"):
        assert isinstance(by_name[name], Real) and by_name[name].causality == Fmi2Causality.input
    present = by_name["target[2].present"]
    assert isinstance(present, Boolean) and present.causality == Fmi2Causality.input
    assert present.variability == Fmi2Variability.discrete
    status = by_name["track[3].status"]
    assert isinstance(status, Integer) and status.causality == Fmi2Causality.output
    assert status.variability == Fmi2Variability.discrete
    for name in ("own.measured_course", "own.measured_speed", "track[1].range", "track[2].bearing",
                 "track[3].course", "track[3].speed", "track[1].dcpa", "track[1].tcpa",
                 "track[2].north", "track[2].east"):
        assert by_name[name].causality == Fmi2Causality.output
    assert "target[4].north" not in by_name and "track[4].status" not in by_name
    for name in ("range_sigma", "bearing_bias", "gyro_sigma", "log_bias", "target_course_bias",
                 "target_speed_bias", "scan_period", "max_range", "process_noise", "seed",
                 "hits_to_confirm"):
        assert by_name[name].causality == Fmi2Causality.parameter
    assert isinstance(by_name["seed"], Integer)
    assert len(ArpaTrackerSlave(instance_name="x").vars) > len(slave.vars)   # default capacity 20


def test_parameter_start_values_are_the_model_defaults():
    slave, vrs = _slave()
    sensors, tracking = slave.model_parameters()
    assert sensors == SensorParameters() and tracking == TrackerParameters()


def test_model_description_has_units_and_display_units():
    slave, _ = _slave(capacity=2)
    xml = tostring(slave.to_xml()).decode()
    assert '<Unit name="m2/s3">' in xml and '<Unit name="rad">' in xml
    assert 'name="track[1].tcpa"' in xml
    tcpa = xml.split('name="track[1].tcpa"')[1].split("</ScalarVariable>")[0]
    assert 'unit="s"' in tcpa and 'displayUnit="min"' in tcpa


def test_outputs_equal_the_model_driven_directly():
    slave, vrs = _initialised(capacity=4, seed=17)
    model = ArpaTracker(4, SensorParameters(), TrackerParameters(), seed=17)
    times = range(0, 200)
    history = _run(slave, vrs, times)
    for t in times:
        own, north, east = _inputs(t)
        model.observe(float(t), ShipFix(*own), north + [0.0], east + [0.0], [True, True, True, False])
    est = model.estimates(200.0)
    reals, ints = history[-1]
    assert ints == est.status.tolist() == [2, 2, 2, 0]
    assert reals[:2] == [est.own_course, est.own_speed]
    table = np.column_stack([getattr(est, name) for name, *_ in TRACK_REAL_OUTPUTS]).ravel()
    assert reals[2:] == table.tolist()
    assert slave.value("track[1].dcpa") > 0 and slave.value("track[1].tcpa") > 0


def test_tracks_follow_the_targets():
    slave, vrs = _initialised(capacity=3, seed=1)
    _run(slave, vrs, range(0, 240))
    _, north, east = _inputs(240.0)
    for k in range(3):
        assert slave.value(f"track[{k + 1}].north") == pytest.approx(north[k], abs=150.0)
        assert slave.value(f"track[{k + 1}].east") == pytest.approx(east[k], abs=150.0)
    assert slave.value("own.measured_speed") == pytest.approx(OWN_SPEED, abs=knots_to_mps(0.3))


@pytest.mark.parametrize("name,bad", [("own.course", float("nan")), ("target[2].east", float("inf"))])
def test_non_finite_input_gives_error_status_and_log_message(name, bad):
    slave, vrs = _initialised(capacity=3)
    _run(slave, vrs, range(5))
    _set_inputs(slave, vrs, 5.0)
    slave.set_real([vrs[name]], [bad])
    assert slave.do_step(5.0, 1.0) is False
    assert name in slave.log_queue[-1].msg and "not finite" in slave.log_queue[-1].msg


@pytest.mark.parametrize("name,value", [("scan_period", 0.0), ("range_sigma", -1.0),
                                        ("detection_probability", 2.0), ("misses_to_lose", 20),
                                        ("process_noise", float("nan")), ("seed", -3)])
def test_invalid_parameter_is_logged_and_refused(name, value):
    slave, _ = _slave(capacity=2, **{name: value})
    slave.enter_initialization_mode()
    with pytest.raises(ValueError):
        slave.exit_initialization_mode()
    assert name in slave.log_queue[-1].msg
    assert slave.do_step(0.0, 1.0) is False


def test_state_round_trip_reproduces_the_continuation_exactly():
    slave, vrs = _initialised(capacity=3, seed=5, detection_probability=0.9)
    _run(slave, vrs, range(0, 50))
    state = slave._fmu_state_from_bytes(slave._fmu_state_to_bytes(slave._get_fmu_state()))
    first = _run(slave, vrs, range(50, 100))
    slave._set_fmu_state(state)
    second = _run(slave, vrs, range(50, 100))
    assert first == second
    # and the continuation really depends on the restored state (RNG, filters)
    fresh, fvrs = _initialised(capacity=3, seed=5, detection_probability=0.9)
    assert _run(fresh, fvrs, range(50, 100)) != first


def test_capacity_sized_step_is_cheap_enough():
    """Not a benchmark: a loose bound that catches an accidental O(n^2) or per-step filter run."""
    import time
    slave, vrs = _initialised(seed=2)
    _run(slave, vrs, range(0, 10))
    start = time.perf_counter()
    _run(slave, vrs, range(10, 110))
    assert (time.perf_counter() - start) / 100 < 0.01


def test_radar_scans_only_on_the_scan_period():
    slave, vrs = _initialised(capacity=3)
    _run(slave, vrs, range(0, 11))
    assert slave.tracker.scans == 5                    # t = 0, 3, 5, 8, 10
    assert math.isclose(slave.tracker.next_scan_time, 12.5)


def test_target_inputs_matter_only_on_scan_steps_and_outputs_move_every_step():
    """Between scans the targets are not looked at (the filters do not step), yet every step
    extrapolates the tracks: the own ship moved, so range, bearing, DCPA and TCPA change."""
    plain, vrs = _initialised(capacity=3, seed=4)
    scrambled, _ = _initialised(capacity=3, seed=4)
    _run(plain, vrs, range(0, 20))
    for t in range(0, 20):
        _set_inputs(scrambled, vrs, t)
        if not scrambled.tracker.scan_due(float(t)):
            scrambled.set_real([vrs[f"target[{k}].north"] for k in (1, 2, 3)], [1e7, -1e7, 3.0])
            scrambled.set_boolean([vrs["target[1].present"]], [False])
        assert scrambled.do_step(float(t), 1.0)
    assert _outputs(plain, vrs) == _outputs(scrambled, vrs)
    _run(plain, vrs, [20])                             # a scan (t = 20 s is on the grid)
    _set_inputs(plain, vrs, 21.0)
    assert not plain.tracker.scan_due(21.0)
    before = [plain.value(f"track[1].{name}") for name in ("range", "bearing", "dcpa", "tcpa")]
    assert plain.do_step(21.0, 1.0)
    after = [plain.value(f"track[1].{name}") for name in ("range", "bearing", "dcpa", "tcpa")]
    assert all(a != b for a, b in zip(before, after))
    assert plain.value("track[1].course") == plain.tracker.estimates(22.0).course[0]
