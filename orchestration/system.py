"""System descriptions: components, connections, timed events and probes, as data.

:func:`system_from_scenario` turns a validated scenario (navigator units) into the SI system the
master runs: one ``ShipDynamics`` per ship, one ``ArpaTracker``, and, when the scenario has a
``[control]`` table, one ``GameController`` closing the loop onto the own ship's
``course_order``. Unit conversion happens here, at the boundary, with :mod:`navgame.models.units`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from navgame.models.kinematics import position_from_range_bearing
from navgame.models.units import deg_to_rad, knots_to_mps, minutes_to_s, nm_to_m

from .scenario import Scenario, ShipOptions

OWN = "own"
TRACKER = "tracker"
CONTROLLER = "controller"
SHIP_MODEL = "ShipDynamics"
TRACKER_MODEL = "ArpaTracker"
CONTROLLER_MODEL = "GameController"
BEHAVIOUR_MODEL = "TargetBehaviour"
#: name of the TargetBehaviour instance steering target ``name``
BEHAVIOUR_SUFFIX = "_behaviour"
BEHAVIOUR_CODES = {"keep-course": 0, "colregs": 1, "adversarial": 2, "random": 3}
BEHAVIOUR_OUTPUTS = ("course_order", "course_alteration", "encounter", "decision_count")

SHIP_OUTPUTS = ("north", "east", "course", "yaw_rate", "rudder_angle", "speed_over_ground")
TRACK_OUTPUTS = ("status", "range", "bearing", "course", "speed", "dcpa", "tcpa", "north", "east")
CONTROLLER_OUTPUTS = ("course_order", "game_value", "max_risk", "most_dangerous_target",
                      "course_alteration", "acceptable", "fallback_level", "decision_count")
STRATEGY_SETS_DEG = {
    # set: (own_max, own_step, target_max, target_step) — Table 2 of the article as progressions
    "A": (60.0, 60.0, 30.0, 30.0),
    "B": (60.0, 30.0, 30.0, 30.0),
    "C": (60.0, 20.0, 30.0, 30.0),
    "D": (60.0, 5.0, 30.0, 30.0),
    "E": (60.0, 5.0, 60.0, 5.0),
}


@dataclass(frozen=True)
class ComponentSpec:
    """One model instance with its start values (parameters and initial inputs, SI)."""

    name: str
    model: str
    start_values: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """Output ``source_variable`` of ``source`` feeds input ``target_variable`` of ``target``."""

    source: str
    source_variable: str
    target: str
    target_variable: str


@dataclass(frozen=True)
class TimedEvent:
    """At ``time`` (s) set ``variable`` of ``component`` to ``value`` (a manipulator)."""

    time: float
    component: str
    variable: str
    value: float


@dataclass(frozen=True)
class Probe:
    """A recorded channel: column ``component.variable`` of the time series."""

    component: str
    variable: str

    @property
    def column(self) -> str:
        return f"{self.component}.{self.variable}"


@dataclass(frozen=True)
class SystemDescription:
    components: tuple[ComponentSpec, ...]
    connections: tuple[Connection, ...]
    events: tuple[TimedEvent, ...]
    probes: tuple[Probe, ...]
    step: float
    n_steps: int
    start_time: float = 0.0

    @property
    def stop_time(self) -> float:
        return self.start_time + self.n_steps * self.step

    def models(self) -> set[str]:
        return {c.model for c in self.components}


def _ship_start_values(options: ShipOptions, speed_kn: float, north: float, east: float,
                       course_deg: float) -> dict:
    course = deg_to_rad(course_deg)
    values = {"speed": knots_to_mps(speed_kn), "initial_north": north, "initial_east": east,
              "initial_course": course, "course_order": course}
    overrides = {
        "nomoto_gain": options.nomoto_gain_per_s,
        "nomoto_time_constant": options.nomoto_time_constant_s,
        "rudder_limit": None if options.rudder_limit_deg is None else deg_to_rad(options.rudder_limit_deg),
        "rudder_rate_limit": (None if options.rudder_rate_limit_deg_s is None
                              else deg_to_rad(options.rudder_rate_limit_deg_s)),
        "autopilot_natural_frequency": options.autopilot_natural_frequency_rad_s,
        "autopilot_damping": options.autopilot_damping,
    }
    values.update({k: v for k, v in overrides.items() if v is not None})
    return values


def _manoeuvre_events(name: str, options: ShipOptions) -> list[TimedEvent]:
    return [TimedEvent(m.time_s, name, "course_order", deg_to_rad(m.course_deg))
            for m in options.manoeuvres]


def tracker_parameters(scenario: Scenario) -> dict:
    """ArpaTracker parameters (SI) from the scenario's seed and optional ``[sensors]`` table."""
    values = {"seed": int(scenario.simulation.seed)}
    s = scenario.sensors
    if s is None:
        return values
    mapping = {
        "log_sigma": (s.log_sigma_kn, knots_to_mps),
        "gyro_sigma": (s.gyro_sigma_deg, deg_to_rad),
        "range_sigma": (s.radar_range_sigma_nm, nm_to_m),
        "bearing_sigma": (s.radar_bearing_sigma_deg, deg_to_rad),
        "log_bias": (s.log_bias_kn, knots_to_mps),
        "gyro_bias": (s.gyro_bias_deg, deg_to_rad),
        "range_bias": (s.range_bias_nm, nm_to_m),
        "bearing_bias": (s.bearing_bias_deg, deg_to_rad),
        "target_course_bias": (s.target_course_bias_deg, deg_to_rad),
        "target_speed_bias": (s.target_speed_bias_kn, knots_to_mps),
        "scan_period": (s.scan_period_s, float),
        "max_range": (s.max_range_nm, nm_to_m),
    }
    values.update({name: convert(v) for name, (v, convert) in mapping.items() if v is not None})
    return values


