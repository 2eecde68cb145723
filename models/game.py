"""Game (G) and non-game (NG) control of the own ship (Lisowski 2023, §3, eqs. 7 and 8).

**Matrix game.** The own ship (rows, minimiser) plays against the encountered objects (columns,
maximiser) on the collision-risk matrix ``R`` (:mod:`navgame.models.risk`). The game's value in
mixed strategies (eq. 7, ``Q^G = min_i max_j r_k``) and the own optimal mixed strategy ``p``
solve the linear program (the minimax theorem written as a linear program; Dantzig, "A proof
of the equivalence of the programming problem and the game problem", 1951)::

    minimise  v   over (p, v)
    subject to  Rᵀ p <= v 1,   Σ p = 1,   p >= 0

solved by HiGHS through ``highspy`` (a fresh solver object per solve, console output off; the
model is passed column-wise, no per-call parsing: ``scipy.optimize.linprog(method="highs")``
runs the same solver with 1–5 ms of fixed cost per call, more than the solve itself on these
games, docs/architecture.md §4). Its dual is the maximiser's LP
``max w s.t. R q >= w 1, Σ q = 1, q >= 0``, so the targets' optimal mixed strategy is read off
the same solve: ``q = −y``, the row duals of the inequality constraints. One LP per decision
gives both players' strategies ("dual linear programming", article §3.1).

Before the solve, columns that are weakly dominated for the maximiser (entrywise no larger than
another column; exact duplicates keep the first) are dropped. This changes neither the value nor
the own optimal strategies, and the dual gives them probability 0 (see
:func:`dominated_columns`).

**Non-game control** assumes that the targets keep their courses: one column per target, and
with no adversary left the own ship minimises the risk of its most dangerous target in pure
strategies, ``Q^NG = min_i max_k r_k`` (eq. 8, :func:`solve_pure_minimax`).

**Decision** (docs/architecture.md §4, steps 2–3). A pair (i, column) *constrains* when
``0 <= TCPA <= decision_horizon``, and, with ``horizon_scope = "target"`` (default), also when
the route (row 0, no alteration) meets its column (a target, or a target strategy) ahead within
the horizon, however late strategy i meets it: an alteration that only postpones a close
approach past the horizon is not safe (:func:`constraining_pairs`; ``"pair"`` is the earlier
rule without that part). Own strategy i is *acceptable* when ``DCPA >= D_s`` for every
constraining pair of every assumed column. Candidate rows, in order of fallback:

====================  =======================================  =====================
fallback level        G (all target strategies assumed)        NG (course keeping)
====================  =======================================  =====================
0                     acceptable against every column           acceptable
1 (fallback a)        acceptable against course keeping (j₀)    —
2 (fallback b)        all own strategies                        all own strategies
====================  =======================================  =====================

What is taken at each level (``chosen_by``, :data:`CHOICES`):

* **level 0**: ``min-deviation`` (default) the candidate with the smallest alteration (G with
  ``rules = "colregs"``: of those within ``recourse_band`` of the cheapest, the cheapest that
  leaves the fewest target manoeuvres it could not answer, ``"way-out"``,
  :func:`way_out_strategy`), ``min-risk`` the game solution on the candidates;
* **level 1** (G only; parameter ``hedge``): ``"robust"`` (default) the candidate whose
  smallest DCPA over *every* target strategy is largest (:func:`robust_strategy`): of the
  strategies safe against course keeping, the one the worst manoeuvre of any target hurts least;
  among the candidates that keep course-keeping targets ``robust_margin`` (default 0.1 nm)
  beyond the acceptance distance ``D_s + safe_distance_margin`` when there are any, else among
  all (:func:`robust_hedge`): a hedge that is barely safe against the targets as they are is
  lost again a few decisions later, after the own ship has turned for it;
  ``"game"`` the game solution on the candidates (the article read literally);
  ``"course-keeping"`` the smallest such alteration (NG's choice);
* **level 2** (parameter ``fallback``): ``"time-ordered"`` (default) the latest-conflict
  strategy when its first violation is with another target than the max-dcpa strategy's first
  (it clears that conflict now and leaves a later one to later decisions), else the max-dcpa
  strategy (:func:`time_ordered_strategy`); ``"max-dcpa"`` the largest
  smallest DCPA over the constraining pairs (:func:`max_dcpa_strategy`); ``"latest-conflict"``
  the strategy whose first predicted violation of D_s is latest
  (:func:`latest_conflict_strategy`); ``"game"`` the game solution over all strategies (the
  article read literally);
* with ``rules = "colregs"`` and a target seen to close (:func:`decide`), G's default
  ``time-ordered`` fallback takes max-dcpa on the pursuit prediction: a pursuer renews its
  conflict every period, so postponing it gains nothing; while no target seen to close is
  confirmed by ``closing_confirmations`` manoeuvres, among the strategies that keep ``D_s``
  from every target on its present course when there are any (:func:`_safe_from_the_others`);
* with ``rules = "article"``, G plays a target seen to alter towards the own ship
  ``closing_confirmations`` times (default 2) as a pursuer that re-aims every period
  (:func:`pursued`, :class:`GameController`);
* **hysteresis** (levels 1 and 2, parameter ``hysteresis``, default 0.05 nm with the article's
  reading, 0 with the Rules; none against a pursuer): where ``robust`` or
  ``max-dcpa`` took a row, the order in force is kept instead (``"held"``) while it is still a
  candidate and its smallest DCPA is within ``hysteresis`` of the chosen row's (:func:`_held`;
  the previous decision's row, passed by :class:`GameController`, none after "no-threat").

Why navgame's defaults depart from the article read literally (docs/safe_game_control.md, with
the commands and the numbers): on Table 1 over 20 seeds the game solution at level 1 jumps
between 0 and 60 deg as the game's mixed strategy shifts, and the own ship, never on either
course long, ends at level 2 with no room; max-dcpa at level 2 weighs a conflict 28 min ahead
like one 10 min ahead and turns onto the imminent one; latest-conflict at level 2 fixes that but
holds courses onto crossing and overtaking targets it cannot clear (encounter benchmark);
time-ordered takes latest-conflict's order only where it clears a conflict now; with the
horizon applied per pair an alteration that only postponed an approach past the horizon counted
as safe, and the own ship crept into the encounter (:func:`constraining_pairs`). The
game fallback also held courses onto course-keeping targets there (BENCHMARK.md). G's level-0
and level-1 candidates are all acceptable against course-keeping targets and G reaches level 2
only when no strategy is, so in the predicted picture of one
decision G is never less safe than NG against targets that keep course; in the closed loop that
is a measured property (docs/safe_game_control.md), not a theorem. With ``min-deviation`` G
alters at least as much as NG whenever NG finds an acceptable strategy (G's candidates are a
subset of NG's acceptable set).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import highspy
import numpy as np

from .colregs import GIVE_WAY_CODES, STAND_ON_CODES, Encounter
from .colregs_rules import (NOT_UNDER_WAY, RULES, RuleConstraints, RuleParameters,
                            avoidable_by_give_way, closing_manoeuvres, not_to_port_of,
                            own_encounters, rule_constraints)
from .kinematics import velocity
from .pursuit import PURSUIT_HORIZON, pursuit_approach
from .recourse import ROW_CHUNK, unanswerable_manoeuvres
from .risk import (RiskMatrix, RiskWeights, TrackedSituation, collision_risk, own_speed_lag,
                   risk_matrix)
from .hull import IMO_STOPPING_DECELERATION
from .strategies import StrategySet, strategy_set
from .units import minutes_to_s, nm_to_m, wrap_to_2pi

ALGORITHMS = ("G", "NG")
SELECTIONS = ("min-deviation", "min-risk")
#: What G orders at fallback level 1 (acceptable against course-keeping targets, but against
#: no set of target manoeuvres): "robust" (default) the candidate whose smallest DCPA over every
#: target strategy is largest (:func:`robust_strategy`); "game" the game solution over those
#: candidates (the article read literally); "course-keeping" the smallest such alteration, NG's
#: choice.
HEDGES = ("game", "robust", "course-keeping")
#: What fallback (b), level 2 (no strategy acceptable even against course-keeping targets),
#: orders: "time-ordered" (default) the latest-conflict strategy when it clears the conflict the
#: max-dcpa strategy runs into first, else the max-dcpa strategy (:func:`time_ordered_strategy`); "max-dcpa" the strategy whose smallest predicted DCPA is
#: largest; "latest-conflict" the strategy whose first predicted violation of D_s is latest;
#: "game" the game solution over all strategies (eq. 7/8 read literally).
FALLBACKS = ("game", "max-dcpa", "latest-conflict", "time-ordered")
#: Which approaches the decision horizon lets constrain acceptability
#: (:func:`constraining_pairs`): "target" (default) also every approach to a target that the
#: route meets within the horizon; "pair" only the (strategy, target) pairs within it.
HORIZON_SCOPES = ("pair", "target")
#: How many closing manoeuvres of a target (:func:`navgame.models.colregs_rules.closing_manoeuvres`)
#: make G, with ``rules = "article"``, play against it as a pursuer (:func:`pursued`): 0 never
#: (the article read literally), 2 by default (:class:`ControllerParameters`).
CLOSING_CONFIRMATIONS = (0, 1, 2, 3, 4, 5)
#: What chose a decision's strategy (``Decision.chosen_by``); the FMU outputs the index.
CHOICES = ("no-threat", "min-deviation", "game", "robust", "course-keeping", "max-dcpa",
           "latest-conflict", "held", "way-out")
#: Probabilities closer than this count as tied (the smaller alteration wins).
PROBABILITY_TIE = 1e-9
#: A decision is due this fraction of a period early (communication steps accumulate round-off).
GRID_TOLERANCE = 1e-6
#: HiGHS options. Presolve only costs time on these small dense LPs (docs/measurements.md); the
#: values agree with nashpy's support enumeration to ~1e-15 with the default feasibility
#: tolerances either way. No console output: a solver in an FMU must not write to stdout.
HIGHS_OPTIONS = {"presolve": "off", "output_flag": False}
#: Largest number of columns for the pairwise dominance test (its cost grows as n² m).
PAIRWISE_DOMINANCE_LIMIT = 64


class GameSolveError(RuntimeError):
    """HiGHS did not return an optimal solution of the matrix game's LP."""


def _readonly(array) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class GameSolution:
    """Value and optimal mixed strategies of a zero-sum matrix game, row player minimising.

    ``value = min_p max_q pᵀ R q``; ``row_strategy`` p (m,), ``column_strategy`` q (n,).
    """

    value: float
    row_strategy: np.ndarray
    column_strategy: np.ndarray


def dominated_columns(matrix: np.ndarray) -> np.ndarray:
    """Boolean mask of columns the maximiser can drop: weakly dominated or duplicates.

    Column c is dropped when another column d has ``R[:, c] <= R[:, d]`` entrywise and is either
    strictly larger somewhere or an identical column with a smaller index. Exactness: any
    ``p`` with ``pᵀ R_d <= v`` for the kept columns also has ``pᵀ R_c <= pᵀ R_d <= v``, so the
    value and the row player's optimal strategies are unchanged, and ``q`` extended with zeros
    stays optimal. A cheap first pass drops every column whose largest entry is no larger than
    the maximiser's guaranteed ``max_c min_i R[i, c]`` (dominated by that column); the pairwise
    test then runs on the survivors, unless more than :data:`PAIRWISE_DOMINANCE_LIMIT` survive
    (it would cost more than it saves the LP).
    """
    n = matrix.shape[1]
    if n <= 1:
        return np.zeros(n, dtype=bool)
    best = int(np.argmax(matrix.min(axis=0)))
    drop = matrix.max(axis=0) <= matrix[:, best].min()
    drop[best] = False
    kept = np.flatnonzero(~drop)
    if kept.size > PAIRWISE_DOMINANCE_LIMIT:
        return drop
    sub = matrix[:, kept]
    le = (sub[:, :, None] <= sub[:, None, :]).all(axis=0)        # le[c, d]: column c <= column d
    lt = (sub[:, :, None] < sub[:, None, :]).any(axis=0)
    earlier = np.arange(kept.size)[None, :] < np.arange(kept.size)[:, None]   # d before c
    np.fill_diagonal(le, False)
    dominated = (le & (lt | earlier)).any(axis=1)
    drop[kept[dominated]] = True
    return drop


