"""Unit conversions at the boundary between the navigator's units and SI.

Everything inside ``navgame.models`` and at every FMU variable is SI (m, s, rad, m/s, rad/s).
Scenario files, the CLI and reports speak nautical miles, knots, degrees and minutes; convert
only where data crosses that boundary.

>>> round(knots_to_mps(12.0), 6)
6.173333
>>> nm_to_m(1.0)
1852.0
>>> round(wrap_to_pi(3 * math.pi), 12) == round(math.pi, 12)
True
"""
from __future__ import annotations

import math

import numpy as np

METRES_PER_NAUTICAL_MILE = 1852.0
#: 1 kn = 1 nm/h = 1852/3600 m/s (exact by definition).
MPS_PER_KNOT = METRES_PER_NAUTICAL_MILE / 3600.0
SECONDS_PER_MINUTE = 60.0
TWO_PI = 2.0 * math.pi


def knots_to_mps(speed_kn):
    """Speed in knots to metres per second."""
    return speed_kn * MPS_PER_KNOT


def mps_to_knots(speed_mps):
    """Speed in metres per second to knots."""
    return speed_mps / MPS_PER_KNOT


def nm_to_m(distance_nm):
    """Distance in nautical miles to metres."""
    return distance_nm * METRES_PER_NAUTICAL_MILE


def m_to_nm(distance_m):
    """Distance in metres to nautical miles."""
    return distance_m / METRES_PER_NAUTICAL_MILE


def deg_to_rad(angle_deg):
    """Degrees to radians (works on scalars and arrays)."""
    return np.deg2rad(angle_deg) if isinstance(angle_deg, np.ndarray) else math.radians(angle_deg)


def rad_to_deg(angle_rad):
    """Radians to degrees (works on scalars and arrays)."""
    return np.rad2deg(angle_rad) if isinstance(angle_rad, np.ndarray) else math.degrees(angle_rad)


def minutes_to_s(t_min):
    """Minutes to seconds."""
    return t_min * SECONDS_PER_MINUTE


def s_to_minutes(t_s):
    """Seconds to minutes."""
    return t_s / SECONDS_PER_MINUTE


def wrap_to_pi(angle):
    """Wrap an angle to the half-open interval (-pi, pi].

    Used for course errors, so that an order of 005 deg seen from a course of 355 deg is a
    10 deg alteration to starboard, not 350 deg to port.
    """
    if isinstance(angle, np.ndarray):
        wrapped = np.mod(angle + math.pi, TWO_PI) - math.pi
        return np.where(wrapped == -math.pi, math.pi, wrapped)
    wrapped = math.fmod(angle + math.pi, TWO_PI)
    if wrapped < 0.0:
        wrapped += TWO_PI
    wrapped -= math.pi
    return math.pi if wrapped == -math.pi else wrapped


def wrap_to_2pi(angle):
    """Wrap an angle (course, bearing) to [0, 2 pi)."""
    if isinstance(angle, np.ndarray):
        return np.mod(angle, TWO_PI)
    wrapped = math.fmod(angle, TWO_PI)
    if wrapped < 0.0:
        wrapped += TWO_PI
    return 0.0 if wrapped >= TWO_PI else wrapped
