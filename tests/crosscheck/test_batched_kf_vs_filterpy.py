"""The batched Kalman filter against filterpy's ``KalmanFilter`` (the reference).

:class:`navgame.models.kalman.BatchedKalmanFilter` steps every track slot at once on stacked
arrays. Here it is driven side by side with one filterpy ``KalmanFilter`` per slot (built in
this file, not through navgame's reference backend) on seeded random sequences: per-slot
``dt``, random detections and misses (``update(None)``), filters started and dropped at random
(acquisition and loss). Then the whole :class:`ArpaTracker` with ``filter_backend="batched"``
against ``"filterpy"``: same statuses, same estimates.

``python tests/crosscheck/test_batched_kf_vs_filterpy.py`` measures the cost of one radar scan of
14 targets with both backends (the numbers quoted in docs/measurements.md).
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np
import pytest
from filterpy.common import Q_continuous_white_noise
from filterpy.kalman import KalmanFilter

from navgame.models.kalman import (CV_MEASUREMENT, BatchedKalmanFilter, cv_process_noise,
                                   cv_transition)
from navgame.models.sensors import SensorParameters
from navgame.models.tracking import ArpaTracker, ShipFix, TrackStatus
from navgame.models.units import knots_to_mps, nm_to_m

TOLERANCE = 1e-9     # relative, on x and P
N_SLOTS = 8


def _close(a, b) -> bool:
    return bool(np.all(np.abs(np.asarray(a) - np.asarray(b)) <= TOLERANCE * (1.0 + np.abs(b))))


def _random_covariance(rng, dim, scale):
    A = rng.normal(size=(dim, dim)) * scale
    return A @ A.T + scale ** 2 * np.eye(dim)


def _new_reference(x, P):
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.x = x[:, None].copy()
    kf.P = P.copy()
    kf.H = CV_MEASUREMENT.copy()
    return kf


@pytest.mark.parametrize("seed", range(6))
def test_batched_filter_equals_filterpy_on_random_sequences(seed):
    rng = np.random.default_rng(seed)
    batched = BatchedKalmanFilter(N_SLOTS, 4, 2, CV_MEASUREMENT)
    reference: list[KalmanFilter | None] = [None] * N_SLOTS
    counts = {"updates": 0, "misses": 0, "acquired": 0, "dropped": 0}
    for _ in range(300):
        alive = np.array([kf is not None for kf in reference])
        # acquisition: start filters in some empty slots
        acquire = ~alive & (rng.random(N_SLOTS) < 0.3)
        x0 = rng.normal(size=(N_SLOTS, 4)) * [5000.0, 5000.0, 5.0, 5.0]
        P0 = np.stack([_random_covariance(rng, 4, 30.0) for _ in range(N_SLOTS)])
        batched.initiate(acquire, x0, P0)
        for k in np.flatnonzero(acquire):
            reference[k] = _new_reference(x0[k], P0[k])
        counts["acquired"] += int(acquire.sum())
        # predict the others with their own dt and q
        dt = rng.choice([0.5, 1.0, 2.0, 2.5, 3.0, 7.3], N_SLOTS)
        q = rng.choice([2e-4, 0.05], N_SLOTS)
        F, Q = cv_transition(dt), cv_process_noise(dt, q)
        batched.predict(F, Q, alive)
        for k in np.flatnonzero(alive):
            reference[k].predict(F=F[k], Q=Q[k])
        # detections update, misses keep the prediction
        detected = alive & (rng.random(N_SLOTS) < 0.7)
        z = np.array([kf.x[:2, 0] if kf is not None else np.zeros(2) for kf in reference])
        z = z + rng.normal(size=(N_SLOTS, 2)) * 40.0
        R = np.stack([_random_covariance(rng, 2, 40.0) for _ in range(N_SLOTS)])
        if rng.random() < 0.1:
            batched.update(None)
            detected[:] = False
        else:
            batched.update(z, R, detected)
        for k in np.flatnonzero(alive):
            if detected[k]:
                reference[k].update(z[k], R=R[k])
                assert _close(batched.y[k], reference[k].y[:, 0])
                assert _close(batched.SI[k], reference[k].SI)
                assert _close(batched.K[k], reference[k].K)
            else:
                reference[k].update(None)
                assert np.array_equal(batched.y[k], [0.0, 0.0])
        counts["updates"] += int(detected.sum())
        counts["misses"] += int((alive & ~detected).sum())
        for k in np.flatnonzero(alive | acquire):
            assert _close(batched.x[k], reference[k].x[:, 0]), k
            assert _close(batched.P[k], reference[k].P), k
        # loss: drop some filters
        drop = (alive | acquire) & (rng.random(N_SLOTS) < 0.05)
        batched.drop(drop)
        for k in np.flatnonzero(drop):
            reference[k] = None
        counts["dropped"] += int(drop.sum())
        assert not batched.x[~np.array([kf is not None for kf in reference])].any()
    assert min(counts.values()) > 20, counts


def test_masked_out_slots_are_untouched_bit_for_bit():
    rng = np.random.default_rng(11)
    kf = BatchedKalmanFilter(5, 4, 2, CV_MEASUREMENT)
    kf.initiate(np.ones(5, bool), rng.normal(size=(5, 4)),
                np.stack([_random_covariance(rng, 4, 3.0) for _ in range(5)]))
    x, P = kf.x.copy(), kf.P.copy()
    mask = np.array([True, False, True, False, False])
    kf.predict(cv_transition(np.full(5, 2.5)), cv_process_noise(2.5, 0.1), mask)
    kf.update(rng.normal(size=(5, 2)), np.stack([np.eye(2)] * 5), mask)
    assert np.array_equal(kf.x[~mask], x[~mask]) and np.array_equal(kf.P[~mask], P[~mask])
    assert not np.array_equal(kf.x[mask], x[mask])
    # update(None): a missed detection everywhere keeps the prediction
    x, P = kf.x.copy(), kf.P.copy()
    kf.update(None)
    assert np.array_equal(kf.x, x) and np.array_equal(kf.P, P) and not kf.y.any()


def test_process_noise_is_filterpys_continuous_white_noise():
    for dt, q in ((2.5, 2e-4), (3.0, 0.05), (0.1, 1.0)):
        expected = Q_continuous_white_noise(dim=2, dt=dt, spectral_density=q, block_size=2,
                                            order_by_dim=False)
        assert np.array_equal(cv_process_noise(dt, q), expected)
        assert np.array_equal(cv_process_noise(np.array([dt, dt]), q)[1], expected)


def _run_tracker(backend: str, seed: int, steps: int = 2000):
    """Six targets crossing the radar horizon, 80 % detection, irregular observation times."""
    rng = np.random.default_rng(100 + seed)
    n = 6
    sensors = SensorParameters(detection_probability=0.8, max_range=nm_to_m(6.0))
    tracker = ArpaTracker(n, sensors, seed=seed, filter_backend=backend)
    start = rng.uniform(-nm_to_m(8.0), nm_to_m(8.0), (n, 2))
    velocity = rng.uniform(-8.0, 8.0, (n, 2))
    history = []
    t = 0.0
    for _ in range(steps):
        t += float(rng.choice([0.5, 1.0, 2.0, 3.7]))
        position = start + velocity * t
        present = rng.random(n) < 0.97
        own = ShipFix(2.0 * t, 0.5 * t, math.atan2(0.5, 2.0), math.hypot(2.0, 0.5))
        tracker.observe(t, own, position[:, 0], position[:, 1], present)
        history.append(tracker.estimates(t + 0.6))
    return history


@pytest.mark.parametrize("seed", range(3))
def test_tracker_backends_give_the_same_tracks(seed):
    batched, filterpy = _run_tracker("batched", seed), _run_tracker("filterpy", seed)
    statuses = np.array([e.status for e in batched])
    assert np.array_equal(statuses, [e.status for e in filterpy])
    # acquisition, coasting, loss and re-acquisition all happened
    assert {int(s) for s in TrackStatus} <= set(statuses.ravel().tolist())
    reacquired = (statuses[:-1] == TrackStatus.LOST) & (statuses[1:] == TrackStatus.ACQUIRING)
    assert reacquired.any()
    for a, b in zip(batched, filterpy):
        for name in ("north", "east", "vnorth", "veast", "range", "course", "speed", "dcpa",
                     "tcpa"):
            assert _close(getattr(a, name), getattr(b, name)), name


def test_unknown_backend_is_refused():
    with pytest.raises(ValueError, match="filter_backend"):
        ArpaTracker(2, filter_backend="kalman")


# -- measurement (not a test) ------------------------------------------------------------------
#: speed kn, course deg, distance nm, bearing deg (scenarios/lisowski2023_table1.toml)
TABLE1_TARGETS = (
    (9, 206, 11.8, 15), (18, 256, 6.0, 37), (12, 180, 7.8, 330), (0, 0, 4.1, 14), (6, 33, 6.1, 359),
    (0, 0, 4.9, 270), (8, 359, 5.0, 85), (18, 334, 8.3, 55), (15, 0, 6.4, 72), (13, 3, 6.7, 350),
    (0, 0, 7.5, 29), (12, 0, 8.3, 34), (6, 0, 9.7, 330), (5, 2, 8.7, 6))


def _table1_scans(backend: str, scans: int, capacity: int = 20):
    """An ArpaTracker on the 14 targets of Table 1 (own ship 12 kn on 000, targets on their
    courses), scanned ``scans`` times; returns (seconds in ``scan``, seconds in the filter's
    predict + update, mean number of tracks per scan)."""
    tracker = ArpaTracker(capacity, seed=1, filter_backend=backend)
    p0 = np.zeros((capacity, 2))
    v = np.zeros((capacity, 2))
    for k, (speed, course, distance, bearing) in enumerate(TABLE1_TARGETS):
        p0[k] = nm_to_m(distance) * np.array([math.cos(math.radians(bearing)),
                                              math.sin(math.radians(bearing))])
        v[k] = knots_to_mps(speed) * np.array([math.cos(math.radians(course)),
                                               math.sin(math.radians(course))])
    present = np.arange(capacity) < len(TABLE1_TARGETS)
    filter_time = [0.0]
    kf = tracker.filter
    for name in ("predict", "update"):
        method = getattr(kf, name)

        def timed(*args, _method=method, **kwargs):
            start = time.perf_counter()
            _method(*args, **kwargs)
            filter_time[0] += time.perf_counter() - start
        setattr(kf, name, timed)
    scan_time, tracks = 0.0, 0
    own_speed = knots_to_mps(12.0)
    for i in range(scans):
        t = 2.5 * i
        position = p0 + v * t
        start = time.perf_counter()
        tracker.scan(t, ShipFix(own_speed * t, 0.0, 0.0, own_speed), position[:, 0],
                     position[:, 1], present)
        scan_time += time.perf_counter() - start
        tracks += int(tracker.has_track.sum())
    return scan_time, filter_time[0], tracks / scans


def measure(scans: int = 1440, repeats: int = 3) -> dict:
    """Microseconds per radar scan of Table 1's 14 targets, both backends, alternating."""
    times = {backend: {"scan": [], "filter": [], "tracks": []}
             for backend in ("filterpy", "batched")}
    for _ in range(repeats):
        for backend, result in times.items():
            scan_s, filter_s, tracks = _table1_scans(backend, scans)
            result["scan"].append(1e6 * scan_s / scans)
            result["filter"].append(1e6 * filter_s / scans)
            result["tracks"].append(tracks)
    return {backend: {k: float(np.median(v)) for k, v in result.items()}
            for backend, result in times.items()}


if __name__ == "__main__":
    m = measure()
    f, b = m["filterpy"], m["batched"]
    sys.stdout.write(
        "one radar scan of Table 1's 14 targets (capacity 20), median of 3 alternating runs of "
        f"1440 scans (3600 s), {f['tracks']:.1f} tracks per scan on average:\n"
        f"  filter predict + update: filterpy {f['filter']:.0f} us, batched {b['filter']:.0f} us "
        f"({f['filter'] / b['filter']:.1f}x); "
        f"filterpy per track {f['filter'] / f['tracks']:.0f} us\n"
        f"  whole ArpaTracker.scan:  filterpy {f['scan']:.0f} us, batched {b['scan']:.0f} us "
        f"({f['scan'] / b['scan']:.1f}x)\n")
