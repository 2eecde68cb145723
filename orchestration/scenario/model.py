"""Scenario files: TOML in the navigator's units, validated into frozen pydantic models.

The format is docs/architecture.md §6. Units are in the key names (``speed_kn``, ``bearing_deg``,
``distance_nm``, ``time_s``); conversion to SI happens when the system is built
(:mod:`navgame.orchestration.scenario.wiring`). Every error names the file, the key and the rule,
e.g. ``demo.toml: targets[2].bearing_deg: must be < 360 (got 400)``. Targets are counted
from 1, like the article's k.
"""
from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, ValidationError, ValidationInfo, field_validator, model_validator

from navgame.models.behaviour import BEHAVIOURS
from navgame.models.game import ALGORITHMS, CLOSING_CONFIRMATIONS, FALLBACKS, HEDGES, HORIZON_SCOPES, SELECTIONS
from navgame.models.kinematics import position_from_range_bearing
from navgame.models.colregs_rules import RULES
from navgame.models.strategies import MAX_STEPS, NAMED_SETS
from navgame.models.units import deg_to_rad, nm_to_m

from ..errors import ScenarioError

__all__ = ["BEHAVIOUR_SUFFIX", "CONTROLLER", "OWN", "SEED_LIMIT", "TRACKER", "Behaviour", "Control",
           "Manoeuvre", "OwnShip", "SHIP_MODEL_NAMES", "Scenario", "Sensors", "ShipOptions", "Simulation", "Target",
           "Weights", "control_from_dict", "load_scenario", "packaged_scenario", "scenario_from_dict"]

#: ShipDynamics (and ShipDynamicsMMG) integrate with this fixed step; communication steps are whole multiples.
SHIP_INTERNAL_STEP_S = 0.1
#: Seeds go into the FMUs as an FMI Integer (32-bit signed): [0, 2^31).
SEED_LIMIT = 2 ** 31
#: The names of the system's components besides the targets (results columns, ``--set``): the own
#: ship, the ARPA tracker, the game controller, and ``<target name>_behaviour`` for a target's
#: TargetBehaviour. A target may not take one of them.
OWN, TRACKER, CONTROLLER = "own", "tracker", "controller"
BEHAVIOUR_SUFFIX = "_behaviour"
#: The ship models a scenario's ship may take (``model = ...``): "nomoto" (ShipDynamics, the
#: default) and "mmg-kvlcc2" (ShipDynamicsMMG with the full-scale KVLCC2 hull).
SHIP_MODEL_NAMES = ("nomoto", "mmg-kvlcc2")
#: Two ships closer than this at the start are "at the same position".
MIN_INITIAL_SEPARATION_M = 1.0


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


Angle = Annotated[float, Field(ge=0.0, lt=360.0)]
Speed = Annotated[float, Field(ge=0.0, le=60.0)]


class Manoeuvre(_Strict):
    """A timed order: at ``time_s`` the ship is ordered onto ``course_deg`` and, when given, to
    ``speed_kn`` (the ShipDynamics ``speed_order``: a first-order, rate-limited response)."""

    time_s: Annotated[float, Field(ge=0.0)]
    course_deg: Angle
    speed_kn: Optional[Speed] = None


