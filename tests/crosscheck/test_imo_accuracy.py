"""The tracker against the IMO MSC.192(79) accuracy table (docs/architecture.md §4), by Monte
Carlo.

Four test scenarios (own course 000), each run with ``SEEDS`` seeds and the default sensor
errors through :class:`navgame.models.tracking.ArpaTracker` directly (no FMU). The target keeps
its course and speed, its true velocity is the own velocity plus the relative velocity of the
scenario. Errors are read 1 min and 3 min after the track became ``TRACKED`` (the 4th detection,
7.5 s after the first; the asserted table) and, for information, after the first detection.

CPA/TCPA are compared twice: as the tracker reports them (docs/architecture.md §4 convention: a
receding target has TCPA = 0 and DCPA = present range, which is the case of scenario 2 from the
start) and with the signed textbook definition (TCPA < 0 allowed), both from the same estimates.

``python tests/crosscheck/test_imo_accuracy.py`` rewrites ``docs/tracker_accuracy.md`` from this
very computation; a test checks that the file is current.
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from navgame.models.kinematics import course_speed, dcpa_tcpa, velocity
from navgame.models.sensors import SensorParameters
from navgame.models.tracking import ArpaTracker, ShipFix, TrackerParameters, TrackStatus
from navgame.models.units import (knots_to_mps, m_to_nm, mps_to_knots, nm_to_m, s_to_minutes,
                                  wrap_to_pi)

SEEDS = 250
DOC = Path(__file__).resolve().parents[2] / "docs" / "tracker_accuracy.md"
PERIODS = {"1 min": 60.0, "3 min": 180.0}
ORIGINS = ("tracked", "acquired")
QUANTITIES = {  # key: (column title, unit)
    "rel_course": ("relative course", "deg"),
    "rel_speed": ("relative speed", "kn"),
    "cpa": ("CPA", "nm"),
    "tcpa": ("TCPA", "min"),
    "true_course": ("true course", "deg"),
    "true_speed": ("true speed", "kn"),
    "cpa_signed": ("CPA, signed def.", "nm"),
    "tcpa_signed": ("TCPA, signed def.", "min"),
}
#: q values compared in the tuning table (m^2/s^3), scenario 1, 3 min after tracked.
TUNING_Q = (2e-4, 1e-3, 1e-2)


@dataclass(frozen=True)
class Scenario:
    """An IMO test scenario: own speed, target range/bearing, relative course/speed."""

    number: int
    own_speed_kn: float
    range_nm: float
    bearing_deg: float
    rel_course_deg: float
    rel_speed_kn: float

    def own_velocity(self):
        return np.array(velocity(knots_to_mps(self.own_speed_kn), 0.0))

    def relative_velocity(self):
        return np.array(velocity(knots_to_mps(self.rel_speed_kn), math.radians(self.rel_course_deg)))

    def target_velocity(self):
        """True target velocity = own velocity + relative velocity."""
        return self.own_velocity() + self.relative_velocity()

    def initial_relative_position(self):
        b = math.radians(self.bearing_deg)
        return nm_to_m(self.range_nm) * np.array([math.cos(b), math.sin(b)])


SCENARIOS = (
    Scenario(1, 10.0, 8.0, 0.0, 180.0, 20.0),
    Scenario(2, 10.0, 1.0, 0.0, 90.0, 10.0),
    Scenario(3, 5.0, 8.0, 45.0, 225.0, 20.0),
    Scenario(4, 25.0, 8.0, 45.0, 225.0, 20.0),
)


def limits(scenario: Scenario, period: str) -> dict[str, float]:
    """The IMO 95 % accuracy values (navigator units) that apply; "or %" -> whichever greater."""
    rel_speed = scenario.rel_speed_kn
    true_speed = mps_to_knots(float(np.hypot(*scenario.target_velocity())))
    if period == "1 min":
        return {"rel_course": 11.0, "rel_speed": max(1.5, 0.10 * rel_speed), "cpa": 1.0,
                "cpa_signed": 1.0}
    return {"rel_course": 3.0, "rel_speed": max(0.8, 0.01 * rel_speed), "cpa": 0.3,
            "cpa_signed": 0.3, "tcpa": 0.5, "tcpa_signed": 0.5, "true_course": 5.0,
            "true_speed": max(0.5, 0.01 * true_speed)}


def signed_cpa(pn, pe, vn, ve):
    """Textbook CPA with signed TCPA: ``t = -(p.v)/|v|^2``, ``d = |p + v t|``."""
    t = -(pn * vn + pe * ve) / (vn * vn + ve * ve)
    return math.hypot(pn + vn * t, pe + ve * t), t


def errors_at(scenario: Scenario, tracker: ArpaTracker, t: float) -> dict[str, float]:
    """Absolute errors (navigator units) of the tracker's picture at ``t``."""
    est = tracker.estimates(t)
    v_rel = scenario.relative_velocity()
    p_rel = scenario.initial_relative_position() + v_rel * t
    v_tgt = scenario.target_velocity()
    ern, ere = est.relative_velocity()
    own_n, own_e = scenario.own_velocity() * t
    pn_est, pe_est = est.north[0] - own_n, est.east[0] - own_e
    rel_c_est, rel_s_est = course_speed(ern[0], ere[0])
    rel_c, rel_s = course_speed(*v_rel)
    tgt_c, tgt_s = course_speed(*v_tgt)
    d_true, t_true = dcpa_tcpa(*p_rel, *v_rel)
    ds_est, ts_est = signed_cpa(pn_est, pe_est, ern[0], ere[0])
    ds_true, ts_true = signed_cpa(*p_rel, *v_rel)
    return {
        "rel_course": abs(math.degrees(wrap_to_pi(float(rel_c_est - rel_c)))),
        "rel_speed": abs(mps_to_knots(float(rel_s_est - rel_s))),
        "cpa": abs(m_to_nm(float(est.dcpa[0] - d_true))),
        "tcpa": abs(s_to_minutes(float(est.tcpa[0] - t_true))),
        "true_course": abs(math.degrees(wrap_to_pi(float(est.course[0] - tgt_c)))),
        "true_speed": abs(mps_to_knots(float(est.speed[0] - tgt_s))),
        "cpa_signed": abs(m_to_nm(ds_est - ds_true)),
        "tcpa_signed": abs(s_to_minutes(ts_est - ts_true)),
    }


