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


def _checked(situation, seed, starboard_failed):
    checks = {"applicable": 1, "passed": 0 if starboard_failed else 1}
    run = _run(situation, "G-colregs", "keep-course", seed, False)
    run["colregs"] = {"starboard_when_give_way": checks, "no_port_for_starboard_bow": {"applicable": 0, "passed": 0}}
    return run


def test_a_port_turn_is_the_controllers_fault_only_where_a_no_port_strategy_keeps_d_s():
    from navgame.orchestration.reports.benchmark import compliance_oracle_table, no_port_keeps_clear
    needs_port = {"situation": "a", "behaviour": "keep-course", "seed": None, "action_space": "colregs",
                  "keeps_clear": True, "min_distance_by_alteration_nm": {"-60": 1.7, "30": 0.84, "0@50%": 0.9}}
    starboard_will_do = {"situation": "b", "behaviour": "keep-course", "seed": None, "action_space": "colregs",
                         "keeps_clear": True, "min_distance_by_alteration_nm": {"-60": 1.7, "40@75%": 1.2}}
    assert not no_port_keeps_clear(needs_port, 1.0) and no_port_keeps_clear(starboard_will_do, 1.0)
    runs = [_checked("a", 1, True), _checked("b", 1, True), _checked("b", 2, False)]
    rows = compliance_oracle_table(runs, [needs_port, starboard_will_do], ("keep-course",), ("G-colregs",))
    starboard = next(r for r in rows if r["check"] == "starboard_when_give_way")
    assert (starboard["runs_applicable"], starboard["runs_failed"]) == (3, 2)
    assert (starboard["failed_no_port_clear"], starboard["failed_no_port_not_clear"]) == (1, 1)
    assert starboard["controller_faults"] == ["b (seed 1)"]
    # the article's controllers (no -colregs space) get no rows
    assert compliance_oracle_table(runs, [needs_port], ("keep-course",), ("G",)) == []


def test_violations_where_no_manoeuvre_can_keep_d_s_are_counted_apart():
    from navgame.orchestration.reports.benchmark import passing_bound_table
    runs = [_run("a", "G", "keep-course", 1, True), _run("a", "G", "keep-course", 2, False),
            _run("b", "G", "keep-course", 1, True), _run("b", "G", "keep-course", 2, True),
            _run("c", "G", "keep-course", 1, True),       # starts inside D_s: left out
            _run("a", "G", "colregs", 1, True)]           # targets that react: not the bound's
    bounds = {"a": 1.4, "b": 0.93, "c": 2.0}
    (row,) = passing_bound_table(runs, bounds, 1.0, ["G"], clear_start={"a", "b"})
    assert (row["situations"], row["situations_unclearable"]) == (2, 1)
    assert (row["violations_clearable"], row["runs_clearable"]) == (1, 2)
    assert (row["violations_unclearable"], row["runs_unclearable"]) == (2, 2)
    assert row["unclearable"] == ["b (0.930 nm)"]
    # the same runs with b's bound above D_s: every violation is counted against the controller
    (row,) = passing_bound_table(runs, {**bounds, "b": 1.01}, 1.0, ["G"], clear_start={"a", "b"})
    assert (row["situations_unclearable"], row["violations_clearable"], row["runs_clearable"]) == (0, 3, 4)
