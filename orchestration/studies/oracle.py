"""The benchmark's oracle: the best the own strategy set can do against the targets as they move.

The encounter benchmark (:mod:`navgame.orchestration.studies.benchmark`) counts D_s violations
of game (G) and non-game (NG) control. A violation is the controller's fault only when the own
ship's action space -- course alterations ``0 … max`` to starboard of the reference course at
constant speed (:class:`~navgame.models.strategies.StrategySet`) -- could have kept clear. The
oracle answers that with perfect information: for every own alteration ``a`` of the strategy
set it co-simulates the run's scenario with the own ship ordered onto ``reference course + a``
at ``start_time_s`` and held there (a timed course order: the ship turns with its Nomoto
dynamics and autopilot, so the turn takes time), the targets keeping the behaviours of the run
(the same TargetBehaviour parameters and seed, so a ``random`` target draws the same alterations
at the same times, and a ``colregs`` or ``adversarial`` target reacts to the own ship's actual
motion). No tracker and no controller: behaviours read the own ship's true motion directly, as
in the run. The oracle distance is the largest, over ``a``, of the smallest own--target distance
of the run (t = 0 included, like the benchmark's ``min_distance_nm``) or of the closest
approach still to come when the run stops, every ship holding its last motion
(:func:`navgame.models.metrics.closest_approaches_held`): a constant alteration is held for
ever, so one that only postpones an approach past the stop time does not clear it (measured:
crossing_stand_on_x075_k13_t20, 60 deg, 1.30 nm within the run, 0.50 nm held).

Reading it: a violation in a situation whose oracle distance is at least D_s is the controller's
fault; one whose oracle distance is below D_s is the action space's -- **as far as constant
alterations go**. The oracle tries constant alterations only. A sequence (say 60° until the
first target has passed, then back towards the second) might do better, so "cannot keep clear"
is an upper bound on the action space's fault, not a proof. The two-stage family "``a`` from the
start, then ``b`` from the first closest approach of the most dangerous target" was not added:
with I own strategies it is ``I·(I − 1)`` further runs (156 for set E: 169 in all, 13 times the
constant family's 13), far beyond a budget of 3 times; branching the runs at the switching time
(FMU state get/set) would still simulate ``I − 1`` continuations per ``a``.

Other limits: the oracle's own ship may act from ``start_time_s`` (default 0), while the game
controller sees its first tracks at its second decision (t = t_s, docs/architecture.md §4,
*Multi-stage control*); the benchmark passes ``start_time_s = t_s``, the controller's reaction
time (``--oracle-start`` changes it; at 0 s overtaken_x010_k14_t12 is kept clear at 1.08 nm,
from 60 s at best 0.98 nm). A constant alteration is held to the end of the run (it never returns to the reference
course), which may bring the own ship near a target it would otherwise have passed far off.

:func:`oracle_distance` is the computation, :func:`oracle_record` its Dask-ready task form (one
task per situation and behaviour, a JSON-able run record), :func:`oracle_systems` the candidate
systems (for tests and for looking at a candidate's tracks).

>>> s = oracle_scenario({"title": "t", "simulation": {"stop_time_s": 600.0, "seed": 7},
...                      "own_ship": {"speed_kn": 12.0, "course_deg": 350.0},
...                      "targets": [{"speed_kn": 10.0, "course_deg": 180.0, "distance_nm": 4.0,
...                                   "bearing_deg": 0.0}],
...                      "control": {"algorithm": "G"}, "behaviour": {"kind": "colregs"}},
...                     math.radians(30.0), start_time_s=60.0)
>>> "control" in s, s["behaviour"], s["simulation"]["seed"]
(False, {'kind': 'colregs'}, 7)
>>> [(m["time_s"], round(m["course_deg"], 9)) for m in s["own_ship"]["manoeuvres"]]
[(60.0, 20.0)]
"""
from __future__ import annotations

import copy
import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from navgame.models.kinematics import position_from_range_bearing, velocity
from navgame.models.metrics import closest_approaches_held
from navgame.models.reachability import best_passing_distance_all
from navgame.models.strategies import StrategySet, strategy_set
from navgame.models.units import deg_to_rad, knots_to_mps, m_to_nm, nm_to_m

