"""``ShipDynamics`` FMU: one ship's Nomoto yaw dynamics, rudder servo, PID autopilot, surge
response, kinematics.

The numerics are :class:`navgame.models.ship.NomotoShip`; this slave only maps FMI variables
onto it. Every parameter is SI; ``nomoto_gain``/``nomoto_time_constant`` at their default 0 mean
"scale the Mariner hull to ``speed``", ``speed_time_constant`` 0 the Mariner's surge time
constant at ``speed`` (docs/architecture.md §4). The input ``speed_order`` is the engine
telegraph in m/s; a negative value (its start, -1) is no order: the ship holds ``speed``, so a
host that leaves it unconnected gets the constant-speed ship of the article.
"""
from __future__ import annotations

import math

from navgame.fmus.base import NavgameSlave
from navgame.models.ship import (DEFAULT_ACCELERATION_LIMIT, DEFAULT_DECELERATION_LIMIT,
                                 DEFAULT_RUDDER_LIMIT, DEFAULT_RUDDER_RATE_LIMIT, MARINER_GAIN,
                                 MARINER_TIME_CONSTANT, STEERAGE_SPEED, NomotoShip, ShipParameters,
                                 ShipState, scaled_nomoto)
from navgame.models.units import knots_to_mps

PARAMETERS = (
    # name, start, unit, description
    ("speed", knots_to_mps(12.0), "m/s", "initial speed through water V, held while speed_order < 0"),
    ("initial_north", 0.0, "m", "initial north position in the local frame"),
    ("initial_east", 0.0, "m", "initial east position in the local frame"),
    ("initial_course", 0.0, "rad", "initial course/heading, clockwise from north"),
    ("nomoto_gain", 0.0, "1/s", "Nomoto gain K; 0 = Mariner hull scaled to speed"),
    ("nomoto_time_constant", 0.0, "s", "Nomoto time constant T; 0 = Mariner hull scaled to speed"),
    ("rudder_limit", DEFAULT_RUDDER_LIMIT, "rad", "rudder angle limit"),
    ("rudder_rate_limit", DEFAULT_RUDDER_RATE_LIMIT, "rad/s", "rudder rate limit"),
    ("autopilot_natural_frequency", 0.06, "rad/s", "closed-loop natural frequency of the autopilot"),
    ("autopilot_damping", 0.8, "1", "closed-loop relative damping of the autopilot"),
    ("internal_step", 0.1, "s", "fixed internal integration step; communication steps are multiples"),
    ("speed_time_constant", 0.0, "s", "surge time constant T_u; 0 = Mariner hull at speed (95 s at 15 kn)"),
    ("acceleration_limit", DEFAULT_ACCELERATION_LIMIT, "m/s2", "largest acceleration of the surge response"),
    ("deceleration_limit", DEFAULT_DECELERATION_LIMIT, "m/s2",
     "largest deceleration (default: the IMO stopping criterion's mean, 15 L from 15 kn)"),
)
OUTPUTS = (
    ("north", "m", "north position"),
    ("east", "m", "east position"),
    ("course", "rad", "course over ground in [0, 2 pi), clockwise from north"),
    ("yaw_rate", "rad/s", "yaw rate r, positive to starboard"),
    ("rudder_angle", "rad", "rudder angle delta, positive turns to starboard"),
    ("speed_over_ground", "m/s", "speed over ground (the actual speed)"),
)


class ShipDynamicsSlave(NavgameSlave):
    """FMI 2.0 co-simulation slave of one ship (own ship or encountered object)."""

    author = "navgame"
    description = "Ship with first-order Nomoto yaw dynamics, rudder servo and PID course autopilot"
    state_attributes = ("ship",)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.ship: NomotoShip | None = None
        for name, start, unit, text in PARAMETERS:
            # a natural frequency in rad/s is not a turn rate: no deg/s display unit
            display = None if name == "autopilot_natural_frequency" else "default"
            self.declare(name, "parameter", start, unit=unit, description=text, display_unit=display)
        self.vr_course_order = self.declare("course_order", "input", 0.0, unit="rad",
                                            description="ordered course for the autopilot")
        self.vr_speed_order = self.declare("speed_order", "input", -1.0, unit="m/s",
                                           description="ordered speed (engine telegraph); "
                                                       "negative = no order, hold the parameter speed")
        self.output_vrs = [self.declare(name, "output", 0.0, unit=unit, description=text)
                           for name, unit, text in OUTPUTS]

    def ship_parameters(self) -> ShipParameters:
        """The model parameters from the current FMU parameter values (validated)."""
        v = {name: float(self.value(name)) for name, *_ in PARAMETERS}
        for name, value in v.items():
            if not math.isfinite(value):
                raise ValueError(f"parameter {name} = {value!r} is not finite")
        if v["speed"] < 0:
            raise ValueError(f"parameter speed = {v['speed']!r} must be >= 0")
        gain, time_constant = v["nomoto_gain"], v["nomoto_time_constant"]
        if (gain == 0.0 or time_constant == 0.0) and v["speed"] > 0:
            scaled_gain, scaled_time = scaled_nomoto(v["speed"])
            gain = gain or scaled_gain
            time_constant = time_constant or scaled_time
        if v["speed"] < STEERAGE_SPEED:
            # below steerage speed the gains hold at the Mariner's speed (ShipParameters.nomoto_speed)
            gain = v["nomoto_gain"] or MARINER_GAIN
            time_constant = v["nomoto_time_constant"] or MARINER_TIME_CONSTANT
        return ShipParameters(speed=v["speed"], nomoto_gain=gain, nomoto_time_constant=time_constant,
                              rudder_limit=v["rudder_limit"], rudder_rate_limit=v["rudder_rate_limit"],
                              autopilot_natural_frequency=v["autopilot_natural_frequency"],
                              autopilot_damping=v["autopilot_damping"],
                              internal_step=v["internal_step"],
                              speed_time_constant=v["speed_time_constant"],
                              acceleration_limit=v["acceleration_limit"],
                              deceleration_limit=v["deceleration_limit"])

    def initialize_model(self) -> None:
        params = self.ship_parameters()
        state = ShipState(north=float(self.value("initial_north")),
                          east=float(self.value("initial_east")),
                          heading=float(self.value("initial_course")))
        self.ship = NomotoShip(params, state)
        self.publish()

    def publish(self) -> None:
        """Copy the model state to the output variables."""
        s = self.ship.state
        values = self._values
        for vr, value in zip(self.output_vrs, (s.north, s.east, s.heading, s.yaw_rate,
                                               s.rudder_angle, s.speed)):
            values[vr] = value

    def step(self, current_time: float, step_size: float) -> None:
        order = float(self._values[self.vr_speed_order])
        self.ship.advance(step_size, float(self._values[self.vr_course_order]),
                          self.ship.params.speed if order < 0.0 else order)
        self.publish()
