"""The best passing distance any own manoeuvre can keep (navgame.models.reachability).

The bound is checked against what it claims from both sides: no constant own velocity and no
piecewise-constant path (random, and optimised by scipy) keeps more than it, and the best
constant velocity reaches it.
"""
import math

import numpy as np
import pytest
from scipy.optimize import minimize

from navgame.models.reachability import best_passing_distance, best_passing_distance_all

KN = 1852.0 / 3600.0


def constant_velocity_best(rel_n, rel_e, vtn, vte, max_speed, headings=7200, speeds=9):
    """The largest closest-approach distance over a grid of constant own velocities."""
    best = 0.0
    for speed in np.linspace(0.0, max_speed, speeds):
        course = np.linspace(0.0, 2.0 * math.pi, headings, endpoint=False)
        wn, we = vtn - speed * np.cos(course), vte - speed * np.sin(course)     # target rel. velocity
        w2 = wn * wn + we * we
        tcpa = np.where(w2 > 0, -(rel_n * wn + rel_e * we) / np.where(w2 > 0, w2, 1.0), 0.0)
        tcpa = np.maximum(tcpa, 0.0)
        best = max(best, float(np.max(np.hypot(rel_n + wn * tcpa, rel_e + we * tcpa))))
    return best


def path_min_distance(rel_n, rel_e, vtn, vte, legs, leg_time, tail_time, dt=1.0):
    """Smallest sampled distance to the target of an own path of constant-velocity legs
    ``[(course, speed), ...]`` of ``leg_time`` s each, the last one held ``tail_time`` more."""
    n, e, smallest = rel_n, rel_e, math.hypot(rel_n, rel_e)
    durations = [leg_time] * (len(legs) - 1) + [leg_time + tail_time]
    for (course, speed), duration in zip(legs, durations):
        wn, we = vtn - speed * math.cos(course), vte - speed * math.sin(course)
        t = np.arange(dt, duration + dt / 2, dt)
        smallest = min(smallest, float(np.min(np.hypot(n + wn * t, e + we * t))))
        n, e = n + wn * duration, e + we * duration
    return smallest


def random_geometry(rng):
    """A target 1-6 nm off in any direction, on any course, faster than the own ship."""
    range_ = rng.uniform(1.0, 6.0) * 1852.0
    bearing, course = rng.uniform(0.0, 2.0 * math.pi, 2)
    max_speed = rng.uniform(6.0, 16.0) * KN
    speed = max_speed * rng.uniform(1.1, 2.5)
    return (range_ * math.cos(bearing), range_ * math.sin(bearing),
            speed * math.cos(course), speed * math.sin(course), max_speed)


def test_an_overtaker_dead_astern_is_kept_off_at_range_times_the_speed_ratio():
    # a 12-kn ship, an 18-kn ship 1.5 nm astern on the same course (the benchmark's
    # overtaken_x000_k15_t15): R V / S = 1.0 nm exactly
    bound = best_passing_distance(-1.5 * 1852.0, 0.0, 18.0 * KN, 0.0, 12.0 * KN)
    assert bound == pytest.approx(1852.0, rel=1e-12)


def test_a_target_the_own_ship_can_outrun_or_match_leaves_the_present_range():
    assert best_passing_distance(3000.0, 4000.0, -5.0, 0.0, 5.0) == pytest.approx(5000.0)
    assert best_passing_distance(3000.0, 4000.0, 0.0, 0.0, 0.0) == pytest.approx(5000.0)
    with pytest.raises(ValueError, match="max_speed"):
        best_passing_distance(1.0, 1.0, 1.0, 1.0, -1.0)


def test_a_receding_faster_target_is_never_nearer_than_now():
    # the target is ahead and pulls away: the own ship just holds its range
    assert best_passing_distance(2000.0, 0.0, 10.0, 0.0, 5.0) == pytest.approx(2000.0)


@pytest.mark.parametrize("seed", range(40))
def test_the_best_constant_velocity_reaches_the_bound_and_none_exceeds_it(seed):
    geometry = random_geometry(np.random.default_rng(seed))
    bound = best_passing_distance(*geometry)
    grid = constant_velocity_best(*geometry)
    assert grid <= bound + 1e-6                 # nothing beats it
    assert grid >= bound - 2e-3 * bound - 1.0   # and the grid's best comes within its resolution


@pytest.mark.parametrize("seed", range(20))
def test_no_path_of_turns_and_speed_changes_keeps_more_than_the_bound(seed):
    rng = np.random.default_rng(1000 + seed)
    rel_n, rel_e, vtn, vte, max_speed = geometry = random_geometry(rng)
    bound = best_passing_distance(*geometry)
    target_speed = math.hypot(vtn, vte)
    leg_time = 120.0
    tail = 4.0 * (math.hypot(rel_n, rel_e) + 2.0 * bound) / (target_speed - max_speed)
    dt = 1.0
    slack = (target_speed + max_speed) * dt     # a sampled minimum may miss the true one by this

    def kept(x):                                # x: 4 legs of (course, speed fraction)
        legs = [(x[2 * k], max_speed * min(1.0, max(0.0, x[2 * k + 1]))) for k in range(4)]
        return path_min_distance(rel_n, rel_e, vtn, vte, legs, leg_time, tail, dt)

    random_best = max(kept(np.r_[rng.uniform(0, 2 * math.pi, 4), rng.uniform(0, 1, 4)][[0, 4, 1, 5, 2, 6, 3, 7]])
                      for _ in range(30))
    start = np.ravel([[math.atan2(-vte, -vtn) + math.pi / 2, 1.0]] * 4)
    optimised = -minimize(lambda x: -kept(x), start, method="Nelder-Mead",
                          options={"maxiter": 400, "xatol": 1e-3, "fatol": 0.01}).fun
    assert max(random_best, optimised) <= bound + slack


def test_several_targets_give_the_smallest_of_their_bounds():
    one = best_passing_distance(-2778.0, 0.0, 9.26, 0.0, 6.17)
    two = best_passing_distance(0.0, 5000.0, 0.0, -3.0, 6.17)
    assert best_passing_distance_all([-2778.0, 0.0], [0.0, 5000.0], [9.26, 0.0], [0.0, -3.0],
                                     6.17) == pytest.approx(min(one, two))
    assert best_passing_distance_all([], [], [], [], 6.17) == math.inf
