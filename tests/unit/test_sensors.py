"""Radar, gyro and log measurement models: defaults, error statistics, biases, seeding."""
import doctest
import math

import numpy as np
import pytest

import navgame.models.sensors as sensors
from navgame.models.sensors import SensorParameters, SensorSuite
from navgame.models.units import knots_to_mps, nm_to_m

DRAWS = 20000


def test_doctests_run():
    result = doctest.testmod(sensors)
    assert result.failed == 0 and result.attempted > 0


def test_defaults_are_half_the_articles_permissible_errors():
    p = SensorParameters()
    assert p.log_sigma == pytest.approx(knots_to_mps(0.25))
    assert p.gyro_sigma == pytest.approx(math.radians(0.25))
    assert p.range_sigma == pytest.approx(nm_to_m(0.025))
    assert p.bearing_sigma == pytest.approx(math.radians(0.125))
    assert p.scan_period == 2.5 and p.max_range == pytest.approx(nm_to_m(12.0))
    assert (p.range_bias, p.bearing_bias, p.gyro_bias, p.log_bias) == (0.0, 0.0, 0.0, 0.0)


def _radar_errors(params, seed=11, n=DRAWS):
    suite = SensorSuite(params, seed)
    rel_n, rel_e = np.array([5000.0, -3000.0]), np.array([2000.0, 100.0])
    true_r, true_b = np.hypot(rel_n, rel_e), np.mod(np.arctan2(rel_e, rel_n), 2 * np.pi)
    scans = [suite.scan_radar(rel_n, rel_e, [True, True]) for _ in range(n)]
    dr = np.array([s.range for s in scans]) - true_r
    db = (np.array([s.bearing for s in scans]) - true_b + np.pi) % (2 * np.pi) - np.pi
    return dr, db


def _own_errors(params, course, speed, seed=12, n=DRAWS):
    suite = SensorSuite(params, seed)
    readings = np.array([suite.measure_own_motion(course, speed) for _ in range(n)])
    dc = (readings[:, 0] - course + np.pi) % (2 * np.pi) - np.pi
    return dc, readings[:, 1] - speed


def _assert_mean_std(errors, mean, sigma):
    # Mean within 4 standard errors, sample sigma within 4 % (DRAWS = 20000: se(s)/s ~ 0.5 %).
    assert abs(errors.mean() - mean) < 4 * sigma / math.sqrt(errors.size)
    assert errors.std(ddof=1) == pytest.approx(sigma, rel=0.04)


def test_radar_error_statistics_match_sigmas():
    p = SensorParameters()
    dr, db = _radar_errors(p)
    for k in range(2):
        _assert_mean_std(dr[:, k], 0.0, p.range_sigma)
        _assert_mean_std(db[:, k], 0.0, p.bearing_sigma)
    assert abs(np.corrcoef(dr[:, 0], db[:, 0])[0, 1]) < 0.05


def test_radar_biases_are_added():
    p = SensorParameters(range_bias=40.0, bearing_bias=math.radians(0.5))
    dr, db = _radar_errors(p)
    _assert_mean_std(dr[:, 0], 40.0, p.range_sigma)
    _assert_mean_std(db[:, 0], math.radians(0.5), p.bearing_sigma)


def test_gyro_and_log_error_statistics_and_biases():
    p = SensorParameters(gyro_bias=math.radians(-1.0), log_bias=knots_to_mps(0.3))
    dc, ds = _own_errors(p, course=math.radians(123.0), speed=6.0)
    _assert_mean_std(dc, math.radians(-1.0), p.gyro_sigma)
    _assert_mean_std(ds, knots_to_mps(0.3), p.log_sigma)


def test_noise_free_sensors_report_truth_plus_bias_exactly():
    p = SensorParameters(range_sigma=0, bearing_sigma=0, gyro_sigma=0, log_sigma=0,
                         range_bias=10.0, bearing_bias=0.01, gyro_bias=0.02, log_bias=0.5)
    suite = SensorSuite(p, seed=0)
    course, speed = suite.measure_own_motion(2 * math.pi - 0.01, 4.0)
    assert course == pytest.approx(0.01) and speed == pytest.approx(4.5)
    scan = suite.scan_radar(np.array([1000.0]), np.array([0.0]), [True])
    assert scan.range[0] == pytest.approx(1010.0) and scan.bearing[0] == pytest.approx(0.01)


def test_readings_stay_physical():
    p = SensorParameters(log_sigma=1.0, range_sigma=100.0)
    suite = SensorSuite(p, seed=5)
    speeds = [suite.measure_own_motion(6.2, 0.0)[1] for _ in range(200)]
    courses = [suite.measure_own_motion(6.28, 1.0)[0] for _ in range(200)]
    ranges = np.concatenate([suite.scan_radar(np.array([1.0]), np.array([0.0]), [True]).range
                             for _ in range(200)])
    assert min(speeds) == 0.0 and min(ranges) == 0.0
    assert all(0.0 <= c < 2 * math.pi for c in courses)


def test_detection_needs_presence_and_range():
    p = SensorParameters(max_range=nm_to_m(12.0))
    suite = SensorSuite(p, seed=1)
    rel_n = np.array([nm_to_m(5.0), nm_to_m(5.0), nm_to_m(11.99), nm_to_m(12.01)])
    scan = suite.scan_radar(rel_n, np.zeros(4), [True, False, True, True])
    assert scan.detected.tolist() == [True, False, True, False]


def test_detection_probability_is_honoured():
    suite = SensorSuite(SensorParameters(detection_probability=0.7), seed=2)
    hits = np.array([suite.scan_radar(np.array([100.0]), np.array([0.0]), [True]).detected[0]
                     for _ in range(5000)])
    assert hits.mean() == pytest.approx(0.7, abs=4 * math.sqrt(0.21 / 5000))


def test_same_seed_identical_different_seed_different():
    def readings(seed):
        suite = SensorSuite(SensorParameters(), seed)
        own = [suite.measure_own_motion(1.0, 5.0) for _ in range(10)]
        radar = [suite.scan_radar(np.array([3000.0]), np.array([400.0]), [True]) for _ in range(10)]
        return np.array(own), np.array([(s.range[0], s.bearing[0]) for s in radar])
    a, b, c = readings(3), readings(3), readings(4)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert not np.array_equal(a[0], c[0]) and not np.array_equal(a[1], c[1])


def test_a_slots_noise_does_not_depend_on_other_slots_presence():
    first = SensorSuite(SensorParameters(), seed=9).scan_radar(
        np.array([2000.0, 3000.0]), np.array([0.0, 0.0]), [True, True])
    second = SensorSuite(SensorParameters(), seed=9).scan_radar(
        np.array([2000.0, 3000.0]), np.array([0.0, 0.0]), [True, False])
    assert first.range[0] == second.range[0] and first.bearing[0] == second.bearing[0]


@pytest.mark.parametrize("name,value", [("range_sigma", -1.0), ("bearing_sigma", float("nan")),
                                        ("gyro_sigma", float("inf")), ("log_sigma", -0.1),
                                        ("scan_period", 0.0), ("max_range", -5.0),
                                        ("detection_probability", 0.0),
                                        ("detection_probability", 1.5), ("log_bias", float("nan"))])
def test_invalid_parameters_raise_value_error_naming_them(name, value):
    with pytest.raises(ValueError, match=name):
        SensorParameters(**{name: value})


def test_negative_seed_is_refused():
    with pytest.raises(ValueError, match="seed"):
        SensorSuite(SensorParameters(), seed=-1)
