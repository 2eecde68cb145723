"""The sensitivity sweep's bookkeeping (orchestration/sensitivity.py) without running a cluster:
grids, run ids, the scenario of each run, reuse of run files, the rows of sensitivity.csv."""
import json
import math

import numpy as np
import pytest

from navgame.models.units import nm_to_m
from navgame.orchestration.errors import InvalidInputError
from navgame.orchestration.scenario.model import load_scenario, packaged_scenario
from navgame.orchestration.scenario.wiring import controller_model_parameters, system_from_scenario
from navgame.orchestration.studies.sensitivity import (AXES, CSV_COLUMNS, RUN_FORMAT, SweepConfig, SweepPoint,
                                                       assemble_rows, fingerprint, initial_situation,
                                                       read_rows, rows_csv, run_id, run_specs,
                                                       scenario_for_run, sweep_base, sweep_points)
from navgame.orchestration.studies.store import read_runs, write_run_file

TABLE1 = load_scenario(packaged_scenario("lisowski2023_table1.toml"))


def test_grids_cover_the_articles_ranges_and_requirements():
    for component, (lo, hi) in {"V0": (-0.5, 0.5), "psi0": (-0.5, 0.5), "Vk": (-0.5, 0.5),
                                "psik": (-0.5, 0.5), "Dk": (-0.05, 0.05), "Nk": (-0.25, 0.25),
                                "Ds": (-40.0, 100.0)}.items():
        grid = AXES[component].deltas
        assert (min(grid), max(grid)) == (lo, hi) and 0.0 in grid
    for component, required in {"V0": 0.2, "Vk": 0.2, "psi0": 0.2, "psik": 0.2, "Dk": 0.02,
                                "Nk": 0.1}.items():
        assert {required, -required} <= set(AXES[component].deltas)
    assert 60.0 + min(AXES["ts"].deltas) == 30.0 and 60.0 + max(AXES["ts"].deltas) == 120.0


def test_run_ids_and_the_shared_baseline():
    assert run_id("E", "Vk", 0.2) == "E_Vk_+0.2kn"
    assert run_id("A", "Ds", -40.0) == "A_Ds_-40pct"
    assert run_id("C", "ts", 0.0) == run_id("C", None, 0.0) == "C_baseline"
    config = SweepConfig(sets=("A", "E"), components=("V0", "Ds"))
    points = sweep_points(config)
    assert len(points) == 2 * 2 * 9
    specs = run_specs(sweep_base(TABLE1, config), config)
    ids = [s.run_id for s in specs]
    assert len(ids) == len(set(ids)) == 2 * (1 + 8 + 8)
    assert {p.run_id for p in points} == set(ids)
    assert SweepPoint("Ds", 0.0, "E").n == 38 and SweepPoint("Ds", 0.0, "A").n == 5


def test_sweep_base_is_game_control_without_noise_unless_asked():
    base = sweep_base(TABLE1.model_copy(update={"control": TABLE1.control.model_copy(
        update={"algorithm": "NG"})}), SweepConfig(stop_time_s=600.0))
    assert base.control.algorithm == "G" and base.simulation.stop_time_s == 600.0
    assert base.sensors.log_sigma_kn == base.sensors.radar_bearing_sigma_deg == 0.0
    noisy = sweep_base(TABLE1, SweepConfig(noise=True))
    assert noisy.sensors is None or noisy.sensors.log_sigma_kn is None
    assert fingerprint(base) != fingerprint(noisy)
    with pytest.raises(InvalidInputError, match="control"):
        sweep_base(TABLE1.model_copy(update={"control": None}), SweepConfig())


def test_each_error_lands_where_it_arises():
    base = sweep_base(TABLE1, SweepConfig())
    assert scenario_for_run(base, "B", "Vk", 0.35).sensors.target_speed_bias_kn == 0.35
    assert scenario_for_run(base, "B", "psik", -0.5).sensors.target_course_bias_deg == -0.5
    assert scenario_for_run(base, "B", "V0", 0.1).sensors.log_bias_kn == 0.1
    assert scenario_for_run(base, "B", "psi0", 0.2).sensors.gyro_bias_deg == 0.2
    assert scenario_for_run(base, "B", "Dk", -0.05).sensors.range_bias_nm == -0.05
    assert scenario_for_run(base, "B", "Nk", 0.25).sensors.bearing_bias_deg == 0.25
    ds = scenario_for_run(base, "C", "Ds", -40.0)
    assert ds.control.safe_distance_nm == pytest.approx(0.6) and ds.control.strategy_set == "C"
    assert ds.sensors.range_bias_nm == 0.0
    assert scenario_for_run(base, "D", "ts", 45.0).control.decision_period_s == 105.0
    # an error adds to a bias the scenario already has
    biased = base.model_copy(update={"sensors": base.sensors.model_copy(update={"log_bias_kn": 0.3})})
    assert scenario_for_run(biased, "A", "V0", 0.2).sensors.log_bias_kn == pytest.approx(0.5)


