"""ARPA target tracking: a Kalman filter per target slot, track management, CPA estimates.

Filter (per slot; all slots stepped together)
    The nearly-constant-velocity Kalman filter of :mod:`navgame.models.kalman` on the radar's
    converted measurements; ``filter_backend`` picks its implementation
    (:data:`~navgame.models.kalman.FILTER_BACKENDS`).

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
    ``v_k(reported) - v_0(measured)`` (the equations of :mod:`navgame.models.kinematics`).

Filters are stepped only on radar scans (every ``scan_period``, at the first observation at or
after each scan time); :meth:`ArpaTracker.estimates` extrapolates the last filter state to any
time along the estimated velocity (the filter's own prediction, without covariance). What does
not change between scans (reported course, speed and velocity, the relative velocity, which
slots are active) is computed once per scan; an extrapolation (:meth:`ArpaTracker.picture`) is
a few vectorised operations over all slots into preallocated arrays.

>>> tracker = ArpaTracker(1, seed=3)
>>> own = ShipFix(north=0.0, east=0.0, course=0.0, speed=5.0)
>>> for i in range(8):
...     _ = tracker.observe(2.5 * i, own._replace(north=12.5 * i), [9000.0], [0.0], [True])
>>> TrackStatus(int(tracker.status[0])).name
'TRACKED'
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from .kalman import (CV_MEASUREMENT, FILTER_BACKENDS, MEASUREMENT_DIM,
                     converted_measurement_covariance, cv_process_noise, cv_transition)
from .kinematics import RELATIVE_SPEED_EPS, course_speed, velocity
from .sensors import SensorParameters, SensorSuite
from .units import knots_to_mps, wrap_to_2pi, wrap_to_pi

#: Fading factor rho of the manoeuvre detector's NIS sum.
MANOEUVRE_MEMORY = 0.8
#: Mean of the fading NIS sum without manoeuvre, n_z / (1 - rho).
NIS_SUM_MEAN = MEASUREMENT_DIM / (1.0 - MANOEUVRE_MEMORY)
#: 1 - 1e-5 point of chi^2 with n_z (1+rho)/(1-rho) = 18 dof, divided by (1 + rho).
DEFAULT_MANOEUVRE_THRESHOLD = 30.9349
#: Observations this close (s) before a scheduled scan time count as on it.
SCAN_TIME_TOLERANCE = 1e-6


class TrackStatus(IntEnum):
    """Status code of a track slot (the FMU's ``track[k].status``)."""

    NONE = 0
    ACQUIRING = 1
    TRACKED = 2
    COASTING = 3
    LOST = 4


# Plain-int codes for the array code (an IntEnum member lookup costs ~1 us).
_ACQUIRING, _TRACKED, _COASTING, _LOST = (int(TrackStatus.ACQUIRING), int(TrackStatus.TRACKED),
                                          int(TrackStatus.COASTING), int(TrackStatus.LOST))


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


#: Rows of :meth:`ArpaTracker.picture`, the per-slot quantities of :class:`TrackEstimates`.
PICTURE_FIELDS = ("north", "east", "vnorth", "veast", "range", "bearing", "course", "speed",
                  "dcpa", "tcpa")
_NORTH, _EAST, _VNORTH, _VEAST, _RANGE, _BEARING, _COURSE, _SPEED, _DCPA, _TCPA = range(
    len(PICTURE_FIELDS))


def track_status(hits, misses, detected, params: TrackerParameters) -> np.ndarray:
    """Status codes of existing tracks from their scans since acquisition (broadcasts).

    ``hits``: detections since acquisition; ``misses``: missed scans among the last
    ``miss_window`` since acquisition; ``detected``: whether the latest scan detected the target.

    >>> p = TrackerParameters()
    >>> [TrackStatus(int(track_status(4, m, d, p))).name for m, d in ((0, True), (1, False))]
    ['TRACKED', 'COASTING']
    >>> track_status(np.array([5, 2]), np.array([5, 0]), np.array([False, True]), p)
    array([4, 1])
    """
    return np.where(np.asarray(misses) >= params.misses_to_lose, _LOST,
                    np.where(np.logical_not(detected), _COASTING,
                             np.where(np.asarray(hits) >= params.hits_to_confirm,
                                      _TRACKED, _ACQUIRING)))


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
    """Radar, gyro, log and a Kalman filter per target slot (module docstring).

    Parameters
    ----------
    capacity : int
        Number of target slots.
    sensors : SensorParameters, optional
        Sensor errors, scan period and range (defaults of docs/architecture.md §4).
    tracking : TrackerParameters, optional
        Filter tuning and track-management rules.
    seed : int
        Seed of the one random generator behind every sensor error.
    filter_backend : {"batched", "filterpy"}
        :class:`~navgame.models.kalman.BatchedKalmanFilter` (default) or the reference
        :class:`~navgame.models.kalman.FilterpyKalmanFilters`;
        both give the same tracks (to rounding).

    Per-slot state: ``status`` (:class:`TrackStatus` codes), ``filter`` (``x``, ``P`` of every
    slot's filter at its last scan, zeros without a track), ``hits``, ``history`` (the outcome,
    True = detected, of the last ``miss_window`` scans since acquisition, True before it),
    ``nis_sum`` and ``manoeuvring`` (the manoeuvre detector).
    """

    def __init__(self, capacity: int, sensors: SensorParameters | None = None,
                 tracking: TrackerParameters | None = None, seed: int = 0,
                 filter_backend: str = "batched"):
        if not isinstance(capacity, (int, np.integer)) or capacity < 1:
            raise ValueError(f"capacity = {capacity!r}: must be an integer >= 1")
        if filter_backend not in FILTER_BACKENDS:
            raise ValueError(f"filter_backend = {filter_backend!r}: must be one of "
                             f"{', '.join(map(repr, FILTER_BACKENDS))}")
        n = self.capacity = int(capacity)
        self.sensor_params = sensors if sensors is not None else SensorParameters()
        self.params = tracking if tracking is not None else TrackerParameters()
        self.sensors = SensorSuite(self.sensor_params, seed)
        self.own_motion = OwnMotionEstimate(self.params.own_course_time_constant,
                                            self.params.own_speed_time_constant)
        self.filter_backend = filter_backend
        self.filter = FILTER_BACKENDS[filter_backend](n, 4, MEASUREMENT_DIM, CV_MEASUREMENT)
        self.status = np.zeros(n, dtype=np.int64)
        self.has_track = np.zeros(n, bool)
        self.hits = np.zeros(n, dtype=np.int64)
        self.history = np.ones((n, self.params.miss_window), bool)
        self._history_column = 0                         # column of the latest scan's outcome
        self.nis_sum = np.full(n, NIS_SUM_MEAN)
        self.manoeuvring = np.zeros(n, bool)
        self._state_time = np.zeros(n)                   # time of each slot's filter state
        self.own_fix = ShipFix(0.0, 0.0, 0.0, 0.0)
        self.own_time = 0.0
        self.first_scan_time: float | None = None
        self.scans = 0
        # The picture (rows PICTURE_FIELDS) and what of it changes only on scans.
        self._picture = np.zeros((len(PICTURE_FIELDS), n))
        self._scratch = np.zeros((3, n))
        self._inactive = np.ones(n, bool)
        self._relative_velocity = np.zeros((2, n))      # v_k(reported) - v_0(measured)
        self._moving = np.zeros(n, bool)
        self._speed_sq = np.ones(n)                     # |v|^2 where moving, else 1
        self._own_velocity = (0.0, 0.0)
        self._refresh_motion()

    # -- scheduling ----------------------------------------------------------------------
    @property
    def next_scan_time(self) -> float | None:
        """Time of the next scheduled scan (None before the first observation)."""
        if self.first_scan_time is None:
            return None
        return self.first_scan_time + self.scans * self.sensor_params.scan_period

    def scan_due(self, time: float) -> bool:
        """Whether an observation at ``time`` scans the radar (the first one always does)."""
        return (self.first_scan_time is None
                or time >= self.first_scan_time + self.scans * self.sensor_params.scan_period
                - SCAN_TIME_TOLERANCE)

    def observe(self, time: float, own: ShipFix, target_north, target_east, target_present) -> bool:
        """Take the situation at ``time``; scan the radar if a scan is due. Returns whether it did.

        The first observation scans; later scans follow on the grid
        ``first_scan_time + m * scan_period``, each at the first observation at or after its
        scheduled time (so observations coarser than the scan period scan every time). The
        target arrays are read only when a scan is due (:meth:`scan_due`); otherwise they may
        be None.
        """
        if self.first_scan_time is not None and time < self.own_time - SCAN_TIME_TOLERANCE:
            raise ValueError(f"observation at t = {time!r} s is before the previous one at "
                             f"t = {self.own_time!r} s (restore a saved state to go back)")
        self.own_fix, self.own_time = own, time
        if not self.scan_due(time):
            return False
        if self.first_scan_time is None:
            self.first_scan_time = time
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
    def scan(self, time: float, own: ShipFix, target_north, target_east, target_present) -> None:
        """One radar scan now: measure, then predict/update every track's filter at once."""
        course, speed = self.sensors.measure_own_motion(own.course, own.speed)
        self.own_motion.update(time, course, speed)
        target_north = np.asarray(target_north, float)
        target_east = np.asarray(target_east, float)
        if target_north.shape != (self.capacity,) or target_east.shape != (self.capacity,):
            raise ValueError(f"expected {self.capacity} target positions, got "
                             f"{target_north.shape} north and {target_east.shape} east")
        radar = self.sensors.scan_radar(target_north - own.north, target_east - own.east,
                                        target_present)
        z = np.empty((self.capacity, MEASUREMENT_DIM))
        z[:, 0] = own.north + radar.range * np.cos(radar.bearing)
        z[:, 1] = own.east + radar.range * np.sin(radar.bearing)
        R = converted_measurement_covariance(radar.range, radar.bearing,
                                             self.sensor_params.range_sigma,
                                             self.sensor_params.bearing_sigma)
        p = self.params
        detected = radar.detected
        existing = self.has_track
        hit = existing & detected
        acquired = detected & ~existing
        # Existing tracks: predict to now (each with its own dt and q), update the detected.
        dt = np.where(existing, time - self._state_time, 0.0)
        q = np.where(self.manoeuvring, p.manoeuvre_process_noise, p.process_noise)
        self.filter.predict(cv_transition(dt), cv_process_noise(dt, q), existing)
        self.filter.update(z, R, hit)
        self._detect_manoeuvres(hit)
        self.hits += hit
        # this scan's outcome of every existing track into the ring buffer of the last scans
        self._history_column = (self._history_column + 1) % p.miss_window
        self.history[existing, self._history_column] = detected[existing]
        # New tracks: the measured position, zero velocity.
        if acquired.any():
            x0 = np.zeros((self.capacity, 4))
            x0[:, :2] = z
            P0 = np.zeros((self.capacity, 4, 4))
            P0[:, :2, :2] = R
            P0[:, 2, 2] = P0[:, 3, 3] = p.initial_velocity_sigma ** 2
            self.filter.initiate(acquired, x0, P0)
            self.history[acquired] = True
            self.hits[acquired] = 1
            self.nis_sum[acquired] = NIS_SUM_MEAN
            self.manoeuvring[acquired] = False
        stepped = existing | acquired
        self._state_time[stepped] = time
        status = track_status(self.hits, p.miss_window - self.history.sum(axis=1),
                              self.history[:, self._history_column], p)
        self.status[stepped] = status[stepped]
        lost = stepped & (self.status == _LOST)
        if lost.any():
            self.filter.drop(lost)
        self.has_track = stepped & ~lost
        self._refresh_motion()

    def _detect_manoeuvres(self, hit: np.ndarray) -> None:
        """Fold the updated slots' NIS into the fading sum; switch ``manoeuvring`` on and off."""
        y, SI = self.filter.y, self.filter.SI
        # eps = y^T S^-1 y  (normalised innovation squared)
        nis = np.einsum("ki,kij,kj->k", y, SI, y)
        # s_k = rho s_{k-1} + eps_k
        self.nis_sum = np.where(hit, MANOEUVRE_MEMORY * self.nis_sum + nis, self.nis_sum)
        on = hit & (self.nis_sum > self.params.manoeuvre_threshold)
        off = hit & ~on & (self.nis_sum < NIS_SUM_MEAN)
        self.manoeuvring = (self.manoeuvring | on) & ~off

    def _refresh_motion(self) -> None:
        """The part of the picture that changes only on scans: reported target motion, the
        relative velocity the DCPA/TCPA use, which slots are active."""
        x, p, pic = self.filter.x, self.params, self._picture
        course, speed = course_speed(x[:, 2], x[:, 3])
        course = np.mod(course + p.target_course_bias, 2.0 * np.pi)
        speed = np.maximum(speed + p.target_speed_bias, 0.0)
        vnorth, veast = velocity(speed, course)
        own_vn, own_ve = velocity(self.own_motion.speed, self.own_motion.course)
        self._own_velocity = (float(own_vn), float(own_ve))
        rel_v = self._relative_velocity
        np.subtract(vnorth, own_vn, out=rel_v[0])
        np.subtract(veast, own_ve, out=rel_v[1])
        # |v|^2, and whether the geometry changes at all (kinematics.dcpa_tcpa)
        speed_sq = rel_v[0] * rel_v[0] + rel_v[1] * rel_v[1]
        self._moving = speed_sq > RELATIVE_SPEED_EPS ** 2
        self._speed_sq = np.where(self._moving, speed_sq, 1.0)
        self._inactive = ~self.has_track               # status none or lost
        # (inactive slots are zeroed by picture())
        pic[_VNORTH], pic[_VEAST], pic[_COURSE], pic[_SPEED] = vnorth, veast, course, speed

    # -- the picture -----------------------------------------------------------------------
    @property
    def own_measured_course(self) -> float:
        """Damped gyro course (rad) used for the relative motion."""
        return self.own_motion.course

    @property
    def own_measured_speed(self) -> float:
        """Damped log speed (m/s) used for the relative motion."""
        return self.own_motion.speed

    def picture(self, time: float) -> np.ndarray:
        """Every slot's track at ``time``, extrapolated from its last scan, as an array.

        Rows :data:`PICTURE_FIELDS`, one column per slot, zeros where no track is active. The
        array is the tracker's own buffer, overwritten by the next call (copy what you keep;
        :meth:`estimates` does). The own ship is placed at its last GPS fix moved on by its
        measured velocity over ``time - own_time``; range, bearing, DCPA and TCPA are those of
        :mod:`navgame.models.kinematics` (``range_bearing``, ``dcpa_tcpa``), written out here
        over preallocated arrays.
        """
        x, pic, (rel_north, rel_east, work) = self.filter.x, self._picture, self._scratch
        north, east = pic[_NORTH], pic[_EAST]
        rel_vnorth, rel_veast = self._relative_velocity
        # n = n_k + v_n,k (t - t_k),  e = e_k + v_e,k (t - t_k)
        np.subtract(time, self._state_time, out=work)
        np.multiply(x[:, 2], work, out=north)
        north += x[:, 0]
        np.multiply(x[:, 3], work, out=east)
        east += x[:, 1]
        # p = p_k - (p_0 + v_0 (t - t_0))
        own_age = time - self.own_time
        own_vn, own_ve = self._own_velocity
        np.subtract(north, self.own_fix.north + own_vn * own_age, out=rel_north)
        np.subtract(east, self.own_fix.east + own_ve * own_age, out=rel_east)
        # range |p|, bearing atan2(p_e, p_n) in [0, 2 pi)
        np.hypot(rel_north, rel_east, out=pic[_RANGE])
        np.arctan2(rel_east, rel_north, out=pic[_BEARING])
        np.mod(pic[_BEARING], 2.0 * np.pi, out=pic[_BEARING])
        # TCPA = max(-(p . v) / |v|^2, 0)  (0 when |v| ~ 0)
        tcpa = pic[_TCPA]
        np.multiply(rel_north, rel_vnorth, out=tcpa)
        np.multiply(rel_east, rel_veast, out=work)
        tcpa += work
        np.negative(tcpa, out=tcpa)
        np.divide(tcpa, self._speed_sq, out=tcpa)
        np.copyto(tcpa, 0.0, where=~self._moving)
        np.maximum(tcpa, 0.0, out=tcpa)
        # DCPA = |p + v TCPA|
        np.multiply(rel_vnorth, tcpa, out=work)
        rel_north += work
        np.multiply(rel_veast, tcpa, out=work)
        rel_east += work
        np.hypot(rel_north, rel_east, out=pic[_DCPA])
        np.copyto(pic, 0.0, where=self._inactive)
        return pic

    def estimates(self, time: float) -> TrackEstimates:
        """Every slot's track at ``time``, extrapolated from its last scan (:meth:`picture`).

        The own ship is placed at its last GPS fix moved on by its measured velocity over
        ``time - own_time``; reported target motion includes the target course/speed biases.
        """
        pic = self.picture(time)
        return TrackEstimates(time=time, status=self.status.copy(),
                              own_course=self.own_motion.course, own_speed=self.own_motion.speed,
                              **{name: pic[i].copy() for i, name in enumerate(PICTURE_FIELDS)})
