"""``navgame experiment paper``: the article's §4.1 experiment, over seeds.

Table 1 x strategy sets A-E x {NG, G} (G with both selection rules and both decision rules) x
seeds (each seed one realisation of the ARPA noise), each run a full co-simulation
(15 ShipDynamics, ArpaTracker, GameController) in its own folder, run in parallel processes.
The headline variants (NG, navgame's default G, and the article's reading, ``min-risk`` among
the acceptable strategies under the article's rule) are run again at the other value of each
free choice a verdict may hang on (:func:`alternative_choices`: the decision horizon and the
safe-distance margin). Writes ``results.csv`` (one row per run, with its seed and choice), one
figure per set like the article's Figures 4-8 (NG green, G red; the median run drawn, the other
seeds faint), a figure of final deviation against the number of strategies with the spread,
and ``REPRODUCTION.md`` with the spread tables and the verdicts
(:mod:`navgame.orchestration.reports.paper_verdicts`).

Resuming: each finished run leaves a record ``runs/<name>.json`` (:mod:`.store`, with the
fingerprint of its scenario, settings and code), and ``experiment.json`` names the experiment's
settings from the start. The same command on the same ``--out`` reuses every valid record and
runs only the rest; an experiment with other settings is refused. A signal
(:mod:`navgame.orchestration.signals`) stops the workers' runs cleanly, keeps every finished
run and says how to resume.
"""
from __future__ import annotations

import csv
import io
import json
import multiprocessing
import os
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from navgame.models.strategies import STRATEGY_SETS

from ..errors import InvalidInputError
from ..files import atomic_write_text
from ..scenario.model import load_scenario, packaged_scenario
from ..scenario.overrides import with_control_overrides
from ..signals import POLICY, Interrupted
from . import store

__all__ = ["ARTICLE_CONTROL", "DEFAULT_SEEDS", "HEADLINE_VARIANTS", "PAPER_RUN_FORMAT", "RESULT_COLUMNS",
           "RULES", "VARIANT_NAMES", "VARIANTS", "alternative_choices", "paper_runs", "PaperRun",
           "run_paper_experiment"]

#: The decision rules compared: navgame's defaults, and the article read literally (the game
#: solution also when no strategy is acceptable against every target manoeuvre: fallback levels
#: 1 and 2; the decision horizon per strategy-target pair, as before navgame applied it per
#: target; no target played as a pursuer, no hysteresis), selected by these [control] keys.
#: docs/safe_game_control.md says why they differ.
RULES = ("navgame", "article")
ARTICLE_CONTROL = {"hedge": "game", "fallback": "game", "horizon_scope": "pair",
                   "closing_confirmations": 0, "hysteresis_nm": 0.0}
#: (algorithm, selection, rule) of each run per strategy set
VARIANTS = (("NG", "min-deviation", "navgame"), ("G", "min-deviation", "navgame"),
            ("G", "min-risk", "navgame"), ("G", "min-deviation", "article"),
            ("G", "min-risk", "article"))
#: short names of the variants (``navgame seeds --variants``)
VARIANT_NAMES = {"NG": VARIANTS[0], "G": VARIANTS[1], "G-min-risk": VARIANTS[2],
                 "G-article": VARIANTS[3], "G-article-min-risk": VARIANTS[4]}
#: The variants whose verdicts are also measured at the other value of each free choice: NG,
#: navgame's default G, and the article's reading (min-risk among the acceptable strategies,
#: the article's rule read literally when none is acceptable).
HEADLINE_VARIANTS = (VARIANTS[0], VARIANTS[1], VARIANTS[4])
#: Seeds of ``navgame experiment paper`` (and ``make paper``): five realisations of the ARPA
#: noise show the spread of every verdict and, with the reruns of the free choices, take
#: 275 runs, about 15 minutes on two workers here.
DEFAULT_SEEDS = (1, 2, 3, 4, 5)
#: Short names of the free choices in run names.
CHOICE_TAGS = {"decision_horizon_min": "h", "safe_distance_margin_nm": "m"}
#: Format of a paper run's record (``runs/<name>.json``).
PAPER_RUN_FORMAT = "navgame-paper-run-2"
#: What a paper run's result depends on besides models/ and fmus/ (import names).
PAPER_RUN_MODULES = store.RUN_MODULES + ("navgame.orchestration.studies.paper",)
RESULT_COLUMNS = ("run", "strategy_set", "n_strategies", "algorithm", "selection", "rule", "seed",
                  "choice", "complete",
                  "final_deviation_nm", "min_distance_nm", "ds_violations", "decisions",
                  "back_on_course", "all_targets_clear", "sim_time_s", "wall_time_s")


