"""DNV maritime-schema traffic situations: reading, the geographic frame, and import to TOML.

Two JSON layouts of a ``TrafficSituation`` are read (told apart by :func:`layout_of`):

* **maritime-schema 0.0.7** (models in ``maritime_schema.types.caga``): each ship has a UUID
  ``static.id``, an ``initial`` WGS-84 ``position`` (``latitude``/``longitude``), speed and course
  over ground (``sog`` in knots, ``cog`` in degrees) and optional ``waypoints``;
* **trafficgen's own output** (what DNV's trafficgen 0.9.1 writes: ``trafficgen gen-situation
  -o``, its ``write_traffic_situations_to_json_file``; models in ``trafficgen.types``), marked by
  ``schemaVersion`` ``"0.2.0"`` and ``trafficgenVersion``: integer ship ids, positions as
  ``lat``/``lon``, ``static.dimensions`` for length and width, and ``initial`` without
  ``position``, ``sog`` and ``cog`` (trafficgen drops them as duplicates of the route). The start
  state is then read as trafficgen defines it: position = ``waypoints[1].position``, speed =
  ``waypoints[1].leg.sog`` (the same on every leg trafficgen writes), course = ``initial.heading``
  (trafficgen sets every generated ship's heading to its course; the route's first leg, a
  straight line in trafficgen's flat-earth frame, is not a geodesic: its azimuth is up to 0.19 deg
  off in the stored catalogue; waypoints counted from 1). ``initial.position``/``sog``/``cog``,
  where a file gives them, take precedence; a ship without ``heading`` (and ``cog``) takes the
  azimuth of its first leg. The file is checked
  against a strict pydantic model of the fields navgame uses (``TrafficgenSituation``: JSON numbers,
  not strings; ranges as in ``trafficgen.types``; ids integers, or digit strings as trafficgen's
  own validator accepts) and, when trafficgen is installed, against trafficgen's own
  ``TrafficSituation`` as well (navgame does not need trafficgen). It is then re-expressed as the
  maritime-schema 0.0.7 ``TrafficSituation`` that everything below works on: the integer id ``n``
  becomes the UUID ``UUID(int=n)`` (``00000000-0000-0000-0000-00000000000n``), ship types and
  navigational statuses are kept where maritime-schema has the same name.

navgame's scenarios live in a local flat frame with the own ship at the origin and each target
at a distance and true bearing from it.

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
  constant ``sog`` (turn radius and per-leg ``data``/``leg`` values are ignored); the own ship's
  route is not used: the own ship is the controlled one and keeps its initial ``cog`` as
  reference course;
* the ``[control]`` table gets navgame's defaults (game control G, strategy set E), the run time
  covers the latest closest approach on the initial courses plus 30 min (at least 30 min,
  ``--stop-time-s`` overrides it);
* names, ids and the geographic origin are written as comments; ``navgame run --output-schema
  --traffic-situation`` takes the ids and the origin from the situation file itself.

Every problem with the input file is an :class:`~navgame.orchestration.errors.InvalidInputError`
naming the file and the place (``targetShips[2].initial.sog``,
``ownShip.waypoints[1].position.lat``; ships and waypoints counted from 1 like the article's k)
and the rule.
"""
from __future__ import annotations

import json
import math
import os
import uuid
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


def _problems(exc) -> list[str]:
    """One ``place: rule (got value)`` line per distinct problem of a pydantic ``ValidationError``."""
    seen, problems = set(), []
    for error in exc.errors(include_url=False):
        where = _format_loc(tuple(error["loc"]))
        if (where, error["msg"]) in seen:
            continue
        seen.add((where, error["msg"]))
        given = error.get("input")
        shown = "" if isinstance(given, (dict, list)) or error["type"] == "missing" else f" (got {given!r})"
        problems.append(f"{where}: {error['msg']}{shown}")
    return problems


def _refuse(path, what: str, exc) -> InvalidInputError:
    problems = _problems(exc)
    more = f" [and {len(problems) - 1} more problem(s)]" if len(problems) > 1 else ""
    return InvalidInputError(f"{path}: not a {what}: {problems[0]}{more}")


#: The layouts :func:`read_traffic_situation` reads.
MARITIME_SCHEMA_LAYOUT = "maritime-schema 0.0.7"
TRAFFICGEN_LAYOUT = "trafficgen"
#: trafficgen's ``schemaVersion`` values whose layout navgame knows (trafficgen 0.9.1 writes "0.2.0").
TRAFFICGEN_SCHEMA_VERSIONS = ("0.2.0",)


