"""Relative motion of two ships: range, bearing, DCPA and TCPA.

With own position ``p0``, velocity ``v0`` and target position ``pk``, velocity ``vk`` (north,
east components), the relative position and velocity are ``p = pk - p0``, ``v = vk - v0`` and
(Lisowski 2023, §2, D_min^k and T_min^k of Figure 2)::

    TCPA = -(p . v) / |v|^2
    DCPA = |p + v TCPA|

Defined cases, both meaning "the distance never gets smaller than now" (docs/architecture.md
§4): when ``|v|`` is (numerically) zero, and when ``TCPA < 0`` (the target recedes),
``DCPA = |p|`` and ``TCPA = 0``. No infinity or NaN leaves these functions for finite input.

All functions broadcast over numpy arrays, so the risk matrix of a decision (own strategies x
targets x target strategies) is one call.

>>> import numpy as np
>>> d, t = dcpa_tcpa(np.array([1000.0]), np.array([0.0]), np.array([-5.0]), np.array([0.0]))
>>> float(d[0]), float(t[0])
(0.0, 200.0)
"""
from __future__ import annotations

import numpy as np

#: Relative speeds below this (m/s) count as zero: the geometry then does not change.
RELATIVE_SPEED_EPS = 1e-9


def velocity(speed, course):
    """North and east velocity components of ``speed`` (m/s) on ``course`` (rad from north)."""
    return speed * np.cos(course), speed * np.sin(course)


def dcpa_tcpa(rel_north, rel_east, rel_vnorth, rel_veast):
    """DCPA (m) and TCPA (s) from relative position and velocity (target minus own).

    Arguments broadcast against each other; the results have the broadcast shape (numpy
    scalars for scalar input). The arithmetic runs in two buffers of that shape rather than in
    a fresh array per operation: for the risk matrix (65 x 14 x 39) allocating and first
    touching a new 280 kB array per step cost more than the step itself.
    """
    rel_north, rel_east, rel_vnorth, rel_veast = np.broadcast_arrays(
        np.asarray(rel_north, float), np.asarray(rel_east, float),
        np.asarray(rel_vnorth, float), np.asarray(rel_veast, float))
    speed_sq = np.multiply(rel_vnorth, rel_vnorth, out=np.empty(rel_north.shape))
    speed_sq += rel_veast * rel_veast
    tcpa = np.multiply(rel_north, rel_vnorth, out=np.empty(rel_north.shape))
    tcpa += rel_east * rel_veast                                     # p . v
    moving = speed_sq > RELATIVE_SPEED_EPS ** 2
    np.negative(tcpa, out=tcpa)
    np.divide(tcpa, speed_sq, out=tcpa, where=moving)               # -(p . v) / |v|^2
    np.copyto(tcpa, 0.0, where=~moving)
    np.maximum(tcpa, 0.0, out=tcpa)                                  # receding: CPA is now
    cpa_north = np.multiply(rel_vnorth, tcpa, out=speed_sq)
    cpa_north += rel_north
    cpa_east = rel_veast * tcpa
    cpa_east += rel_east
    return np.hypot(cpa_north, cpa_east, out=cpa_north)[()], tcpa[()]


def closest_within(rel_north, rel_east, rel_vnorth, rel_veast, duration):
    """Smallest distance (m) over ``[0, duration]`` (s) of a constant relative motion, and its
    time: the CPA when it comes within ``duration``, else the distance at ``duration``
    (``t = min(TCPA, duration)``, ``|p + v t|``). Arguments broadcast.

    >>> d, t = closest_within(1000.0, 0.0, -5.0, 0.0, 120.0)
    >>> float(d), float(t)
    (400.0, 120.0)
    """
    _, tcpa = dcpa_tcpa(rel_north, rel_east, rel_vnorth, rel_veast)
    time = np.minimum(tcpa, duration)
    return np.hypot(rel_north + rel_vnorth * time, rel_east + rel_veast * time), time


def relative_motion(own_north, own_east, own_speed, own_course,
                    target_north, target_east, target_speed, target_course):
    """Relative position and velocity ``(p_n, p_e, v_n, v_e)`` of targets seen from the own ship."""
    own_vn, own_ve = velocity(own_speed, own_course)
    tgt_vn, tgt_ve = velocity(target_speed, target_course)
    return (np.subtract(target_north, own_north), np.subtract(target_east, own_east),
            tgt_vn - own_vn, tgt_ve - own_ve)


def cpa(own_north, own_east, own_speed, own_course,
        target_north, target_east, target_speed, target_course):
    """DCPA (m) and TCPA (s) of targets given both ships' positions, speeds and courses."""
    return dcpa_tcpa(*relative_motion(own_north, own_east, own_speed, own_course,
                                      target_north, target_east, target_speed, target_course))


def range_bearing(rel_north, rel_east):
    """Range (m) and true bearing (rad in [0, 2 pi), clockwise from north) of a relative position."""
    rel_north = np.asarray(rel_north, float)
    rel_east = np.asarray(rel_east, float)
    return np.hypot(rel_north, rel_east), np.mod(np.arctan2(rel_east, rel_north), 2.0 * np.pi)


def position_from_range_bearing(range_, bearing):
    """Relative ``(north, east)`` of a point at ``range_`` (m) on true ``bearing`` (rad)."""
    return range_ * np.cos(bearing), range_ * np.sin(bearing)


def course_speed(vnorth, veast):
    """Course (rad in [0, 2 pi)) and speed (m/s) of a velocity; course 0 for zero speed."""
    vnorth = np.asarray(vnorth, float)
    veast = np.asarray(veast, float)
    return np.mod(np.arctan2(veast, vnorth), 2.0 * np.pi), np.hypot(vnorth, veast)
