"""ARPA target tracking: one Kalman filter per target, track management, CPA estimates.

Filter (per target, filterpy ``KalmanFilter``)
    Nearly-constant-velocity model in the local frame, state ``x = [n, e, v_n, v_e]`` (m, m/s)
    over ground. Between scans ``dt`` apart (Bar-Shalom, Li & Kirubarajan 2001, *Estimation with
    Applications to Tracking and Navigation*, §6.2.2, continuous white-noise acceleration of
    power spectral density ``q``)::

        F = [[I, dt I], [0, I]]
        Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]

    Measurement: the radar's polar ``(r, b)`` converted to the target's position, the own ship's
    position being GPS (= true position here)::

        z = [n_0 + r cos b, e_0 + r sin b],   H = [I, 0]
        R = J diag(sigma_r^2, sigma_b^2) J^T,   J = [[cos b, -r sin b], [sin b, r cos b]]

    the first-order converted-measurement covariance (ibid. §1.4.2, "Conversion of
    measurements"). A missed scan is ``update(None)``: the prior becomes the posterior.

Process noise tuning
    ``q = 2e-4 m^2/s^3`` by default. That is far below the usual 0.01-0.05 m^2/s^3 because the
    IMO MSC.192(79) accuracy after 3 min (TCPA 0.5 min at TCPA ~ 21 min, true speed 0.5 kn) needs
    the radial velocity to ~0.1 m/s (1 sigma) from range errors of sigma 46 m: the filter must
    remember ~3 min of scans. With q = 1e-3 the 3-min TCPA already fails, with q = 0.01 the
    velocity sigma is ~0.3 m/s (the measured table is docs/tracker_accuracy.md). A low q makes a
    target's manoeuvre slow to show, so a manoeuvre detector switches to
    ``q_m = manoeuvre_process_noise`` = 0.05 m^2/s^3 (Bar-Shalom et al. §11.2-11.3, "noise level
    switching"): the fading-memory sum of the normalised innovation squared
    ``eps = y^T S^-1 y``, ``s_k = rho s_{k-1} + eps_k`` (rho = 0.8), is approximately
    ``chi^2_d / (1 + rho)`` with ``d = n_z (1 + rho) / (1 - rho) = 18`` degrees of freedom; above
    ``manoeuvre_threshold`` (default: the 1 - 1e-5 point, 30.93; measured: one false alarm in
    8 x 10^4 scans of a steady target) the filter uses ``q_m`` until ``s`` falls back below its mean
    ``n_z / (1 - rho) = 10``. A 60 deg turn of a 10 kn target is then followed to within ~10 deg
    of the new course 30-60 s after the turn (without the detector: ~45 deg and ~30 deg).

Track management (per slot)
    Association is **by slot**: the simulation knows which target is which, so the measurement
    in slot k always belongs to track k (no gating or data association; a real ARPA must solve
    that problem, this one does not model it). Status codes (:class:`TrackStatus`):
    0 none (never detected), 1 acquiring (fewer than ``hits_to_confirm`` = 4 detections since
    acquisition), 2 tracked, 3 coasting (the last scan was missed, the track is extrapolated),
    4 lost (``misses_to_lose`` = 5 of the last ``miss_window`` = 10 scans since acquisition
    missed; the filter is dropped). A target detected in a slot that is none or lost is
    acquired: a new filter starts from that measurement with zero velocity and
    ``initial_velocity_sigma``. A slot whose target is not ``present`` (or out of range, or not
    detected) simply misses scans: the radar cannot tell "gone" from "not seen".

Own-ship motion and reported estimates
    The own ship's course and speed are the gyro and log readings, damped by an exponential
    average with a growing-memory start (Brown's smoothing)::

        xbar_k = xbar_{k-1} + a_k (x_k - xbar_{k-1}),   a_k = max(1/k, 1 - exp(-dt/tau))

    (course differences wrapped to (-pi, pi]; ``tau = 0`` reports the raw reading). Gyro and
    log *biases* pass through unchanged, so they propagate into the relative motion, DCPA and
    TCPA as in a real ARPA. Reported per track: position, true course and speed of the filter
    (plus ``target_course_bias`` / ``target_speed_bias``, the article's delta psi_k, delta V_k
    of §4.2), range and bearing from the own ship, and DCPA/TCPA of the relative velocity
    ``v_k(reported) - v_0(measured)`` (:mod:`navgame.models.kinematics`).

Filters are stepped only on radar scans (every ``scan_period``, at the first observation at or
after each scan time); :meth:`ArpaTracker.estimates` extrapolates the last filter state to any
time along the estimated velocity (the filter's own prediction, without covariance).

>>> tracker = ArpaTracker(1, seed=3)
>>> own = ShipFix(north=0.0, east=0.0, course=0.0, speed=5.0)
>>> for i in range(8):
...     _ = tracker.observe(2.5 * i, own._replace(north=12.5 * i), [9000.0], [0.0], [True])
>>> TrackStatus(int(tracker.status[0])).name
'TRACKED'
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, fields
from enum import IntEnum
from typing import NamedTuple

import numpy as np
from filterpy.common import Q_continuous_white_noise
from filterpy.kalman import KalmanFilter

from .kinematics import course_speed, dcpa_tcpa, range_bearing, velocity
from .sensors import SensorParameters, SensorSuite
from .units import knots_to_mps, wrap_to_2pi, wrap_to_pi

#: Fading factor rho of the manoeuvre detector's NIS sum.
MANOEUVRE_MEMORY = 0.8
#: Measurement dimension n_z (north, east).
MEASUREMENT_DIM = 2
#: Mean of the fading NIS sum without manoeuvre, n_z / (1 - rho).
NIS_SUM_MEAN = MEASUREMENT_DIM / (1.0 - MANOEUVRE_MEMORY)
#: 1 - 1e-5 point of chi^2 with n_z (1+rho)/(1-rho) = 18 dof, divided by (1 + rho).
DEFAULT_MANOEUVRE_THRESHOLD = 30.9349
#: Floor on the converted measurement variance (m^2), keeps S invertible for noise-free radars.
MIN_MEASUREMENT_VARIANCE = 1e-6
#: Observations this close (s) before a scheduled scan time count as on it.
SCAN_TIME_TOLERANCE = 1e-6


class TrackStatus(IntEnum):
    """Status code of a track slot (the FMU's ``track[k].status``)."""

    NONE = 0
    ACQUIRING = 1
    TRACKED = 2
    COASTING = 3
    LOST = 4


#: Statuses whose slot carries estimates (the others report zeros).
ACTIVE_STATUSES = (TrackStatus.ACQUIRING, TrackStatus.TRACKED, TrackStatus.COASTING)


@dataclass(frozen=True)
class TrackerParameters:
    """Tuning and track-management rules of the tracker (SI units).

    Parameters
    ----------
    process_noise : float
        q, power spectral density of the white-noise acceleration (m^2/s^3).
    manoeuvre_process_noise : float
        q_m used while the manoeuvre detector is on (m^2/s^3); equal to ``process_noise``
        disables the detector's effect.
    manoeuvre_threshold : float
        Threshold on the fading-memory NIS sum that switches to ``manoeuvre_process_noise``.
    initial_velocity_sigma : float
        Standard deviation of the velocity of a newly acquired track (m/s), mean zero.
    hits_to_confirm : int
        Detections since acquisition after which a track is ``TRACKED``.
    miss_window, misses_to_lose : int
        A track is lost when ``misses_to_lose`` of its last ``miss_window`` scans were missed.
    own_course_time_constant, own_speed_time_constant : float
        Time constants tau (s) of the damping of the gyro and log readings; 0 = raw reading.
    target_course_bias, target_speed_bias : float
        Added to every reported target course (rad) and speed (m/s), and used in the reported
        DCPA/TCPA: the errors delta psi_k, delta V_k of Lisowski 2023, §4.2.
    """

    process_noise: float = 2e-4
    manoeuvre_process_noise: float = 0.05
    manoeuvre_threshold: float = DEFAULT_MANOEUVRE_THRESHOLD
    initial_velocity_sigma: float = knots_to_mps(15.0)
    hits_to_confirm: int = 4
    miss_window: int = 10
    misses_to_lose: int = 5
    own_course_time_constant: float = 10.0
    own_speed_time_constant: float = 60.0
    target_course_bias: float = 0.0
    target_speed_bias: float = 0.0

    def __post_init__(self):
        positive = (lambda v: v > 0.0, "must be > 0")
        non_negative = (lambda v: v >= 0.0, "must be >= 0")
        rules = {
            "process_noise": positive,
            "manoeuvre_process_noise": (lambda v: v >= self.process_noise, "must be >= process_noise"),
            "manoeuvre_threshold": positive,
            "initial_velocity_sigma": positive,
            "hits_to_confirm": (lambda v: v >= 1, "must be an integer >= 1"),
            "miss_window": (lambda v: v >= 1, "must be an integer >= 1"),
            "misses_to_lose": (lambda v: 1 <= v <= self.miss_window,
                               "must be an integer in [1, miss_window]"),
            "own_course_time_constant": non_negative,
            "own_speed_time_constant": non_negative,
        }
        integers = {"hits_to_confirm", "miss_window", "misses_to_lose"}
        for field in fields(self):
            value = getattr(self, field.name)
            ok, rule = rules.get(field.name, (lambda v: True, "must be a number"))
            is_number = isinstance(value, (int, np.integer) if field.name in integers
                                   else (int, float, np.integer, np.floating))
            if (not is_number or isinstance(value, bool) or not math.isfinite(value)
                    or not ok(value)):
                raise ValueError(f"tracker parameter {field.name} = {value!r}: {rule} and finite")


class ShipFix(NamedTuple):
    """The own ship's true position (GPS), course and speed at one instant (SI)."""

    north: float
    east: float
    course: float
    speed: float


@dataclass(frozen=True)
class TrackEstimates:
    """The tracker's picture at one time: one entry per slot, zeros where no track is active.

    ``vnorth``/``veast``/``course``/``speed`` are the *reported* target motion (biases
    included); ``own_course``/``own_speed`` the damped gyro/log readings the relative motion
    uses.
    """

    time: float
    status: np.ndarray
    north: np.ndarray
    east: np.ndarray
    vnorth: np.ndarray
    veast: np.ndarray
    range: np.ndarray
    bearing: np.ndarray
    course: np.ndarray
    speed: np.ndarray
    dcpa: np.ndarray
    tcpa: np.ndarray
    own_course: float
    own_speed: float

    def relative_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Relative velocity ``v_k - v_0`` (north, east; m/s) the DCPA/TCPA were computed from."""
        own_vn, own_ve = velocity(self.own_speed, self.own_course)
        return self.vnorth - own_vn, self.veast - own_ve


def cv_transition(dt: float) -> np.ndarray:
    """State transition ``F = [[I, dt I], [0, I]]`` of the constant-velocity model.

    >>> cv_transition(2.0) @ np.array([0.0, 0.0, 1.0, -1.0])
    array([ 2., -2.,  1., -1.])
    """
    F = np.eye(4)
    F[0, 2] = F[1, 3] = dt
    return F


def cv_process_noise(dt: float, q: float) -> np.ndarray:
    """Discretised continuous white-noise acceleration ``Q`` for state ``[n, e, v_n, v_e]``.

    ``Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]`` (Bar-Shalom et al. 2001, eq. 6.2.2-12).

    >>> cv_process_noise(3.0, 1.0)[[0, 0, 2], [0, 2, 2]]
    array([9. , 4.5, 3. ])
    """
    return Q_continuous_white_noise(dim=2, dt=dt, spectral_density=q, block_size=2,
                                    order_by_dim=False)


def converted_measurement_covariance(range_, bearing, range_sigma, bearing_sigma) -> np.ndarray:
    """Covariance of a polar measurement converted to north/east, shape ``(..., 2, 2)``.

    First-order conversion ``R = J diag(sigma_r^2, sigma_b^2) J^T`` with the Jacobian
    ``J = d(n, e)/d(r, b) = [[cos b, -r sin b], [sin b, r cos b]]`` at the measured ``(r, b)``
    (Bar-Shalom et al. 2001, §1.4.2)::

        R_nn = sigma_r^2 cos^2 b + r^2 sigma_b^2 sin^2 b
        R_ee = sigma_r^2 sin^2 b + r^2 sigma_b^2 cos^2 b
        R_ne = (sigma_r^2 - r^2 sigma_b^2) sin b cos b

    >>> np.round(converted_measurement_covariance(np.array([100.0]), np.array([0.0]), 2.0, 0.01)[0], 3)
    array([[4., 0.],
           [0., 1.]])
    """
    range_ = np.asarray(range_, float)
    cos_b, sin_b = np.cos(bearing), np.sin(bearing)
    var_r = range_sigma * range_sigma
    var_t = (range_ * bearing_sigma) ** 2                      # cross-range variance r^2 sigma_b^2
    R = np.empty(range_.shape + (2, 2))
    R[..., 0, 0] = var_r * cos_b ** 2 + var_t * sin_b ** 2 + MIN_MEASUREMENT_VARIANCE
    R[..., 1, 1] = var_r * sin_b ** 2 + var_t * cos_b ** 2 + MIN_MEASUREMENT_VARIANCE
    R[..., 0, 1] = R[..., 1, 0] = (var_r - var_t) * sin_b * cos_b
    return R


def track_status(hits: int, history, params: TrackerParameters) -> TrackStatus:
    """Status of an existing track from its detections since acquisition.

    ``history`` holds the outcome (True = detected) of its last ``miss_window`` scans.

    >>> p = TrackerParameters()
    >>> track_status(4, [True] * 4, p).name, track_status(4, [True] * 4 + [False], p).name
    ('TRACKED', 'COASTING')
    >>> track_status(5, [True] * 5 + [False] * 5, p).name
    'LOST'
    """
    if list(history).count(False) >= params.misses_to_lose:
        return TrackStatus.LOST
    if not history[-1]:
        return TrackStatus.COASTING
    return TrackStatus.TRACKED if hits >= params.hits_to_confirm else TrackStatus.ACQUIRING


def inverse_2x2(S: np.ndarray) -> np.ndarray:
    """Closed-form inverse of a 2x2 matrix, ``S^-1 = [[d, -b], [-c, a]] / (ad - bc)``.

    Given to filterpy as ``KalmanFilter.inv`` (its hook for the innovation-covariance
    inverse): measured 2.7 us against 7.9 us for ``numpy.linalg.inv`` on a 2x2, and 46 us
    against 59 us for one whole ``KalmanFilter.update``.
    """
    a, b, c, d = S[0, 0], S[0, 1], S[1, 0], S[1, 1]
    return np.array([[d, -b], [-c, a]]) / (a * d - b * c)


class Track:
    """One target's Kalman filter with its scan history and manoeuvre detector."""

    def __init__(self, time: float, z: np.ndarray, R: np.ndarray, params: TrackerParameters):
        kf = KalmanFilter(dim_x=4, dim_z=MEASUREMENT_DIM)
        kf.x = np.array([[z[0]], [z[1]], [0.0], [0.0]])
        kf.P = np.zeros((4, 4))
        kf.P[:2, :2] = R
        kf.P[2, 2] = kf.P[3, 3] = params.initial_velocity_sigma ** 2
        kf.H = np.hstack([np.eye(2), np.zeros((2, 2))])
        kf.R = R
        kf.inv = inverse_2x2
        self.kf = kf
        self.time = time
        self.hits = 1
        self.history: deque[bool] = deque([True], maxlen=params.miss_window)
        self.nis_sum = NIS_SUM_MEAN
        self.manoeuvring = False

    def predict(self, time: float, F: np.ndarray, Q: np.ndarray) -> None:
        """Propagate the filter to ``time`` with the matrices of ``dt = time - self.time``."""
        kf = self.kf
        kf.F, kf.Q = F, Q
        # x = F x,  P = F P F^T + Q
        kf.predict()
        self.time = time

    def update(self, z: np.ndarray, R: np.ndarray, params: TrackerParameters) -> None:
        """Correct with a detection and run the manoeuvre detector."""
        kf = self.kf
        kf.R = R
        # y = z - H x,  S = H P H^T + R,  K = P H^T S^-1,  x = x + K y,  P = (I-KH) P (I-KH)^T + K R K^T
        kf.update(z)
        # eps = y^T S^-1 y  (normalised innovation squared)
        nis = float(kf.y[:, 0] @ kf.SI @ kf.y[:, 0])
        self.nis_sum = MANOEUVRE_MEMORY * self.nis_sum + nis
        if self.nis_sum > params.manoeuvre_threshold:
            self.manoeuvring = True
        elif self.nis_sum < NIS_SUM_MEAN:
            self.manoeuvring = False
        self.hits += 1
        self.history.append(True)

    def miss(self) -> None:
        """Record a missed scan: ``update(None)`` keeps the prediction as the posterior."""
        self.kf.update(None)
        self.history.append(False)