def _highs() -> highspy.Highs:
    """A new HiGHS instance with :data:`HIGHS_OPTIONS` (0.14 ms: a fresh one per solve is
    cheaper than keeping one per thread, whose destructor would then run when a host's worker
    thread ends, without a Python thread state: libcosim crashed on exactly that)."""
    solver = highspy.Highs()
    for name, value in HIGHS_OPTIONS.items():
        solver.setOptionValue(name, value)
    return solver


def _solve_lp(matrix: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """HiGHS solve of ``min v s.t. Rᵀp <= v1, Σp = 1, p >= 0``; returns ``(v, p, q)``.

    Columns ``p_0 … p_{m-1}, v``; rows ``0 … n-1`` the inequalities ``Rᵀp − v <= 0``, row ``n``
    the equality ``Σp = 1``; the constraint matrix is dense and passed column-wise.
    """
    m, n = matrix.shape
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = m + 1, n + 1
    lp.col_cost_ = np.r_[np.zeros(m), 1.0]                        # minimise v
    lp.col_lower_ = np.r_[np.zeros(m), -inf]
    lp.col_upper_ = np.full(m + 1, inf)
    lp.row_lower_ = np.r_[np.full(n, -inf), 1.0]
    lp.row_upper_ = np.r_[np.zeros(n), 1.0]
    columns = np.empty((m + 1, n + 1))                             # column j: its n + 1 entries
    columns[:m, :n] = matrix
    columns[:m, n] = 1.0
    columns[m, :n] = -1.0
    columns[m, n] = 0.0
    a = lp.a_matrix_
    a.format_ = highspy.MatrixFormat.kColwise
    a.num_col_, a.num_row_ = m + 1, n + 1
    a.start_ = np.arange(m + 2, dtype=np.int32) * (n + 1)
    a.index_ = np.tile(np.arange(n + 1, dtype=np.int32), m + 1)
    a.value_ = columns.ravel()
    solver = _highs()
    solver.passModel(lp)
    solver.run()
    status = solver.getModelStatus()
    if status != highspy.HighsModelStatus.kOptimal:
        raise GameSolveError(f"HiGHS: {solver.modelStatusToString(status)} on a {m} x {n} game")
    solution = solver.getSolution()
    x = np.asarray(solution.col_value)
    p = _normalised(x[:m])
    q = _normalised(-np.asarray(solution.row_dual)[:n])            # dual: q = −∂v/∂b
    return float(x[m]) + 0.0, p, q                                # + 0.0: no -0.0


def _normalised(weights: np.ndarray) -> np.ndarray:
    """Clip solver round-off below 0 and rescale to a probability vector."""
    weights = np.maximum(weights, 0.0)
    return weights / weights.sum()


def _checked(matrix) -> np.ndarray:
    matrix = np.asarray(matrix, dtype=float)
    if matrix.ndim != 2 or 0 in matrix.shape:
        raise ValueError(f"a matrix game needs a non-empty 2-D matrix, got shape {matrix.shape}")
    if not np.isfinite(matrix).all():
        raise ValueError("the game matrix contains non-finite entries")
    return matrix


def solve_matrix_game(matrix, reduce: bool = True) -> GameSolution:
    """Solve the zero-sum game ``R`` (row player minimises) by the LP above (Lisowski 2023, eq. 7).

    Parameters
    ----------
    matrix
        Payoff ``R`` (m, n) to the column player, finite, m, n >= 1.
    reduce
        Drop dominated and duplicate columns before the LP (:func:`dominated_columns`); exact,
        and the LP is then smaller. ``False`` solves the full LP.

    Returns
    -------
    GameSolution
        Value, own (row) and target (column) optimal mixed strategies.

    Examples
    --------
    Matching pennies: value 0, both players mix evenly.

    >>> s = solve_matrix_game([[1.0, -1.0], [-1.0, 1.0]])
    >>> round(s.value, 9), [round(float(x), 9) for x in s.row_strategy]
    (0.0, [0.5, 0.5])
    """
    matrix = _checked(matrix)
    keep = ~dominated_columns(matrix) if reduce else np.ones(matrix.shape[1], dtype=bool)
    value, p, q_kept = _solve_lp(matrix[:, keep])
    q = np.zeros(matrix.shape[1])
    q[keep] = q_kept
    return GameSolution(value=value, row_strategy=_readonly(p), column_strategy=_readonly(q))


def solve_pure_minimax(matrix) -> GameSolution:
    """Non-game control (Lisowski 2023, eq. 8): ``min_i max_k r_k`` in pure strategies.

    With the targets keeping course there is no adversary to randomise against: all K targets
    are there at once, the risk of own strategy i is that of its most dangerous target,
    ``max_k R[i, k]``, and the own ship takes the row minimising it (ties to the lower index,
    the smaller alteration). The result is returned as a degenerate game solution: ``p`` is
    that row, ``q`` its most dangerous column. (The *mixed* value of the same K-column matrix
    can be smaller; the two agree when it has a saddle point.)

    >>> s = solve_pure_minimax([[0.9, 0.2], [0.5, 0.6], [0.4, 0.7]])
    >>> round(s.value, 12), s.row_strategy.tolist(), s.column_strategy.tolist()
    (0.6, [0.0, 1.0, 0.0], [0.0, 1.0])
    """
    matrix = _checked(matrix)
    worst = matrix.max(axis=1)
    row = int(np.argmin(worst))
    column = int(np.argmax(matrix[row]))
    p, q = np.zeros(matrix.shape[0]), np.zeros(matrix.shape[1])
    p[row], q[column] = 1.0, 1.0
    return GameSolution(value=float(worst[row]), row_strategy=_readonly(p),
                        column_strategy=_readonly(q))


def pure_strategy(mixed: np.ndarray, candidates: np.ndarray) -> int:
    """Index of the candidate of highest probability; ties (within 1e-9) to the lower index.

    Rows are ordered by ascending alteration, so the tie goes to the smaller alteration.
    """
    weights = np.where(candidates, mixed, -np.inf)
    return int(np.flatnonzero(weights >= weights.max() - PROBABILITY_TIE)[0])


# -- acceptability -----------------------------------------------------------------------------
def constraining_pairs(tcpa: np.ndarray, decision_horizon: float, scope: str = "target") -> np.ndarray:
    """Which (own strategy, column) pairs constrain acceptability; ``tcpa`` is (I, columns), row
    0 the reference course (no alteration, the own ship's route).

    ``scope = "pair"``: the pairs with ``0 <= TCPA <= decision_horizon``. ``scope = "target"``
    (default): those, and every pair of a column (a target, or a target strategy) that the
    route meets ahead within the horizon (``0 < TCPA(0, column) <= decision_horizon``),
    however late the strategy meets it: a target that threatens the route now stays a
    constraint of every alteration until it is passed.

    Why "target": with "pair", an alteration that slows the closing of a target until its TCPA
    passes the horizon counts as acceptable although it only postpones the close approach. The
    next decision, a period later, finds the TCPA back inside the horizon and alters a little
    more; on a crossing from port with a faster target the own ship crept 5 deg a minute to
    60 deg and passed at 0.43 nm, where one 35-deg alteration passes at 0.73 nm
    (docs/safe_game_control.md, *Postponed, not avoided*). Only the route decides whether a
    column is in the horizon: were any strategy enough, an alteration towards a distant ship
    abeam would put it in the horizon and make a 5-deg alteration that meets it in three hours
    unacceptable.

    >>> t = np.array([[600.0, 3000.0, 0.0], [1500.0, 3000.0, 900.0]])  # 2 strategies x 3 columns
    >>> constraining_pairs(t, 1200.0).tolist()
    [[True, False, True], [True, False, True]]
    >>> constraining_pairs(t, 1200.0, "pair").tolist()
    [[True, False, True], [False, False, True]]
    """
    within = (tcpa >= 0.0) & (tcpa <= decision_horizon)
    if scope == "pair":
        return within
    route = tcpa[:1]
    return within | ((tcpa >= 0.0) & (route > 0.0) & (route <= decision_horizon))


def acceptable_strategies(matrix: RiskMatrix, safe_distance: float, decision_horizon: float,
                          course_keeping_only: bool, margin: float = 0.0,
                          scope: str = "target") -> np.ndarray:
    """Own strategies (I,) acceptable against every assumed column (docs/architecture.md §4, step 2).

    Pairs constrain as :func:`constraining_pairs` says for ``scope``; row i is acceptable when
    ``DCPA >= D_s`` for all its constraining pairs (article eq. 3, ``D_min^k − D_s >= 0``).
    ``margin`` is added to ``D_s`` for predicted approaches (``TCPA > 0``) only: it covers the
    error of the ARPA's extrapolated CPA; a receding pair's DCPA is the present range, which
    needs no extrapolation and no alteration can change.
    """
    dcpa = matrix.assumed(matrix.dcpa, course_keeping_only)
    tcpa = matrix.assumed(matrix.tcpa, course_keeping_only)
    constraining = constraining_pairs(tcpa, decision_horizon, scope)
    required = np.where(tcpa > 0.0, safe_distance + margin, safe_distance)
    return (~constraining | (dcpa >= required)).all(axis=1)


def max_dcpa_strategy(matrix: RiskMatrix, decision_horizon: float, scope: str = "target",
                      keeping: RiskMatrix | None = None, tolerance: float = 0.0) -> int:
    """Row whose smallest DCPA over its constraining course-keeping pairs is largest.

    Pairs constrain as in :func:`acceptable_strategies` (:func:`constraining_pairs`); a row
    without constraining pairs counts as infinitely safe.
    Ties (within 1 m) go to the smaller alteration (rows ascend in alteration).

    With ``keeping`` (the matrix before :func:`pursued` made some targets reply at every
    period): of the rows within ``tolerance`` of the largest score, the one whose score on
    ``keeping`` is largest, i.e. the safest if the ship seen to close now just holds its course.
    Why: a pursuer faster than the own ship can force a close approach whatever it does, so the
    pursuit prediction ranks the strategies by a few metres and the choice was blind to the
    course the ship is actually on (``crossing_give_way_x315_k15_t20`` seed 2, random targets:
    -10 deg at full speed held for 11 min on a predicted 0.1 nm, 0.314 nm passed).
    """
    worst = _keeping_worst_dcpa(matrix, decision_horizon, scope)
    rows = np.arange(worst.size)
    if keeping is None:
        return _first_largest(worst, rows, 1.0)
    near_best = rows[worst >= worst.max() - tolerance]
    return _first_largest(_keeping_worst_dcpa(keeping, decision_horizon, scope), near_best, 1.0)


def _worst_dcpa(dcpa: np.ndarray, tcpa: np.ndarray, decision_horizon: float,
                scope: str = "target") -> np.ndarray:
    """Per row, the smallest DCPA over its constraining pairs (:func:`constraining_pairs`), inf
    when it has none."""
    constraining = constraining_pairs(tcpa, decision_horizon, scope)
    return np.where(constraining, dcpa, np.inf).min(axis=tuple(range(1, dcpa.ndim)))


def _keeping_worst_dcpa(matrix: RiskMatrix, decision_horizon: float, scope: str = "target") -> np.ndarray:
    """Per row, the smallest DCPA over its constraining course-keeping pairs (the max-dcpa score)."""
    return _worst_dcpa(matrix.assumed(matrix.dcpa, True), matrix.assumed(matrix.tcpa, True),
                       decision_horizon, scope)


def _first_largest(values: np.ndarray, rows: np.ndarray, tolerance: float) -> int:
    """The first of ``rows`` (ascending alteration) whose value is within ``tolerance`` of the
    largest value among ``rows``."""
    sub = values[rows]
    return int(rows[np.flatnonzero(sub >= sub.max() - tolerance)[0]])


def robust_strategy(matrix: RiskMatrix, candidates: np.ndarray, decision_horizon: float,
                    scope: str = "target") -> int:
    """G's hedge at fallback level 1: the candidate whose smallest DCPA over every target
    strategy is largest.

    ``max_i min_{k, j} DCPA(i, k, j)`` over the candidate rows, pairs constraining as in
    :func:`acceptable_strategies`; ties (within 1 m) to the smaller alteration. The candidates
    are safe against course-keeping targets; of them this one is least hurt by the worst
    manoeuvre of any target (a maximin on distance rather than on the risk of eq. 6).
    """
    worst = _worst_dcpa(matrix.dcpa, matrix.tcpa, decision_horizon, scope)
    return _first_largest(worst, np.flatnonzero(candidates), 1.0)


def robust_hedge(matrix: RiskMatrix, candidates: np.ndarray, params: "ControllerParameters") -> int:
    """G's default order at fallback level 1: the :func:`robust_strategy` of the candidates
    whose smallest DCPA against course-keeping targets, ``min_k DCPA(i, k, j0)`` over the
    constraining pairs, is at least ``D_s + safe_distance_margin + robust_margin``, or of all
    candidates when none keeps that much.

    Why the margin (docs/safe_game_control.md, "At the library's 20-min horizon"): the robust
    row can be one that course-keeping targets leave only just acceptable; two decisions later,
    from where the own ship is after turning for it, it is not, and G is back on NG's course
    with less room than NG had. Measured alternative, not kept: NG's choice (``rows[0]``) when
    no candidate keeps the margin (at 0.1 nm it made G the only one to violate D_s in one
    course-keeping run of the encounter benchmark). The margin is a measured threshold, not a
    principle: at 0.15 nm it excludes the row that would have cleared Table 1 set E seed 2 at
    a 30-min horizon, and G is trapped the other way round (docs/safe_game_control.md).
    """
    keeping = _keeping_worst_dcpa(matrix, params.decision_horizon, params.horizon_scope)
    wide = candidates & (keeping >= params.safe_distance + params.safe_distance_margin + params.robust_margin)
    return robust_strategy(matrix, wide if wide.any() else candidates, params.decision_horizon,
                           params.horizon_scope)


def first_conflict_times(matrix: RiskMatrix, safe_distance: float, margin: float = 0.0) -> np.ndarray:
    """Per own strategy, the time (s) to its first predicted violation of D_s by a target that
    keeps course: ``min_k TCPA(i, k)`` over the pairs with ``TCPA >= 0`` and ``DCPA < D_s``
    (``D_s + margin`` for predicted approaches, as in :func:`acceptable_strategies`); inf when
    it has none. No horizon: a far conflict counts, as a late one."""
    dcpa = matrix.assumed(matrix.dcpa, True)
    tcpa = matrix.assumed(matrix.tcpa, True)
    required = np.where(tcpa > 0.0, safe_distance + margin, safe_distance)
    conflict = (tcpa >= 0.0) & (dcpa < required)
    return np.where(conflict, tcpa, np.inf).min(axis=1)


def latest_conflict_strategy(matrix: RiskMatrix, safe_distance: float, decision_horizon: float,
                             decision_period: float, margin: float = 0.0, scope: str = "target") -> int:
    """Fallback (b): the strategy whose first violation of D_s comes latest.

    When every strategy violates D_s against some course-keeping target, deal with the most
    imminent conflict first: take the strategies whose first conflict
    (:func:`first_conflict_times`) is within one ``decision_period`` of the latest one (they are
    equally urgent: the next decision comes before the difference matters), and of those the one
    whose smallest constraining DCPA is largest (ties to the smaller alteration). The conflicts
    left for later are re-planned at the next decisions, with more room. Measured on Table 1
    (docs/safe_game_control.md): the max-dcpa rule, which weighs a conflict 28 min ahead like one
    10 min ahead, turned the own ship onto a stationary target it could no longer clear.
    """
    first = first_conflict_times(matrix, safe_distance, margin)
    latest = first.max()
    rows = np.flatnonzero(first >= latest - decision_period) if np.isfinite(latest) else \
        np.flatnonzero(np.isinf(first))
    return _first_largest(_keeping_worst_dcpa(matrix, decision_horizon, scope), rows, 1.0)


def _first_conflict_target(matrix: RiskMatrix, row: int, safe_distance: float, margin: float) -> int | None:
    """The target of ``row``'s earliest predicted violation of D_s (course keeping), or None."""
    dcpa = matrix.dcpa[row, :, matrix.course_keeping_index]
    tcpa = matrix.tcpa[row, :, matrix.course_keeping_index]
    required = np.where(tcpa > 0.0, safe_distance + margin, safe_distance)
    conflict = (tcpa >= 0.0) & (dcpa < required)
    return int(np.argmin(np.where(conflict, tcpa, np.inf))) if conflict.any() else None


def time_ordered_strategy(matrix: RiskMatrix, safe_distance: float, decision_horizon: float,
                          decision_period: float, margin: float = 0.0,
                          scope: str = "target") -> tuple[int, str]:
    """Fallback (b): the latest-conflict strategy when it clears the max-dcpa strategy's first
    conflict, else the max-dcpa strategy.

    :func:`latest_conflict_strategy` orders the conflicts in time; that is right when its
    strategy's first violation is with another target than the one the max-dcpa strategy runs
    into first (that one is cleared now, a later one is left to later decisions), and wrong when
    it is the same target: then it only delays a conflict it cannot solve, holding the course
    onto it. So take the latest-conflict strategy in the first case and the max-dcpa strategy
    (:func:`max_dcpa_strategy`) in the second. Returns the row and what chose it.
    """
    latest = latest_conflict_strategy(matrix, safe_distance, decision_horizon, decision_period, margin,
                                      scope)
    largest = max_dcpa_strategy(matrix, decision_horizon, scope)
    if _first_conflict_target(matrix, latest, safe_distance, margin) == \
            _first_conflict_target(matrix, largest, safe_distance, margin):
        return largest, "max-dcpa"
    return latest, "latest-conflict"


def candidate_rows(algorithm: str, acceptable_all: np.ndarray,
                   acceptable_keeping: np.ndarray) -> tuple[np.ndarray, int]:
    """Candidate own strategies and fallback level (0, 1 = fallback a, 2 = fallback b)."""
    if algorithm == "G" and acceptable_all.any():
        return acceptable_all, 0
    if acceptable_keeping.any():
        return acceptable_keeping, 0 if algorithm == "NG" else 1
    return np.ones_like(acceptable_keeping), 2


def fewest_broken(rows: np.ndarray, broken: np.ndarray) -> np.ndarray:
    """Of the ``rows`` (mask), those that break the fewest targets' rules (Rule 2(b))."""
    if not rows.any():
        return rows
    return rows & (broken == broken[rows].min())


# -- parameters and result -------------------------------------------------------------------
@dataclass(frozen=True)
class ControllerParameters:
    """Parameters of game / non-game control (SI units).

    Parameters
    ----------
    algorithm
        ``"G"`` (game control, every target strategy assumed) or ``"NG"`` (targets keep course).
    selection
        ``"min-deviation"`` (default) or ``"min-risk"``.
    hedge
        What G orders at fallback level 1: ``"robust"`` (default), ``"game"`` or
        ``"course-keeping"`` (:data:`HEDGES`, module docstring).
    fallback
        What fallback (b) orders: ``"time-ordered"`` (default), ``"max-dcpa"``,
        ``"latest-conflict"`` or ``"game"`` (:data:`FALLBACKS`, module docstring).
    strategies
        Strategy set (Table 2 set E by default).
    safe_distance, safe_time
        ``D_s`` (m, default 1 nm) and ``T_s`` (s, default 6 min).
    safe_distance_margin
        Added to ``D_s`` in the acceptability test of predicted approaches only (m, default
        0): the DCPA a decision sees is an ARPA estimate, so a strategy whose estimated DCPA is
        just ``D_s`` passes closer than ``D_s`` about half the time. The risk of eq. (6) keeps
        ``D_s``.
    weights
        ``c_d, c_t, c`` of eq. (6).
    decision_period
        The article's step time ``t_s`` (s, default 60): a new decision every period.
    decision_horizon
        A pair with TCPA beyond this (s, default 20 min) does not constrain acceptability, unless
        the route meets its target within it (:func:`constraining_pairs`).
    horizon_scope
        ``"target"`` (default) or ``"pair"``: what the horizon applies to (:data:`HORIZON_SCOPES`).
    reference_course
        ``ψ_ref`` (rad): own alterations are relative to it.
    advance_time
        Own ship keeps its present course this long (s, default 0) before the evaluated new
        course (:func:`navgame.models.risk.risk_matrix`).
    robust_margin
        G's robust hedge at fallback level 1 prefers the candidates whose smallest predicted
        DCPA against course-keeping targets is at least ``D_s + safe_distance_margin`` plus this
        (m, default 0.1 nm; :func:`robust_hedge`). 0: every candidate alike (before 2026-12;
        on Table 1 at a 20-min horizon G then passed 7 of 20 seeds of set A closer than D_s, NG
        none: docs/safe_game_control.md).
    closing_confirmations
        ``rules = "article"``, G only: a target seen to alter towards the own ship this many
        times (each a course change of ``colregs.closing_alteration`` between decisions that
        raises its eq. (6) risk, :func:`navgame.models.colregs_rules.closing_manoeuvres`) is
        played against as a pursuer that re-aims every period (:func:`pursued`), for as long
        as it is tracked. 0: never (the article read literally). Default 2. Measured on the
        standard encounter set, seeds 1-3 (docs/safe_game_control.md, *Targets that re-aim*):
        collisions with adversarial targets 25 -> 18 of 138 (NG 25); with 1, a COLREG
        overtaker's return to its route after giving way counted as closing and G passed two
        more COLREG targets closer than D_s; 2 changes no run with course-keeping, COLREG or
        random targets, and no Table 1 run (measured without ``hysteresis``). With ``rules =
        "colregs"`` one manoeuvre makes a target closing (it releases a stand-on own ship, Rule
        17(a)(ii), and G plays it as a pursuer at once), and this many (0 and 1: the first)
        *confirm* it: until then, where every strategy lets it force a close approach
        (fallback level 2), G first keeps ``D_s`` from every target on its present course
        (:func:`_safe_from_the_others`): one manoeuvre may be a COLREG ship re-planning its
        give-way. Measured (docs/colregs_control.md, *Safe from the others first*): the one
        COLREG-target violation left (0.402 nm) passes at 1.058 nm; adversarial collisions 2 ->
        4 of 138.
    hysteresis
        At fallback levels 1 and 2 the order in force is kept while it is still a candidate and
        its distance score is within this (m) of the best (:func:`_held`, ``chosen_by =
        "held"``); not against a target G plays as a pursuer (``closing_confirmations``).
        None (default): :func:`default_hysteresis`, 0.05 nm with ``rules = "article"``, 0 with
        ``"colregs"``. Measured on the standard encounter set, seeds 1-3, with the pursuer rule
        (docs/safe_game_control.md, *Holding the order in force*): at 0.05 nm G's robust hedge
        no longer switches between 0 and 5-35 deg against a COLREG overtaker that gives way
        itself (``overtaken_x345_k16_t16`` seed 3: 0.997 -> 1.030 nm) and nothing else gets
        worse; at 0.1 nm another COLREG overtaker is passed at 0.985 nm. Before the pursuer
        rule, 0.1 nm let an adversarial target collide in four more runs.
    recourse_reaction, recourse_range, recourse_band
        ``rules = "colregs"``, G at level 0 of ``min-deviation``: of the candidates that cost at
        most ``recourse_band`` (rad, default 30 deg, the Rules' ``hold_cost``) more than the
        cheapest, the cheapest that leaves the fewest manoeuvres of the targets within
        ``recourse_range`` (m, default 6 nm) it could not answer ``recourse_reaction`` s later
        (default 180: a decision period for the turn to show in the track, one to decide, one
        for the own ship's turn; :mod:`navgame.models.recourse`, ``chosen_by = "way-out"``).
        0 s: the cheapest candidate (before 2026-12-25). Measured on the standard encounter
        set (docs/colregs_control.md, *A way out*).
    reference_speed
        ``u_ref`` (m/s): own speed strategies are fractions of it, and ``speed_order`` is the
        chosen fraction of it; 0 (default) takes the measured own speed for the risk matrix and
        orders no speed (the article's constant-speed ship).
    speed_change_rate
        The own ship's rate of speed change (m/s², default the IMO stopping deceleration of
        :mod:`navgame.models.ship`) behind the equivalent delay of a speed strategy
        (:func:`navgame.models.risk.own_speed_lag`).
    rules
        ``"article"`` (default: the article's game, no rules) or ``"colregs"``: the Rules in the
        decision (:mod:`navgame.models.colregs_rules`), with ``colregs`` its parameters.
    """

    algorithm: str = "G"
    selection: str = "min-deviation"
    fallback: str = "time-ordered"
    hedge: str = "robust"
    horizon_scope: str = "target"
    strategies: StrategySet = field(default_factory=lambda: strategy_set("E"))
    safe_distance: float = nm_to_m(1.0)
    safe_distance_margin: float = 0.0
    safe_time: float = minutes_to_s(6.0)
    weights: RiskWeights = field(default_factory=RiskWeights)
    decision_period: float = 60.0
    decision_horizon: float = minutes_to_s(20.0)
    reference_course: float = 0.0
    advance_time: float = 0.0
    hysteresis: float | None = None
    robust_margin: float = nm_to_m(0.1)
    recourse_reaction: float = 180.0
    recourse_range: float = nm_to_m(6.0)
    recourse_band: float = math.radians(30.0)
    closing_confirmations: int = 2
    reference_speed: float = 0.0
    speed_change_rate: float = IMO_STOPPING_DECELERATION
    rules: str = "article"
    colregs: RuleParameters = field(default_factory=RuleParameters)

    def __post_init__(self):
        if self.algorithm not in ALGORITHMS:
            raise ValueError(f"algorithm = {self.algorithm!r} must be one of {ALGORITHMS}")
        if self.selection not in SELECTIONS:
            raise ValueError(f"selection = {self.selection!r} must be one of {SELECTIONS}")
        if self.fallback not in FALLBACKS:
            raise ValueError(f"fallback = {self.fallback!r} must be one of {FALLBACKS}")
        if self.hedge not in HEDGES:
            raise ValueError(f"hedge = {self.hedge!r} must be one of {HEDGES}")
        if self.horizon_scope not in HORIZON_SCOPES:
            raise ValueError(f"horizon_scope = {self.horizon_scope!r} must be one of {HORIZON_SCOPES}")
        for name in ("safe_distance", "safe_time", "decision_period", "decision_horizon"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} = {value!r} must be finite and > 0")
        if not math.isfinite(self.reference_course):
            raise ValueError(f"reference_course = {self.reference_course!r} must be finite")
        if not (math.isfinite(self.safe_distance_margin) and self.safe_distance_margin >= 0.0):
            raise ValueError(f"safe_distance_margin = {self.safe_distance_margin!r} must be finite and >= 0")
        if not (math.isfinite(self.advance_time) and self.advance_time >= 0.0):
            raise ValueError(f"advance_time = {self.advance_time!r} must be finite and >= 0")
        if self.hysteresis is None:
            object.__setattr__(self, "hysteresis", default_hysteresis(self.rules))
        if not (math.isfinite(self.hysteresis) and self.hysteresis >= 0.0):
            raise ValueError(f"hysteresis = {self.hysteresis!r} must be finite and >= 0")
        for name in ("robust_margin", "recourse_reaction", "recourse_range", "recourse_band"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} = {value!r} must be finite and >= 0")
        if not (math.isfinite(self.reference_speed) and self.reference_speed >= 0.0):
            raise ValueError(f"reference_speed = {self.reference_speed!r} must be finite and >= 0")
        if not (math.isfinite(self.speed_change_rate) and self.speed_change_rate > 0.0):
            raise ValueError(f"speed_change_rate = {self.speed_change_rate!r} must be finite and > 0")
        if self.rules not in RULES:
            raise ValueError(f"rules = {self.rules!r} must be one of {RULES}")
        if self.closing_confirmations not in CLOSING_CONFIRMATIONS:
            raise ValueError(f"closing_confirmations = {self.closing_confirmations!r} must be one of "
                             f"{CLOSING_CONFIRMATIONS}")

    @property
    def watches_closing(self) -> bool:
        """Whether the controller watches for closing manoeuvres: always with the Rules; with
        the article's reading G only, and not with ``closing_confirmations = 0``."""
        return self.rules == "colregs" or (self.algorithm == "G" and self.closing_confirmations > 0)

    @property
    def course_keeping_only(self) -> bool:
        """NG assumes only the course-keeping column of each target."""
        return self.algorithm == "NG"

    @classmethod
    def from_flat(cls, values, strategy_name: str = "custom") -> "ControllerParameters":
        """Parameters from their flat form: the GameController FMU's parameter names and values.

        ``values`` maps :data:`FLAT_REAL_PARAMETERS` to floats (SI) and :data:`FLAT_CODES`'
        names to their integer codes, the index into :data:`ALGORITHMS`, :data:`SELECTIONS`
        and :data:`FALLBACKS`. ``ValueError`` names the field that is out of range.
        """
        codes = {}
        for name, choices in FLAT_CODES.items():
            code = int(values[name])
            if code not in range(len(choices)):
                options = ", ".join(f"{i} ({c})" for i, c in enumerate(choices))
                raise ValueError(f"{name} = {code}: must be one of {options}")
            codes[name] = choices[code]
        real = {name: float(values[name]) for name in FLAT_REAL_PARAMETERS}
        return cls(
            algorithm=codes["algorithm"], selection=codes["selection"], fallback=codes["fallback"],
            hedge=codes["hedge"], horizon_scope=codes["horizon_scope"], rules=codes["rules"],
            closing_confirmations=codes["closing_confirmations"],
            strategies=StrategySet(real["own_max_alteration"], real["own_alteration_step"],
                                   real["target_max_alteration"], real["target_alteration_step"],
                                   strategy_name,
                                   own_port_max_alteration=real["own_port_max_alteration"],
                                   own_min_speed=real["own_min_speed"],
                                   own_speed_step=real["own_speed_step"],
                                   target_min_speed=real["target_min_speed"],
                                   target_speed_step=real["target_speed_step"],
                                   speed_cost=real["speed_cost"]),
            reference_speed=real["reference_speed"], speed_change_rate=real["speed_change_rate"],
            colregs=RuleParameters(real["head_on_sector"], real["overtaking_sector"],
                                   real["apparent_alteration"], real["apparent_speed_reduction"],
                                   real["stand_on_release_range"], real["hold_cost"],
                                   real["release_lookahead"], real["closing_alteration"],
                                   real["closing_hysteresis"], real["departure_gain"],
                                   real["plan_hysteresis"], real["stand_on_action_time"],
                                   real["stand_on_wait"]),
            safe_distance=real["safe_distance"], safe_distance_margin=real["safe_distance_margin"],
            safe_time=real["safe_time"],
            weights=RiskWeights(real["weight_distance"], real["weight_time"], real["weight_range"]),
            decision_period=real["decision_period"], decision_horizon=real["decision_horizon"],
            reference_course=real["reference_course"], advance_time=real["advance_time"],
            hysteresis=None if real["hysteresis"] < 0.0 else real["hysteresis"],
            robust_margin=real["robust_margin"], recourse_reaction=real["recourse_reaction"],
            recourse_range=real["recourse_range"], recourse_band=real["recourse_band"])


#: The flat form's integer parameters: name -> the choices its code indexes.
FLAT_CODES = {"algorithm": ALGORITHMS, "selection": SELECTIONS, "fallback": FALLBACKS,
              "hedge": HEDGES, "horizon_scope": HORIZON_SCOPES, "rules": RULES,
              "closing_confirmations": CLOSING_CONFIRMATIONS}
#: The flat form's real parameters (SI), in the GameController FMU's order.
FLAT_REAL_PARAMETERS = ("own_max_alteration", "own_alteration_step", "target_max_alteration",
                        "target_alteration_step", "safe_distance", "safe_distance_margin",
                        "safe_time", "weight_distance", "weight_time", "weight_range",
                        "decision_period", "decision_horizon", "reference_course",
                        "advance_time", "hysteresis", "own_port_max_alteration", "own_min_speed",
                        "own_speed_step", "target_min_speed", "target_speed_step", "speed_cost",
                        "reference_speed", "speed_change_rate", "head_on_sector",
                        "overtaking_sector", "apparent_alteration", "apparent_speed_reduction",
                        "stand_on_release_range", "hold_cost", "release_lookahead",
                        "closing_alteration", "closing_hysteresis", "departure_gain",
                        "plan_hysteresis", "robust_margin", "stand_on_action_time", "stand_on_wait",
                        "recourse_reaction", "recourse_range", "recourse_band")


#: The default ``hysteresis`` (m) of the article's reading (:func:`default_hysteresis`).
ARTICLE_HYSTERESIS = nm_to_m(0.05)


def default_hysteresis(rules: str) -> float:
    """The ``hysteresis`` (m) a controller gets when none is given: 0.05 nm with ``rules =
    "article"``, 0 with ``"colregs"`` (its ``plan_hysteresis`` and ``closing_hysteresis`` hold
    the order in force there, and 0.05 nm was measured with the article's reading only).

    >>> round(default_hysteresis("article"), 1), default_hysteresis("colregs")
    (92.6, 0.0)
    """
    return ARTICLE_HYSTERESIS if rules == "article" else 0.0


def flat_code(name: str, choice: str) -> int:
    """The integer code of ``choice`` for the flat parameter ``name`` (``flat_code("algorithm", "NG") == 1``)."""
    return FLAT_CODES[name].index(choice)


@dataclass(frozen=True, eq=False)
class Decision:
    """One decision of the controller, explaining itself.

    Attributes
    ----------
    course_alteration
        Chosen ``Δψ₀*`` (rad), relative to the reference course.
    course_order
        ``ψ_ref + Δψ₀*`` wrapped to [0, 2 pi).
    strategy_index
        0-based row of the chosen strategy.
    game_value
        Value of the game on the candidate rows × assumed columns: the mixed value (eq. 7)
        for G, ``min_i max_k r_k`` (eq. 8) for NG; 0 without targets.
    own_strategy
        Own optimal mixed strategy (I,), 0 outside the candidates (NG: the eq. 8 row, pure).
    target_strategy
        Targets' optimal mixed strategy over the assumed columns, shape (K, J) for G; for NG
        (K, 1), pure on the most dangerous target of the eq. 8 row.
    max_risk
        Largest risk over the assumed columns for the chosen strategy.
    most_dangerous
        0-based index (into the situation's target arrays) of that target, ``None`` without
        targets.
    acceptable
        Whether a strategy acceptable against every assumed column existed (level 0).
    fallback_level
        0 acceptable found, 1 fallback (a), 2 fallback (b).
    candidates
        Boolean mask (I,) of the rows the selection chose from.
    acceptable_all, acceptable_keeping
        How many own strategies were acceptable against every assumed target strategy, and
        against course-keeping targets (the decision log's columns).
    predicted_dcpa, predicted_tcpa
        (K,) DCPA (m) and TCPA (s) of the chosen strategy with each target keeping course.
    chosen_by
        What chose the strategy, one of :data:`CHOICES`.
    speed_factor
        Chosen speed fraction ``f`` of the reference speed (1: keep the speed).
    speed_order
        Ordered speed (m/s): ``f · u_ref``; with no reference speed -1 ("no order") at ``f = 1``,
        else ``f`` times the measured own speed.
    encounters, released, set_aside
        With ``rules = "colregs"``, per target (K,): the own ship's encounter with it where there
        is risk of collision (:class:`navgame.models.colregs.Encounter` codes, 0 elsewhere),
        whether a stand-on own ship is released from it, and whether the chosen strategy
        breaks the rule towards it (Rule 2(b)); empty with ``rules = "article"``.
    classified
        With ``rules = "colregs"``, per target (K,): its encounter as classified, with or without
        risk of collision (an overtaking one kept until past and clear, Rule 13(d)): what the
        controller remembers for the next decision; empty with ``rules = "article"``.
    rules_set_aside
        Whether no strategy complying with every rule kept D_s, so that the chosen one breaks
        some (the ``set_aside`` targets').
    closing
        With ``rules = "colregs"``, per target (K,): whether it has been seen to alter towards
        the own ship (:func:`navgame.models.colregs_rules.closing_manoeuvres`); such a target
        releases a stand-on own ship, and G assumes it replies at every period
        (:mod:`navgame.models.pursuit`). Empty with ``rules = "article"``.
    """

    course_alteration: float
    course_order: float
    strategy_index: int
    game_value: float
    own_strategy: np.ndarray
    target_strategy: np.ndarray
    max_risk: float
    most_dangerous: int | None
    acceptable: bool
    fallback_level: int
    candidates: np.ndarray
    acceptable_all: int = 0
    acceptable_keeping: int = 0
    predicted_dcpa: np.ndarray = field(default_factory=lambda: _readonly(np.zeros(0)))
    predicted_tcpa: np.ndarray = field(default_factory=lambda: _readonly(np.zeros(0)))
    chosen_by: str = "no-threat"
    speed_factor: float = 1.0
    speed_order: float = -1.0
    encounters: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int8))
    released: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    set_aside: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    rules_set_aside: bool = False
    closing: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    classified: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int8))


