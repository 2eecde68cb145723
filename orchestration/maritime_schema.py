"""DNV maritime-schema traffic situations: reading, the geographic frame, and import to TOML.

A ``TrafficSituation`` (the JSON format DNV's trafficgen writes; models in
``maritime_schema.types.caga``) gives each ship a WGS-84 position, speed and course over
ground (``sog`` in knots, ``cog`` in degrees). navgame's scenarios live in a local flat frame
with the own ship at the origin and each target at a distance and true bearing from it.

The frame (:class:`GeoFrame`) is the azimuthal equidistant one around the own ship's initial
position: a point's local ``(north, east)`` is its geodesic distance ``d`` and initial azimuth
``a`` from the origin as ``(d cos a, d sin a)`` (pymap3d's Vincenty solutions on WGS-84). The
import writes ``distance_nm = d / 1852`` and ``bearing_deg = a``, which is exactly how
:func:`~navgame.orchestration.system.system_from_scenario` places the targets, and the
OutputSchema export maps local positions back with the inverse, so positions round-trip to
Vincenty's precision (well under a metre).

What the import does with the rest of a situation:

* each ship's first route leg is its initial ``cog``; a target whose ``waypoints`` continue
  gets a timed course order (``manoeuvres``) when it reaches each further waypoint at its
  constant ``sog`` (turn radius and per-leg ``data`` are ignored); the own ship's route is not
  used: the own ship is the controlled one and keeps its initial ``cog`` as reference course;
* the ``[control]`` table gets navgame's defaults (game control G, strategy set E), the run time
  covers the latest closest approach on the initial courses plus 30 min (at least 30 min,
  ``--stop-time-s`` overrides it);
* names, ids and the geographic origin are written as comments; ``navgame run --output-schema
  --traffic-situation`` takes the ids and the origin from the situation file itself.

Every problem with the input file is an :class:`~navgame.orchestration.errors.InvalidInputError`
naming the file and the place (``targetShips[2].initial.sog``, ships counted from 1 like the
article's k) and the rule.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from navgame.models.kinematics import cpa
from navgame.models.units import deg_to_rad, knots_to_mps, m_to_nm

from .errors import InvalidInputError, ScenarioError
from .results import atomic_write_text
from .scenario import Control, Scenario, scenario_from_dict

MIN_STOP_TIME_S = 1800.0
STOP_MARGIN_S = 1800.0
#: Waypoints closer than this to the previous route point add no leg.
SAME_POINT_M = 1.0


@dataclass(frozen=True)
class GeoFrame:
    """Azimuthal equidistant local frame (north, east in metres) around ``latitude, longitude``."""

    latitude: float
    longitude: float

    def to_local(self, latitude, longitude) -> tuple[np.ndarray, np.ndarray]:
        """Local ``(north, east)`` of geodetic positions (degrees)."""
        from pymap3d.vincenty import vdist
        distance, azimuth = vdist(self.latitude, self.longitude, latitude, longitude)
        azimuth = np.radians(azimuth)
        return np.asarray(distance * np.cos(azimuth)), np.asarray(distance * np.sin(azimuth))

    def to_geodetic(self, north, east) -> tuple[np.ndarray, np.ndarray]:
        """Geodetic ``(latitude, longitude)`` in degrees (longitude in [-180, 180)) of local positions (m)."""
        from pymap3d.vincenty import vreckon
        north, east = np.asarray(north, float), np.asarray(east, float)
        distance = np.hypot(north, east)
        azimuth = np.mod(np.degrees(np.arctan2(east, north)), 360.0)
        latitude, longitude = vreckon(self.latitude, self.longitude, distance, azimuth)
        longitude = np.mod(np.asarray(longitude, float) + 180.0, 360.0) - 180.0   # vreckon: [0, 360)
        return np.asarray(latitude, float), longitude

    def distance_bearing(self, latitude: float, longitude: float) -> tuple[float, float]:
        """Geodesic distance (m) and initial azimuth (deg in [0, 360)) from the origin."""
        from pymap3d.vincenty import vdist
        distance, azimuth = vdist(self.latitude, self.longitude, latitude, longitude)
        return float(distance), float(np.mod(azimuth, 360.0))


def _format_loc(loc: tuple) -> str:
    """Pydantic location -> ``targetShips[2].initial.sog`` (union class tags dropped, lists from 1)."""
    text = ""
    for part in loc:
        if isinstance(part, int):
            text += f"[{part + 1}]"
        elif part and part[0].isupper():      # the class name pydantic adds for a Union member
            continue
        else:
            text += ("." if text else "") + str(part)
    return text or "(top level)"


def read_json(path: str | Path) -> object:
    """Parse a JSON file; every failure names the file (and line/column for syntax errors)."""
    path = Path(path)
    if not path.exists():
        raise InvalidInputError(f"{path}: file not found")
    if path.is_dir():
        raise InvalidInputError(f"{path}: is a directory, expected a JSON file")
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise InvalidInputError(f"{path}: cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise InvalidInputError(f"{path}: is not UTF-8 text (byte {exc.start})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InvalidInputError(f"{path}: not valid JSON: {exc.msg} at line {exc.lineno}, "
                                f"column {exc.colno}") from None


def load_traffic_situation(path: str | Path):
    """Read and validate a maritime-schema ``TrafficSituation`` JSON file."""
    from maritime_schema.types.caga import TrafficSituation
    from pydantic import ValidationError
    data = read_json(path)
    try:
        situation = TrafficSituation.model_validate(data)
    except ValidationError as exc:
        seen, problems = set(), []
        for error in exc.errors(include_url=False):
            where = _format_loc(tuple(error["loc"]))
            if (where, error["msg"]) in seen:
                continue
            seen.add((where, error["msg"]))
            given = error.get("input")
            shown = "" if isinstance(given, (dict, list)) or error["type"] == "missing" else f" (got {given!r})"
            problems.append(f"{where}: {error['msg']}{shown}")
        more = f" [and {len(problems) - 1} more problem(s)]" if len(problems) > 1 else ""
        raise InvalidInputError(f"{path}: not a maritime-schema TrafficSituation: {problems[0]}{more}") from None
    _require_initial(path, situation)
    return situation


def _require_initial(path, situation) -> None:
    ships = [("ownShip", situation.own_ship)] + [
        (f"targetShips[{k}]", ship) for k, ship in enumerate(situation.target_ships or [], start=1)]
    if len(ships) < 2:
        raise InvalidInputError(f"{path}: targetShips: at least one target ship is needed")
    for where, ship in ships:
        initial = ship.initial
        if initial is None:
            raise InvalidInputError(f"{path}: {where}.initial: missing (the start position, sog and cog)")
        for field, value in (("position", initial.position), ("sog", initial.sog), ("cog", initial.cog)):
            if value is None:
                raise InvalidInputError(f"{path}: {where}.initial.{field}: missing")
        if initial.position.latitude is None or initial.position.longitude is None:
            raise InvalidInputError(f"{path}: {where}.initial.position: needs latitude and longitude")


def frame_of(situation) -> GeoFrame:
    """The local frame of a situation: origin at the own ship's initial position."""
    position = situation.own_ship.initial.position
    return GeoFrame(float(position.latitude), float(position.longitude))


