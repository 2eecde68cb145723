"""Extreme but valid situations run complete and stay sensible (issue 9, part 4).

Each situation runs through the Python API (``simulate`` with the inprocess engine) without a
``[control]`` table (the own ship keeps its course) and with one, for game (G) and non-game (NG)
control (Table 2 set E, D_s = 1 nm, 30 min decision horizon, as the Table 1 scenario).

Every run, whatever the situation (:func:`_check_common`): it completes; every recorded value
is finite; the minimum own-target distance is finite; every ship keeps its speed. Uncontrolled,
the own ship keeps its course exactly. Controlled, a decision is taken every decision period,
every order is the reference course plus an alteration of set E (0 ... 60 deg to starboard),
the fallback level is 0, 1 or 2, the risk is finite and at most eq. (6)'s cap of 1e6, and the
most dangerous target is a tracked slot. What "sensible" means beyond that is stated per
situation.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest

from navgame.models.kinematics import cpa
from navgame.models.units import deg_to_rad, knots_to_mps, m_to_nm, nm_to_m
from navgame.orchestration.cosim.recording import check_finite
from navgame.orchestration.runs.results import summarise
from navgame.orchestration.runs.run import RunOptions, simulate
from navgame.orchestration.scenario.model import scenario_from_dict

CONTROLS = (None, "G", "NG")
DECISION_PERIOD_S = 60.0
OWN_MAX_ALTERATION_DEG = 60.0          # set E
MAX_RISK = 1e6                         # eq. (6) with the bracket floored at 1e-12


def _target(speed_kn, course_deg, distance_nm, bearing_deg):
    return {"speed_kn": speed_kn, "course_deg": course_deg, "distance_nm": distance_nm,
            "bearing_deg": bearing_deg}


def _collision_courses(n_targets=20, distance_nm=6.0, own_speed_kn=12.0, meet_s=1800.0):
    """``n_targets`` evenly round the own ship, each on the course and speed that brings it to
    the own ship's position at ``meet_s``: all of them collide with it at once if it holds on."""
    meet_north = knots_to_mps(own_speed_kn) * meet_s
    targets = []
    for k in range(n_targets):
        bearing = 360.0 * k / n_targets
        north = nm_to_m(distance_nm) * math.cos(math.radians(bearing))
        east = nm_to_m(distance_nm) * math.sin(math.radians(bearing))
        d_north, d_east = meet_north - north, -east
        speed_kn = math.hypot(d_north, d_east) / meet_s / knots_to_mps(1.0)
        course = math.degrees(math.atan2(d_east, d_north)) % 360.0 if speed_kn > 1e-9 else 0.0
        targets.append(_target(round(speed_kn, 9), round(course, 9) % 360.0, distance_nm, bearing))
    return targets


#: situation -> (own speed kn, stop time s, targets)
SITUATIONS = {
    # a target 0.01 nm (18.5 m) off the starboard bow, crossing ahead of the own ship
    "target_at_0.01nm_crossing": (12.0, 1200.0, [_target(10.0, 270.0, 0.01, 45.0)]),
    # a stationary target 0.01 nm dead ahead: the own ship reaches it after 3 s (range 0)
    "target_at_0.01nm_dead_ahead": (12.0, 900.0, [_target(0.0, 0.0, 0.01, 0.0)]),
    "20_targets_on_collision_courses": (12.0, 2400.0, _collision_courses()),
    "own_ship_at_30kn": (30.0, 1500.0, [_target(12.0, 180.0, 8.0, 2.0),
                                        _target(10.0, 270.0, 6.0, 45.0)]),
    "own_ship_stationary": (0.0, 1800.0, [_target(12.0, 180.0, 5.0, 2.0),
                                          _target(10.0, 270.0, 4.0, 45.0)]),
    "all_targets_stationary": (12.0, 2400.0, [_target(0.0, 0.0, 4.0, 0.0),
                                              _target(0.0, 0.0, 6.0, 10.0),
                                              _target(0.0, 0.0, 3.0, 300.0)]),
}


def _scenario(situation: str, control: str | None):
    own_speed, stop, targets = SITUATIONS[situation]
    data = {"title": situation, "simulation": {"stop_time_s": stop, "step_s": 1.0, "seed": 3},
            "own_ship": {"speed_kn": own_speed, "course_deg": 0.0}, "targets": targets}
    if control is not None:
        data["control"] = {"algorithm": control, "strategy_set": "E", "safe_distance_nm": 1.0,
                           "safe_distance_margin_nm": 0.05, "decision_horizon_min": 30.0,
                           "decision_period_s": DECISION_PERIOD_S}
    return scenario_from_dict(data, f"<{situation}>")


