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
