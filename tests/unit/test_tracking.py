"""ARPA tracker: filter matrices, track lifecycle, estimates, biases, determinism, manoeuvres."""
import copy
import doctest
import math

import numpy as np
import pytest

import navgame.models.tracking as tracking
from navgame.models.kalman import converted_measurement_covariance, cv_process_noise, cv_transition
from navgame.models.kinematics import course_speed, cpa, dcpa_tcpa, range_bearing, velocity
from navgame.models.sensors import SensorParameters
from navgame.models.tracking import ArpaTracker, ShipFix, TrackerParameters, TrackStatus
from navgame.models.units import knots_to_mps, nm_to_m, wrap_to_pi

NOISE_FREE = SensorParameters(range_sigma=0.0, bearing_sigma=0.0, gyro_sigma=0.0, log_sigma=0.0)
OWN_SPEED = knots_to_mps(10.0)


def own_at(t, course=0.0, speed=OWN_SPEED):
    vn, ve = velocity(speed, course)
    return ShipFix(vn * t, ve * t, course, speed)


def run(tracker, targets, times, present=None, own=own_at):
    """Observe ``targets(t) -> (north[], east[])`` at ``times``; returns statuses per time."""
    statuses = []
    for t in times:
        north, east = targets(t)
        flags = [True] * len(north) if present is None else present(t)
        tracker.observe(t, own(t), north, east, flags)
        statuses.append(tracker.status.copy())
    return np.array(statuses)


def scan_times(duration, period=2.5):
    return [period * i for i in range(int(round(duration / period)) + 1)]


def straight(north0, east0, speed, course):
    vn, ve = velocity(speed, course)
    return lambda t: (np.array([north0 + vn * t]), np.array([east0 + ve * t]))


def test_doctests_run():
    result = doctest.testmod(tracking)
    assert result.failed == 0 and result.attempted > 0


def test_constant_velocity_matrices():
    F = cv_transition(2.5)
    assert np.array_equal(F @ np.array([1.0, 2.0, 3.0, 4.0]), [8.5, 12.0, 3.0, 4.0])
    Q = cv_process_noise(2.5, 0.02)
    expected = 0.02 * np.array([[2.5 ** 3 / 3, 0, 2.5 ** 2 / 2, 0], [0, 2.5 ** 3 / 3, 0, 2.5 ** 2 / 2],
                                [2.5 ** 2 / 2, 0, 2.5, 0], [0, 2.5 ** 2 / 2, 0, 2.5]])
    assert np.allclose(Q, expected, rtol=1e-12, atol=0)


def test_converted_covariance_is_the_first_order_jacobian_form():
    rng = np.random.default_rng(1)
    r, b = rng.uniform(100, 20000, 5), rng.uniform(0, 2 * np.pi, 5)
    R = converted_measurement_covariance(r, b, 40.0, 0.003)
    for k in range(5):
        J = np.array([[math.cos(b[k]), -r[k] * math.sin(b[k])], [math.sin(b[k]), r[k] * math.cos(b[k])]])
        assert np.allclose(R[k], J @ np.diag([40.0 ** 2, 0.003 ** 2]) @ J.T, rtol=1e-9, atol=1e-5)


def test_converted_covariance_matches_sampled_conversion():
    rng = np.random.default_rng(2)
    r = 9000.0 + 46.0 * rng.standard_normal(200000)
    b = 0.7 + 0.0022 * rng.standard_normal(200000)
    sample = np.cov(np.vstack([r * np.cos(b), r * np.sin(b)]))
    R = converted_measurement_covariance(np.array([9000.0]), np.array([0.7]), 46.0, 0.0022)[0]
    assert np.allclose(sample, R, rtol=0.03, atol=0.02 * R[0, 0])