def layout_of(data: object) -> str:
    """Which layout a parsed situation file is in.

    trafficgen's output carries ``schemaVersion``/``trafficgenVersion`` (maritime-schema 0.0.7 has
    neither); a file with neither but with integer ship ids or ``lat``/``lon`` positions is also
    read as trafficgen's (so that its errors speak of trafficgen's fields). Everything else,
    including what is not a JSON object, is read as maritime-schema 0.0.7.

    >>> layout_of({"schemaVersion": "0.2.0", "ownShip": {}}), layout_of({"ownShip": {}})
    ('trafficgen', 'maritime-schema 0.0.7')
    >>> layout_of({"ownShip": {"static": {"id": 1}}, "targetShips": []})
    'trafficgen'
    """
    if not isinstance(data, dict):
        return MARITIME_SCHEMA_LAYOUT
    if "schemaVersion" in data or "trafficgenVersion" in data:
        return TRAFFICGEN_LAYOUT
    ships = [data.get("ownShip")] + (data["targetShips"] if isinstance(data.get("targetShips"), list) else [])
    for ship in (s for s in ships if isinstance(s, dict)):
        static = ship.get("static")
        if isinstance(static, dict) and isinstance(static.get("id"), int) and not isinstance(static["id"], bool):
            return TRAFFICGEN_LAYOUT
        initial = ship.get("initial") if isinstance(ship.get("initial"), dict) else {}
        waypoints = ship.get("waypoints") if isinstance(ship.get("waypoints"), list) else []
        positions = [initial.get("position")] + [w.get("position") for w in waypoints if isinstance(w, dict)]
        if any(isinstance(p, dict) and ("lat" in p or "lon" in p) for p in positions):
            return TRAFFICGEN_LAYOUT
    return MARITIME_SCHEMA_LAYOUT


@dataclass(frozen=True)
class SituationSource:
    """Where a situation came from: its layout, version note and ship ids as the file gives them."""

    layout: str
    version: str
    ids: tuple[str, ...]            # own ship first, then the targets


def read_traffic_situation(path: str | Path):
    """Read, validate and (trafficgen's layout) convert a situation file.

    Returns the maritime-schema 0.0.7 ``TrafficSituation`` and its :class:`SituationSource`.
    """
    data = read_json(path)
    if layout_of(data) == TRAFFICGEN_LAYOUT:
        data, source = _from_trafficgen(path, data)
    else:
        source = None
    from maritime_schema.types.caga import TrafficSituation
    from pydantic import ValidationError
    try:
        situation = TrafficSituation.model_validate(data)
    except ValidationError as exc:
        if source is not None:          # the conversion writes only what 0.0.7 accepts
            raise _refuse(path, "trafficgen TrafficSituation navgame can convert", exc) from None
        raise _refuse(path, "maritime-schema TrafficSituation", exc) from None
    _require_initial(path, situation)
    if source is None:
        ids = tuple(str(ship.static.id) if ship.static is not None else "-"
                    for ship in [situation.own_ship] + list(situation.target_ships))
        source = SituationSource(MARITIME_SCHEMA_LAYOUT, "maritime-schema 0.0.7", ids)
    return situation, source


def load_traffic_situation(path: str | Path):
    """Read and validate a ``TrafficSituation`` JSON file (either layout) as maritime-schema 0.0.7's model."""
    return read_traffic_situation(path)[0]


# --- trafficgen's own layout (schemaVersion 0.2.0) ------------------------------------------

def _trafficgen_models():
    """The strict pydantic model of trafficgen's layout (built on first use: pydantic is imported lazily)."""
    global _TRAFFICGEN_MODEL
    if _TRAFFICGEN_MODEL is not None:
        return _TRAFFICGEN_MODEL
    from datetime import datetime
    from typing import Annotated, Any

    from pydantic import BaseModel, ConfigDict, Field, field_validator
    from pydantic.alias_generators import to_camel

    class Strict(BaseModel):
        # camelCase keys only, JSON numbers only (no "12.5" strings, no booleans); unknown keys
        # are ignored, as trafficgen's models do
        model_config = ConfigDict(alias_generator=to_camel, strict=True, extra="ignore")

    Latitude = Annotated[float, Field(ge=-90, le=90)]
    Longitude = Annotated[float, Field(ge=-180, le=180)]
    Speed = Annotated[float, Field(ge=0, allow_inf_nan=False)]
    Angle = Annotated[float, Field(ge=0, le=360)]
    Size = Annotated[float, Field(gt=0, allow_inf_nan=False)]

    class GeoPosition(Strict):
        lat: Latitude
        lon: Longitude

    class Leg(Strict):
        sog: Speed | None = None

    class Waypoint(Strict):
        position: GeoPosition
        leg: Leg | None = None

    class Initial(Strict):
        position: GeoPosition | None = None
        sog: Speed | None = None
        cog: Angle | None = None
        heading: Angle | None = None
        nav_status: Any = None              # passed on when maritime-schema knows the name

    class Dimensions(Strict):
        length: Size | None = None
        width: Size | None = None
        a: Size | None = None
        b: Size | None = None
        c: Size | None = None
        d: Size | None = None

    class ShipStatic(Strict):
        id: Annotated[int, Field(ge=0, le=2 ** 32)]
        name: str | None = None
        dimensions: Dimensions | None = None
        ship_type: Any = None               # passed on when maritime-schema knows the name

        @field_validator("id", mode="before")
        @classmethod
        def _digits(cls, value):
            # trafficgen's own validator turns a string id into an int; only plain digits here
            if isinstance(value, str) and value.strip().isdigit():
                return int(value.strip())
            return value

    class Ship(Strict):
        static: ShipStatic
        initial: Initial | None = None
        waypoints: list[Waypoint] | None = None

    class TrafficgenSituation(Strict):
        """trafficgen's ``TrafficSituation`` (schemaVersion 0.2.0), the fields navgame uses."""

        trafficgen_version: str
        schema_version: str
        title: str | None = None
        description: str | None = None
        start_time: Annotated[datetime | None, Field(strict=False)] = None     # ISO 8601 text
        own_ship: Ship
        target_ships: list[Ship] | None = None

    _TRAFFICGEN_MODEL = TrafficgenSituation
    return TrafficgenSituation


