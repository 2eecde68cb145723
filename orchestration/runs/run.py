"""One scenario end to end: system, engine, master, then the result files and the figure.

:func:`simulate` runs a scenario and returns its :class:`~navgame.orchestration.cosim.recording.Recording`;
:func:`run_scenario` also writes ``timeseries.csv`` and ``summary.json`` (atomically) and
``trajectory.png`` into a result directory.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from navgame.fmus.builder import DEFAULT_MAX_TARGETS

from ..cosim.fmu_cache import ensure_fmus
from ..cosim.recording import Recording
from ..files import prepare_output_dir
from ..scenario.model import Scenario
from ..scenario.wiring import system_from_scenario
from .decisions import decisions_csv
from .engine import FMU_ENGINES, run_system
from .parameters import set_start_values
from .results import summarise, write_results
from .signals import stop_on_signals

__all__ = ["RunOptions", "run_scenario", "simulate"]


@dataclass(frozen=True)
class RunOptions:
    """How a scenario is run: engine, FMU capacity and files, progress bar, figure, ``--set``."""

    engine: str = "fmu"
    capacity: int = DEFAULT_MAX_TARGETS
    fmu_dir: str | None = None
    progress: bool = True
    figure: bool = True
    #: ``COMPONENT.VARIABLE=VALUE`` texts of ``navgame run --set``
    #: (:func:`~navgame.orchestration.runs.parameters.set_start_values`)
    set_values: tuple[str, ...] = ()


def _progress_bar(total: int, enabled: bool, label: str):
    if not enabled:
        return None, lambda: None
    from tqdm import tqdm
    bar = tqdm(total=total, unit="step", desc=label, leave=False, mininterval=0.5)
    state = {"done": 0}

    def update(done):
        bar.update(done - state["done"])
        state["done"] = done
    return update, bar.close


def simulate(scenario: Scenario, options: RunOptions, label: str = "run", should_stop=None) -> tuple[Recording, float]:
    """Run the co-simulation of ``scenario`` and return the recording and the wall time."""
    system = set_start_values(system_from_scenario(scenario, capacity=options.capacity),
                              options.set_values, options.capacity)
    fmu_paths = ensure_fmus(options.capacity, options.fmu_dir) if options.engine in FMU_ENGINES else None
    progress, close = _progress_bar(system.n_steps, options.progress, label)
    start = time.perf_counter()
    try:
        recording = run_system(system, options.engine, fmu_paths, options.capacity,
                               progress=progress, should_stop=should_stop)
    finally:
        close()
    return recording, time.perf_counter() - start


def run_scenario(scenario: Scenario, scenario_name: str, out: str | Path, options: RunOptions,
                 overwrite: bool = False) -> tuple[dict, Recording]:
    """Simulate, then write ``timeseries.csv``, ``decisions.csv`` (with a controller),
    ``summary.json`` and ``trajectory.png`` to ``out``."""
    out = prepare_output_dir(out, overwrite)
    with stop_on_signals() as flag:
        recording, wall = simulate(scenario, options, label=scenario_name, should_stop=flag)
    summary = summarise(scenario, scenario_name, recording, options.engine, wall)
    write_results(out, recording, summary, decisions_csv(scenario, recording))
    if options.figure and recording.rows > 1:
        from ..reports.figures import trajectory_figure  # matplotlib only when a figure is drawn
        try:
            trajectory_figure(out / "trajectory.png", recording, scenario.target_names(), scenario.title,
                              summary["safe_distance_nm"],
                              scenario.control.algorithm if scenario.control else None)
        except Exception as exc:  # e.g. positions so far apart (--set) that matplotlib gives up
            # the results are written and whole; a figure that cannot be drawn is not a failure
            (out / ".trajectory.tmp.png").unlink(missing_ok=True)
            recording.extra["figure_error"] = f"{type(exc).__name__}: {exc}"
    return summary, recording