def _course(cog: float) -> float:
    return float(cog) % 360.0


def _manoeuvres(frame: GeoFrame, ship) -> list[dict]:
    """Timed course orders at the arrival at each waypoint after the first leg (constant sog)."""
    speed = knots_to_mps(float(ship.initial.sog))
    if speed <= 0.0 or not ship.waypoints:
        return []
    from pymap3d.vincenty import vdist
    points = [(float(ship.initial.position.latitude), float(ship.initial.position.longitude))]
    for waypoint in ship.waypoints:
        point = (float(waypoint.position.latitude), float(waypoint.position.longitude))
        if float(vdist(*points[-1], *point)[0]) > SAME_POINT_M:
            points.append(point)
    orders, travelled = [], 0.0
    for j in range(1, len(points) - 1):
        travelled += float(vdist(*points[j - 1], *points[j])[0])
        azimuth = float(np.mod(vdist(*points[j], *points[j + 1])[1], 360.0))
        orders.append({"time_s": round(travelled / speed, 3), "course_deg": azimuth % 360.0})
    return orders


def _stop_time(frame: GeoFrame, situation) -> float:
    own = situation.own_ship.initial
    worst = 0.0
    for ship in situation.target_ships:
        north, east = frame.to_local(ship.initial.position.latitude, ship.initial.position.longitude)
        _, tcpa = cpa(0.0, 0.0, knots_to_mps(own.sog), deg_to_rad(_course(own.cog)), float(north), float(east),
                      knots_to_mps(ship.initial.sog), deg_to_rad(_course(ship.initial.cog)))
        worst = max(worst, float(tcpa))
    return max(MIN_STOP_TIME_S, math.ceil((worst + STOP_MARGIN_S) / 60.0) * 60.0)