class ShipOptions(_Strict):
    """Per-ship model and its overrides. ``model``: ``"nomoto"`` (default; the ShipDynamics FMU,
    the Mariner hull scaled to the ship's speed unless ``nomoto_*`` say otherwise) or
    ``"mmg-kvlcc2"`` (the ShipDynamicsMMG FMU: the nonlinear MMG model of the full-scale KVLCC2,
    its autopilot designed on the Nomoto model identified from its zig-zag; the ``nomoto_*``
    options are refused with it)."""

    name: Optional[Annotated[str, Field(min_length=1, max_length=64)]] = None
    #: declared before the Nomoto-only options: their validator reads it
    model: Literal[SHIP_MODEL_NAMES] = "nomoto"
    nomoto_gain_per_s: Optional[Annotated[float, Field(gt=0.0, le=10.0)]] = None
    nomoto_time_constant_s: Optional[Annotated[float, Field(gt=0.0, le=10000.0)]] = None
    rudder_limit_deg: Optional[Annotated[float, Field(gt=0.0, le=90.0)]] = None
    rudder_rate_limit_deg_s: Optional[Annotated[float, Field(gt=0.0, le=90.0)]] = None
    autopilot_natural_frequency_rad_s: Optional[Annotated[float, Field(gt=0.0, le=10.0)]] = None
    autopilot_damping: Optional[Annotated[float, Field(gt=0.0, le=10.0)]] = None
    manoeuvres: list[Manoeuvre] = Field(default_factory=list)

    @field_validator("nomoto_gain_per_s", "nomoto_time_constant_s")
    @classmethod
    def _nomoto_only(cls, value, info: ValidationInfo):
        model = info.data.get("model", "nomoto")
        if value is not None and model != "nomoto":
            raise ValueError(f"{info.field_name} is an option of the Nomoto ship model, not of "
                             f"model = {model!r} (its autopilot uses the identified Nomoto model)")
        return value


class OwnShip(ShipOptions):
    speed_kn: Speed
    course_deg: Angle


BehaviourName = Literal[BEHAVIOURS]


class Target(ShipOptions):
    speed_kn: Speed
    course_deg: Angle
    distance_nm: Annotated[float, Field(gt=0.0, le=200.0)]
    bearing_deg: Angle
    #: this target's behaviour; default: ``[behaviour] kind`` when that table is given
    behaviour: Optional[BehaviourName] = None


class Behaviour(_Strict):
    """How the targets steer (one ``TargetBehaviour`` FMU per target, see navgame.models.behaviour).

    The target strategy set defaults to the ``[control]`` one (the game the own ship solves),
    D_s, T_s and the weights likewise; without ``[control]`` to set E's ±60° in 5° steps, 1 nm,
    6 min and the dense-traffic weights.
    """

    kind: BehaviourName = "keep-course"
    decision_period_s: Annotated[float, Field(gt=0.0, le=3600.0)] = 60.0
    max_alteration_deg: Optional[Annotated[float, Field(ge=0.0, le=180.0)]] = None
    alteration_step_deg: Optional[Annotated[float, Field(gt=0.0, le=180.0)]] = None
    assessment_range_nm: Annotated[float, Field(gt=0.0, le=100.0)] = 8.0
    stand_on_release_range_nm: Annotated[float, Field(ge=0.0, le=20.0)] = 2.0
    random_mean_interval_s: Annotated[float, Field(gt=0.0, le=86400.0)] = 600.0

    @model_validator(mode="after")
    def _steps(self):
        top, step = self.max_alteration_deg, self.alteration_step_deg
        if (top is None) != (step is None):
            raise ValueError("give both max_alteration_deg and alteration_step_deg, or neither")
        if top is not None and top / step > MAX_STEPS:
            raise ValueError(f"max_alteration_deg / alteration_step_deg = {top / step:g}: at most "
                             f"{MAX_STEPS} steps")
        return self


class Simulation(_Strict):
    stop_time_s: Annotated[float, Field(gt=0.0, le=10 * 86400.0)]
    step_s: Annotated[float, Field(gt=0.0, le=600.0)] = 1.0
    #: below 2^31: the FMUs take it as an FMI Integer (32-bit signed)
    seed: Annotated[int, Field(ge=0, lt=SEED_LIMIT)] = 1

    @model_validator(mode="after")
    def _steps_align(self):
        ratio = self.step_s / SHIP_INTERNAL_STEP_S
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"step_s = {self.step_s:g} must be a whole multiple of the ships' "
                             f"internal step {SHIP_INTERNAL_STEP_S:g} s")
        return self

    @property
    def n_steps(self) -> int:
        """Number of communication steps (the stop time rounded up to a whole step)."""
        return int(math.ceil(self.stop_time_s / self.step_s - 1e-9))