@lru_cache(maxsize=None)
def _run(situation: str, control: str | None):
    scenario = _scenario(situation, control)
    recording, wall = simulate(scenario, RunOptions(engine="inprocess", progress=False,
                                                    figure=False))
    return scenario, recording, summarise(scenario, situation, recording, "inprocess", wall)


def _check_common(scenario, recording, summary):
    assert recording.complete and recording.error is None, recording.error
    assert recording.rows == scenario.simulation.n_steps + 1
    check_finite(recording)
    assert all(math.isfinite(m) and m >= 0.0 for m in summary["min_distance_by_target_nm"])
    names = scenario.target_names()
    step = scenario.simulation.step_s
    for name, ship in [("own", scenario.own_ship), *zip(names, scenario.targets)]:
        north, east = recording.column(f"{name}.north"), recording.column(f"{name}.east")
        # the path advances by speed x step every step (turning or not): speed is kept
        np.testing.assert_allclose(np.hypot(np.diff(north), np.diff(east)),
                                   knots_to_mps(ship.speed_kn) * step, rtol=1e-3, atol=1e-6)
    np.testing.assert_allclose(recording.column("own.speed_over_ground"),
                               knots_to_mps(scenario.own_ship.speed_kn))
    if scenario.control is None:
        assert "controller.course_order" not in recording.columns
        assert np.all(recording.column("own.course") == deg_to_rad(scenario.own_ship.course_deg))
        assert abs(summary["final_deviation_nm"]) < 1e-9
        return
    stop = scenario.simulation.stop_time_s
    assert summary["decisions"] == math.ceil(stop / DECISION_PERIOD_S)
    alteration = np.degrees(recording.column("controller.course_alteration"))
    assert alteration.min() >= 0.0 and alteration.max() <= OWN_MAX_ALTERATION_DEG + 1e-9
    order = recording.column("controller.course_order")
    np.testing.assert_allclose(np.degrees(order), alteration % 360.0, atol=1e-9)  # reference 000
    assert set(np.unique(recording.column("controller.fallback_level"))) <= {0.0, 1.0, 2.0}
    risk = recording.column("controller.max_risk")
    assert risk.min() >= 0.0 and risk.max() <= MAX_RISK
    dangerous = recording.column("controller.most_dangerous_target")
    assert dangerous.min() >= 0 and dangerous.max() <= len(names)


def _params(situations):
    return [pytest.param(s, c, id=f"{s}-{c or 'uncontrolled'}") for s in situations
            for c in CONTROLS]


@pytest.mark.parametrize("situation,control", _params(SITUATIONS))
def test_every_extreme_situation_completes_with_finite_values(situation, control):
    _check_common(*_run(situation, control))


@pytest.mark.parametrize("control", CONTROLS)
def test_target_at_0_01_nm_crossing(control):
    """Sensible: uncontrolled, the smallest recorded distance is the analytic DCPA of the two
    straight tracks (to within the 1 s sampling). Controlled: while the target is inside D_s
    no strategy is acceptable (fallback level 2, ``acceptable`` false), and once it is clear
    the controller is back at level 0 and orders the reference course again."""
    scenario, recording, summary = _run("target_at_0.01nm_crossing", control)
    target = scenario.targets[0]
    position = nm_to_m(target.distance_nm)
    if control is None:
        dcpa, tcpa = cpa(0.0, 0.0, knots_to_mps(12.0), 0.0,
                         position * math.cos(deg_to_rad(45.0)), position * math.sin(deg_to_rad(45.0)),
                         knots_to_mps(target.speed_kn), deg_to_rad(target.course_deg))
        relative_speed = math.hypot(knots_to_mps(12.0), knots_to_mps(10.0))
        assert abs(nm_to_m(summary["min_distance_nm"]) - float(dcpa)) <= relative_speed * 0.5
        return
    level = recording.column("controller.fallback_level")
    acceptable = recording.column("controller.acceptable")
    assert level.max() == 2 and acceptable.min() == 0
    assert level[-1] == 0 and acceptable[-1] == 1
    assert recording.column("controller.course_order")[-1] == 0.0
    assert summary["back_on_course"]


@pytest.mark.parametrize("control", CONTROLS)
def test_stationary_target_dead_ahead_at_0_01_nm(control):
    """Sensible: the own ship meets the target within seconds (nothing can turn a ship in 3 s):
    the distance goes to ~0 and every value stays finite through that zero range (risk at most
    its cap); controlled, the controller reports that no strategy is acceptable meanwhile."""
    scenario, recording, summary = _run("target_at_0.01nm_dead_ahead", control)
    assert summary["min_distance_nm"] < m_to_nm(knots_to_mps(12.0))        # within one step
    assert np.all(recording.column("target_1.north") == recording.column("target_1.north")[0])
    if control is not None:
        assert recording.column("controller.fallback_level").max() == 2


