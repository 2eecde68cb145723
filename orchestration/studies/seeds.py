"""``navgame seeds``: a controlled scenario (Table 1 by default) over many seeds, with the spread.

Every strategy set × variant of the paper experiment (:data:`navgame.orchestration.studies.paper.VARIANTS`:
NG, G with both selection rules under navgame's decision rule, and G under the article's rule
read literally) runs once per seed, with the ARPA's random errors on, so a safety statement is
made over seeds and not from one realisation of the sensor noise. Each run is one Dask task
(:mod:`.dask_sweep`) writing its own record ``DIR/runs/<run_id>.json`` (:mod:`.store`); a
restart on the same ``DIR`` reuses every record whose fingerprint (the run's scenario, the engine
and the code) still matches. The report (:mod:`navgame.orchestration.reports.seeds`) gives, per
set and variant, how many runs completed and violated D_s, and the smallest, median and largest
minimum distance and final deviation over the seeds.
"""
from __future__ import annotations

import json
import os
import socket
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from navgame.models.strategies import NAMED_SETS, STRATEGY_SETS

from ..errors import InvalidInputError
from ..files import atomic_write_text
from ..runs.results import summarise
from ..scenario.model import SEED_LIMIT, load_scenario, packaged_scenario, scenario_from_dict
from ..scenario.overrides import apply_overrides, with_control_overrides
from . import store
from .dask_sweep import DEFAULT_RETRIES, Task, run_sweep_tasks
from .paper import ARTICLE_CONTROL, VARIANTS

__all__ = ["ENGINES", "RUN_FORMAT", "RUN_MODULES", "SeedRun", "SeedsConfig", "SeedsResult",
           "execute_run", "parse_seeds", "run_seeds", "seed_runs"]

RUN_FORMAT = "navgame-seeds-run-1"
RUN_MODULES = store.RUN_MODULES + ("navgame.orchestration.studies.seeds",)
ENGINES = ("inprocess", "fmu")
#: summary.json keys kept in a run record
SUMMARY_KEYS = ("complete", "error", "min_distance_nm", "min_distance_by_target_nm", "ds_violations",
                "final_deviation_nm", "decisions", "sim_time_s", "wall_time_s", "engine",
                "all_targets_clear", "back_on_course", "safe_distance_nm", "targets")


def parse_seeds(text: str) -> tuple[int, ...]:
    """``"1-20"``, ``"1,2,5"`` or ``"1-3,7"`` -> the seeds, in order, each in [0, 2^31)."""
    seeds = []
    try:
        for part in (p.strip() for p in text.split(",") if p.strip()):
            lo, sep, hi = part.partition("-")
            seeds += list(range(int(lo), int(hi) + 1)) if sep else [int(part)]
    except ValueError:
        raise InvalidInputError(f"--seeds {text!r}: give whole numbers and ranges, e.g. 1-20 or 1,2,5") from None
    if not seeds or len(set(seeds)) != len(seeds) or not all(0 <= s < SEED_LIMIT for s in seeds):
        raise InvalidInputError(f"--seeds {text!r}: distinct seeds in [0, 2^31), at least one")
    return tuple(seeds)


@dataclass(frozen=True)
class SeedsConfig:
    """What is run: strategy sets × variants × seeds, on which engine."""

    seeds: tuple[int, ...] = tuple(range(1, 21))
    sets: tuple[str, ...] = tuple(STRATEGY_SETS)
    variants: tuple[tuple[str, str, str], ...] = VARIANTS
    engine: str = "inprocess"
    retries: int = DEFAULT_RETRIES
    control_overrides: dict = field(default_factory=dict)

    def __post_init__(self):
        bad = [s for s in self.sets if s not in NAMED_SETS]
        if bad or not self.sets or len(set(self.sets)) != len(self.sets):
            raise InvalidInputError(f"--sets {''.join(self.sets)!r}: give distinct letters of "
                                    f"{''.join(STRATEGY_SETS)}, or colregs")
        if self.engine not in ENGINES:
            raise InvalidInputError(f"--engine {self.engine!r}: choose one of {', '.join(ENGINES)}")
        if self.retries < 0:
            raise InvalidInputError(f"--retries {self.retries}: must be >= 0")


@dataclass(frozen=True)
class SeedRun:
    """One run: a strategy set under one variant (algorithm, selection, rule) and one seed."""

    run_id: str
    strategy_set: str
    algorithm: str
    selection: str
    rule: str
    seed: int
    scenario: dict = field(hash=False, compare=False)


