"""Fuzz driver: hypothesis-generated FMI call sequences against one navgame FMU through fmpy.

Run as a script, one process per FMU type (``tests/integration/test_fuzz_fmus.py`` does), so
that a crash of the host process shows up as an exit status instead of killing pytest::

    python fuzz_fmu_driver.py ShipDynamics path/to/ShipDynamics.fmu --examples 200 \
        --report report.json

Every case (one hypothesis example) instantiates the FMU with fmpy's ``FMU2Slave`` (under
any instance name, ``%`` directives included: the FMU's log messages are printf formats that
fmpy's logger proxy formats, as navgame's FmuComponent does), sets any
subset of its parameters to any value (defaults, plausible values, out-of-range, zero,
negative, huge, NaN, infinite; Integer parameters anywhere in int32), leaves initialisation
mode, then makes several ``doStep`` calls of varying size (mostly valid sizes, some zero,
negative, NaN, infinite or not a multiple of the internal step) with a plausible scene of
inputs in which any few inputs are replaced by any value (any float, any int32, any Boolean).
Some cases end with FMU-state calls (a get/serialise/deserialise/set round trip, or
deserialising damaged bytes) or with a get/set call naming no variable. Properties checked on every call:

* the process survives (checked by the caller through the exit status);
* every FMI call returns OK/warning or raises ``FMICallException`` (a non-OK status) -- any
  other exception out of fmpy fails the case;
* a refused call leaves at least one message in the FMU's log (it explains itself);
* after every successful ``exitInitializationMode``, ``doStep`` and ``setFMUstate`` all Real
  outputs are finite and the Integer outputs are in their documented ranges;
* a ``doStep`` after a refused initialisation is refused too (never OK on a broken instance);
* a state round trip restores the outputs exactly;
* a get/set of a value reference that names no variable is refused, and the instance still
  answers afterwards;
* ``fmi2FreeInstance`` is safe after anything above.

A case that takes longer than ``--case-timeout`` seconds dumps the tracebacks and ends the
process (``faulthandler``): a hang is a failure too. The file named by ``--current`` holds the
case being run, so a crash can be reproduced from it. The JSON report holds the counts.
"""
from __future__ import annotations

import argparse
import os
import ctypes
import faulthandler
import json
import math
import sys
import time
import traceback

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

INT32 = (-2 ** 31, 2 ** 31 - 1)
TWO_PI = 2.0 * math.pi
SPECIAL_FLOATS = (math.nan, math.inf, -math.inf, 0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e-12,
                  -1.0, 1e12, -1e12, 1e300, -1e300, 1.7976931348623157e308,
                  -1.7976931348623157e308, 2.0 ** 53)
#: Plausible magnitudes by unit, for values that should reach deep into the model.
PLAUSIBLE = {"m": (-3e4, 3e4), "rad": (-7.0, 7.0), "m/s": (0.0, 30.0), "s": (0.0, 3600.0),
             "rad/s": (0.0, 1.0), "1/s": (0.0, 1.0), "m2/s3": (0.0, 1.0), "1": (0.0, 2.0)}


def weighted(*branches):
    """``(weight, strategy)`` pairs -> one strategy choosing a branch with those odds."""
    table = [strategy for weight, strategy in branches for _ in range(weight)]
    return st.integers(0, len(table) - 1).flatmap(lambda i: table[i])


any_real = st.one_of(st.sampled_from(SPECIAL_FLOATS),
                     st.floats(allow_nan=True, allow_infinity=True))
any_int = st.one_of(st.integers(-3, 30), st.sampled_from(INT32), st.integers(*INT32))
#: Communication step sizes: mostly valid multiples of 0.1 s, some any size, some refused.
step_sizes = weighted(
    (6, st.sampled_from((0.1, 0.5, 1.0, 2.5, 5.0, 10.0, 60.0))),
    (2, st.integers(1, 6000).map(lambda n: n / 10.0)),
    (1, st.floats(1e-3, 600.0)),
    (1, st.sampled_from((0.0, -1.0, 1e-9, 0.05, 1e9, 1e300, math.nan, math.inf, -math.inf))))


def plausible(unit):
    low, high = PLAUSIBLE.get(unit or "1", (0.0, 2.0))
    return st.floats(low, high)


