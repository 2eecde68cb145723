"""The Schedule slave (issue 18): timed orders as an output, by the master's rule."""
import math

import pytest

from navgame.fmus.schedule_slave import ScheduleSlave
from navgame.models.schedule import Schedule


def _slave(initial, events, start=0.0):
    slave = ScheduleSlave(instance_name="schedule")
    vr = {v.name: k for k, v in slave.vars.items()}
    slave.set_real([vr["initial_value"]], [initial])
    slave.set_integer([vr["event_count"]], [len(events)])
    for k, (t, v) in enumerate(events, start=1):
        slave.set_real([vr[f"event[{k}].time"], vr[f"event[{k}].value"]], [t, v])
    slave.setup_experiment(start)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    return slave, vr["value"]


def test_an_event_takes_effect_at_the_first_communication_point_at_or_after_its_time():
    # the master applies an event at t_i when time <= t_i + 1e-9 step: 60.0 at t = 60, 90.5 at t = 91
    slave, out = _slave(0.25, [(60.0, 1.0), (90.5, -0.5)])
    seen = {0.0: slave.get_real([out])[0]}
    for i in range(120):
        assert slave.do_step(float(i), 1.0)
        seen[float(i + 1)] = slave.get_real([out])[0]
    assert seen[59.0] == 0.25 and seen[60.0] == 1.0 and seen[90.0] == 1.0 and seen[91.0] == -0.5
    reference = Schedule(0.25, [60.0, 90.5], [1.0, -0.5])
    assert all(seen[t] == reference.value_at(t, 1.0) for t in seen)


def test_an_event_at_the_start_time_holds_from_initialisation():
    slave, out = _slave(0.0, [(100.0, 2.0)], start=100.0)
    assert slave.get_real([out]) == [2.0]


@pytest.mark.parametrize("count, events, message", [
    (40, [], "event_count = 40"),
    (1, [(math.nan, 1.0)], "event\\[1\\].time"),
    (1, [(10.0, math.inf)], "event\\[1\\].value"),
])
def test_a_bad_schedule_is_refused_at_initialisation_naming_it(count, events, message):
    slave = ScheduleSlave(instance_name="schedule")
    vr = {v.name: k for k, v in slave.vars.items()}
    slave.set_integer([vr["event_count"]], [count])
    for k, (t, v) in enumerate(events, start=1):
        slave.set_real([vr[f"event[{k}].time"], vr[f"event[{k}].value"]], [t, v])
    slave.setup_experiment(0.0)
    with pytest.raises(Exception):
        slave.exit_initialization_mode()
    assert not slave.ready
    with pytest.raises(ValueError, match=message):
        slave.events()