from ..cosim.structure import Probe, SystemDescription
from ..errors import InvalidInputError, SimulationError
from ..scenario.model import OWN, scenario_from_dict
from ..scenario.wiring import BEHAVIOUR_SUFFIX, behaviour_parameters, system_from_scenario
from . import store

__all__ = ["ORACLE_ENGINE", "ORACLE_FORMAT", "ORACLE_MODULES", "OracleResult", "oracle_distance",
           "oracle_record", "oracle_run_id", "passing_bound_nm", "oracle_scenario", "oracle_strategies", "oracle_systems"]

#: ``format`` of an oracle run record (:func:`oracle_record`).
ORACLE_FORMAT = "navgame-benchmark-oracle-1"
#: What an oracle record depends on besides models/ and fmus/ (import names), for
#: :func:`navgame.orchestration.studies.store.code_fingerprint`.
ORACLE_MODULES = store.RUN_MODULES + ("navgame.orchestration.studies.oracle",)
#: The engine the oracle runs on (no FMU files, same trajectories as ``fmu``).
ORACLE_ENGINE = "inprocess"


@dataclass(frozen=True)
class OracleResult:
    """The smallest own--target distance of every constant own alteration tried (SI).

    ``alterations`` (rad, ascending) and ``min_distances`` (m, the smallest distance to any
    target over the run) are parallel; ``min_distances_by_target[i][k]`` is the smallest
    distance to target ``target_names[k]`` under alteration ``i``. The best alteration is the
    one with the largest ``min_distances``, ties to the smaller alteration.

    >>> r = OracleResult((0.0, 0.5, 1.0), (10.0, 2000.0, 2000.0), ((10.0,), (2000.0,), (2000.0,)),
    ...                  ("a",), 0.0)
    >>> r.best_alteration, r.min_distance, r.min_distance_by_target
    (0.5, 2000.0, (2000.0,))
    >>> r.keeps_clear(1852.0), r.keeps_clear(2000.1)
    (True, False)
    """

    alterations: tuple[float, ...]
    min_distances: tuple[float, ...]
    min_distances_by_target: tuple[tuple[float, ...], ...]
    target_names: tuple[str, ...]
    start_time_s: float
    #: the speed fraction of each candidate (empty: every candidate at the initial speed)
    speed_factors: tuple[float, ...] = ()

    def __post_init__(self):
        if not self.alterations or len(self.alterations) != len(self.min_distances) \
                or len(self.alterations) != len(self.min_distances_by_target):
            raise ValueError("an OracleResult needs one distance (and one row per target) per alteration")

    @property
    def best_index(self) -> int:
        """Index of the best alteration (the first of the largest distance: ties to the smaller)."""
        return int(np.argmax(self.min_distances))

    @property
    def best_alteration(self) -> float:
        """The alteration (rad, to starboard of the reference course) that passes furthest."""
        return self.alterations[self.best_index]

    @property
    def min_distance(self) -> float:
        """The oracle distance (m): the best alteration's smallest distance to any target."""
        return self.min_distances[self.best_index]

    @property
    def min_distance_by_target(self) -> tuple[float, ...]:
        """The best alteration's smallest distance (m) to each target, in target order."""
        return self.min_distances_by_target[self.best_index]

    @property
    def distance_by_alteration(self) -> dict[float, float]:
        """``{alteration (rad): smallest distance (m)}`` over every alteration tried."""
        return dict(zip(self.alterations, self.min_distances))

    def keeps_clear(self, safe_distance: float) -> bool:
        """Whether some alteration passes every target at ``safe_distance`` (m) or more."""
        return bool(self.min_distance >= safe_distance)