# -- one decision ------------------------------------------------------------------------------
def _no_threat_decision(params: ControllerParameters) -> Decision:
    """No tracked targets: return to (or keep) the reference course."""
    own_count = params.strategies.own_count
    own = np.zeros(own_count)
    own[0] = 1.0
    columns = 1 if params.course_keeping_only else params.strategies.target_count
    return Decision(course_alteration=0.0, course_order=wrap_to_2pi(params.reference_course),
                    strategy_index=0, game_value=0.0, own_strategy=_readonly(own),
                    target_strategy=_readonly(np.zeros((0, columns))), max_risk=0.0,
                    most_dangerous=None, acceptable=True, fallback_level=0,
                    candidates=np.ones(own_count, dtype=bool),
                    speed_order=params.reference_speed or -1.0)


def _held(matrix: RiskMatrix, params: ControllerParameters, chosen: int, chosen_by: str,
          previous: int | None, candidates: np.ndarray) -> tuple[int, str]:
    """Hysteresis at the fallback levels: keep the previous order instead of ``chosen`` while it
    is still a candidate and its distance score is within ``params.hysteresis`` of the chosen
    one's (the score the rule maximised: the smallest DCPA over every target strategy for the
    robust hedge, over course keeping for max-dcpa). Other rules are returned unchanged."""
    if previous is None or previous == chosen or params.hysteresis <= 0.0 or not candidates[previous] \
            or chosen_by not in ("robust", "max-dcpa"):
        return chosen, chosen_by
    if chosen_by == "robust":
        worst = _worst_dcpa(matrix.dcpa, matrix.tcpa, params.decision_horizon, params.horizon_scope)
    else:
        worst = _keeping_worst_dcpa(matrix, params.decision_horizon, params.horizon_scope)
    if worst[previous] >= worst[chosen] - params.hysteresis:
        return int(previous), "held"
    return chosen, chosen_by


