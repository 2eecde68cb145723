"""COLREG compliance of a recorded run: the own ship's conduct towards one target, and its cost.

:func:`assess_colregs` judges the own ship of a run, sampled in time, against one target by the
rules of :mod:`navgame.models.colregs`: risk of collision (Rule 7) within an assessment range,
the encounter where it begins (Rules 13–15), then the own ship's action as the give-way vessel
(Rules 8, 14–16), as the stand-on vessel (Rule 17(a)(i)) and towards a vessel on its starboard
bow (Rules 17(c), 19(d)(i)); the result is a :class:`ColregAssessment`. :func:`path_length`
and :func:`time_lost` measure what the run's manoeuvres cost. Frame and units as in
:mod:`navgame.models.colregs` (m, rad clockwise from north, m/s, s; alterations positive to
starboard).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .colregs import Encounter, classify_encounter, relative_bearings
from .kinematics import cpa
from .metrics import angle_difference
from .units import nm_to_m

#: The beam: "forward of the beam" (Rule 19(d)(i)) is a relative bearing below this.
BEAM = math.radians(90.0)
#: Default ``assessment_range`` of :func:`assess_colregs`: 8 nm (the ARPA's long-range scale).
DEFAULT_ASSESSMENT_RANGE = nm_to_m(8.0)
#: A speed reduction within this fraction of the planned speed of an ordered one counts as
#: reached: the surge response (navgame.models.ship) approaches its order exponentially, so a
#: 12 -> 6 kn order read 6.004 kn at the closest approach of crossing_give_way_x315_k15_t20 and
#: a 50 % reduction, readily apparent by Rule 8(b), was never "reached" to 1e-9.
SPEED_REACHED = 0.01
#: Default ``stand_on_release_range`` of :func:`assess_colregs`: 2 nm.
DEFAULT_STAND_ON_RELEASE_RANGE = nm_to_m(2.0)


@dataclass(frozen=True)
class ColregAssessment:
    """COLREG assessment of one own-ship run against one target (see :func:`assess_colregs`).

    Attributes
    ----------
    encounter
        Classified (own ship's view) at ``first_time``; ``NONE`` if there never was risk.
    first_time
        s: the first sample within the assessment range with risk of collision
        (``DCPA < D_s`` and ``TCPA > 0``); ``nan`` if never.
    own_alteration
        rad, signed (+ starboard): the largest-magnitude course change of the own ship from its
        course at ``first_time`` over the window ``first_time`` ... closest approach; ``nan`` if
        there never was risk.
    starboard_when_give_way
        Rules 14/15/16, for ``HEAD_ON`` and ``CROSSING_GIVE_WAY``: whether the first significant
        alteration was to starboard (or, when there was none, whether the ships still passed at
        ``>= D_s``); ``None`` otherwise.
    no_port_for_starboard_bow
        Rules 17(c)/19(d)(i)-like: for a target on the starboard bow at ``first_time``, whether
        the own ship did not alter to port by ``significant`` or more; ``None`` otherwise.
    stood_on
        Rule 17(a)(i), for ``CROSSING_STAND_ON`` and ``OVERTAKEN``: whether the course stayed
        within ``significant`` of the course at ``first_time``, and the speed within
        ``significant_speed`` of the speed there, until the release or the closest approach;
        ``None`` otherwise.
    give_way_apparent
        Rule 8(b), for ``HEAD_ON``, ``CROSSING_GIVE_WAY`` and ``OVERTAKING`` when the own ship
        acted (a significant alteration or speed reduction in the window): whether its largest
        action was readily apparent, an alteration of at least ``apparent_alteration`` or a
        speed reduction of at least ``apparent_speed_reduction``; ``None`` otherwise.
    no_port_for_port_side
        Rule 17(c), for ``CROSSING_STAND_ON`` when the own ship altered course (significantly,
        in the window): whether it did not alter to port (the give-way vessel is on its port
        side); ``None`` otherwise.
    compliant
        Every applicable (not ``None``) check of ``starboard_when_give_way``,
        ``no_port_for_starboard_bow`` and ``stood_on`` is ``True`` (``give_way_apparent`` is
        reported beside it).
    """

    encounter: Encounter
    first_time: float
    own_alteration: float
    starboard_when_give_way: bool | None
    no_port_for_starboard_bow: bool | None
    stood_on: bool | None
    compliant: bool
    give_way_apparent: bool | None = None
    no_port_for_port_side: bool | None = None


def _series(name: str, value, length: int) -> np.ndarray:
    """``value`` as a finite 1-D float array of ``length`` (scalars are broadcast)."""
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(length, float(array))
    if array.shape != (length,):
        raise ValueError(f"{name}: shape {array.shape} does not match time's ({length},)")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: contains non-finite values")
    return array


def _cumulative_alteration(course: np.ndarray) -> np.ndarray:
    """Course change from ``course[0]`` at every sample (rad, + starboard), unwrapped sample by
    sample with :func:`navgame.models.metrics.angle_difference` (a turn through north stays a
    small turn; a round turn accumulates)."""
    steps = angle_difference(course[1:], course[:-1])
    return np.concatenate(([0.0], np.cumsum(steps)))


def _end_of_rise(magnitude: np.ndarray, start: int) -> int:
    """The last index of the rise of ``magnitude`` under way at ``start``: from ``start`` on, as
    long as the next sample is larger (a turn or a slowing down still developing); ``start``
    when it is not rising there."""
    rising = np.diff(magnitude[start:]) > 0.0
    return start + (int(np.argmin(rising)) if not rising.all() else rising.size)


def assess_colregs(time, own_north, own_east, own_course, own_speed, other_north, other_east,
                   other_course, other_speed, safe_distance: float, *,
                   assessment_range: float = DEFAULT_ASSESSMENT_RANGE,
                   stand_on_release_range: float = DEFAULT_STAND_ON_RELEASE_RANGE,
                   significant: float = math.radians(5.0),
                   own_plan: tuple[float, float] | None = None,
                   significant_speed: float = 0.1, apparent_alteration: float = math.radians(30.0),
                   apparent_speed_reduction: float = 0.5,
                   release_time: float | None = None) -> ColregAssessment:
    """Assess whether the own ship of a recorded run behaved as COLREG require against one target.

    Definitions (all from the recorded samples; the own ship's view):

    1. *Risk of collision* (Rule 7) at a sample: range ``<= assessment_range``, ``DCPA <
       safe_distance`` and ``TCPA > 0`` (:func:`navgame.models.kinematics.cpa`) of the target's
       recorded motion against the own ship's *reference* motion. ``first_time`` is the first
       such sample, and the encounter is :func:`~navgame.models.colregs.classify_encounter`
       there. Without one: ``NONE``, ``nan``, ``nan``, every check ``None``, compliant. With
       ``own_plan = (course0, speed0)`` the reference motion is the own ship's plan,
       dead-reckoned from its first sample: the encounter as it would develop had the own
       ship not manoeuvred, so an alteration made before the target came within
       ``assessment_range`` neither hides the encounter nor changes its type. Without it, the
       recorded own motion (the situation as an observer sees it at each sample).
    2. *Window*: ``first_time`` up to the sample of the smallest recorded range at or after it
       (the closest approach). The *alteration* at a sample is the own course change (unwrapped,
       + starboard) from ``course0`` with ``own_plan``, else from the course at ``first_time``;
       ``own_alteration`` is the one of largest magnitude in the window. An alteration is
       *significant* when ``|alteration| >= significant`` (5 deg: Rule 8(b), large enough to be
       readily apparent).
       The *speed reduction* at a sample is ``1 − u/u₀`` with ``u₀`` the planned speed (with
       ``own_plan``) or the speed at ``first_time``; it is significant from
       ``significant_speed`` (10 %). An *action* is a significant alteration or speed reduction.
    3. ``starboard_when_give_way`` (Rules 14(a), 15, 16), when the encounter is ``HEAD_ON`` or
       ``CROSSING_GIVE_WAY``: ``True`` if at the first action in the window the alteration is
       not a significant one to port (a starboard alteration, or a speed reduction on the
       course); ``False`` if it is to port. Without an action: ``True`` if the
       closest approach is still ``>= safe_distance`` (no action turned out to be needed, e.g.
       the target manoeuvred), ``False`` if not (the give-way vessel took no action, Rule 16).
       ``None`` for the other encounters (Rule 13 leaves the overtaking side free).
       ``give_way_apparent`` (Rule 8(b)) for the give-way encounters and overtaking when the own
       ship acted: the largest alteration at least ``apparent_alteration`` or the
       largest speed reduction at least ``apparent_speed_reduction`` (less :data:`SPEED_REACHED`,
       1 % of the speed: a speed order is approached exponentially), in the window extended
       through a turn or slowing down still developing at its end: the other vessel sees the
       whole action, and a turn away that opens the range at once puts the closest approach in
       the middle of the turn (``overtaking_x340_k07_t16``: a 30 deg turn ordered at 120 s,
       closest approach at 178 s, 18 deg reached by then).
    4. ``no_port_for_starboard_bow`` (Rule 17(c), Rule 19(d)(i)), when the target is on the
       starboard bow at ``first_time`` (relative bearing in [0, 90 deg]: forward of the
       starboard beam, Rule 19(d)(i)) and the own ship is
       not overtaking it (Rule 13 and the exception of Rule 19(d)(i)): ``True`` unless some
       alteration in the window is ``<= -significant`` (to port); ``None`` otherwise.
    5. ``stood_on`` (Rule 17(a)(i)), when the encounter is ``CROSSING_STAND_ON`` or
       ``OVERTAKEN``: ``True`` if ``|alteration| < significant`` and the speed reduction is below
       ``significant_speed`` at every window sample before the release: the range first down to
       ``stand_on_release_range``, or ``release_time`` (s) when that is earlier (the controller's
       own release, Rule 17(a)(ii), from its decision log); from there Rule 17(a)(ii) and (b)
       allow, and require, action. ``None`` otherwise.
    6. ``no_port_for_port_side`` (Rule 17(c)), when the encounter is ``CROSSING_STAND_ON`` and
       some alteration in the window is significant: ``True`` unless one is ``<= -significant``
       (to port, towards the give-way vessel on the port side); ``None`` otherwise.
    7. ``compliant``: every check of 3–5 that is not ``None`` is ``True`` (``give_way_apparent``
       and ``no_port_for_port_side`` apart).

    Parameters
    ----------
    time
        s, 1-D, strictly increasing.
    own_north, own_east, own_course, own_speed, other_north, other_east, other_course, other_speed
        m, m, rad, m/s: 1-D arrays of the same length as ``time`` (a scalar is taken as constant).
    safe_distance
        ``D_s`` (m), > 0.
    assessment_range
        m, > 0: risk of collision counts only within this range (default 8 nm = 14816 m).
    stand_on_release_range
        m, >= 0: a stand-on vessel may act once the range is down to this (default 2 nm =
        3704 m).
    significant
        rad, > 0: the smallest course change that counts as an alteration (default 5 deg).

    Returns
    -------
    ColregAssessment

    Examples
    --------
    >>> import numpy as np, math
    >>> t = np.arange(0.0, 1801.0, 10.0)
    >>> # own ship north at 5 m/s turns 30 deg to starboard at t = 300 s; a target crossing
    >>> # from starboard (heading west) on a collision course
    >>> own_course = np.where(t < 300.0, 0.0, math.radians(30.0))
    >>> own_n = np.concatenate(([0.0], np.cumsum(5.0 * np.cos(own_course[:-1]) * 10.0)))
    >>> own_e = np.concatenate(([0.0], np.cumsum(5.0 * np.sin(own_course[:-1]) * 10.0)))
    >>> a = assess_colregs(t, own_n, own_e, own_course, 5.0, 6000.0, 6000.0 - 5.0 * t,
    ...                    1.5 * math.pi, 5.0, 1852.0)
    >>> a.encounter.name, a.first_time, round(math.degrees(a.own_alteration))
    ('CROSSING_GIVE_WAY', 0.0, 30)
    >>> a.starboard_when_give_way, a.no_port_for_starboard_bow, a.stood_on, a.compliant
    (True, True, None, True)
    >>> a.give_way_apparent                     # 30 deg: readily apparent (Rule 8(b))
    True
    """
    time = np.asarray(time, dtype=float)
    if time.ndim != 1 or time.size == 0:
        raise ValueError(f"time: must be a non-empty 1-D array, got shape {time.shape}")
    time = _series("time", time, time.size)
    if np.any(np.diff(time) <= 0.0):
        raise ValueError("time: must be strictly increasing")
    n = time.size
    own_north, own_east, own_course, own_speed = (
        _series(name, value, n) for name, value in (
            ("own_north", own_north), ("own_east", own_east), ("own_course", own_course),
            ("own_speed", own_speed)))
    other_north, other_east, other_course, other_speed = (
        _series(name, value, n) for name, value in (
            ("other_north", other_north), ("other_east", other_east),
            ("other_course", other_course), ("other_speed", other_speed)))
    if not (math.isfinite(safe_distance) and safe_distance > 0.0):
        raise ValueError(f"safe_distance = {safe_distance!r} must be finite and > 0")
    if not (math.isfinite(assessment_range) and assessment_range > 0.0):
        raise ValueError(f"assessment_range = {assessment_range!r} must be finite and > 0")
    if not (math.isfinite(stand_on_release_range) and stand_on_release_range >= 0.0):
        raise ValueError(f"stand_on_release_range = {stand_on_release_range!r} must be finite "
                         "and >= 0")
    if not (math.isfinite(significant) and significant > 0.0):
        raise ValueError(f"significant = {significant!r} must be finite and > 0")

    range_ = np.hypot(other_north - own_north, other_east - own_east)
    if own_plan is None:
        ref_north, ref_east, ref_course, ref_speed = own_north, own_east, own_course, own_speed
    else:
        course0, speed0 = (float(v) for v in own_plan)
        if not (math.isfinite(course0) and math.isfinite(speed0) and speed0 >= 0.0):
            raise ValueError(f"own_plan = {own_plan!r}: course and speed must be finite, speed >= 0")
        elapsed = time - time[0]
        ref_north = own_north[0] + speed0 * math.cos(course0) * elapsed
        ref_east = own_east[0] + speed0 * math.sin(course0) * elapsed
        ref_course, ref_speed = np.full(n, course0), np.full(n, speed0)
    ref_range = np.hypot(other_north - ref_north, other_east - ref_east)
    dcpa, tcpa = cpa(ref_north, ref_east, ref_speed, ref_course,
                     other_north, other_east, other_speed, other_course)
    risk = (ref_range <= assessment_range) & (dcpa < safe_distance) & (tcpa > 0.0)
    if not risk.any():
        return ColregAssessment(Encounter.NONE, math.nan, math.nan, None, None, None, True, None)

    first = int(np.argmax(risk))
    closest = first + int(np.argmin(range_[first:]))
    encounter = classify_encounter(ref_north[first], ref_east[first], ref_course[first],
                                   ref_speed[first], other_north[first], other_east[first],
                                   other_course[first], other_speed[first])
    to_end = _cumulative_alteration(own_course[first:])     # from first_time to the run's end
    if own_plan is not None:                     # measured from the planned course
        to_end = to_end + float(angle_difference(own_course[first], ref_course[first]))
    speed0 = float(ref_speed[first])
    reduction_to_end = (1.0 - own_speed[first:] / speed0) if speed0 > 0.0 else np.zeros(to_end.size)
    samples = closest - first + 1                           # in the window
    alteration, reduction = to_end[:samples], reduction_to_end[:samples]
    own_alteration = float(alteration[int(np.argmax(np.abs(alteration)))])
    significant_at = np.flatnonzero(np.abs(alteration) >= significant)

    acted_at = np.flatnonzero((np.abs(alteration) >= significant) | (reduction >= significant_speed))

    starboard_when_give_way = None
    if encounter in (Encounter.HEAD_ON, Encounter.CROSSING_GIVE_WAY):
        if acted_at.size:
            starboard_when_give_way = bool(alteration[acted_at[0]] > -significant)
        else:
            starboard_when_give_way = bool(range_[closest] >= safe_distance)

    give_way_apparent = None
    if encounter in (Encounter.HEAD_ON, Encounter.CROSSING_GIVE_WAY, Encounter.OVERTAKING) \
            and acted_at.size:
        turned = np.abs(to_end[:_end_of_rise(np.abs(to_end), samples - 1) + 1]).max()
        slowed = reduction_to_end[:_end_of_rise(reduction_to_end, samples - 1) + 1].max()
        give_way_apparent = bool(turned >= apparent_alteration - 1e-9
                                 or slowed >= apparent_speed_reduction - SPEED_REACHED)

    no_port_for_starboard_bow = None
    beta, _ = relative_bearings(ref_north[first], ref_east[first], ref_course[first],
                                 other_north[first], other_east[first], other_course[first])
    if 0.0 <= float(beta) <= BEAM and encounter is not Encounter.OVERTAKING:
        no_port_for_starboard_bow = bool(alteration.min() > -significant)

    stood_on = None
    if encounter in (Encounter.CROSSING_STAND_ON, Encounter.OVERTAKEN):
        window = slice(first, closest + 1)
        released = range_[window] <= stand_on_release_range
        if release_time is not None:
            released |= time[window] >= release_time
        released = np.flatnonzero(released)
        bound = max(int(released[0]) if released.size else alteration.size, 1)
        stood_on = bool(np.all(np.abs(alteration[:bound]) < significant)
                        and np.all(reduction[:bound] < significant_speed))

    no_port_for_port_side = None
    if encounter is Encounter.CROSSING_STAND_ON and significant_at.size:
        no_port_for_port_side = bool(alteration.min() > -significant)

    # compliant keeps its meaning from before the speed and Rule 8(b) checks (the benchmark's
    # history compares by it); give_way_apparent and Rule 17(c) are reported beside it
    checks = (starboard_when_give_way, no_port_for_starboard_bow, stood_on)
    return ColregAssessment(encounter, float(time[first]), own_alteration, starboard_when_give_way,
                            no_port_for_starboard_bow, stood_on,
                            all(check for check in checks if check is not None), give_way_apparent,
                            no_port_for_port_side)


def path_length(north, east) -> float:
    """Length (m) of a sampled track: the sum of its straight segment lengths.

    >>> path_length([0.0, 3.0, 3.0], [0.0, 4.0, 10.0])
    11.0
    """
    north = np.asarray(north, dtype=float)
    east = np.asarray(east, dtype=float)
    if north.shape != east.shape or north.ndim != 1:
        raise ValueError(f"north and east must be 1-D of one shape, got {north.shape}, {east.shape}")
    return float(np.sum(np.hypot(np.diff(north), np.diff(east))))


def time_lost(time, own_north, own_east, course0: float, speed0: float,
              reference_distance: float | None = None) -> float:
    """Time (s) the own ship lost against sailing its initial course line at its initial speed.

    ``time_lost = (reference_distance - made_good) / speed0`` with

    * ``made_good = (n[-1] - n[0]) cos(course0) + (e[-1] - e[0]) sin(course0)``, the distance the
      own ship made good along ``course0`` over the run (a detour and a reduced speed both lower
      it; cross-track distance does not count);
    * ``reference_distance`` the distance the reference ship, sailing ``course0`` at ``speed0``
      from the same start, would have made good; by default ``speed0 * (time[-1] - time[0])``.
      Pass it to compare against another reference (e.g. the distance made good by a
      course-keeping run of the same scenario).

    The result is the extra time the own ship would need, at ``speed0``, to catch up with the
    reference ship along the course line: 0 for a ship that kept course and speed, positive when
    it lost ground (negative if it gained, e.g. by speeding up).

    Parameters
    ----------
    time
        s, 1-D (at least the first and last sample are used).
    own_north, own_east
        m, the own ship's track, same length as ``time``.
    course0, speed0
        rad, m/s (> 0): the initial course and speed.
    reference_distance
        m, or None for ``speed0 * (time[-1] - time[0])``.

    Examples
    --------
    >>> # 1000 s at 5 m/s, sailing 60 deg off the course line: made good 2500 m of 5000 m
    >>> import math, numpy as np
    >>> t = np.array([0.0, 1000.0])
    >>> round(time_lost(t, [0.0, 5000 * math.cos(math.radians(60))],
    ...                 [0.0, 5000 * math.sin(math.radians(60))], 0.0, 5.0), 6)
    500.0
    """
    time = np.asarray(time, dtype=float)
    own_north = np.asarray(own_north, dtype=float)
    own_east = np.asarray(own_east, dtype=float)
    if time.ndim != 1 or time.size == 0 or own_north.shape != time.shape \
            or own_east.shape != time.shape:
        raise ValueError("time, own_north and own_east must be non-empty 1-D arrays of one length")
    if not (math.isfinite(speed0) and speed0 > 0.0):
        raise ValueError(f"speed0 = {speed0!r} must be finite and > 0")
    if reference_distance is None:
        reference_distance = speed0 * float(time[-1] - time[0])
    made_good = ((own_north[-1] - own_north[0]) * math.cos(course0)
                 + (own_east[-1] - own_east[0]) * math.sin(course0))
    return float((reference_distance - made_good) / speed0)
