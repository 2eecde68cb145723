"""The benchmark report with the Rules as a second controller dimension (issue 16):
G/NG and G-colregs/NG-colregs side by side, paired within each reading of the Rules."""
from navgame.orchestration.reports.benchmark import aggregate, findings, paired


def _run(algorithm, situation, violated, apparent=None):
    checks = {key: {"applicable": 0, "passed": 0} for key in
              ("starboard_when_give_way", "no_port_for_starboard_bow", "stood_on", "give_way_apparent")}
    if apparent is not None:
        checks["give_way_apparent"] = {"applicable": 1, "passed": int(apparent)}
    checks.update(encounters=[2], assessed=1, compliant=1)
    return {"situation": situation, "family": "crossing-give-way", "algorithm": algorithm,
            "behaviour": "keep-course", "seed": 1, "complete": True, "collision": False,
            "ds_violations": int(violated), "min_distance_nm": 0.8 if violated else 1.2,
            "final_deviation_nm": 1.0, "path_length_nm": 9.0, "time_lost_s": 60.0, "colregs": checks}


RECORDS = [_run("G", "a", True, False), _run("NG", "a", False, False),
           _run("G-colregs", "a", False, True), _run("NG-colregs", "a", True, True),
           _run("G", "b", False), _run("NG", "b", False),
           _run("G-colregs", "b", False, True), _run("NG-colregs", "b", False, False)]


def test_pairs_stay_within_one_reading_of_the_rules():
    article, rules = paired(RECORDS, "keep-course"), paired(RECORDS, "keep-course", ("G-colregs", "NG-colregs"))
    assert (article["pairs"], article["g_violation_only"], article["ng_violation_only"]) == (2, 1, 0)
    assert (rules["pairs"], rules["g_violation_only"], rules["ng_violation_only"]) == (2, 0, 1)


def test_findings_name_the_rules_and_come_out_both_ways():
    table = [aggregate(RECORDS, "keep-course", a) for a in ("G", "NG", "G-colregs", "NG-colregs")]
    article = findings(table, {"keep-course": paired(RECORDS, "keep-course")})
    rules = findings(table, {"keep-course": paired(RECORDS, "keep-course", ("G-colregs", "NG-colregs"))},
                     ("G-colregs", "NG-colregs"))
    assert article[0].startswith("**keep-course**: G is less safe")
    assert rules[0].startswith("**keep-course** (colregs rules): G is safer")


def test_the_readily_apparent_check_is_aggregated_where_it_applies():
    cell = aggregate(RECORDS, "keep-course", "NG-colregs")
    assert (cell["give_way_apparent_applicable"], cell["give_way_apparent_rate"]) == (2, 0.5)
    legacy = dict(RECORDS[0], colregs={k: v for k, v in RECORDS[0]["colregs"].items() if k != "give_way_apparent"})
    assert aggregate([legacy], "keep-course", "G")["give_way_apparent_applicable"] == 0   # older run files


def _assessment(encounter, stood_on=None):
    from navgame.models.colregs import Encounter
    from navgame.models.compliance import ColregAssessment
    return ColregAssessment(Encounter(encounter), 0.0, 0.0, None, None, stood_on, stood_on is not False)


def test_stand_on_as_the_sole_duty_is_counted_apart_from_runs_with_a_give_way_duty():
    """A stand-on failure in a run where the own ship also gives way to another ship counts in
    stood_on, not in stood_on_sole_duty; in a run without one it counts in both."""
    from navgame.orchestration.studies.benchmark import colregs_counts
    conflicted = colregs_counts([_assessment(3, False), _assessment(2)])      # stand on + give way
    assert conflicted["stood_on"] == {"applicable": 1, "passed": 0}
    assert conflicted["stood_on_sole_duty"] == {"applicable": 0, "passed": 0}
    alone = colregs_counts([_assessment(3, False), _assessment(5, True)])     # two stand-on duties
    assert alone["stood_on"] == alone["stood_on_sole_duty"] == {"applicable": 2, "passed": 1}
