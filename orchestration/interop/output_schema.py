"""``navgame run --output-schema``: a run as DNV maritime-schema ``OutputSchema`` JSON.

The document (validated with maritime-schema's own pydantic models before it is written) holds

* ``trafficSituation``: the situation given with ``--traffic-situation`` (as maritime-schema
  reads it), or one built from the scenario's initial state;
* ``simulationData.timeSeriesData``: every ``SAMPLE_INTERVAL_S`` of simulation time, the own ship
  (position, sog, cog, heading, rate of turn) and every target (position, sog, cog, heading);
* ``cagaData`` (when the scenario has a controller): the configuration, one ``timeSeriesData``
  entry per decision with the detected ships as the controller saw them at the decision
  time (ARPA tracks with status tracked or coasting: estimated position, sog, cog, range,
  DCPA, TCPA; the controller's order, game value, risk and fallback level as
  ``internalStatus``), and one ``eventData`` route event per change of the ordered course (the
  route from the own position along the new course over the decision horizon).

Positions are geodetic through the scenario's local frame
(:class:`~navgame.orchestration.maritime_schema.GeoFrame`): the own ship's initial position of
the traffic situation, or 0 N 0 E without one. Times are ``startTime`` + simulation time when
the situation has a start time, whole seconds from the start otherwise. Ship ids are the
situation's ``static.id``; without a situation they are name-based UUIDs (uuid5), stable across
runs. Ships are associated with tracks by slot (track k is target k), as in the tracker.
"""
from __future__ import annotations

import uuid
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np

from navgame.models.units import knots_to_mps, mps_to_knots, rad_to_deg

from ..cosim.recording import Recording
from ..errors import InvalidInputError
from ..files import atomic_write_text
from ..scenario.model import Scenario
from ..scenario.wiring import CONTROLLER, OWN, TRACKER
from .maritime_schema import GeoFrame, frame_of, load_traffic_situation

__all__ = ["ID_NAMESPACE", "MATCH_TOLERANCE_M", "SAMPLE_INTERVAL_S", "TRACKED_STATUSES",
           "output_schema", "OutputSchemaRequest"]

SAMPLE_INTERVAL_S = 10.0
TRACKED_STATUSES = (2, 3)
#: A traffic situation matches a scenario when every target starts within this distance.
MATCH_TOLERANCE_M = 10.0
ID_NAMESPACE = uuid.UUID("6f1b7d62-5f0c-4b8e-9a57-3c3d0f0e6a10")


def _degrees(angle_rad) -> np.ndarray:
    """Angles in degrees in [0, 360)."""
    deg = np.mod(rad_to_deg(np.asarray(angle_rad, float)), 360.0)
    return np.where(deg >= 360.0, 0.0, deg)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("navgame")
    except PackageNotFoundError:  # pragma: no cover - navgame is installed in every supported setup
        return "unknown"


@dataclass(frozen=True)
class OutputSchemaRequest:
    """Where the OutputSchema goes and what it refers to; checked before the run starts."""

    path: Path
    situation: object | None
    frame: GeoFrame
    ids: tuple[str, ...]          # own ship first, then the targets in order

    @classmethod
    def prepare(cls, output: str | Path, traffic_situation: str | Path | None, scenario: Scenario,
                scenario_name: str) -> "OutputSchemaRequest":
        """Validate the output path and the optional situation against ``scenario`` (nothing written)."""
        path = Path(output)
        if path.is_dir():
            raise InvalidInputError(f"--output-schema {path}: is a directory, expected a .json file name")
        parent = path.parent if str(path.parent) else Path(".")
        if not parent.is_dir():
            raise InvalidInputError(f"--output-schema {path}: directory {parent} does not exist")
        if traffic_situation is None:
            names = ["own"] + scenario.target_names()
            ids = tuple(str(uuid.uuid5(ID_NAMESPACE, f"{scenario_name}/{name}")) for name in names)
            return cls(path, None, GeoFrame(0.0, 0.0), ids)
        situation = load_traffic_situation(traffic_situation)
        frame = frame_of(situation)
        _check_match(traffic_situation, situation, frame, scenario)
        ships = [situation.own_ship] + list(situation.target_ships)
        ids = tuple(str(ship.static.id) if ship.static is not None else
                    str(uuid.uuid5(ID_NAMESPACE, f"{scenario_name}/{k}")) for k, ship in enumerate(ships))
        return cls(path, situation, frame, ids)

    def write(self, scenario: Scenario, recording: Recording) -> None:
        """Build, validate and atomically write the OutputSchema of ``recording``."""
        document = output_schema(scenario, recording, self)
        atomic_write_text(self.path, document.model_dump_json(by_alias=True, exclude_none=True, indent=1) + "\n")