def simulate(scenario: Scenario, seed: int, tracking: TrackerParameters | None = None) -> dict:
    """One run; errors keyed by (origin, period). Scans every 2.5 s from the first detection."""
    tracker = ArpaTracker(1, SensorParameters(), tracking, seed=seed)
    period_s = tracker.sensor_params.scan_period
    v0, vk = scenario.own_velocity(), scenario.target_velocity()
    pk0 = scenario.initial_relative_position()
    origins = {"acquired": 0.0, "tracked": None}
    checks, out = {}, {}
    for i in range(200):
        t = period_s * i
        p0, pk = v0 * t, pk0 + vk * t
        tracker.observe(t, ShipFix(p0[0], p0[1], 0.0, knots_to_mps(scenario.own_speed_kn)),
                        [pk[0]], [pk[1]], [True])
        if origins["tracked"] is None and tracker.status[0] == TrackStatus.TRACKED:
            origins["tracked"] = t
            checks = {(o, p): origins[o] + d for o in ORIGINS for p, d in PERIODS.items()}
        assert tracker.status[0] in (TrackStatus.ACQUIRING, TrackStatus.TRACKED)
        for key, when in checks.items():
            if abs(t - when) < 1e-9:
                out[key] = errors_at(scenario, tracker, t)
        if checks and len(out) == len(checks):
            return {"errors": out, "tracked_at": origins["tracked"]}
    raise AssertionError(f"scenario {scenario.number} seed {seed}: track never reached 3 min")


def percentiles_95(scenario: Scenario, seeds, tracking=None) -> tuple[dict, float]:
    """95th percentile of every error over ``seeds``: {(origin, period): {quantity: p95}}."""
    runs = [simulate(scenario, seed, tracking) for seed in seeds]
    tracked_at = {r["tracked_at"] for r in runs}
    assert len(tracked_at) == 1, tracked_at
    table = {}
    for key in runs[0]["errors"]:
        table[key] = {q: float(np.percentile([r["errors"][key][q] for r in runs], 95))
                      for q in QUANTITIES}
    return table, tracked_at.pop()


def measure(seeds=range(SEEDS)) -> dict:
    """Everything the document shows: the four scenarios and the process-noise comparison."""
    results = {s.number: percentiles_95(s, seeds) for s in SCENARIOS}
    default = TrackerParameters()
    tuning = {}
    for q in TUNING_Q:
        if q == default.process_noise:
            table = results[1][0]
        else:
            params = replace(default, process_noise=q,
                             manoeuvre_process_noise=max(q, default.manoeuvre_process_noise))
            table = percentiles_95(SCENARIOS[0], seeds, params)[0]
        tuning[q] = table[("tracked", "3 min")]
    return {"scenarios": results, "tuning": tuning, "seeds": len(seeds)}


def _cell(value, limit):
    if limit is None:
        return f"{value:.3f}"
    return f"{value:.3f} / {limit:.2f}" + ("" if value <= limit else " **FAIL**")


