"""The decision log of a run, ``decisions.csv``: one row per decision of the GameController.

Read from the controller's recorded outputs (so every engine writes the same log): a decision
taken in the communication step that starts at ``t`` is published at the end of that step, so
the row where ``controller.decision_count`` goes up belongs to the previous row's time. Columns:

``time_s, decision, fallback_level, acceptable_all, acceptable_keeping, alteration_deg,
course_order_deg, game_value, max_risk, most_dangerous_target, chosen_by``, then per target
``<name>.dcpa_nm, <name>.tcpa_min``: the DCPA and TCPA the decision predicted for the ordered
strategy with that target keeping course (empty when the target was not tracked then).
``acceptable_all``/``acceptable_keeping`` count the own strategies acceptable against every
target strategy and against course keeping; ``chosen_by`` names what chose the strategy
(:data:`navgame.models.game.CHOICES`); ``most_dangerous_target`` is the target number (0: none).

With speed levels the log adds ``speed_order_kn`` (empty: no order, the speed kept); with
``rules = "colregs"`` it adds ``rules_set_aside`` (no complying strategy kept D_s, Rule 2(b))
and ``set_aside_for`` (the numbers of the targets whose rule the order breaks, ``;``-separated),
and per target ``<name>.encounter`` (the own ship's encounter where there is risk of collision,
:class:`navgame.models.colregs.Encounter` names in lower case, ``stand-on released`` once Rule
17(a)(ii) releases it; empty: none) and ``<name>.closing`` (1 once the target has been seen to
alter towards the own ship, :func:`navgame.models.colregs_rules.closing_manoeuvres`). G with the
article's reading and ``closing_confirmations`` > 0 adds ``<name>.closing`` alone (1 once G plays
the target as a pursuer).
"""
from __future__ import annotations

import csv
import io
import math

import numpy as np

from navgame.models.colregs import Encounter
from navgame.models.game import CHOICES
from navgame.models.units import m_to_nm, mps_to_knots, rad_to_deg

from ..cosim.recording import Recording
from ..scenario.model import CONTROLLER, Scenario

__all__ = ["DECISION_COLUMNS", "decision_rows", "decisions_csv", "named_decision_rows", "named_decisions_csv"]

#: The columns before the per-target ones.
DECISION_COLUMNS = ("time_s", "decision", "fallback_level", "acceptable_all", "acceptable_keeping",
                    "alteration_deg", "course_order_deg", "game_value", "max_risk",
                    "most_dangerous_target", "chosen_by")


def _logged(recording: Recording) -> tuple[bool, bool, bool]:
    """Whether the controller's recorded outputs hold a speed order, the Rules' outputs and the
    closing flags (recorded with the Rules, and for G with ``closing_confirmations`` > 0)."""
    columns = recording.columns
    return (f"{CONTROLLER}.speed_order" in columns, f"{CONTROLLER}.rules_set_aside" in columns,
            f"{CONTROLLER}.track[1].closing" in columns)


def _target_columns(names: list[str], rules: bool = False, closing: bool = False) -> list[str]:
    quantities = ("dcpa_nm", "tcpa_min") + (("encounter",) if rules else ()) + (("closing",) if closing else ())
    return [f"{name}.{quantity}" for name in names for quantity in quantities]


def _encounter_name(code: int, released: bool) -> str | None:
    if code == 0:
        return None
    name = Encounter(code).name.lower().replace("_", " ")
    return f"{name}, released" if released else name


def decision_rows(scenario: Scenario, recording: Recording) -> list[dict]:
    """One dict per decision (see the module docstring); empty without a controller."""
    return named_decision_rows(scenario.target_names(), recording)


def named_decision_rows(names: list[str], recording: Recording) -> list[dict]:
    """:func:`decision_rows` for target slots 1, 2, ... named ``names`` (a replayed log's tracks)."""
    count = f"{CONTROLLER}.decision_count"
    if count not in recording.columns or recording.rows < 2:
        return []

    def at(name: str, row: int) -> float:
        return float(recording.column(f"{CONTROLLER}.{name}")[row])
    decided = np.flatnonzero(np.diff(recording.column(count)) > 0) + 1
    speed, rules, closing = _logged(recording)
    rows = []
    for row in decided:
        entry = {
            "time_s": float(recording.times[row - 1]),
            "decision": int(at("decision_count", row)),
            "fallback_level": int(at("fallback_level", row)),
            "acceptable_all": int(at("acceptable_all", row)),
            "acceptable_keeping": int(at("acceptable_keeping", row)),
            "alteration_deg": float(rad_to_deg(at("course_alteration", row))),
            "course_order_deg": float(rad_to_deg(at("course_order", row))),
            "game_value": at("game_value", row),
            "max_risk": at("max_risk", row),
            "most_dangerous_target": int(at("most_dangerous_target", row)),
            "chosen_by": CHOICES[int(at("chosen_by", row))],
        }
        if speed:
            order = at("speed_order", row)
            entry["speed_order_kn"] = float(mps_to_knots(order)) if order >= 0.0 else None
        if rules:
            entry["rules_set_aside"] = int(at("rules_set_aside", row))
            entry["set_aside_for"] = ";".join(str(k) for k in range(1, len(names) + 1)
                                              if at(f"track[{k}].rule_set_aside", row))
        for k, name in enumerate(names, start=1):
            dcpa, tcpa = at(f"track[{k}].predicted_dcpa", row), at(f"track[{k}].predicted_tcpa", row)
            tracked = dcpa >= 0.0
            entry[f"{name}.dcpa_nm"] = float(m_to_nm(dcpa)) if tracked else None
            entry[f"{name}.tcpa_min"] = tcpa / 60.0 if tracked else None
            if rules:
                entry[f"{name}.encounter"] = _encounter_name(int(at(f"track[{k}].encounter", row)),
                                                             bool(at(f"track[{k}].released", row)))
            if closing:
                entry[f"{name}.closing"] = int(at(f"track[{k}].closing", row))
        rows.append(entry)
    return rows


def _cell(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    return repr(value) if isinstance(value, float) else str(value)


def decisions_csv(scenario: Scenario, recording: Recording) -> str | None:
    """``decisions.csv`` text, or None for a run without a controller."""
    return named_decisions_csv(scenario.target_names(), recording)


def named_decisions_csv(names: list[str], recording: Recording) -> str | None:
    """:func:`decisions_csv` for target slots named ``names``."""
    rows = named_decision_rows(names, recording)
    if f"{CONTROLLER}.decision_count" not in recording.columns:
        return None
    speed, rules, closing = _logged(recording)
    columns = (list(DECISION_COLUMNS) + (["speed_order_kn"] if speed else [])
               + (["rules_set_aside", "set_aside_for"] if rules else [])
               + _target_columns(names, rules, closing))
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_cell(row[c]) for c in columns])
    return buf.getvalue()