def _check_match(source, situation, frame: GeoFrame, scenario: Scenario) -> None:
    from navgame.models.kinematics import position_from_range_bearing
    from navgame.models.units import deg_to_rad, nm_to_m
    if len(situation.target_ships) != len(scenario.targets):
        raise InvalidInputError(f"--traffic-situation {source}: has {len(situation.target_ships)} target "
                                f"ships, the scenario {len(scenario.targets)} targets")
    for k, (ship, target) in enumerate(zip(situation.target_ships, scenario.targets), start=1):
        north, east = frame.to_local(ship.initial.position.latitude, ship.initial.position.longitude)
        n_s, e_s = position_from_range_bearing(nm_to_m(target.distance_nm), deg_to_rad(target.bearing_deg))
        gap = float(np.hypot(north - n_s, east - e_s))
        if gap > MATCH_TOLERANCE_M:
            raise InvalidInputError(f"--traffic-situation {source}: targetShips[{k}] starts {gap:.0f} m from "
                                    f"the scenario's targets[{k}]; it does not describe this scenario")


class _Clock:
    """Simulation time -> maritime-schema time (datetime from a start time, else whole seconds)."""

    def __init__(self, situation):
        self.start = getattr(situation, "start_time", None) if situation is not None else None

    def __call__(self, t: float):
        if self.start is not None:
            return (self.start + timedelta(seconds=float(t))).isoformat()
        return int(round(float(t)))


def _position(lat: float, lon: float) -> dict:
    return {"latitude": float(lat), "longitude": float(lon)}


def _sample_rows(recording: Recording) -> list[int]:
    times = recording.times
    ratio = times / SAMPLE_INTERVAL_S
    rows = list(np.flatnonzero(np.abs(ratio - np.round(ratio)) < 1e-6))
    if recording.rows and rows[-1:] != [recording.rows - 1]:
        rows.append(recording.rows - 1)
    return rows


def _simulation_data(scenario: Scenario, recording: Recording, request: OutputSchemaRequest, clock) -> dict:
    names = scenario.target_names()
    rows = _sample_rows(recording)
    own_lat, own_lon = request.frame.to_geodetic(recording.column(f"{OWN}.north")[rows],
                                                 recording.column(f"{OWN}.east")[rows])
    own_sog = mps_to_knots(recording.column(f"{OWN}.speed_over_ground")[rows])
    own_cog = _degrees(recording.column(f"{OWN}.course")[rows])
    own_rot = rad_to_deg(recording.column(f"{OWN}.yaw_rate")[rows])
    targets = []
    for name, target in zip(names, scenario.targets):
        lat, lon = request.frame.to_geodetic(recording.column(f"{name}.north")[rows],
                                             recording.column(f"{name}.east")[rows])
        targets.append((lat, lon, _degrees(recording.column(f"{name}.course")[rows]), float(target.speed_kn)))
    steps = []
    for j, row in enumerate(rows):
        own = {"id": request.ids[0], "position": _position(own_lat[j], own_lon[j]), "sog": float(own_sog[j]),
               "cog": float(own_cog[j]), "heading": float(own_cog[j]), "rateOfTurn": float(own_rot[j])}
        others = [{"id": request.ids[k], "position": _position(lat[j], lon[j]), "sog": speed,
                   "cog": float(cog[j]), "heading": float(cog[j])}
                  for k, (lat, lon, cog, speed) in enumerate(targets, start=1)]
        steps.append({"time": clock(recording.times[row]), "ownShip": own, "targetShips": others})
    return {"configuration": {"name": "navgame", "vendor": "navgame", "version": _version()},
            "timeSeriesData": steps}


def _detected_ships(recording: Recording, request: OutputSchemaRequest, row: int, n_targets: int) -> list[dict]:
    ships = []
    for k in range(1, n_targets + 1):
        column = lambda field: float(recording.column(f"{TRACKER}.track[{k}].{field}")[row])  # noqa: E731
        if int(column("status")) not in TRACKED_STATUSES:
            continue
        lat, lon = request.frame.to_geodetic(column("north"), column("east"))
        ships.append({"id": request.ids[k], "position": _position(lat, lon),
                      "sog": max(0.0, float(mps_to_knots(column("speed")))),
                      "cog": float(_degrees(column("course"))), "distanceToTarget": column("range"),
                      "dcpa": column("dcpa"), "tcpa": column("tcpa")})
    return ships


