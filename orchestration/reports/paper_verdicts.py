"""Verdicts of the article's §4.1 claims, tested per seed and given over the seed spread.

Lisowski 2023, §4.1 (the conclusions after Figures 4-8):

* "the greater the number of admissible strategies ..., the smaller was the deviation d of the
  safe trajectory; for the non-game algorithm NG approximately three times, and for the game
  algorithm G approximately twice";
* "for a small number of acceptable strategies, the deviation of the safe path is 30-60 % greater
  for the G algorithm than for the NG algorithm";
* "for more acceptable strategies, the safe path deviation becomes 200-300 % greater for the G
  algorithm than for the NG algorithm".

Each is split into what it says and tested as it says it, on the five strategy sets of one seed
(one realisation of the ARPA noise): a **trend** on the trend (d falls from set A to set E; the
G-NG gap grows from few strategies, A-C, to many, D-E), a **size** on the size (a ratio
"approximately k times" within a factor :data:`RATIO_TOLERANCE` of k; a percentage inside the
article's range, for every set it names), a **direction** on the sign (G deviates more than NG in
every set, the article's explanation). The safe-trajectory premise is tested as **safety** (G passes
every object at D_s or more; G is never below D_s where NG, on the same set and seed, is not).

The verdict over the seeds (:func:`verdict`): a claim *reproduces* when it holds in every seed
whose ten runs (NG and G, five sets) are complete, *does not reproduce* when it holds in none, and
otherwise *holds in k of N seeds*; *not measurable* without a complete seed. Each rule can come
out every way (``tests/unit/test_paper_verdicts.py`` feeds it synthetic results on both sides).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from navgame.models.strategies import STRATEGY_SETS

__all__ = ["CLAIMS", "CLAIM_FEW", "CLAIM_G_FALL", "CLAIM_MANY", "CLAIM_NG_FALL", "FEW", "MANY",
           "RATIO_TOLERANCE", "SETS", "Claim", "choice_table", "evaluate", "verdict"]

SETS = tuple(STRATEGY_SETS)
FEW, MANY = ("A", "B", "C"), ("D", "E")
CLAIM_NG_FALL = 3.0        # "approximately three times" for NG
CLAIM_G_FALL = 2.0         # "approximately twice" for G
CLAIM_FEW = (30.0, 60.0)   # % more deviation of G than NG with few strategies
CLAIM_MANY = (200.0, 300.0)
#: "approximately k times" is read as k / 1.5 ... 1.5 k
RATIO_TOLERANCE = 1.5


def _dev(row) -> float:
    return abs(row["final_deviation_nm"])


def _fall(runs) -> float:
    """d(A) / d(E): how many times the final deviation falls from the coarsest to the finest set."""
    return _dev(runs["A"]) / _dev(runs["E"]) if _dev(runs["E"]) > 0 else math.inf


def _gap(g, ng, s) -> float:
    """How much more G deviates than NG in set ``s``, % of NG's deviation."""
    return 100.0 * (_dev(g[s]) - _dev(ng[s])) / _dev(ng[s]) if _dev(ng[s]) > 0 else math.inf


def _in_ratio_band(value, claimed) -> bool:
    return claimed / RATIO_TOLERANCE <= value <= claimed * RATIO_TOLERANCE


def _violates(row) -> bool:
    return (row.get("ds_violations") or 0) > 0


@dataclass(frozen=True)
class Claim:
    """One testable statement: ``test(ng, g)`` on one seed's runs (strategy set -> result row)
    gives the measured values (label -> number) and whether the statement holds for that seed."""

    key: str
    text: str
    kind: str  # "trend", "size", "direction" or "safety"
    test: Callable[[dict, dict], tuple[dict, bool]]
    unit: str = ""


def _fall_test(algorithm: str, claimed: float | None = None):
    """The test of "d falls with more strategies" for ``algorithm``: the trend (``claimed``
    None: d(A)/d(E) > 1) or the size (d(A)/d(E) within the tolerance band of ``claimed``)."""
    def test(ng, g):
        r = _fall(ng if algorithm == "NG" else g)
        return {f"{algorithm} d(A)/d(E)": r}, (r > 1.0) if claimed is None else _in_ratio_band(r, claimed)
    return test


def _few_size(ng, g):
    gaps = {s: _gap(g, ng, s) for s in FEW}
    return gaps, all(CLAIM_FEW[0] <= v <= CLAIM_FEW[1] for v in gaps.values())


def _many_size(ng, g):
    gaps = {s: _gap(g, ng, s) for s in MANY}
    return gaps, all(CLAIM_MANY[0] <= v <= CLAIM_MANY[1] for v in gaps.values())


def _gap_grows(ng, g):
    few = float(np.mean([_gap(g, ng, s) for s in FEW]))
    many = float(np.mean([_gap(g, ng, s) for s in MANY]))
    return {"gap A-C": few, "gap D-E": many}, many > few


def _g_more(ng, g):
    more = sum(_dev(g[s]) > _dev(ng[s]) for s in SETS)
    return {"sets with G > NG": more}, more == len(SETS)


def _g_safe(ng, g):
    runs = sum(_violates(g[s]) for s in SETS)
    return {"G runs < D_s": runs, "G smallest distance": min(g[s]["min_distance_nm"] for s in SETS)}, runs == 0