def test_target_that_appears_is_acquired_then_tracked():
    tracker = ArpaTracker(2, seed=1)
    targets = lambda t: (np.array([nm_to_m(5), nm_to_m(3)]), np.array([0.0, nm_to_m(1)]))  # noqa: E731
    times = scan_times(30.0)
    statuses = run(tracker, targets, times, present=lambda t: [t >= 10.0, False])
    codes = statuses[:, 0].tolist()
    # t = 0..7.5 none; detections at 10, 12.5, 15 acquiring; the 4th (17.5 s) confirms.
    assert codes == [0] * 4 + [1] * 3 + [2] * (len(times) - 7)
    assert statuses[:, 1].tolist() == [0] * len(times)      # an empty slot stays "none"


def test_target_leaving_radar_range_is_coasted_then_lost():
    p = SensorParameters(max_range=nm_to_m(12.0))
    tracker = ArpaTracker(1, sensors=p, seed=2)
    # Own ship stopped; target 11.9 nm north running away at 20 kn: out of range after ~18 s.
    targets = straight(nm_to_m(11.9), 0.0, knots_to_mps(20.0), 0.0)
    own = lambda t: ShipFix(0.0, 0.0, 0.0, 0.0)  # noqa: E731
    times = scan_times(60.0)
    codes = run(tracker, targets, times, own=own)[:, 0].tolist()
    first_out = next(i for i, t in enumerate(times) if targets(t)[0][0] > p.max_range)
    assert codes[first_out - 1] == TrackStatus.TRACKED
    assert codes[first_out:first_out + 4] == [TrackStatus.COASTING] * 4
    assert codes[first_out + 4:] == [TrackStatus.LOST] * (len(times) - first_out - 4)
    est = tracker.estimates(times[-1])
    assert est.status[0] == TrackStatus.LOST and est.range[0] == 0.0 and est.dcpa[0] == 0.0


def test_coasting_track_extrapolates_along_its_velocity():
    tracker = ArpaTracker(1, sensors=NOISE_FREE, seed=0)
    targets = straight(5000.0, 1000.0, 5.0, math.radians(90.0))
    run(tracker, targets, scan_times(300.0))
    run(tracker, targets, [302.5, 305.0], present=lambda t: [False])
    est = tracker.estimates(305.0)
    assert est.status[0] == TrackStatus.COASTING
    assert est.east[0] == pytest.approx(targets(305.0)[1][0], abs=1.0)


def test_lost_after_five_of_ten_scans_missed_not_only_consecutive():
    tracker = ArpaTracker(1, seed=3)
    targets = straight(nm_to_m(4), 0.0, 3.0, math.pi)
    # Scans 1-4 detected, then miss / hit alternating.
    times = scan_times(30.0)
    present = lambda t: [round(t / 2.5) < 4 or round(t / 2.5) % 2 == 1]  # noqa: E731
    codes = run(tracker, targets, times, present=present)[:, 0].tolist()
    A, T, C, L = (TrackStatus.ACQUIRING, TrackStatus.TRACKED, TrackStatus.COASTING, TrackStatus.LOST)
    assert codes[:13] == [A, A, A, T, C, T, C, T, C, T, C, T, L]


def test_lost_slot_reacquires_a_returning_target():
    tracker = ArpaTracker(1, seed=4)
    targets = straight(nm_to_m(3), 0.0, 0.0, 0.0)
    present = lambda t: [t < 20.0 or t >= 50.0]  # noqa: E731
    codes = run(tracker, targets, scan_times(70.0), present=present)[:, 0].tolist()
    assert codes[20] == TrackStatus.ACQUIRING           # t = 50 s: a new track
    assert codes[-1] == TrackStatus.TRACKED and TrackStatus.LOST in codes[:20]


def test_missed_detections_coast_and_recover():
    tracker = ArpaTracker(1, sensors=SensorParameters(detection_probability=0.8), seed=5)
    codes = run(tracker, straight(nm_to_m(6), 0.0, 4.0, math.pi), scan_times(600.0))[:, 0]
    assert (codes == TrackStatus.COASTING).any()
    assert np.mean(codes == TrackStatus.TRACKED) > 0.6


