"""COLREG encounter classification and the give-way alteration (Rules 8, 13–17).

Pure numerics for Rules 8 and 13–17 of the International Regulations for Preventing Collisions
at Sea (COLREG 1972) between two power-driven vessels in sight of one another, in the frame and
units of docs/architecture.md §3: positions ``north``, ``east`` (m), courses and bearings
clockwise from north (rad), speeds (m/s), alterations positive to starboard. A ship's heading is
taken equal to its course over ground (no leeway or drift angle). Whether a recorded run
complied with these rules is assessed by :mod:`navgame.models.compliance`.

**Relative bearings.** With ``B`` the true bearing of the other vessel from this one,

* ``beta  = B - course`` wrapped to (-pi, pi]: the other vessel seen from this vessel's heading
  (``> 0`` starboard side, ``< 0`` port side);
* ``alpha = (B + pi) - other_course`` wrapped to (-pi, pi]: this vessel seen from the other's
  heading.

Both are computed from the same position difference, so swapping the two vessels swaps ``beta``
and ``alpha`` exactly (the classification is exactly antisymmetric, see below).

**Sectors** (``overtaking_sector`` = 67.5 deg, the stern-light half-arc of Rule 21(d);
``head_on_sector`` = 6 deg by default, the "nearly ahead / nearly reciprocal" of Rule 14):

=====================  ==========================================================================
encounter              condition (first match, after ``TCPA > 0``)
=====================  ==========================================================================
``NONE``               ``TCPA <= 0``: not closing (receding, or the range stays constant)
``HEAD_ON``            ``|beta| <= s_h``, ``|alpha| <= s_h`` and the courses reciprocal within
                       ``s_h``: ``|pi - |other_course - course|| <= s_h`` (Rule 14(a), (b))
``OVERTAKING``         ``|alpha| > pi - s_o``: this vessel comes up with the other from more than
                       22.5 deg abaft the other's beam (Rule 13(b)); this vessel keeps out of
                       the way (Rule 13(a))
``OVERTAKEN``          ``|beta| > pi - s_o``: the other comes up from more than 22.5 deg abaft
                       this vessel's beam; this vessel stands on (Rule 17(a)(i))
``CROSSING_GIVE_WAY``  otherwise (both within ``pi - s_o`` of the other's heading, i.e. forward
                       of 22.5 deg abaft the beam) with ``beta - alpha > 0`` (Rule 15)
``CROSSING_STAND_ON``  otherwise with ``beta - alpha < 0`` (Rules 15 and 17)
``HEAD_ON``            otherwise, ``beta == alpha`` (within :data:`SIDE_TOLERANCE`): reciprocal
                       courses on parallel tracks seen outside the head-on sector (they pass
                       side by side, the tracks never cross, so Rule 15 cannot apply): Rule
                       14(c), "when in doubt ... assume that [a head-on situation] does exist"
                       (a parallel offset inside D_s has a growing bearing as the range closes)
=====================  ==========================================================================

The stern-sector boundary is strict: at exactly 112.5 deg from the heading a vessel is *not*
overtaking (Rule 13(b): "more than 22.5 degrees abaft her beam"); the head-on sector is closed
(``<= s_h``). The three head-on conditions are not redundant: ``|beta|, |alpha| <= s_h`` alone
would allow course errors up to ``2 s_h``.

*Crossing roles.* Rule 15 says that the vessel "which has the other on her own starboard side"
keeps out of the way. On a collision course the two relative bearings always have opposite
signs (the two ships and the collision point form a triangle, traversed in opposite senses from
the two ships), so ``beta > 0 > alpha`` (give way) or ``beta < 0 < alpha`` (stand on), and the
rule ``beta - alpha > 0`` is exactly Rule 15. In a near-miss geometry both vessels may see each
other on the same side; then the one that sees the other further to starboard gives way. The
criterion is antisymmetric, so whenever A is ``CROSSING_GIVE_WAY`` to B, B is
``CROSSING_STAND_ON`` to A; head-on is symmetric; ``OVERTAKING`` and ``OVERTAKEN`` are each
other's mirror (both at once is impossible while closing: the overtaken vessel's velocity points
away from the overtaking one, whose velocity points towards it).

>>> import math
>>> # other vessel 4 nm on the starboard bow, steering west: this vessel gives way (Rule 15)
>>> classify_encounter(0.0, 0.0, 0.0, 5.0, 5000.0, 5000.0, 1.5 * math.pi, 5.0).name
'CROSSING_GIVE_WAY'
>>> classify_encounter(5000.0, 5000.0, 1.5 * math.pi, 5.0, 0.0, 0.0, 0.0, 5.0).name
'CROSSING_STAND_ON'
"""
from __future__ import annotations