def way_out_strategy(situation: TrackedSituation, params: ControllerParameters,
                     rows: np.ndarray) -> tuple[int, str]:
    """G's level-0 choice with ``rules = "colregs"``: of the candidate ``rows`` (ascending cost)
    that cost at most ``recourse_band`` more than the cheapest, the first that leaves the
    fewest target manoeuvres it could not answer ``recourse_reaction`` s later
    (:func:`navgame.models.recourse.unanswerable_manoeuvres`); the cheapest (``min-deviation``)
    when it leaves none, for NG, with the article's reading or with ``recourse_reaction = 0``.

    Why: the cheapest candidate keeps ``D_s`` + margin from the targets as the Rules assume
    them, and G re-plans every period; a target that turns onto the own ship 2 nm off can take
    that margin before the own ship's answer takes effect. Measured on the standard encounter
    set (docs/colregs_control.md, *A way out*)."""
    cheapest = int(rows[0])
    if params.algorithm != "G" or params.rules != "colregs" or params.recourse_reaction <= 0.0:
        return cheapest, "min-deviation"
    cost = params.strategies.own_costs
    band = rows[cost[rows] <= cost[cheapest] + params.recourse_band + 1e-9]

    def unanswered(candidates: np.ndarray) -> np.ndarray:
        return unanswerable_manoeuvres(situation, params.strategies, params.reference_course,
                                       params.reference_speed, candidates, params.safe_distance,
                                       params.decision_horizon, params.recourse_reaction,
                                       params.recourse_range, params.speed_change_rate)

    # in cost order, to the first that leaves none: the cheapest does at most decisions, and
    # scoring the whole band costs ten times the rest of the decision (Table 1, 14 ships)
    counts = unanswered(band[:1])
    for start in range(1, band.size, ROW_CHUNK):
        if not counts.all():
            break
        counts = np.concatenate([counts, unanswered(band[start:start + ROW_CHUNK])])
    row = int(band[int(np.argmin(counts))])
    return row, "min-deviation" if row == cheapest else "way-out"


