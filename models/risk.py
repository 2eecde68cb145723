"""Collision risk (Lisowski 2023, eq. 6) and the risk matrix of one decision (§3.1).

The collision risk of the own ship and target k is the author's mean-square reference measure of
the current situation ``CS(D_min^k, T_min^k, D_k)`` against the safe situation ``SS(D_s, T_s)``
(Lisowski 2023, eq. 6; docs/architecture.md §4)::

    r_k = [ c_d (DCPA/D_s)^2 + c_t (TCPA/T_s)^2 + c (D_k/D_s)^2 ]^(-1/2)

with ``DCPA = D_min^k``, ``TCPA = T_min^k``, ``D_k`` the present range, ``D_s`` the safe
distance, ``T_s`` the safe time and weights ``c_d = c_t = 0.4, c = 0.5`` for dense traffic
(article §3.1).

The risk matrix ``R[r_k(Δψ₀ⁱ, Δψₖʲ)]`` has one row per own strategy and one column per pair
(target k, target strategy j). Entry (i, (k, j)) is ``r_k`` with the own ship on
``ψ_ref + Δψ₀ⁱ`` and target k on ``ψ_k + Δψₖʲ``, DCPA and TCPA computed for that pair with
:func:`navgame.models.kinematics.dcpa_tcpa`, broadcast over own strategies × targets × target
strategies in one call. Every tracked target counts for every pair (docs/architecture.md §4
step 1): a target that recedes under a pair has DCPA = its present range and TCPA = 0.

>>> round(float(collision_risk(1852.0, 360.0, 1852.0, 1852.0, 360.0)), 6)   # [0.4+0.4+0.5]^-1/2
0.877058
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .kinematics import closest_within, dcpa_tcpa, velocity
from .strategies import StrategySet

#: Floor of the bracket of eq. (6), so that a collision now (DCPA = TCPA = D_k = 0) gives a
#: large finite risk (1e6) instead of infinity: the LP and the FMU outputs stay finite.
MIN_RISK_BRACKET = 1e-12


@dataclass(frozen=True)
class RiskWeights:
    """Weights ``c_d`` (DCPA), ``c_t`` (TCPA) and ``c`` (range) of eq. (6), each in [0, 1].

    The defaults are the article's values for concentrated traffic (§3.1); for greater distances
    between objects it gives ``c_d = c_t = 0.5, c = 0.1``.
    """

    distance: float = 0.4
    time: float = 0.4
    range: float = 0.5

    def __post_init__(self):
        for name in ("distance", "time", "range"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                raise ValueError(f"weight_{name} = {value!r} must be in [0, 1]")
        if self.distance + self.time + self.range <= 0.0:
            raise ValueError("weight_distance, weight_time and weight_range are all 0: "
                             "the collision risk (eq. 6) is undefined")


def collision_risk(dcpa, tcpa, range_, safe_distance: float, safe_time: float,
                   weights: RiskWeights = RiskWeights()):
    """Collision risk ``r_k`` of eq. (6) (Lisowski 2023), broadcast over array arguments.

    Parameters
    ----------
    dcpa, tcpa, range_
        ``D_min^k`` (m), ``T_min^k`` (s) and present range ``D_k`` (m); arrays broadcast.
    safe_distance, safe_time
        ``D_s`` (m) and ``T_s`` (s), both > 0.
    weights
        ``c_d, c_t, c``.

    Returns
    -------
    numpy.ndarray
        ``[c_d (DCPA/D_s)^2 + c_t (TCPA/T_s)^2 + c (D_k/D_s)^2]^(-1/2)``; the bracket is floored at
        :data:`MIN_RISK_BRACKET`, so the risk is finite (at most 1e6).

    Examples
    --------
    Everything at its safe value with the dense-traffic weights: ``(0.4 + 0.4 + 0.5)^(-1/2)``.

    >>> round(float(collision_risk(1000.0, 600.0, 1000.0, 1000.0, 600.0)), 6)
    0.877058
    """
    d = np.asarray(dcpa, float) / safe_distance
    t = np.asarray(tcpa, float) / safe_time
    rng = np.asarray(range_, float) / safe_distance
    bracket = weights.distance * d * d + weights.time * t * t + weights.range * rng * rng
    return 1.0 / np.sqrt(np.maximum(bracket, MIN_RISK_BRACKET))


@dataclass(frozen=True)
class TrackedSituation:
    """The navigational situation at a decision, as the ARPA tracker sees it (SI units).

    ``own_*`` are scalars; ``target_*`` are arrays of shape ``(K,)``, one entry per tracked
    target (north/east in the local frame, speed and true course over ground).
    ``own_course`` is the present course; it matters only with an advance time (see
    :func:`risk_matrix`). ``target_ids`` (K,) names each target from one decision to the next
    (the tracker's slot; default ``0 … K−1``), for what the controller remembers of a target.
    """

    own_north: float
    own_east: float
    own_speed: float
    own_course: float
    target_north: np.ndarray
    target_east: np.ndarray
    target_speed: np.ndarray
    target_course: np.ndarray
    target_ids: np.ndarray | None = None

    def __post_init__(self):
        names = ("target_north", "target_east", "target_speed", "target_course")
        arrays = [np.array(getattr(self, name), dtype=float, ndmin=1) for name in names]
        if len({a.shape for a in arrays}) != 1 or arrays[0].ndim != 1:
            raise ValueError("target_north, target_east, target_speed and target_course must be "
                             "1-D arrays of one length")
        for name, a in zip(names, arrays):
            a.flags.writeable = False
            object.__setattr__(self, name, a)
        for name in ("own_north", "own_east", "own_speed", "own_course"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} = {getattr(self, name)!r} is not finite")
        if not all(np.isfinite(a).all() for a in arrays):
            raise ValueError("target state contains non-finite values")
        if self.own_speed < 0.0 or (self.target_speed < 0.0).any():
            raise ValueError("own_speed and target_speed must be >= 0")
        count = arrays[0].shape[0]
        ids = np.arange(count) if self.target_ids is None else np.array(self.target_ids, dtype=int, ndmin=1)
        if ids.shape != (count,) or np.unique(ids).size != count:
            raise ValueError(f"target_ids must be {count} distinct integers, got {self.target_ids!r}")
        ids.flags.writeable = False
        object.__setattr__(self, "target_ids", ids)

    @property
    def target_count(self) -> int:
        """Number ``K`` of tracked targets."""
        return self.target_north.shape[0]

    @property
    def ranges(self) -> np.ndarray:
        """Present ranges ``D_k`` (m) of the targets."""
        return np.hypot(self.target_north - self.own_north, self.target_east - self.own_east)


@dataclass(frozen=True, eq=False)
class RiskMatrix:
    """Risk, DCPA and TCPA of every (own strategy i, target k, target strategy j), shape (I, K, J).

    The game's matrix is :meth:`game_matrix`: rows i, columns (k, j) with column index
    ``k · J + j`` (all target strategies, game control G) or ``k`` (course keeping only,
    non-game control NG).
    """

    risk: np.ndarray
    dcpa: np.ndarray
    tcpa: np.ndarray
    ranges: np.ndarray
    own_alterations: np.ndarray
    target_alterations: np.ndarray
    course_keeping_index: int
    own_speed_factors: np.ndarray | None = None
    target_speed_factors: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(I, K, J)``."""
        return self.risk.shape

    def assumed(self, array: np.ndarray, course_keeping_only: bool) -> np.ndarray:
        """``array`` (I, K, J) as the game's (I, columns) layout: all j, or j₀ only."""
        if course_keeping_only:
            return array[:, :, self.course_keeping_index]
        return array.reshape(array.shape[0], -1)

    def game_matrix(self, course_keeping_only: bool = False) -> np.ndarray:
        """The risk matrix R of the game: (I, K·J) for G, (I, K) for NG (eq. 8)."""
        return self.assumed(self.risk, course_keeping_only)

    def column_target(self, column: int, course_keeping_only: bool = False) -> int:
        """0-based target index k of game column ``column``."""
        return int(column) if course_keeping_only else int(column) // self.shape[2]


def cpa_after_delay(rel_north, rel_east, own_v_now, own_v_new, target_v, advance_time):
    """DCPA/TCPA when the own ship keeps its present velocity for ``advance_time`` (s), then turns.

    The minimum distance is the smaller of the minimum over ``[0, t_a]`` (present own velocity)
    and the CPA after ``t_a`` (new own velocity); targets take their strategy at once.

    The first leg depends on the own strategy only through ``t_a``. When ``t_a`` varies along
    the first axis alone and takes few values there (the risk matrix: one per speed level of
    65 own strategies), the first leg is computed once per value and indexed back; every
    element is the same floating-point operation either way, so the results are identical.
    """
    v1n, v1e = target_v[0] - own_v_now[0], target_v[1] - own_v_now[1]
    advance = np.asarray(advance_time, float)
    distinct = _distinct_first_axis(advance, rel_north, rel_east, v1n, v1e)
    if distinct is None:
        d1, t1, pa_n, pa_e = _first_leg(rel_north, rel_east, v1n, v1e, advance)
    else:
        delays, rows = distinct
        d1, t1, pa_n, pa_e = (leg[rows] for leg in _first_leg(rel_north, rel_east, v1n, v1e, delays))
    d2, t2 = dcpa_tcpa(pa_n, pa_e, target_v[0] - own_v_new[0], target_v[1] - own_v_new[1])
    first = d1 < d2
    return np.minimum(d1, d2), np.where(first, t1, advance + t2)


def _first_leg(rel_north, rel_east, v1n, v1e, advance):
    """Minimum distance and its time over ``[0, t_a]`` on the present velocities, and the
    relative position at ``t_a``: ``(d1, t1, p_n(t_a), p_e(t_a))``."""
    d1, t1 = closest_within(rel_north, rel_east, v1n, v1e, advance)
    return d1, t1, rel_north + v1n * advance, rel_east + v1e * advance


def _distinct_first_axis(advance: np.ndarray, *first_leg_inputs):
    """``(delays, rows)`` with ``advance == delays[rows]`` along axis 0 when ``advance`` varies
    on its first axis only, the other first-leg inputs do not vary there, and values repeat;
    None otherwise (compute the first leg directly)."""
    if advance.ndim == 0 or advance.shape[0] < 2 or any(n != 1 for n in advance.shape[1:]):
        return None
    # an input with more axes would put its own axes first in the broadcast result
    if any(np.ndim(x) > advance.ndim or (np.ndim(x) == advance.ndim and np.shape(x)[0] != 1)
           for x in first_leg_inputs):
        return None
    delays, rows = np.unique(advance.reshape(advance.shape[0]), return_inverse=True)
    if delays.size == advance.shape[0]:
        return None
    return delays.reshape((-1,) + advance.shape[1:]), rows.reshape(-1)


def own_speed_lag(speeds: np.ndarray, present_speed: float, speed_change_rate: float) -> np.ndarray:
    """Equivalent advance time (s) of a speed change: ``|u_i − u| / (2 a)``.

    A ship that changes speed from ``u`` to ``u_i`` at the constant rate ``a`` (m/s²) is, once
    at ``u_i``, exactly where it would be had it kept ``u`` for ``|u_i − u|/(2a)`` and then
    jumped to ``u_i`` (the area under the speed ramp). The surge response of
    :mod:`navgame.models.ship` is rate-limited at this rate over most of a large change.

    >>> own_speed_lag(np.array([6.0, 3.0]), 6.0, 0.01).tolist()
    [0.0, 150.0]
    """
    return np.abs(speeds - present_speed) / (2.0 * speed_change_rate)


def risk_matrix(situation: TrackedSituation, strategies: StrategySet, reference_course: float,
                safe_distance: float, safe_time: float, weights: RiskWeights = RiskWeights(),
                advance_time: float = 0.0, reference_speed: float = 0.0,
                speed_change_rate: float = 0.0123) -> RiskMatrix:
    """The risk matrix ``R[r_k(Δψ₀ⁱ, Δψₖʲ)]`` of one decision (Lisowski 2023, §3.1, eq. 6).

    Parameters
    ----------
    situation
        Own and tracked-target state.
    strategies
        Own alterations ``Δψ₀ⁱ`` (relative to ``reference_course``) and target alterations
        ``Δψₖʲ`` (relative to each target's course).
    reference_course
        ``ψ_ref`` (rad): own course i is ``ψ_ref + Δψ₀ⁱ``.
    safe_distance, safe_time
        ``D_s`` (m), ``T_s`` (s) of eq. (6).
    weights
        ``c_d, c_t, c`` of eq. (6).
    advance_time
        ``t_a`` (s, default 0): the own ship keeps its present course ``situation.own_course``
        for ``t_a`` before sailing course i (finite turning, docs/architecture.md §4); DCPA is
        then the minimum distance over both legs, TCPA its time. 0 is the article's instant
        alteration.

    Returns
    -------
    RiskMatrix
        ``risk``, ``dcpa``, ``tcpa`` of shape ``(I, K, J)``; built by numpy broadcasting
        (I, 1, 1) × (1, K, 1) × (1, K, J), no Python loop over strategies or targets.
    """
    if not (math.isfinite(advance_time) and advance_time >= 0.0):
        raise ValueError(f"advance_time = {advance_time!r} s must be finite and >= 0")
    if not (math.isfinite(reference_speed) and reference_speed >= 0.0):
        raise ValueError(f"reference_speed = {reference_speed!r} m/s must be finite and >= 0")
    if not (math.isfinite(speed_change_rate) and speed_change_rate > 0.0):
        raise ValueError(f"speed_change_rate = {speed_change_rate!r} m/s2 must be finite and > 0")
    own_factors = strategies.own_speed_factors
    target_factors = strategies.target_speed_factors
    own_course = reference_course + strategies.own_alterations[:, None, None]           # (I,1,1)
    own_speed = (reference_speed or situation.own_speed) * own_factors[:, None, None]
    target_course = (situation.target_course[None, :, None]
                     + strategies.target_alterations[None, None, :])                    # (1,K,J)
    own_v = velocity(own_speed, own_course)
    target_v = velocity(situation.target_speed[None, :, None] * target_factors[None, None, :],
                        target_course)
    rel_north = (situation.target_north - situation.own_north)[None, :, None]          # (1,K,1)
    rel_east = (situation.target_east - situation.own_east)[None, :, None]
    lag = own_speed_lag(own_speed, situation.own_speed, speed_change_rate)
    if advance_time > 0.0 or lag.any():
        own_v_now = velocity(situation.own_speed, situation.own_course)
        dcpa, tcpa = cpa_after_delay(rel_north, rel_east, own_v_now, own_v, target_v,
                                       advance_time + lag)
    else:
        dcpa, tcpa = dcpa_tcpa(rel_north, rel_east, target_v[0] - own_v[0],
                               target_v[1] - own_v[1])
    ranges = situation.ranges
    risk = collision_risk(dcpa, tcpa, ranges[None, :, None], safe_distance, safe_time, weights)
    return RiskMatrix(risk=risk, dcpa=dcpa, tcpa=tcpa, ranges=ranges,
                      own_alterations=strategies.own_alterations,
                      target_alterations=strategies.target_alterations,
                      course_keeping_index=strategies.course_keeping_index,
                      own_speed_factors=own_factors, target_speed_factors=target_factors)