import enum
import math

import numpy as np

from .kinematics import cpa
from .metrics import angle_difference

#: ``|beta - alpha|`` (rad) at or below this counts as 0 (exactly reciprocal courses, passing
#: side by side outside the head-on sector: Rule 14(c)), so that rounding cannot pick a
#: crossing role.
SIDE_TOLERANCE = 1e-9


class Encounter(enum.IntEnum):
    """Encounter type of one vessel with another, from the first vessel's point of view."""

    NONE = 0                #: no encounter: receding, or outside every sector rule
    HEAD_ON = 1             #: Rule 14: reciprocal or nearly reciprocal courses; both alter to starboard
    CROSSING_GIVE_WAY = 2   #: Rule 15: the other vessel is on my starboard side, I give way
    CROSSING_STAND_ON = 3   #: Rules 15/17: the other vessel is on my port side, I stand on
    OVERTAKING = 4          #: Rule 13: I am overtaking the other, I give way
    OVERTAKEN = 5           #: Rule 13: the other is overtaking me, I stand on


_GIVE_WAY = frozenset({Encounter.HEAD_ON, Encounter.CROSSING_GIVE_WAY, Encounter.OVERTAKING})
_STAND_ON = frozenset({Encounter.CROSSING_STAND_ON, Encounter.OVERTAKEN})
#: The give-way and stand-on encounters as integer codes, for ``np.isin`` over code arrays.
GIVE_WAY_CODES = tuple(sorted(int(e) for e in _GIVE_WAY))
STAND_ON_CODES = tuple(sorted(int(e) for e in _STAND_ON))


def _check_sectors(head_on_sector: float, overtaking_sector: float) -> None:
    if not (math.isfinite(head_on_sector) and 0.0 <= head_on_sector <= 0.5 * math.pi):
        raise ValueError(f"head_on_sector = {head_on_sector!r} must be in [0, pi/2] rad")
    if not (math.isfinite(overtaking_sector) and 0.0 <= overtaking_sector <= 0.5 * math.pi):
        raise ValueError(f"overtaking_sector = {overtaking_sector!r} must be in [0, pi/2] rad")


def relative_bearings(north, east, course, other_north, other_east, other_course):
    """``(beta, alpha)``: the other seen from this heading, this seen from the other's heading.

    The relative bearings of the module docstring, both in (-pi, pi], positive to starboard.
    ``alpha`` uses the negated position difference, so that swapping the vessels swaps the
    results exactly. The arguments broadcast.

    >>> import math
    >>> beta, alpha = relative_bearings(0.0, 0.0, 0.0, 1000.0, 1000.0, 1.5 * math.pi)
    >>> round(math.degrees(beta)), round(math.degrees(alpha))
    (45, -45)
    """
    d_north = np.subtract(other_north, north, dtype=float)
    d_east = np.subtract(other_east, east, dtype=float)
    beta = angle_difference(np.arctan2(d_east, d_north), course)
    alpha = angle_difference(np.arctan2(-d_east, -d_north), other_course)
    return beta, alpha