def test_noise_free_estimates_converge_to_the_truth():
    tracker = ArpaTracker(1, sensors=NOISE_FREE, seed=0)
    speed, course = knots_to_mps(14.0), math.radians(250.0)
    targets = straight(nm_to_m(6), nm_to_m(4), speed, course)
    times = scan_times(600.0)
    run(tracker, targets, times)
    t = times[-1] + 1.0                              # one second after the last scan
    est = tracker.estimates(t)
    tn, te = targets(t)
    own = own_at(t)
    true_dcpa, true_tcpa = cpa(own.north, own.east, OWN_SPEED, 0.0, tn[0], te[0], speed, course)
    assert est.north[0] == pytest.approx(tn[0], abs=0.05)
    assert est.east[0] == pytest.approx(te[0], abs=0.05)
    assert est.speed[0] == pytest.approx(speed, abs=1e-3)
    assert abs(wrap_to_pi(est.course[0] - course)) < 1e-3
    assert est.range[0] == pytest.approx(math.hypot(tn[0] - own.north, te[0] - own.east), abs=0.05)
    assert est.dcpa[0] == pytest.approx(float(true_dcpa), abs=1.0)
    assert est.tcpa[0] == pytest.approx(float(true_tcpa), abs=0.5)


def test_default_noise_track_is_accurate_after_three_minutes():
    errors = []
    speed, course = knots_to_mps(12.0), math.radians(200.0)
    targets = straight(nm_to_m(7), nm_to_m(2), speed, course)
    for seed in range(20):
        tracker = ArpaTracker(1, seed=seed)
        run(tracker, targets, scan_times(187.5))
        est = tracker.estimates(187.5)
        errors.append((est.speed[0] - speed, wrap_to_pi(est.course[0] - course)))
    errors = np.abs(np.array(errors))
    assert errors[:, 0].max() < knots_to_mps(0.6)
    assert np.degrees(errors[:, 1]).max() < 4.0


def test_gyro_and_log_biases_propagate_into_dcpa_and_tcpa():
    bias = SensorParameters(range_sigma=0.0, bearing_sigma=0.0, gyro_sigma=0.0, log_sigma=0.0,
                            gyro_bias=math.radians(-5.0), log_bias=knots_to_mps(1.0))
    tracker = ArpaTracker(1, sensors=bias, seed=0)
    speed, course = knots_to_mps(10.0), math.radians(270.0)
    targets = straight(nm_to_m(5), nm_to_m(5), speed, course)
    run(tracker, targets, scan_times(900.0))
    est = tracker.estimates(900.0)
    assert est.own_course == pytest.approx(math.radians(355.0))
    assert est.own_speed == pytest.approx(knots_to_mps(11.0))
    # The target's true motion is unaffected (GPS-referenced) ...
    assert est.speed[0] == pytest.approx(speed, abs=1e-3)
    # ... its DCPA/TCPA are those of the own ship's *measured* motion.
    tn, te = targets(900.0)
    own = own_at(900.0)
    d_meas, t_meas = cpa(own.north, own.east, knots_to_mps(11.0), math.radians(-5.0), tn[0], te[0],
                         speed, course)
    d_true, _ = cpa(own.north, own.east, OWN_SPEED, 0.0, tn[0], te[0], speed, course)
    assert est.dcpa[0] == pytest.approx(float(d_meas), abs=2.0)
    assert est.tcpa[0] == pytest.approx(float(t_meas), abs=1.0)
    assert abs(float(d_meas) - float(d_true)) > 100.0           # the bias matters