def test_invalid_configurations_are_refused():
    for kwargs in ({"sets": ("F",)}, {"components": ("V0", "Xk")}, {"engine": "libcosim"},
                   {"stop_time_s": -1.0}, {"deltas": {"V0": (0.1, 0.2)}}, {"sets": ()}):
        with pytest.raises(InvalidInputError):
            SweepConfig(**kwargs)


def test_static_inputs_are_the_scenarios_true_initial_state():
    situation = initial_situation(TABLE1)
    system = system_from_scenario(TABLE1, capacity=20)
    starts = {c.name: c.start_values for c in system.components}
    for k, name in enumerate(TABLE1.target_names()):
        assert situation.target_north[k] == pytest.approx(starts[name]["initial_north"])
        assert situation.target_east[k] == pytest.approx(starts[name]["initial_east"])
        assert situation.target_speed[k] == pytest.approx(starts[name]["speed"])
    params = controller_model_parameters(TABLE1)
    assert params.algorithm == "G" and params.strategies.strategy_count == 38
    assert params.safe_distance == nm_to_m(1.0)
    assert params.safe_distance_margin == pytest.approx(nm_to_m(0.05))
    assert params.decision_period == 60.0


def _record(rid, fp="f", risk=1.0, complete=True):
    return {"format": RUN_FORMAT, "run_id": rid, "fingerprint": fp,
            "complete": complete, "max_true_risk": risk, "min_distance_nm": 1.2}


def test_only_matching_run_files_are_reused(tmp_path):
    write_run_file(tmp_path, _record("A_baseline"))
    write_run_file(tmp_path, _record("A_V0_+0.5kn", fp="other"))
    (tmp_path / "A_V0_-0.5kn.json").write_text("{not json")
    (tmp_path / "A_V0_+0.2kn.json").write_text(json.dumps(_record("A_V0_+0.1kn")))
    assert set(read_runs(tmp_path, RUN_FORMAT, fingerprint="f")) == {"A_baseline"}
    assert read_runs(tmp_path / "missing", RUN_FORMAT, fingerprint="f") == {}


def test_rows_compare_each_run_with_its_sets_baseline_and_survive_the_csv(tmp_path):
    points = [SweepPoint("V0", d, "A") for d in (-0.5, 0.0, 0.5)] + [SweepPoint("V0", 0.5, "B")]
    static = {p: {"s_static": 0.01 * p.delta, "s_static_true": 0.0, "q_static": 1.0,
                  "q_static_error_free": 1.0, "r_true_static": 1.0,
                  "r_true_static_error_free": 1.0} for p in points}
    records = {"A_baseline": _record("A_baseline", risk=0.8),
               "A_V0_+0.5kn": _record("A_V0_+0.5kn", risk=1.0),
               "A_V0_-0.5kn": _record("A_V0_-0.5kn", risk=0.6, complete=False),
               "B_V0_+0.5kn": _record("B_V0_+0.5kn", risk=1.0)}          # no B baseline
    rows = assemble_rows(points, static, records)
    assert [r["run_id"] for r in rows] == ["A_V0_-0.5kn", "A_baseline", "A_V0_+0.5kn", "B_V0_+0.5kn"]
    assert math.isnan(rows[0]["s_dynamic"]) and not rows[0]["complete"]
    assert rows[1]["s_dynamic"] == 0.0
    assert rows[2]["s_dynamic"] == pytest.approx(0.25)
    assert math.isnan(rows[3]["s_dynamic"])
    path = tmp_path / "sensitivity.csv"
    path.write_text(rows_csv(rows))
    assert path.read_text().splitlines()[0].split(",")[:6] == \
        ["component", "delta", "n", "s_static", "s_dynamic", "run_id"]
    back = read_rows(path)
    assert [r["n"] for r in back] == [5, 5, 5, 6]
    assert back[2]["s_dynamic"] == pytest.approx(0.25) and math.isnan(back[0]["s_dynamic"])
    assert set(back[0]) == set(CSV_COLUMNS)
    np.testing.assert_allclose([r["s_static"] for r in back], [-0.005, 0.0, 0.005, 0.005])
