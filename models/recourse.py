"""A way out: can the own ship still answer one manoeuvre of any target (a two-stage look-ahead)?

G's decision (:mod:`navgame.models.game`) hedges against the target strategies the Rules assume
(with ``rules = "colregs"``: their Rule and "does not act"), and re-plans every period. A
target that does something else, a random turn onto the own ship, is answered at the next
decisions, and by then the cheapest acceptable strategy may have left no answer: the approach
was planned at ``D_s`` plus a margin, and a ship 2 nm off turning towards it can close that
before the own ship's turn or speed change takes effect. Here an own strategy is scored by
the target manoeuvres it could *not* answer.

**The test.** Own strategy ``i`` is sailed for ``reaction`` s (the next decisions, the tracker
seeing the turn, the own ship turning), while target ``k`` takes its strategy ``j`` now (any
of the game's target strategies: alterations either side at its speed, half of it, stopped).
Then the own ship takes any own strategy ``i'``. The pair ``(k, j)`` is *answerable* from
``i`` when

* the distance to ``k`` on ``j`` stays at least ``D_s`` over ``[0, reaction]``, and
* some ``i'`` keeps ``DCPA >= D_s`` from ``k`` on ``j`` and from every other target on its
  present course, each pair with ``TCPA`` within the horizon (a CPA beyond it does not count;
  ``i'`` is reached after the equivalent delay of its speed change,
  :func:`navgame.models.risk.own_speed_lag`, the own ship on ``i`` meanwhile).

The score of ``i`` is the number of unanswerable pairs over the targets within
``scope_range``. It is a two-stage (one move each) version of the game: the minimiser's
strategy now, the maximiser's reply, the minimiser's answer. The kinematics are straight legs:
the first leg's distance is that of the own ship on ``i`` from now (its speed lag is counted in
where it is at ``reaction``, not in the first leg's distance).

A ship 2.3 nm fine on the starboard bow (6 deg), crossing to port at 8.7 kn; own ship north at
12 kn. Of the turns to starboard at full speed, 30 deg leaves two of her 39 strategies
unanswerable, 40 deg one, 60 deg none:

>>> import math
>>> from navgame.models.risk import TrackedSituation
>>> from navgame.models.strategies import strategy_set
>>> from navgame.models.units import knots_to_mps, nm_to_m
>>> s = strategy_set("colregs")
>>> u, b = knots_to_mps(12.0), math.radians(6.0)
>>> ship = TrackedSituation(0.0, 0.0, u, 0.0, [nm_to_m(2.3) * math.cos(b)], [nm_to_m(2.3) * math.sin(b)],
...                         [knots_to_mps(8.7)], [math.radians(237.4)])
>>> turns = np.round(np.degrees(s.own_alterations))
>>> rows = [int(np.flatnonzero((turns == a) & (s.own_speed_factors == 1.0))[0]) for a in (30, 40, 60)]
>>> unanswerable_manoeuvres(ship, s, 0.0, u, rows, nm_to_m(1.0), 1200.0, 180.0, nm_to_m(6.0)).tolist()
[2, 1, 0]
"""
from __future__ import annotations

import numpy as np

from .kinematics import closest_within, dcpa_tcpa, velocity
from .hull import IMO_STOPPING_DECELERATION
from .risk import TrackedSituation, cpa_after_delay, own_speed_lag
from .strategies import StrategySet

#: Rows scored at once: the arrays are (rows, own strategies, targets, target strategies).
ROW_CHUNK = 8


