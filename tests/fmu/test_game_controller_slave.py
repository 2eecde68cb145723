"""GameController slave class instantiated directly (no FMI transport)."""
import math
import pickle

import numpy as np
import pytest

from navgame.fmus.game_controller_slave import GameControllerSlave
from navgame.models.game import ControllerParameters, decide
from navgame.models.risk import TrackedSituation
from navgame.models.strategies import strategy_set
from navgame.models.units import knots_to_mps, nm_to_m

OWN = {"own.course": 0.0, "own.speed": knots_to_mps(12.0), "own.north": 100.0, "own.east": -50.0}
HEAD_ON = {"range": nm_to_m(6.0), "bearing": 0.0, "course": math.pi, "speed": knots_to_mps(12.0)}
CROSSING = {"range": nm_to_m(5.0), "bearing": math.radians(45.0), "course": math.radians(270.0),
            "speed": knots_to_mps(10.0)}
OUTPUTS_REAL = ("course_order", "course_alteration", "game_value", "max_risk")
OUTPUTS_INT = ("most_dangerous_target", "fallback_level", "decision_count")


class Harness:
    """A slave with name-based set/get through the bulk FMI accessors."""

    def __init__(self, **params):
        self.slave = GameControllerSlave(instance_name="gc")
        self.vr = {v.name: vr for vr, v in self.slave.vars.items()}
        self.kind = {v.name: type(v).__name__ for v in self.slave.vars.values()}
        self.set(params)

    def set(self, values):
        for name, value in values.items():
            setter = {"Real": self.slave.set_real, "Integer": self.slave.set_integer,
                      "Boolean": self.slave.set_boolean}[self.kind[name]]
            setter([self.vr[name]], [value])

    def set_track(self, slot, status, **fields):
        self.slave.set_integer([self.vr[f"track[{slot}].status"]], [status])
        for name, value in fields.items():
            self.slave.set_real([self.vr[f"track[{slot}].{name}"]], [value])

    def get(self, name):
        getter = {"Real": self.slave.get_real, "Integer": self.slave.get_integer,
                  "Boolean": self.slave.get_boolean}[self.kind[name]]
        return getter([self.vr[name]])[0]

    def outputs(self):
        return tuple(self.get(n) for n in OUTPUTS_REAL + OUTPUTS_INT + ("acceptable",))

    def initialise(self):
        self.slave.setup_experiment(0.0, None, None)
        self.slave.enter_initialization_mode()
        self.slave.exit_initialization_mode()
        return self


def _ready(**params):
    h = Harness(**params).initialise()
    h.set(OWN)
    return h


def _model_situation(*tracks):
    n, e = OWN["own.north"], OWN["own.east"]
    return TrackedSituation(
        n, e, OWN["own.speed"], OWN["own.course"],
        [n + t["range"] * math.cos(t["bearing"]) for t in tracks],
        [e + t["range"] * math.sin(t["bearing"]) for t in tracks],
        [t["speed"] for t in tracks], [t["course"] for t in tracks])


def test_variables_names_types_and_capacity():
    h = Harness()
    assert GameControllerSlave.capacity == 20
    for k in (1, 20):
        assert h.kind[f"track[{k}].status"] == "Integer"
        for field in ("range", "bearing", "course", "speed", "dcpa", "tcpa", "north", "east"):
            assert h.kind[f"track[{k}].{field}"] == "Real"
    assert "track[21].status" not in h.vr
    assert h.kind["acceptable"] == "Boolean" and h.kind["algorithm"] == "Integer"
    assert {h.kind[n] for n in OUTPUTS_INT} == {"Integer"}
    units = {h.slave.vars[vr].name: unit for vr, (unit, _) in h.slave._units.items()}
    assert units["course_order"] == "rad" and units["safe_distance"] == "m"
    assert units["own.speed"] == "m/s" and units["track[3].tcpa"] == "s"


def test_outputs_are_the_model_decision_with_slot_numbers():
    h = _ready(algorithm=0, selection=0)
    h.set_track(7, 2, **HEAD_ON)
    h.set_track(3, 3, **CROSSING)                 # coasting counts
    h.set_track(5, 1, **HEAD_ON)                  # acquiring: ignored
    h.set_track(9, 4, **CROSSING)                 # lost: ignored
    assert h.slave.do_step(0.0, 1.0)
    d = decide(_model_situation(CROSSING, HEAD_ON), ControllerParameters())   # slots 3, 7 in order
    assert h.get("course_order") == pytest.approx(d.course_order, abs=1e-15)
    assert h.get("course_alteration") == pytest.approx(d.course_alteration, abs=1e-15)
    assert h.get("game_value") == pytest.approx(d.game_value, rel=1e-12)
    assert h.get("max_risk") == pytest.approx(d.max_risk, rel=1e-12)
    assert h.get("most_dangerous_target") == (3, 7)[d.most_dangerous]
    assert h.get("acceptable") == d.acceptable and h.get("fallback_level") == d.fallback_level
    assert h.get("decision_count") == 1


