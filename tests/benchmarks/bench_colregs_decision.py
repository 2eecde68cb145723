"""Decision latency of G with ``rules = "colregs"`` and the full COLREG action space on Table 1.

Run: ``python tests/benchmarks/bench_colregs_decision.py [--decisions N] [--repeats R] [--baseline REV]``
(not collected by pytest; issue 16, item 5).

The situations are those of ``bench_decision.py`` (Table 1 open loop, a decision a minute).
The action space is ``strategy_set("colregs")``: 65 own strategies (-60 ... 60 deg in 10 deg
steps at 100/75/50/25/0 % speed) against 39 per target (-60 ... 60 deg at 100/50/0 %), so the
game of the 14 targets is 65 x 546. For each decision it times, in one run,

* ``decide``: the whole decision (risk matrix, the Rules' constraints and release check,
  acceptability, selection, the LP);
* the LP of the full 65 x 546 game three ways: navgame's ``solve_matrix_game`` (dominance
  reduction, then HiGHS through highspy), HiGHS through ``scipy.optimize.linprog`` on the same
  reduced LP (what navgame used before), and nashpy's ``linear_program`` on the full game;

checks that the three values agree, and prints medians and ratios. With ``--baseline REV`` it
instead times the whole decision of this code and of git revision REV's models alternately
(three rounds each, :func:`bench_decision._compare`) and prints the ratios: on this
shared machine only times taken in one run compare.
"""
from __future__ import annotations

import argparse
import statistics
import warnings

import nashpy
import numpy as np
from scipy.optimize import linprog

from bench_decision import OWN_SPEED, _compare, best_time, table1_situation
from navgame.models.game import (ControllerParameters, decide, dominated_columns,
                                 solve_matrix_game)
from navgame.models.risk import risk_matrix
from navgame.models.strategies import strategy_set


def linprog_value(matrix: np.ndarray) -> float:
    """The same LP through scipy's linprog (HiGHS, presolve off), on the reduced columns."""
    matrix = matrix[:, ~dominated_columns(matrix)]
    m, n = matrix.shape
    c = np.r_[np.zeros(m), 1.0]
    a_ub = np.hstack([matrix.T, -np.ones((n, 1))])
    a_eq = np.r_[np.ones(m), 0.0][None, :]
    res = linprog(c, A_ub=a_ub, b_ub=np.zeros(n), A_eq=a_eq, b_eq=[1.0],
                  bounds=[(0.0, None)] * m + [(None, None)], method="highs",
                  options={"presolve": False})
    return float(res.fun)


def nashpy_value(matrix: np.ndarray) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p, q = nashpy.Game(-matrix).linear_program()
    return float(p @ matrix @ q)


def colregs_parameters(strategies) -> ControllerParameters:
    """G with ``rules = "colregs"`` on Table 1 (the own ship's 12 kn as reference speed)."""
    return ControllerParameters(algorithm="G", strategies=strategies, rules="colregs",
                                reference_speed=OWN_SPEED, safe_distance_margin=92.6,
                                decision_horizon=1800.0)


def latency(decisions: int, repeats: int) -> float:
    """Median over the decisions of the best of ``repeats`` whole decisions (ms)."""
    params = colregs_parameters(strategy_set("colregs"))
    return 1e3 * statistics.median(best_time(lambda: decide(table1_situation(60.0 * n), params), repeats)[0]
                                   for n in range(decisions))


def compare(revision: str, decisions: int, repeats: int, rounds: int = 3) -> None:
    """The whole decision's median of this code against ``revision``'s, alternating."""
    _compare(revision, decisions, repeats, rounds, "decide, median", latency, "bench_colregs_decision",
             "Table 1, rules = colregs, action space 'colregs', G")


def run(decisions: int, repeats: int) -> dict:
    strategies = strategy_set("colregs")
    params = colregs_parameters(strategies)
    times = {key: [] for key in ("decide", "ours", "linprog", "nashpy")}
    worst = 0.0
    shape = None
    for n in range(decisions):
        sit = table1_situation(60.0 * n)
        times["decide"].append(best_time(lambda: decide(sit, params), repeats)[0])
        matrix = risk_matrix(sit, strategies, 0.0, params.safe_distance, params.safe_time,
                             reference_speed=OWN_SPEED)
        game = matrix.game_matrix()
        shape = game.shape
        t, ours = best_time(lambda: solve_matrix_game(game), repeats)
        times["ours"].append(t)
        t, via_linprog = best_time(lambda: linprog_value(game), repeats)
        times["linprog"].append(t)
        t, via_nashpy = best_time(lambda: nashpy_value(game), max(1, repeats // 3))
        times["nashpy"].append(t)
        worst = max(worst, abs(ours.value - via_linprog), abs(ours.value - via_nashpy))
    return {"median_ms": {k: 1e3 * statistics.median(v) for k, v in times.items()},
            "worst_value_difference": worst, "decisions": decisions, "game": shape}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--decisions", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--baseline", default=None, metavar="REV",
                        help="compare the whole decision's time with git revision REV's (alternating runs)")
    args = parser.parse_args()
    if args.baseline:
        compare(args.baseline, args.decisions, args.repeats)
        return
    r = run(args.decisions, args.repeats)
    ms = r["median_ms"]
    print(f"Table 1, rules = colregs, action space 'colregs', G: {r['decisions']} decisions, "
          f"full game {r['game'][0]} x {r['game'][1]}")
    print(f"  decide (whole decision), median      {ms['decide']:8.3f} ms")
    print(f"  LP of the full game: navgame (highspy) {ms['ours']:8.3f} ms, scipy linprog "
          f"{ms['linprog']:8.3f} ms ({ms['linprog'] / ms['ours']:.1f} x), nashpy "
          f"{ms['nashpy']:8.3f} ms ({ms['nashpy'] / ms['ours']:.1f} x)")
    print(f"  nashpy on the full game / our whole decision  {ms['nashpy'] / ms['decide']:.1f} x")
    print(f"  largest |value difference| over the decisions  {r['worst_value_difference']:.2e}")


if __name__ == "__main__":
    main()
