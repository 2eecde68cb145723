"""The guards of the common slave base class (fmus/base.py) that fuzzing the FMUs called for.

Each of these was a crash or a non-finite OK result through fmpy (tests/integration/
test_fuzz_fmus.py reproduces them there); here the slave classes are driven directly.
"""
import math
import pickle
import sys

import pytest

from navgame.fmus.arpa_tracker_slave import ArpaTrackerSlave
from navgame.fmus.base import FmuInputError, FmuStateError
from navgame.fmus.game_controller_slave import GameControllerSlave
from navgame.fmus.ship_dynamics_slave import ShipDynamicsSlave

SLAVES = (ShipDynamicsSlave, ArpaTrackerSlave, GameControllerSlave)


def _slave(cls, under_pythonfmu=False, name="s", **params):
    # pythonfmu's C++ layer passes its logger (an address) to the constructor
    slave = cls(instance_name=name, **({"logger": 1} if under_pythonfmu else {}))
    vrs = {v.name: vr for vr, v in slave.vars.items()}
    for key, value in params.items():
        slave.set_real([vrs[key]], [value])
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    return slave, vrs


@pytest.mark.parametrize("cls", SLAVES)
@pytest.mark.parametrize("time_,step", [(0.0, math.nan), (0.0, math.inf), (0.0, -1.0),
                                        (math.nan, 1.0), (-math.inf, 1.0)])
def test_a_non_finite_or_negative_communication_step_is_refused(cls, time_, step):
    slave, _ = _slave(cls)
    slave.exit_initialization_mode()
    assert slave.do_step(time_, step) is False
    assert "communicationStepSize" in slave.log_queue[-1].msg


def test_a_non_finite_model_result_is_refused_naming_the_outputs():
    slave, vrs = _slave(ShipDynamicsSlave, speed=1e307, nomoto_gain=0.185,
                        nomoto_time_constant=107.3)
    slave.exit_initialization_mode()
    assert slave.do_step(0.0, 1.0) is True                  # 1e307 m: still finite
    assert slave.do_step(1.0, 100.0) is False                # 1e309 m: not
    assert "non-finite output(s) north" in slave.log_queue[-1].msg


def test_in_process_a_refused_initialisation_raises_the_models_error_unchanged():
    slave, _ = _slave(ShipDynamicsSlave, name="100%s", speed=-1.0)
    with pytest.raises(ValueError, match="speed") as info:
        slave.exit_initialization_mode()
    assert type(info.value) is ValueError
    assert slave.log_queue[-1].msg.startswith("100%s: invalid parameters")
    assert slave.do_step(0.0, 1.0) is False


def test_under_pythonfmu_a_refusal_escapes_percent_and_keeps_the_slave_alive():
    """FMI 2.0 log messages are printf formats; pythonfmu 0.7 drops its references to a slave
    an exception escapes from, and drops them again when the instance is freed."""
    slave, _ = _slave(ShipDynamicsSlave, under_pythonfmu=True, name="100%s", speed=-1.0)
    counts = [sys.getrefcount(obj) for obj in (slave, type(slave), slave.log_queue)]
    with pytest.raises(FmuInputError, match="speed") as info:
        slave.exit_initialization_mode()
    text = str(info.value)
    del info                                        # its traceback refers to the slave too
    assert "%" not in text.replace("%%", "")
    assert slave.log_queue[-1].msg.startswith("100%%s: invalid parameters")
    after = [sys.getrefcount(obj) for obj in (slave, type(slave), slave.log_queue)]
    assert [a - c for a, c in zip(after, counts)] == [1, 1, 1]   # one for pythonfmu to drop
    assert slave.do_step(0.0, 1.0) is False
    assert slave.log_queue[-1].msg.startswith("100%%s: doStep")


@pytest.mark.parametrize("cls", SLAVES)
@pytest.mark.parametrize("blob", [b"", b"garbage", pickle.dumps({"values": [1.0]}),
                                  pickle.dumps([1, 2, 3])])
def test_bytes_that_are_not_a_state_are_refused_when_set(cls, blob):
    slave, _ = _slave(cls)
    slave.exit_initialization_mode()
    good = slave._fmu_state_to_bytes(slave._get_fmu_state())
    state = cls._fmu_state_from_bytes(blob)                     # never raises (a class method)
    with pytest.raises(FmuStateError):
        slave._set_fmu_state(state)
    assert "fmi2SetFMUstate" in slave.log_queue[-1].msg
    slave._set_fmu_state(cls._fmu_state_from_bytes(good))       # a real state still works
    assert slave.do_step(0.0, 1.0) is True


@pytest.mark.parametrize("cls", SLAVES)
def test_a_value_reference_that_names_no_variable_is_refused(cls):
    slave, vrs = _slave(cls)
    slave.exit_initialization_mode()
    n = len(vrs)
    for bad in (n, n + 7, -1):                # -1: how pythonfmu passes 2^32 - 1
        for call in (lambda: slave.get_real([0, bad]), lambda: slave.set_real([bad], [1.0]),
                     lambda: slave.get_integer([bad]), lambda: slave.set_boolean([bad], [True])):
            with pytest.raises(FmuInputError, match=f"value reference {bad} "):
                call()
    with pytest.raises(FmuInputError, match="String"):
        slave.get_string([0])
    assert slave.do_step(0.0, 1.0) is True     # nothing was changed
