"""DCPA/TCPA on hand-computed encounters (docs/architecture.md §4 Kinematics), shapes and
finiteness."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from navgame.models.kinematics import (course_speed, cpa, dcpa_tcpa, position_from_range_bearing,
                                       range_bearing, relative_motion)
from navgame.models.units import knots_to_mps, nm_to_m

NM = nm_to_m(1.0)
KN = knots_to_mps(1.0)
NORTH, EAST, SOUTH, WEST = 0.0, math.pi / 2, math.pi, 3 * math.pi / 2


def _cpa(own, target):
    """``own``/``target`` = (north_nm, east_nm, speed_kn, course_rad) -> (DCPA nm, TCPA min)."""
    d, t = cpa(own[0] * NM, own[1] * NM, own[2] * KN, own[3],
               target[0] * NM, target[1] * NM, target[2] * KN, target[3])
    return float(d) / NM, float(t) / 60.0


def test_head_on():
    # 6 nm apart, closing at 10 + 10 kn: CPA 0 after 6/20 h = 18 min.
    dcpa, tcpa = _cpa((0, 0, 10, NORTH), (6, 0, 10, SOUTH))
    assert dcpa == pytest.approx(0.0, abs=1e-9)
    assert tcpa == pytest.approx(18.0)


def test_head_on_with_lateral_offset():
    # Passing 0.5 nm apart: the offset is the DCPA, the time is unchanged.
    dcpa, tcpa = _cpa((0, 0, 10, NORTH), (6, 0.5, 10, SOUTH))
    assert dcpa == pytest.approx(0.5)
    assert tcpa == pytest.approx(18.0)


def test_crossing_on_collision_course():
    # Target 4 nm north, 4 nm east steering west at own speed: v = (-10, -10) kn, p = (4, 4) nm,
    # TCPA = |p|/|v| = 4 sqrt(2) / (10 sqrt(2)) h = 24 min, DCPA 0.
    dcpa, tcpa = _cpa((0, 0, 10, NORTH), (4, 4, 10, WEST))
    assert dcpa == pytest.approx(0.0, abs=1e-9)
    assert tcpa == pytest.approx(24.0)


def test_crossing_ahead():
    # Target 6 nm east steering west: p = (0, 6), v = (-10, -10): TCPA = 60/200 h = 18 min,
    # CPA point p + v t = (-3, 3) nm, DCPA = 3 sqrt(2) nm.
    dcpa, tcpa = _cpa((0, 0, 10, NORTH), (0, 6, 10, WEST))
    assert tcpa == pytest.approx(18.0)
    assert dcpa == pytest.approx(3.0 * math.sqrt(2.0))


def test_overtaking():
    # Own 12 kn overtakes a 6 kn target 2 nm ahead, 0.5 nm to starboard: 2/6 h = 20 min, 0.5 nm.
    dcpa, tcpa = _cpa((0, 0, 12, NORTH), (2, 0.5, 6, NORTH))
    assert tcpa == pytest.approx(20.0)
    assert dcpa == pytest.approx(0.5)


def test_parallel_same_speed_keeps_present_range():
    dcpa, tcpa = _cpa((0, 0, 10, NORTH), (1, 2, 10, NORTH))
    assert dcpa == pytest.approx(math.hypot(1, 2))
    assert tcpa == 0.0


def test_receding_target_has_cpa_now():
    # Target ahead running away faster: TCPA would be negative; defined as 0, DCPA = range.
    dcpa, tcpa = _cpa((0, 0, 10, NORTH), (3, 1, 15, NORTH))
    assert tcpa == 0.0
    assert dcpa == pytest.approx(math.hypot(3, 1))


def test_stationary_target():
    # A buoy 3 nm ahead, 1 nm to port, own 10 kn: 3/10 h = 18 min, 1 nm.
    dcpa, tcpa = _cpa((0, 0, 10, NORTH), (3, -1, 0, 0.0))
    assert tcpa == pytest.approx(18.0)
    assert dcpa == pytest.approx(1.0)


@pytest.mark.parametrize("speed_kn", [0.0, 10.0])
def test_coincident_positions(speed_kn):
    dcpa, tcpa = _cpa((2, 3, 10, NORTH), (2, 3, speed_kn, EAST))
    assert (dcpa, tcpa) == (0.0, 0.0)


def test_tiny_relative_speed_counts_as_zero():
    d, t = dcpa_tcpa(1000.0, 0.0, -1e-12, 0.0)
    assert (float(d), float(t)) == (1000.0, 0.0)


def test_vectorised_shapes_broadcast_and_match_scalar_calls():
    rng = np.random.default_rng(4)
    pn, pe = rng.normal(0, 5000, (3, 1)), rng.normal(0, 5000, (3, 1))
    vn, ve = rng.normal(0, 5, (1, 4)), rng.normal(0, 5, (1, 4))
    d, t = dcpa_tcpa(pn, pe, vn, ve)
    assert d.shape == t.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            ds, ts = dcpa_tcpa(pn[i, 0], pe[i, 0], vn[0, j], ve[0, j])
            assert (d[i, j], t[i, j]) == (ds, ts)


def test_relative_motion_and_geometry_helpers():
    pn, pe, vn, ve = relative_motion(0.0, 0.0, 5.0, NORTH, 100.0, 100.0, 5.0, EAST)
    assert (float(pn), float(pe)) == (100.0, 100.0)
    assert float(vn) == pytest.approx(-5.0) and float(ve) == pytest.approx(5.0)
    r, b = range_bearing(np.array([-1.0]), np.array([-1.0]))
    assert r[0] == pytest.approx(math.sqrt(2)) and math.degrees(b[0]) == pytest.approx(225.0)
    n, e = position_from_range_bearing(r, b)
    assert (n[0], e[0]) == (pytest.approx(-1.0), pytest.approx(-1.0))
    c, s = course_speed(np.array([0.0]), np.array([-3.0]))
    assert math.degrees(c[0]) == pytest.approx(270.0) and s[0] == 3.0


finite = st.floats(-1e8, 1e8, allow_nan=False, allow_infinity=False)
speeds = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(finite, finite, speeds, speeds)
def test_finite_input_gives_finite_and_consistent_output(pn, pe, vn, ve):
    d, t = dcpa_tcpa(pn, pe, vn, ve)
    assert np.isfinite(d) and np.isfinite(t)
    assert t >= 0.0
    rng = math.hypot(pn, pe)
    assert d <= rng * (1 + 1e-12) + 1e-9
    # No later time on the relative track is closer than the CPA.
    for later in (0.0, 0.5 * float(t), 2.0 * float(t) + 1.0):
        assert d <= math.hypot(pn + vn * later, pe + ve * later) * (1 + 1e-9) + 1e-6


def test_dcpa_tcpa_buffers_give_the_plain_formula_bit_for_bit():
    # dcpa_tcpa computes in two buffers (for speed); the values must be those of the plain
    # expressions of the module docstring, operation for operation, under broadcasting, for
    # still and receding geometries, and scalars stay scalars.
    rng = np.random.default_rng(3)

    def plain(pn, pe, vn, ve):
        pn, pe, vn, ve = np.broadcast_arrays(*(np.asarray(x, float) for x in (pn, pe, vn, ve)))
        speed_sq = vn * vn + ve * ve
        moving = speed_sq > 1e-18
        t = np.maximum(np.where(moving, -(pn * vn + pe * ve) / np.where(moving, speed_sq, 1.0), 0.0), 0.0)
        return np.hypot(pn + vn * t, pe + ve * t), t

    for _ in range(300):
        full = tuple(rng.integers(1, 5, size=3))
        args = [rng.normal(scale=10.0 ** rng.integers(-3, 4),
                           size=tuple(n if rng.random() < 0.5 else 1 for n in full)) for _ in range(4)]
        if rng.random() < 0.2:
            args[2], args[3] = args[2] * 0.0, args[3] * 0.0          # no relative motion
        for got, want in zip(dcpa_tcpa(*args), plain(*args)):
            assert got.shape == want.shape
            np.testing.assert_array_equal(got, want)
    d, t = dcpa_tcpa(1000.0, 0.0, -5.0, 0.0)
    assert isinstance(d, np.float64) and isinstance(t, np.float64) and (d, t) == (0.0, 200.0)