@pytest.mark.parametrize("control", CONTROLS)
def test_20_targets_on_collision_courses(control):
    """Sensible: the tracker tracks all 20 (each slot reaches status tracked); uncontrolled, all
    20 meet the own ship at t = 30 min (each passes within 0.01 nm, then); controlled, the run
    completes with a decision every minute, the controller reports that no strategy is
    acceptable (fallback level 2) and names several different targets as the most
    dangerous, and the minimum distance is finite.

    (Not asserted, reported: with every strategy unacceptable, the eq. (6)/(8) minimax prefers
    the strategy whose 20 collisions are 30 min away over near misses sooner, so G and NG hold
    course into the meeting point as the uncontrolled ship does.)"""
    scenario, recording, summary = _run("20_targets_on_collision_courses", control)
    for k in range(1, 21):
        assert (recording.column(f"tracker.track[{k}].status") == 2).any(), k
    if control is None:
        assert max(summary["min_distance_by_target_nm"]) < 0.01
        assert summary["ds_violations"] == 20
        return
    assert recording.column("controller.fallback_level").max() == 2
    assert len(set(recording.column("controller.most_dangerous_target")) - {0.0}) >= 3
    assert math.isfinite(summary["min_distance_nm"])


@pytest.mark.parametrize("control", CONTROLS)
def test_own_ship_at_30_kn(control):
    """Sensible: the own ship sails 30 kn (15.4 m every second, exactly north when it keeps
    course); controlled, G and NG pass both targets at D_s or more and end on their course."""
    scenario, recording, summary = _run("own_ship_at_30kn", control)
    north = recording.column("own.north")
    if control is None:
        np.testing.assert_allclose(north, knots_to_mps(30.0) * recording.times, rtol=1e-12)
        return
    assert summary["ds_violations"] == 0, summary["min_distance_by_target_nm"]
    assert summary["back_on_course"] and summary["all_targets_clear"]
    assert summary["final_deviation_nm"] > 0.1                 # it did give way (to starboard)


@pytest.mark.parametrize("control", CONTROLS)
def test_stationary_own_ship(control):
    """Sensible: a ship at speed 0 has no steerage way: it stays exactly where it is on its
    initial heading, whatever the controller orders; the tracker's log reading stays near 0
    (log noise only: below 1 kn, 4 sigma of the log); controlled, decisions are still made."""
    scenario, recording, summary = _run("own_ship_stationary", control)
    assert np.all(recording.column("own.north") == 0.0)
    assert np.all(recording.column("own.east") == 0.0)
    assert np.all(recording.column("own.course") == 0.0)
    assert np.all(recording.column("own.yaw_rate") == 0.0)
    measured = recording.column("tracker.own.measured_speed")
    assert measured.max() < knots_to_mps(1.0)
    # the targets pass on their own: the head-on one at 5 nm x sin(2 deg) = 0.17 nm
    assert summary["min_distance_by_target_nm"][0] == pytest.approx(5.0 * math.sin(math.radians(2.0)),
                                                                     abs=0.005)


@pytest.mark.parametrize("control", CONTROLS)
def test_all_targets_stationary(control):
    """Sensible: stationary targets never move; the tracker reports them nearly at rest
    (below 2 kn once tracked for 5 min) and their positions to within 0.1 nm; uncontrolled,
    the own ship runs through the one dead ahead; controlled, G and NG keep D_s from every
    target and end on their course."""
    scenario, recording, summary = _run("all_targets_stationary", control)
    for k, name in enumerate(scenario.target_names(), start=1):
        for axis in ("north", "east"):
            column = recording.column(f"{name}.{axis}")
            assert np.all(column == column[0])
        status = recording.column(f"tracker.track[{k}].status")
        tracked = recording.times >= recording.times[np.argmax(status == 2)] + 300.0
        tracked &= status == 2
        assert tracked.any()
        assert recording.column(f"tracker.track[{k}].speed")[tracked].max() < knots_to_mps(2.0)
        error = np.hypot(recording.column(f"tracker.track[{k}].north") - recording.column(f"{name}.north"),
                         recording.column(f"tracker.track[{k}].east") - recording.column(f"{name}.east"))
        assert error[tracked].max() < nm_to_m(0.1)
    if control is None:
        assert summary["min_distance_by_target_nm"][0] < 0.01
        return
    assert summary["ds_violations"] == 0, summary["min_distance_by_target_nm"]
    assert summary["back_on_course"]