_TRAFFICGEN_MODEL = None


def _check_with_trafficgen(path, data: dict) -> str | None:
    """Validate with trafficgen's own ``TrafficSituation`` when trafficgen is installed; its version."""
    try:
        from trafficgen.types import TrafficSituation
    except ImportError:
        return None
    from importlib.metadata import PackageNotFoundError, version
    from pydantic import ValidationError
    try:
        installed = version("trafficgen")
    except PackageNotFoundError:        # pragma: no cover - importable but not installed
        installed = "?"
    try:
        TrafficSituation.model_validate(data)
    except ValidationError as exc:
        raise _refuse(path, f"trafficgen TrafficSituation (trafficgen {installed}'s model)", exc) from None
    return installed


def _first_leg_azimuth(waypoints) -> float | None:
    from pymap3d.vincenty import vdist
    first = waypoints[0].position
    for waypoint in waypoints[1:]:
        distance, azimuth = vdist(first.lat, first.lon, waypoint.position.lat, waypoint.position.lon)
        if float(distance) > SAME_POINT_M:
            return float(np.mod(azimuth, 360.0))
    return None


def _enum_value(enum, value) -> str | None:
    if not isinstance(value, str):
        return None
    known = {member.value.lower(): member.value for member in enum}
    return known.get(value.replace("_", " ").strip().lower())


def _trafficgen_ship(path, where: str, ship) -> dict:
    """One trafficgen ship as maritime-schema 0.0.7 ship data (start state as trafficgen defines it)."""
    from maritime_schema.types.caga import AISNavStatus, GeneralShipType
    initial, waypoints = ship.initial, ship.waypoints or []
    given = lambda field: getattr(initial, field) if initial is not None else None   # noqa: E731
    if not waypoints:
        for field in ("position", "sog", "cog"):
            if given(field) is None:
                raise InvalidInputError(f"{path}: {where}.waypoints: missing (the route; without one, "
                                        f"{where}.initial.{field} is needed too)")
    position = given("position") or waypoints[0].position
    sog = given("sog")
    if sog is None:
        leg = waypoints[0].leg
        if leg is None or leg.sog is None:
            raise InvalidInputError(f"{path}: {where}.waypoints[1].leg.sog: missing (the start speed in knots, "
                                    f"or {where}.initial.sog)")
        sog = leg.sog
    course = given("cog")
    if course is None:
        course = given("heading")
    if course is None:
        course = _first_leg_azimuth(waypoints)
    if course is None:
        raise InvalidInputError(f"{path}: {where}.initial.heading: missing (the start course in degrees, "
                                f"where trafficgen writes it; or {where}.initial.cog, or a second waypoint)")
    heading = given("heading")
    out_initial = {"position": {"latitude": position.lat, "longitude": position.lon}, "sog": sog,
                   "cog": course, "heading": course if heading is None else heading}
    status = _enum_value(AISNavStatus, given("nav_status"))
    if status is not None:
        out_initial["navStatus"] = status
    static = ship.static
    out_static = {"id": str(uuid.UUID(int=static.id))}
    if static.name is not None:
        out_static["name"] = static.name
    dims = static.dimensions
    if dims is not None:
        length = dims.length if dims.length is not None else (dims.a + dims.b if dims.a and dims.b else None)
        width = dims.width if dims.width is not None else (dims.c + dims.d if dims.c and dims.d else None)
        out_static.update({k: v for k, v in (("length", length), ("width", width)) if v is not None})
    ship_type = _enum_value(GeneralShipType, static.ship_type)
    if ship_type is not None:
        out_static["shipType"] = ship_type
    return {"static": out_static, "initial": out_initial,
            "waypoints": [{"position": {"latitude": w.position.lat, "longitude": w.position.lon}}
                          for w in waypoints]}