class Model:
    """Variables of one FMU from its model description, and the strategies for them."""

    def __init__(self, md):
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.parameters = [v for v in md.modelVariables if v.causality == "parameter"]
        self.inputs = [v for v in md.modelVariables if v.causality == "input"]
        self.outputs = {kind: [v for v in md.modelVariables
                               if v.causality == "output" and v.type == kind]
                        for kind in ("Real", "Integer", "Boolean")}
        self.capacity = sum(1 for v in self.inputs if v.name.endswith("].north")
                            and v.name.startswith(("target[", "track[")))

    def value_of(self, var, wild: bool):
        """Strategy for a value of ``var``: its start, plausible, or (``wild``) anything."""
        if var.type == "Boolean":
            return st.booleans()
        if var.type == "Integer":
            start = int(var.start) if var.start is not None else 0
            return any_int if wild else st.one_of(st.just(start), st.integers(0, 4))
        start = float(var.start) if var.start is not None else 0.0
        tame = st.one_of(st.just(start), plausible(var.unit),
                         st.floats(0.0, 10.0).map(lambda f, s=start: s * f))
        return weighted((1, tame), (2, any_real)) if wild else tame


# -- the plausible scene of inputs, per model ---------------------------------------------------
@st.composite
def ship_scene(draw, model):
    return {"course_order": draw(st.floats(-7.0, 7.0))}


@st.composite
def tracker_scene(draw, model):
    scene = {"own.north": draw(st.floats(-2e4, 2e4)), "own.east": draw(st.floats(-2e4, 2e4)),
             "own.course": draw(st.floats(0.0, TWO_PI)), "own.speed": draw(st.floats(0.0, 15.0))}
    present = draw(st.integers(0, model.capacity))
    for k in range(1, model.capacity + 1):
        scene[f"target[{k}].present"] = k <= present
        if k <= present:
            distance = draw(st.floats(1.0, 3e4))
            bearing = draw(st.floats(0.0, TWO_PI))
            scene[f"target[{k}].north"] = scene["own.north"] + distance * math.cos(bearing)
            scene[f"target[{k}].east"] = scene["own.east"] + distance * math.sin(bearing)
    return scene


@st.composite
def controller_scene(draw, model):
    scene = {"own.north": draw(st.floats(-2e4, 2e4)), "own.east": draw(st.floats(-2e4, 2e4)),
             "own.course": draw(st.floats(0.0, TWO_PI)), "own.speed": draw(st.floats(0.0, 15.0))}
    tracked = draw(st.integers(0, model.capacity))
    for k in range(1, tracked + 1):
        scene[f"track[{k}].status"] = draw(st.sampled_from((2, 2, 2, 3, 0, 1, 4)))
        scene[f"track[{k}].range"] = draw(st.floats(0.0, 3e4))
        scene[f"track[{k}].bearing"] = draw(st.floats(0.0, TWO_PI))
        scene[f"track[{k}].course"] = draw(st.floats(0.0, TWO_PI))
        scene[f"track[{k}].speed"] = draw(st.floats(0.0, 15.0))
        scene[f"track[{k}].dcpa"] = draw(st.floats(0.0, 3e4))
        scene[f"track[{k}].tcpa"] = draw(st.floats(0.0, 3600.0))
    return scene


@st.composite
def behaviour_scene(draw, model):
    scene = {}
    for ship in ("own", "ship"):
        scene.update({f"{ship}.north": draw(st.floats(-2e4, 2e4)), f"{ship}.east": draw(st.floats(-2e4, 2e4)),
                      f"{ship}.course": draw(st.floats(0.0, TWO_PI)), f"{ship}.speed": draw(st.floats(0.0, 15.0))})
    return scene


@st.composite
def mmg_ship_scene(draw, model):
    return {"course_order": draw(st.floats(-7.0, 7.0)),
            "speed_order": draw(st.one_of(st.just(-1.0), st.floats(0.0, 10.0)))}


SCENES = {"ShipDynamics": ship_scene, "ShipDynamicsMMG": mmg_ship_scene, "ArpaTracker": tracker_scene,
          "GameController": controller_scene, "TargetBehaviour": behaviour_scene}


