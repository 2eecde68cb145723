"""Decision latency of game control G on the article's Table 1 with strategy set E, vs nashpy.

Run: ``python tests/benchmarks/bench_decision.py [--decisions N] [--repeats R] [--baseline REV]``
(not collected by pytest: pytest's testpaths exclude tests/benchmarks).

The games are the decisions of an open-loop run of Table 1 (Lisowski 2023): own ship 12 kn on
000 from the origin, the 14 targets on their courses, one decision every 60 s. For each decision
the script times, in one run,

* ``decide``: the whole decision (risk matrix 13 x 14 x 25, acceptability, selection, the LP),
  and its parts: building R (``risk_matrix``) and the solver (``solve_matrix_game``),
* nashpy solving the same game (``nashpy.Game(-R).linear_program()``, the only nashpy method
  that finishes on 13 x 350 games: support and vertex enumeration are exponential, and
  Lemke-Howson does not terminate on these degenerate games),

checks that the game values agree, and prints the ratios. Each timing is the minimum over
``--repeats`` runs of the same decision, summed over the decisions.
"""
from __future__ import annotations

import argparse
import math
import time
import warnings

import nashpy
import numpy as np

from navgame.models.game import ControllerParameters, GameController, choose, decide, solve_matrix_game
from navgame.models.kinematics import velocity
from navgame.models.risk import TrackedSituation, risk_matrix
from navgame.models.strategies import strategy_set
from navgame.models.units import knots_to_mps, nm_to_m

# Table 1: speed (kn), course (deg), distance (nm), bearing (deg) of targets 1..14
TABLE_1 = ((9, 206, 11.8, 15), (18, 256, 6.0, 37), (12, 180, 7.8, 330), (0, 0, 4.1, 14),
           (6, 33, 6.1, 359), (0, 0, 4.9, 270), (8, 359, 5.0, 85), (18, 334, 8.3, 55),
           (15, 0, 6.4, 72), (13, 3, 6.7, 350), (0, 0, 7.5, 29), (12, 0, 8.3, 34),
           (6, 0, 9.7, 330), (5, 2, 8.7, 6))
OWN_SPEED = knots_to_mps(12.0)


def table1_situation(t: float) -> TrackedSituation:
    """Table 1 after ``t`` seconds with every ship keeping its initial course and speed."""
    a = np.array(TABLE_1, dtype=float)
    speed, course = knots_to_mps(a[:, 0]), np.radians(a[:, 1])
    vn, ve = velocity(speed, course)
    north = nm_to_m(a[:, 2]) * np.cos(np.radians(a[:, 3])) + vn * t
    east = nm_to_m(a[:, 2]) * np.sin(np.radians(a[:, 3])) + ve * t
    return TrackedSituation(OWN_SPEED * t, 0.0, OWN_SPEED, 0.0, north, east, speed, course)


def best_time(func, repeats: int) -> tuple[float, object]:
    """Minimum wall time (s) of ``func()`` over ``repeats`` calls, and its last result."""
    best, result = math.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = func()
        best = min(best, time.perf_counter() - start)
    return best, result


