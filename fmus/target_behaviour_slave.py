"""``TargetBehaviour`` FMU: the course orders of one target ship (keep course, COLREGs, worst case, random).

The numerics are :class:`navgame.models.behaviour.TargetBehaviour`; this slave maps FMI variables
onto it. One instance per target: its ``course_order`` output drives that target's
``ShipDynamics.course_order``.

Variables (SI):

* inputs ``own.north``, ``own.east``, ``own.course``, ``own.speed`` (the own ship, true: a target
  sees it by eye, radar and AIS) and ``ship.north``, ``ship.east``, ``ship.course``,
  ``ship.speed`` (this target's own ShipDynamics outputs);
* parameters ``behaviour`` (Integer: 0 keep-course, 1 colregs, 2 adversarial, 3 random),
  ``reference_course``, the target strategy set ``max_alteration``/``alteration_step``, D_s,
  T_s and the weights of eq. (6), ``decision_period``, ``decision_horizon``,
  ``assessment_range``, ``stand_on_release_range``, ``random_mean_interval`` and ``seed``;
* outputs ``course_order``, ``course_alteration`` (rad), ``encounter`` (Integer, the COLREG
  encounter from this target's point of view: 0 none, 1 head-on, 2 crossing give-way,
  3 crossing stand-on, 4 overtaking, 5 overtaken) and ``decision_count`` (Integer).

The order is taken from the inputs at the start of a step and holds over it.
"""
from __future__ import annotations

import math

from pythonfmu.variables import Integer

from navgame.fmus.base import NavgameSlave
from navgame.models.behaviour import BEHAVIOURS, BehaviourParameters, ShipKinematics, TargetBehaviour
from navgame.models.risk import RiskWeights
from navgame.models.units import minutes_to_s, nm_to_m

REAL_PARAMETERS = (
    # name, start, unit, description
    ("reference_course", 0.0, "rad", "the target's planned course psi_k; alterations are from it"),
    ("max_alteration", math.radians(60.0), "rad", "largest alteration either way (strategy set)"),
    ("alteration_step", math.radians(5.0), "rad", "step of the alterations -max ... max"),
    ("safe_distance", nm_to_m(1.0), "m", "safe passing distance D_s"),
    ("safe_time", minutes_to_s(6.0), "s", "safe time T_s of eq. (6)"),
    ("weight_distance", 0.4, "1", "weight c_d of DCPA in eq. (6)"),
    ("weight_time", 0.4, "1", "weight c_t of TCPA in eq. (6)"),
    ("weight_range", 0.5, "1", "weight c of the range in eq. (6)"),
    ("decision_period", 60.0, "s", "time between decisions (colregs, adversarial)"),
    ("decision_horizon", minutes_to_s(20.0), "s", "risk of collision only for TCPA up to this"),
    ("assessment_range", nm_to_m(8.0), "m", "colregs: the encounter is assessed within this range"),
    ("stand_on_release_range", nm_to_m(2.0), "m",
     "colregs: a stand-on vessel acts (Rule 17(b)) when closer than this with risk of collision"),
    ("random_mean_interval", 600.0, "s", "random: mean time between alterations"),
)
INPUTS = (
    ("own.north", "m", "own ship north position"),
    ("own.east", "m", "own ship east position"),
    ("own.course", "rad", "own ship course over ground"),
    ("own.speed", "m/s", "own ship speed over ground"),
    ("ship.north", "m", "this target's north position"),
    ("ship.east", "m", "this target's east position"),
    ("ship.course", "rad", "this target's course over ground"),
    ("ship.speed", "m/s", "this target's speed over ground"),
)


class TargetBehaviourSlave(NavgameSlave):
    """FMI 2.0 co-simulation slave of one target ship's steering behaviour."""

    author = "navgame"
    description = ("Target ship behaviour: keep course, COLREGs Rules 13-17, worst case of the "
                   "own ship's game (adversarial) or seeded random alterations")
    state_attributes = ("behaviour_model",)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.behaviour_model: TargetBehaviour | None = None
        self.declare("behaviour", "parameter", 0, kind=Integer,
                     description="0 keep-course, 1 colregs, 2 adversarial, 3 random")
        for name, start, unit, text in REAL_PARAMETERS:
            self.declare(name, "parameter", start, unit=unit, description=text)
        self.declare("seed", "parameter", 1, kind=Integer,
                     description="seed of the random behaviour's generator (PCG64)")
        self.vr_inputs = [self.declare(name, "input", 0.0, unit=unit, description=text)
                          for name, unit, text in INPUTS]
        out = self.declare
        self.vr_course_order = out("course_order", "output", 0.0, unit="rad",
                                   description="ordered course, reference course + alteration")
        self.vr_alteration = out("course_alteration", "output", 0.0, unit="rad",
                                 description="present alteration from the reference course")
        self.vr_encounter = out("encounter", "output", 0, kind=Integer,
                                description="COLREG encounter seen by this target: 0 none, 1 head-on, "
                                            "2 crossing give-way, 3 crossing stand-on, 4 overtaking, "
                                            "5 overtaken")
        self.vr_decisions = out("decision_count", "output", 0, kind=Integer,
                                description="decisions or random alterations so far")

    def behaviour_parameters(self) -> BehaviourParameters:
        """Validated model parameters from the FMU parameters (``ValueError`` names the field)."""
        kind = int(self.value("behaviour"))
        if kind not in range(len(BEHAVIOURS)):
            raise ValueError(f"behaviour = {kind}: must be 0 (keep-course), 1 (colregs), "
                             "2 (adversarial) or 3 (random)")
        real = {name: float(self.value(name)) for name, *_ in REAL_PARAMETERS}
        weights = RiskWeights(real.pop("weight_distance"), real.pop("weight_time"),
                              real.pop("weight_range"))
        return BehaviourParameters(behaviour=BEHAVIOURS[kind], weights=weights,
                                   seed=int(self.value("seed")), **real)

    def initialize_model(self) -> None:
        self.behaviour_model = TargetBehaviour(self.behaviour_parameters())
        self.publish()

    def step(self, current_time: float, step_size: float) -> None:
        values = self._values
        own_n, own_e, own_c, own_s, n, e, c, s = (float(values[vr]) for vr in self.vr_inputs)
        self.behaviour_model.update(current_time, ShipKinematics(n, e, c, s),
                                    ShipKinematics(own_n, own_e, own_c, own_s))
        self.publish()

    def publish(self) -> None:
        """Copy the model's order, alteration, encounter and decision count to the outputs."""
        values = self._values
        model = self.behaviour_model
        values[self.vr_course_order] = model.course_order
        values[self.vr_alteration] = model.alteration
        values[self.vr_encounter] = int(model.encounter)
        values[self.vr_decisions] = model.decision_count