def test_target_course_and_speed_biases_are_reported_and_used():
    biases = TrackerParameters(target_course_bias=math.radians(3.0), target_speed_bias=0.5)
    plain = ArpaTracker(1, sensors=NOISE_FREE, seed=0)
    biased = ArpaTracker(1, sensors=NOISE_FREE, tracking=biases, seed=0)
    targets = straight(nm_to_m(6), nm_to_m(1), 6.0, math.radians(190.0))
    for tracker in (plain, biased):
        run(tracker, targets, scan_times(300.0))
    a, b = plain.estimates(300.0), biased.estimates(300.0)
    assert b.course[0] == pytest.approx(a.course[0] + math.radians(3.0))
    assert b.speed[0] == pytest.approx(a.speed[0] + 0.5)
    assert b.north[0] == a.north[0] and b.range[0] == a.range[0]
    own = own_at(300.0)
    expected = cpa(own.north, own.east, OWN_SPEED, 0.0, b.north[0], b.east[0], b.speed[0], b.course[0])
    assert b.dcpa[0] == pytest.approx(float(expected[0]))
    assert b.tcpa[0] == pytest.approx(float(expected[1]))
    assert abs(b.dcpa[0] - a.dcpa[0]) > 50.0


def test_radar_range_bias_shifts_the_range():
    tracker = ArpaTracker(1, sensors=SensorParameters(range_sigma=0, bearing_sigma=0, range_bias=100.0),
                          seed=0)
    targets = straight(nm_to_m(4), 0.0, 0.0, 0.0)
    run(tracker, targets, scan_times(60.0))
    expected = nm_to_m(4) - 60.0 * OWN_SPEED + 100.0           # own ship ran 60 s towards it
    assert tracker.estimates(60.0).range[0] == pytest.approx(expected, abs=0.5)


def test_same_seed_identical_tracks_different_seed_different():
    targets = straight(nm_to_m(6), nm_to_m(-2), 5.0, 1.0)
    results = []
    for seed in (7, 7, 8):
        tracker = ArpaTracker(1, seed=seed)
        run(tracker, targets, scan_times(120.0))
        e = tracker.estimates(120.0)
        results.append((e.north[0], e.east[0], e.course[0], e.speed[0], e.dcpa[0], e.own_speed))
    assert results[0] == results[1]
    assert all(a != c for a, c in zip(results[0], results[2]))


def test_copy_of_the_tracker_continues_identically():
    targets = straight(nm_to_m(6), nm_to_m(-2), 5.0, 1.0)
    tracker = ArpaTracker(1, seed=3)
    run(tracker, targets, scan_times(60.0))
    twin = copy.deepcopy(tracker)
    later = [t + 62.5 for t in scan_times(60.0)]
    run(tracker, targets, later)
    run(twin, targets, later)
    a, b = tracker.estimates(130.0), twin.estimates(130.0)
    assert (a.north[0], a.speed[0], a.dcpa[0]) == (b.north[0], b.speed[0], b.dcpa[0])


def test_scans_follow_the_scan_period_not_the_observation_step():
    tracker = ArpaTracker(1, seed=0)
    scanned = [tracker.observe(float(t), own_at(t), [5000.0], [0.0], [True]) for t in range(11)]
    # grid 0, 2.5, 5, 7.5, 10 -> first observation at or after each grid time
    assert [t for t, s in enumerate(scanned) if s] == [0, 3, 5, 8, 10]
    coarse = ArpaTracker(1, seed=0)
    assert all(coarse.observe(5.0 * t, own_at(5.0 * t), [5000.0], [0.0], [True]) for t in range(4))


def test_time_going_backwards_is_refused():
    tracker = ArpaTracker(1, seed=0)
    tracker.observe(10.0, own_at(10.0), [5000.0], [0.0], [True])
    with pytest.raises(ValueError, match="before the previous"):
        tracker.observe(5.0, own_at(5.0), [5000.0], [0.0], [True])


def test_between_scans_estimates_move_linearly_without_filter_steps():
    tracker = ArpaTracker(1, seed=0)
    targets = straight(nm_to_m(5), 0.0, 5.0, math.pi / 2)
    run(tracker, targets, scan_times(100.0))
    x_before, P_before = tracker.filter.x.copy(), tracker.filter.P.copy()
    e1, e2 = tracker.estimates(101.0), tracker.estimates(102.0)
    assert np.array_equal(tracker.filter.x, x_before) and np.array_equal(tracker.filter.P, P_before)
    assert e2.east[0] - e1.east[0] == pytest.approx(e1.veast[0] * 1.0)


