"""Generate the benchmark's trafficgen situations reproducibly, as trafficgen itself writes them.

DNV's trafficgen (``pip install trafficgen``, 0.9.1) builds a traffic situation from a
*situation input* (the own ship's start position, speed and course, and a list of desired
encounters: ``desiredEncounterType`` one of head-on, crossing-give-way, crossing-stand-on,
overtaking-give-way, overtaking-stand-on, with a ``vectorTime`` range in minutes), the own
ship's and the candidate target ships' static data and its encounter settings (COLREG
classification limits, relative speed ranges). For each desired encounter it draws a target
ship type, a meeting point within ``maxMeetingDistance`` of the own ship's position after the
vector time, a relative bearing and a speed (all with Python's ``random`` module: ``uniform``
and ``randint``; it has no seed option and uses no NumPy random numbers), places the target so
that both arrive at the meeting point together and keeps the draw if the encounter is still of
the desired type ``situationDevelopTime`` before. Its command line is
``trafficgen gen-situation -s SITUATIONS -os OWN_SHIP.json -t TARGET_SHIPS_DIR -c SETTINGS.json
-o OUT``; this module calls the same function (``generate_traffic_situations``) with the inputs
as objects.

Reproducibility: situation ``k`` (counted from 1) of seed ``S`` is generated on its own with
``random`` (and, as a precaution, NumPy's global generator) seeded from ``sha256("S:k:attempt")``,
so any subset regenerates identically without the others (``--count 12`` writes exactly the
first 12 files of ``--count 360``); the caller's random states are restored afterwards. A draw
in which trafficgen finds no position for a requested target is retried with the next attempt
number. The identity holds for one trafficgen version (recorded in ``catalogue.json``).

Situation ``k`` asks for ``KINDS[(k - 1) % 6]``: the five single encounters and, every sixth,
a multi-ship situation of two to four random encounters. The own ship starts at
``OWN_POSITION`` with a speed of 12-16 kn and any course; the vector times are 12-20 min; the
settings are trafficgen's defaults except ``maxMeetingDistance = 0.25 nm`` (its default 0 puts
every target exactly on a collision course).

The output format: each situation file is trafficgen's own output, byte for byte what its
``trafficgen gen-situation -o`` writes for the same draw (its writer,
``write_traffic_situations_to_json_file``, is called on each generated situation: SI units
converted back with its own rounding -- 1e-8 deg, 0.01 deg, 0.1 kn --, ``schemaVersion 0.2.0``,
``lat``/``lon`` positions, integer ship ids, the start position, speed and course only in the
waypoints and ``initial.heading``), renamed ``tg_<kind>_<index>.json``. ``navgame import`` reads
that layout (:mod:`navgame.orchestration.interop.trafficgen`), and so does
:func:`navgame.orchestration.studies.encounters.trafficgen_situations`. What trafficgen's output does not
record -- the seed, the attempt, the encounter type each target was asked for -- is in
``catalogue.json`` (``situations``: one entry per file), with the inputs and versions.

Regenerate the stored catalogue::

    navgame trafficgen-catalogue --out scenarios/encounters/trafficgen --seed 2024 --count 360
"""
from __future__ import annotations

import hashlib
import json
import random
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

__all__ = ["DEFAULT_COUNT", "DEFAULT_SEED", "KINDS", "MANIFEST", "MAX_ATTEMPTS",
           "MAX_MEETING_DISTANCE_NM", "MULTI_TARGETS", "OWN_POSITION", "OWN_SHIP_STATIC",
           "OWN_SPEED_KN", "SINGLE_KINDS", "TARGET_SHIPS_STATIC", "TRAFFICGEN_TYPE",
           "VECTOR_TIME_MIN", "encounter_settings", "file_name", "generate_catalogue",
           "generate_situation", "GeneratedSituation", "kind_of", "manifest", "trafficgen_text",
           "trafficgen_version"]

