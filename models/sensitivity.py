"""Sensitivity of safe control to errors in the process state (Lisowski 2023, §4.2, eq. 10).

The article measures the sensitivity of the collision risk to a deviation of one measured state
component ``x_e`` from its actual value ``x`` (eq. 10)::

    s_x = (r(x_e) - r(x)) / r(x),   x in {V_0, psi_0, V_k, psi_k, D_k, N_k, D_s, t_s}

where ``r`` is the collision risk of eq. (6) as the control-quality index of eq. (9),
``Q = min_i max_j r_k`` for game control (eq. 7). This module holds the numerics of both
readings used by navgame (no I/O, no simulation):

**Static** (one decision on a known situation, :func:`static_sensitivity`). The decision of
:func:`navgame.models.game.decide` is taken from the situation with component ``x`` in error by
``delta`` (:func:`erroneous_data`); two risks are read off it:

* ``game_value``: ``Q(x_e)``, the game value of that decision on the erroneous data (what the
  controller computes, eq. 7 on ``x_e``) -- the literal eq. (9)-(10);
* ``true_risk``: the risk of the strategy chosen from ``x_e`` evaluated on the *true* situation
  with the true ``D_s``: ``max_k r_k(i_e, j_0)``, targets keeping course (what that decision
  would really cost).

Both are compared with the same quantity from the error-free decision. The step time ``t_s``
does not enter a single decision; for ``x = t_s`` both risks are those of the *second* decision,
taken on the true situation after every ship has sailed its first decision (own ship on its
ordered course, turning at once, targets on their courses) for ``t_s + delta``
(:func:`sailed`).

**Dynamic** (a closed-loop run, :func:`max_true_risk`). The risk actually met: the maximum over
the run's samples and the targets of ``r_k`` of eq. (6), computed from the *true* recorded
positions and velocities of the ships (:func:`risk_history`) with the true ``D_s`` and ``T_s``.

>>> sensitivity(1.25, 1.0)
0.25
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .game import ControllerParameters, decide
from .kinematics import dcpa_tcpa, position_from_range_bearing, range_bearing, velocity
from .risk import RiskWeights, TrackedSituation, collision_risk, risk_matrix
from .units import wrap_to_2pi

#: The state components of eq. (10), in the order of Figures 9-12.
COMPONENTS = ("V0", "psi0", "Vk", "psik", "Dk", "Nk", "Ds", "ts")
#: Components that are angles (the article's first conclusion: course and bearing).
ANGULAR_COMPONENTS = ("psi0", "psik", "Nk")
#: Components that are ARPA/log/gyro measurements (the others are control parameters).
MEASURED_COMPONENTS = ("V0", "psi0", "Vk", "psik", "Dk", "Nk")


def sensitivity(risk_erroneous, risk_true):
    """Eq. (10): ``s_x = (r(x_e) - r(x)) / r(x)``; NaN where ``r(x)`` is not positive.

    Broadcasts over arrays.

    >>> float(sensitivity(1.5, 2.0))
    -0.25
    """
    r_e = np.asarray(risk_erroneous, dtype=float)
    r = np.asarray(risk_true, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(r > 0.0, (r_e - r) / np.where(r > 0.0, r, 1.0), np.nan)
    return s if s.ndim else float(s)


@dataclass(frozen=True)
class StateError:
    """An error ``delta`` of one component of eq. (10), in SI.

    ``delta`` is m/s for ``V0``, ``Vk``; rad for ``psi0``, ``psik``, ``Nk``; m for ``Dk``; a
    fraction of ``D_s`` for ``Ds`` (0.5 = +50 %); s for ``ts``.
    """

    component: str
    delta: float

    def __post_init__(self):
        if self.component not in COMPONENTS:
            raise ValueError(f"component = {self.component!r}: must be one of {COMPONENTS}")
        if not math.isfinite(self.delta):
            raise ValueError(f"delta = {self.delta!r} must be finite")


def erroneous_safe_distance(safe_distance: float, fraction: float) -> float:
    """The safe distance with a relative error: ``D_s (1 + delta)`` (``fraction`` = delta, e.g.
    0.25 for +25 %), the D_s component of eq. (10)."""
    if not 1.0 + fraction > 0.0:
        raise ValueError(f"D_s error {fraction!r} leaves no positive safe distance")
    return safe_distance * (1.0 + fraction)


def erroneous_data(situation: TrackedSituation, params: ControllerParameters,
                   error: StateError) -> tuple[TrackedSituation, ControllerParameters]:
    """The data a decision sees when component ``error.component`` is off by ``error.delta``.

    Every target gets the same error (a systematic sensor error, like the ARPA biases):

    ========  ==================================================================
    V0        own speed ``V_0 + delta`` (log), floored at 0
    psi0      own course ``psi_0 + delta`` (gyro): the alterations are taken from it,
              so the reference course and the present course both move by ``delta``
    Vk        every target speed ``V_k + delta``, floored at 0
    psik      every target course ``psi_k + delta``
    Dk        every range ``D_k + delta`` along the target's bearing (floored at 0)
    Nk        every bearing ``N_k + delta`` at the target's range
    Ds        safe distance ``D_s (1 + delta)`` (the navigator's assessment)
    ts        step time ``t_s + delta`` (decision period)
    ========  ==================================================================
    """
    s, d = situation, error.delta
    component = error.component
    if component == "V0":
        return replace(s, own_speed=max(0.0, s.own_speed + d)), params
    if component == "psi0":
        return (replace(s, own_course=wrap_to_2pi(s.own_course + d)),
                replace(params, reference_course=params.reference_course + d))
    if component == "Vk":
        return replace(s, target_speed=np.maximum(s.target_speed + d, 0.0)), params
    if component == "psik":
        return replace(s, target_course=np.mod(s.target_course + d, 2.0 * np.pi)), params
    if component in ("Dk", "Nk"):
        rng, brg = range_bearing(s.target_north - s.own_north, s.target_east - s.own_east)
        if component == "Dk":
            rng = np.maximum(rng + d, 0.0)
        else:
            brg = brg + d
        north, east = position_from_range_bearing(rng, brg)
        return replace(s, target_north=s.own_north + north, target_east=s.own_east + east), params
    if component == "Ds":
        return s, replace(params, safe_distance=erroneous_safe_distance(params.safe_distance, d))
    return s, replace(params, decision_period=params.decision_period + d)   # ts (validated)


def sailed(situation: TrackedSituation, own_course: float, duration: float) -> TrackedSituation:
    """The situation after ``duration`` (s) on straight lines: the own ship on ``own_course``
    (an instant turn, as the decision model assumes), every target on its course and speed."""
    own_vn, own_ve = velocity(situation.own_speed, own_course)
    vn, ve = velocity(situation.target_speed, situation.target_course)
    return replace(situation, own_north=situation.own_north + own_vn * duration,
                   own_east=situation.own_east + own_ve * duration,
                   own_course=wrap_to_2pi(own_course),
                   target_north=situation.target_north + vn * duration,
                   target_east=situation.target_east + ve * duration)


def strategy_true_risk(situation: TrackedSituation, params: ControllerParameters,
                       strategy_index: int) -> float:
    """``max_k r_k(i, j_0)``: eq. (6) risk of own strategy ``i`` against course-keeping targets."""
    if situation.target_count == 0:
        return 0.0
    matrix = risk_matrix(situation, params.strategies, params.reference_course,
                         params.safe_distance, params.safe_time, params.weights,
                         params.advance_time)
    return float(matrix.risk[strategy_index, :, matrix.course_keeping_index].max())


@dataclass(frozen=True)
class StaticRisk:
    """Risks of one decision (see the module docstring): ``Q`` on its own data and the true risk."""

    game_value: float
    true_risk: float
    strategy_index: int
    course_alteration: float


def static_risk(situation: TrackedSituation, params: ControllerParameters,
                error: StateError) -> StaticRisk:
    """Risks of the decision taken with ``error`` on the true ``situation`` and ``params``.

    For ``ts`` this is the second decision, after sailing the first for ``t_s + delta``
    (true data throughout); for every other component the first decision, on
    :func:`erroneous_data`, its true risk evaluated on the true situation.
    """
    if error.component == "ts":
        period = params.decision_period + error.delta
        if not period > 0.0:
            raise ValueError(f"t_s error {error.delta!r} leaves no positive step time")
        first = decide(situation, params)
        later = sailed(situation, first.course_order, period)
        decision = decide(later, params)
        true_risk = strategy_true_risk(later, params, decision.strategy_index)
    else:
        seen, used = erroneous_data(situation, params, error)
        decision = decide(seen, used)
        true_risk = strategy_true_risk(situation, params, decision.strategy_index)
    return StaticRisk(game_value=float(decision.game_value), true_risk=true_risk,
                      strategy_index=int(decision.strategy_index),
                      course_alteration=float(decision.course_alteration))


@dataclass(frozen=True)
class StaticSensitivity:
    """Static eq. (10) of one error: both readings and the risks they come from."""

    game_value: float            # s from Q(x_e) vs Q(x)
    true_risk: float             # s from the true risk of the decisions
    erroneous: StaticRisk
    error_free: StaticRisk


def static_sensitivity(situation: TrackedSituation, params: ControllerParameters,
                       error: StateError) -> StaticSensitivity:
    """Eq. (10) for one decision: ``error`` against the same component without error."""
    erroneous = static_risk(situation, params, error)
    error_free = static_risk(situation, params, StateError(error.component, 0.0))
    return StaticSensitivity(
        game_value=sensitivity(erroneous.game_value, error_free.game_value),
        true_risk=sensitivity(erroneous.true_risk, error_free.true_risk),
        erroneous=erroneous, error_free=error_free)


# -- the risk actually met in a run ----------------------------------------------------------
def velocity_from_positions(time, north, east):
    """North and east velocity (m/s) from sampled positions: ``numpy.gradient`` (second-order
    central differences inside, one-sided at the ends) along axis 0; ``north``/``east`` may be
    (samples,) or (samples, ships)."""
    time = np.asarray(time, dtype=float)
    if time.ndim != 1 or time.shape[0] < 2:
        raise ValueError("velocity_from_positions needs at least two samples")
    return (np.gradient(np.asarray(north, float), time, axis=0),
            np.gradient(np.asarray(east, float), time, axis=0))


def risk_history(own_north, own_east, own_vnorth, own_veast, target_north, target_east,
                 target_vnorth, target_veast, safe_distance: float, safe_time: float,
                 weights: RiskWeights = RiskWeights()) -> np.ndarray:
    """Eq. (6) risk of every target at every sample, shape (samples, K), from true motion.

    Own arrays are (samples,), target arrays (samples, K); DCPA, TCPA and range come from the
    true relative position and velocity at each sample (:func:`navgame.models.kinematics.dcpa_tcpa`).
    """
    own = [np.asarray(a, float)[:, None] for a in (own_north, own_east, own_vnorth, own_veast)]
    tgt = [np.asarray(a, float) for a in (target_north, target_east, target_vnorth, target_veast)]
    rel_n, rel_e = tgt[0] - own[0], tgt[1] - own[1]
    dcpa, tcpa = dcpa_tcpa(rel_n, rel_e, tgt[2] - own[2], tgt[3] - own[3])
    return collision_risk(dcpa, tcpa, np.hypot(rel_n, rel_e), safe_distance, safe_time, weights)


@dataclass(frozen=True)
class MaxRisk:
    """The largest true risk of a run, where (sample) and with whom (0-based target) it was met."""

    risk: float
    sample: int
    target: int


def max_true_risk(time, own_north, own_east, target_north, target_east, safe_distance: float,
                  safe_time: float, weights: RiskWeights = RiskWeights()) -> MaxRisk:
    """Risk actually met: ``max_t max_k r_k(t)`` (eq. 6) from true recorded positions.

    Velocities are differentiated from the positions (:func:`velocity_from_positions`), so
    only the ships' true tracks enter; target arrays are (samples, K).
    """
    own_vn, own_ve = velocity_from_positions(time, own_north, own_east)
    tgt_vn, tgt_ve = velocity_from_positions(time, target_north, target_east)
    risk = risk_history(own_north, own_east, own_vn, own_ve, target_north, target_east,
                        tgt_vn, tgt_ve, safe_distance, safe_time, weights)
    sample, target = np.unravel_index(int(np.argmax(risk)), risk.shape)
    return MaxRisk(float(risk[sample, target]), int(sample), int(target))
