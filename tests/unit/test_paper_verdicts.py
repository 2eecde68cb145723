"""The §4.1 verdicts on synthetic results whose answers are known: every rule on both sides of
its threshold, the verdict over seeds in all its outcomes, and the free-choice comparison."""
import pytest

from navgame.orchestration.reports.paper_verdicts import CLAIMS, SETS, choice_table, evaluate, verdict

N_STRATEGIES = {"A": 5, "B": 6, "C": 7, "D": 16, "E": 38}
G = ("G", "min-deviation", "navgame")


def _rows(ng, g, seed=1, choice="", ng_violations=None, g_violations=None, g_variant=G):
    """One seed's ten rows: final deviations per set for NG and G (dicts set -> nm)."""
    rows = []
    for algorithm, selection, rule, dev, viol in (("NG", "min-deviation", "navgame", ng, ng_violations),
                                                  (*g_variant, g, g_violations)):
        for s in SETS:
            v = (viol or {}).get(s, 0)
            rows.append({"run": f"{s}_{algorithm}_{seed}", "strategy_set": s, "n_strategies": N_STRATEGIES[s],
                         "algorithm": algorithm, "selection": selection, "rule": rule, "seed": seed,
                         "choice": choice, "complete": True, "final_deviation_nm": dev[s],
                         "min_distance_nm": 0.8 if v else 1.1, "ds_violations": v})
    return rows


def _sets(*values):
    return dict(zip(SETS, values))


# the article's picture: NG falls 3x; G +50 % with few, +250 % with many strategies (G then
# falls 9/7 = 1.29x, short of "approximately twice": the article's numbers are not all consistent)
ARTICLE_NG = _sets(6.0, 5.0, 4.0, 2.0, 2.0)
ARTICLE_G = _sets(9.0, 7.5, 6.0, 7.0, 7.0)
# the committed seed-1 picture of the literal reading: the gap shrinks, d hardly falls
SHRINKING_NG = _sets(5.56, 4.81, 4.78, 4.59, 4.59)
SHRINKING_G = _sets(7.63, 6.99, 6.73, 6.39, 4.95)


def _verdicts(rows, variant=G, choice=""):
    return {x["key"]: x for x in evaluate(rows, variant, choice)}


def test_article_picture_reproduces_each_claim_it_makes():
    v = _verdicts(_rows(ARTICLE_NG, ARTICLE_G))
    assert v["ng_falls"]["verdict"].startswith("reproduces")
    assert v["ng_fall_size"]["verdict"].startswith("reproduces")        # 3.0
    assert v["few_size"]["verdict"].startswith("reproduces")            # +50 % each
    assert v["many_size"]["verdict"].startswith("reproduces")           # +250 % each
    assert v["gap_grows"]["verdict"].startswith("reproduces")
    assert v["g_more"]["verdict"].startswith("reproduces")
    assert v["g_falls"]["verdict"].startswith("reproduces")             # 9/7 > 1
    assert v["g_fall_size"]["verdict"].startswith("does not")           # 1.29 < 1.33
    assert v["g_safe"]["verdict"].startswith("holds")
    assert v["g_not_less_safe"]["verdict"].startswith("holds")


def test_a_shrinking_gap_fails_the_trend_and_the_size_though_g_deviates_more():
    v = _verdicts(_rows(SHRINKING_NG, SHRINKING_G))
    assert v["g_more"]["verdict"].startswith("reproduces")            # G deviates more everywhere...
    assert v["gap_grows"]["verdict"].startswith("does not reproduce")   # ...but less so with many
    assert v["many_size"]["verdict"].startswith("does not reproduce")
    assert v["few_size"]["verdict"].startswith("reproduces")          # +37, +45, +41 %
    assert v["ng_fall_size"]["verdict"].startswith("does not reproduce")   # 1.21, not about 3


@pytest.mark.parametrize("key, inside, outside", [
    # size of NG's fall: 3x within a factor 1.5 -> 2 ... 4.5
    ("ng_fall_size", _sets(4.4, 4, 4, 4, 2.0), _sets(3.9, 3, 3, 3, 2.0)),
    ("ng_fall_size", _sets(8.9, 4, 4, 4, 2.0), _sets(9.1, 4, 4, 4, 2.0)),
    ("ng_falls", _sets(2.1, 2, 2, 2, 2.0), _sets(1.9, 2, 2, 2, 2.0)),
])
def test_ng_rules_on_both_sides(key, inside, outside):
    g = _sets(20, 20, 20, 20, 20)
    assert _verdicts(_rows(inside, g))[key]["verdict"].startswith("reproduces")
    assert _verdicts(_rows(outside, g))[key]["verdict"].startswith("does not reproduce")