def oracle_scenario(scenario_data: dict, alteration: float, *, start_time_s: float = 0.0,
                    speed_factor: float = 1.0) -> dict:
    """The scenario dict of one candidate: ``scenario_data`` without ``[control]``, the own ship
    ordered onto its course + ``alteration`` (rad) at ``start_time_s``, and to ``speed_factor``
    of its speed when that is not 1; all else as given (targets, ``[behaviour]``, seed,
    sensors). ``scenario_data`` is not changed."""
    if not (math.isfinite(start_time_s) and start_time_s >= 0.0):
        raise InvalidInputError(f"oracle start time {start_time_s!r} s: must be finite and >= 0")
    data = copy.deepcopy(scenario_data)
    data.pop("control", None)
    own = data["own_ship"]
    course = (own["course_deg"] + math.degrees(alteration)) % 360.0
    order = {"time_s": float(start_time_s), "course_deg": course}
    if speed_factor != 1.0:
        order["speed_kn"] = float(own["speed_kn"]) * float(speed_factor)
    own["manoeuvres"] = [order]
    return data


def _distance_probes(system: SystemDescription, names: list[str]) -> tuple[Probe, ...]:
    """The probes the distances need: own and target positions."""
    wanted = {(OWN, "north"), (OWN, "east")} | {(name, v) for name in names for v in ("north", "east")}
    return tuple(p for p in system.probes if (p.component, p.variable) in wanted)


def oracle_systems(scenario_data: dict, alterations: Sequence[float], *, start_time_s: float = 0.0,
                   capacity: int = 20, speed_factors: Sequence[float] = ()) -> tuple[SystemDescription, ...]:
    """One system per own alteration (rad), at its speed fraction of ``speed_factors`` (all 1
    when empty): :func:`oracle_scenario` wired without the tracker,
    the behaviours' parameters those of the run of ``scenario_data`` (its ``[control]`` sets
    their D_s, T_s, weights, horizon and target strategy set), recording only own and target
    positions. ``capacity``: the FMU slot capacity (navgame's default 20)."""
    run = scenario_from_dict(scenario_data, "oracle: the run's scenario")
    names = run.target_names()
    behaviours = {name + BEHAVIOUR_SUFFIX: behaviour_parameters(run, index)
                  for index, name in enumerate(names) if run.behaviour_of(index) is not None}
    systems = []
    factors = tuple(speed_factors) or (1.0,) * len(alterations)
    for alteration, factor in zip(alterations, factors):
        scenario = scenario_from_dict(oracle_scenario(scenario_data, float(alteration),
                                                      start_time_s=start_time_s,
                                                      speed_factor=float(factor)),
                                      "oracle: candidate scenario")
        system = system_from_scenario(scenario, capacity=capacity, with_tracker=False)
        components = tuple(dataclasses.replace(c, start_values=behaviours[c.name])
                           if c.name in behaviours else c for c in system.components)
        if {c.name for c in components} != {OWN, *names, *behaviours}:
            raise AssertionError(f"oracle system components {[c.name for c in components]}: "
                                 "expected the own ship, the targets and their behaviours only")
        systems.append(dataclasses.replace(system, components=components,
                                           probes=_distance_probes(system, names)))
    return tuple(systems)


def oracle_distance(scenario_data: dict, strategies: StrategySet, *, start_time_s: float = 0.0,
                    capacity: int = 20) -> OracleResult:
    """The oracle of one benchmark run's scenario (see the module docstring).

    ``scenario_data`` is a run's scenario dict as
    :func:`~navgame.orchestration.studies.benchmark.benchmark_scenario` builds it; every own
    alteration of ``strategies`` is run on the ``inprocess`` engine, one co-simulation each.
    ``SimulationError`` when a candidate does not reach its stop time (its distances would
    cover part of the run only).

    Constant alterations only: a result that does not keep clear says no *constant* alteration
    from ``start_time_s`` can, not that no sequence of the strategy set could, so counting such
    violations as the action space's fault is an upper bound on that fault.
    """
    from ..runs.engine import run_system
    alterations = tuple(float(a) for a in strategies.own_alterations)
    factors = tuple(float(f) for f in strategies.own_speed_factors) if strategies.changes_speed else ()
    names = scenario_from_dict(scenario_data, "oracle: the run's scenario").target_names()
    overall, by_target = [], []
    for index, (alteration, system) in enumerate(zip(alterations, oracle_systems(
            scenario_data, alterations, start_time_s=start_time_s, capacity=capacity,
            speed_factors=factors))):
        recording = run_system(system, ORACLE_ENGINE, None, capacity)
        if not recording.complete:
            speed = f" at {100 * factors[index]:g} % speed" if factors else ""
            raise SimulationError(f"oracle candidate {math.degrees(alteration):g} deg{speed}: "
                                  f"{recording.error or 'incomplete'}")
        tn = np.column_stack([recording.column(f"{n}.north") for n in names])
        te = np.column_stack([recording.column(f"{n}.east") for n in names])
        mins = closest_approaches_held(recording.times, recording.column(f"{OWN}.north"),
                                       recording.column(f"{OWN}.east"), tn, te)
        by_target.append(tuple(float(m) for m in mins))
        overall.append(min(by_target[-1]))
    return OracleResult(alterations, tuple(overall), tuple(by_target), tuple(names), float(start_time_s),
                        factors)


