"""Traffic-situation files as JSON: reading, which layout they are in, and how problems are told.

Shared by the two readers, :mod:`.maritime_schema` (DNV maritime-schema 0.0.7) and
:mod:`.trafficgen` (trafficgen 0.9.1's own output). Every problem is an
:class:`~navgame.orchestration.errors.InvalidInputError` naming the file, the place
(``targetShips[2].initial.sog``, counted from 1) and the rule.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..errors import InvalidInputError

__all__ = ["MARITIME_SCHEMA_LAYOUT", "SituationSource", "TRAFFICGEN_LAYOUT", "format_location",
           "layout_of", "problems", "read_json", "refuse"]

#: The layouts :func:`read_traffic_situation` reads.
MARITIME_SCHEMA_LAYOUT = "maritime-schema 0.0.7"
TRAFFICGEN_LAYOUT = "trafficgen"


@dataclass(frozen=True)
class SituationSource:
    """Where a situation came from: its layout, version note and ship ids as the file gives them."""

    layout: str
    version: str
    ids: tuple[str, ...]            # own ship first, then the targets


def format_location(loc: tuple) -> str:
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


def problems(exc) -> list[str]:
    """One ``place: rule (got value)`` line per distinct problem of a pydantic ``ValidationError``."""
    seen, problems = set(), []
    for error in exc.errors(include_url=False):
        where = format_location(tuple(error["loc"]))
        if (where, error["msg"]) in seen:
            continue
        seen.add((where, error["msg"]))
        given = error.get("input")
        shown = "" if isinstance(given, (dict, list)) or error["type"] == "missing" else f" (got {given!r})"
        problems.append(f"{where}: {error['msg']}{shown}")
    return problems


def refuse(path, what: str, exc) -> InvalidInputError:
    """The error for a file that is not a valid ``what``: its first problem, and how many more."""
    found = problems(exc)
    more = f" [and {len(found) - 1} more problem(s)]" if len(found) > 1 else ""
    return InvalidInputError(f"{path}: not a {what}: {found[0]}{more}")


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
