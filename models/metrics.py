"""Run metrics from recorded trajectories (pure numpy).

* cross-track deviation of the own ship from its initial course line
  ``d = -(n - n0) sin(psi0) + (e - e0) cos(psi0)`` (positive to starboard), the article's
  final deviation *d* (§4.1);
* own-target distances and the closest approach to each target.
"""
from __future__ import annotations

import numpy as np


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