def test_the_picture_is_the_kinematics_of_the_last_filter_state():
    """The per-step extrapolation is written out over preallocated arrays; it must be exactly
    the relative motion of navgame.models.kinematics (approaching, receding, lost slots)."""
    tracker = ArpaTracker(4, seed=6)

    def targets(t):
        return (np.array([nm_to_m(6) - 4.0 * t, nm_to_m(1), -nm_to_m(2), nm_to_m(3)]),
                np.array([0.0, 2.0 * t - nm_to_m(2), nm_to_m(4) + 3.0 * t, 0.0]))
    run(tracker, targets, scan_times(100.0), present=lambda t: [True, True, True, t < 50.0])
    assert tracker.status.tolist() == [2, 2, 2, 4]
    t = 101.0
    est = tracker.estimates(t)
    x, age = tracker.filter.x, t - 100.0
    course, speed = course_speed(x[:, 2], x[:, 3])
    own_vn, own_ve = velocity(est.own_speed, est.own_course)
    own_age = t - tracker.own_time
    own_n, own_e = tracker.own_fix.north + own_vn * own_age, tracker.own_fix.east + own_ve * own_age
    rel_n, rel_e = x[:, 0] + x[:, 2] * age - own_n, x[:, 1] + x[:, 3] * age - own_e
    rel_vn, rel_ve = est.relative_velocity()
    range_, bearing = range_bearing(rel_n, rel_e)
    dcpa, tcpa = dcpa_tcpa(rel_n, rel_e, rel_vn, rel_ve)
    active = slice(0, 3)
    for name, expected in (("range", range_), ("bearing", bearing), ("dcpa", dcpa), ("tcpa", tcpa),
                           ("course", course), ("speed", speed)):
        assert np.array_equal(getattr(est, name)[active], expected[active]), name
        assert getattr(est, name)[3] == 0.0
    assert (tcpa[:3] > 0).any() and (tcpa[:3] == 0).any()        # approaching and receding


def test_own_motion_damping_averages_noise_and_wraps_through_north():
    p = SensorParameters(gyro_sigma=math.radians(1.0), log_sigma=knots_to_mps(1.0))
    raw = ArpaTracker(1, sensors=p, tracking=TrackerParameters(own_course_time_constant=0.0,
                                                               own_speed_time_constant=0.0), seed=1)
    damped = ArpaTracker(1, sensors=p, seed=1)
    errs = {"raw": [], "damped": []}
    for i in range(400):
        t = 2.5 * i
        fix = ShipFix(0.0, 0.0, math.radians(0.05), 5.0)           # course just east of north
        for name, tracker in (("raw", raw), ("damped", damped)):
            tracker.observe(t, fix, [1000.0], [0.0], [True])
            if i > 100:
                errs[name].append((wrap_to_pi(tracker.own_measured_course - fix.course),
                                   tracker.own_measured_speed - 5.0))
    raw_err, damped_err = np.array(errs["raw"]), np.array(errs["damped"])
    assert raw_err.std(axis=0)[0] == pytest.approx(math.radians(1.0), rel=0.15)
    assert np.all(damped_err.std(axis=0) < 0.4 * raw_err.std(axis=0))
    assert abs(damped_err[:, 0].mean()) < math.radians(0.2)        # no wrap-around artefact