def seed_runs(scenario_path: Path, config: SeedsConfig) -> list[SeedRun]:
    """Every run of the sweep, its scenario validated before anything runs."""
    base = with_control_overrides(load_scenario(scenario_path), config.control_overrides)
    if base.control is None:
        raise InvalidInputError(f"{scenario_path}: the seed sweep needs a scenario with a [control] table")
    runs = []
    for strategy_set in config.sets:
        for algorithm, selection, rule in config.variants:
            variant = base if rule == "navgame" else with_control_overrides(base, ARTICLE_CONTROL,
                                                                             "the article's rule")
            for seed in config.seeds:
                scenario = apply_overrides(variant, algorithm=algorithm, strategy_set=strategy_set,
                                           selection=selection, seed=seed)
                suffix = "" if rule == "navgame" else f"_{rule}"
                runs.append(SeedRun(f"{strategy_set}_{algorithm}_{selection}{suffix}_s{seed}",
                                    strategy_set, algorithm, selection, rule, seed,
                                    scenario.model_dump(mode="json")))
    return runs


def run_fingerprint(run: SeedRun, engine: str, code: str) -> str:
    """Hash of what determines one run's record: its scenario, the engine and the code."""
    return store.run_fingerprint(RUN_FORMAT, run.scenario, engine, code)


def execute_run(run: SeedRun, runs_dir: str, fingerprint: str, engine: str, code: str) -> dict:
    """Task body (on a Dask worker): simulate, summarise, write the run record."""
    from ..runs.run import RunOptions, simulate
    scenario = scenario_from_dict(run.scenario, f"seed run {run.run_id}")
    recording, wall = simulate(scenario, RunOptions(engine=engine, progress=False), label=run.run_id)
    summary = summarise(scenario, run.run_id, recording, engine, wall)
    record = {"format": RUN_FORMAT, "run_id": run.run_id, "fingerprint": fingerprint, "code": code,
              "strategy_set": run.strategy_set, "algorithm": run.algorithm,
              "selection": run.selection, "rule": run.rule, "seed": run.seed,
              "n_strategies": NAMED_SETS[run.strategy_set].strategy_count,
              **{key: summary[key] for key in SUMMARY_KEYS if key in summary},
              "worker": {"host": socket.gethostname(), "pid": os.getpid()}}
    store.write_run_file(Path(runs_dir), record)
    return record


#: What :func:`run_seeds` returns.
SeedsResult = store.SweepResult


def run_seeds(out: str | Path, config: SeedsConfig | None = None, *, scenario_path=None,
              scheduler: str | None = None, workers: int = 2, progress: bool = True) -> SeedsResult:
    """Run (or finish) the seed sweep into ``out`` and write ``SEEDS.md``, ``seeds.csv``."""
    start = time.perf_counter()
    config = config or SeedsConfig()
    scenario_path = Path(scenario_path or packaged_scenario("lisowski2023_table1.toml"))
    runs = seed_runs(scenario_path, config)
    out = Path(out)
    store.open_sweep_dir(out, "seeds.json", "seed sweep", RUN_FORMAT)
    code = store.code_fingerprint(RUN_MODULES)
    expected = {r.run_id: run_fingerprint(r, config.engine, code) for r in runs}
    runs_dir = out / "runs"
    records = store.read_runs(runs_dir, RUN_FORMAT, expected, fingerprint=expected)
    reused = len(records)
    pending = [r for r in runs if r.run_id not in records]
    failures: dict[str, str] = {}
    tasks = [Task(f"navgame-seeds-{expected[r.run_id]}-{r.run_id}", execute_run,
                  (r, str(runs_dir.resolve()), expected[r.run_id], config.engine, code))
             for r in pending]
    with store.sweep_dirs(runs_dir):
        run_sweep_tasks(tasks, {t.key: r.run_id for t, r in zip(tasks, pending)}, runs_dir,
                        scheduler=scheduler, workers=workers, retries=config.retries, records=records,
                        failures=failures, engine=config.engine,
                        progress=(len(runs), reused, progress, "seeds"))
    failures.update({rid: rec.get("error") or "incomplete" for rid, rec in records.items()
                     if not rec.get("complete")})
    ordered = [records[r.run_id] for r in runs if r.run_id in records]
    wall = time.perf_counter() - start
    meta = {"scenario": str(scenario_path), "runs": len(runs), "executed": len(pending),
            "reused": reused, "failures": failures, "workers": None if scheduler else workers,
            "scheduler": scheduler, "code": code, "wall_time_s": round(wall, 2),
            "config": {**asdict(config), "variants": [list(v) for v in config.variants]}}
    from ..reports.seeds import write_report
    with store.writing_report(out, f"every one of the {len(ordered)} finished runs"):
        write_report(out, ordered, meta)
        atomic_write_text(out / "seeds.json", json.dumps(meta, indent=2) + "\n")
    return SeedsResult(ordered, len(runs), reused, len(pending), failures, wall)