class Weights(_Strict):
    distance: Annotated[float, Field(ge=0.0, le=1.0)] = 0.4
    time: Annotated[float, Field(ge=0.0, le=1.0)] = 0.4
    range: Annotated[float, Field(ge=0.0, le=1.0)] = 0.5

    @model_validator(mode="after")
    def _not_all_zero(self):
        if self.distance + self.time + self.range <= 0.0:
            raise ValueError("at least one risk weight must be > 0")
        return self


class Control(_Strict):
    algorithm: Literal[ALGORITHMS] = "G"
    #: "article" (default, the article's game) or "colregs": Rules 8, 13-17 in the decision
    #: (navgame.models.colregs_rules); with "colregs" and no strategy set the "colregs" action space
    rules: Literal[RULES] = "article"
    #: Table 2's "A"-"E", or "colregs" (both sides and speed, navgame.models.strategies)
    strategy_set: Optional[Literal[tuple(NAMED_SETS)]] = None
    own_max_deg: Optional[Annotated[float, Field(gt=0.0, le=180.0)]] = None
    own_step_deg: Optional[Annotated[float, Field(gt=0.0, le=180.0)]] = None
    target_max_deg: Optional[Annotated[float, Field(ge=0.0, le=180.0)]] = None
    target_step_deg: Optional[Annotated[float, Field(gt=0.0, le=180.0)]] = None
    #: with a custom set: own alterations to port as well, down to -own_port_max_deg
    own_port_max_deg: Optional[Annotated[float, Field(ge=0.0, le=180.0)]] = None
    #: with a custom set: speed levels 100, 100 - step, ..., min % (own: of its initial speed)
    own_min_speed_pct: Optional[Annotated[float, Field(ge=0.0, le=100.0)]] = None
    own_speed_step_pct: Optional[Annotated[float, Field(gt=0.0, le=100.0)]] = None
    target_min_speed_pct: Optional[Annotated[float, Field(ge=0.0, le=100.0)]] = None
    target_speed_step_pct: Optional[Annotated[float, Field(gt=0.0, le=100.0)]] = None
    #: manoeuvre cost of stopping in degrees of alteration (orders the own strategies)
    speed_cost_deg: Annotated[float, Field(ge=0.0, le=360.0)] = 60.0
    #: rules = "colregs" (navgame.models.colregs_rules): sector half-widths, Rule 8(b)'s readily
    #: apparent action, Rule 17's latest release range
    head_on_sector_deg: Annotated[float, Field(ge=0.0, le=90.0)] = 15.0
    overtaking_sector_deg: Annotated[float, Field(ge=0.0, le=90.0)] = 67.5
    apparent_alteration_deg: Annotated[float, Field(ge=0.0, le=180.0)] = 30.0
    apparent_speed_reduction_pct: Annotated[float, Field(ge=0.0, le=100.0)] = 50.0
    stand_on_release_range_nm: Annotated[float, Field(ge=0.0, le=20.0)] = 2.0
    #: keep the order in force while safe and within this cost of the cheapest (Rule 8(b))
    hold_cost_deg: Annotated[float, Field(ge=0.0, le=360.0)] = 30.0
    #: a stand-on own ship is released when, holding this much longer, nothing would keep D_s
    release_lookahead_s: Annotated[float, Field(gt=0.0, le=3600.0)] = 120.0
    #: a stand-on own ship is released from a give-way vessel still on a collision course with
    #: its CPA at most this far ahead (Rule 17(a)(ii)); 0 turns the test off
    stand_on_action_time_s: Annotated[float, Field(ge=0.0, le=7200.0)] = 600.0
    #: ... once the own ship has stood on for her at least this long
    stand_on_wait_s: Annotated[float, Field(ge=0.0, le=7200.0)] = 180.0
    #: a target whose course changes this much between decisions towards the own ship makes a
    #: closing manoeuvre (Rule 17(a)(ii)); 0 turns the test off
    closing_alteration_deg: Annotated[float, Field(ge=0.0, le=180.0)] = 10.0
    #: G, with a closing target: keep the order in force within this of the best (nm)
    closing_hysteresis_nm: Annotated[float, Field(ge=0.0, le=5.0)] = 0.1
    #: Rule 2(b) sets the rules aside only when that raises the smallest predicted distance
    #: by this much over the best complying strategy (nm); 0 = for any gain
    departure_gain_nm: Annotated[float, Field(ge=0.0, le=5.0)] = 0.1
    #: the order in force stays acceptable while its predicted distances keep D_s + margin
    #: minus this (nm; a new strategy needs D_s + margin)
    plan_hysteresis_nm: Annotated[float, Field(ge=0.0, le=1.0)] = 0.01
    selection: Literal[SELECTIONS] = "min-deviation"
    #: fallback (b), nothing safe against course keeping: "latest-conflict" (default), "max-dcpa"
    #: or "game" (the article read literally); docs/architecture.md §4, navgame.models.game
    fallback: Literal[FALLBACKS] = "time-ordered"
    #: G at level 1, safe against course keeping only: "robust" (default), "game" (the article
    #: read literally) or "course-keeping" (NG's choice)
    hedge: Literal[HEDGES] = "robust"
    #: what the decision horizon applies to: "target" (default; also every approach to a target
    #: the route meets within the horizon constrains) or "pair" (only pairs within it)
    horizon_scope: Literal[HORIZON_SCOPES] = "target"
    safe_distance_nm: Annotated[float, Field(gt=0.0, le=20.0)] = 1.0
    safe_distance_margin_nm: Annotated[float, Field(ge=0.0, le=5.0)] = 0.0
    safe_time_min: Annotated[float, Field(gt=0.0, le=240.0)] = 6.0
    decision_period_s: Annotated[float, Field(gt=0.0, le=3600.0)] = 60.0
    decision_horizon_min: Annotated[float, Field(gt=0.0, le=600.0)] = 20.0
    advance_time_s: Annotated[float, Field(ge=0.0, le=600.0)] = 0.0
    #: at fallback levels 1 and 2, keep the order in force while it is still a candidate and
    #: its distance score is within this of the best (0: off; default: 0.05 nm with rules =
    #: "article", 0 with "colregs"; docs/safe_game_control.md)
    hysteresis_nm: Optional[Annotated[float, Field(ge=0.0, le=5.0)]] = None
    #: G's robust hedge at fallback level 1 prefers the strategies that keep course-keeping
    #: targets this far beyond D_s + margin (0: every candidate alike; docs/safe_game_control.md)
    robust_margin_nm: Annotated[float, Field(ge=0.0, le=5.0)] = 0.1
    #: rules = "colregs", G at level 0: of the candidates within recourse_band_deg of the
    #: cheapest, the cheapest that leaves the fewest manoeuvres of a target within
    #: recourse_range_nm it could not answer this much later (0: the cheapest;
    #: navgame.models.recourse, docs/colregs_control.md)
    recourse_reaction_s: Annotated[float, Field(ge=0.0, le=3600.0)] = 180.0
    recourse_range_nm: Annotated[float, Field(ge=0.0, le=50.0)] = 6.0
    recourse_band_deg: Annotated[float, Field(ge=0.0, le=360.0)] = 30.0
    #: rules = "article", G: after this many closing manoeuvres of a target G plays against its
    #: reply every period (0: never, the article read literally; docs/safe_game_control.md)
    closing_confirmations: Annotated[int, Field(ge=min(CLOSING_CONFIRMATIONS),
                                                le=max(CLOSING_CONFIRMATIONS))] = 2
    weights: Weights = Field(default_factory=Weights)

    @model_validator(mode="after")
    def _one_strategy_source(self):
        custom = [self.own_max_deg, self.own_step_deg, self.target_max_deg, self.target_step_deg]
        if self.strategy_set is not None and any(v is not None for v in custom):
            raise ValueError("give either strategy_set or own_max_deg/own_step_deg/"
                             "target_max_deg/target_step_deg, not both")
        if self.strategy_set is None and any(v is not None for v in custom) \
                and not all(v is not None for v in custom):
            raise ValueError("a custom strategy set needs all of own_max_deg, own_step_deg, "
                             "target_max_deg, target_step_deg")
        extras = {name: getattr(self, name) for name in (
            "own_port_max_deg", "own_min_speed_pct", "own_speed_step_pct", "target_min_speed_pct",
            "target_speed_step_pct")}
        named = [name for name, v in extras.items() if v is not None]
        if named and self.strategy_set is not None:
            raise ValueError(f"{', '.join(named)}: only with a custom strategy set (own_max_deg, "
                             f"own_step_deg, target_max_deg, target_step_deg), not with "
                             f"strategy_set = {self.strategy_set!r}")
        if named and not all(v is not None for v in custom):
            raise ValueError(f"{', '.join(named)} need a custom strategy set: own_max_deg, "
                             f"own_step_deg, target_max_deg, target_step_deg")
        if self.strategy_set is None and all(v is None for v in custom):
            object.__setattr__(self, "strategy_set", "colregs" if self.rules == "colregs" else "E")
        for side in ("own", "target"):
            top, step = getattr(self, f"{side}_max_deg"), getattr(self, f"{side}_step_deg")
            if top is not None and step is not None and top / step > MAX_STEPS:
                raise ValueError(f"{side}_max_deg / {side}_step_deg = {top / step:g}: at most "
                                 f"{MAX_STEPS} steps per progression")
        return self


