"""``navgame sensitivity``: the sensitivity study of Lisowski 2023, §4.2 (eq. 10, Figures 9-12).

For every state component ``x`` of eq. (10) (:data:`AXES`: ``V0, psi0, Vk, psik, Dk, Nk, Ds,
ts``), every error ``delta`` of its grid and every strategy set A-E (n = 5 ... 38), with game
control G:

* **static** ``s_x`` -- one decision on the scenario's true initial situation, with ``x`` in error
  (:func:`navgame.models.sensitivity.static_sensitivity`); computed here, in the client;
* **dynamic** ``s_x`` -- a closed-loop co-simulation with the error injected where it arises:
  an ArpaTracker bias for the measured components (``log_bias``, ``gyro_bias``,
  ``target_speed_bias``, ``target_course_bias``, ``range_bias``, ``bearing_bias``), the
  controller's ``safe_distance`` for ``Ds`` and ``decision_period`` for ``ts``; the risk met is
  the maximum over the run of the true eq. (6) risk from the true tracks
  (:func:`navgame.models.sensitivity.max_true_risk`, true ``D_s`` and ``T_s``), compared with the
  error-free run of the same set and seed.

The random sensor errors are switched off (sigmas 0) unless ``noise=True``: the article's
curves are functions of a deterministic error ``delta``, and with noise a single seed's
realisation would add decision flips that have nothing to do with ``delta``. With noise on, every
run (the error-free one included) uses the scenario's seed.

Every dynamic run is one Dask task (:mod:`navgame.orchestration.studies.dask_sweep`) writing
its own result file ``DIR/runs/<run_id>.json`` atomically (:mod:`navgame.orchestration.studies.store`). A run whose file exists with the same sweep
fingerprint (a hash of the error-free scenario, the noise switch and the code behind a run) is not
run again, so an interrupted sweep restarted on the same ``DIR`` only runs what is missing. The error-free run of
a set (``<set>_baseline``) is shared by every component's ``delta = 0``.

Outputs: ``DIR/sensitivity.csv``, ``DIR/figure_9.png`` ... ``figure_12.png``,
``DIR/REPRODUCTION_sensitivity.md`` (:mod:`navgame.orchestration.reports.sensitivity`),
``DIR/sweep.json`` (configuration) and ``DIR/sensitivity.json`` (counts and wall time).
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from navgame.models.kinematics import position_from_range_bearing
from navgame.models.risk import RiskWeights, TrackedSituation
from navgame.models.sensitivity import (COMPONENTS, StateError, erroneous_safe_distance, max_true_risk,
                                        sensitivity, static_sensitivity)
from navgame.models.strategies import STRATEGY_SETS
from navgame.models.units import deg_to_rad, knots_to_mps, minutes_to_s, nm_to_m

from ..errors import InvalidInputError
from ..files import atomic_write_text
from ..runs.results import summarise
from ..scenario.model import Scenario, load_scenario, scenario_from_dict
from ..scenario.overrides import apply_overrides
from ..scenario.wiring import CONTROLLER, controller_model_parameters
from . import store
from .dask_sweep import DEFAULT_RETRIES, Task, run_sweep_tasks

__all__ = ["AXES", "CSV_COLUMNS", "ENGINES", "NOISE_SIGMA_KEYS", "RUN_FORMAT", "SENSOR_BIAS_KEYS",
           "SI_CONVERSION", "assemble_rows", "Axis", "code_fingerprint", "execute_run",
           "fingerprint", "initial_situation", "read_rows", "rows_csv", "run_id",
           "run_sensitivity", "run_specs", "scenario_fingerprint", "scenario_for_run",
           "SensitivityRun", "static_results", "sweep_base", "sweep_points", "SweepConfig",
           "SweepPoint", "SweepResult"]

#: Bump when the content of a run file changes meaning (old files are then not reused).
RUN_FORMAT = "navgame-sensitivity-run-2"
ENGINES = ("inprocess", "fmu")


@dataclass(frozen=True)
class Axis:
    """The error sweep of one component: unit (navigator's), grid, article's range."""

    component: str
    unit: str
    deltas: tuple[float, ...]
    permissible: tuple[float, float]
    label: str

    def si(self, delta: float) -> float:
        """``delta`` in the SI units of :class:`navgame.models.sensitivity.StateError`."""
        return SI_CONVERSION[self.unit](delta)


SI_CONVERSION = {"kn": knots_to_mps, "deg": deg_to_rad, "nm": nm_to_m,
                 "%": lambda p: p / 100.0, "s": float}


def _symmetric(*magnitudes: float) -> tuple[float, ...]:
    return tuple(sorted({0.0, *magnitudes, *(-m for m in magnitudes)}))


#: The grids: the article's permissible errors (§4.2: log ±0.5 kn, gyro ±0.5 deg, radar
#: ±0.05 nm and ±0.25 deg, D_s +100 %/-40 %), each with the article's accuracy requirement
#: (0.2 kn, 0.2 deg, 0.02 nm, 0.1 deg) on the grid; t_s from 30 s to 120 s around 60 s.
AXES: dict[str, Axis] = {a.component: a for a in (
    Axis("V0", "kn", _symmetric(0.1, 0.2, 0.35, 0.5), (-0.5, 0.5), "own speed V0"),
    Axis("psi0", "deg", _symmetric(0.1, 0.2, 0.35, 0.5), (-0.5, 0.5), "own course psi0"),
    Axis("Vk", "kn", _symmetric(0.1, 0.2, 0.35, 0.5), (-0.5, 0.5), "target speed Vk"),
    Axis("psik", "deg", _symmetric(0.1, 0.2, 0.35, 0.5), (-0.5, 0.5), "target course psik"),
    Axis("Dk", "nm", _symmetric(0.01, 0.02, 0.035, 0.05), (-0.05, 0.05), "target distance Dk"),
    Axis("Nk", "deg", _symmetric(0.05, 0.1, 0.175, 0.25), (-0.25, 0.25), "target bearing Nk"),
    Axis("Ds", "%", (-40.0, -30.0, -20.0, -10.0, 0.0, 25.0, 50.0, 75.0, 100.0), (-40.0, 100.0),
         "safe distance Ds"),
    Axis("ts", "s", (-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0, 45.0, 60.0), (-30.0, 60.0),
         "step time ts"),
)}
#: Where a measured component's error goes in the scenario's ``[sensors]`` table.
SENSOR_BIAS_KEYS = {"V0": "log_bias_kn", "psi0": "gyro_bias_deg", "Vk": "target_speed_bias_kn",
                    "psik": "target_course_bias_deg", "Dk": "range_bias_nm",
                    "Nk": "bearing_bias_deg"}
NOISE_SIGMA_KEYS = ("log_sigma_kn", "gyro_sigma_deg", "radar_range_sigma_nm",
                    "radar_bearing_sigma_deg")
CSV_COLUMNS = ("component", "delta", "n", "s_static", "s_dynamic", "run_id", "delta_unit",
               "strategy_set", "s_static_true", "q_static", "q_static_error_free",
               "r_true_static", "r_true_static_error_free", "r_dynamic", "r_dynamic_error_free",
               "min_distance_nm", "complete")


@dataclass(frozen=True)
class SweepConfig:
    """What to sweep and how (the grids default to :data:`AXES`)."""

    sets: tuple[str, ...] = tuple(STRATEGY_SETS)
    components: tuple[str, ...] = COMPONENTS
    deltas: dict[str, tuple[float, ...]] = field(default_factory=dict)
    noise: bool = False
    stop_time_s: float | None = None
    engine: str = "inprocess"
    retries: int = DEFAULT_RETRIES

    def __post_init__(self):
        bad = [s for s in self.sets if s not in STRATEGY_SETS]
        if bad or not self.sets or len(set(self.sets)) != len(self.sets):
            raise InvalidInputError(f"--sets {''.join(self.sets)!r}: give distinct letters of "
                                    f"{''.join(STRATEGY_SETS)}")
        bad = [c for c in self.components if c not in COMPONENTS]
        if bad or not self.components or len(set(self.components)) != len(self.components):
            raise InvalidInputError(f"--components {','.join(self.components)!r}: give distinct "
                                    f"names of {', '.join(COMPONENTS)}")
        if self.engine not in ENGINES:
            raise InvalidInputError(f"--engine {self.engine!r}: choose one of {', '.join(ENGINES)}")
        if self.stop_time_s is not None and not (math.isfinite(self.stop_time_s)
                                                 and self.stop_time_s > 0):
            raise InvalidInputError(f"--stop-time-s {self.stop_time_s!r}: must be > 0")
        if self.retries < 0:
            raise InvalidInputError(f"--retries {self.retries}: must be >= 0")
        for component, grid in self.deltas.items():
            if component not in COMPONENTS or not grid or 0.0 not in grid:
                raise InvalidInputError(f"deltas[{component!r}]: a known component with a grid "
                                        f"that contains 0")

    def grid(self, component: str) -> tuple[float, ...]:
        return tuple(self.deltas.get(component, AXES[component].deltas))


@dataclass(frozen=True)
class SweepPoint:
    """One point of Figures 9-12: component, error (navigator units), strategy set."""

    component: str
    delta: float
    strategy_set: str

    @property
    def n(self) -> int:
        """The article's number of strategies n = i + j of the set (Table 2)."""
        return STRATEGY_SETS[self.strategy_set].strategy_count

    @property
    def run_id(self) -> str:
        """The dynamic run behind this point (``<set>_baseline`` for ``delta = 0``)."""
        return run_id(self.strategy_set, self.component, self.delta)


def run_id(strategy_set: str, component: str | None, delta: float) -> str:
    """File-name-safe id of a dynamic run, e.g. ``E_Vk_+0.2kn``; ``E_baseline`` without error."""
    if component is None or delta == 0.0:
        return f"{strategy_set}_baseline"
    unit = {"%": "pct"}.get(AXES[component].unit, AXES[component].unit)
    return f"{strategy_set}_{component}_{delta:+g}{unit}"


def sweep_points(config: SweepConfig) -> list[SweepPoint]:
    """Every (component, delta, set) of the sweep, in figure order."""
    return [SweepPoint(c, d, s) for c in config.components for s in config.sets
            for d in config.grid(c)]


# -- scenarios of the runs ---------------------------------------------------------------------
def sweep_base(scenario: Scenario, config: SweepConfig) -> Scenario:
    """The error-free scenario of the sweep: game control G, noise off unless asked, stop time."""
    if scenario.control is None:
        raise InvalidInputError("the sensitivity study needs a scenario with a [control] table")
    scenario = apply_overrides(scenario, algorithm="G")
    data = scenario.model_dump()
    if config.stop_time_s is not None:
        data["simulation"]["stop_time_s"] = float(config.stop_time_s)
    if not config.noise:
        data["sensors"] = {**(data.get("sensors") or {}), **dict.fromkeys(NOISE_SIGMA_KEYS, 0.0)}
    return scenario_from_dict(data, "sensitivity sweep")


def scenario_for_run(base: Scenario, strategy_set: str, component: str | None,
                     delta: float) -> Scenario:
    """``base`` with strategy set ``strategy_set`` and the error ``delta`` of ``component``.

    A sensor error is added to the bias the scenario already has; ``Ds`` scales the safe
    distance by ``1 + delta/100``; ``ts`` adds ``delta`` seconds to the decision period.
    """
    data = apply_overrides(base, strategy_set=strategy_set).model_dump()
    if component in SENSOR_BIAS_KEYS:
        sensors = dict(data.get("sensors") or {})
        key = SENSOR_BIAS_KEYS[component]
        sensors[key] = float(sensors.get(key) or 0.0) + float(delta)
        data["sensors"] = sensors
    elif component == "Ds":
        data["control"]["safe_distance_nm"] = erroneous_safe_distance(
            data["control"]["safe_distance_nm"], AXES["Ds"].si(delta))
    elif component == "ts":
        data["control"]["decision_period_s"] += float(delta)
    elif component is not None:
        raise InvalidInputError(f"unknown component {component!r}")
    return scenario_from_dict(data, f"sensitivity run {run_id(strategy_set, component, delta)}")


def code_fingerprint() -> str:
    """Hash of the code behind a sensitivity run (:func:`navgame.orchestration.studies.store.code_fingerprint`)."""
    return store.code_fingerprint(store.RUN_MODULES)


def scenario_fingerprint(base: Scenario) -> str:
    """Hash of the error-free scenario of the sweep (noise switch included) and the run format."""
    text = json.dumps({"format": RUN_FORMAT, "scenario": base.model_dump()}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def fingerprint(base: Scenario, code: str | None = None) -> str:
    """Hash of everything that determines a run besides its own error (the reuse key):
    :func:`scenario_fingerprint` and the code (:func:`code_fingerprint` unless given)."""
    text = f"{scenario_fingerprint(base)}:{code or code_fingerprint()}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# -- static sensitivity (client side, pure numerics) -----------------------------------------
def initial_situation(scenario: Scenario) -> TrackedSituation:
    """The true situation at t = 0 (SI): own ship at the origin, targets by range and bearing."""
    north, east = position_from_range_bearing(
        nm_to_m(np.array([t.distance_nm for t in scenario.targets])),
        np.radians([t.bearing_deg for t in scenario.targets]))
    return TrackedSituation(
        own_north=0.0, own_east=0.0, own_speed=knots_to_mps(scenario.own_ship.speed_kn),
        own_course=deg_to_rad(scenario.own_ship.course_deg), target_north=north,
        target_east=east, target_speed=knots_to_mps(np.array([t.speed_kn for t in scenario.targets])),
        target_course=np.radians([t.course_deg for t in scenario.targets]))


def static_results(base: Scenario, points: list[SweepPoint]) -> dict[SweepPoint, dict]:
    """Static eq. (10) of every point (both readings and their risks)."""
    situation = initial_situation(base)
    params = {s: controller_model_parameters(apply_overrides(base, strategy_set=s))
              for s in {p.strategy_set for p in points}}
    out = {}
    for point in points:
        error = StateError(point.component, AXES[point.component].si(point.delta))
        r = static_sensitivity(situation, params[point.strategy_set], error)
        out[point] = {"s_static": r.game_value, "s_static_true": r.true_risk,
                      "q_static": r.erroneous.game_value,
                      "q_static_error_free": r.error_free.game_value,
                      "r_true_static": r.erroneous.true_risk,
                      "r_true_static_error_free": r.error_free.true_risk}
    return out


# -- dynamic runs (one Dask task each) ----------------------------------------------------------
@dataclass(frozen=True)
class SensitivityRun:
    """One closed-loop run: its id, the scenario it runs, and the true D_s/T_s of its risk."""

    run_id: str
    strategy_set: str
    component: str | None
    delta: float
    scenario: dict
    true_safe_distance: float
    true_safe_time: float
    weights: tuple[float, float, float]


def run_specs(base: Scenario, config: SweepConfig) -> list[SensitivityRun]:
    """The distinct runs of the sweep: one baseline per set, one run per non-zero error."""
    control = base.control
    true = (nm_to_m(control.safe_distance_nm), minutes_to_s(control.safe_time_min),
            (control.weights.distance, control.weights.time, control.weights.range))
    specs = {}
    for point in sweep_points(config):
        component = None if point.delta == 0.0 else point.component
        rid = point.run_id
        if rid not in specs:
            scenario = scenario_for_run(base, point.strategy_set, component, point.delta)
            specs[rid] = SensitivityRun(rid, point.strategy_set, component, point.delta,
                                 scenario.model_dump(), *true)
    return list(specs.values())


def execute_run(spec: SensitivityRun, runs_dir: str, sweep_fingerprint: str, engine: str) -> dict:
    """Task body (runs on a Dask worker): simulate, measure the risk met, write the run file."""
    from ..runs.run import RunOptions, simulate
    scenario = scenario_from_dict(spec.scenario, f"sensitivity run {spec.run_id}")
    recording, wall = simulate(scenario, RunOptions(engine=engine, progress=False), label=spec.run_id)
    summary = summarise(scenario, spec.run_id, recording, engine, wall)
    record = {"format": RUN_FORMAT, "run_id": spec.run_id, "fingerprint": sweep_fingerprint,
              "strategy_set": spec.strategy_set, "component": spec.component,
              "delta": spec.delta, "complete": summary["complete"], "error": summary["error"],
              "max_true_risk": None, "max_risk_time_s": None, "max_risk_target": None}
    if recording.rows > 1:
        names = scenario.target_names()
        risk = max_true_risk(recording.times, recording.column("own.north"),
                             recording.column("own.east"),
                             np.column_stack([recording.column(f"{n}.north") for n in names]),
                             np.column_stack([recording.column(f"{n}.east") for n in names]),
                             spec.true_safe_distance, spec.true_safe_time, RiskWeights(*spec.weights))
        record.update(max_true_risk=risk.risk, max_risk_time_s=float(recording.times[risk.sample]),
                      max_risk_target=risk.target + 1)
    record.update({key: summary[key] for key in ("min_distance_nm", "final_deviation_nm",
                                                  "ds_violations", "decisions", "sim_time_s",
                                                  "wall_time_s", "engine")})
    by_target = summary["min_distance_by_target_nm"]
    record["closest_target"] = int(np.argmin(by_target)) + 1 if by_target else None
    record["time_at_fallback_s"] = _time_at_fallback(recording, scenario.simulation.step_s)
    record["worker"] = {"host": socket.gethostname(), "pid": os.getpid()}
    store.write_run_file(Path(runs_dir), record)
    return record


def _time_at_fallback(recording, step: float) -> dict[str, float]:
    """Seconds the controller's order came from fallback level 0, 1 and 2 (docs/architecture.md §4)."""
    column = f"{CONTROLLER}.fallback_level"
    if column not in recording.columns or recording.rows < 2:
        return {}
    levels = recording.column(column)[1:]
    return {str(level): float(np.count_nonzero(levels == level) * step) for level in (0, 1, 2)}


# -- the sweep -----------------------------------------------------------------------------------
@dataclass
class SweepResult:
    rows: list[dict]
    runs_total: int
    runs_reused: int
    runs_executed: int
    failures: dict[str, str]
    wall_time_s: float


def _open_sweep(out: Path, base: Scenario, config: SweepConfig, scenario_path: Path,
                report_only: bool) -> dict:
    """Check ``out`` against the sweep it may hold; return the sweep description (``sweep.json``).

    A new or matching sweep (same scenario fingerprint and code) goes on; a sweep of another
    scenario or configuration is refused; one made with other navgame code is refused unless
    ``report_only`` (its runs are then only read, never mixed with new ones).
    """
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {out}: exists and is not a directory")
    sweep_file = out / "sweep.json"
    try:
        previous = json.loads(sweep_file.read_text()) if sweep_file.exists() else None
    except (OSError, ValueError):
        previous = {}
    code = code_fingerprint()
    current = {"scenario": str(scenario_path), "fingerprint": fingerprint(base, code),
               "scenario_fingerprint": scenario_fingerprint(base), "code": code,
               "algorithm": "G", "noise": config.noise, "engine": config.engine,
               "sets": list(config.sets),
               "grids": {c: {"unit": AXES[c].unit, "deltas": list(config.grid(c))}
                         for c in config.components}}
    if previous is None:
        if report_only:
            raise InvalidInputError(f"--out {out}: holds no sensitivity sweep (sweep.json) to "
                                    "report on")
        return current
    if previous.get("scenario_fingerprint") != current["scenario_fingerprint"]:
        raise InvalidInputError(f"--out {out}: holds a sensitivity sweep of another scenario or "
                                f"configuration (sweep.json); choose another directory")
    if report_only:
        return {**current, "fingerprint": previous["fingerprint"], "code": previous.get("code")}
    if previous.get("fingerprint") != current["fingerprint"]:
        raise InvalidInputError(
            f"--out {out}: its runs were made with other navgame code (code fingerprint "
            f"{previous.get('code')}, now {code}); run the sweep into another directory, or "
            f"rebuild the report from its runs with --report-only")
    return current


def run_sensitivity(scenario_path: str | Path, out: str | Path, config: SweepConfig | None = None,
                    *, scheduler: str | None = None, workers: int = 2, progress: bool = True,
                    report_only: bool = False) -> SweepResult:
    """Run (or finish) the sensitivity sweep of ``scenario_path`` into ``out``; write the outputs.

    ``report_only`` runs nothing: the csv, figures and report are rebuilt from the run files.
    """
    start = time.perf_counter()
    config = config or SweepConfig()
    scenario_path = Path(scenario_path)
    base = sweep_base(load_scenario(scenario_path), config)
    specs = run_specs(base, config)
    points = sweep_points(config)
    out = Path(out)
    sweep = _open_sweep(out, base, config, scenario_path, report_only)
    runs_dir = out / "runs"
    if not report_only:   # the sweep's identity first: an interrupted sweep is resumed by it
        with store.sweep_dirs(runs_dir):
            atomic_write_text(out / "sweep.json", json.dumps(sweep, indent=2) + "\n")
    static = static_results(base, points)
    wanted = {spec.run_id for spec in specs}
    records = {rid: rec for rid, rec in store.read_runs(runs_dir, RUN_FORMAT, fingerprint=sweep["fingerprint"]).items()
               if rid in wanted}
    reused = len(records)
    pending = [spec for spec in specs if spec.run_id not in records]
    failures: dict[str, str] = {}
    if pending and report_only:
        failures.update({spec.run_id: "no run file (--report-only runs nothing)" for spec in pending})
    elif pending:
        tasks = [Task(f"navgame-sensitivity-{sweep['fingerprint']}-{spec.run_id}", execute_run,
                      (spec, str(runs_dir.resolve()), sweep["fingerprint"], config.engine))
                 for spec in pending]
        run_sweep_tasks(tasks, {task.key: spec.run_id for task, spec in zip(tasks, pending)},
                        runs_dir, scheduler=scheduler, workers=workers, retries=config.retries,
                        records=records, failures=failures, engine=config.engine,
                        progress=(len(specs), reused, progress, "sensitivity"))
    with store.writing_report(out, f"every one of the {len(records)} finished runs"):
        rows = assemble_rows(points, static, records)
        atomic_write_text(out / "sensitivity.csv", rows_csv(rows))
        wall = time.perf_counter() - start
        failures.update({rid: rec.get("error") or "incomplete" for rid, rec in records.items()
                         if not rec.get("complete")})
        invocations = _previous_invocations(out) + [{
            "executed": 0 if report_only else len(pending), "reused": reused,
            "workers": None if scheduler else workers, "scheduler": scheduler,
            "engine": config.engine, "report_only": report_only, "code": code_fingerprint(),
            "wall_time_s": round(wall, 2)}]
        for number, invocation in enumerate(invocations, start=1):
            invocation["number"] = number
        from ..reports.sensitivity import write_report
        write_report(out, rows, records, {"scenario": str(scenario_path), "title": base.title,
                                          "seed": base.simulation.seed, "noise": config.noise,
                                          "engine": config.engine, "stop_time_s": base.simulation.stop_time_s,
                                          "runs": len(specs), "invocations": invocations,
                                          "runs_code": sweep.get("code"),
                                          "safe_distance_nm": base.control.safe_distance_nm,
                                          "decision_period_s": base.control.decision_period_s})
        atomic_write_text(out / "sensitivity.json", json.dumps({
            "runs": len(specs), "points": len(rows), "failures": failures,
            "invocations": invocations}, indent=2) + "\n")
    return SweepResult(rows, len(specs), reused, 0 if report_only else len(pending), failures, wall)


def _previous_invocations(out: Path) -> list[dict]:
    """The invocation history kept in ``sensitivity.json`` (empty when there is none)."""
    try:
        history = json.loads((out / "sensitivity.json").read_text()).get("invocations", [])
    except (OSError, ValueError, AttributeError):
        return []
    return [h for h in history if isinstance(h, dict)] if isinstance(history, list) else []


def assemble_rows(points: list[SweepPoint], static: dict, records: dict[str, dict]) -> list[dict]:
    """One row per point: static and dynamic eq. (10) beside the risks they come from."""
    rows = []
    for point in points:
        run = records.get(point.run_id) or {}
        baseline = records.get(run_id(point.strategy_set, None, 0.0)) or {}
        ok = bool(run.get("complete")) and bool(baseline.get("complete"))
        r, r0 = run.get("max_true_risk"), baseline.get("max_true_risk")
        rows.append({"component": point.component, "delta": point.delta, "n": point.n,
                     **static[point],
                     "s_dynamic": sensitivity(r, r0) if ok and r is not None and r0 is not None
                     else math.nan,
                     "run_id": point.run_id, "delta_unit": AXES[point.component].unit,
                     "strategy_set": point.strategy_set, "r_dynamic": r,
                     "r_dynamic_error_free": r0, "min_distance_nm": run.get("min_distance_nm"),
                     "complete": ok})
    return rows


def _cell(value):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    return repr(float(value)) if isinstance(value, (float, np.floating)) else value


def rows_csv(rows: list[dict]) -> str:
    """``sensitivity.csv`` text (empty cells for values that could not be measured)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({key: _cell(row[key]) for key in CSV_COLUMNS})
    return buf.getvalue()


def read_rows(path: str | Path) -> list[dict]:
    """``sensitivity.csv`` back into rows (numbers as floats, NaN for empty cells)."""
    numeric = set(CSV_COLUMNS) - {"component", "run_id", "delta_unit", "strategy_set", "complete"}
    rows = []
    with open(path, encoding="utf-8", newline="") as handle:
        for raw in csv.DictReader(handle):
            row = {k: (float(v) if v != "" else math.nan) if k in numeric else v
                   for k, v in raw.items()}
            row["n"] = int(row["n"])
            row["complete"] = raw["complete"] == "True"
            rows.append(row)
    return rows
