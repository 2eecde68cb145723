"""Run one scenario end to end: system, engine, master, result files, figure."""
from __future__ import annotations

import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from navgame.fmus.builder import DEFAULT_MAX_TARGETS

from .engines import FMU_ENGINES, run_system
from .errors import InvalidInputError
from .fmu_cache import ensure_fmus
from .master import Recording
from .results import prepare_output_dir, summarise, write_results
from .scenario import Control, Scenario
from .system import system_from_scenario


@dataclass(frozen=True)
class RunOptions:
    engine: str = "fmu"
    capacity: int = DEFAULT_MAX_TARGETS
    fmu_dir: str | None = None
    progress: bool = True
    figure: bool = True


def apply_overrides(scenario: Scenario, *, algorithm=None, strategy_set=None, selection=None,
                    seed=None) -> Scenario:
    """The scenario with CLI overrides applied (a ``[control]`` table is added if needed)."""
    if seed is not None:
        scenario = scenario.model_copy(update={
            "simulation": scenario.simulation.model_copy(update={"seed": int(seed)})})
    if algorithm is None and strategy_set is None and selection is None:
        return scenario
    if scenario.own_ship.manoeuvres:
        raise InvalidInputError("--algorithm/--strategy-set/--selection need a controlled own ship, "
                                "but the scenario gives own_ship.manoeuvres")
    control = scenario.control or Control()
    update = {}
    if algorithm is not None:
        update["algorithm"] = algorithm
    if selection is not None:
        update["selection"] = selection
    if strategy_set is not None:
        update.update(strategy_set=strategy_set, own_max_deg=None, own_step_deg=None,
                      target_max_deg=None, target_step_deg=None)
    data = {**control.model_dump(), **update}
    return scenario.model_copy(update={"control": Control.model_validate(data)})


class _StopFlag:
    """Turns SIGINT/SIGTERM into a clean stop of the master loop."""

    def __init__(self):
        self.reason = None

    def __call__(self):
        return self.reason


@contextmanager
def stop_on_signals():
    flag = _StopFlag()

    def handler(signum, frame):
        flag.reason = signal.Signals(signum).name

    previous = {}
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, handler)
    except ValueError:  # not the main thread: no signal handling
        previous = {}
    try:
        yield flag
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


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
    if len(scenario.targets) > options.capacity:
        raise InvalidInputError(f"{len(scenario.targets)} targets exceed the FMU capacity of "
                                f"{options.capacity} (use --max-targets)")
    system = system_from_scenario(scenario, capacity=options.capacity)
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
    """Simulate, then write ``timeseries.csv``, ``summary.json`` and ``trajectory.png`` to ``out``."""
    out = prepare_output_dir(out, overwrite)
    with stop_on_signals() as flag:
        recording, wall = simulate(scenario, options, label=scenario_name, should_stop=flag)
    summary = summarise(scenario, scenario_name, recording, options.engine, wall)
    write_results(out, recording, summary)
    if options.figure and recording.rows > 1:
        from .plots import trajectory_figure  # matplotlib only when a figure is drawn
        trajectory_figure(out / "trajectory.png", recording, scenario.target_names(), scenario.title,
                          summary["safe_distance_nm"],
                          scenario.control.algorithm if scenario.control else None)
    return summary, recording