def classify_encounters(north, east, course, speed, other_north, other_east, other_course,
                        other_speed, *, head_on_sector: float = math.radians(6.0),
                        overtaking_sector: float = math.radians(67.5)) -> np.ndarray:
    """Vectorised :func:`classify_encounter`: the arguments broadcast; ``Encounter`` values as ints.

    Parameters
    ----------
    north, east, course, speed
        This vessel: position (m), course = heading (rad from north), speed (m/s).
    other_north, other_east, other_course, other_speed
        The other vessel, likewise.
    head_on_sector
        ``s_h`` (rad): half-width of "ahead or nearly ahead" and the tolerance of "reciprocal or
        nearly reciprocal courses" of Rule 14; in [0, pi/2].
    overtaking_sector
        ``s_o`` (rad): half-width of the stern sector of Rule 13(b) (67.5 deg: more than 22.5 deg
        abaft the beam); in [0, pi/2].

    Returns
    -------
    numpy.ndarray
        ``int8`` array of :class:`Encounter` values with the broadcast shape (see the module
        docstring for the sector definitions).

    Examples
    --------
    >>> import math
    >>> classify_encounters([0.0, 0.0], 0.0, 0.0, 5.0, [9000.0, -3000.0], 0.0,
    ...                     [math.pi, 0.0], [5.0, 8.0]).tolist()   # head-on; overtaken from astern
    [1, 5]
    """
    _check_sectors(float(head_on_sector), float(overtaking_sector))
    _, tcpa = cpa(north, east, speed, course, other_north, other_east, other_speed, other_course)
    beta, alpha = relative_bearings(north, east, course, other_north, other_east, other_course)
    beta, alpha, tcpa = np.broadcast_arrays(beta, alpha, tcpa)
    closing = tcpa > 0.0
    abaft_limit = math.pi - overtaking_sector
    other_abaft = np.abs(beta) > abaft_limit          # the other is abaft my beam sector limit
    this_abaft = np.abs(alpha) > abaft_limit          # I am abaft the other's beam sector limit
    reciprocity = np.abs(math.pi - np.abs(angle_difference(other_course, course)))
    head_on = (closing & (np.abs(beta) <= head_on_sector) & (np.abs(alpha) <= head_on_sector)
               & (reciprocity <= head_on_sector))
    forward = closing & ~head_on & ~other_abaft & ~this_abaft
    side = beta - alpha                               # > 0: I see the other further to starboard
    side = np.where(np.abs(side) <= SIDE_TOLERANCE, 0.0, side)
    result = np.full(beta.shape, int(Encounter.NONE), dtype=np.int8)
    result[head_on] = Encounter.HEAD_ON
    result[closing & this_abaft & ~other_abaft] = Encounter.OVERTAKING
    result[closing & other_abaft & ~this_abaft] = Encounter.OVERTAKEN
    result[forward & (side > 0.0)] = Encounter.CROSSING_GIVE_WAY
    result[forward & (side < 0.0)] = Encounter.CROSSING_STAND_ON
    # Rule 14(c): reciprocal courses (within the head-on sector) that see each other on the same
    # side at the same angle never cross tracks; when in doubt the situation is head-on
    result[forward & (side == 0.0) & (reciprocity <= head_on_sector)] = Encounter.HEAD_ON
    return result


def classify_encounter(north: float, east: float, course: float, speed: float,
                       other_north: float, other_east: float, other_course: float,
                       other_speed: float, *, head_on_sector: float = math.radians(6.0),
                       overtaking_sector: float = math.radians(67.5)) -> Encounter:
    """The COLREG encounter of this vessel with the other one, from this vessel's point of view.

    Rules 13 (overtaking), 14 (head-on) and 15 (crossing), with the sectors of the module
    docstring: not closing (``TCPA <= 0``) is ``NONE``; head-on when each sees the other within
    ``head_on_sector`` of its heading on courses reciprocal within ``head_on_sector``;
    overtaking/overtaken when the vessel coming up is more than ``pi - overtaking_sector``
    (112.5 deg) from the other's heading; crossing otherwise, the vessel that has the other on
    its starboard side giving way.

    Parameters
    ----------
    north, east, course, speed, other_north, other_east, other_course, other_speed, head_on_sector, overtaking_sector
        As in :func:`classify_encounters` (scalars).

    Returns
    -------
    Encounter

    Examples
    --------
    >>> import math
    >>> # a slower vessel 2 km ahead on the same course: this vessel is overtaking (Rule 13)
    >>> classify_encounter(0.0, 0.0, 0.0, 7.0, 2000.0, 100.0, 0.0, 4.0).name
    'OVERTAKING'
    >>> classify_encounter(2000.0, 100.0, 0.0, 4.0, 0.0, 0.0, 0.0, 7.0).name
    'OVERTAKEN'
    >>> classify_encounter(0.0, 0.0, 0.0, 7.0, -2000.0, 0.0, 0.0, 4.0).name   # dropping astern
    'NONE'
    """
    code = classify_encounters(north, east, course, speed, other_north, other_east, other_course,
                               other_speed, head_on_sector=head_on_sector,
                               overtaking_sector=overtaking_sector)
    if code.ndim != 0:
        raise ValueError("classify_encounter takes scalars; use classify_encounters for arrays")
    return Encounter(int(code))