@st.composite
def assignments(draw, model, variables, max_size, wild):
    """Up to ``max_size`` (name, value) pairs for distinct ``variables``."""
    chosen = draw(st.lists(st.sampled_from(variables), unique_by=lambda v: v.name,
                           min_size=1, max_size=max_size))
    return {v.name: draw(model.value_of(v, wild)) for v in chosen}


@st.composite
def progression(draw):
    """GameController strategy progressions ``max = n * step`` with any n (many strategies)."""
    n = draw(st.one_of(st.integers(0, 40), st.integers(0, 10 ** 7)))
    step = draw(st.one_of(st.floats(1e-9, math.pi), st.sampled_from((1e-300, 5e-324))))
    side = draw(st.sampled_from(("own", "target")))
    return {f"{side}_max_alteration": n * step, f"{side}_alteration_step": step}


STATE_OPERATIONS = ("none", "none", "round_trip", "damaged_bytes", "bad_reference")
#: Value-reference calls with a reference that names no variable: (function, n) is the n-th
#: reference past the last variable for n < 2^31, else n itself (negative as a C int).
BAD_REFERENCES = st.tuples(st.sampled_from(("getReal", "setReal", "getInteger", "setInteger",
                                            "getBoolean", "setBoolean", "getString")),
                           st.sampled_from((0, 1, 1000, 2 ** 31 - 1000, 2 ** 31, 2 ** 32 - 1)))


@st.composite
def cases(draw, model, name):
    # the FMU-state and bad-reference operations first: drawn after the parameters and the
    # scene, their mix followed the FMU's variable list (two more GameController parameters left
    # one damaged state in 400 cases)
    state = draw(st.sampled_from(STATE_OPERATIONS))
    damage = draw(st.one_of(st.binary(max_size=64), st.tuples(st.integers(0, 10 ** 6),
                                                              st.integers(0, 255))))
    bad_reference = draw(BAD_REFERENCES)
    params = draw(weighted(
        (2, st.just({})),
        (2, assignments(model, model.parameters, 3, wild=False)),
        (3, assignments(model, model.parameters, 3, wild=True))))
    if name == "GameController" and draw(st.integers(0, 3)) == 0:
        params.update(draw(progression()))
    if name == "TargetBehaviour" and "behaviour" not in params:
        params["behaviour"] = draw(st.integers(0, 3))            # every behaviour, not only 0
    start_time = draw(st.one_of(st.just(0.0), st.floats(0.0, 1e5)))
    scene = draw(SCENES[name](model))
    changes = weighted((1, st.just({})), (1, assignments(model, model.inputs, 3, wild=True)))
    steps = draw(st.lists(st.tuples(step_sizes, changes), min_size=1, max_size=6))
    instance_name = draw(weighted((3, st.just("fuzz")),
                                  (1, st.text(st.sampled_from("%sdnpx*.-_ 0é"), max_size=12)),
                                  (1, st.text(max_size=12))))
    return {"instance_name": instance_name, "parameters": params, "start_time": start_time,
            "scene": scene, "steps": steps, "state": state, "damage": damage,
            "bad_reference": bad_reference}


# -- running one case --------------------------------------------------------------------------
class Counts:
    def __init__(self):
        self.cases = self.fmi_calls = self.init_refused = self.instantiate_refused = 0
        self.steps_ok = self.steps_refused = self.outputs_checked = 0
        self.state_round_trips = self.damaged_states = self.damaged_states_refused = 0
        self.bad_references_refused = 0
        self.slowest: list[tuple[float, str]] = []     # (seconds, case), the 3 slowest

    def timed(self, seconds: float, case) -> None:
        self.slowest = sorted(self.slowest + [(seconds, repr(case)[:400])], reverse=True)[:3]


