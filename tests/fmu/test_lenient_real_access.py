"""``--lenient-real-access`` (issue 18): Real getters and setters that also take Integer and
Boolean variables, for hosts such as cofmupy 1.0 that use them for every port.

Converted exactly or refused: a whole number for an Integer, 0 or 1 for a Boolean, anything else
refused naming the variable, and nothing of a refused call is set. Off by default (the strict
behaviour is tested in test_model_description_strict.py), and a lenient build says so in its
model description and documentation.
"""
from __future__ import annotations

import pytest

from navgame.fmus.base import FmuInputError
from navgame.fmus.builder import FMU_SPECS, LENIENT_NOTE, host_requirements_html
from navgame.fmus.fmi3 import Fmi3Shell
from navgame.fmus.game_controller_slave import GameControllerSlave


class LenientController(GameControllerSlave):
    lenient_real_access = True


def _vrs(slave, *names):
    return [slave._name_to_vr[name] for name in names]


def test_real_calls_reach_integer_and_boolean_variables_converted_exactly():
    slave = LenientController(instance_name="lenient")
    status, algorithm = _vrs(slave, "track[1].status", "algorithm")
    boolean = next(vr for vr, v in slave.vars.items() if type(v).__name__ == "Boolean")
    real = _vrs(slave, "safe_distance")[0]
    slave.set_real([status, algorithm, real, boolean], [2.0, 1.0, 1500.0, 1.0])
    assert slave.get_integer([status, algorithm]) == [2, 1]
    assert type(slave.value("track[1].status")) is int and slave.get_boolean([boolean]) == [True]
    assert slave.get_real([status, real, boolean]) == [2.0, 1500.0, 1.0]


@pytest.mark.parametrize("value, message", [(2.5, "is an Integer variable; 2.5 is not a whole number"),
                                            (2.0**31, "is an Integer variable; 2147483648.0 is not a whole "
                                                      "number in -2147483648 ... 2147483647"),
                                            (1e300, "is an Integer variable; 1e\\+300 is not a whole number in"),
                                            (float("nan"), "is an Integer variable; nan is not a whole number")])
def test_a_value_an_integer_cannot_hold_is_refused_and_nothing_is_set(value, message):
    slave = LenientController(instance_name="lenient")
    status, real = _vrs(slave, "track[1].status", "safe_distance")
    before = slave.get_real([real])
    with pytest.raises(FmuInputError, match=f"fmi2SetReal: track\\[1\\].status {message}"):
        slave.set_real([real, status], [999.0, value])
    assert slave.get_real([real]) == before and slave.get_integer([status]) == [0]


def test_the_int32_range_is_accepted_to_its_ends():
    slave = LenientController(instance_name="lenient")
    status = _vrs(slave, "track[1].status")
    for value in (-2.0**31, 2.0**31 - 1):
        slave.set_real(status, [value])
        assert slave.get_integer(status) == [int(value)]


def test_a_boolean_takes_only_0_or_1_and_fmi3_names_its_own_function():
    shell = type("GameController", (Fmi3Shell,), {"slave_class": LenientController})(instance_name="l3")
    boolean = next(vr for vr, v in shell.model.vars.items() if type(v).__name__ == "Boolean")
    with pytest.raises(FmuInputError, match="fmi3SetFloat64: .* is a Boolean variable; 0.5 is neither 0 nor 1"):
        shell.set_float64([boolean], [0.5])
    shell.set_float64([boolean], [1.0])
    assert shell.get_float64([boolean]) == [1.0]


def test_unknown_value_references_are_still_refused():
    slave = LenientController(instance_name="lenient")
    with pytest.raises(FmuInputError, match="value reference 99999 is not a variable"):
        slave.get_real([99999])


def test_the_default_is_strict():
    slave = GameControllerSlave(instance_name="strict")
    with pytest.raises(FmuInputError, match="is an Integer variable; use fmi2SetInteger"):
        slave.set_real(_vrs(slave, "track[1].status"), [2.0])


def test_a_lenient_build_says_so_in_its_entry_class_and_documentation():
    spec = next(s for s in FMU_SPECS if s.model_identifier == "ArpaTracker")
    for version in (2, 3):
        script = spec.entry_script(20, version, lenient_real_access=True)
        assert "lenient_real_access = True" in script and "LENIENT" not in script
        assert LENIENT_NOTE[:40] in script
        assert "lenient_real_access" not in spec.entry_script(20, version)
    assert "--lenient-real-access" in host_requirements_html(spec, 2, lenient_real_access=True)
    assert "--lenient-real-access" not in host_requirements_html(spec, 2)
