"""Measurement models of the own ship's navigation sensors: radar, gyrocompass and log.

Each sensor reports the true value plus a constant bias and a zero-mean Gaussian error::

    range_m    = max(0, D_k + b_D + sigma_D w_1)          radar range D_k
    bearing_m  = N_k + b_N + sigma_N w_2   (mod 2 pi)     radar true bearing N_k
    course_m   = psi_0 + b_psi + sigma_psi w_3 (mod 2 pi) gyro (own course psi_0)
    speed_m    = max(0, V_0 + b_V + sigma_V w_4)           log (own speed V_0)

with ``w_i ~ N(0, 1)`` independent. The default sigmas take the permissible sensor errors of
Lisowski 2023, §4.2 (log 0.5 kn, gyrocompass 0.5 deg, radar range 0.05 nm, bearing 0.25 deg) as
95 % bounds and halve them (docs/architecture.md §4). Biases default to zero; they exist for the
sensitivity studies of the article's §4.2 (errors delta V_0, delta psi_0, delta D_k, delta N_k).

Every random draw of a :class:`SensorSuite` comes from its one ``numpy.random.Generator``, in
a fixed order per scan (gyro, log, then range, bearing and detection for *every* slot, present
or not), so the same seed gives the same measurements and one target's noise does not depend on
which other targets are present.

>>> suite = SensorSuite(SensorParameters(), seed=1)
>>> course, speed = suite.measure_own_motion(0.5, 6.0)
>>> abs(course - 0.5) < 0.05 and abs(speed - 6.0) < 1.0
True
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np

from .kinematics import range_bearing
from .units import knots_to_mps, nm_to_m

#: Permissible sensor errors of Lisowski 2023, §4.2, read as 95 % bounds (SI units).
PERMISSIBLE_ERROR_95 = {
    "log": knots_to_mps(0.5),
    "gyro": math.radians(0.5),
    "radar_range": nm_to_m(0.05),
    "radar_bearing": math.radians(0.25),
}
#: sigma = half the 95 % bound (1.96 sigma rounded to 2 sigma, docs/architecture.md §4).
SIGMA_PER_95_BOUND = 0.5
#: Shortest radar scan period (s): an antenna at 600 rpm, ten times faster than any marine radar.
MIN_SCAN_PERIOD = 0.1


@dataclass(frozen=True)
class SensorParameters:
    """Errors, scan period and range of the own ship's sensors (SI units).

    Parameters
    ----------
    range_sigma, bearing_sigma : float
        Standard deviation of the radar range (m) and true bearing (rad) error.
    gyro_sigma, log_sigma : float
        Standard deviation of the gyro course (rad) and log speed (m/s) error.
    range_bias, bearing_bias, gyro_bias, log_bias : float
        Constant error added to each measurement (m, rad, rad, m/s).
    scan_period : float
        Time between radar scans (s); 2.5 s is an antenna at 24 rpm.
    max_range : float
        Radar tracking range (m); targets farther away are not detected.
    detection_probability : float
        Probability that a target within range is detected on a scan (1 = always).
    """

    range_sigma: float = SIGMA_PER_95_BOUND * PERMISSIBLE_ERROR_95["radar_range"]
    bearing_sigma: float = SIGMA_PER_95_BOUND * PERMISSIBLE_ERROR_95["radar_bearing"]
    gyro_sigma: float = SIGMA_PER_95_BOUND * PERMISSIBLE_ERROR_95["gyro"]
    log_sigma: float = SIGMA_PER_95_BOUND * PERMISSIBLE_ERROR_95["log"]
    range_bias: float = 0.0
    bearing_bias: float = 0.0
    gyro_bias: float = 0.0
    log_bias: float = 0.0
    scan_period: float = 2.5
    max_range: float = nm_to_m(12.0)
    detection_probability: float = 1.0

    def __post_init__(self):
        rules = {
            "range_sigma": (lambda v: v >= 0.0, "must be >= 0"),
            "bearing_sigma": (lambda v: v >= 0.0, "must be >= 0"),
            "gyro_sigma": (lambda v: v >= 0.0, "must be >= 0"),
            "log_sigma": (lambda v: v >= 0.0, "must be >= 0"),
            "scan_period": (lambda v: v >= MIN_SCAN_PERIOD, f"must be >= {MIN_SCAN_PERIOD:g} s"),
            "max_range": (lambda v: v > 0.0, "must be > 0"),
            "detection_probability": (lambda v: 0.0 < v <= 1.0, "must be in (0, 1]"),
        }
        for field in fields(self):
            value = getattr(self, field.name)
            ok, rule = rules.get(field.name, (lambda v: True, "must be a number"))
            if not isinstance(value, (int, float)) or not math.isfinite(value) or not ok(value):
                raise ValueError(f"sensor parameter {field.name} = {value!r}: {rule} and finite")


class RadarScan(NamedTuple):
    """One radar scan over all slots: which were detected and their measured range/bearing."""

    detected: np.ndarray   # bool, per slot
    range: np.ndarray      # m, per slot (meaningful where detected)
    bearing: np.ndarray    # rad in [0, 2 pi), per slot (meaningful where detected)


class SensorSuite:
    """Radar, gyro and log of the own ship; all errors from one seeded ``Generator``.

    Parameters
    ----------
    params : SensorParameters
        Sigmas, biases, scan period, range.
    seed : int or numpy.random.SeedSequence
        Seed of the generator (a non-negative integer).
    """

    def __init__(self, params: SensorParameters, seed):
        if isinstance(seed, (int, np.integer)) and seed < 0:
            raise ValueError(f"seed = {seed!r}: must be >= 0")
        self.params = params
        self.rng = np.random.default_rng(seed)

    def measure_own_motion(self, course: float, speed: float) -> tuple[float, float]:
        """Gyro course (rad in [0, 2 pi)) and log speed (m/s, >= 0) of the own ship.

        ``course_m = psi_0 + b_psi + sigma_psi w``, ``speed_m = max(0, V_0 + b_V + sigma_V w')``.
        """
        p = self.params
        w = self.rng.standard_normal(2)
        measured_course = (course + p.gyro_bias + p.gyro_sigma * float(w[0])) % (2.0 * math.pi)
        measured_speed = max(0.0, speed + p.log_bias + p.log_sigma * float(w[1]))
        return measured_course, measured_speed

    def scan_radar(self, rel_north, rel_east, present) -> RadarScan:
        """Measure every slot's relative position (target minus own, m) on one scan.

        A slot is detected when it is ``present``, its true range is within ``max_range`` and a
        uniform draw falls below ``detection_probability``. Range and bearing follow the module
        equations; the draws are made for every slot so the stream does not depend on presence.
        """
        p = self.params
        true_range, true_bearing = range_bearing(rel_north, rel_east)
        n = true_range.shape[0]
        w = self.rng.standard_normal((2, n))
        u = self.rng.random(n)
        detected = (np.asarray(present, bool) & (true_range <= p.max_range)
                    & (u < p.detection_probability))
        measured_range = np.maximum(true_range + p.range_bias + p.range_sigma * w[0], 0.0)
        measured_bearing = np.mod(true_bearing + p.bearing_bias + p.bearing_sigma * w[1], 2.0 * np.pi)
        return RadarScan(detected, measured_range, measured_bearing)
