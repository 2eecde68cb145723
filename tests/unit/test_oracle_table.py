"""The benchmark report's oracle table (orchestration/reports/benchmark.py): which runs are the
controller's fault and which the action space's, with per-seed oracles for random targets."""
from __future__ import annotations

from navgame.orchestration.reports.benchmark import oracle_table


def _run(situation, algorithm, behaviour, seed, violated):
    return {"situation": situation, "algorithm": algorithm, "behaviour": behaviour, "seed": seed,
            "complete": True, "ds_violations": int(violated), "min_distance_nm": 0.5 if violated else 1.5}


def test_a_random_run_is_judged_by_the_oracle_of_its_own_seed():
    oracles = [
        {"situation": "a", "behaviour": "random", "seed": 1, "keeps_clear": True},
        {"situation": "a", "behaviour": "random", "seed": 2, "keeps_clear": False},
        {"situation": "a", "behaviour": "keep-course", "seed": None, "keeps_clear": True},
    ]
    runs = [_run("a", "G", "random", 1, True), _run("a", "G", "random", 2, True),
            _run("a", "G", "keep-course", 1, False), _run("a", "G", "keep-course", 2, True)]
    rows = {r["behaviour"]: r for r in oracle_table(runs, oracles, ("keep-course", "random"), ("G",))}
    random, keeping = rows["random"], rows["keep-course"]
    assert (random["situations"], random["oracle_keeps_clear"]) == (2, 1)
    assert (random["violations_oracle_clear"], random["runs_oracle_clear"]) == (1, 1)
    assert (random["violations_oracle_not_clear"], random["runs_oracle_not_clear"]) == (1, 1)
    assert random["controller_faults"] == ["a (seed 1)"]
    # a seedless oracle judges every seed's run
    assert (keeping["situations"], keeping["runs_oracle_clear"], keeping["violations_oracle_clear"]) == (1, 2, 1)
    assert keeping["controller_faults"] == ["a (seed 2)"]


def test_runs_without_an_oracle_are_left_out_and_a_start_inside_d_s_is_excluded():
    oracles = [{"situation": "a", "behaviour": "keep-course", "seed": None, "keeps_clear": False},
               {"situation": "b", "behaviour": "keep-course", "seed": None, "keeps_clear": True}]
    runs = [_run("a", "NG", "keep-course", 1, True), _run("b", "NG", "keep-course", 1, True),
            _run("c", "NG", "keep-course", 1, True)]
    (row,) = oracle_table(runs, oracles, ("keep-course",), ("NG",), clear_start={"a", "c"})
    assert (row["situations"], row["runs"], row["runs_oracle_clear"], row["violations_oracle_not_clear"]) == (1, 1, 0, 1)
