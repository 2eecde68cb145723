import doctest
import math

import numpy as np
import pytest

import navgame.models.autopilot
import navgame.models.kinematics
import navgame.models.ship
import navgame.models.units as units


@pytest.mark.parametrize("module", [units, navgame.models.kinematics, navgame.models.ship,
                                    navgame.models.autopilot])
def test_doctests_run(module):
    result = doctest.testmod(module)
    assert result.failed == 0 and result.attempted > 0


@pytest.mark.parametrize("angle,expected", [(0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi),
                                            (3 * math.pi / 2, -math.pi / 2), (-7.0, -7.0 + 2 * math.pi)])
def test_wrap_to_pi_half_open_interval(angle, expected):
    assert units.wrap_to_pi(angle) == pytest.approx(expected)
    assert units.wrap_to_pi(np.array([angle]))[0] == pytest.approx(expected)


def test_wrap_to_2pi_and_conversions_round_trip():
    assert units.wrap_to_2pi(-0.1) == pytest.approx(2 * math.pi - 0.1)
    assert units.wrap_to_2pi(2 * math.pi) == 0.0
    assert units.mps_to_knots(units.knots_to_mps(12.3)) == pytest.approx(12.3)
    assert units.m_to_nm(units.nm_to_m(4.2)) == pytest.approx(4.2)
    assert units.s_to_minutes(units.minutes_to_s(6.0)) == pytest.approx(6.0)