def oracle_strategies(strategies_degrees) -> StrategySet:
    """A strategy set from a Table 2 name (``"E"``) or the progressions in degrees
    ``(own_max, own_step, target_max, target_step)`` (:meth:`StrategySet.from_degrees`).

    >>> [round(math.degrees(a)) for a in oracle_strategies((60, 20, 30, 30)).own_alterations]
    [0, 20, 40, 60]
    >>> oracle_strategies("e").own_count
    13
    """
    if isinstance(strategies_degrees, str):
        try:
            return strategy_set(strategies_degrees)
        except ValueError as exc:
            raise InvalidInputError(f"oracle strategy set: {exc}") from None
    values = tuple(strategies_degrees)
    if len(values) != 4:
        raise InvalidInputError(f"oracle strategy set {values!r}: give a Table 2 name or "
                                "(own_max_deg, own_step_deg, target_max_deg, target_step_deg)")
    try:
        return StrategySet.from_degrees(*map(float, values))
    except ValueError as exc:
        raise InvalidInputError(f"oracle strategy set: {exc}") from None


def oracle_run_id(situation_name: str, behaviour: str, seed: int | None = None,
                  action_space: str | None = None) -> str:
    """``<situation>__oracle__<behaviour>``, with ``__s<seed>`` when a base seed is given: beside
    the benchmark's ``<situation>__<algorithm>__<behaviour>__s<seed>``; the oracle of another
    action space than the article's (``"colregs"``) is ``__oracle-<name>__``.

    >>> oracle_run_id("head_on_x180_k10_t15", "random", 3)
    'head_on_x180_k10_t15__oracle__random__s3'
    >>> oracle_run_id("head_on_x180_k10_t15", "colregs", None, "colregs")
    'head_on_x180_k10_t15__oracle-colregs__colregs'
    """
    kind = "oracle" if action_space is None else f"oracle-{action_space}"
    return f"{situation_name}__{kind}__{behaviour}" + ("" if seed is None else f"__s{int(seed)}")


def _degrees_key(alteration: float, speed_factor: float = 1.0) -> str:
    key = f"{round(math.degrees(alteration), 6):g}"
    return key if speed_factor == 1.0 else f"{key}@{round(100 * speed_factor, 6):g}%"