def _chosen_strategy(matrix: RiskMatrix, params: ControllerParameters, level: int, rows: np.ndarray,
                     own: np.ndarray, candidates: np.ndarray,
                     keeping: RiskMatrix | None = None,
                     situation: TrackedSituation | None = None) -> tuple[int, str]:
    """The row the decision rule takes, and what took it (module docstring); ``keeping``: the
    matrix before the pursuit prediction, for max-dcpa's tie-break (:func:`max_dcpa_strategy`);
    ``situation``: the tracked situation, for G's way out at level 0 (:func:`way_out_strategy`;
    None: the cheapest)."""
    scope = params.horizon_scope
    if level == 0:
        if params.selection == "min-deviation":
            if situation is not None:
                return way_out_strategy(situation, params, rows)
            return int(rows[0]), "min-deviation"                      # smallest acceptable alteration
        return pure_strategy(own, candidates), "game"
    if level == 1:                                                    # G only
        if params.hedge == "robust":
            return robust_hedge(matrix, candidates, params), "robust"
        if params.hedge == "course-keeping":
            return int(rows[0]), "course-keeping"
        return pure_strategy(own, candidates), "game"
    if params.fallback == "time-ordered":
        return time_ordered_strategy(matrix, params.safe_distance, params.decision_horizon,
                                     params.decision_period, params.safe_distance_margin, scope)
    if params.fallback == "latest-conflict":
        return latest_conflict_strategy(matrix, params.safe_distance, params.decision_horizon,
                                        params.decision_period, params.safe_distance_margin,
                                        scope), "latest-conflict"
    if params.fallback == "max-dcpa":
        return max_dcpa_strategy(matrix, params.decision_horizon, scope, keeping,
                                 params.colregs.closing_hysteresis), "max-dcpa"
    return pure_strategy(own, candidates), "game"


def choose(matrix: RiskMatrix, params: ControllerParameters, previous: int | None = None,
           constraints: RuleConstraints | None = None, keeping: RiskMatrix | None = None,
           pursuers: np.ndarray | None = None, situation: TrackedSituation | None = None) -> Decision:
    """Decide from a computed risk matrix (docs/architecture.md §4, steps 2–4); ``previous`` is
    the row of the order in force (for the hysteresis of the fallback levels), None at the first.

    With ``constraints`` (``rules = "colregs"``, :mod:`navgame.models.colregs_rules`) the
    decision is first taken among the complying own strategies, on the matrix the rules assume
    (:func:`assumed_by_rules`); when none of them is acceptable even against course keeping,
    Rule 2(b): among all strategies, the acceptable ones that break the fewest rules.
    ``keeping``: the matrix before the pursuit prediction (:func:`pursued`; None: there is
    none), which breaks max-dcpa's near-ties (:func:`max_dcpa_strategy`); ``pursuers`` (K,):
    the pursued targets not yet confirmed, whose worst case at fallback level 2 does not
    outweigh keeping ``D_s`` from every target on its course (:func:`_safe_from_the_others`).
    ``situation``: the tracked situation, for G's way out (:func:`way_out_strategy`; None: off).
    """
    if constraints is None:
        return _choose(matrix, params, previous, matrix, None, keeping=keeping)
    # in a duty conflict the stand-on targets' rule gives way to the give-way duty (logged in
    # set_aside only), not to Rule 2(b)
    in_force = constraints.duty_conflict if constraints.duty_conflict is not None else constraints
    decision, set_aside = _complying_decision(matrix, params, previous, constraints, keeping, situation)
    if set_aside and constraints.duty_conflict is not None:
        decision, set_aside = _complying_decision(matrix, params, previous, constraints.duty_conflict,
                                                  keeping, situation)
    if set_aside:
        departed = _choose(matrix, params, previous, matrix, None, constraints.broken_rules(),
                           keeping, situation)
        kept = _kept_within_rules(matrix, params, previous, in_force, departed)
        decision, set_aside = (departed, True) if kept is None else (kept, False)
    safe = _safe_from_the_others(decision, matrix, keeping, params, pursuers, constraints)
    if safe is not None:
        decision = safe
        set_aside = bool((~in_force.row_complies[decision.strategy_index]).any())
    classified = constraints.encounters if constraints.classified is None else constraints.classified
    return replace(decision, encounters=_readonly_codes(constraints.encounters),
                   classified=_readonly_codes(classified), released=constraints.released.copy(),
                   set_aside=~constraints.row_complies[decision.strategy_index],
                   rules_set_aside=bool(set_aside))


def _safe_from_the_others(decision: Decision, matrix: RiskMatrix, keeping: RiskMatrix | None,
                          params: ControllerParameters, pursuers: np.ndarray | None,
                          constraints: RuleConstraints) -> Decision | None:
    """At fallback level 2 against ``pursuers`` (K,; :func:`pursued`), the decision among the
    strategies that keep ``D_s`` + margin from every target on its present course (on
    ``keeping``, the pursuers' courses too: NG's acceptable set), if there are any and the
    decision is not one of them; None otherwise.

    Of those, the fewest rules broken, then max-dcpa on the pursuit prediction: the largest
    distance the pursuers can be held to. Why: when every strategy lets a pursuer force a close
    approach, max-dcpa over all targets traded the distances of ships that keep their course
    for a few metres of the pursuer's worst case (``multi_5_mixed`` s3, COLREG targets: -60 to
    -40 deg at full speed against an overtaker flagged once, the predicted DCPA of the crossing
    ship from port falling from 0.75 to 0.12 nm, 0.402 nm passed; docs/colregs_control.md,
    *Safe from the others first*). Only for a target seen to close once (a COLREG ship
    re-planning its give-way can be): against one seen to close again
    (``closing_confirmations``) max-dcpa over every target stands."""
    if decision.fallback_level != 2 or keeping is None or pursuers is None or not np.any(pursuers):
        return None
    # every target on its present course, the pursuers too: it is their worst case that is
    # set aside, not their course
    safe = acceptable_strategies(keeping, params.safe_distance, params.decision_horizon, True,
                                 params.safe_distance_margin, params.horizon_scope)
    if not safe.any() or safe[decision.strategy_index]:
        return None
    safe = fewest_broken(safe, constraints.broken_rules())
    worst = _keeping_worst_dcpa(matrix, params.decision_horizon, params.horizon_scope)
    row = _first_largest(worst, np.flatnonzero(safe), 1.0)
    return _with_row(decision, params, row, "max-dcpa", matrix, matrix)


def _complying_decision(matrix: RiskMatrix, params: ControllerParameters, previous: int | None,
                        constraints: RuleConstraints, keeping: RiskMatrix | None = None,
                        situation: TrackedSituation | None = None) -> tuple[Decision, bool]:
    """The decision among the strategies that comply with ``constraints``, on the matrix the
    rules assume, and whether it must set the rules aside (no complying strategy acceptable
    even against course keeping)."""
    complying = constraints.complying_rows
    assumed = assumed_by_rules(matrix, constraints)
    keeping = None if keeping is None else assumed_by_rules(keeping, constraints)
    decision = _choose(assumed, params, previous, matrix, complying, keeping=keeping,
                       situation=situation)
    decision = _held_in_force(decision, params, constraints.held_row, assumed, matrix)
    return decision, decision.fallback_level == 2 or not complying[decision.strategy_index]


