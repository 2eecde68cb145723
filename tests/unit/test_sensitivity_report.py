"""Verdicts of REPRODUCTION_sensitivity.md on synthetic sweeps whose answers are known."""
import math

import pytest

from navgame.orchestration.reports.sensitivity import (claims, conclusion_angular, conclusion_speed,
                                                       conclusion_strategies, conclusion_trend, halving_error,
                                                       notes, requirement, safety, without_colliding,
                                                       write_figures, write_reproduction)
from navgame.orchestration.studies.sensitivity import AXES

COUNTS = (5, 6, 7, 16, 38)


def sweep(law, components=tuple(AXES), key="s_dynamic"):
    """Rows on the real grids with ``s = law(component, delta, n)``."""
    rows = []
    for c in components:
        for n in COUNTS:
            for d in AXES[c].deltas:
                s = law(c, d, n)
                rows.append({"component": c, "delta": d, "n": n, "s_static": s, "s_dynamic": s,
                             "run_id": f"{c}{d}{n}"})
    return rows


def linear(c, d, n):
    """s proportional to the error relative to its permissible range, larger for angles."""
    scale = {"psi0": 0.5, "psik": 0.6, "Nk": 0.4}.get(c, 0.1)
    return scale * d / max(abs(x) for x in AXES[c].deltas) * 10.0 / n


def test_linear_sensitivity_meets_every_accuracy_requirement():
    rows = sweep(linear)
    for c in ("V0", "Vk", "psi0", "psik", "Dk", "Nk"):
        r = requirement(rows, c, "s_dynamic")
        assert r["ratio"] == pytest.approx(0.4) and r["verdict"] == "reproduces"
    # a straight line through 0 stays below half its end value up to half the range
    assert halving_error(rows, "V0", "s_dynamic") == pytest.approx(0.25)
    assert halving_error(rows, "Nk", "s_dynamic") == pytest.approx(0.125)


def test_a_step_sensitivity_does_not_meet_them():
    rows = sweep(lambda c, d, n: 0.0 if d == 0 else 0.3)
    r = requirement(rows, "Dk", "s_dynamic")
    assert r["ratio"] == pytest.approx(1.0) and r["verdict"] == "does not reproduce"
    assert halving_error(rows, "Dk", "s_dynamic") == pytest.approx(0.005)
    none = requirement(sweep(lambda c, d, n: 0.0), "Dk", "s_dynamic")
    assert none["verdict"].startswith("not measurable")


def test_angular_claim_follows_the_ranking():
    assert conclusion_angular(sweep(linear), "s_dynamic")["verdict"] == "reproduces"
    assert conclusion_angular(sweep(linear), "s_dynamic")["ranking"][:3] == ["psik", "psi0", "Nk"]
    speed_heavy = sweep(lambda c, d, n: (1.0 if c == "Vk" else 0.01) * abs(d))
    assert conclusion_angular(speed_heavy, "s_dynamic")["verdict"] == "does not reproduce"
    only_linear = sweep(linear, components=("V0", "Dk"))
    assert conclusion_angular(only_linear, "s_dynamic")["verdict"] == "not measurable"


def test_trend_speed_and_strategy_claims():
    rows = sweep(linear)
    assert conclusion_trend(rows, "s_dynamic", "Ds", +1, "x")["verdict"] == "reproduces"
    assert conclusion_trend(rows, "s_dynamic", "ts", -1, "x")["verdict"].startswith("does not")
    assert conclusion_speed(rows, "s_dynamic")["verdict"] == "reproduces"
    assert conclusion_strategies(rows, "s_dynamic")["verdict"] == "reproduces"
    mixed = sweep(lambda c, d, n: linear(c, d, n) * (n if c in ("Ds", "ts") else 1) ** 2)
    assert conclusion_strategies(mixed, "s_dynamic")["verdict"] == \
        "reproduces for 6 of 8 components"
    flat_ds = sweep(lambda c, d, n: 0.0)
    assert "no sensitivity" in conclusion_trend(flat_ds, "s_dynamic", "Ds", +1, "x")["verdict"]
    under_worse = sweep(lambda c, d, n: -linear(c, d, n))
    assert conclusion_speed(under_worse, "s_dynamic")["verdict"].startswith("does not")


def test_report_and_figures_are_written(tmp_path):
    rows = sweep(linear)
    rows[0]["s_dynamic"] = math.nan
    write_figures(tmp_path, rows)
    assert all((tmp_path / f"figure_{k}.png").stat().st_size > 10_000 for k in (9, 10, 11, 12))
    meta = {"scenario": "t.toml", "title": "T", "seed": 1, "safe_distance_nm": 1.0,
            "decision_period_s": 60.0, "stop_time_s": 600.0, "noise": False,
            "engine": "inprocess", "runs": 3,
            "invocations": [{"number": 1, "executed": 3, "reused": 0, "workers": 2,
                             "wall_time_s": 12.0}]}
    text = write_reproduction(tmp_path, rows, meta, ["a note"]).read_text()
    assert len(claims(rows, "s_static")) == 11
    table = [line for line in text.splitlines() if line.startswith("| sensitivity is greatest")]
    assert len(table) == 1 and table[0].count(" | ") == 5        # pipes inside cells escaped
    assert "**reproduces**" in text and "- a note" in text and "wall time 12 s" in text