class Driver:
    def __init__(self, name, fmu_path, current_path):
        self.name = name
        self.unzip = extract(fmu_path)
        self.md = read_model_description(fmu_path, validate=True)
        self.model = Model(self.md)
        self.counts = Counts()
        self.current_path = current_path
        self.messages: list[str] = []
        self.callbacks = self._callbacks()
        # A host loads an FMU's library once: this never-instantiated slave keeps it loaded
        # while the cases' slaves load and free it (fmpy's freeInstance unloads the library).
        self._pin = self._slave("pin")
        self._warm_up()

    def _warm_up(self):
        """One default instance before the timed cases: the first instantiation imports the
        FMU's Python code (numpy, scipy, python-control), which must not count as a hang."""
        slave = self._slave("warm_up")
        slave.instantiate(callbacks=self.callbacks, loggingOn=True)
        slave.setupExperiment(None, 0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.terminate()
        slave.freeInstance()

    def _callbacks(self):
        messages = self.messages

        def logger(env, instance, status, category, message):
            messages.append(message.decode("utf-8", "replace") if message else "")

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(ctypes.CDLL(None).calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(ctypes.CDLL(None).free)
        # As fmpy's default callbacks and navgame's FmuComponent do: the message is a printf
        # format (FMI 2.0), formatted by fmpy's C proxy before it reaches the logger.
        addLoggerProxy(ctypes.byref(callbacks))
        return callbacks

    def _slave(self, instance_name):
        return FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                         modelIdentifier=self.md.coSimulation.modelIdentifier,
                         instanceName=instance_name)

    def _set(self, slave, values: dict):
        by_type = {"Real": ([], []), "Integer": ([], []), "Boolean": ([], [])}
        for name, value in values.items():
            var = self.model.vars[name]
            vrs, vals = by_type[var.type]
            vrs.append(var.valueReference)
            vals.append(value)
        for kind, (vrs, vals) in by_type.items():
            if vrs:
                self._call(getattr(slave, f"set{kind}"), vrs, vals)

    def _call(self, function, *args):
        """One FMI call: OK/warning returns, a non-OK status raises FMICallException."""
        self.counts.fmi_calls += 1
        return function(*args)

    def _refused(self, before: int, what: str):
        assert len(self.messages) > before and any(self.messages[before:]), (
            f"{what} was refused without a log message")

    def read_outputs(self, slave):
        model = self.model
        reals = self._call(slave.getReal, [v.valueReference for v in model.outputs["Real"]])
        ints = []
        if model.outputs["Integer"]:
            ints = self._call(slave.getInteger, [v.valueReference for v in model.outputs["Integer"]])
        bools = []
        if model.outputs["Boolean"]:
            bools = self._call(slave.getBoolean, [v.valueReference for v in model.outputs["Boolean"]])
        return list(reals), list(ints), list(bools)

    def check_outputs(self, slave, params: dict, when: str):
        model = self.model
        reals, ints, bools = self.read_outputs(slave)
        bad = [(v.name, x) for v, x in zip(model.outputs["Real"], reals) if not math.isfinite(x)]
        assert not bad, f"non-finite Real output(s) with an OK status {when}: {bad[:5]}"
        self.counts.outputs_checked += len(reals) + len(ints) + len(bools)
        RANGE_CHECKS[self.name]({v.name: x for v, x in zip(model.outputs["Real"], reals)},
                                {v.name: x for v, x in zip(model.outputs["Integer"], ints)},
                                model, params, when)
        return reals, ints, bools

    def run_case(self, case):
        self.counts.cases += 1
        with open(self.current_path, "w") as handle:
            handle.write(repr(case))
        del self.messages[:]
        slave = self._slave(case["instance_name"])
        try:
            slave.instantiate(callbacks=self.callbacks, loggingOn=True)
        except Exception as exc:                   # fmpy: fmi2Instantiate returned NULL
            assert "Failed to instantiate" in str(exc), exc
            self.counts.instantiate_refused += 1
            return
        try:
            self._run(slave, case)
        finally:
            slave.freeInstance()

    def _run(self, slave, case):
        t = case["start_time"]
        self._call(slave.setupExperiment, None, t)
        self._call(slave.enterInitializationMode)
        self._set(slave, case["parameters"])
        self._set(slave, case["scene"])
        before = len(self.messages)
        try:
            self._call(slave.exitInitializationMode)
        except FMICallException:
            self.counts.init_refused += 1
            self._refused(before, "exitInitializationMode")
            try:
                self._call(slave.doStep, t, 1.0)
            except FMICallException:
                return
            raise AssertionError("doStep returned OK after a refused initialisation")
        self.check_outputs(slave, case["parameters"], "after initialisation")
        for i, (size, changes) in enumerate(case["steps"]):
            self._set(slave, {**case["scene"], **changes})
            before = len(self.messages)
            try:
                self._call(slave.doStep, t, size)
            except FMICallException:
                self.counts.steps_refused += 1
                self._refused(before, f"doStep({t!r}, {size!r})")
                return
            self.counts.steps_ok += 1
            self.check_outputs(slave, case["parameters"], f"after doStep {i + 1} ({t!r}, {size!r})")
            if math.isfinite(size) and size > 0:
                t += size
        if case["state"] == "round_trip":
            self._round_trip(slave, case, t)
        elif case["state"] == "damaged_bytes":
            self._damaged_state(slave, case)
            return
        elif case["state"] == "bad_reference":
            self._bad_reference(slave, case, t)
            return
        self._call(slave.terminate)

    def _bad_reference(self, slave, case, t):
        """A call naming no variable is refused; the instance still answers afterwards."""
        function, offset = case["bad_reference"]
        vr = len(self.md.modelVariables) + offset if offset < 2 ** 31 else offset
        args = ([vr], [1.0 if "Real" in function else 1]) if function.startswith("set") else ([vr],)
        before = len(self.messages)
        try:
            self._call(getattr(slave, function), *args)
        except FMICallException:
            self.counts.bad_references_refused += 1
            self._refused(before, f"{function}([{vr}])")
        else:
            raise AssertionError(f"{function}([{vr}]) returned OK for a reference to no variable")
        try:
            self._call(slave.doStep, t, 1.0)
        except FMICallException:
            return
        self.check_outputs(slave, case["parameters"], "after a refused bad reference")

    def _round_trip(self, slave, case, t):
        state = self._call(slave.getFMUstate)
        blob = self._call(slave.serializeFMUstate, state)
        saved = self.read_outputs(slave)
        self._set(slave, case["scene"])
        try:
            self._call(slave.doStep, t, 1.0)          # move on (or be refused), then go back
        except FMICallException:
            pass
        restored = self._call(slave.deSerializeFMUstate, blob)
        self._call(slave.setFMUstate, restored)
        self._call(slave.freeFMUstate, state)
        after = self.check_outputs(slave, case["parameters"], "after a state round trip")
        assert _same(after, saved), f"state round trip changed the outputs: {saved} -> {after}"
        self.counts.state_round_trips += 1

    def _damaged_state(self, slave, case):
        """Deserialise damaged bytes: refused at deserialisation or at setFMUstate, never a crash."""
        damage = case["damage"]
        if isinstance(damage, bytes):
            blob = damage
        else:                                # a real state with one byte changed, or truncated
            state = self._call(slave.getFMUstate)
            blob = bytearray(self._call(slave.serializeFMUstate, state))
            self._call(slave.freeFMUstate, state)
            position, value = damage
            if position % 2:
                del blob[position % len(blob):]
            else:
                blob[position % len(blob)] = value
            blob = bytes(blob)
        self.counts.damaged_states += 1
        before = len(self.messages)
        try:
            state = self._call(slave.deSerializeFMUstate, blob)
            self._call(slave.setFMUstate, state)
        except FMICallException:
            self.counts.damaged_states_refused += 1
            self._refused(before, "setting a damaged FMU state")
            return
        # accepted (a change that still unpickles to a state): it must still be a sane one
        self.check_outputs(slave, case["parameters"], "after setting a damaged state")


def _same(a, b) -> bool:
    return all(len(x) == len(y) and all(p == q or (p != p and q != q) for p, q in zip(x, y))
               for x, y in zip(a, b))


# -- range checks of the outputs, per model ------------------------------------------------
def _ship_ranges(real, ints, model, params, when):
    assert 0.0 <= real["course"] < TWO_PI + 1e-12, f"course {real['course']!r} {when}"
    limit = params.get("rudder_limit", float(model.vars["rudder_limit"].start))
    assert abs(real["rudder_angle"]) <= limit + 1e-12, f"rudder {real['rudder_angle']!r} {when}"


def _tracker_ranges(real, ints, model, params, when):
    for k in range(1, model.capacity + 1):
        status = ints[f"track[{k}].status"]
        assert 0 <= status <= 4, f"track[{k}].status = {status} {when}"
        for field in ("range", "speed", "dcpa", "tcpa"):
            assert real[f"track[{k}].{field}"] >= 0.0, f"track[{k}].{field} < 0 {when}"
    assert real["own.measured_speed"] >= 0.0, f"own.measured_speed < 0 {when}"


def _controller_ranges(real, ints, model, params, when):
    assert 0 <= ints["most_dangerous_target"] <= model.capacity, f"{ints} {when}"
    assert ints["fallback_level"] in (0, 1, 2), f"{ints} {when}"
    assert ints["decision_count"] >= 0, f"{ints} {when}"
    assert 0.0 <= real["course_order"] < TWO_PI + 1e-12, f"course_order {real} {when}"
    assert real["max_risk"] >= 0.0 and real["game_value"] >= 0.0, f"{real} {when}"


def _behaviour_ranges(real, ints, model, params, when):
    assert 0.0 <= real["course_order"] < TWO_PI + 1e-12, f"course_order {real} {when}"
    limit = params.get("max_alteration", float(model.vars["max_alteration"].start))
    assert abs(real["course_alteration"]) <= limit + 1e-9, f"course_alteration {real} {when}"
    assert 0 <= ints["encounter"] <= 5 and ints["decision_count"] >= 0, f"{ints} {when}"


def _mmg_ship_ranges(real, ints, model, params, when):
    _ship_ranges(real, ints, model, params, when)
    assert 0.0 <= real["heading"] < TWO_PI + 1e-12, f"heading {real['heading']!r} {when}"
    assert real["speed_over_ground"] >= 0.0, f"speed_over_ground {real['speed_over_ground']!r} {when}"


RANGE_CHECKS = {"ShipDynamics": _ship_ranges, "ShipDynamicsMMG": _mmg_ship_ranges, "ArpaTracker": _tracker_ranges,
                "GameController": _controller_ranges, "TargetBehaviour": _behaviour_ranges}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("model", choices=sorted(SCENES))
    parser.add_argument("fmu")
    parser.add_argument("--examples", type=int, default=100)
    parser.add_argument("--report", required=True)
    parser.add_argument("--current", default="current_case.txt")
    parser.add_argument("--case-timeout", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=None,
                        help="explore other cases with this seed (default: hypothesis's "
                             "derandomized, fixed sequence)")
    args = parser.parse_args(argv)
    driver = Driver(args.model, args.fmu, args.current)

    @seed(args.seed if args.seed is not None else 0)
    @settings(max_examples=args.examples, derandomize=args.seed is None, database=None,
              deadline=None, suppress_health_check=list(HealthCheck), print_blob=False)
    @given(cases(driver.model, args.model))
    def fuzz(case):
        faulthandler.dump_traceback_later(args.case_timeout, exit=True)
        start = time.perf_counter()
        try:
            driver.run_case(case)
        finally:
            faulthandler.cancel_dump_traceback_later()
            driver.counts.timed(time.perf_counter() - start, case)

    failure = None
    try:
        fuzz()
    except BaseException as exc:  # a property failed: report it (hypothesis printed the case)
        failure = "".join(traceback.format_exception(exc))
    c = driver.counts
    report = {"model": args.model, "cases": c.cases, "fmi_calls": c.fmi_calls,
              "instantiate_refused": c.instantiate_refused, "init_refused": c.init_refused, "steps_ok": c.steps_ok,
              "steps_refused": c.steps_refused, "outputs_checked": c.outputs_checked,
              "state_round_trips": c.state_round_trips, "damaged_states": c.damaged_states,
              "damaged_states_refused": c.damaged_states_refused,
              "bad_references_refused": c.bad_references_refused,
              "slowest_cases": [{"seconds": round(t, 3), "case": text} for t, text in c.slowest],
              "failure": failure}
    with open(args.report, "w") as handle:
        json.dump(report, handle, indent=2)
    print(json.dumps({k: v for k, v in report.items() if k not in ("failure", "slowest_cases")}))
    if failure:
        print(failure, file=sys.stderr)
    return 1 if failure else 0


if __name__ == "__main__":
    status = main()
    # Leave without interpreter finalisation, as navgame's CLI does (orchestration/cli.py:
    # run_cli): pythonfmu 0.7 can abort there after its FMUs were freed ("corrupted double-linked
    # list", status -6; pythonfmu issues #228/#229), seen once here after all 400 TargetBehaviour
    # cases had passed and the report was written. Every FMI call of every case ran before this.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
