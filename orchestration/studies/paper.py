"""``navgame experiment paper``: the article's §4.1 experiment.

Table 1 x strategy sets A-E x {NG, G} (G with both selection rules), each run a full
co-simulation (15 ShipDynamics, ArpaTracker, GameController) in its own folder, run in parallel
processes. Writes ``results.csv``, one figure per set like the article's Figures 4-8 (NG green,
G red), a figure of final deviation against the number of strategies, and ``REPRODUCTION.md``
that sets each of the article's claims beside what was measured.
"""
from __future__ import annotations

import csv
import io
import json
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from navgame.models.strategies import STRATEGY_SETS

from ..errors import InvalidInputError
from ..files import atomic_write_text
from ..scenario.model import load_scenario, packaged_scenario
from ..scenario.overrides import with_control_overrides

__all__ = ["ARTICLE_CONTROL", "RESULT_COLUMNS", "RULES", "VARIANT_NAMES", "VARIANTS", "paper_runs", "PaperRun",
           "run_paper_experiment"]

#: The decision rules compared: navgame's defaults, and the article read literally (the game
#: solution also when no strategy is acceptable against every target manoeuvre: fallback levels
#: 1 and 2; the decision horizon per strategy-target pair, as before navgame applied it per
#: target), selected by these [control] keys. docs/safe_game_control.md says why they differ.
RULES = ("navgame", "article")
ARTICLE_CONTROL = {"hedge": "game", "fallback": "game", "horizon_scope": "pair"}
#: (algorithm, selection, rule) of each run per strategy set
VARIANTS = (("NG", "min-deviation", "navgame"), ("G", "min-deviation", "navgame"),
            ("G", "min-risk", "navgame"), ("G", "min-deviation", "article"),
            ("G", "min-risk", "article"))
#: short names of the variants (``navgame seeds --variants``)
VARIANT_NAMES = {"NG": VARIANTS[0], "G": VARIANTS[1], "G-min-risk": VARIANTS[2],
                 "G-article": VARIANTS[3], "G-article-min-risk": VARIANTS[4]}
RESULT_COLUMNS = ("run", "strategy_set", "n_strategies", "algorithm", "selection", "rule", "complete",
                  "final_deviation_nm", "min_distance_nm", "ds_violations", "decisions",
                  "back_on_course", "all_targets_clear", "sim_time_s", "wall_time_s")


@dataclass(frozen=True)
class PaperRun:
    """One run of the experiment: a strategy set under one algorithm, selection rule and rule set."""

    strategy_set: str
    algorithm: str
    selection: str
    rule: str = "navgame"

    @property
    def name(self) -> str:
        suffix = "" if self.rule == "navgame" else f"_{self.rule}"
        return f"{self.strategy_set}_{self.algorithm}_{self.selection}{suffix}"


def paper_runs(variants=VARIANTS, sets=tuple(STRATEGY_SETS)) -> list[PaperRun]:
    """Every (strategy set, variant) run of the experiment."""
    return [PaperRun(s, *variant) for s in sets for variant in variants]


def _run_one(scenario_path: str, spec: PaperRun, out: str, engine: str, fmu_dir: str | None,
             capacity: int, control_overrides: dict) -> dict:
    """Worker: one co-simulation into ``out`` (runs in a separate process)."""
    from ..runs.run import RunOptions, run_scenario
    from ..scenario.overrides import apply_overrides
    scenario = with_control_overrides(load_scenario(scenario_path), control_overrides)
    if spec.rule == "article":
        scenario = with_control_overrides(scenario, ARTICLE_CONTROL, "the article's rule")
    scenario = apply_overrides(scenario, algorithm=spec.algorithm,
                               strategy_set=spec.strategy_set, selection=spec.selection)
    options = RunOptions(engine=engine, capacity=capacity, fmu_dir=fmu_dir, progress=False)
    summary, _ = run_scenario(scenario, Path(scenario_path).stem, out, options, overwrite=True)
    return summary


def run_paper_experiment(out: str | Path, *, scenario_path: str | Path | None = None,
                         workers: int = 2, engine: str = "fmu", fmu_dir: str | None = None,
                         capacity: int = 20, progress: bool = True, specs: list[PaperRun] | None = None,
                         control_overrides: dict | None = None) -> list[dict]:
    """Run every variant into ``out/runs/<name>`` and write the tables, figures and report."""
    from ..cosim.fmu_cache import ensure_fmus
    from ..files import prepare_output_dir
    scenario_path = Path(scenario_path or packaged_scenario("lisowski2023_table1.toml"))
    control_overrides = control_overrides or {}
    scenario = with_control_overrides(load_scenario(scenario_path), control_overrides)
    if scenario.control is None:
        raise InvalidInputError(f"{scenario_path}: the paper experiment needs a [control] table")
    out = Path(out)
    if (out / "results.csv").exists():
        raise InvalidInputError(f"--out {out}: already holds an experiment (results.csv); "
                                "choose another directory")
    prepare_output_dir(out)
    if engine == "fmu":
        fmu_dir = str(Path(next(iter(ensure_fmus(capacity, fmu_dir).values()))).parent)
    specs = specs or paper_runs()
    runs_dir = out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    rows: list[dict] = []
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(specs), unit="run", desc="paper experiment")
    context = multiprocessing.get_context("spawn")  # no FMU state inherited by a fork
    with ProcessPoolExecutor(max_workers=max(1, workers), mp_context=context) as pool:
        futures = {pool.submit(_run_one, str(scenario_path), spec, str(runs_dir / spec.name),
                               engine, fmu_dir, capacity, control_overrides): spec for spec in specs}
        for future in as_completed(futures):
            spec = futures[future]
            summary = future.result()
            rows.append(_row(spec, summary))
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    wall = time.perf_counter() - start
    rows.sort(key=lambda r: (r["strategy_set"], r["algorithm"] != "NG", RULES.index(r["rule"]),
                             r["selection"]))
    atomic_write_text(out / "results.csv", _csv(rows))
    from ..reports.paper import write_figures, write_reproduction
    write_figures(out, scenario, rows, runs_dir)
    write_reproduction(out, scenario_path, scenario, rows, wall, workers, control_overrides)
    atomic_write_text(out / "experiment.json", json.dumps(
        {"scenario": str(scenario_path), "runs": len(rows), "workers": workers, "engine": engine,
         "control_overrides": control_overrides, "wall_time_s": round(wall, 2)}, indent=2) + "\n")
    return rows


def _row(spec: PaperRun, summary: dict) -> dict:
    return {"run": spec.name, "strategy_set": spec.strategy_set,
            "n_strategies": STRATEGY_SETS[spec.strategy_set].strategy_count, "algorithm": spec.algorithm,
            "selection": spec.selection, "rule": spec.rule, "complete": summary["complete"],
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