def _held_in_force(decision: Decision, params: ControllerParameters, held: int,
                   assumed: RiskMatrix, reported: RiskMatrix) -> Decision:
    """Rule 8(b), no succession of small alterations: at level 0 of ``min-deviation``, keep the
    order in force when it is still a candidate and costs at most ``hold_cost`` more than the
    cheapest candidate (:mod:`navgame.models.colregs_rules`)."""
    if decision.fallback_level != 0 or params.selection != "min-deviation" \
            or held == decision.strategy_index or not decision.candidates[held]:
        return decision
    cost = params.strategies.own_costs
    if cost[held] > cost[decision.strategy_index] + params.colregs.hold_cost + 1e-9:
        return decision
    return _with_row(decision, params, held, "held", assumed, reported)


def _kept_within_rules(matrix: RiskMatrix, params: ControllerParameters, previous: int | None,
                       rules: RuleConstraints, departed: Decision) -> Decision | None:
    """Rule 2(b) only for a real gain: the decision among the complying strategies when the one
    that sets the rules aside (``departed``) does not raise the smallest course-keeping DCPA
    (the max-dcpa score) by ``departure_gain`` or more over the best complying strategy; None
    when it does (then the rules are set aside).

    Why: the rule-breaking strategy is taken because it is *acceptable* (DCPA >= D_s + margin)
    while no complying one is; a complying strategy 0.01 nm short of the margin made it a turn
    to port for a few metres, and the next decision, with a complying strategy acceptable again,
    turned back (``multi_3_ho_cgw_otn`` seed 1: +50, -60, +40, -50°, 0.831 nm;
    docs/colregs_control.md). The order in force is kept within ``hysteresis`` of the best; a
    ``latest-conflict`` choice is not compared (it does not choose by distance)."""
    gain = params.colregs.departure_gain
    complying = rules.complying_rows
    if gain <= 0.0 or not complying.any() or departed.chosen_by == "latest-conflict":
        return None                         # latest-conflict does not choose by distance
    worst = _keeping_worst_dcpa(matrix, params.decision_horizon, params.horizon_scope)
    best = _first_largest(worst, np.flatnonzero(complying), 1.0)
    if worst[departed.strategy_index] >= worst[best] + gain:
        return None
    chosen_by = "max-dcpa"
    if previous is not None and previous != best and complying[previous] \
            and worst[previous] >= worst[best] - params.hysteresis:
        best, chosen_by = int(previous), "held"
    assumed = assumed_by_rules(matrix, rules)
    return replace(_with_row(departed, params, best, chosen_by, assumed, matrix), fallback_level=2,
                   acceptable=False)


def _with_row(decision: Decision, params: ControllerParameters, row: int, chosen_by: str,
              assumed: RiskMatrix, reported: RiskMatrix) -> Decision:
    """``decision`` with its order replaced by own strategy ``row``."""
    alteration = float(params.strategies.own_alterations[row])
    factor = float(params.strategies.own_speed_factors[row])
    game = assumed.game_matrix(params.course_keeping_only)
    column = int(np.argmax(game[row]))
    j0 = reported.course_keeping_index
    return replace(decision, strategy_index=row, course_alteration=alteration,
                   course_order=wrap_to_2pi(params.reference_course + alteration),
                   speed_factor=factor, chosen_by=chosen_by,
                   speed_order=_speed_order(params, factor),
                   max_risk=float(game[row, column]),
                   most_dangerous=assumed.column_target(column, params.course_keeping_only),
                   predicted_dcpa=_readonly(reported.dcpa[row, :, j0]),
                   predicted_tcpa=_readonly(reported.tcpa[row, :, j0]))


def _speed_order(params: ControllerParameters, factor: float) -> float:
    """The order of speed fraction ``factor``: ``f · u_ref``, -1 (no order) without a reference
    speed (:func:`decide` then orders a reduced speed from the measured one)."""
    return factor * params.reference_speed if params.reference_speed > 0.0 else -1.0


def _readonly_codes(codes: np.ndarray) -> np.ndarray:
    codes = np.array(codes, dtype=np.int8)
    codes.flags.writeable = False
    return codes


def assumed_by_rules(matrix: RiskMatrix, constraints: RuleConstraints) -> RiskMatrix:
    """The risk matrix as the rules assume it: a target strategy the rules do not assume has risk
    0 (the maximiser drops it, :func:`dominated_columns`) and, like every strategy of a target
    that does not constrain (a stand-on own ship not yet released), DCPA = inf (it never makes
    an own strategy unacceptable); a target's ``distance_credit`` is added to its DCPA (it
    lowers the distance the own ship must keep from it; (I, K): per own strategy, inf where the
    target is left to keep out of the way, :func:`left_to_give_way`)."""
    ignored = ~constraints.column_assumed[None, :, :]
    unconstrained = ~constraints.constrains[None, :, None]
    dcpa = matrix.dcpa
    if constraints.distance_credit is not None:
        credit = constraints.distance_credit
        dcpa = dcpa + (credit[:, :, None] if credit.ndim == 2 else credit[None, :, None])
    return replace(matrix, risk=np.where(ignored, 0.0, matrix.risk),
                   dcpa=np.where(ignored | unconstrained, np.inf, dcpa))


