"""A target that plays the game's worst case at every period: the closest approach it can force.

The risk matrix (:func:`navgame.models.risk.risk_matrix`, Lisowski 2023 eq. 6) lets a target
take one alteration ``Δψₖʲ`` and hold it: the game of one decision. A target that is seen to
manoeuvre *towards* the own ship (docs/architecture.md §4, *The Rules in the decision*: a
closing manoeuvre, Rule 17(a)(ii)) is not held to that: it may reply again at every period to
whatever the own ship does, as the benchmark's adversarial target does. Against such a ship a
strategy whose one-shot worst case looks safe can still be caught, because the pursuer
re-aims after every move (measured on the standard encounter set: G and NG with the Rules
passed an adversarial target closer than 0.1 nm in 23 % of runs while a constant own
alteration held from 60 s, the oracle, avoided that in every situation).

:func:`pursuit_approach` predicts, for every own strategy held from now on, the smallest
distance such a target can force within the horizon. The own ship keeps its present velocity
for its lag ``t_a,i`` (turn and speed change, as in the risk matrix) and then sails strategy
``i``; the target, at ``t = 0, T, 2T, …`` (the decision period), sails the course ``ψ_r,k +
Δψₖʲ`` of its set that maximises eq. (6) against the own ship's motion at that moment (the
target's best reply of the article's game, played again every period; ties to the smallest
``|Δψₖʲ|``), at its present speed, and holds it for one period::

    j*(t_n) = argmax_j r(DCPA_j, TCPA_j, D(t_n))                      eq. (6)
    p_k(t) = p_k(t_n) + v(ψ_r,k + Δψₖʲ*, u_k) (t − t_n),    t_n <= t < t_n + T
    d_i = min_{0 <= t <= H} |p_k(t) − p_0,i(t)|

``ψ_r,k`` is the target's route as the own ship can estimate it: the circular mean of the
courses it was tracked on (a ship that zig-zags about its route averages out to it). Letting
the target re-centre its set on its present course at every reply instead (no route) was
tried and predicts a weaker pursuer: on the standard set's ``overtaken_x000_k15_t15`` it
never closed below 0.9 nm where the benchmark's adversary, bounded by its route, closed to
0.12 nm against the same own course. The horizon is :data:`PURSUIT_HORIZON`, longer than the
decision horizon: a pursuer only a few knots faster needs most of an hour to close. The
distance is sampled every ``sample_time`` (10 s: at 30 kn closing the sampled minimum is at
most ~60 m above the true one, and it is the same for every strategy). The one Python loop is
over the time samples; each step is numpy over (own strategies × target strategies).
"""
from __future__ import annotations

import math

import numpy as np

from .kinematics import dcpa_tcpa, velocity
from .risk import RiskWeights, collision_risk

#: Spacing (s) of the sampled distance of :func:`pursuit_approach`.
SAMPLE_TIME = 10.0
#: How far ahead (s) the controller predicts a pursuing target (3 decision horizons of 20 min;
#: measured: on the standard set's overtaken_x000_k15_t15, from 660 s, the benchmark's 18 kn
#: adversary reached its closest approach to a 12 kn own ship holding course 46 min later).
PURSUIT_HORIZON = 3600.0


def _best_reply(rel_north, rel_east, own_vn, own_ve, target_speed, courses,
                safe_distance, safe_time, weights):
    """(I,) the target course (rad) that maximises eq. (6) against each own motion (I,);
    ``courses`` (J,) the target's candidates in their tie-break order (the first best wins)."""
    target_vn, target_ve = velocity(target_speed, courses)
    dcpa, tcpa = dcpa_tcpa(rel_north[:, None], rel_east[:, None], target_vn[None, :] - own_vn[:, None],
                           target_ve[None, :] - own_ve[:, None])
    range_ = np.hypot(rel_north, rel_east)[:, None]
    risk = collision_risk(dcpa, tcpa, range_, safe_distance, safe_time, weights)
    near_best = risk >= risk.max(axis=1, keepdims=True) * (1.0 - 1e-12)
    return courses[np.argmax(near_best, axis=1)]