class OwnMotionEstimate:
    """Damped gyro course and log speed (module docstring: Brown's smoothing)."""

    def __init__(self, course_time_constant: float, speed_time_constant: float):
        self.course_time_constant = course_time_constant
        self.speed_time_constant = speed_time_constant
        self.course = 0.0
        self.speed = 0.0
        self.samples = 0
        self.time = 0.0

    @staticmethod
    def _gain(samples: int, dt: float, time_constant: float) -> float:
        """``a_k = max(1/k, 1 - exp(-dt/tau))``; 1 for tau = 0."""
        if time_constant <= 0.0:
            return 1.0
        return max(1.0 / samples, -math.expm1(-dt / time_constant))

    def update(self, time: float, course: float, speed: float) -> None:
        """Fold in one gyro/log reading taken at ``time``."""
        self.samples += 1
        dt = time - self.time
        a_course = self._gain(self.samples, dt, self.course_time_constant)
        a_speed = self._gain(self.samples, dt, self.speed_time_constant)
        self.course = wrap_to_2pi(self.course + a_course * wrap_to_pi(course - self.course))
        self.speed += a_speed * (speed - self.speed)
        self.time = time


class ArpaTracker:
    """Radar, gyro, log and one Kalman filter per target slot (module docstring).

    Parameters
    ----------
    capacity : int
        Number of target slots.
    sensors : SensorParameters, optional
        Sensor errors, scan period and range (defaults of DESIGN.md §4).
    tracking : TrackerParameters, optional
        Filter tuning and track-management rules.
    seed : int
        Seed of the one random generator behind every sensor error.
    """

    def __init__(self, capacity: int, sensors: SensorParameters | None = None,
                 tracking: TrackerParameters | None = None, seed: int = 0):
        if not isinstance(capacity, (int, np.integer)) or capacity < 1:
            raise ValueError(f"capacity = {capacity!r}: must be an integer >= 1")
        self.capacity = int(capacity)
        self.sensor_params = sensors if sensors is not None else SensorParameters()
        self.params = tracking if tracking is not None else TrackerParameters()
        self.sensors = SensorSuite(self.sensor_params, seed)
        self.own_motion = OwnMotionEstimate(self.params.own_course_time_constant,
                                            self.params.own_speed_time_constant)
        self.tracks: list[Track | None] = [None] * self.capacity
        self.status = np.zeros(self.capacity, dtype=np.int64)
        self._state = np.zeros((self.capacity, 4))      # filter x at the last scan, per slot
        self._state_time = np.zeros(self.capacity)
        self._matrices: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = {}
        self.own_fix = ShipFix(0.0, 0.0, 0.0, 0.0)
        self.own_time = 0.0
        self.first_scan_time: float | None = None
        self.scans = 0

    # -- scheduling ----------------------------------------------------------------------
    @property
    def next_scan_time(self) -> float | None:
        """Time of the next scheduled scan (None before the first observation)."""
        if self.first_scan_time is None:
            return None
        return self.first_scan_time + self.scans * self.sensor_params.scan_period

    def observe(self, time: float, own: ShipFix, target_north, target_east, target_present) -> bool:
        """Take the situation at ``time``; scan the radar if a scan is due. Returns whether it did.

        The first observation scans; later scans follow on the grid
        ``first_scan_time + m * scan_period``, each at the first observation at or after its
        scheduled time (so observations coarser than the scan period scan every time).
        """
        if self.first_scan_time is not None and time < self.own_time - SCAN_TIME_TOLERANCE:
            raise ValueError(f"observation at t = {time!r} s is before the previous one at "
                             f"t = {self.own_time!r} s (restore a saved state to go back)")
        self.own_fix, self.own_time = own, time
        if self.first_scan_time is None:
            self.first_scan_time = time
        if time < self.next_scan_time - SCAN_TIME_TOLERANCE:
            return False
        self.scan(time, own, target_north, target_east, target_present)
        self.scans = self._scans_after(time)
        return True

    def _scans_after(self, time: float) -> int:
        """The smallest m > ``scans`` with ``first_scan_time + m * scan_period > time`` (+ tol).

        Computed, then corrected by at most a few steps for rounding, instead of counted one
        scan period at a time: a long step (or a large time, where one scan period is below the
        resolution of ``first_scan_time + m * scan_period``) would otherwise never end.
        """
        period = self.sensor_params.scan_period
        limit = time + SCAN_TIME_TOLERANCE
        first = self.first_scan_time
        scans = max(self.scans + 1, math.floor((limit - first) / period))
        for _ in range(3):
            if first + scans * period > limit:
                break
            scans += 1
        return scans

    # -- one radar scan ------------------------------------------------------------------
    def _transition(self, dt: float, q: float) -> tuple[np.ndarray, np.ndarray]:
        key = (round(dt, 9), q)
        matrices = self._matrices.get(key)
        if matrices is None:
            matrices = self._matrices[key] = (cv_transition(dt), cv_process_noise(dt, q))
        return matrices

    def scan(self, time: float, own: ShipFix, target_north, target_east, target_present) -> None:
        """One radar scan now: measure, then predict/update every slot's filter."""
        course, speed = self.sensors.measure_own_motion(own.course, own.speed)
        self.own_motion.update(time, course, speed)
        target_north = np.asarray(target_north, float)
        target_east = np.asarray(target_east, float)
        if target_north.shape != (self.capacity,) or target_east.shape != (self.capacity,):
            raise ValueError(f"expected {self.capacity} target positions, got "
                             f"{target_north.shape} north and {target_east.shape} east")
        radar = self.sensors.scan_radar(target_north - own.north, target_east - own.east,
                                        target_present)
        z_north = own.north + radar.range * np.cos(radar.bearing)
        z_east = own.east + radar.range * np.sin(radar.bearing)
        R = converted_measurement_covariance(radar.range, radar.bearing,
                                             self.sensor_params.range_sigma,
                                             self.sensor_params.bearing_sigma)
        for k in range(self.capacity):
            detected = bool(radar.detected[k])
            track = self.tracks[k]
            if track is None:
                if not detected:
                    continue
                track = self.tracks[k] = Track(time, (z_north[k], z_east[k]), R[k], self.params)
            else:
                q = (self.params.manoeuvre_process_noise if track.manoeuvring
                     else self.params.process_noise)
                track.predict(time, *self._transition(time - track.time, q))
                if detected:
                    track.update(np.array([z_north[k], z_east[k]]), R[k], self.params)
                else:
                    track.miss()
            self._record(k, track, time)

    def _record(self, k: int, track: Track, time: float) -> None:
        status = track_status(track.hits, track.history, self.params)
        self.status[k] = status
        if status == TrackStatus.LOST:
            self.tracks[k] = None
            self._state[k] = 0.0
        else:
            self._state[k] = track.kf.x[:, 0]
        self._state_time[k] = time

    # -- the picture -----------------------------------------------------------------------
    @property
    def own_measured_course(self) -> float:
        """Damped gyro course (rad) used for the relative motion."""
        return self.own_motion.course

    @property
    def own_measured_speed(self) -> float:
        """Damped log speed (m/s) used for the relative motion."""
        return self.own_motion.speed

    def estimates(self, time: float) -> TrackEstimates:
        """Every slot's track at ``time``, extrapolated from its last scan.

        The own ship is placed at its last GPS fix moved on by its measured velocity over
        ``time - own_time``; reported target motion includes the target course/speed biases.
        """
        x = self._state
        age = time - self._state_time
        north = x[:, 0] + x[:, 2] * age
        east = x[:, 1] + x[:, 3] * age
        course, speed = course_speed(x[:, 2], x[:, 3])
        course = np.mod(course + self.params.target_course_bias, 2.0 * np.pi)
        speed = np.maximum(speed + self.params.target_speed_bias, 0.0)
        vnorth, veast = velocity(speed, course)
        own_course, own_speed = self.own_motion.course, self.own_motion.speed
        own_vn, own_ve = velocity(own_speed, own_course)
        own_age = time - self.own_time
        rel_north = north - (self.own_fix.north + own_vn * own_age)
        rel_east = east - (self.own_fix.east + own_ve * own_age)
        range_, bearing = range_bearing(rel_north, rel_east)
        dcpa, tcpa = dcpa_tcpa(rel_north, rel_east, vnorth - own_vn, veast - own_ve)
        per_slot = dict(north=north, east=east, vnorth=vnorth, veast=veast, range=range_,
                        bearing=bearing, course=course, speed=speed, dcpa=dcpa, tcpa=tcpa)
        active = (self.status >= TrackStatus.ACQUIRING) & (self.status <= TrackStatus.COASTING)
        return TrackEstimates(time=time, status=self.status.copy(),
                              own_course=own_course, own_speed=own_speed,
                              **{name: np.where(active, values, 0.0)
                                 for name, values in per_slot.items()})
