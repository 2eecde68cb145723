"""From a scenario to the system the master runs: components, their SI parameters, wiring.

:func:`system_from_scenario` turns a validated scenario (navigator units) into the SI system the
master runs: one ship FMU per ship (``ShipDynamics``, or ``ShipDynamicsMMG`` for a ship with
``model = "mmg-kvlcc2"``: same inputs and outputs, so the rest of the wiring does not depend on
the model), one ``ArpaTracker``, and, when the scenario has a
``[control]`` table, one ``GameController`` closing the loop onto the own ship's
``course_order``. Unit conversion happens here, at the boundary, with :mod:`navgame.models.units`.
"""
from __future__ import annotations

import numpy as np

from navgame.models.behaviour import BEHAVIOURS
from navgame.models.game import ControllerParameters, flat_code
from navgame.models.kinematics import position_from_range_bearing
from navgame.models.hull import IMO_STOPPING_DECELERATION
from navgame.models.strategies import NAMED_SETS, STRATEGY_SETS, StrategySet
from navgame.models.units import deg_to_rad, knots_to_mps, minutes_to_s, nm_to_m

from ..cosim.structure import ComponentSpec, Connection, Probe, SystemDescription, TimedEvent
from ..errors import InvalidInputError
from .model import BEHAVIOUR_SUFFIX, CONTROLLER, OWN, TRACKER, Scenario, ShipOptions

__all__ = ["BEHAVIOUR_MODEL", "BEHAVIOUR_SUFFIX", "CONTROLLER", "CONTROLLER_MODEL", "OWN",
           "MMG_SHIP_MODEL", "SHIP_MODEL", "SHIP_MODELS", "TRACKER", "TRACKER_MODEL", "TRACK_OUTPUTS", "behaviour_parameters", "behaviour_seed",
           "controller_model_parameters", "controller_parameters", "controller_parameters_of",
           "controller_wiring", "strategy_progressions",
           "system_from_scenario", "tracker_parameters"]

SHIP_MODEL = "ShipDynamics"
MMG_SHIP_MODEL = "ShipDynamicsMMG"
#: a scenario ship's ``model`` -> (FMU model, its SI start values beyond the common ones)
SHIP_MODELS = {"nomoto": (SHIP_MODEL, {}), "mmg-kvlcc2": (MMG_SHIP_MODEL, {"hull": 0})}
TRACKER_MODEL = "ArpaTracker"
CONTROLLER_MODEL = "GameController"
BEHAVIOUR_MODEL = "TargetBehaviour"
BEHAVIOUR_OUTPUTS = ("course_order", "course_alteration", "encounter", "decision_count")

SHIP_OUTPUTS = ("north", "east", "course", "yaw_rate", "rudder_angle", "speed_over_ground")
#: recorded as well for a ship on the MMG model (heading and course over ground differ by the drift)
MMG_SHIP_OUTPUTS = ("heading", "drift_angle")
TRACK_OUTPUTS = ("status", "range", "bearing", "course", "speed", "dcpa", "tcpa", "north", "east")
CONTROLLER_OUTPUTS = ("course_order", "game_value", "max_risk", "most_dangerous_target",
                      "course_alteration", "acceptable", "fallback_level", "decision_count",
                      "acceptable_all", "acceptable_keeping", "chosen_by")
#: per track slot, for the decision log
PREDICTION_OUTPUTS = ("predicted_dcpa", "predicted_tcpa")
#: recorded as well with speed levels, and with rules = "colregs" (per slot: RULE_OUTPUTS)
SPEED_OUTPUTS = ("speed_order",)
RULE_OUTPUTS = ("encounter", "released", "rule_set_aside", "closing")


def _ship_start_values(options: ShipOptions, speed_kn: float, north: float, east: float,
                       course_deg: float) -> dict:
    course = deg_to_rad(course_deg)
    values = {"speed": knots_to_mps(speed_kn), "initial_north": north, "initial_east": east,
              "initial_course": course, "course_order": course, **SHIP_MODELS[options.model][1]}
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


def _model_outputs(options: ShipOptions) -> tuple[str, ...]:
    """The outputs recorded for a ship beyond the common ones: heading and drift on the MMG model."""
    return MMG_SHIP_OUTPUTS if SHIP_MODELS[options.model][0] == MMG_SHIP_MODEL else ()


def _manoeuvre_events(name: str, options: ShipOptions) -> list[TimedEvent]:
    events = [TimedEvent(m.time_s, name, "course_order", deg_to_rad(m.course_deg))
              for m in options.manoeuvres]
    return events + [TimedEvent(m.time_s, name, "speed_order", knots_to_mps(m.speed_kn))
                     for m in options.manoeuvres if m.speed_kn is not None]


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