class Sensors(_Strict):
    """ARPA sensor errors: sigmas of zero-mean Gaussian noise and constant biases."""

    log_sigma_kn: Optional[Annotated[float, Field(ge=0.0, le=10.0)]] = None
    gyro_sigma_deg: Optional[Annotated[float, Field(ge=0.0, le=10.0)]] = None
    radar_range_sigma_nm: Optional[Annotated[float, Field(ge=0.0, le=1.0)]] = None
    radar_bearing_sigma_deg: Optional[Annotated[float, Field(ge=0.0, le=10.0)]] = None
    log_bias_kn: Annotated[float, Field(ge=-10.0, le=10.0)] = 0.0
    gyro_bias_deg: Annotated[float, Field(ge=-30.0, le=30.0)] = 0.0
    range_bias_nm: Annotated[float, Field(ge=-1.0, le=1.0)] = 0.0
    bearing_bias_deg: Annotated[float, Field(ge=-30.0, le=30.0)] = 0.0
    target_course_bias_deg: Annotated[float, Field(ge=-30.0, le=30.0)] = 0.0
    target_speed_bias_kn: Annotated[float, Field(ge=-10.0, le=10.0)] = 0.0
    scan_period_s: Optional[Annotated[float, Field(ge=0.1, le=60.0)]] = None
    max_range_nm: Optional[Annotated[float, Field(gt=0.0, le=96.0)]] = None


