"""The benchmark oracle (orchestration/studies/oracle.py) on constructed situations, inprocess engine.

* head-on at DCPA 0 against a course-keeping target: alteration 0 passes at ~0, the oracle keeps
  clear of D_s (so the check can fail both ways);
* situations no starboard alteration up to 60 deg can keep clear (a fast target overtaking from
  the starboard quarter, a fast one crossing close on the starboard bow): ``keeps_clear`` False;
* a random target moves exactly as in a benchmark run of the same seed, and every ship of a
  candidate moves exactly as in a plain ``simulate`` of the equivalent scenario (tracker and all);
* a COLREG target reacts to the own ship: its track differs between two alterations.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from navgame.models.units import m_to_nm, nm_to_m
from navgame.orchestration.runs.engine import run_system
from navgame.orchestration.runs.run import RunOptions, simulate
from navgame.orchestration.scenario.model import scenario_from_dict
from navgame.orchestration.studies.benchmark import BenchmarkConfig, benchmark_scenario
from navgame.orchestration.studies.encounters import place_target
from navgame.orchestration.studies.oracle import (oracle_distance, oracle_record, oracle_scenario,
                                                  oracle_strategies, oracle_systems)

SET_E = oracle_strategies("E")
D_S = nm_to_m(1.0)
STOP_S = 1500.0


def _situation(own_kn, target_kn, target_course_deg, tcpa_s, stop_s=STOP_S):
    """Own ship on 000 from the origin; one target meeting it at DCPA 0 after ``tcpa_s``."""
    distance, bearing = place_target(own_kn, 0.0, target_kn, target_course_deg, tcpa_s, 0.0)
    return {"title": "oracle test", "simulation": {"stop_time_s": stop_s, "step_s": 1.0, "seed": 1},
            "own_ship": {"name": "own", "speed_kn": own_kn, "course_deg": 0.0},
            "targets": [{"name": "t", "speed_kn": target_kn, "course_deg": target_course_deg,
                         "distance_nm": round(distance, 4), "bearing_deg": round(bearing, 3) % 360.0}]}


def _run(data, behaviour, name="oracle_test", algorithm="G"):
    return benchmark_scenario(data, BenchmarkConfig(), algorithm, behaviour, name, 1)


def _tracks(recording, names=("own", "t")):
    return {n: np.column_stack([recording.column(f"{n}.north"), recording.column(f"{n}.east")])
            for n in names}


HEAD_ON = _situation(12.0, 12.0, 180.0, 900.0)          # 6 nm dead ahead, closing at 24 kn


def test_head_on_keep_course_alteration_zero_collides_the_oracle_keeps_clear():
    run = _run(HEAD_ON, "keep-course")
    record = oracle_record("head_on", "keep-course", run, "E", 1.0)
    json.loads(json.dumps(record))                                  # JSON-able as it is
    by_alteration = record["min_distance_by_alteration_nm"]
    assert list(by_alteration) == [f"{a}" for a in range(0, 61, 5)]
    assert by_alteration["0"] < 0.01                                # course keeping: DCPA 0
    assert record["keeps_clear"] and record["best_min_distance_nm"] >= 1.0
    assert record["best_min_distance_nm"] == max(by_alteration.values())
    assert by_alteration[f"{record['best_alteration_deg']:g}"] == record["best_min_distance_nm"]
    assert record["best_min_distance_by_target_nm"] == [record["best_min_distance_nm"]]
    assert (record["situation"], record["behaviour"], record["candidates"]) == ("head_on", "keep-course", 13)
    assert (record["seed"], record["scenario_seed"]) == (None, run["simulation"]["seed"])
    # larger alterations open the CPA monotonically in a head-on encounter
    values = list(by_alteration.values())
    assert values == sorted(values)


@pytest.mark.parametrize("geometry", [
    (10.0, 25.0, 330.0, 900.0),      # overtaken: 25 kn from the starboard quarter, converging
    (12.0, 30.0, 270.0, 240.0),      # crossing: 30 kn, 2.2 nm on the starboard bow, 4 min to CPA
], ids=["overtaken-starboard-quarter", "fast-crossing-starboard-bow"])
def test_no_starboard_alteration_keeps_clear(geometry):
    data = _situation(*geometry)
    assert data["targets"][0]["distance_nm"] > 2.0                  # clear at the start
    result = oracle_distance(_run(data, "keep-course"), SET_E)
    assert not result.keeps_clear(D_S)
    assert max(result.min_distances) == result.min_distance < D_S
    assert result.min_distances[0] < nm_to_m(0.01)                 # keeping course: a collision
    assert result.min_distance > nm_to_m(0.3)                      # the best alteration still helps
    if geometry[1] == 25.0:                                        # an inner best: not simply the most
        assert 0.0 < result.best_alteration < math.radians(60.0)


def test_random_target_moves_as_in_the_benchmark_run_and_candidates_as_plain_runs():
    run = _run(HEAD_ON, "random", name="oracle_random")
    alterations = (0.0, math.radians(40.0))
    candidates = [run_system(s, "inprocess", None, 20) for s in oracle_systems(run, alterations)]
    benchmark, _ = simulate(scenario_from_dict(run), RunOptions(engine="inprocess", progress=False))
    course = benchmark.column("t.course")
    assert np.ptp(course) > math.radians(4.0)                      # the random target did alter
    assert benchmark.column("controller.decision_count")[-1] > 0   # and the G run was controlled
    own_paths = [_tracks(c)["own"] for c in candidates]
    assert not np.array_equal(own_paths[0], _tracks(benchmark)["own"])
    for alteration, candidate in zip(alterations, candidates):
        # the same random alterations at the same times, whatever the own ship does
        assert np.array_equal(_tracks(candidate)["t"], _tracks(benchmark)["t"])
        # every ship as in the equivalent scenario run plainly (with the tracker, which steers nothing)
        plain, _ = simulate(scenario_from_dict(oracle_scenario(run, alteration)),
                            RunOptions(engine="inprocess", progress=False))
        for name in ("own", "t"):
            assert np.array_equal(_tracks(candidate)[name], _tracks(plain)[name]), name


def test_colregs_target_reacts_to_the_own_ships_alteration():
    tracks = {}
    for behaviour in ("colregs", "keep-course"):
        systems = oracle_systems(_run(HEAD_ON, behaviour), (0.0, math.radians(60.0)))
        tracks[behaviour] = [_tracks(run_system(s, "inprocess", None, 20)) for s in systems]
    gap = {b: np.hypot(*(t[0]["t"] - t[1]["t"]).T) for b, t in tracks.items()}
    assert m_to_nm(gap["colregs"].max()) > 0.1                     # it gave way only when it had to
    assert gap["colregs"][0] == 0.0 and not gap["keep-course"].any()
    # it reacts to the own ship's true motion exactly as in the equivalent scenario run plainly
    plain, _ = simulate(scenario_from_dict(oracle_scenario(_run(HEAD_ON, "colregs"), 0.0)),
                        RunOptions(engine="inprocess", progress=False))
    assert plain.column("t_behaviour.decision_count")[-1] > 0
    for name in ("own", "t"):
        assert np.array_equal(tracks["colregs"][0][name], _tracks(plain)[name]), name


def test_an_approach_postponed_past_the_stop_time_still_counts():
    # crossing from port, the target 1.3 x faster on a course 75 deg to starboard: a 60-deg
    # alteration runs alongside it and meets it at about 0.5 nm some 60 min on, after the 50-min
    # run has stopped. Within the run the two stay over 1.2 nm apart; held, they do not.
    data = _situation(13.0, 16.9, 75.0, 1200.0, stop_s=3000.0)
    run = _run(data, "keep-course")
    alterations = (0.0, math.radians(60.0))
    recording = run_system(oracle_systems(run, alterations)[1], "inprocess", None, 20)
    within = np.hypot(recording.column("t.north") - recording.column("own.north"),
                      recording.column("t.east") - recording.column("own.east")).min()
    assert m_to_nm(within) > 1.2
    result = oracle_distance(run, oracle_strategies((60, 60, 60, 60)))
    assert result.alterations == alterations
    assert 0.3 < m_to_nm(result.min_distances[1]) < 0.7 and not result.keeps_clear(D_S)


def test_random_targets_get_an_oracle_per_seed():
    from navgame.orchestration.studies.benchmark import oracle_specs
    from navgame.orchestration.studies.encounters import reduced_set
    situation = reduced_set()[0]
    specs = oracle_specs([situation], BenchmarkConfig(seeds=(1, 2), behaviours=("keep-course", "random"),
                                                      oracle_behaviours=("keep-course", "random")))
    assert [(s.run_id, s.seed) for s in specs] == [
        (f"{situation.name}__oracle__keep-course", None),
        (f"{situation.name}__oracle__random__s1", 1), (f"{situation.name}__oracle__random__s2", 2)]
    seeds = [s.scenario["simulation"]["seed"] for s in specs]
    assert seeds[0] == seeds[1] != seeds[2]                      # the seed's own random draws
