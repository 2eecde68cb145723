"""Changes to a scenario made from outside its file: the command line and the studies.

Every override goes back through :func:`~navgame.orchestration.scenario.model.scenario_from_dict`,
so an overridden scenario is validated by the same rules as a file, and an error names the
option that caused it (e.g. ``--seed -3: simulation.seed: Input should be greater than or equal
to 0``).
"""
from __future__ import annotations

import tomllib

from ..errors import InvalidInputError
from .model import Control, Scenario, scenario_from_dict

__all__ = ["apply_overrides", "parse_control_overrides", "with_control_overrides"]


def apply_overrides(scenario: Scenario, *, algorithm=None, strategy_set=None, selection=None,
                    seed=None) -> Scenario:
    """The scenario with ``--algorithm``, ``--strategy-set``, ``--selection`` and ``--seed``
    applied (a ``[control]`` table is added when a control option is given without one)."""
    given = {"--algorithm": algorithm, "--strategy-set": strategy_set, "--selection": selection,
             "--seed": seed}
    given = {option: value for option, value in given.items() if value is not None}
    if not given:
        return scenario
    data = scenario.model_dump()
    if seed is not None:
        data["simulation"]["seed"] = seed
    if algorithm is not None or strategy_set is not None or selection is not None:
        if scenario.own_ship.manoeuvres:
            raise InvalidInputError("--algorithm/--strategy-set/--selection need a controlled own "
                                    "ship, but the scenario gives own_ship.manoeuvres")
        control = data["control"] or Control().model_dump()
        if algorithm is not None:
            control["algorithm"] = algorithm
        if selection is not None:
            control["selection"] = selection
        if strategy_set is not None:
            control.update(strategy_set=strategy_set, own_max_deg=None, own_step_deg=None,
                           target_max_deg=None, target_step_deg=None)
        data["control"] = control
    return scenario_from_dict(data, " ".join(f"{option} {value}" for option, value in given.items()))


def parse_control_overrides(items: list[str]) -> dict:
    """``["decision_horizon_min=30", ...]`` -> ``{"decision_horizon_min": 30}`` (values are TOML)."""
    overrides = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InvalidInputError(f"--control {item!r}: expected KEY=VALUE")
        try:
            overrides[key] = tomllib.loads(f"v = {value.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            raise InvalidInputError(f"--control {item!r}: {value!r} is not a TOML value") from None
    return overrides


def with_control_overrides(scenario: Scenario, overrides: dict, source: str = "--control") -> Scenario:
    """The scenario with ``[control]`` keys replaced, validated like the file itself."""
    if not overrides:
        return scenario
    data = scenario.model_dump(exclude_none=True)
    data["control"] = {**data.get("control", {}), **overrides}
    return scenario_from_dict(data, source)