def nashpy_value(matrix: np.ndarray) -> float:
    """Value of the game ``matrix`` (row minimises) from nashpy's equilibrium."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p, q = nashpy.Game(-matrix).linear_program()
    return float(p @ matrix @ q)


def run(decisions: int, repeats: int) -> dict[str, float]:
    params = ControllerParameters(algorithm="G", strategies=strategy_set("E"))
    totals = dict.fromkeys(("decide", "build", "choose", "solve", "solve_full", "nashpy",
                            "nashpy_full"), 0.0)
    worst_diff, worst_full_diff, levels = 0.0, 0.0, []
    for n in range(decisions):
        sit = table1_situation(60.0 * n)
        t, decision = best_time(lambda: decide(sit, params), repeats)
        totals["decide"] += t
        t, matrix = best_time(lambda: risk_matrix(sit, params.strategies, 0.0,
                                                  params.safe_distance, params.safe_time),
                              repeats)
        totals["build"] += t
        totals["choose"] += best_time(lambda: choose(matrix, params), repeats)[0]
        game = matrix.game_matrix()[decision.candidates]          # the game the decision solved
        full = matrix.game_matrix()                               # all 13 rows x 350 columns
        totals["solve"] += best_time(lambda: solve_matrix_game(game), repeats)[0]
        t, full_solution = best_time(lambda: solve_matrix_game(full, reduce=False), repeats)
        totals["solve_full"] += t
        t, value = best_time(lambda: nashpy_value(game), repeats)
        totals["nashpy"] += t
        worst_diff = max(worst_diff, abs(value - decision.game_value))
        t, value_full = best_time(lambda: nashpy_value(full), repeats)
        totals["nashpy_full"] += t
        worst_full_diff = max(worst_full_diff, abs(value_full - full_solution.value))
        levels.append(decision.fallback_level)
    totals.update(worst_diff=worst_diff, worst_full_diff=worst_full_diff,
                  decisions=decisions, shape=matrix.shape,
                  levels={lv: levels.count(lv) for lv in sorted(set(levels))})
    return totals


def report(r: dict) -> None:
    n = r["decisions"]
    ms = {k: 1e3 * r[k] / n for k in ("decide", "build", "choose", "solve", "solve_full",
                                      "nashpy", "nashpy_full")}
    print(f"Table 1, set E, game control G: {n} decisions, risk matrix {r['shape']} "
          f"(I x K x J), fallback levels {r['levels']}")
    print(f"  decide (whole decision)        {ms['decide']:8.3f} ms/decision")
    print(f"    build R (risk_matrix)        {ms['build']:8.3f} ms  "
          f"({100 * ms['build'] / ms['decide']:.0f} % of the decision)")
    print(f"    choose (acceptability + LP)  {ms['choose']:8.3f} ms")
    print(f"      of which solve_matrix_game {ms['solve']:8.3f} ms  "
          f"({100 * ms['solve'] / ms['decide']:.0f} % of the decision)")
    print(f"  nashpy linear_program, same game        {ms['nashpy']:8.3f} ms/decision")
    print(f"  max |value(ours) - value(nashpy)|       {r['worst_diff']:.2e}")
    print(f"  ratio nashpy / our whole decision       {ms['nashpy'] / ms['decide']:6.2f} x")
    print(f"  full 13 x 350 game, no reduction: ours {ms['solve_full']:.3f} ms, "
          f"nashpy {ms['nashpy_full']:.3f} ms, ratio {ms['nashpy_full'] / ms['solve_full']:.2f} x, "
          f"max |value diff| {r['worst_full_diff']:.2e}")
    print(f"  ratio nashpy (full game) / our whole decision "
          f"{ms['nashpy_full'] / ms['decide']:6.2f} x")


def latency(decisions: int, repeats: int) -> float:
    """Milliseconds per whole G decision (``decide``), summed best times over the decisions."""
    params = ControllerParameters(algorithm="G", strategies=strategy_set("E"))
    total = 0.0
    for n in range(decisions):
        sit = table1_situation(60.0 * n)
        total += best_time(lambda: decide(sit, params), repeats)[0]
    return 1e3 * total / decisions


def controller_latency(decisions: int, repeats: int) -> float:
    """Milliseconds per decision of a :class:`GameController` (``decide`` plus what it
    remembers between decisions: the closing manoeuvres it watches for) fed the open-loop
    Table 1 decisions in order; the best of ``repeats`` fresh controllers."""
    params = ControllerParameters(algorithm="G", strategies=strategy_set("E"))
    situations = [table1_situation(60.0 * n) for n in range(decisions)]
    best = math.inf
    for _ in range(repeats):
        controller, total = GameController(params), 0.0
        for n, sit in enumerate(situations):
            start = time.perf_counter()
            controller.update(60.0 * n, sit)
            total += time.perf_counter() - start
        best = min(best, total)
    return 1e3 * best / decisions


def baseline_latency(revision: str, decisions: int, repeats: int,
                     function: str = "latency", module: str = "bench_decision") -> float:
    """:func:`latency` (or ``function`` of the benchmark ``module`` beside this one) of git
    ``revision``'s models, in a subprocess on a temporary worktree."""
    import os
    import subprocess
    import sys
    import tempfile
    from pathlib import Path
    here = Path(__file__).resolve().parent
    root = Path(subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=here, check=True,
                               capture_output=True, text=True).stdout.strip())
    with tempfile.TemporaryDirectory(prefix="navgame_decision_baseline_") as tmp:
        tree, package = Path(tmp) / "tree", Path(tmp) / "path" / "navgame"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), revision], cwd=root, check=True)
        try:
            package.mkdir(parents=True)
            (package / "models").symlink_to(tree / "models", target_is_directory=True)
            code = (f"import sys; sys.path.insert(0, {str(here)!r}); import {module};"
                    f"print({module}.{function}({decisions}, {repeats}))")
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                 env={**os.environ, "PYTHONPATH": str(package.parent)}, cwd=tmp)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=root)
    return float(out.stdout.strip().splitlines()[-1])


def compare(revision: str, decisions: int, repeats: int, rounds: int = 3) -> None:
    """Decision latency of this code against ``revision``'s, alternating ``rounds`` times:
    ``decide`` alone, then the whole :class:`GameController` decision."""
    for label, function in (("decide", latency), ("GameController.update", controller_latency)):
        _compare(revision, decisions, repeats, rounds, label, function)


def _compare(revision, decisions, repeats, rounds, label, function, module: str = "bench_decision",
             situations: str = "Table 1 set E, G") -> None:
    """``function`` (of the benchmark ``module``) of this code against ``revision``'s,
    alternating ``rounds`` times, printed with ``label`` and ``situations``."""
    now, before = [], []
    for _ in range(rounds):
        now.append(function(decisions, repeats))
        before.append(baseline_latency(revision, decisions, repeats, function.__name__, module))
    ratios = [a / b for a, b in zip(now, before)]
    print(f"decision latency ({label}), {situations}, {decisions} decisions: this code "
          f"{min(now):.3f} ms (runs {', '.join(f'{x:.3f}' for x in now)}), {revision} "
          f"{min(before):.3f} ms (runs {', '.join(f'{x:.3f}' for x in before)}); "
          f"ratio of the minima {min(now) / min(before):.3f}, per round "
          f"{', '.join(f'{r:.3f}' for r in ratios)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--decisions", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--baseline", default=None, metavar="REV",
                        help="compare the decision latency with git revision REV's (alternating runs)")
    args = parser.parse_args()
    if args.baseline:
        compare(args.baseline, args.decisions, args.repeats)
        return
    report(run(args.decisions, args.repeats))


if __name__ == "__main__":
    main()
