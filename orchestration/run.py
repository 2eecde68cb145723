"""Run one scenario end to end: system, engine, master, result files, figure."""
from __future__ import annotations

import dataclasses
import math
import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from navgame.fmus.builder import DEFAULT_MAX_TARGETS

from .components import BOOLEAN, INTEGER, interface_from_slave
from .engines import FMU_ENGINES, inprocess_slave_class, run_system
from .errors import InvalidInputError
from .fmu_cache import ensure_fmus
from .master import Recording
from .results import prepare_output_dir, summarise, write_results
from .scenario import Control, Scenario
from .system import SystemDescription, system_from_scenario


@dataclass(frozen=True)
class RunOptions:
    engine: str = "fmu"
    capacity: int = DEFAULT_MAX_TARGETS
    fmu_dir: str | None = None
    progress: bool = True
    figure: bool = True
    #: ``COMPONENT.VARIABLE=VALUE`` texts of ``navgame run --set`` (see :func:`set_start_values`)
    set_values: tuple[str, ...] = ()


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


_INT32 = (-2 ** 31, 2 ** 31 - 1)
_BOOLEANS = {"true": True, "false": False, "1": True, "0": False}


def _parse_start_value(option: str, column: str, kind: str, text: str):
    """The value of ``--set`` in the variable's FMI type (Real finite, Integer int32)."""
    if kind == BOOLEAN:
        if text.strip().lower() not in _BOOLEANS:
            raise InvalidInputError(f"{option}: value {text!r} is not a Boolean ({column} is a "
                                    f"Boolean parameter: true, false, 1 or 0)")
        return _BOOLEANS[text.strip().lower()]
    try:
        value = float(text)
    except ValueError:
        raise InvalidInputError(f"{option}: value {text!r} is not a number ({column} is "
                                f"{'an' if kind == INTEGER else 'a'} {kind} parameter)") from None
    if not math.isfinite(value):
        raise InvalidInputError(f"{option}: value {text!r} is not finite")
    if kind != INTEGER:
        return value
    if not value.is_integer() or not _INT32[0] <= value <= _INT32[1]:
        raise InvalidInputError(f"{option}: value {text!r} is not a whole number in the 32-bit "
                                f"range ({column} is an Integer parameter)")
    return int(value)


def set_start_values(system: SystemDescription, assignments, capacity: int) -> SystemDescription:
    """``system`` with parameters overridden by ``COMPONENT.VARIABLE=VALUE`` texts (``--set``).

    The variable must be a parameter of the component's model; the check uses the variables
    the slave class declares, which are the variables of its FMU's model description, so the
    fmu, inprocess and libcosim engines accept and refuse the same assignments before anything
    is built, run or written. VALUE is in the variable's SI unit. A later assignment of the
    same variable wins.
    """
    if not assignments:
        return system
    specs = {spec.name: spec for spec in system.components}
    interfaces = {}
    updates: dict[str, dict] = {}
    for text in assignments:
        option = f"--set {text!r}"
        target, sep, value_text = text.partition("=")
        target = target.strip()
        if not sep or "." not in target:
            raise InvalidInputError(f"{option}: expected COMPONENT.VARIABLE=VALUE")
        # component names may themselves hold dots (target names): the longest one that fits
        matches = [name for name in specs if target.startswith(name + ".")]
        if not matches:
            raise InvalidInputError(f"{option}: unknown component '{target.partition('.')[0]}' "
                                    f"(components: {', '.join(specs)})")
        name = max(matches, key=len)
        variable = target[len(name) + 1:]
        spec = specs[name]
        if spec.model not in interfaces:
            slave = inprocess_slave_class(spec.model, capacity)(instance_name=f"{spec.model}-check")
            interfaces[spec.model] = interface_from_slave(slave)
        info = interfaces[spec.model].variables.get(variable)
        if info is None:
            raise InvalidInputError(f"{option}: component '{name}' ({spec.model}) has no "
                                    f"variable '{variable}'")
        if info.causality != "parameter":
            raise InvalidInputError(f"{option}: '{name}.{variable}' is not a parameter (causality "
                                    f"{info.causality}); only parameters can be set")
        value = _parse_start_value(option, f"{name}.{variable}", info.type, value_text.strip())
        updates.setdefault(name, {})[variable] = value
    components = tuple(dataclasses.replace(spec, start_values={**spec.start_values, **updates[spec.name]})
                       if spec.name in updates else spec for spec in system.components)
    return dataclasses.replace(system, components=components)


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
    """Simulate, then write ``timeseries.csv``, ``summary.json`` and ``trajectory.png`` to ``out``."""
    out = prepare_output_dir(out, overwrite)
    with stop_on_signals() as flag:
        recording, wall = simulate(scenario, options, label=scenario_name, should_stop=flag)
    summary = summarise(scenario, scenario_name, recording, options.engine, wall)
    write_results(out, recording, summary)
    if options.figure and recording.rows > 1:
        from .plots import trajectory_figure  # matplotlib only when a figure is drawn
        try:
            trajectory_figure(out / "trajectory.png", recording, scenario.target_names(), scenario.title,
                              summary["safe_distance_nm"],
                              scenario.control.algorithm if scenario.control else None)
        except Exception as exc:  # e.g. positions so far apart (--set) that matplotlib gives up
            # the results are written and whole; a figure that cannot be drawn is not a failure
            (out / ".trajectory.tmp.png").unlink(missing_ok=True)
            recording.extra["figure_error"] = f"{type(exc).__name__}: {exc}"
    return summary, recording