def _turning_target(t):
    """10 kn on 000 until 300 s, then 1 deg/s to starboard onto 060 (60 s), then straight."""
    speed, rate = knots_to_mps(10.0), math.radians(1.0)
    start = np.array([0.0, nm_to_m(5.0)])
    if t <= 300.0:
        return start + [speed * t, 0.0], 0.0
    turn = min(t - 300.0, 60.0)
    p = start + [speed * 300.0, 0.0] + speed / rate * np.array([math.sin(rate * turn),
                                                                   1.0 - math.cos(rate * turn)])
    course = rate * turn
    return p + speed * max(t - 360.0, 0.0) * np.array([math.cos(course), math.sin(course)]), course


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_manoeuvre_detector_follows_a_turning_target(seed):
    def course_error(params):
        tracker = ArpaTracker(1, tracking=params, seed=seed)
        for t in scan_times(420.0):
            p, _ = _turning_target(t)
            tracker.observe(t, own_at(t), [p[0]], [p[1]], [True])
        return abs(math.degrees(wrap_to_pi(tracker.estimates(420.0).course[0] - math.radians(60.0))))
    adaptive = course_error(TrackerParameters())
    fixed = course_error(TrackerParameters(manoeuvre_process_noise=TrackerParameters().process_noise))
    assert adaptive < 15.0 < fixed


@pytest.mark.parametrize("name,value", [("process_noise", 0.0), ("manoeuvre_process_noise", 1e-6),
                                        ("hits_to_confirm", 0), ("hits_to_confirm", 2.5),
                                        ("misses_to_lose", 11), ("miss_window", 0),
                                        ("own_speed_time_constant", -1.0),
                                        ("target_course_bias", float("nan")),
                                        ("initial_velocity_sigma", 0.0)])
def test_invalid_tracker_parameters_raise_value_error_naming_them(name, value):
    with pytest.raises(ValueError, match=name):
        TrackerParameters(**{name: value})


def test_target_arrays_must_fill_the_capacity():
    with pytest.raises(ValueError, match="expected 2 target positions"):
        ArpaTracker(2).observe(0.0, own_at(0.0), [1.0], [1.0], [True])


def test_invalid_capacity_is_refused():
    with pytest.raises(ValueError, match="capacity"):
        ArpaTracker(0)


def _loop_schedule(first, scans, period, time):
    """The scan schedule rule, one period at a time (the reference for the computed one)."""
    while first + scans * period <= time + tracking.SCAN_TIME_TOLERANCE:
        scans += 1
    return scans


@pytest.mark.parametrize("period", [2.5, 0.1, 3.3, 7.0])
def test_the_computed_scan_schedule_is_the_one_period_at_a_time_rule(period):
    tracker = ArpaTracker(1, SensorParameters(scan_period=period), seed=1)
    times = [0.0, 0.05, 0.1, 0.2, 2.4999999, 2.5, 2.5000004, 3.0, 7.5, 7.7, 99.9, 100.0, 1234.5678]
    expected = 0
    for t in times:
        scanned = tracker.observe(t, own_at(t), [5000.0], [0.0], [True])
        if scanned:
            expected = _loop_schedule(0.0, expected, period, t)
        assert tracker.scans == expected, t


def test_a_long_gap_or_a_huge_time_does_not_stall_the_scan_schedule():
    """Found by fuzzing the FMU: one observation after a long gap (or at a time where one
    scan period is below the resolution of the time) counted the schedule on one period at a
    time, for hours or for ever. Now it is computed."""
    import time
    tracker = ArpaTracker(1, seed=1)
    start = time.perf_counter()
    assert tracker.observe(1e17, own_at(0.0), [5000.0], [0.0], [True])
    assert tracker.observe(1e17 + 16.0, own_at(0.0), [5000.0], [0.0], [True])
    assert tracker.observe(2e17, own_at(0.0), [5000.0], [0.0], [True])
    assert tracker.observe(2e17 + 64.0, own_at(0.0), [5000.0], [0.0], [True])   # still scanning
    assert time.perf_counter() - start < 1.0
    assert tracker.status[0] == TrackStatus.TRACKED                  # four scans, four hits


def test_a_scan_period_below_the_radar_minimum_is_refused():
    with pytest.raises(ValueError, match="scan_period"):
        SensorParameters(scan_period=5e-324)
    with pytest.raises(ValueError, match="scan_period"):
        SensorParameters(scan_period=0.05)
    assert SensorParameters(scan_period=0.1).scan_period == 0.1