class Scenario(_Strict):
    title: Annotated[str, Field(min_length=1, max_length=200)]
    simulation: Simulation
    own_ship: OwnShip
    targets: Annotated[list[Target], Field(min_length=1)]
    control: Optional[Control] = None
    sensors: Optional[Sensors] = None
    behaviour: Optional[Behaviour] = None

    @model_validator(mode="after")
    def _consistent(self):
        if self.control is not None and self.own_ship.manoeuvres:
            raise ValueError("own_ship.manoeuvres cannot be combined with [control]: the game "
                             "controller steers the own ship")
        for k, target in enumerate(self.targets, start=1):
            if self.behaviour_of(k - 1) is not None and target.manoeuvres:
                raise ValueError(f"targets[{k}].manoeuvres cannot be combined with a behaviour: "
                                 "the TargetBehaviour component steers that target")
        names = self.target_names()
        for k, name in enumerate(names, start=1):
            if name in names[:k - 1]:
                raise ValueError(f"targets[{k}] is named {name!r} like targets[{names.index(name) + 1}]: "
                                 "target names must be unique (an unnamed target k is 'target_k')")
            if name in (OWN, TRACKER, CONTROLLER) or name.endswith(BEHAVIOUR_SUFFIX):
                raise ValueError(f"targets[{k}].name {name!r} is taken by another component of the "
                                 f"system ({OWN}, {TRACKER}, {CONTROLLER}, <name>{BEHAVIOUR_SUFFIX})")
        positions = [(0.0, 0.0, "own_ship")] + [
            (*map(float, position_from_range_bearing(nm_to_m(t.distance_nm), deg_to_rad(t.bearing_deg))),
             f"targets[{k}]") for k, t in enumerate(self.targets, start=1)]
        for i, (n1, e1, name1) in enumerate(positions):
            for n2, e2, name2 in positions[i + 1:]:
                if math.hypot(n1 - n2, e1 - e2) < MIN_INITIAL_SEPARATION_M:
                    raise ValueError(f"{name1} and {name2} start at the same position")
        return self

    def behaviour_of(self, index: int) -> str | None:
        """Behaviour of target ``index`` (0-based), or None when no component steers it."""
        own = self.targets[index].behaviour
        if own is not None:
            return own
        return None if self.behaviour is None else self.behaviour.kind

    def target_names(self) -> list[str]:
        return [t.name or f"target_{k}" for k, t in enumerate(self.targets, start=1)]


