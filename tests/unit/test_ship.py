"""Ship model: Nomoto analytic response, servo limits, course wrap, closed-loop design checks."""
import math

import control
import numpy as np
import pytest

from navgame.models.autopilot import design_course_autopilot, linear_closed_loop, pid_gains
from navgame.models.ship import (MARINER_GAIN, MARINER_SPEED, MARINER_TIME_CONSTANT, NomotoShip,
                                 ShipParameters, ShipState, scaled_nomoto)
from navgame.models.units import knots_to_mps

SPEED_12KN = knots_to_mps(12.0)


def test_scaling_reproduces_mariner_at_its_own_speed_and_scales_with_speed():
    k, t = scaled_nomoto(MARINER_SPEED)
    assert k == pytest.approx(MARINER_GAIN) and t == pytest.approx(MARINER_TIME_CONSTANT)
    k2, t2 = scaled_nomoto(2 * MARINER_SPEED)
    assert k2 == pytest.approx(2 * MARINER_GAIN) and t2 == pytest.approx(MARINER_TIME_CONSTANT / 2)


def test_nomoto_open_loop_step_matches_analytic_solution():
    # Rudder held at delta (no rate limit in practice): r(t) = K delta (1 - e^{-t/T}),
    # psi(t) = K delta (t - T (1 - e^{-t/T})).
    params = ShipParameters.mariner(SPEED_12KN, rudder_rate_limit=1e6)
    ship = NomotoShip(params)
    delta = math.radians(10.0)
    k, t = params.nomoto_gain, params.nomoto_time_constant
    # first internal step moves the rudder instantly (rate limit 1e6 rad/s), then it is held
    times = np.arange(1, 301)
    headings, rates = [], []
    for _ in times:
        ship.advance_open_loop(1.0, delta)
        headings.append(ship.state.heading)
        rates.append(ship.state.yaw_rate)
    expected_r = k * delta * (1 - np.exp(-times / t))
    expected_psi = np.mod(k * delta * (times - t * (1 - np.exp(-times / t))), 2 * np.pi)
    np.testing.assert_allclose(rates, expected_r, rtol=0, atol=1e-12)
    np.testing.assert_allclose(headings, expected_psi, rtol=0, atol=1e-10)


def test_closed_loop_small_step_matches_python_control_forced_response():
    # Small step and unlimited servo: the loop is linear, so the ship model (discrete PID from
    # c2d, exact Nomoto step) must follow the continuous linear design model closely.
    params = ShipParameters.mariner(SPEED_12KN, rudder_rate_limit=1e3, rudder_limit=math.pi / 2)
    ship = NomotoShip(params)
    order = math.radians(1.0)
    times = np.arange(0.0, 600.0 + 1e-9, 1.0)
    heading = [0.0]
    for _ in times[1:]:
        ship.advance(1.0, order)
        heading.append(ship.state.heading)
    loop = linear_closed_loop(ship.design, params.nomoto_gain, params.nomoto_time_constant)
    response = control.forced_response(loop, times, np.vstack([np.full_like(times, order),
                                                               np.zeros_like(times)]))
    np.testing.assert_allclose(heading, response.outputs[0], atol=0.01 * order)


def test_autopilot_design_poles_are_stable_and_match_fossen_characteristic_polynomial():
    k, t = scaled_nomoto(SPEED_12KN)
    design = design_course_autopilot(k, t, natural_frequency=0.06, damping=0.8)
    assert np.all(control.poles(linear_closed_loop(design, k, t)).real < 0)
    # With a negligible derivative filter the PID-Nomoto loop has the characteristic polynomial
    # T s^3 + (1 + K Kd) s^2 + K Kp s + K Ki (Fossen 2011, §12.4); its three poles must appear.
    sharp = design_course_autopilot(k, t, natural_frequency=0.06, damping=0.8,
                                    derivative_filter_time=1e-3)
    poles = control.poles(linear_closed_loop(sharp, k, t))
    kp, ki, kd = pid_gains(k, t, 0.06, 0.8)
    cubic = np.roots([t, 1 + k * kd, k * kp, k * ki])
    slow = sorted(poles, key=abs)[:3]
    np.testing.assert_allclose(sorted(slow, key=lambda p: (p.real, p.imag)),
                               sorted(cubic, key=lambda p: (p.real, p.imag)), rtol=1e-3)
    info = control.step_info(linear_closed_loop(design, k, t)[0, 0])
    assert 0.0 < info["Overshoot"] < 20.0 and info["RiseTime"] < 120.0


def _turn(order_deg, start_deg=0.0, seconds=1200, **overrides):
    params = ShipParameters.mariner(SPEED_12KN, **overrides)
    ship = NomotoShip(params, ShipState(heading=math.radians(start_deg)))
    heading, rudder = [], []
    prev = 0.0
    max_move = 0.0
    for _ in range(int(seconds * 10)):
        ship.advance(0.1, math.radians(order_deg))
        heading.append(math.degrees(ship.state.heading))
        rudder.append(ship.state.rudder_angle)
        max_move = max(max_move, abs(ship.state.rudder_angle - prev))
        prev = ship.state.rudder_angle
    return np.array(heading), np.array(rudder), max_move, params