def _caga_data(scenario: Scenario, recording: Recording, request: OutputSchemaRequest, clock) -> dict:
    control = scenario.control
    count = recording.column(f"{CONTROLLER}.decision_count")
    order = recording.column(f"{CONTROLLER}.course_order")
    own_north, own_east = recording.column(f"{OWN}.north"), recording.column(f"{OWN}.east")
    reach = knots_to_mps(scenario.own_ship.speed_kn) * control.decision_horizon_min * 60.0
    steps, events = [], []
    previous_order = order[0]
    for row in range(1, recording.rows):
        if count[row] <= count[row - 1]:
            continue
        seen = row - 1                              # the decision used the outputs at t_(row-1)
        status = {"courseOrderDeg": float(_degrees(order[row])),
                  "courseAlterationDeg": float(rad_to_deg(recording.column(f"{CONTROLLER}.course_alteration")[row])),
                  "gameValue": float(recording.column(f"{CONTROLLER}.game_value")[row]),
                  "maxRisk": float(recording.column(f"{CONTROLLER}.max_risk")[row]),
                  "mostDangerousTarget": int(recording.column(f"{CONTROLLER}.most_dangerous_target")[row]),
                  "acceptable": bool(recording.column(f"{CONTROLLER}.acceptable")[row]),
                  "fallbackLevel": int(recording.column(f"{CONTROLLER}.fallback_level")[row])}
        steps.append({"time": clock(recording.times[seen]), "internalStatus": status,
                      "targetShips": _detected_ships(recording, request, seen, len(scenario.targets))})
        if abs(order[row] - previous_order) > 1e-9:
            start = (own_north[seen], own_east[seen])
            end = (start[0] + reach * np.cos(order[row]), start[1] + reach * np.sin(order[row]))
            lat, lon = request.frame.to_geodetic([start[0], end[0]], [start[1], end[1]])
            events.append({"time": clock(recording.times[seen]),
                           "route": [{"position": _position(lat[i], lon[i])} for i in range(2)]})
        previous_order = order[row]
    configuration = {"name": f"navgame GameController ({control.algorithm}, strategy set "
                             f"{control.strategy_set or 'custom'}, {control.selection})",
                     "vendor": "navgame", "version": _version()}
    return {"configuration": configuration, "timeSeriesData": steps, "eventData": events}


def _situation_from_scenario(scenario: Scenario, request: OutputSchemaRequest) -> dict:
    from navgame.models.kinematics import position_from_range_bearing
    from navgame.models.units import deg_to_rad, nm_to_m
    ships = []
    for k, target in enumerate(scenario.targets, start=1):
        north, east = position_from_range_bearing(nm_to_m(target.distance_nm), deg_to_rad(target.bearing_deg))
        lat, lon = request.frame.to_geodetic(north, east)
        ships.append({"static": {"id": request.ids[k], "name": scenario.target_names()[k - 1]},
                      "initial": {"position": _position(lat, lon), "sog": target.speed_kn,
                                  "cog": target.course_deg, "heading": target.course_deg}})
    own = scenario.own_ship
    return {"title": scenario.title,
            "ownShip": {"static": {"id": request.ids[0], "name": "own"},
                        "initial": {"position": _position(request.frame.latitude, request.frame.longitude),
                                    "sog": own.speed_kn, "cog": own.course_deg, "heading": own.course_deg}},
            "targetShips": ships}


def output_schema(scenario: Scenario, recording: Recording, request: OutputSchemaRequest):
    """The validated ``maritime_schema`` ``OutputSchema`` model of a run."""
    from maritime_schema.types.caga import OutputSchema
    from pydantic import ValidationError
    clock = _Clock(request.situation)
    end = float(recording.times[-1]) if recording.rows else 0.0
    created = (request.situation.start_time + timedelta(seconds=end)
               if clock.start is not None else datetime.now(timezone.utc))
    situation = (request.situation.model_dump(mode="json", by_alias=True, exclude_none=True)
                 if request.situation is not None else _situation_from_scenario(scenario, request))
    document = {"creationTime": created.isoformat(), "trafficSituation": situation,
                "simulationData": _simulation_data(scenario, recording, request, clock) if recording.rows else None}
    if scenario.control is not None and recording.rows:
        document["cagaData"] = _caga_data(scenario, recording, request, clock)
    try:
        return OutputSchema.model_validate({k: v for k, v in document.items() if v is not None})
    except ValidationError as exc:  # a bug here, not bad user input: say what broke
        first = exc.errors(include_url=False)[0]
        raise RuntimeError(f"OutputSchema does not validate: {first['loc']}: {first['msg']}") from None