def pursuit_approach(rel_north: float, rel_east: float, own_v_now: tuple[float, float],
                     own_v_new: tuple[np.ndarray, np.ndarray], own_lag: np.ndarray,
                     target_speed: float, route_course: float,
                     target_alterations: np.ndarray, horizon: float, period: float,
                     safe_distance: float, safe_time: float,
                     weights: RiskWeights = RiskWeights(),
                     sample_time: float = SAMPLE_TIME) -> tuple[np.ndarray, np.ndarray]:
    """Smallest distance (m) a target replying every ``period`` can force, per own strategy.

    Parameters
    ----------
    rel_north, rel_east
        Target position relative to the own ship now (m).
    own_v_now
        The own ship's present velocity (north, east; m/s).
    own_v_new
        (I,) north and east velocities of the own strategies, sailed after ``own_lag`` (I,) s.
    target_speed, route_course, target_alterations
        The target's speed (m/s), route ``ψ_r,k`` (rad) and strategy set ``Δψₖʲ`` (J,) rad:
        at each reply it sails ``ψ_r,k + Δψₖʲ`` for one ``j``.
    horizon, period
        How far ahead (s) and how often the target replies (s).
    safe_distance, safe_time, weights
        ``D_s``, ``T_s`` and ``c_d, c_t, c`` of eq. (6), the target's objective.

    Returns
    -------
    (distance, time)
        (I,) each: the smallest sampled distance within ``[0, horizon]`` and when (s); time 0
        means the target cannot get closer than now.

    >>> import numpy as np
    >>> from navgame.models.kinematics import cpa
    >>> # own ship 12 kn north; a 12 kn ship 2 km ahead, 5 km to starboard, heading west
    >>> v = 12 * 1852 / 3600
    >>> own = np.radians([0.0, 60.0, -60.0])           # hold, 60 deg starboard, 60 deg port
    >>> d, t = pursuit_approach(2000.0, 5000.0, (v, 0.0), (v * np.cos(own), v * np.sin(own)),
    ...                         np.zeros(3), v, np.radians(270.0), np.radians(np.arange(-60, 61, 10)),
    ...                         3600.0, 60.0, 1852.0, 360.0)
    >>> d.round().tolist()                              # what it can force
    [1768.0, 28.0, 4968.0]
    >>> cpa(0.0, 0.0, v, own, 2000.0, 5000.0, v, np.radians(270.0))[0].round().tolist()   # keeping course
    [2121.0, 638.0, 4312.0]
    """
    own_vn_new, own_ve_new = (np.asarray(a, float) for a in own_v_new)
    lag = np.asarray(own_lag, float)
    alterations = np.asarray(target_alterations, float)
    # candidate courses in the tie-break order: the smallest |alteration| first
    courses = float(route_course) + alterations[np.argsort(np.abs(alterations), kind="stable")]
    steps = max(int(math.ceil(horizon / sample_time - 1e-9)), 1)
    dt = horizon / steps
    per_period = max(int(round(period / dt)), 1)
    count = lag.size
    own_n, own_e = np.zeros(count), np.zeros(count)
    tgt_n, tgt_e = np.full(count, float(rel_north)), np.full(count, float(rel_east))
    best = np.hypot(tgt_n - own_n, tgt_e - own_e)
    when = np.zeros(count)
    tvn = tve = None
    for step in range(steps):
        t = step * dt
        turned = t >= lag
        own_vn = np.where(turned, own_vn_new, own_v_now[0])
        own_ve = np.where(turned, own_ve_new, own_v_now[1])
        if step % per_period == 0:                           # the target replies
            course = _best_reply(tgt_n - own_n, tgt_e - own_e, own_vn, own_ve, target_speed,
                                 courses, safe_distance, safe_time, weights)
            tvn, tve = velocity(target_speed, course)
        own_n, own_e = own_n + own_vn * dt, own_e + own_ve * dt
        tgt_n, tgt_e = tgt_n + tvn * dt, tgt_e + tve * dt
        distance = np.hypot(tgt_n - own_n, tgt_e - own_e)
        closer = distance < best
        best, when = np.where(closer, distance, best), np.where(closer, t + dt, when)
    return best, when