def render_markdown(measured: dict) -> str:
    """The document ``docs/tracker_accuracy.md`` (generated; do not edit by hand)."""
    s, t = SensorParameters(), TrackerParameters()
    tracked_at = {v[1] for v in measured["scenarios"].values()}.pop()
    lines = [
        "# ArpaTracker accuracy against IMO MSC.192(79)",
        "",
        "Generated by `python tests/crosscheck/test_imo_accuracy.py` (the same computation the test",
        "`tests/crosscheck/test_imo_accuracy.py` asserts); do not edit by hand.",
        "",
        f"Monte Carlo over {measured['seeds']} seeds per scenario, default sensor errors (1 sigma): "
        f"radar range {m_to_nm(s.range_sigma):.3f} nm, bearing {math.degrees(s.bearing_sigma):.3f} deg, "
        f"gyro {math.degrees(s.gyro_sigma):.2f} deg, log {mps_to_knots(s.log_sigma):.2f} kn; "
        f"scan period {s.scan_period:g} s. Filter: q = {t.process_noise:g} m^2/s^3 "
        f"(manoeuvre q = {t.manoeuvre_process_noise:g}), own course/speed damping "
        f"{t.own_course_time_constant:g} s / {t.own_speed_time_constant:g} s. Own ship on 000 deg, "
        "target at constant velocity (true velocity = own velocity + relative velocity).",
        "",
        "Cells: 95th percentile of the absolute error / IMO accuracy value (95 %), in deg, kn, nm, min;",
        "\"1.5 kn or 10 %\" etc. taken as whichever is greater; blank where the table sets no value.",
        "CPA/TCPA are the tracker's outputs (docs/architecture.md §4 convention: TCPA = 0 and CPA =",
        "present range when the target recedes; scenario 2 is at its CPA at t = 0, so this holds",
        "throughout) and, in the last two columns, the signed textbook definition from the same",
        "estimates.",
        "",
    ]
    titles = {"tracked": f"## Counted from the track being established (TRACKED, {tracked_at:g} s after "
                         "the first detection) - asserted",
              "acquired": "## Counted from the first detection (acquisition) - for information"}
    header = "| scenario | after | " + " | ".join(f"{n} ({u})" for n, u in QUANTITIES.values()) + " |"
    for origin in ORIGINS:
        lines += [titles[origin], "", header, "|" + "---|" * (len(QUANTITIES) + 2)]
        for scenario in SCENARIOS:
            table = measured["scenarios"][scenario.number][0]
            for period in PERIODS:
                lim = limits(scenario, period)
                cells = [_cell(table[(origin, period)][q], lim.get(q)) for q in QUANTITIES]
                lines.append(f"| {scenario.number} | {period} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += ["## Process noise q (scenario 1, 3 min after TRACKED, 95th percentiles)", "",
              "| q (m^2/s^3) | relative speed (kn) | TCPA (min) | true speed (kn) "
              "| relative course (deg) |",
              "|---|---|---|---|---|"]
    lim = limits(SCENARIOS[0], "3 min")
    for q, table in measured["tuning"].items():
        cells = [_cell(table[k], lim[k]) for k in ("rel_speed", "tcpa", "true_speed", "rel_course")]
        lines.append(f"| {q:g} | " + " | ".join(cells) + " |")
    lines += ["", "A nearly-constant-velocity filter must remember about 3 min of scans to reach the",
              "3-min values with a 0.025 nm range sigma; q = 0.01 m^2/s^3 forgets too fast. Target",
              "manoeuvres are followed by the NIS manoeuvre detector instead (models/tracking.py).", ""]
    return "\n".join(lines)


@pytest.fixture(scope="module")
def measured():
    return measure()


@pytest.mark.parametrize("period", list(PERIODS))
@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda s: f"scenario{s.number}")
def test_95th_percentile_errors_within_imo_accuracy(measured, scenario, period):
    table = measured["scenarios"][scenario.number][0][("tracked", period)]
    lim = limits(scenario, period)
    exceeded = {q: (round(table[q], 3), lim[q]) for q in lim if table[q] > lim[q]}
    assert exceeded == {}


def test_track_is_established_on_the_fourth_detection(measured):
    assert {v[1] for v in measured["scenarios"].values()} == {7.5}


def test_default_process_noise_beats_the_usual_textbook_value(measured):
    tuning = measured["tuning"]
    assert tuning[2e-4]["tcpa"] < 0.5 < tuning[1e-2]["tcpa"]


def test_accuracy_document_is_current(measured):
    assert DOC.exists(), f"run python {Path(__file__).relative_to(DOC.parents[1])}"
    assert DOC.read_text() == render_markdown(measured), (
        "docs/tracker_accuracy.md is stale: run python tests/crosscheck/test_imo_accuracy.py")


if __name__ == "__main__":
    DOC.parent.mkdir(parents=True, exist_ok=True)
    text = render_markdown(measure())
    tmp = DOC.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(DOC)
    sys.stdout.write(text)
