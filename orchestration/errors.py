"""Typed errors of the orchestration, each mapped to a CLI exit status (docs/architecture.md §8)."""
from __future__ import annotations

__all__ = ["EXIT_INVALID_INPUT", "EXIT_OK", "EXIT_SIMULATION_FAILURE", "FmuStatusError",
           "InvalidInputError", "NavgameError", "ScenarioError", "SimulationError"]

EXIT_OK = 0
EXIT_INVALID_INPUT = 2
EXIT_SIMULATION_FAILURE = 3


class NavgameError(Exception):
    """Base class of errors reported to the user without a traceback."""

    exit_status = EXIT_SIMULATION_FAILURE


class InvalidInputError(NavgameError):
    """Bad user input (scenario file, CLI argument, FMU file): nothing was written."""

    exit_status = EXIT_INVALID_INPUT


class ScenarioError(InvalidInputError):
    """A scenario file that cannot be read or does not follow the format.

    The message names the file, the key (as a dotted path, targets counted from 1 like the
    article's k) and the rule that was broken.
    """

    def __init__(self, path, key: str | None, rule: str):
        self.path = str(path)
        self.key = key
        self.rule = rule
        where = f"{self.path}: {key}" if key else self.path
        super().__init__(f"{where}: {rule}")


class SimulationError(NavgameError):
    """The co-simulation failed; partial results are marked incomplete."""

    exit_status = EXIT_SIMULATION_FAILURE


class FmuStatusError(SimulationError):
    """An FMI call returned a status worse than warning.

    Raised at the master's single choke point for FMI calls, naming the component, the FMI
    function, the status and the simulation time.
    """

    STATUS_NAMES = {0: "ok", 1: "warning", 2: "discard", 3: "error", 4: "fatal", 5: "pending"}

    def __init__(self, component: str, function: str, status: int | None, time: float | None,
                 detail: str = ""):
        self.component = component
        self.function = function
        self.status = status
        self.time = time
        status_text = self.STATUS_NAMES.get(status, str(status)) if status is not None else "failure"
        when = f" at t = {time:g} s" if time is not None else ""
        extra = f": {detail}" if detail else ""
        super().__init__(f"component '{component}': {function} returned {status_text}{when}{extra}")