def unanswerable_manoeuvres(situation: TrackedSituation, strategies: StrategySet,
                            reference_course: float, reference_speed: float, rows: np.ndarray,
                            safe_distance: float, decision_horizon: float, reaction: float,
                            scope_range: float,
                            speed_change_rate: float = IMO_STOPPING_DECELERATION) -> np.ndarray:
    """(len(rows),) per own strategy of ``rows``, how many (target within ``scope_range``,
    target strategy) manoeuvres taken now it could not answer after ``reaction`` s (module
    docstring). ``reference_speed`` 0: the own speed levels are fractions of the measured
    speed, as in :func:`navgame.models.risk.risk_matrix`."""
    rows = np.asarray(rows, dtype=int)
    s = situation
    rel_n, rel_e = s.target_north - s.own_north, s.target_east - s.own_east        # (K,)
    near = np.hypot(rel_n, rel_e) <= scope_range
    if rows.size == 0 or not near.any():
        return np.zeros(rows.size, dtype=int)
    speed = (reference_speed or s.own_speed) * strategies.own_speed_factors          # (I,)
    own_n, own_e = velocity(speed, reference_course + strategies.own_alterations)
    course = s.target_course[:, None] + strategies.target_alterations[None, :]       # (K,J)
    tgt_n, tgt_e = velocity(s.target_speed[:, None] * strategies.target_speed_factors[None, :], course)
    counts = [_count(rows[start:start + ROW_CHUNK], s, near, rel_n, rel_e, speed, own_n, own_e,
                     tgt_n, tgt_e, strategies.course_keeping_index, safe_distance,
                     decision_horizon, reaction, speed_change_rate)
              for start in range(0, rows.size, ROW_CHUNK)]
    return np.concatenate(counts)


def _count(rows, s, near, rel_n, rel_e, speed, own_n, own_e, tgt_n, tgt_e, j0, safe_distance,
           horizon, reaction, rate):
    """:func:`unanswerable_manoeuvres` for one chunk of rows (R,); shapes in the comments."""
    vi_n, vi_e = own_n[rows], own_e[rows]                                            # (R,)
    # first leg, [0, reaction]: own on i, target k on j
    w_n, w_e = tgt_n[None] - vi_n[:, None, None], tgt_e[None] - vi_e[:, None, None]   # (R,K,J)
    first_ok = closest_within(rel_n[None, :, None], rel_e[None, :, None], w_n, w_e, reaction)[0] >= safe_distance
    # where the own ship is at `reaction`: at speed i after its equivalent speed-change delay
    early = np.minimum(own_speed_lag(speed[rows], s.own_speed, rate), reaction)
    now_n, now_e = velocity(s.own_speed, s.own_course)
    at_n = now_n * early + vi_n * (reaction - early)
    at_e = now_e * early + vi_e * (reaction - early)                                  # (R,)
    p_n = rel_n[None, :, None] + tgt_n[None] * reaction - at_n[:, None, None]
    p_e = rel_e[None, :, None] + tgt_e[None] * reaction - at_e[:, None, None]        # (R,K,J)
    delay = own_speed_lag(speed[None, :], speed[rows][:, None], rate)               # (R,I')
    # every other target on its course, from where it is at `reaction`, for each answer i'
    d_o, t_o = cpa_after_delay(p_n[:, None, :, j0], p_e[:, None, :, j0],
                               (vi_n[:, None, None], vi_e[:, None, None]),
                               (own_n[None, :, None], own_e[None, :, None]),
                               (tgt_n[None, None, :, j0], tgt_e[None, None, :, j0]), delay[:, :, None])
    misses = ~((d_o >= safe_distance) | (t_o > horizon))
    others_kept = (misses.sum(axis=2, keepdims=True) - misses) == 0                  # (R,I',K)
    # the answer "hold i" first: it answers most manoeuvres, and only the rest need every i'
    d_i, t_i = dcpa_tcpa(p_n, p_e, tgt_n[None] - vi_n[:, None, None], tgt_e[None] - vi_e[:, None, None])
    held_kept = others_kept[np.arange(rows.size), rows][:, :, None]                 # (R,K,1)
    answerable = first_ok & (((d_i >= safe_distance) | (t_i > horizon)) & held_kept)
    r, k, j = np.nonzero(first_ok & ~answerable & near[None, :, None])                # (P,) each
    if r.size:
        d_k, t_k = cpa_after_delay(p_n[r, k, j][:, None], p_e[r, k, j][:, None],
                                   (vi_n[r][:, None], vi_e[r][:, None]), (own_n[None], own_e[None]),
                                   (tgt_n[k, j][:, None], tgt_e[k, j][:, None]), delay[r])  # (P,I')
        answers = ((d_k >= safe_distance) | (t_k > horizon)) & others_kept[r, :, k]
        answerable[r, k, j] = answers.any(axis=1)
    answerable |= ~near[None, :, None]
    return np.count_nonzero(~answerable, axis=(1, 2))