def alternative_choices(control) -> tuple[tuple[str, float], ...]:
    """The free choices a verdict may hang on, each at its other value: ``(key, value)``.

    The decision horizon (20 min, the library and benchmark default, against the Table 1
    scenario's 30; 30 when the scenario itself uses 20) and the margin on D_s for predicted
    CPAs (none against the scenario's 0.05 nm; 0.05 nm when the scenario has none): both are
    navgame's choices, not the article's (docs/architecture.md, table of decisions 1 and 2)."""
    horizon = 30.0 if control.decision_horizon_min == 20 else 20.0
    margin = 0.05 if control.safe_distance_margin_nm == 0 else 0.0
    return (("decision_horizon_min", horizon), ("safe_distance_margin_nm", margin))


def choice_label(choice: tuple) -> str:
    """``"decision_horizon_min=20"`` for a choice, ``""`` for the scenario's own settings."""
    return ",".join(f"{key}={value:g}" for key, value in choice)


@dataclass(frozen=True)
class PaperRun:
    """One run of the experiment: a strategy set under one algorithm, selection rule and rule
    set, one seed, and the scenario's settings or one free choice changed (``choice``)."""

    strategy_set: str
    algorithm: str
    selection: str
    rule: str = "navgame"
    seed: int = 1
    choice: tuple = ()

    @property
    def name(self) -> str:
        suffix = "" if self.rule == "navgame" else f"_{self.rule}"
        suffix += "".join(f"_{CHOICE_TAGS.get(key, key)}{value:g}" for key, value in self.choice)
        return f"{self.strategy_set}_{self.algorithm}_{self.selection}{suffix}_s{self.seed}"


def paper_runs(variants=VARIANTS, sets=tuple(STRATEGY_SETS), seeds=(1,), choices=(),
               choice_variants=HEADLINE_VARIANTS) -> list[PaperRun]:
    """Every (strategy set, variant, seed) run of the experiment, then each of ``choices``
    (``(key, value)`` pairs, :func:`alternative_choices`) for ``choice_variants``."""
    runs = [PaperRun(s, *variant, seed=seed) for s in sets for variant in variants for seed in seeds]
    runs += [PaperRun(s, *variant, seed=seed, choice=(choice,)) for choice in choices
             for s in sets for variant in choice_variants for seed in seeds]
    return runs


def _run_one(scenario_path: str, spec: PaperRun, out: str, engine: str, fmu_dir: str | None,
             capacity: int, control_overrides: dict) -> tuple[dict, bool]:
    """Worker: one co-simulation into ``out`` (runs in a separate process). Returns the summary
    and whether the run is whole (not stopped by a signal, figure drawn): only a whole run is
    kept for a resumed experiment."""
    from ..runs.run import RunOptions, run_scenario
    from ..scenario.overrides import apply_overrides
    scenario = with_control_overrides(load_scenario(scenario_path), control_overrides)
    if spec.rule == "article":
        scenario = with_control_overrides(scenario, ARTICLE_CONTROL, "the article's rule")
    scenario = with_control_overrides(scenario, dict(spec.choice), f"the free choice {choice_label(spec.choice)}")
    scenario = apply_overrides(scenario, algorithm=spec.algorithm, strategy_set=spec.strategy_set,
                               selection=spec.selection, seed=spec.seed)
    options = RunOptions(engine=engine, capacity=capacity, fmu_dir=fmu_dir, progress=False)
    summary, recording = run_scenario(scenario, Path(scenario_path).stem, out, options, overwrite=True)
    whole = not recording.interrupted_by and not recording.extra.get("skipped")
    return summary, whole