def _format_location(loc: tuple) -> str:
    """Pydantic location -> ``targets[2].speed_kn`` (list indices shown from 1)."""
    text = ""
    for part in loc:
        if isinstance(part, int):
            text += f"[{part + 1}]"
        else:
            text += ("." if text else "") + str(part)
    return text


def _format_rule(error: dict) -> str:
    msg = error["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    kind = error["type"]
    if kind == "extra_forbidden":
        return "unknown key (not part of the scenario format)"
    if kind == "missing":
        return "missing required key"
    given = error.get("input")
    if kind not in ("model_type",) and not isinstance(given, (dict, list)):
        msg += f" (got {given!r})"
    return msg


def scenario_from_dict(data: dict, source: str | Path = "<scenario>") -> Scenario:
    """Validate parsed TOML data; raise :class:`ScenarioError` naming source, key and rule."""
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise _scenario_error(exc, source) from None


def _scenario_error(exc: ValidationError, source, prefix: tuple = ()) -> ScenarioError:
    """The first problem of ``exc`` as a :class:`ScenarioError` (key under ``prefix``), with the count of the rest."""
    errors = exc.errors(include_url=False)
    first = errors[0]
    key = _format_location(prefix + tuple(first["loc"])) or None
    rule = _format_rule(first)
    if len(errors) > 1:
        rule += f" [and {len(errors) - 1} more problem(s)]"
    return ScenarioError(source, key, rule)


def control_from_dict(data: dict, source: str = "[control]") -> Control:
    """Validate a ``[control]`` table on its own (a replayed log has no scenario file);
    :class:`ScenarioError` names the key as ``control.<key>``."""
    try:
        return Control.model_validate(data)
    except ValidationError as exc:
        raise _scenario_error(exc, source, ("control",)) from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file."""
    path = Path(path)
    if not path.exists():
        raise ScenarioError(path, None, "file not found")
    if path.is_dir():
        raise ScenarioError(path, None, "is a directory, expected a scenario .toml file")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(path, None, f"cannot be read: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(path, None, f"is not UTF-8 text (byte {exc.start})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(path, None, f"TOML syntax error: {exc}") from None
    return scenario_from_dict(data, path)


def packaged_scenario(name: str) -> Path:
    """Path of a scenario shipped with navgame (``navgame.scenarios``)."""
    from importlib import resources
    return Path(str(resources.files("navgame.scenarios").joinpath(name)))