def control_strategies(control) -> StrategySet:
    """The strategy set of a ``[control]`` table: a named set
    (:data:`navgame.models.strategies.NAMED_SETS`) or the custom progressions, with the custom
    port and speed levels (``ValueError`` names the field)."""
    if control.strategy_set is not None:
        return NAMED_SETS[control.strategy_set]
    pct = {name: None if getattr(control, f"{name}_pct") is None else getattr(control, f"{name}_pct") / 100.0
           for name in ("own_min_speed", "own_speed_step", "target_min_speed", "target_speed_step")}
    return StrategySet.from_degrees(control.own_max_deg, control.own_step_deg, control.target_max_deg,
                                    control.target_step_deg, own_port_max_deg=control.own_port_max_deg or 0.0,
                                    speed_cost=deg_to_rad(control.speed_cost_deg),
                                    **{k: v for k, v in pct.items() if v is not None})


def strategy_progressions(control) -> tuple[float, float, float, float]:
    """(own max, own step, target max, target step) in radians of a ``[control]`` table."""
    s = control_strategies(control)
    return (s.own_max_alteration, s.own_alteration_step, s.target_max_alteration,
            s.target_alteration_step)


def controller_parameters(scenario: Scenario) -> dict:
    """GameController parameters (SI, the flat form of
    :meth:`navgame.models.game.ControllerParameters.from_flat`) from the ``[control]`` table."""
    return controller_parameters_of(scenario.control, scenario.own_ship.speed_kn, scenario.own_ship.course_deg)


def controller_parameters_of(c, own_speed_kn: float, own_course_deg: float) -> dict:
    """GameController parameters of a ``[control]`` table ``c`` for an own ship starting at
    ``own_speed_kn`` on ``own_course_deg`` (the reference speed and course)."""
    try:
        s = control_strategies(c)
    except ValueError as exc:
        raise InvalidInputError(f"[control]: {exc}") from None
    return {
        "algorithm": flat_code("algorithm", c.algorithm),
        "selection": flat_code("selection", c.selection),
        "fallback": flat_code("fallback", c.fallback),
        "hedge": flat_code("hedge", c.hedge),
        "horizon_scope": flat_code("horizon_scope", c.horizon_scope),
        "rules": flat_code("rules", c.rules),
        "closing_confirmations": c.closing_confirmations,
        "own_max_alteration": s.own_max_alteration,
        "own_alteration_step": s.own_alteration_step,
        "target_max_alteration": s.target_max_alteration,
        "target_alteration_step": s.target_alteration_step,
        "own_port_max_alteration": s.own_port_max_alteration,
        "own_min_speed": s.own_min_speed,
        "own_speed_step": s.own_speed_step,
        "target_min_speed": s.target_min_speed,
        "target_speed_step": s.target_speed_step,
        "speed_cost": s.speed_cost,
        # speed levels are fractions of the ordered speed; without them the measured speed (article)
        "reference_speed": knots_to_mps(own_speed_kn) if s.changes_speed else 0.0,
        "speed_change_rate": IMO_STOPPING_DECELERATION,
        "head_on_sector": deg_to_rad(c.head_on_sector_deg),
        "overtaking_sector": deg_to_rad(c.overtaking_sector_deg),
        "apparent_alteration": deg_to_rad(c.apparent_alteration_deg),
        "apparent_speed_reduction": c.apparent_speed_reduction_pct / 100.0,
        "stand_on_release_range": nm_to_m(c.stand_on_release_range_nm),
        "hold_cost": deg_to_rad(c.hold_cost_deg),
        "release_lookahead": c.release_lookahead_s,
        "stand_on_action_time": c.stand_on_action_time_s,
        "stand_on_wait": c.stand_on_wait_s,
        "closing_alteration": deg_to_rad(c.closing_alteration_deg),
        "closing_hysteresis": nm_to_m(c.closing_hysteresis_nm),
        "departure_gain": nm_to_m(c.departure_gain_nm),
        "plan_hysteresis": nm_to_m(c.plan_hysteresis_nm),
        "safe_distance": nm_to_m(c.safe_distance_nm),
        "safe_distance_margin": nm_to_m(c.safe_distance_margin_nm),
        "safe_time": minutes_to_s(c.safe_time_min),
        "weight_distance": c.weights.distance,
        "weight_time": c.weights.time,
        "weight_range": c.weights.range,
        "decision_period": c.decision_period_s,
        "decision_horizon": minutes_to_s(c.decision_horizon_min),
        "reference_course": deg_to_rad(own_course_deg),
        "advance_time": c.advance_time_s,
        # -1: the controller's default for its rules (navgame.models.game.default_hysteresis)
        "hysteresis": -1.0 if c.hysteresis_nm is None else nm_to_m(c.hysteresis_nm),
        "robust_margin": nm_to_m(c.robust_margin_nm),
        "recourse_reaction": c.recourse_reaction_s,
        "recourse_range": nm_to_m(c.recourse_range_nm),
        "recourse_band": deg_to_rad(c.recourse_band_deg),
    }