def gives_way(encounter) -> bool:
    """Whether this vessel must keep out of the way: head-on (Rule 14), crossing with the other on
    its starboard side (Rule 15), overtaking (Rule 13).

    >>> gives_way(Encounter.HEAD_ON), gives_way(Encounter.OVERTAKEN), gives_way(2)
    (True, False, True)
    """
    return Encounter(int(encounter)) in _GIVE_WAY


def stands_on(encounter) -> bool:
    """Whether this vessel keeps course and speed (Rule 17(a)(i)): crossing with the other on its
    port side (Rule 15), or being overtaken (Rule 13).

    >>> stands_on(Encounter.CROSSING_STAND_ON), stands_on(Encounter.HEAD_ON)
    (True, False)
    """
    return Encounter(int(encounter)) in _STAND_ON


def keeps_clear(north: float, east: float, course, speed: float, other_north: float,
                other_east: float, other_course: float, other_speed: float,
                safe_distance: float):
    """Whether this vessel on ``course`` (rad, scalar or array) at ``speed`` keeps clear of the
    other keeping course and speed: ``DCPA >= safe_distance``, or ``TCPA <= 0`` (the range opens
    from now on). The sufficiency test of :func:`give_way_alteration` (Rules 8, 16)."""
    dcpa, tcpa = cpa(north, east, speed, course, other_north, other_east, other_speed, other_course)
    return (dcpa >= safe_distance) | (tcpa <= 0.0)


def give_way_alteration(north: float, east: float, course: float, speed: float,
                        other_north: float, other_east: float, other_course: float,
                        other_speed: float, safe_distance: float, *,
                        step: float = math.radians(5.0),
                        max_alteration: float = math.radians(90.0)) -> float:
    """The smallest starboard alteration of this vessel's course that keeps clear of the other.

    Rules 8 (action to avoid collision: passing at a safe distance) and 16 (the give-way vessel
    keeps well clear), with Rules 14/15 (alter to starboard). Candidates are ``0, step, 2 step,
    ...`` up to ``max_alteration`` (and ``max_alteration`` itself when it is not a multiple of
    ``step``), tried in that order; a candidate ``a`` is sufficient when, with this vessel on
    ``course + a`` at its speed and the other keeping course and speed
    (:func:`navgame.models.kinematics.cpa`),

    * ``DCPA >= safe_distance``, or
    * ``TCPA <= 0``: the range opens from now on (the other passes clear astern). The kinematics
      then report ``DCPA`` = the present range.

    Parameters
    ----------
    north, east, course, speed
        This vessel (m, rad, m/s).
    other_north, other_east, other_course, other_speed
        The other vessel (m, rad, m/s).
    safe_distance
        ``D_s`` (m), > 0.
    step, max_alteration
        Alteration step (> 0) and the largest alteration (>= 0, <= pi), rad.

    Returns
    -------
    float
        The alteration (rad, >= 0); ``max_alteration`` when no candidate suffices.

    Examples
    --------
    >>> import math
    >>> # head-on, 6 nm apart at 10 kn each, D_s = 1 nm
    >>> a = give_way_alteration(0.0, 0.0, 0.0, 5.144, 11112.0, 0.0, math.pi, 5.144, 1852.0)
    >>> round(math.degrees(a))
    20
    """
    if not (math.isfinite(safe_distance) and safe_distance > 0.0):
        raise ValueError(f"safe_distance = {safe_distance!r} must be finite and > 0")
    if not (math.isfinite(step) and step > 0.0):
        raise ValueError(f"step = {step!r} must be finite and > 0")
    if not (math.isfinite(max_alteration) and 0.0 <= max_alteration <= math.pi):
        raise ValueError(f"max_alteration = {max_alteration!r} must be in [0, pi] rad")
    count = int(math.floor(max_alteration / step + 1e-9))
    candidates = np.arange(count + 1) * step
    if max_alteration - candidates[-1] > 1e-12:
        candidates = np.append(candidates, max_alteration)
    sufficient = keeps_clear(north, east, course + candidates, speed, other_north, other_east,
                             other_course, other_speed, safe_distance)
    return float(candidates[int(np.argmax(sufficient))]) if sufficient.any() else float(max_alteration)