def scenario_data(situation, stop_time_s: float | None = None) -> dict:
    """The navgame scenario (as TOML-ready data) of a traffic situation."""
    frame = frame_of(situation)
    own = situation.own_ship.initial
    targets = []
    for ship in situation.target_ships:
        distance, bearing = frame.distance_bearing(ship.initial.position.latitude,
                                                   ship.initial.position.longitude)
        target = {"speed_kn": float(ship.initial.sog), "course_deg": _course(ship.initial.cog),
                  "distance_nm": float(m_to_nm(distance)), "bearing_deg": bearing}
        orders = _manoeuvres(frame, ship)
        if orders:
            target["manoeuvres"] = orders
        targets.append(target)
    control = {k: v for k, v in Control().model_dump().items() if v is not None}
    return {
        "title": situation.title or "Imported maritime-schema traffic situation",
        "simulation": {"stop_time_s": float(stop_time_s or _stop_time(frame, situation)), "step_s": 1.0,
                       "seed": 1},
        "own_ship": {"speed_kn": float(own.sog), "course_deg": _course(own.cog)},
        "control": control,
        "targets": targets,
    }


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {value!r}")


def scenario_toml(data: dict, header: list[str]) -> str:
    """TOML text of scenario data (tables in the order of DESIGN.md §6)."""
    lines = [f"# {line}" if line else "#" for line in header]
    lines.append(f"title = {_toml_value(data['title'])}")
    for table in ("simulation", "own_ship", "control"):
        lines += ["", f"[{table}]"] + [f"{k} = {_toml_value(v)}" for k, v in data[table].items()]
    for target in data["targets"]:
        lines += ["", "[[targets]]"] + [f"{k} = {_toml_value(v)}" for k, v in target.items()]
    return "\n".join(lines) + "\n"


def _header(source: Path, situation, frame: GeoFrame) -> list[str]:
    lines = [f"Imported by 'navgame import' from the maritime-schema TrafficSituation {source.name}.",
             f"Local frame: azimuthal equidistant around the own ship's initial position "
             f"{frame.latitude!r} N, {frame.longitude!r} E (WGS-84);",
             "targets are placed by geodesic distance and initial azimuth from it.",
             "Run with '--traffic-situation' to write OutputSchema positions and ids for this file.",
             f"ownShip: {_ship_label(situation.own_ship)}"]
    lines += [f"targets[{k}] = targetShips[{k}]: {_ship_label(ship)}"
              for k, ship in enumerate(situation.target_ships, start=1)]
    return lines


def _ship_label(ship) -> str:
    static = ship.static
    if static is None:
        return "(no static data)"
    name = f"{static.name!r}, " if static.name else ""
    return f"{name}id {static.id}"


def import_traffic_situation(source: str | Path, out: str | Path, *, overwrite: bool = False,
                             stop_time_s: float | None = None) -> tuple[Scenario, Path]:
    """Convert ``source`` (TrafficSituation JSON) into the scenario TOML file ``out``."""
    source, out = Path(source), Path(out)
    if out.exists() and (out.is_dir() or not overwrite):
        what = "is a directory" if out.is_dir() else "exists (pass --overwrite to replace it)"
        raise InvalidInputError(f"--out {out}: {what}")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidInputError(f"--out {out}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidInputError(f"--out {out}: directory {parent} is not writable")
    situation = load_traffic_situation(source)
    data = scenario_data(situation, stop_time_s)
    text = scenario_toml(data, _header(source, situation, frame_of(situation)))
    import tomllib
    try:
        scenario = scenario_from_dict(tomllib.loads(text), source)
    except ScenarioError as exc:
        where = f"{exc.key}: " if exc.key else ""
        raise InvalidInputError(f"{source}: cannot be expressed as a navgame scenario: {where}{exc.rule} "
                                f"(targets[k] is targetShips[k])") from None
    atomic_write_text(out, text)
    return scenario, out