def controller_model_parameters(scenario: Scenario) -> ControllerParameters:
    """The GameController's model parameters for ``scenario`` (what its FMU would run)."""
    return ControllerParameters.from_flat(controller_parameters(scenario),
                                          scenario.control.strategy_set or "custom")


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
        top, step = deg_to_rad(b.max_alteration_deg), deg_to_rad(b.alteration_step_deg)
    elif c is not None:
        top, step = strategy_progressions(c)[2:]
    else:
        top, step = STRATEGY_SETS["E"].target_max_alteration, STRATEGY_SETS["E"].target_alteration_step
    values = {
        "behaviour": BEHAVIOURS.index(scenario.behaviour_of(index)),
        "reference_course": deg_to_rad(target.course_deg),
        "max_alteration": top,
        "alteration_step": step,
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


def controller_wiring(control, n_targets: int, position: tuple[str, str, str]) -> tuple[list[Connection], list[Probe]]:
    """The controller's input connections (own course and speed and ``n_targets`` track slots
    from the tracker, the own position from ``position`` = (component, north, east variable))
    and the probes of its outputs, for a ``[control]`` table ``control``."""
    source, north, east = position
    connections = [Connection(TRACKER, "own.measured_course", CONTROLLER, "own.course"),
                   Connection(TRACKER, "own.measured_speed", CONTROLLER, "own.speed"),
                   Connection(source, north, CONTROLLER, "own.north"),
                   Connection(source, east, CONTROLLER, "own.east")]
    connections += [Connection(TRACKER, f"track[{k}].{v}", CONTROLLER, f"track[{k}].{v}")
                    for k in range(1, n_targets + 1) for v in TRACK_OUTPUTS]
    probes = [Probe(CONTROLLER, v) for v in CONTROLLER_OUTPUTS]
    per_slot = PREDICTION_OUTPUTS
    if control_strategies(control).changes_speed:
        probes += [Probe(CONTROLLER, v) for v in SPEED_OUTPUTS]
    if control.rules == "colregs":
        probes.append(Probe(CONTROLLER, "rules_set_aside"))
        per_slot += RULE_OUTPUTS
    elif control.algorithm == "G" and control.closing_confirmations > 0:
        per_slot += ("closing",)            # the targets G plays as pursuers
    probes += [Probe(CONTROLLER, f"track[{k}].{v}") for k in range(1, n_targets + 1) for v in per_slot]
    return connections, probes


def system_from_scenario(scenario: Scenario, *, capacity: int, with_tracker: bool = True) -> SystemDescription:
    """The co-simulation system of a scenario (see module docstring); the tracker and the
    controller get ``capacity`` slots, so ``InvalidInputError`` when there are more targets."""
    if len(scenario.targets) > capacity:
        raise InvalidInputError(f"{len(scenario.targets)} targets exceed the FMU capacity of "
                                f"{capacity} (use --max-targets)")
    names = scenario.target_names()
    components = [ComponentSpec(OWN, SHIP_MODELS[scenario.own_ship.model][0], _ship_start_values(
        scenario.own_ship, scenario.own_ship.speed_kn, 0.0, 0.0, scenario.own_ship.course_deg))]
    events = _manoeuvre_events(OWN, scenario.own_ship)
    for name, target in zip(names, scenario.targets):
        north, east = position_from_range_bearing(nm_to_m(target.distance_nm),
                                                  deg_to_rad(target.bearing_deg))
        components.append(ComponentSpec(name, SHIP_MODELS[target.model][0], _ship_start_values(
            target, target.speed_kn, float(north), float(east), target.course_deg)))
        events += _manoeuvre_events(name, target)
    probes = [Probe(OWN, v) for v in SHIP_OUTPUTS + _model_outputs(scenario.own_ship)]
    probes += [Probe(name, v) for name, target in zip(names, scenario.targets)
               for v in ("north", "east", "course") + _model_outputs(target)]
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
        inputs, outputs = controller_wiring(scenario.control, len(names), (OWN, "north", "east"))
        connections += inputs
        connections.append(Connection(CONTROLLER, "course_order", OWN, "course_order"))
        if control_strategies(scenario.control).changes_speed:
            # without speed levels the controller orders none (-1) and the ship keeps its speed
            connections.append(Connection(CONTROLLER, "speed_order", OWN, "speed_order"))
        probes += outputs
    extra_components, extra_connections, extra_probes = _behaviour_wiring(scenario, names)
    components += extra_components
    connections += extra_connections
    probes += extra_probes
    return SystemDescription(tuple(components), tuple(connections), tuple(sorted(events, key=lambda e: e.time)),
                             tuple(probes), scenario.simulation.step_s, scenario.simulation.n_steps)