def _worker_start(stop: "multiprocessing.synchronize.Event", signal_number) -> None:
    """Pool initializer: the signal policy in the worker, and a watcher that delivers the
    parent's signal to this process when the parent is stopped (a SIGTERM sent to the parent
    alone reaches its workers this way; a terminal's SIGINT reaches every process anyway)."""
    POLICY.enter("worker", "defer")

    def watch():
        stop.wait()
        os.kill(os.getpid(), signal_number.value)
    threading.Thread(target=watch, name="navgame-stop-watcher", daemon=True).start()


def _identity(scenario, control_overrides: dict, engine: str, capacity: int, specs) -> dict:
    """What makes two invocations the same experiment (a rerun with it resumes)."""
    return {"scenario": scenario.model_dump(mode="json"), "control_overrides": control_overrides,
            "engine": engine, "capacity": capacity, "runs": [spec.name for spec in specs]}


def _open_experiment_dir(out: Path, identity: dict) -> None:
    """Check that ``out`` is new, empty, or this experiment (finished or interrupted)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {out}: exists and is not a directory")
    if not out.is_dir() or not any(out.iterdir()):
        return
    try:
        earlier = json.loads((out / "experiment.json").read_text(encoding="utf-8")).get("identity")
    except (OSError, ValueError, AttributeError):
        earlier = None
    if earlier != identity:
        what = "an experiment with other settings" if (out / "experiment.json").exists() or \
            (out / "results.csv").exists() else "something other than a navgame paper experiment"
        raise InvalidInputError(f"--out {out}: already holds {what}; choose another directory "
                                f"(the same command on it resumes the same experiment)")


def run_paper_experiment(out: str | Path, *, scenario_path: str | Path | None = None,
                         workers: int = 2, engine: str = "fmu", fmu_dir: str | None = None,
                         capacity: int = 20, progress: bool = True, specs: list[PaperRun] | None = None,
                         control_overrides: dict | None = None, seeds: tuple[int, ...] | None = None,
                         free_choices: bool = True) -> list[dict]:
    """Run every variant into ``out/runs/<name>`` and write the tables, figures and report;
    finished runs of the same experiment already in ``out`` are reused (module docstring).

    ``seeds``: default the scenario's own seed; ``free_choices``: also run the headline
    variants at the other value of each choice of :func:`alternative_choices`. ``specs``, when
    given, replaces both."""
    from ..cosim.fmu_cache import ensure_fmus
    from ..files import prepare_output_dir
    scenario_path = Path(scenario_path or packaged_scenario("lisowski2023_table1.toml"))
    control_overrides = control_overrides or {}
    scenario = with_control_overrides(load_scenario(scenario_path), control_overrides)
    if scenario.control is None:
        raise InvalidInputError(f"{scenario_path}: the paper experiment needs a [control] table")
    out = Path(out)
    seeds = tuple(seeds or (scenario.simulation.seed,))
    specs = specs or paper_runs(seeds=seeds, choices=alternative_choices(scenario.control) if free_choices else ())
    identity = _identity(scenario, control_overrides, engine, capacity, specs)
    _open_experiment_dir(out, identity)
    prepare_output_dir(out, produced=())          # writable, before anything runs
    if engine == "fmu":
        fmu_dir = str(Path(next(iter(ensure_fmus(capacity, fmu_dir).values()))).parent)
    runs_dir = out / "runs"
    code = store.code_fingerprint(PAPER_RUN_MODULES)
    expected = {spec.name: store.run_fingerprint(PAPER_RUN_FORMAT, {"identity": identity, "run": spec.name},
                                                 engine, code) for spec in specs}
    records = store.read_runs(runs_dir, PAPER_RUN_FORMAT, expected, fingerprint=expected)
    rows = [_row(spec, records[spec.name]["summary"]) for spec in specs if spec.name in records]
    pending = [spec for spec in specs if spec.name not in records]
    start = time.perf_counter()
    with store.sweep_dirs(runs_dir):
        if not (out / "experiment.json").exists():
            atomic_write_text(out / "experiment.json", json.dumps({"identity": identity}, indent=2) + "\n")
        rows += _run_pending(pending, runs_dir, expected, scenario_path, engine, fmu_dir, capacity,
                             control_overrides, workers, progress, total=len(specs))
    wall = time.perf_counter() - start
    rows.sort(key=lambda r: (r["choice"], r["strategy_set"], r["algorithm"] != "NG", RULES.index(r["rule"]),
                             r["selection"], r["seed"]))
    from ..reports.paper import write_figures, write_reproduction
    with store.writing_report(out, f"every one of the {len(rows)} runs"):
        atomic_write_text(out / "results.csv", _csv(rows))
        write_figures(out, scenario, rows, runs_dir)
        write_reproduction(out, scenario_path, scenario, rows, wall, workers, control_overrides)
        atomic_write_text(out / "experiment.json", json.dumps(
            {"identity": identity, "scenario": str(scenario_path), "runs": len(rows),
             "executed": len(pending), "reused": len(specs) - len(pending), "workers": workers,
             "engine": engine, "control_overrides": control_overrides,
             "wall_time_s": round(wall, 2)}, indent=2) + "\n")
    return rows


def _run_pending(pending: list[PaperRun], runs_dir: Path, expected: dict, scenario_path: Path,
                 engine: str, fmu_dir: str | None, capacity: int, control_overrides: dict,
                 workers: int, progress: bool, total: int) -> list[dict]:
    """Run ``pending`` in a pool of spawned processes; each whole run's record is written as it
    finishes. On a signal the workers' runs are stopped, and
    :class:`~navgame.orchestration.signals.Interrupted` says how many runs are kept."""
    rows: list[dict] = []
    if not pending:
        return rows
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=total, initial=total - len(pending), unit="run", desc="paper experiment")
    context = multiprocessing.get_context("spawn")  # no FMU state inherited by a fork
    stop, signal_number = context.Event(), context.Value("i", 0)
    pool = ProcessPoolExecutor(max_workers=max(1, workers), mp_context=context,
                               initializer=_worker_start, initargs=(stop, signal_number))
    try:
        with POLICY.phase("the paper experiment's runs", "abort"):
            futures = {pool.submit(_run_one, str(scenario_path), spec, str(runs_dir / spec.name),
                                   engine, fmu_dir, capacity, control_overrides): spec for spec in pending}
            for future in as_completed(futures):
                spec = futures[future]
                summary, whole = future.result()
                if whole:
                    store.write_run_file(runs_dir, {"format": PAPER_RUN_FORMAT, "run_id": spec.name,
                                                    "fingerprint": expected[spec.name], "summary": summary})
                rows.append(_row(spec, summary))
                if bar is not None:
                    bar.update(1)
    except Interrupted as exc:
        with POLICY.phase("stopping the workers", "defer"):
            signal_number.value = int(signal.Signals[exc.signal_name])
            stop.set()
            pool.shutdown(wait=True, cancel_futures=True)
        kept = len(store.read_runs(runs_dir, PAPER_RUN_FORMAT, expected, fingerprint=expected))
        raise exc.with_detail(f"{kept} of {total} runs finished and are kept in {runs_dir}; "
                              f"run the same command again to resume") from None
    finally:
        pool.shutdown(wait=True)
        if bar is not None:
            bar.close()
    return rows


def _row(spec: PaperRun, summary: dict) -> dict:
    return {"run": spec.name, "strategy_set": spec.strategy_set,
            "n_strategies": STRATEGY_SETS[spec.strategy_set].strategy_count, "algorithm": spec.algorithm,
            "selection": spec.selection, "rule": spec.rule, "seed": spec.seed,
            "choice": choice_label(spec.choice), "complete": summary["complete"],
            "final_deviation_nm": summary["final_deviation_nm"],
            "min_distance_nm": summary["min_distance_nm"], "ds_violations": summary["ds_violations"],
            "decisions": summary["decisions"], "sim_time_s": summary["sim_time_s"],
            "back_on_course": summary.get("back_on_course"),
            "all_targets_clear": summary.get("all_targets_clear"),
            "wall_time_s": summary["wall_time_s"]}


def _csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=RESULT_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()