def strategy_degrees(control) -> tuple[float, float, float, float]:
    """(own max, own step, target max, target step) in degrees of a ``[control]`` table."""
    return (STRATEGY_SETS_DEG[control.strategy_set] if control.strategy_set is not None
            else (control.own_max_deg, control.own_step_deg, control.target_max_deg,
                  control.target_step_deg))


def target_strategy_degrees(control) -> tuple[float, float]:
    """The targets' (max, step) alteration in degrees of a ``[control]`` table."""
    return strategy_degrees(control)[2:]


def controller_parameters(scenario: Scenario) -> dict:
    """GameController parameters (SI) from the scenario's ``[control]`` table."""
    c = scenario.control
    own_max, own_step, target_max, target_step = strategy_degrees(c)
    return {
        "algorithm": 0 if c.algorithm == "G" else 1,
        "selection": 0 if c.selection == "min-deviation" else 1,
        "fallback": 0 if c.fallback == "game" else 1,
        "own_max_alteration": deg_to_rad(own_max),
        "own_alteration_step": deg_to_rad(own_step),
        "target_max_alteration": deg_to_rad(target_max),
        "target_alteration_step": deg_to_rad(target_step),
        "safe_distance": nm_to_m(c.safe_distance_nm),
        "safe_distance_margin": nm_to_m(c.safe_distance_margin_nm),
        "safe_time": minutes_to_s(c.safe_time_min),
        "weight_distance": c.weights.distance,
        "weight_time": c.weights.time,
        "weight_range": c.weights.range,
        "decision_period": c.decision_period_s,
        "decision_horizon": minutes_to_s(c.decision_horizon_min),
        "reference_course": deg_to_rad(scenario.own_ship.course_deg),
        "advance_time": c.advance_time_s,
    }


def behaviour_parameters(scenario: Scenario, index: int) -> dict:
    """TargetBehaviour parameters (SI) of target ``index`` (0-based).

    The target strategy set, D_s, T_s and the weights are those of the game the own ship solves
    (``[control]``) unless ``[behaviour]`` sets the strategy set; the random seed is drawn from
    the scenario seed and the target's number, so targets wander independently but reproducibly.
    """
    target = scenario.targets[index]
    b = scenario.behaviour
    c = scenario.control
    if b is not None and b.max_alteration_deg is not None:
        top, step = b.max_alteration_deg, b.alteration_step_deg
    elif c is not None:
        top, step = target_strategy_degrees(c)
    else:
        top, step = STRATEGY_SETS_DEG["E"][2:]
    values = {
        "behaviour": BEHAVIOUR_CODES[scenario.behaviour_of(index)],
        "reference_course": deg_to_rad(target.course_deg),
        "max_alteration": deg_to_rad(top),
        "alteration_step": deg_to_rad(step),
        "seed": behaviour_seed(scenario.simulation.seed, index + 1),
    }
    if c is not None:
        values.update(safe_distance=nm_to_m(c.safe_distance_nm), safe_time=minutes_to_s(c.safe_time_min),
                      weight_distance=c.weights.distance, weight_time=c.weights.time,
                      weight_range=c.weights.range, decision_horizon=minutes_to_s(c.decision_horizon_min))
    if b is not None:
        values.update(decision_period=b.decision_period_s,
                      assessment_range=nm_to_m(b.assessment_range_nm),
                      stand_on_release_range=nm_to_m(b.stand_on_release_range_nm),
                      random_mean_interval=b.random_mean_interval_s)
    return values