@pytest.mark.parametrize("key, inside, outside", [
    # G's fall about 2x -> 1.33 ... 3 (NG 1 nm everywhere)
    ("g_fall_size", _sets(2.7, 2, 2, 2, 2.0), _sets(2.6, 2, 2, 2, 2.0)),
    ("g_fall_size", _sets(5.9, 2, 2, 2, 2.0), _sets(6.1, 2, 2, 2, 2.0)),
    ("g_falls", _sets(2.01, 2, 2, 2, 2.0), _sets(2.0, 2, 2, 2, 2.0)),
    # few strategies: every one of A-C inside 30-60 % (NG 1 nm)
    ("few_size", _sets(1.31, 1.45, 1.59, 4, 4), _sets(1.31, 1.45, 1.61, 4, 4)),
    ("few_size", _sets(1.31, 1.45, 1.59, 4, 4), _sets(1.29, 1.45, 1.59, 4, 4)),
    # many strategies: D and E inside 200-300 %
    ("many_size", _sets(1.5, 1.5, 1.5, 3.01, 3.99), _sets(1.5, 1.5, 1.5, 2.9, 3.99)),
    ("many_size", _sets(1.5, 1.5, 1.5, 3.01, 3.99), _sets(1.5, 1.5, 1.5, 3.01, 4.1)),
    # the gap grows: mean over D-E above mean over A-C
    ("gap_grows", _sets(1.5, 1.5, 1.5, 1.6, 1.5), _sets(1.5, 1.5, 1.5, 1.5, 1.5)),
    ("gap_grows", _sets(3.0, 1.2, 1.2, 1.9, 1.9), _sets(3.0, 1.2, 1.2, 1.75, 1.75)),
    # G deviates more in every set
    ("g_more", _sets(1.1, 1.1, 1.1, 1.1, 1.1), _sets(1.1, 1.1, 1.0, 1.1, 1.1)),
])
def test_g_rules_on_both_sides(key, inside, outside):
    ng = _sets(1, 1, 1, 1, 1)
    assert _verdicts(_rows(ng, inside))[key]["verdict"].startswith("reproduces")
    assert _verdicts(_rows(ng, outside))[key]["verdict"].startswith("does not reproduce")


def test_safety_rules_on_both_sides():
    safe = _verdicts(_rows(ARTICLE_NG, ARTICLE_G))
    assert safe["g_safe"]["verdict"] == "holds (1 of 1 seeds)"
    both = _verdicts(_rows(ARTICLE_NG, ARTICLE_G, ng_violations={"E": 1}, g_violations={"E": 2}))
    assert both["g_safe"]["verdict"].startswith("fails")
    assert both["g_not_less_safe"]["verdict"].startswith("holds")      # NG violates there too
    only_g = _verdicts(_rows(ARTICLE_NG, ARTICLE_G, ng_violations={"D": 1}, g_violations={"E": 1}))
    assert only_g["g_not_less_safe"]["verdict"].startswith("fails")
    assert "sets with only G < D_s: 1" in only_g["g_not_less_safe"]["measured"]


def test_verdict_over_seeds_all_outcomes():
    assert verdict([]) == "not measurable"
    assert verdict([True, True, True]) == "reproduces (3 of 3 seeds)"
    assert verdict([False, False]) == "does not reproduce (0 of 2 seeds)"
    assert verdict([True, False, True]) == "holds in 2 of 3 seeds"
    assert verdict([True], "safety") == "holds (1 of 1 seeds)"
    assert verdict([False], "safety") == "fails (0 of 1 seeds)"


def test_spread_over_seeds_and_incomplete_seeds():
    rows = _rows(ARTICLE_NG, ARTICLE_G, seed=1) + _rows(SHRINKING_NG, SHRINKING_G, seed=2)
    rows += _rows(ARTICLE_NG, ARTICLE_G, seed=3)
    rows[-1]["complete"] = False          # seed 3 lacks G set E: not testable, not counted
    v = _verdicts(rows)
    assert v["gap_grows"]["verdict"] == "holds in 1 of 2 seeds"
    assert v["gap_grows"]["seeds"] == 2
    assert "NG d(A)/d(E): 2.11 [1.21 to 3.00]" in v["ng_falls"]["measured"]
    assert all(x["verdict"] == "not measurable" for x in evaluate(rows[:9], G))   # no complete seed
    assert len(evaluate(rows, G)) == len(CLAIMS)


def test_choice_table_names_the_choices_that_change_a_verdict():
    base = _rows(ARTICLE_NG, ARTICLE_G)
    horizon = _rows(SHRINKING_NG, SHRINKING_G, choice="decision_horizon_min=20")
    margin = _rows(ARTICLE_NG, ARTICLE_G, choice="safe_distance_margin_nm=0")
    table = {row["claim"]: row for row in choice_table(base + horizon + margin, G,
                                                       ["decision_horizon_min=20", "safe_distance_margin_nm=0"])}
    gap = next(row for claim, row in table.items() if "gap grows" in claim)
    assert gap["changes_with"] == ["decision_horizon_min=20"]
    assert gap["base"]["verdict"].startswith("reproduces")
    assert gap["at"]["decision_horizon_min=20"]["verdict"].startswith("does not reproduce")
    safe = next(row for claim, row in table.items() if "passes every object" in claim)
    assert safe["changes_with"] == []


def test_other_g_variant_is_read_from_its_own_rows():
    article = ("G", "min-risk", "article")
    rows = _rows(ARTICLE_NG, ARTICLE_G, g_variant=article)
    assert _verdicts(rows, article)["many_size"]["verdict"].startswith("reproduces")
    assert _verdicts(rows, G)["many_size"]["verdict"] == "not measurable"
