"""Speed in the ship model (issue 16): surge response to a speed order, yaw dynamics that follow
the actual speed, a gain-scheduled autopilot, no steerage below the threshold."""
import math

import numpy as np
import pytest

from navgame.models import ship as ship_module
from navgame.models.ship import (DEFAULT_DECELERATION_LIMIT, STEERAGE_SPEED, NomotoShip,
                                 ShipParameters, ShipState, mariner_surge_time_constant,
                                 scaled_nomoto)
from navgame.models.units import knots_to_mps

KN12, KN6 = knots_to_mps(12.0), knots_to_mps(6.0)


def _speeds(ship: NomotoShip, order: float, seconds: int) -> np.ndarray:
    speeds = []
    for _ in range(seconds):
        ship.advance(1.0, ship.state.heading, order)
        speeds.append(ship.state.speed)
    return np.array(speeds)


def test_a_12_to_6_knot_order_settles_without_overshoot_within_the_limits():
    params = ShipParameters.mariner(KN12)
    speeds = _speeds(NomotoShip(params), KN6, 1500)
    steps = np.diff(np.concatenate([[KN12], speeds]))
    assert (steps <= 0.0).all(), "the speed must fall monotonically"
    assert speeds.min() >= KN6, "no overshoot below the order"
    assert -steps.min() <= params.deceleration_limit * (1 + 1e-9)
    # rate-limited at first: the first-order response alone would fall faster (3.09 m/s / 119 s)
    assert -steps[0] == pytest.approx(params.deceleration_limit)
    settled = int(np.argmax(np.abs(speeds - KN6) <= 0.01 * KN6))
    assert 400 < settled < 700, settled
    assert speeds[-1] == KN6                     # settled exactly on the order


def test_an_acceleration_stays_within_its_limit_and_does_not_overshoot():
    params = ShipParameters.mariner(KN12, acceleration_limit=0.02)
    ship = NomotoShip(params, ShipState(speed=KN6))
    speeds = _speeds(ship, KN12, 1500)
    steps = np.diff(np.concatenate([[KN6], speeds]))
    assert (steps >= 0.0).all() and speeds.max() <= KN12
    assert steps.max() <= 0.02 * (1 + 1e-9)
    assert speeds[-1] == KN12


def test_no_order_and_an_order_of_the_present_speed_are_the_constant_speed_ship_exactly():
    params = ShipParameters.mariner(KN12)
    a, b = NomotoShip(params), NomotoShip(params)
    for _ in range(600):
        a.advance(1.0, math.radians(35.0))
        b.advance(1.0, math.radians(35.0), KN12)
    assert (a.state.north, a.state.east, a.state.heading) == (b.state.north, b.state.east, b.state.heading)


def test_yaw_dynamics_follow_the_actual_speed():
    ship = NomotoShip(ShipParameters.mariner(KN12))
    _speeds(ship, KN6, 1500)
    assert (ship._k, ship._t) == pytest.approx(scaled_nomoto(KN6))
    assert mariner_surge_time_constant(7.7175) == pytest.approx(95.2, abs=0.05)


def _course_step_overshoot(fraction: float) -> float:
    ship = NomotoShip(ShipParameters.mariner(KN12))
    _speeds(ship, KN12 * fraction, 1200)
    headings = []
    for _ in range(1800):
        ship.advance(1.0, math.radians(30.0), KN12 * fraction)
        headings.append(math.degrees(ship.state.heading))
    assert headings[-1] == pytest.approx(30.0, abs=0.01)
    return max(headings) - 30.0


@pytest.mark.parametrize("fraction", [0.5, 0.25])
def test_the_scheduled_autopilot_steps_the_course_at_low_speed_like_at_full_speed(fraction):
    assert _course_step_overshoot(1.0) < 3.0
    assert _course_step_overshoot(fraction) < 4.0


def test_without_gain_scheduling_the_course_step_at_quarter_speed_overshoots(monkeypatch):
    """The scheduling matters: the 15-kn design alone overshoots by more than 10 deg."""
    monkeypatch.setattr(ship_module, "AUTOPILOT_SCHEDULE_BAND", math.inf)
    ship = NomotoShip(ShipParameters.mariner(KN12))
    _speeds(ship, KN12 * 0.25, 1200)
    headings = []
    for _ in range(1800):
        ship.advance(1.0, math.radians(30.0), KN12 * 0.25)
        headings.append(math.degrees(ship.state.heading))
    assert max(headings) - 30.0 > 10.0


def test_a_stopped_ship_has_no_steerage_and_keeps_its_heading():
    ship = NomotoShip(ShipParameters.mariner(KN12))
    speeds = _speeds(ship, 0.0, 1500)
    assert speeds[-1] == 0.0
    stopped = int(np.argmax(speeds < STEERAGE_SPEED))
    # rate-limited down to u = a T_u, then the first-order decay down to steerage speed
    t_u = mariner_surge_time_constant(KN12)
    knee = DEFAULT_DECELERATION_LIMIT * t_u
    expected = (KN12 - knee) / DEFAULT_DECELERATION_LIMIT + t_u * math.log(knee / STEERAGE_SPEED)
    assert stopped == pytest.approx(expected, abs=3.0)
    north = ship.state.north
    ship.advance(600.0, math.radians(90.0), 0.0)
    assert ship.state.heading == 0.0 and ship.state.north == north


def test_a_ship_starting_at_rest_gets_under_way_and_steers():
    ship = NomotoShip(ShipParameters.mariner(0.0))
    _speeds(ship, KN12, 1500)
    for _ in range(600):
        ship.advance(1.0, math.radians(20.0), KN12)
    assert ship.state.speed == KN12 and math.degrees(ship.state.heading) == pytest.approx(20.0, abs=0.05)


@pytest.mark.parametrize("order", [-1.0, float("nan"), float("inf")])
def test_an_invalid_speed_order_is_refused(order):
    with pytest.raises(ValueError, match="speed order"):
        NomotoShip(ShipParameters.mariner(KN12)).advance(1.0, 0.0, order)


@pytest.mark.parametrize("name", ["acceleration_limit", "deceleration_limit", "speed_time_constant"])
def test_surge_parameters_are_validated(name):
    with pytest.raises(ValueError, match=name):
        ShipParameters.mariner(KN12, **{name: -1.0}).validate()


def test_a_turn_ordered_while_accelerating_from_low_speed_does_not_stall():
    """A 60 deg course order with full speed from 2.5 kn: the rescheduled autopilot carries the
    error integral, not the integral term, over (``NomotoShip._schedule_autopilot``). Carrying
    the term stalled the turn at 17 deg and took 805 s to come within 2 deg (Table 1, seed 10,
    rules colregs: it led the own ship to 0.695 nm of a stationary object)."""
    ship = NomotoShip(ShipParameters.mariner(KN12), ShipState(speed=knots_to_mps(2.5)))
    headings = []
    for _ in range(900):
        ship.advance(1.0, math.radians(60.0), KN12)
        headings.append(math.degrees(ship.state.heading))
    headings = np.array(headings)
    reached = int(np.argmax(np.abs(headings - 60.0) < 2.0))
    assert 0 < reached < 500, reached
    assert headings.max() < 62.0
    # never turned back by more than a few degrees on the way (the stall turned back 10 deg)
    assert (np.maximum.accumulate(headings) - headings).max() < 3.0