def _g_not_less_safe(ng, g):
    worse = sum(_violates(g[s]) and not _violates(ng[s]) for s in SETS)
    return {"sets with only G < D_s": worse}, worse == 0


#: The claims, in the order of the report.
CLAIMS = (
    Claim("ng_falls", "NG: the deviation d falls with more strategies (d(E) < d(A))", "trend", _fall_test("NG")),
    Claim("ng_fall_size", "NG: d falls approximately three times, A to E (d(A)/d(E) in 2-4.5)", "size",
          _fall_test("NG", CLAIM_NG_FALL)),
    Claim("g_falls", "G: the deviation d falls with more strategies (d(E) < d(A))", "trend", _fall_test("G")),
    Claim("g_fall_size", "G: d falls approximately twice, A to E (d(A)/d(E) in 1.33-3)", "size",
          _fall_test("G", CLAIM_G_FALL)),
    Claim("few_size", "few strategies (A-C): G deviates 30-60 % more than NG, in each set", "size",
          _few_size, " %"),
    Claim("many_size", "many strategies (D-E): G deviates 200-300 % more than NG, in each set", "size",
          _many_size, " %"),
    Claim("gap_grows", "the G-NG gap grows with the number of strategies (mean gap D-E > A-C)", "trend",
          _gap_grows, " %"),
    Claim("g_more", "G deviates more than NG in every set", "direction", _g_more),
    Claim("g_safe", "G passes every object at D_s or more, in every set", "safety", _g_safe),
    Claim("g_not_less_safe", "G is never below D_s where NG (same set and seed) is not", "safety",
          _g_not_less_safe),
)


def verdict(holds: list[bool], kind: str = "trend") -> str:
    """The verdict over the seeds on which the claim could be tested (module docstring)."""
    if not holds:
        return "not measurable"
    k, n = sum(holds), len(holds)
    yes, no = ("holds", "fails") if kind == "safety" else ("reproduces", "does not reproduce")
    if k == n:
        return f"{yes} ({n} of {n} seeds)"
    if k == 0:
        return f"{no} (0 of {n} seeds)"
    return f"holds in {k} of {n} seeds"


def _runs_by_seed(rows, variant, choice) -> dict[int, dict[str, dict]]:
    """seed -> strategy set -> the complete result row of ``variant`` under ``choice``."""
    by_seed: dict[int, dict[str, dict]] = {}
    for r in rows:
        if (r["algorithm"], r["selection"], r.get("rule", "navgame")) != tuple(variant) or \
                r.get("choice", "") != choice or not r.get("complete") or r.get("final_deviation_nm") is None:
            continue
        by_seed.setdefault(int(r.get("seed", 0)), {})[r["strategy_set"]] = r
    return by_seed


def _spread(values: list[float], unit: str) -> str:
    """``median [min-max]`` over the seeds (the value alone for one seed)."""
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return "n/a"
    spec = "+.0f" if unit == " %" else (".0f" if all(float(v).is_integer() for v in finite) else ".2f")
    med = float(np.median(finite))
    if len(finite) == 1:
        return f"{med:{spec}}{unit}"
    return f"{med:{spec}} [{min(finite):{spec}} to {max(finite):{spec}}]{unit}"


def evaluate(rows: list[dict], g_variant=("G", "min-deviation", "navgame"), choice: str = "",
             ng_variant=("NG", "min-deviation", "navgame")) -> list[dict]:
    """Every claim for ``g_variant`` against ``ng_variant`` under ``choice`` (``""``: the
    scenario's own settings): the measured values over the seeds, in how many seeds the claim
    holds, and the verdict."""
    ng_runs, g_runs = _runs_by_seed(rows, ng_variant, choice), _runs_by_seed(rows, g_variant, choice)
    seeds = sorted(s for s in set(ng_runs) & set(g_runs)
                   if set(SETS) <= set(ng_runs[s]) and set(SETS) <= set(g_runs[s]))
    out = []
    for claim in CLAIMS:
        values: dict[str, list[float]] = {}
        holds = []
        for seed in seeds:
            measured, ok = claim.test(ng_runs[seed], g_runs[seed])
            holds.append(bool(ok))
            for label, value in measured.items():
                values.setdefault(label, []).append(float(value))
        measured_text = ", ".join(f"{label}: {_spread(v, claim.unit)}" for label, v in values.items())
        out.append({"key": claim.key, "claim": claim.text, "kind": claim.kind,
                    "measured": measured_text or "n/a", "holds_in": sum(holds), "seeds": len(holds),
                    "verdict": verdict(holds, claim.kind)})
    return out


def choice_table(rows: list[dict], g_variant, choices: list[str]) -> list[dict]:
    """Per claim, the verdict for ``g_variant`` at the scenario's settings and at each of
    ``choices``, and the choices under which the verdict differs from the scenario's."""
    base = evaluate(rows, g_variant)
    other = {c: evaluate(rows, g_variant, c) for c in choices}
    table = []
    for k, claim in enumerate(base):
        at = {c: other[c][k] for c in choices}
        table.append({"claim": claim["claim"], "kind": claim["kind"], "base": claim, "at": at,
                      "changes_with": [c for c in choices if at[c]["verdict"] != claim["verdict"]]})
    return table