def _plan_kept_acceptable(matrix: RiskMatrix, params: ControllerParameters, previous: int,
                          acceptable_keeping: np.ndarray, acceptable_all: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
    """The acceptable sets with the order in force (row ``previous``) also acceptable while its
    predicted distances keep ``D_s + margin − plan_hysteresis`` (a new row needs ``D_s +
    margin``; :mod:`navgame.models.colregs_rules`, Rule 8(b)): hysteresis at the edge of the
    acceptable set, where metres of ARPA estimate moved a plan out of it and back."""
    ds, horizon, scope = params.safe_distance, params.decision_horizon, params.horizon_scope
    margin = params.safe_distance_margin - params.colregs.plan_hysteresis
    # on the whole matrix: which pairs constrain depends on the route's row (horizon_scope)
    keeping, every = acceptable_keeping.copy(), acceptable_all.copy()
    keeping[previous] |= bool(acceptable_strategies(matrix, ds, horizon, True, margin, scope)[previous])
    if params.course_keeping_only:
        every = keeping
    else:
        every[previous] |= bool(acceptable_strategies(matrix, ds, horizon, False, margin, scope)[previous])
    return keeping, every


def _choose(matrix: RiskMatrix, params: ControllerParameters, previous: int | None,
            reported: RiskMatrix, allowed: np.ndarray | None,
            broken: np.ndarray | None = None, keeping: RiskMatrix | None = None,
            situation: TrackedSituation | None = None) -> Decision:
    """:func:`choose` on ``matrix`` among the ``allowed`` rows (all when None), preferring at
    each level the rows with the fewest ``broken`` rules; ``reported`` gives the predicted
    DCPA/TCPA of the log, ``keeping`` the matrix before the pursuit prediction, ``situation``
    the tracked situation for G's way out (None: off)."""
    keeping_only = params.course_keeping_only
    ds, margin, horizon = params.safe_distance, params.safe_distance_margin, params.decision_horizon
    scope = params.horizon_scope
    acceptable_keeping = acceptable_strategies(matrix, ds, horizon, True, margin, scope)
    acceptable_all = (acceptable_keeping if keeping_only else acceptable_strategies(
        matrix, ds, horizon, False, margin, scope))
    if previous is not None and params.rules == "colregs" and params.colregs.plan_hysteresis > 0.0:
        acceptable_keeping, acceptable_all = _plan_kept_acceptable(
            matrix, params, previous, acceptable_keeping, acceptable_all)
    if allowed is not None:
        acceptable_keeping, acceptable_all = acceptable_keeping & allowed, acceptable_all & allowed
    if broken is not None:
        acceptable_keeping, acceptable_all = (fewest_broken(acceptable_keeping, broken),
                                              fewest_broken(acceptable_all, broken))
    candidates, level = candidate_rows(params.algorithm, acceptable_all, acceptable_keeping)
    game = matrix.game_matrix(keeping_only)
    rows = np.flatnonzero(candidates)
    solver = solve_pure_minimax if keeping_only else solve_matrix_game
    solution = solver(game[rows])
    own = np.zeros(game.shape[0])
    own[rows] = solution.row_strategy
    chosen, chosen_by = _chosen_strategy(matrix, params, level, rows, own, candidates, keeping, situation)
    if level > 0:
        chosen, chosen_by = _held(matrix, params, chosen, chosen_by, previous, candidates)
    column = int(np.argmax(game[chosen]))
    alteration = float(matrix.own_alterations[chosen])
    factor = 1.0 if matrix.own_speed_factors is None else float(matrix.own_speed_factors[chosen])
    j0 = matrix.course_keeping_index
    return Decision(course_alteration=alteration,
                    course_order=wrap_to_2pi(params.reference_course + alteration),
                    strategy_index=chosen, game_value=solution.value,
                    own_strategy=_readonly(own),
                    target_strategy=_readonly(
                        solution.column_strategy.reshape(matrix.shape[1], -1)),
                    max_risk=float(game[chosen, column]),
                    most_dangerous=matrix.column_target(column, keeping_only),
                    acceptable=level == 0, fallback_level=level,
                    candidates=np.array(candidates, dtype=bool),
                    acceptable_all=int(np.count_nonzero(acceptable_all)),
                    acceptable_keeping=int(np.count_nonzero(acceptable_keeping)),
                    predicted_dcpa=_readonly(reported.dcpa[chosen, :, j0]),
                    predicted_tcpa=_readonly(reported.tcpa[chosen, :, j0]),
                    chosen_by=chosen_by, speed_factor=factor,
                    speed_order=_speed_order(params, factor))


def _risk_matrix(situation: TrackedSituation, params: ControllerParameters,
                 extra_advance: float = 0.0) -> RiskMatrix:
    return risk_matrix(situation, params.strategies, params.reference_course,
                       params.safe_distance, params.safe_time, params.weights,
                       params.advance_time + extra_advance, params.reference_speed,
                       params.speed_change_rate)


def _subset(situation: TrackedSituation, targets: np.ndarray) -> TrackedSituation:
    return TrackedSituation(situation.own_north, situation.own_east, situation.own_speed,
                            situation.own_course, situation.target_north[targets],
                            situation.target_east[targets], situation.target_speed[targets],
                            situation.target_course[targets])


def _own_strategy_motion(situation: TrackedSituation, params: ControllerParameters,
                         matrix: RiskMatrix) -> tuple[np.ndarray, np.ndarray]:
    """(I,) speed (m/s) and course (rad) of each own strategy of ``matrix``: its speed
    fraction of the reference speed (the measured speed without one) and its alteration from
    the reference course."""
    speed = (params.reference_speed or situation.own_speed) * matrix.own_speed_factors
    return speed, params.reference_course + matrix.own_alterations


def colregs_constraints(situation: TrackedSituation, params: ControllerParameters,
                        matrix: RiskMatrix, held_row: int,
                        closing: np.ndarray | None = None,
                        previous_encounters: np.ndarray | None = None,
                        stood_on_for: np.ndarray | None = None,
                        port_side_give_way: np.ndarray | None = None) -> RuleConstraints:
    """What the Rules allow at this decision (:mod:`navgame.models.colregs_rules`).

    Risk of collision with target k (Rule 7): DCPA < D_s (+ margin) and 0 < TCPA <= horizon with
    the target keeping course, on the order in force or on the route (so that a give-way action
    is kept until the route is clear, Rule 8(d)). The encounter is classified with the own ship
    on its route, and a target slower than :data:`NOT_UNDER_WAY` has no role. A stand-on own ship is released from target k
    inside ``stand_on_release_range``, when it has seen k alter towards it (``closing``, (K,):
    the give-way vessel is evidently not taking appropriate action), or when, after holding its
    order for ``release_lookahead`` more, no own strategy would keep D_s from k keeping course
    (Rule 17(a)(ii), (b)), or when k is still on a collision course on the order in force with
    its CPA at most ``stand_on_action_time`` ahead after the own ship stood on for it
    ``stand_on_wait`` or more (``stood_on_for`` (K,), s: how long it has; None: the test is off;
    Rule 17(a)(ii)).

    ``port_side_give_way`` (K,): the targets the own ship stood on for in a crossing (the
    give-way vessel on its port side) since their CPA was last behind. While that CPA is still
    ahead (on the order in force or on the route) and there is no risk of collision with her
    any more, no own strategy to port of the route complies with her rule (Rule 17(c) until she
    is past: she expects the stand-on ship not to turn towards her; None: no such target).

    ``previous_encounters`` (K,): each target's encounter at the previous decision. An
    overtaking encounter (either way) is kept until the target is finally past and clear, Rule
    13(d) ("any subsequent alteration of the bearing ... shall not make the overtaking vessel a
    crossing vessel"): while there is risk of collision or the CPA is still ahead, on the order
    in force or on the route. Without it the role flipped as the ships drew abeam
    (overtaking -> crossing stand-on -> overtaking, one decision each), and the own ship turned to
    the other side at each flip.
    """
    rules = params.colregs
    j0 = matrix.course_keeping_index
    required = params.safe_distance + params.safe_distance_margin
    dcpa, tcpa = matrix.dcpa[:, :, j0], matrix.tcpa[:, :, j0]
    risky = (dcpa < required) & (tcpa > 0.0) & (tcpa <= params.decision_horizon)
    at_risk = risky[held_row] | risky[0]
    # classified from the own ship's route (reference course and speed), not its avoiding
    # course: a role taken when the encounter begins does not flip as the own ship turns away
    # (so the compliance assessment reads the encounter, from the own ship's plan)
    encounters = own_encounters(situation.own_north, situation.own_east, params.reference_course,
                                params.reference_speed or situation.own_speed,
                                situation.target_north, situation.target_east,
                                situation.target_course, situation.target_speed, rules)
    # a vessel not making way has no stand-on or give-way role (Rules 13-15 are between vessels
    # under way): it only constrains the own ship's safety
    encounters = np.where(situation.target_speed < NOT_UNDER_WAY, int(Encounter.NONE), encounters)
    cpa_ahead = (tcpa[held_row] > 0.0) | (tcpa[0] > 0.0)
    if previous_encounters is not None:
        overtaking = np.isin(previous_encounters, (int(Encounter.OVERTAKING), int(Encounter.OVERTAKEN)))
        kept = overtaking & (at_risk | cpa_ahead) & (situation.target_speed >= NOT_UNDER_WAY)
        encounters = np.where(kept, np.asarray(previous_encounters), encounters)
    stand_on = at_risk & np.isin(encounters, STAND_ON_CODES)
    released = np.zeros_like(stand_on)
    near = np.flatnonzero(stand_on & (situation.ranges <= rules.stand_on_release_range))
    if near.size:
        # Rule 17(b): inside the backstop range, released once the give-way vessel can no
        # longer keep D_s by her own action alone (a fast overtaking ship 1.9 nm astern, 14 min
        # from its CPA, can; a 2-nm range alone released the own ship from it at once)
        speed, course = _own_strategy_motion(situation, params, matrix)
        own_velocity = velocity(speed[held_row], course[held_row])
        released[near] = ~avoidable_by_give_way(
            situation.target_north[near] - situation.own_north,
            situation.target_east[near] - situation.own_east, own_velocity,
            situation.target_speed[near], situation.target_course[near],
            encounters[near] == int(Encounter.OVERTAKEN), matrix.target_alterations,
            matrix.target_speed_factors, required, rules.release_lookahead, rules)
    if closing is not None:
        released |= stand_on & closing
    if rules.stand_on_action_time > 0.0 and stood_on_for is not None:
        # Rule 17(a)(ii): still on a collision course this near the CPA after the own ship stood
        # on for her a while, the give-way vessel is evidently not taking appropriate action
        released |= (stand_on & risky[held_row] & (tcpa[held_row] <= rules.stand_on_action_time)
                     & (np.asarray(stood_on_for, dtype=float) >= rules.stand_on_wait))
    waiting = np.flatnonzero(stand_on & ~released)
    if waiting.size:
        later = _risk_matrix(_subset(situation, waiting), params, rules.release_lookahead)
        # the strategies a released ship may take: not to port of its order for a crossing
        # vessel on its port side (Rule 17(c)), any for an overtaking one
        not_to_port = not_to_port_of(matrix.own_alterations, held_row)
        crossing = encounters[waiting] == int(Encounter.CROSSING_STAND_ON)
        allowed = np.where(crossing[None, :], not_to_port[:, None], True)
        released[waiting] = ~acceptable_per_target(later, params, allowed)
    watch = None
    if port_side_give_way is not None:
        # a ship seen to close has given up her role: she constrains by D_s alone
        watch = (np.asarray(port_side_give_way, dtype=bool) & cpa_ahead
                 & (situation.target_speed >= NOT_UNDER_WAY))
        if closing is not None:
            watch &= ~np.asarray(closing, dtype=bool)

    def constraints_with(release: np.ndarray) -> RuleConstraints:
        return rule_constraints(encounters, at_risk, release, matrix.own_alterations,
                                matrix.own_speed_factors, held_row, matrix.target_alterations,
                                matrix.target_speed_factors, j0, rules, closing, watch)

    constraints = constraints_with(released)
    holding = stand_on & ~released
    gives_way = at_risk & np.isin(encounters, GIVE_WAY_CODES)
    if holding.any() and gives_way.any():
        # conflicting duties: give way to one ship, stand on for another (the Rules do not rank
        # them). Before Rule 2(b), the give-way duty wins: the own ship acts as if released
        # from the stand-on targets (Rule 17(c) still holds for a crossing one). Her action must
        # not make the approach of a stand-on target worse than standing on would (Rule 8(c)):
        # it constrains with D_s lowered to its DCPA on the order in force, the rest of the
        # distance being the give-way vessel's to open. Measured on multi_5_mixed: with those
        # targets not constraining, a starboard turn ran into the course-keeping overtaker
        # (0.055 nm); constraining with D_s, no starboard turn was acceptable and the own ship
        # turned to port for the crossing ships it had to give way to
        credit = np.where(holding, np.maximum(required - dcpa[held_row], 0.0), 0.0)
        # ... except where she is left able to keep D_s by her own action alone (Rule 17(b)'s
        # test, against the own strategy held): then the rest is hers to open (Rule 13(a), 16).
        # Measured (docs/colregs_control.md, *Left to the give-way vessel*): with the credit
        # alone every complying turn for the head-on and crossing ships brought a COLREG
        # overtaker nearer than standing on, and the own ship turned to port for them
        # (multi_6_mixed seed 1: -50 deg at 60 s; give-way to starboard 96.8 -> 100 %)
        credit = np.where(left_to_give_way(situation, params, matrix, holding, encounters, required),
                          np.inf, credit[None, :])
        constraints = replace(constraints, duty_conflict=replace(constraints_with(released | holding),
                                                                 distance_credit=credit))
    return constraints


def left_to_give_way(situation: TrackedSituation, params: ControllerParameters, matrix: RiskMatrix,
                     targets: np.ndarray, encounters: np.ndarray, required: float) -> np.ndarray:
    """(I, K) whether target k of ``targets`` (K,) bool, a give-way vessel to the own ship,
    can still keep ``required`` by her own action alone when the own ship takes strategy i
    (:func:`navgame.models.colregs_rules.avoidable_by_give_way`, her delay
    ``release_lookahead``); False for the other targets."""
    rows = matrix.own_alterations.size
    left = np.zeros((rows, situation.target_count), dtype=bool)
    ks = np.flatnonzero(targets)
    if ks.size == 0:
        return left
    own_vn, own_ve = velocity(*_own_strategy_motion(situation, params, matrix))
    i, k = np.repeat(np.arange(rows), ks.size), np.tile(ks, rows)
    left[i, k] = avoidable_by_give_way(
        situation.target_north[k] - situation.own_north, situation.target_east[k] - situation.own_east,
        (own_vn[i], own_ve[i]), situation.target_speed[k], situation.target_course[k],
        encounters[k] == int(Encounter.OVERTAKEN), matrix.target_alterations,
        matrix.target_speed_factors, required, params.colregs.release_lookahead, params.colregs)
    return left


def acceptable_per_target(matrix: RiskMatrix, params: ControllerParameters,
                          allowed: np.ndarray | None = None) -> np.ndarray:
    """(K,) whether some own strategy (of those ``allowed``, (I, K)) keeps D_s (+ margin) from
    target k keeping course."""
    j0 = matrix.course_keeping_index
    dcpa, tcpa = matrix.dcpa[:, :, j0], matrix.tcpa[:, :, j0]
    constraining = constraining_pairs(tcpa, params.decision_horizon, params.horizon_scope)
    required = np.where(tcpa > 0.0, params.safe_distance + params.safe_distance_margin,
                        params.safe_distance)
    keeps = ~constraining | (dcpa >= required)
    if allowed is not None:
        keeps &= allowed
    return keeps.any(axis=0)


def pursued(matrix: RiskMatrix, situation: TrackedSituation, params: ControllerParameters,
            targets: np.ndarray, route_courses: np.ndarray) -> RiskMatrix:
    """The risk matrix with each of ``targets`` (indices) replying at every period.

    For target k and own strategy i, every target strategy's DCPA/TCPA becomes the worse of
    its course-keeping CPA (it may simply hold its new course) and the smallest distance, and
    its time (at most the decision horizon), that k can force within :data:`PURSUIT_HORIZON`
    against strategy i held from now on when it takes its eq. (6) best reply every decision
    period about its route ``route_courses[k]`` (:func:`navgame.models.pursuit.pursuit_approach`);
    its risk is eq. (6) of those. The own ship's lag (advance time and speed change) is that of
    the risk matrix. Measured (docs/colregs_control.md, *Adversarial targets*): with the
    pursuit alone in every column G had 2 collisions under random targets where it now has 0;
    with course keeping left as it was and the pursuit in the other columns, 16 adversarial
    collisions of 92 where it now has 7.
    """
    if targets.size == 0:
        return matrix
    own_speed, own_course = _own_strategy_motion(situation, params, matrix)
    lag = params.advance_time + own_speed_lag(own_speed, situation.own_speed, params.speed_change_rate)
    v_now = velocity(situation.own_speed, situation.own_course)
    v_new = velocity(own_speed, own_course)
    j0 = matrix.course_keeping_index
    dcpa, tcpa, risk = matrix.dcpa.copy(), matrix.tcpa.copy(), matrix.risk.copy()
    for k in targets:
        distance, time = pursuit_approach(
            situation.target_north[k] - situation.own_north, situation.target_east[k] - situation.own_east,
            v_now, v_new, lag, float(situation.target_speed[k]), float(route_courses[k]),
            matrix.target_alterations, PURSUIT_HORIZON, params.decision_period,
            params.safe_distance, params.safe_time, params.weights)
        # a ship that keeps re-aiming is a threat now, whenever its closest approach falls:
        # its time is capped at the decision horizon, so that it constrains acceptability
        time = np.minimum(time, params.decision_horizon)
        # it may also simply hold its new course: the worse of the two
        keeps = matrix.dcpa[:, k, j0] <= distance
        distance = np.where(keeps, matrix.dcpa[:, k, j0], distance)
        time = np.where(keeps, matrix.tcpa[:, k, j0], time)
        dcpa[:, k, :], tcpa[:, k, :] = distance[:, None], time[:, None]
        risk[:, k, :] = collision_risk(distance, time, matrix.ranges[k], params.safe_distance,
                                       params.safe_time, params.weights)[:, None]
    return replace(matrix, dcpa=dcpa, tcpa=tcpa, risk=risk)


def _pursued_by(matrix: RiskMatrix, situation: TrackedSituation, params: ControllerParameters,
                closing: np.ndarray, route_courses: np.ndarray | None) -> RiskMatrix:
    """:func:`pursued` for the targets marked ``closing`` (K,), about their ``route_courses``
    (None: their present courses)."""
    routes = situation.target_course if route_courses is None else np.asarray(route_courses, float)
    return pursued(matrix, situation, params, np.flatnonzero(closing), routes)


def decide(situation: TrackedSituation, params: ControllerParameters,
           previous: int | None = None, held_row: int | None = None,
           closing: np.ndarray | None = None, route_courses: np.ndarray | None = None,
           previous_encounters: np.ndarray | None = None,
           confirmed: np.ndarray | None = None, stood_on_for: np.ndarray | None = None,
           port_side_give_way: np.ndarray | None = None) -> Decision:
    """One decision of game (G) or non-game (NG) control from the tracked situation.

    Builds the risk matrix (eq. 6), the acceptable set, solves the game (eq. 7; eq. 8 for NG)
    and applies the selection rule; see the module docstring. ``previous``: the strategy row of
    the order in force, for the hysteresis of the fallback levels (None: no hysteresis);
    ``held_row``: the row of the order in force for the Rules ("keep course and speed"; None:
    ``previous``, else the route). ``closing`` (K,) marks the targets seen to alter towards the
    own ship (with ``rules = "article"``: ``closing_confirmations`` times) and ``route_courses``
    (K,) their estimated routes (:class:`TargetMemory`; None: their present courses): G plays
    against their reply at every period (:func:`pursued`), and with ``rules = "colregs"`` they
    release a stand-on own ship; ``previous_encounters`` (K,) their encounters at the previous
    decision (an overtaking one is kept until past and clear, :func:`colregs_constraints`);
    ``confirmed`` (K,) the closing targets seen to close ``closing_confirmations`` times (None:
    none), against which G's fallback level 2 is max-dcpa over every target; against the others
    it first keeps ``D_s`` from every target on its present course (:func:`_safe_from_the_others`);
    ``stood_on_for`` (K,) how long (s) the own ship has stood on for each target (None: not
    known), for the release of Rule 17(a)(ii) (:func:`colregs_constraints`);
    ``port_side_give_way`` (K,) the give-way vessels on the own port side the own ship stood on
    for, until past their CPA (Rule 17(c), :func:`colregs_constraints`; None: none).
    """
    if situation.target_count == 0:
        return _no_threat_decision(params)
    matrix = _risk_matrix(situation, params)
    if params.rules == "article":
        keeping = None
        if closing is not None and params.algorithm == "G" and np.any(closing):
            # a ship seen to turn towards the own ship again and again plays the game's worst
            # case at every period, not once: G plays against that reply (closing_confirmations)
            keeping, matrix = matrix, _pursued_by(matrix, situation, params, closing, route_courses)
            # a pursuer exploits a course held for its own sake: no hysteresis against it
            params = replace(params, hysteresis=0.0)
        decision = choose(matrix, params, previous, None, keeping)
        if closing is not None:
            decision = replace(decision, closing=np.asarray(closing, dtype=bool).copy())
    else:
        held = held_row if held_row is not None else (previous if previous is not None else 0)
        closing = (np.zeros(situation.target_count, dtype=bool) if closing is None
                   else np.asarray(closing, dtype=bool))
        unconfirmed = closing if confirmed is None else closing & ~np.asarray(confirmed, dtype=bool)
        keeping = None
        if params.algorithm == "G" and closing.any():
            keeping, matrix = matrix, _pursued_by(matrix, situation, params, closing, route_courses)
            # against a ship that re-aims, a new best reply every period is a zig-zag it
            # exploits: hold the order in force within closing_hysteresis of the best; and at
            # fallback (b) time-ordered's latest-conflict branch only postpones a conflict a
            # pursuer renews each period: take max-dcpa on the pursuit prediction. Measured
            # (docs/colregs_control.md, *Conflicting duties*): adversarial G collisions 6 -> 3
            # of 92, random targets unchanged but one run
            # Against a ship seen to close the rules leave nothing to keep (Rule 17(b)): any
            # gain in distance is worth departing for. Measured on the 12 multi-ship
            # adversarial G runs with departure_gain kept here: 4 collisions with the closing
            # test of before, 6 with one that also asked for a new DCPA < D_s; 2 without
            params = replace(params, hysteresis=max(params.hysteresis, params.colregs.closing_hysteresis),
                             fallback="max-dcpa" if params.fallback == "time-ordered" else params.fallback,
                             colregs=replace(params.colregs, departure_gain=0.0))
        decision = choose(matrix, params, previous,
                          colregs_constraints(situation, params, matrix, held, closing, previous_encounters,
                                              stood_on_for, port_side_give_way),
                          keeping, None if keeping is None else unconfirmed, situation)
        decision = replace(decision, closing=closing.copy())
    if decision.speed_factor != 1.0 and params.reference_speed == 0.0:
        decision = replace(decision, speed_order=decision.speed_factor * situation.own_speed)
    return decision


# -- multi-stage controller ----------------------------------------------------------------------
@dataclass
class TargetMemory:
    """What the controller remembers of one tracked target between decisions (``rules =
    "colregs"``, or G with ``closing_confirmations``): the sum of the unit vectors of the courses
    it was tracked on at each decision (their circular mean estimates its route), its course at
    the last decision, at how many decisions it was seen, whether it counts as closing (kept
    while it is tracked) and how many closing manoeuvres it was seen to make."""

    course_north: float
    course_east: float
    course: float
    observed: int = 1
    closing: bool = False
    #: its encounter at the last decision (an :class:`Encounter` code)
    encounter: int = 0
    #: how many closing manoeuvres it was seen to make
    closings: int = 0
    #: for how many decisions in a row the own ship stood on for it (stand-on role, at risk)
    stood_on: int = 0
    #: the own ship stood on for it in a crossing (it gives way from the own port side), and its
    #: CPA has not been behind since (Rule 17(c) holds until it is past)
    port_side_give_way: bool = False

    @property
    def route_course(self) -> float:
        """Circular mean (rad) of the tracked courses."""
        return math.atan2(self.course_east, self.course_north)


class GameController:
    """Multi-stage game / non-game controller: decides every ``decision_period``, holds between.

    The first call of :meth:`update` decides and anchors the decision grid; later decisions fall
    at ``anchor + n · decision_period``. Until the first decision the order is the reference
    course.

    >>> ctrl = GameController(ControllerParameters(decision_period=60.0))
    >>> quiet = TrackedSituation(0.0, 0.0, 6.0, 0.0, [], [], [], [])
    >>> [ctrl.update(t, quiet) is not None for t in (0.0, 30.0, 60.0)]
    [True, False, True]
    >>> ctrl.decision_count
    2
    """

    def __init__(self, params: ControllerParameters):
        self.params = params
        self.decision_count = 0
        self.anchor_time: float | None = None
        self.next_decision_time = -math.inf
        self.last_decision: Decision | None = None
        self.targets: dict[int, TargetMemory] = {}
        #: the own ship's (course, speed) at the last decision (what the targets saw then)
        self.own_motion: tuple[float, float] | None = None

    def is_due(self, time: float) -> bool:
        """Whether a decision falls at ``time`` (tolerant to floating-point step accumulation)."""
        return time >= self.next_decision_time - GRID_TOLERANCE * self.params.decision_period

    @property
    def course_order(self) -> float:
        """The course order (rad) in force: the last decision's, or the reference course."""
        if self.last_decision is None:
            return wrap_to_2pi(self.params.reference_course)
        return self.last_decision.course_order

    @property
    def speed_order(self) -> float:
        """The speed order (m/s) in force; -1 ("no order") until a decision orders a speed with
        no reference speed set, the reference speed before the first decision otherwise."""
        if self.last_decision is None:
            return self.params.reference_speed or -1.0
        return self.last_decision.speed_order

    def update(self, time: float, situation: TrackedSituation) -> Decision | None:
        """Decide if a decision is due at ``time``; returns the new decision or ``None`` (hold)."""
        if not self.is_due(time):
            return None
        if self.anchor_time is None:
            self.anchor_time = float(time)
        held = self.last_decision is not None and self.last_decision.chosen_by != "no-threat"
        previous = self.last_decision.strategy_index if held else None
        in_force = 0 if self.last_decision is None else self.last_decision.strategy_index
        closing, routes, encounters, confirmed = self._remembered(situation)
        stood_on_for = None if encounters is None else np.array(
            [self.targets[int(i)].stood_on for i in situation.target_ids], dtype=float) * self.params.decision_period
        port_side = None if encounters is None else np.array(
            [self.targets[int(i)].port_side_give_way for i in situation.target_ids], dtype=bool)
        self.last_decision = decide(situation, self.params, previous, in_force, closing, routes, encounters,
                                    confirmed, stood_on_for, port_side)
        if encounters is not None:
            decision = self.last_decision
            for i, code, classified, tcpa in zip(situation.target_ids, decision.encounters,
                                                 decision.classified, decision.predicted_tcpa):
                memory = self.targets[int(i)]
                # the classification, not the role: an overtaking ship whose risk lapses for a
                # decision is still overtaking while her CPA is ahead (Rule 13(d))
                memory.encounter = int(classified)
                memory.stood_on = memory.stood_on + 1 if int(code) in STAND_ON_CODES else 0
                # kept while her CPA on the new order is still ahead
                memory.port_side_give_way = int(code) == int(Encounter.CROSSING_STAND_ON) or (
                    memory.port_side_give_way and bool(tcpa > 0.0))
        self.decision_count += 1
        period = self.params.decision_period
        periods_done = math.floor((time - self.anchor_time) / period + GRID_TOLERANCE)
        self.next_decision_time = self.anchor_time + (periods_done + 1) * period
        return self.last_decision

    def _remembered(self, situation: TrackedSituation) -> tuple[np.ndarray | None, np.ndarray | None,
                                                                np.ndarray | None, np.ndarray | None]:
        """Closing targets, route courses and the encounters of the last decision, per target of
        ``situation``; the memory then holds this decision's courses (a target no longer
        tracked is forgotten), and the closing targets confirmed by ``closing_confirmations``
        manoeuvres. ``rules = "colregs"``: a target is closing from its first closing
        manoeuvre on; ``"article"``: from its ``closing_confirmations``-th, G only, and there
        are no encounters (all None when G does not watch)."""
        params = self.params
        if not params.watches_closing:
            return None, None, None, None
        colregs = params.rules == "colregs"
        ids = [int(i) for i in situation.target_ids]
        known = [self.targets.get(i) for i in ids]
        previous = np.array([m.course if m else math.nan for m in known])
        observed = np.array([m is not None and m.observed >= 2 for m in known])
        seen = closing_manoeuvres(previous, observed, situation, params.safe_distance,
                                  params.safe_time, params.weights, params.colregs, self.own_motion)
        self.own_motion = (float(situation.own_course), float(situation.own_speed))
        closings = seen.astype(int) + np.array([m.closings if m else 0 for m in known], dtype=int)
        # Measured (docs/safe_game_control.md, *Targets that re-aim*): with rules = "article"
        # one closing manoeuvre flagged COLREG overtakers that returned to their route after
        # giving way; an adversary re-aims again and again
        confirmed = seen if colregs else closings >= params.closing_confirmations
        closing = confirmed | np.array([bool(m and m.closing) for m in known], dtype=bool)
        memory = {}
        for i, m, c, f, n in zip(ids, known, situation.target_course, closing, closings):
            north, east = math.cos(c), math.sin(c)
            if m is not None:
                north, east = north + m.course_north, east + m.course_east
            memory[i] = TargetMemory(north, east, float(c), (m.observed + 1) if m else 1, bool(f),
                                     m.encounter if m else int(Encounter.NONE), int(n),
                                     m.stood_on if m else 0, bool(m and m.port_side_give_way))
        self.targets = memory
        routes = np.array([memory[i].route_course for i in ids], dtype=float)
        encounters = np.array([memory[i].encounter for i in ids], dtype=int) if colregs else None
        return closing, routes, encounters, closing & (closings >= max(params.closing_confirmations, 1))