def oracle_record(situation_name: str, behaviour: str, scenario_data: dict, strategies_degrees,
                  safe_distance_nm: float, *, seed: int | None = None, start_time_s: float = 0.0,
                  capacity: int = 20, action_space: str | None = None) -> dict:
    """Dask task body: the oracle of one (situation, behaviour) as a JSON-able run record.

    ``scenario_data``: the benchmark run's scenario dict (either algorithm's: ``[control]`` is
    dropped, its D_s, T_s, weights, horizon and target set still reach the behaviours);
    ``strategies_degrees``: a Table 2 name or ``(own_max, own_step, target_max, target_step)`` in
    degrees (:func:`oracle_strategies`); ``safe_distance_nm``: the D_s that ``keeps_clear`` is
    judged against; ``seed``: the benchmark's base seed of the run, if it is to be named in the
    run id. Keys: ``format``, ``run_id`` (:func:`oracle_run_id`), ``situation``, ``behaviour``,
    ``seed`` (as given), ``scenario_seed`` (the scenario's), ``complete``, ``start_time_s``,
    ``safe_distance_nm``, ``targets`` (names),
    ``best_alteration_deg``, ``best_min_distance_nm``, ``best_min_distance_by_target_nm`` (target
    order), ``min_distance_by_alteration_nm`` (``{"0": nm, "5": nm, …}``: keys are the
    alterations in degrees as text, JSON object keys; ``"30@50%"`` for a candidate at half speed),
    ``best_speed_factor``, ``action_space`` (None: the article's), ``keeps_clear``, ``candidates``,
    ``wall_time_s``. Store it with :func:`navgame.orchestration.studies.store.write_run_file`;
    a fingerprint is the caller's (``ORACLE_MODULES`` for the code part).

    Only ``random`` targets make the oracle depend on the seed: it has no tracker (whose noise is
    the seed's other use), and keep-course, COLREG and adversarial targets are deterministic
    given the motions, so one record per (situation, behaviour) serves every seed of those.
    """
    start = time.perf_counter()
    result = oracle_distance(scenario_data, oracle_strategies(strategies_degrees),
                             start_time_s=start_time_s, capacity=capacity)
    return {
        "format": ORACLE_FORMAT,
        "run_id": oracle_run_id(situation_name, behaviour, seed, action_space),
        "action_space": action_space,
        "situation": situation_name,
        "behaviour": behaviour,
        "seed": None if seed is None else int(seed),
        "scenario_seed": int(scenario_data.get("simulation", {}).get("seed", 1)),
        "complete": True,
        "start_time_s": float(start_time_s),
        "safe_distance_nm": float(safe_distance_nm),
        "targets": list(result.target_names),
        "best_alteration_deg": float(round(math.degrees(result.best_alteration), 6)),
        "best_speed_factor": float(result.speed_factors[result.best_index]) if result.speed_factors else 1.0,
        "best_min_distance_nm": float(m_to_nm(result.min_distance)),
        "best_min_distance_by_target_nm": [float(m_to_nm(d)) for d in result.min_distance_by_target],
        "min_distance_by_alteration_nm": {
            _degrees_key(a, f): float(m_to_nm(d)) for a, f, d in zip(
                result.alterations, result.speed_factors or (1.0,) * len(result.alterations),
                result.min_distances)},
        "keeps_clear": result.keeps_clear(nm_to_m(safe_distance_nm)),
        "candidates": len(result.alterations),
        "wall_time_s": round(time.perf_counter() - start, 3),
    }


def passing_bound_nm(scenario_data: dict, start_time_s: float = 0.0) -> float:
    """The most any manoeuvre of the own ship from ``start_time_s`` on can keep from the
    targets of a scenario dict that keep their course and speed (nm): every ship dead-reckoned
    to ``start_time_s``, then :func:`navgame.models.reachability.best_passing_distance_all`
    with the own ship at most at its initial speed (the colregs action space's 100 % level;
    its turns and speed changes taken as instant, so a real ship reaches less).

    Below D_s, no controller and no action space keeps the situation clear: only the other
    ship can. ``inf`` without targets.

    >>> round(passing_bound_nm({"own_ship": {"speed_kn": 12.0, "course_deg": 0.0},
    ...     "targets": [{"speed_kn": 18.0, "course_deg": 0.0, "distance_nm": 1.5,
    ...                  "bearing_deg": 180.0}]}), 6)
    1.0
    """
    own = scenario_data["own_ship"]
    own_speed = knots_to_mps(float(own["speed_kn"]))
    own_vn, own_ve = velocity(own_speed, deg_to_rad(float(own["course_deg"])))
    rel_n, rel_e, vn, ve = [], [], [], []
    for target in scenario_data.get("targets", []):
        north, east = position_from_range_bearing(nm_to_m(float(target["distance_nm"])),
                                                  deg_to_rad(float(target["bearing_deg"])))
        t_vn, t_ve = velocity(knots_to_mps(float(target["speed_kn"])),
                              deg_to_rad(float(target["course_deg"])))
        rel_n.append(float(north) + (float(t_vn) - float(own_vn)) * start_time_s)
        rel_e.append(float(east) + (float(t_ve) - float(own_ve)) * start_time_s)
        vn.append(float(t_vn))
        ve.append(float(t_ve))
    return float(m_to_nm(best_passing_distance_all(rel_n, rel_e, vn, ve, own_speed)))
