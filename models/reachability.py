"""The best passing distance any manoeuvre of the own ship can keep from a ship that keeps course.

The benchmark's oracle (:mod:`navgame.orchestration.studies.oracle`) tries every constant
alteration of a strategy set through the ship's dynamics. That says what *this action space*
can do. This module says what *no* action of the own ship can do: against a target on a
constant velocity ``v_t``, with the own ship free to take any path at any speed up to ``V``
and to change its velocity instantly, the largest smallest distance it can keep has a closed
form. Where that bound is below D_s, the situation cannot be kept clear by the own ship at
all; only the other ship can (a faster overtaker that does not keep out of the way, Rule 13).

The bound (a pursuit-evasion argument; the notation is the target's frame)
--------------------------------------------------------------------------
Let ``q0`` be the own ship's position relative to the target and ``S = |v_t|``. The own
ship's velocity ``u`` (``|u| <= V``) gives the relative velocity ``w = u - v_t``, anywhere in
the disc of radius ``V`` about ``-v_t``.

* ``V >= S``: the disc contains ``w = 0`` and every direction out of it, so the own ship can
  hold or open the range forever: the best is the present range ``|q0|``.
* ``V < S``: every ``w`` lies in the cone ``K`` of apex 0, axis ``a = -v_t/S`` and half-angle
  ``β = asin(V/S)``, and ``w·a >= S - V > 0``. The relative path ``q(t) = q0 + ∫w dt`` stays
  in the wedge ``q0 + K`` and leaves every bounded set. Let ``d±`` be the distance from the
  target to the wedge's two edges (the rays from ``q0`` along ``a`` turned by ``±β``; the
  present range when the ray's closest point is ``q0`` itself) and ``r = max(d+, d-)``. The
  disc of radius ``r`` about the target meets both edges, so the chord between those points
  cuts the wedge into a bounded part holding ``q0`` and an unbounded rest: every path crosses
  the chord, which lies in the disc, so no path keeps more than ``r``. The edge at distance
  ``r`` is itself a path (the constant velocity of speed ``V`` whose relative velocity is
  tangent to the disc), so ``r`` is attained:

      best = max(d+, d-),   d± = |q0 × e±| if q0·e± < 0 else |q0|,   e± = R(±β) a.

For an overtaker dead astern at range ``R`` (``q0 = R a``) this is ``R·V/S``: a 12-kn ship
with an 18-kn ship 1.5 nm astern on the same course can keep 1.0 nm at best, whatever it does.

With several targets the smallest of the per-target bounds is an upper bound on the smallest
distance (one path must serve them all, so it may be less). Turning and speed dynamics only
lower what a real ship reaches. Nothing here models targets that react.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["best_passing_distance", "best_passing_distance_all"]


def best_passing_distance(rel_north: float, rel_east: float, target_vnorth: float,
                          target_veast: float, max_speed: float) -> float:
    """The largest smallest distance (m) any own-ship path of speed ``<= max_speed`` (m/s)
    keeps from a target at ``(rel_north, rel_east)`` from the own ship (m) moving at the
    constant velocity ``(target_vnorth, target_veast)`` (m/s) (module docstring: exact, and
    attained by a constant own velocity).

    >>> round(best_passing_distance(-1.5, 0.0, 18.0, 0.0, 12.0), 12)   # overtaker dead astern
    1.0
    >>> best_passing_distance(-1.5, 0.0, 10.0, 0.0, 12.0)              # the own ship is faster
    1.5
    """
    if not max_speed >= 0.0:
        raise ValueError(f"max_speed must be >= 0 (got {max_speed})")
    qn, qe = -float(rel_north), -float(rel_east)          # the own ship seen from the target
    present = math.hypot(qn, qe)
    speed = math.hypot(target_vnorth, target_veast)
    if max_speed >= speed:
        return present
    an, ae = -target_vnorth / speed, -target_veast / speed
    beta = math.asin(max_speed / speed)
    best = 0.0
    for side in (-1.0, 1.0):
        c, s = math.cos(side * beta), math.sin(side * beta)
        en, ee = an * c - ae * s, an * s + ae * c          # the wedge's edge (a turned by ±β)
        ahead = qn * en + qe * ee < 0.0                    # the edge's closest point lies ahead
        best = max(best, abs(qn * ee - qe * en) if ahead else present)
    return best


def best_passing_distance_all(rel_north, rel_east, target_vnorth, target_veast,
                              max_speed: float) -> float:
    """The smallest of :func:`best_passing_distance` over several targets (arrays): an upper
    bound on the smallest distance any own-ship path keeps from all of them."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in
                                   (rel_north, rel_east, target_vnorth, target_veast)))
    if arrays[0].size == 0:
        return math.inf
    return min(best_passing_distance(n, e, vn, ve, max_speed) for n, e, vn, ve in
               zip(*(a.ravel() for a in arrays)))