def _from_trafficgen(path, data: dict) -> tuple[dict, SituationSource]:
    """Validate trafficgen-layout data; the same situation as maritime-schema 0.0.7 data."""
    from pydantic import ValidationError
    version = data.get("schemaVersion")
    if isinstance(version, str) and version not in TRAFFICGEN_SCHEMA_VERSIONS:     # another layout
        raise InvalidInputError(
            f"{path}: schemaVersion: {version!r} is not a layout navgame reads "
            f"(trafficgen's {', '.join(map(repr, TRAFFICGEN_SCHEMA_VERSIONS))}, or maritime-schema 0.0.7 "
            f"without schemaVersion)")
    try:
        situation = _trafficgen_models().model_validate(data)
    except ValidationError as exc:
        raise _refuse(path, "trafficgen TrafficSituation", exc) from None
    if not situation.target_ships:
        raise InvalidInputError(f"{path}: targetShips: at least one target ship is needed")
    ships = [("ownShip", situation.own_ship)] + [
        (f"targetShips[{k}]", ship) for k, ship in enumerate(situation.target_ships, start=1)]
    converted = [_trafficgen_ship(path, where, ship) for where, ship in ships]
    _check_with_trafficgen(path, data)       # after navgame's own rules, whose messages are clearer
    out = {key: value for key, value in (("title", situation.title), ("description", situation.description))
           if value is not None}
    if situation.start_time is not None:
        out["startTime"] = situation.start_time.isoformat()
    out["ownShip"], out["targetShips"] = converted[0], converted[1:]
    version = f"trafficgen {situation.trafficgen_version}, schemaVersion {situation.schema_version}"
    return out, SituationSource(TRAFFICGEN_LAYOUT, version, tuple(str(ship.static.id) for _, ship in ships))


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


def _header(source: Path, situation, frame: GeoFrame, origin: SituationSource) -> list[str]:
    if origin.layout == TRAFFICGEN_LAYOUT:
        what = f"trafficgen TrafficSituation {source.name} ({origin.version})"
        note = ["trafficgen's integer ship id n is the UUID UUID(int=n) in maritime-schema 0.0.7 and OutputSchema."]
    else:
        what, note = f"maritime-schema TrafficSituation {source.name}", []
    lines = [f"Imported by 'navgame import' from the {what}.",
             f"Local frame: azimuthal equidistant around the own ship's initial position "
             f"{frame.latitude!r} N, {frame.longitude!r} E (WGS-84);",
             "targets are placed by geodesic distance and initial azimuth from it.",
             "Run with '--traffic-situation' to write OutputSchema positions and ids for this file.", *note,
             f"ownShip: {_ship_label(situation.own_ship, origin.ids[0])}"]
    lines += [f"targets[{k}] = targetShips[{k}]: {_ship_label(ship, origin.ids[k])}"
              for k, ship in enumerate(situation.target_ships, start=1)]
    return lines


def _ship_label(ship, given_id: str) -> str:
    static = ship.static
    if static is None:
        return "(no static data)"
    name = f"{static.name!r}, " if static.name else ""
    return f"{name}id {given_id}"


def import_traffic_situation(source: str | Path, out: str | Path, *, overwrite: bool = False,
                             stop_time_s: float | None = None) -> tuple[Scenario, Path]:
    """Convert ``source`` (TrafficSituation JSON, either layout) into the scenario TOML file ``out``."""
    source, out = Path(source), Path(out)
    if out.exists() and (out.is_dir() or not overwrite):
        what = "is a directory" if out.is_dir() else "exists (pass --overwrite to replace it)"
        raise InvalidInputError(f"--out {out}: {what}")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidInputError(f"--out {out}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidInputError(f"--out {out}: directory {parent} is not writable")
    situation, origin = read_traffic_situation(source)
    data = scenario_data(situation, stop_time_s)
    text = scenario_toml(data, _header(source, situation, frame_of(situation), origin))
    import tomllib
    try:
        scenario = scenario_from_dict(tomllib.loads(text), source)
    except ScenarioError as exc:
        where = f"{exc.key}: " if exc.key else ""
        raise InvalidInputError(f"{source}: cannot be expressed as a navgame scenario: {where}{exc.rule} "
                                f"(targets[k] is targetShips[k])") from None
    atomic_write_text(out, text)
    return scenario, out
