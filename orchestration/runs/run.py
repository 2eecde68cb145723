"""One scenario end to end: system, engine, master, then the result files and the figure.

:func:`simulate` runs a scenario and returns its :class:`~navgame.orchestration.cosim.recording.Recording`;
:func:`run_scenario` also writes ``timeseries.csv`` and ``summary.json`` (staged and committed
together) and ``trajectory.png`` into a result directory.

Signals (:mod:`navgame.orchestration.signals`): before the components are loaded a signal stops
the run with nothing written (:class:`~navgame.orchestration.signals.Interrupted`); while they
load and during the simulation it ends the master loop cleanly (a stop before the first step is
still a start-up stop: nothing written); once the simulation is over the results are written
whole and the figure is skipped (``recording.extra["signal"]``, ``["skipped"]``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from navgame.fmus.builder import DEFAULT_MAX_TARGETS

from ..cosim.fmu_cache import ensure_fmus
from ..cosim.recording import Recording
from ..errors import InvalidInputError
from ..files import prepare_output_dir
from ..scenario.model import Scenario
from ..scenario.wiring import system_from_scenario
from .decisions import decisions_csv
from .engine import FMU_ENGINES, run_system
from .parameters import set_start_values
from .results import summarise, write_results
from ..signals import POLICY, Interrupted

__all__ = ["RunOptions", "run_scenario", "simulate"]


@dataclass(frozen=True)
class RunOptions:
    """How a scenario is run: engine, FMU capacity and files, progress bar, figure, ``--set``."""

    engine: str = "fmu"
    capacity: int = DEFAULT_MAX_TARGETS
    fmu_dir: str | None = None
    #: FMI version of the FMUs the fmu engine runs (2 or 3; FMI 3.0 on the fmu engine only)
    fmi_version: int = 2
    progress: bool = True
    figure: bool = True
    #: ``COMPONENT.VARIABLE=VALUE`` texts of ``navgame run --set``
    #: (:func:`~navgame.orchestration.runs.parameters.set_start_values`)
    set_values: tuple[str, ...] = ()


def _progress(total: int, enabled: bool, label: str):
    """``(update(steps_done), close())`` for a master: a tqdm bar when ``enabled``, and the
    signal policy told when the last step is done (the components are unloaded next:
    phase "teardown")."""
    bar = None
    if enabled:
        from tqdm import tqdm
        bar = tqdm(total=total, unit="step", desc=label, leave=False, mininterval=0.5)
    state = {"done": 0}

    def update(done):
        if bar is not None:
            bar.update(done - state["done"])
        state["done"] = done
        if done >= total:
            POLICY.mark("teardown")
    return update, (bar.close if bar is not None else (lambda: None))


def simulate(scenario: Scenario, options: RunOptions, label: str = "run", should_stop=None) -> tuple[Recording, float]:
    """Run the co-simulation of ``scenario`` and return the recording and the wall time.

    ``should_stop`` (the master's poll) defaults to the signal policy's: a signal from the moment
    the components are loaded ends the loop cleanly."""
    system = set_start_values(system_from_scenario(scenario, capacity=options.capacity),
                              options.set_values, options.capacity)
    if options.fmi_version != 2 and options.engine != "fmu":
        raise InvalidInputError(f"--fmi-version {options.fmi_version}: FMI 3.0 FMUs run on --engine fmu "
                                f"only (--engine {options.engine} runs "
                                f"{'the slave classes without FMI' if options.engine == 'inprocess' else 'FMI 2.0 FMUs'})")
    fmu_paths = (ensure_fmus(options.capacity, options.fmu_dir, options.fmi_version)
                 if options.engine in FMU_ENGINES else None)
    progress, close = _progress(system.n_steps, options.progress, label)
    start = time.perf_counter()
    try:
        with POLICY.phase("loading", "flag"):
            recording = run_system(system, options.engine, fmu_paths, options.capacity, progress=progress,
                                   should_stop=should_stop or POLICY.stop_poller("simulation"))
    finally:
        close()
    return recording, time.perf_counter() - start


def run_scenario(scenario: Scenario, scenario_name: str, out: str | Path, options: RunOptions,
                 overwrite: bool = False) -> tuple[dict, Recording]:
    """Simulate, then write ``timeseries.csv``, ``decisions.csv`` (with a controller),
    ``summary.json`` and ``trajectory.png`` to ``out``.

    Raises :class:`~navgame.orchestration.signals.Interrupted` when a signal came before the
    first step (nothing written). A signal during the simulation leaves
    ``recording.interrupted_by`` (partial results written, ``complete: false``); one after it,
    ``recording.extra["signal"]`` and the files not written in ``recording.extra["skipped"]``.
    """
    out = prepare_output_dir(out, overwrite)
    # simulate's phase hands over in "defer" mode: from here on a signal is never an abort
    recording, wall = simulate(scenario, options, label=scenario_name)
    if recording.interrupted_by and recording.rows <= 1:
        raise Interrupted(recording.interrupted_by, "start-up (loading the components)")
    with POLICY.phase("writing", "defer", cut=True):
        summary = summarise(scenario, scenario_name, recording, options.engine, wall)
        write_results(out, recording, summary, decisions_csv(scenario, recording))
    if options.figure and recording.rows > 1:
        _draw_figure(out, scenario, recording, summary)
    if POLICY.received and not recording.interrupted_by:
        recording.extra["signal"] = POLICY.received
    return summary, recording


def _draw_figure(out: Path, scenario: Scenario, recording: Recording, summary: dict) -> None:
    """``trajectory.png``; skipped (``recording.extra["skipped"]``) when a signal has come, and
    noted (``["figure_error"]``) when matplotlib cannot draw it."""
    try:
        with POLICY.phase("figure", "abort"):
            from ..reports.figures import trajectory_figure  # matplotlib only when a figure is drawn
            trajectory_figure(out / "trajectory.png", recording, scenario.target_names(), scenario.title,
                              summary["safe_distance_nm"],
                              scenario.control.algorithm if scenario.control else None)
    except Interrupted:
        (out / ".trajectory.tmp.png").unlink(missing_ok=True)
        recording.extra["skipped"] = ["trajectory.png"]
    except Exception as exc:  # e.g. positions so far apart (--set) that matplotlib gives up
        # the results are written and whole; a figure that cannot be drawn is not a failure
        (out / ".trajectory.tmp.png").unlink(missing_ok=True)
        recording.extra["figure_error"] = f"{type(exc).__name__}: {exc}"