#: What situation k asks trafficgen for: KINDS[(k - 1) % len(KINDS)].
KINDS = ("head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "overtaken", "multi-ship")
#: navgame family (own ship's viewpoint) -> trafficgen's desiredEncounterType.
TRAFFICGEN_TYPE = {"head-on": "head-on", "crossing-give-way": "crossing-give-way",
                   "crossing-stand-on": "crossing-stand-on", "overtaking": "overtaking-give-way",
                   "overtaken": "overtaking-stand-on"}
SINGLE_KINDS = tuple(TRAFFICGEN_TYPE)
DEFAULT_SEED = 2024
DEFAULT_COUNT = 360
MAX_ATTEMPTS = 50
#: The own ship's start (Skagerrak, open water; trafficgen's land check is off anyway).
OWN_POSITION = {"lat": 58.0, "lon": 10.0}
OWN_SPEED_KN = (12.0, 16.0)
VECTOR_TIME_MIN = [12.0, 20.0]
MULTI_TARGETS = (2, 4)
MAX_MEETING_DISTANCE_NM = 0.25
MANIFEST = "catalogue.json"

OWN_SHIP_STATIC = {"id": 1, "name": "own_ship", "dimensions": {"length": 160.0, "width": 25.0},
                   "sogMax": 18.0, "shipType": "Cargo"}
#: The target ship types trafficgen draws from (sogMax caps the speeds it assigns).
TARGET_SHIPS_STATIC = (
    {"id": 2, "name": "cargo", "dimensions": {"length": 180.0, "width": 30.0}, "sogMax": 22.0, "shipType": "Cargo"},
    {"id": 3, "name": "tanker", "dimensions": {"length": 250.0, "width": 44.0}, "sogMax": 17.0,
     "shipType": "Tanker"},
    {"id": 4, "name": "passenger", "dimensions": {"length": 200.0, "width": 32.0}, "sogMax": 30.0,
     "shipType": "Passenger"},
    {"id": 5, "name": "fishing", "dimensions": {"length": 40.0, "width": 9.0}, "sogMax": 14.0,
     "shipType": "Fishing"},
)


def encounter_settings() -> dict:
    """trafficgen 0.9.1's default ``encounter_settings.json`` with a 0.25 nm meeting distance."""
    return {
        "classification": {"theta13Criteria": 67.5, "theta14Criteria": 5.0, "theta15Criteria": 5.0,
                           "theta15": [112.5, 247.5]},
        "relativeSpeed": {"overtakingStandOn": [1.5, 2.0], "overtakingGiveWay": [0.25, 0.75],
                          "headOn": [0.5, 1.5], "crossingGiveWay": [0.5, 1.5], "crossingStandOn": [0.5, 1.5]},
        "situationLength": 30.0,
        "maxMeetingDistance": MAX_MEETING_DISTANCE_NM,
        "commonVector": 5.0,
        "situationDevelopTime": 120.0,
        "disableLandCheck": True,
    }


def trafficgen_version() -> str:
    from importlib.metadata import version
    return version("trafficgen")


def kind_of(index: int) -> str:
    """What situation ``index`` (from 1) asks for."""
    return KINDS[(index - 1) % len(KINDS)]


def file_name(index: int) -> str:
    return f"tg_{kind_of(index).replace('-', '_')}_{index:04d}.json"


def _sub_seed(seed: int, index: int, attempt: int) -> int:
    digest = hashlib.sha256(f"{seed}:{index}:{attempt}".encode()).digest()
    return int.from_bytes(digest[:8], "big")


def _situation_input(index: int, rng: random.Random) -> tuple[dict, list[str]]:
    kind = kind_of(index)
    if kind == "multi-ship":
        families = [rng.choice(SINGLE_KINDS) for _ in range(rng.randint(*MULTI_TARGETS))]
    else:
        families = [kind]
    sog = round(rng.uniform(*OWN_SPEED_KN), 1)
    cog = float(rng.randrange(360))
    situation = {
        "title": f"trafficgen {kind} {index:04d}",
        "description": f"requested: {', '.join(families)} (navgame families, own ship's viewpoint)",
        "numSituations": 1,
        "ownShip": {"initial": {"position": dict(OWN_POSITION), "sog": sog, "cog": cog, "heading": cog,
                                "navStatus": "Under way using engine"}},
        "encounters": [{"desiredEncounterType": TRAFFICGEN_TYPE[f], "vectorTime": list(VECTOR_TIME_MIN)}
                       for f in families],
    }
    return situation, families


def _generate_once(situation: dict, seed: int):
    """One trafficgen call with its random numbers seeded (the caller's states restored)."""
    import numpy as np
    from trafficgen.ship_traffic_generator import generate_traffic_situations
    from trafficgen.types import EncounterSettings, ShipStatic, SituationInput
    py_state, np_state = random.getstate(), np.random.get_state()
    try:
        random.seed(seed)
        np.random.seed(seed % 2 ** 32)
        # trafficgen converts its inputs to SI in place: fresh objects for every call
        result = generate_traffic_situations(
            situations_data=SituationInput.model_validate(json.loads(json.dumps(situation))),
            own_ship_data=ShipStatic.model_validate(OWN_SHIP_STATIC),
            target_ships_data=[ShipStatic.model_validate(s) for s in TARGET_SHIPS_STATIC],
            settings_data=EncounterSettings.model_validate(encounter_settings()))
    finally:
        random.setstate(py_state)
        np.random.set_state(np_state)
    assert len(result) == 1
    return result[0]


def trafficgen_text(generated) -> str:
    """The JSON text trafficgen's own writer (``write_traffic_situations_to_json_file``) gives a situation."""
    from trafficgen.write_traffic_situation_to_file import write_traffic_situations_to_json_file
    with tempfile.TemporaryDirectory(prefix="navgame-trafficgen-") as folder:
        # the writer converts to maritime units in place: it gets a copy
        write_traffic_situations_to_json_file([generated.model_copy(deep=True)], write_folder=Path(folder))
        written = sorted(Path(folder).glob("*.json"))
        assert len(written) == 1, written
        return written[0].read_bytes().decode("utf-8")


@dataclass(frozen=True)
class GeneratedSituation:
    """Situation ``index`` of a catalogue: trafficgen's file text and what was asked for."""

    index: int
    seed: int
    attempt: int
    text: str                            # trafficgen's own JSON output
    target_ids: tuple[int, ...]          # trafficgen's static.id of each target, in order
    target_families: tuple[str, ...]     # what each target was asked to be (navgame family)

    def record(self) -> dict:
        """The situation's entry in ``catalogue.json``."""
        return {"file": file_name(self.index), "index": self.index, "attempt": self.attempt,
                "requested": kind_of(self.index), "targetShipIds": list(self.target_ids),
                "targetEncounterTypes": [TRAFFICGEN_TYPE[f] for f in self.target_families],
                "targetFamilies": list(self.target_families)}


def generate_situation(index: int, seed: int = DEFAULT_SEED) -> GeneratedSituation:
    """Situation ``index`` (from 1) of the catalogue of ``seed``, as trafficgen writes it."""
    for attempt in range(MAX_ATTEMPTS):
        sub_seed = _sub_seed(seed, index, attempt)
        situation, families = _situation_input(index, random.Random(sub_seed))
        generated = _generate_once(situation, sub_seed)
        targets = generated.target_ships or []
        if len(targets) == len(families):
            own_id = int(generated.own_ship.static.id)
            ids = tuple(int(t.static.id) for t in targets)
            # trafficgen numbers target j (from 1) of the input as own id + j
            target_families = tuple(families[i - own_id - 1] for i in ids)
            return GeneratedSituation(index, seed, attempt, trafficgen_text(generated), ids, target_families)
    raise RuntimeError(f"trafficgen placed no complete situation {index} (seed {seed}) "
                       f"in {MAX_ATTEMPTS} attempts")


def _json_text(data: dict) -> str:
    return json.dumps(data, indent=1) + "\n"


def generate_catalogue(out: str | Path, seed: int = DEFAULT_SEED, count: int = DEFAULT_COUNT,
                       indices=None, progress: bool = False) -> list[Path]:
    """Write situations ``1..count`` (or only ``indices``) of ``seed`` into ``out``.

    Without ``indices`` the directory's old ``tg_*.json`` files are removed first and
    ``catalogue.json`` (seed, count, versions, settings, one entry per situation) is written.
    """
    import logging
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    chosen = list(range(1, count + 1)) if indices is None else sorted(set(indices))
    if any(not 1 <= i <= count for i in chosen):
        raise ValueError(f"indices must be in 1..{count}")
    if indices is None:
        for old in out.glob("tg_*.json"):
            old.unlink()
    logging.getLogger("trafficgen").setLevel(logging.WARNING)
    written, records = [], []
    for n, index in enumerate(chosen, start=1):
        path = out / file_name(index)
        generated = generate_situation(index, seed)
        path.write_bytes(generated.text.encode("utf-8"))
        written.append(path)
        records.append(generated.record())
        if progress and (n % 20 == 0 or n == len(chosen)):
            print(f"{n}/{len(chosen)} situations", file=sys.stderr)
    if indices is None:
        (out / MANIFEST).write_text(_json_text(manifest(seed, count, records)), encoding="utf-8")
    return written


def manifest(seed: int, count: int, situations: list[dict] | None = None) -> dict:
    """``catalogue.json``: how the catalogue was made and (``situations``) what each file asked for."""
    from trafficgen.types import MARITIME_SCHEMA_VERSION
    return {
        "generator": "trafficgen", "trafficgenVersion": trafficgen_version(),
        "format": "trafficgen's own output (write_traffic_situations_to_json_file), read by navgame import",
        "schemaVersion": MARITIME_SCHEMA_VERSION, "seed": seed, "count": count,
        "command": f"navgame trafficgen-catalogue --out DIR --seed {seed} --count {count}",
        "kinds": list(KINDS), "ownPosition": OWN_POSITION, "ownSpeedKn": list(OWN_SPEED_KN),
        "vectorTimeMin": VECTOR_TIME_MIN, "multiTargets": list(MULTI_TARGETS),
        "encounterSettings": encounter_settings(), "ownShipStatic": OWN_SHIP_STATIC,
        "targetShipsStatic": list(TARGET_SHIPS_STATIC),
        "situations": list(situations or []),
    }