def behaviour_seed(scenario_seed: int, target_number: int) -> int:
    """A seed for target ``target_number``'s random behaviour: SeedSequence of (seed, number),
    31 bits (an FMI Integer is 32-bit signed)."""
    state = np.random.SeedSequence([int(scenario_seed), int(target_number)]).generate_state(1, np.uint32)
    return int(state[0]) >> 1


def _behaviour_wiring(scenario: Scenario, names: list[str]):
    """TargetBehaviour components, their connections and probes, for targets that have one."""
    components, connections, probes = [], [], []
    own_motion = (("north", "north"), ("east", "east"), ("course", "course"), ("speed_over_ground", "speed"))
    for index, name in enumerate(names):
        if scenario.behaviour_of(index) is None:
            continue
        behaviour = name + BEHAVIOUR_SUFFIX
        components.append(ComponentSpec(behaviour, BEHAVIOUR_MODEL, behaviour_parameters(scenario, index)))
        connections += [Connection(OWN, src, behaviour, f"own.{dst}") for src, dst in own_motion]
        connections += [Connection(name, src, behaviour, f"ship.{dst}") for src, dst in own_motion]
        connections.append(Connection(behaviour, "course_order", name, "course_order"))
        probes += [Probe(behaviour, v) for v in BEHAVIOUR_OUTPUTS]
    return components, connections, probes


def system_from_scenario(scenario: Scenario, *, capacity: int, with_tracker: bool = True) -> SystemDescription:
    """The co-simulation system of a scenario (see module docstring)."""
    names = scenario.target_names()
    components = [ComponentSpec(OWN, SHIP_MODEL, _ship_start_values(
        scenario.own_ship, scenario.own_ship.speed_kn, 0.0, 0.0, scenario.own_ship.course_deg))]
    events = _manoeuvre_events(OWN, scenario.own_ship)
    for name, target in zip(names, scenario.targets):
        north, east = position_from_range_bearing(nm_to_m(target.distance_nm),
                                                  deg_to_rad(target.bearing_deg))
        components.append(ComponentSpec(name, SHIP_MODEL, _ship_start_values(
            target, target.speed_kn, float(north), float(east), target.course_deg)))
        events += _manoeuvre_events(name, target)
    probes = [Probe(OWN, v) for v in SHIP_OUTPUTS]
    probes += [Probe(name, v) for name in names for v in ("north", "east", "course")]
    connections: list[Connection] = []
    with_controller = scenario.control is not None
    if with_tracker or with_controller:
        tracker_inputs = {f"target[{k}].present": k <= len(names) for k in range(1, capacity + 1)}
        components.append(ComponentSpec(TRACKER, TRACKER_MODEL,
                                        {**tracker_parameters(scenario), **tracker_inputs}))
        connections += [Connection(OWN, src, TRACKER, f"own.{dst}") for src, dst in
                        (("north", "north"), ("east", "east"), ("course", "course"),
                         ("speed_over_ground", "speed"))]
        for k, name in enumerate(names, start=1):
            connections += [Connection(name, v, TRACKER, f"target[{k}].{v}") for v in ("north", "east")]
        probes += [Probe(TRACKER, "own.measured_course"), Probe(TRACKER, "own.measured_speed")]
        probes += [Probe(TRACKER, f"track[{k}].{v}") for k in range(1, len(names) + 1)
                   for v in TRACK_OUTPUTS]
    if with_controller:
        components.append(ComponentSpec(CONTROLLER, CONTROLLER_MODEL, controller_parameters(scenario)))
        connections += [Connection(TRACKER, "own.measured_course", CONTROLLER, "own.course"),
                        Connection(TRACKER, "own.measured_speed", CONTROLLER, "own.speed"),
                        Connection(OWN, "north", CONTROLLER, "own.north"),
                        Connection(OWN, "east", CONTROLLER, "own.east")]
        connections += [Connection(TRACKER, f"track[{k}].{v}", CONTROLLER, f"track[{k}].{v}")
                        for k in range(1, len(names) + 1) for v in TRACK_OUTPUTS]
        connections.append(Connection(CONTROLLER, "course_order", OWN, "course_order"))
        probes += [Probe(CONTROLLER, v) for v in CONTROLLER_OUTPUTS]
    extra_components, extra_connections, extra_probes = _behaviour_wiring(scenario, names)
    components += extra_components
    connections += extra_connections
    probes += extra_probes
    return SystemDescription(tuple(components), tuple(connections), tuple(sorted(events, key=lambda e: e.time)),
                             tuple(probes), scenario.simulation.step_s, scenario.simulation.n_steps)
