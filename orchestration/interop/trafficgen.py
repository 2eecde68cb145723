"""trafficgen's own output layout (schemaVersion 0.2.0), read as a maritime-schema 0.0.7 situation.

DNV's trafficgen 0.9.1 (``trafficgen gen-situation -o``) does not write maritime-schema 0.0.7:
its ships have integer ids, positions as ``lat``/``lon`` and an ``initial`` without
``position``, ``sog`` and ``cog``. :func:`from_trafficgen` checks a file against a strict model
of the fields navgame uses (and against trafficgen's own model when trafficgen is installed),
reads the start state as trafficgen defines it (see :mod:`.maritime_schema`) and returns the
same situation as maritime-schema 0.0.7 data.
"""
from __future__ import annotations

import uuid

import numpy as np

from ..errors import InvalidInputError
from .situation_json import TRAFFICGEN_LAYOUT, SituationSource, refuse

__all__ = ["SAME_POINT_M", "TRAFFICGEN_SCHEMA_VERSIONS", "from_trafficgen"]

#: trafficgen's ``schemaVersion`` values whose layout navgame knows (trafficgen 0.9.1 writes "0.2.0").
TRAFFICGEN_SCHEMA_VERSIONS = ("0.2.0",)
#: Waypoints closer than this to the previous route point add no leg.
SAME_POINT_M = 1.0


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
        raise refuse(path, f"trafficgen TrafficSituation (trafficgen {installed}'s model)", exc) from None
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


def from_trafficgen(path, data: dict) -> tuple[dict, SituationSource]:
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
        raise refuse(path, "trafficgen TrafficSituation", exc) from None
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