def test_notes_state_what_the_runs_show():
    rows = sweep(lambda c, d, n: 0.0 if c in ("psi0", "Nk") or d == 0 else 0.1 * d)
    for r in rows:
        r["run_id"] = "E_baseline" if (r["delta"] == 0 and r["n"] == 38) else r["run_id"]
    records = {"E_baseline": {"strategy_set": "E", "component": None, "delta": 0.0,
                              "min_distance_nm": 0.54, "closest_target": 7,
                              "time_at_fallback_s": {"0": 100.0, "1": 0.0, "2": 1300.0}},
               "C_Ds_+75pct": {"strategy_set": "C", "component": "Ds", "delta": 75.0,
                               "min_distance_nm": 0.002, "closest_target": 11,
                               "time_at_fallback_s": {"2": 900.0}}}
    text = "\n".join(notes(rows, records, 1.0))
    measured = [r for r in rows if r["component"] in ("V0", "psi0", "Vk", "psik", "Dk", "Nk")
                and r["delta"] != 0]
    zeros = sum(1 for r in measured if r["component"] in ("psi0", "Nk"))
    assert f"{zeros} of {len(measured)} points" in text
    assert "psi_0: no decision changed" in text and "N_k: no decision changed" in text
    assert "n = 38 (set E) itself passes target 7 at 0.54 nm" in text and "1300 s" in text
    assert "1 runs pass a target closer than 0.1 nm" in text and "D_s +75 %" in text
    assert "target(s) 11" in text
    assert f"n = 5: {len([r for r in measured if r['n'] == 5]) - zeros // 5} of " in text


def test_static_requirement_of_a_linear_law_holds_by_construction_and_a_curved_one_is_tested():
    rows = sweep(linear)
    r = requirement(rows, "V0", "s_static")
    assert r["ratio"] == pytest.approx(0.4) and r["verdict"].startswith("holds by construction")
    # the dynamic reading of the same numbers is a finding (a closed loop need not be linear)
    assert requirement(rows, "V0", "s_dynamic")["verdict"] == "reproduces"
    # a static law curved enough to leave the linear ratio is tested, both ways
    quadratic = requirement(sweep(lambda c, d, n: d * d), "V0", "s_static")
    assert quadratic["ratio"] == pytest.approx(0.16) and quadratic["verdict"] == "reproduces"
    root = requirement(sweep(lambda c, d, n: abs(d) ** 0.25), "V0", "s_static")
    assert root["ratio"] == pytest.approx(0.4 ** 0.25) and root["verdict"] == "does not reproduce"


def test_safety_counts_and_the_dynamic_reading_without_colliding_runs(tmp_path):
    rows = sweep(linear)
    for r in rows:
        r["strategy_set"] = {5: "A", 6: "B", 7: "C", 16: "D", 38: "E"}[r["n"]]
    collided = next(r for r in rows if r["component"] == "Vk" and r["n"] == 16 and r["delta"] > 0)
    records = {r["run_id"]: {"strategy_set": r["strategy_set"], "component": r["component"],
                             "delta": r["delta"], "min_distance_nm": 2.5} for r in rows}   # clear of D_s + 100 %
    records[collided["run_id"]]["min_distance_nm"] = 0.05
    records[rows[1]["run_id"]]["min_distance_nm"] = 0.9
    result = safety(records, 1.0)
    assert result["total"]["runs"] == len(records)
    assert (result["total"]["violating"], result["total"]["colliding"]) == (2, 1)
    assert result["per_set"]["D"]["colliding"] == 1 and result["total"]["smallest"] == 0.05
    assert result["by_component"]["Vk"]["violating"] == 1
    # a D_s point is also judged against the D_s its controller was given: 1.1 nm is clear of
    # 1 nm but not of D_s + 25 %; 0.9 nm is below 1 nm but clear of D_s - 20 %
    ds_rows = [r for r in rows if r["component"] == "Ds"]
    stricter = next(r for r in ds_rows if r["delta"] == 25)
    looser = next(r for r in ds_rows if r["delta"] == -20)
    records[looser["run_id"]]["min_distance_nm"] = 0.9
    judged = safety(records, 1.0)["total"]
    assert (judged["violating"], judged["below_own"]) == (3, 2)      # below 1 nm, clear of 0.8 nm
    records[looser["run_id"]]["min_distance_nm"] = 2.5
    records[stricter["run_id"]]["min_distance_nm"] = 1.1
    judged = safety(records, 1.0)["total"]
    assert (judged["violating"], judged["below_own"]) == (2, 3)      # clear of 1 nm, not of 1.25 nm
    records[stricter["run_id"]]["min_distance_nm"] = 2.5
    kept = without_colliding(rows, records)
    assert len(kept) == len(rows) - 1 and collided not in kept
    # an error-free run that collides removes its whole set
    baseline = next(r for r in rows if r["n"] == 5 and r["delta"] == 0)
    records[baseline["run_id"]].update(component=None, min_distance_nm=0.01)
    assert all(r["strategy_set"] != "A" for r in without_colliding(rows, records))
    meta = {"scenario": "t.toml", "title": "T", "seed": 1, "safe_distance_nm": 1.0,
            "decision_period_s": 60.0, "stop_time_s": 600.0, "noise": False, "engine": "inprocess",
            "runs": len(records), "invocations": []}
    text = write_reproduction(tmp_path, rows, meta, records=records).read_text()
    assert ("**3** pass a target closer than D_s = 1 nm, **3** closer than the D_s their controller "
            "was given (the D_s points change it), and **2** closer than 0.1 nm") in text
    assert "by the error they carry: error-free 1 of 1" in text
    assert "dynamic without colliding runs" in text
