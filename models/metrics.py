"""Run metrics from recorded trajectories (pure numpy).

* cross-track deviation of the own ship from its initial course line
  ``d = -(n - n0) sin(psi0) + (e - e0) cos(psi0)`` (positive to starboard), the article's
  final deviation *d* (§4.1);
* own-target distances and the closest approach to each target, within the recording and, for
  motion held beyond its end, the straight-line closest approach still to come
  (:func:`closest_approaches_held`).
"""
from __future__ import annotations

import numpy as np

from .kinematics import dcpa_tcpa


def cross_track_deviation(north, east, north0: float, east0: float, course0: float):
    """Signed distance (m) from the line through ``(north0, east0)`` on ``course0`` (starboard +)."""
    return -(np.asarray(north) - north0) * np.sin(course0) + (np.asarray(east) - east0) * np.cos(course0)


def distances(own_north, own_east, target_north, target_east):
    """Own-target distance (m) at every sample; target arrays may be (samples, targets)."""
    own_north = np.asarray(own_north)[:, None] if np.ndim(target_north) == 2 else own_north
    own_east = np.asarray(own_east)[:, None] if np.ndim(target_east) == 2 else own_east
    return np.hypot(np.asarray(target_north) - own_north, np.asarray(target_east) - own_east)


def closest_approaches(own_north, own_east, target_north, target_east):
    """Per target: minimum distance (m) and the sample index where it occurs."""
    d = distances(own_north, own_east, target_north, target_east)
    idx = np.argmin(d, axis=0)
    return d[idx, np.arange(d.shape[1])], idx


def closest_approaches_held(time, own_north, own_east, target_north, target_east):
    """Per target: the smallest distance (m) if every ship holds its final motion for ever.

    The smallest recorded distance, or, where a target is still closing at the last sample,
    the straight-line DCPA from there if smaller (velocities from the last two samples, DCPA as
    in :func:`navgame.models.kinematics.dcpa_tcpa`). For a motion that is held after the
    recording ends (a constant alteration), a recording that stops before the closest approach
    would otherwise count an approach that was only postponed as avoided.

    >>> t = np.array([0.0, 1.0])
    >>> on, oe = np.array([0.0, 0.0]), np.array([0.0, 10.0])         # own ship: east at 10 m/s
    >>> tn, te = np.array([[500.0], [500.0]]), np.array([[1000.0], [990.0]])  # target: west at 10 m/s
    >>> [round(float(d), 6) for d in closest_approaches_held(t, on, oe, tn, te)]
    [500.0]
    >>> [round(float(d), 1) for d in closest_approaches(on, oe, tn, te)[0]]
    [1100.2]
    """
    recorded, _ = closest_approaches(own_north, own_east, target_north, target_east)
    time, own_north, own_east = (np.asarray(a, float) for a in (time, own_north, own_east))
    target_north, target_east = np.asarray(target_north, float), np.asarray(target_east, float)
    if time.size < 2 or time[-1] <= time[-2]:
        return recorded
    dt = time[-1] - time[-2]
    rel_n = target_north[-1] - own_north[-1]
    rel_e = target_east[-1] - own_east[-1]
    rel_vn = (target_north[-1] - target_north[-2] - own_north[-1] + own_north[-2]) / dt
    rel_ve = (target_east[-1] - target_east[-2] - own_east[-1] + own_east[-2]) / dt
    ahead, _ = dcpa_tcpa(rel_n, rel_e, rel_vn, rel_ve)
    return np.minimum(recorded, ahead)


#: Range rates above this (m/s) count as "not closing": a target on a parallel course at the
#: same speed keeps its distance and has passed as far as it ever will.
RANGE_RATE_TOLERANCE = 0.01


def receding(own_north, own_east, own_vnorth, own_veast, target_north, target_east,
             target_vnorth, target_veast):
    """Whether each target is not closing: range rate ``(p . v)/|p| >= -tolerance``."""
    p_n = np.asarray(target_north) - own_north
    p_e = np.asarray(target_east) - own_east
    v_n = np.asarray(target_vnorth) - own_vnorth
    v_e = np.asarray(target_veast) - own_veast
    distance = np.maximum(np.hypot(p_n, p_e), 1e-9)
    return (p_n * v_n + p_e * v_e) / distance >= -RANGE_RATE_TOLERANCE


def angle_difference(a, b):
    """Smallest signed difference ``a - b`` of two angles (rad), in (-pi, pi]."""
    d = np.mod(np.asarray(a) - np.asarray(b) + np.pi, 2 * np.pi) - np.pi
    return np.where(d == -np.pi, np.pi, d)