def test_non_game_parameter_and_custom_strategies_reach_the_model():
    h = _ready(algorithm=1, selection=1, own_max_alteration=math.radians(60),
               own_alteration_step=math.radians(20), target_max_alteration=math.radians(30),
               target_alteration_step=math.radians(30), reference_course=math.radians(10))
    h.set_track(1, 2, **CROSSING)
    assert h.slave.do_step(0.0, 1.0)
    params = ControllerParameters(algorithm="NG", selection="min-risk",
                                  strategies=strategy_set("C"), reference_course=math.radians(10))
    d = decide(_model_situation(CROSSING), params)
    assert h.get("course_order") == pytest.approx(d.course_order, abs=1e-12)
    assert h.get("game_value") == pytest.approx(d.game_value, rel=1e-9)


def test_decides_at_period_boundaries_and_holds_in_between():
    h = _ready(decision_period=60.0)
    assert h.get("course_order") == 0.0 and h.get("decision_count") == 0
    counts, orders = [], []
    for i in range(0, 19):
        t = 10.0 * i
        if t == 30.0:
            h.set_track(1, 2, **HEAD_ON)          # threat appears between decisions
        assert h.slave.do_step(t, 10.0)
        counts.append(h.get("decision_count"))
        orders.append(h.get("course_order"))
    assert counts == [1] * 6 + [2] * 6 + [3] * 6 + [4]
    assert orders[:6] == [0.0] * 6                # held until the decision at 60 s
    assert orders[6] > 0.0 and len(set(orders[6:])) == 1


def test_reference_course_is_the_order_before_the_first_decision():
    h = _ready(reference_course=math.radians(45.0))
    assert h.get("course_order") == pytest.approx(math.radians(45.0))


def test_nan_input_gives_false_and_a_log_message():
    h = _ready()
    h.set_track(4, 2, **{**HEAD_ON, "bearing": float("nan")})
    assert h.slave.do_step(0.0, 1.0) is False
    assert "track[4].bearing" in h.slave.log_queue[-1].msg
    assert "not finite" in h.slave.log_queue[-1].msg


def test_unknown_track_status_and_negative_range_are_refused():
    h = _ready()
    h.set_track(2, 9, **HEAD_ON)
    assert h.slave.do_step(0.0, 1.0) is False
    assert "track[2].status" in h.slave.log_queue[-1].msg
    h = _ready()
    h.set_track(6, 2, **{**HEAD_ON, "range": -5.0})
    assert h.slave.do_step(0.0, 1.0) is False
    assert "track[6].range" in h.slave.log_queue[-1].msg


@pytest.mark.parametrize("name,value", [("algorithm", 2), ("selection", -1),
                                        ("own_alteration_step", 0.0),
                                        ("target_max_alteration", 0.123),
                                        ("weight_range", 2.0), ("safe_distance", 0.0),
                                        ("decision_period", float("nan"))])
def test_invalid_parameter_is_logged_and_refused(name, value):
    h = Harness(**{name: value})
    h.slave.enter_initialization_mode()
    with pytest.raises(ValueError):
        h.slave.exit_initialization_mode()
    assert name in h.slave.log_queue[-1].msg
    assert h.slave.do_step(0.0, 1.0) is False


def test_state_round_trip_reproduces_the_continuation_exactly():
    h = _ready(decision_period=30.0)
    h.set_track(2, 2, **HEAD_ON)
    for i in range(5):
        h.slave.do_step(10.0 * i, 10.0)
    blob = h.slave._fmu_state_to_bytes(h.slave._get_fmu_state())

    def continuation():
        rows = []
        for i in range(5, 15):
            h.set_track(2, 2, **{**HEAD_ON, "range": HEAD_ON["range"] - 200.0 * i})
            assert h.slave.do_step(10.0 * i, 10.0)
            rows.append(h.outputs())
        return rows

    first = continuation()
    h.slave._set_fmu_state(h.slave._fmu_state_from_bytes(blob))
    assert h.get("decision_count") == 2
    second = continuation()
    assert first == second
    decision_count = (OUTPUTS_REAL + OUTPUTS_INT).index("decision_count")
    assert first[-1][decision_count] == 5                 # decisions at 0, 30, ..., 120 s
    assert isinstance(pickle.loads(blob), dict)


def test_state_restore_rewinds_the_decision_grid():
    h = _ready(decision_period=60.0)
    h.slave.do_step(0.0, 30.0)
    state = h.slave._get_fmu_state()
    h.slave.do_step(30.0, 30.0)
    h.slave.do_step(60.0, 30.0)
    assert h.get("decision_count") == 2
    h.slave._set_fmu_state(state)
    assert h.get("decision_count") == 1 and h.slave.controller.decision_count == 1
    h.slave.do_step(30.0, 30.0)
    assert h.get("decision_count") == 1


def test_model_description_is_calculated_and_discrete_where_it_must_be():
    xml = Harness().slave.to_xml()
    for sv in xml.find("ModelVariables"):
        if sv.get("causality") == "output":      # published by initialize_model; Booleans
            assert sv.get("initial") == ("exact" if sv.find("Boolean") is not None else "calculated")
        if sv.find("Integer") is not None or sv.find("Boolean") is not None:
            assert sv.get("variability") in ("discrete", "fixed")
    assert np.isin(["rad", "m", "s", "m/s"],
                   [u.get("name") for u in xml.find("UnitDefinitions")]).all()