def test_30_degree_course_change_settles_within_1_degree_with_small_overshoot():
    heading, rudder, _, params = _turn(30.0)
    overshoot = heading.max() - 30.0
    outside = np.nonzero(np.abs(heading - 30.0) > 1.0)[0]
    settling_time = (outside[-1] + 1) * 0.1
    assert overshoot < 5.0
    assert settling_time < 600.0
    assert abs(heading[-1] - 30.0) < 0.1
    assert np.max(np.abs(rudder)) <= params.rudder_limit + 1e-12


@pytest.mark.parametrize("order", [60.0, 179.0, 181.0, 300.0])
def test_rudder_angle_and_rate_limits_are_never_exceeded(order):
    _, rudder, max_move, params = _turn(order, seconds=900)
    assert np.max(np.abs(rudder)) <= params.rudder_limit + 1e-12
    assert max_move <= params.rudder_rate_limit * params.internal_step + 1e-12


def test_course_change_through_north_turns_the_short_way():
    # From 350 deg ordered onto 010 deg: a 20 deg turn to starboard through north.
    heading, rudder, _, _ = _turn(10.0, start_deg=350.0, seconds=900)
    assert rudder[:100].min() >= 0.0          # starts to starboard
    unwrapped = np.degrees(np.unwrap(np.radians(heading)))   # continuous: 350 -> 370
    assert unwrapped.min() >= 349.99 and unwrapped.max() <= 375.0
    assert abs(((heading[-1] - 10.0 + 180.0) % 360.0) - 180.0) < 0.1
    assert np.all((heading >= 0.0) & (heading < 360.0))


def test_slow_ship_keeps_heading_and_drifts_straight():
    ship = NomotoShip(ShipParameters.mariner(0.1), ShipState(heading=math.radians(90)))
    ship.advance(10.0, math.radians(0.0))
    assert ship.state.heading == pytest.approx(math.radians(90))
    assert ship.state.east == pytest.approx(1.0) and abs(ship.state.north) < 1e-12


@pytest.mark.parametrize("field,value", [("speed", -1.0), ("nomoto_gain", 0.0), ("rudder_limit", 2.0),
                                         ("internal_step", float("nan"))])
def test_invalid_parameters_are_refused_with_their_name(field, value):
    from dataclasses import replace
    params = replace(ShipParameters.mariner(SPEED_12KN), **{field: value})
    with pytest.raises(ValueError, match=field):
        NomotoShip(params)


def test_step_that_is_not_a_multiple_of_internal_step_is_refused():
    ship = NomotoShip(ShipParameters.mariner(SPEED_12KN))
    with pytest.raises(ValueError, match="multiple"):
        ship.advance(0.25, 0.0)


def test_an_order_exactly_astern_turns_to_starboard():
    # course error of exactly pi is wrapped to +pi (the interval is (-pi, pi]): starboard.
    ship = NomotoShip(ShipParameters.mariner(SPEED_12KN))
    ship.advance(10.0, math.pi)
    assert ship.state.rudder_angle > 0.0


def test_course_keeping_ship_moves_exactly_on_its_line():
    ship = NomotoShip(ShipParameters.mariner(SPEED_12KN), ShipState(heading=math.radians(33.0)))
    for _ in range(100):
        ship.advance(1.0, math.radians(33.0))
    assert ship.state.rudder_angle == 0.0 and ship.state.yaw_rate == 0.0
    assert ship.state.north == pytest.approx(100 * SPEED_12KN * math.cos(math.radians(33.0)), rel=1e-12)
    assert ship.state.east == pytest.approx(100 * SPEED_12KN * math.sin(math.radians(33.0)), rel=1e-12)


def test_an_internal_step_below_1_ms_is_refused():
    """Found by fuzzing the FMU: internal_step = 1e-300 s made one doStep run for ever."""
    from dataclasses import replace
    from navgame.models.ship import MIN_INTERNAL_STEP
    for step in (1e-300, 5e-324, MIN_INTERNAL_STEP / 2):
        with pytest.raises(ValueError, match="internal_step"):
            NomotoShip(replace(ShipParameters.mariner(SPEED_12KN), internal_step=step))
    NomotoShip(replace(ShipParameters.mariner(SPEED_12KN), internal_step=MIN_INTERNAL_STEP))


@pytest.mark.parametrize("duration", [1e300, 1e7, float("inf"), float("nan"), -1.0])
def test_an_endless_or_invalid_duration_is_refused_at_once(duration):
    ship = NomotoShip(ShipParameters.mariner(SPEED_12KN))
    with pytest.raises(ValueError, match="step"):
        ship.advance(duration, 1.0)
