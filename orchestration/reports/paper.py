"""Figures and ``REPRODUCTION.md`` of the paper experiment (article §4.1)."""
from __future__ import annotations

from pathlib import Path

from navgame.models.strategies import STRATEGY_SETS

from ..cosim.recording import load_recording
from ..files import atomic_write_text
from ..scenario.model import Scenario
from .figures import draw_trajectories, new_figure, save_figure, style_chart

__all__ = ["CLAIM_FEW", "CLAIM_G_FALL", "CLAIM_MANY", "CLAIM_NG_FALL", "SETS", "claims",
           "write_figures", "write_reproduction"]

SETS = tuple(STRATEGY_SETS)
FEW, MANY = ("A", "B", "C"), ("D", "E")
#: the article's §4.1 claims, as numbers
CLAIM_NG_FALL = 3.0       # "approximately three times" for NG
CLAIM_G_FALL = 2.0        # "approximately twice" for G
CLAIM_FEW = (30.0, 60.0)  # % more deviation of G than NG with few strategies
CLAIM_MANY = (200.0, 300.0)


def _find(rows, strategy_set, algorithm, selection="min-deviation", rule="navgame"):
    for row in rows:
        if (row["strategy_set"], row["algorithm"], row["selection"], row.get("rule", "navgame")) == \
                (strategy_set, algorithm, selection, rule):
            return row
    return None


def write_figures(out: Path, scenario: Scenario, rows: list[dict], runs_dir: Path) -> None:
    """One figure per strategy set (a: NG green, b: G red), and deviation vs number of strategies."""
    names = scenario.target_names()
    ds = scenario.control.safe_distance_nm
    for s in SETS:
        panels = [("NG", "min-deviation", "tab:green", "(a) non-game control NG"),
                  ("G", "min-deviation", "tab:red", "(b) game control G")]
        available = [p for p in panels if _find(rows, s, p[0], p[1])]
        if not available:
            continue
        fig, axes = new_figure(1, len(available), figsize=(6.5 * len(available), 7), squeeze=False)
        for ax, (alg, sel, colour, label) in zip(axes[0], available):
            row = _find(rows, s, alg, sel)
            rec = load_recording(runs_dir / row["run"])
            draw_trajectories(ax, rec, names, ds, colour=colour, label=f"own ship, {alg}")
            other = _find(rows, s, "G", "min-risk") if alg == "G" else None
            extra = ""
            if other is not None:
                draw_trajectories(ax, load_recording(runs_dir / other["run"]), names, ds,
                                  colour="tab:purple", label="own ship, G min-risk",
                                  show_targets=False, linestyle="--")
                extra = (f"\nG min-risk (dashed): {other['final_deviation_nm']:.2f} nm, "
                         f"{other['min_distance_nm']:.2f} nm")
            ax.set_title(f"set {s}: {label}\nfinal deviation {row['final_deviation_nm']:.2f} nm, "
                         f"min distance {row['min_distance_nm']:.2f} nm{extra}", fontsize=9)
            style_chart(ax, rec, names)
            ax.legend(fontsize=7, loc="lower right")
        save_figure(fig, out / f"figure_set_{s}.png")
    fig, ax = new_figure(figsize=(6, 4))
    for alg, sel, colour, style in (("NG", "min-deviation", "tab:green", "-o"),
                                    ("G", "min-deviation", "tab:red", "-s"),
                                    ("G", "min-risk", "tab:purple", "--^")):
        pts = [(r["n_strategies"], r["final_deviation_nm"]) for r in rows
               if r["algorithm"] == alg and r["selection"] == sel and r.get("rule", "navgame") == "navgame"]
        if pts:
            pts.sort()
            ax.plot(*zip(*pts), style, color=colour, label=f"{alg} ({sel})")
    ax.set_xlabel("number of strategies n = i + j")
    ax.set_ylabel("final deviation d (nm)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, out / "deviation_vs_strategies.png")


def _ratio(a, b):
    return None if a is None or b in (None, 0) else a / b


def _pct_more(g, ng):
    return None if g is None or ng in (None, 0) else 100.0 * (g - ng) / abs(ng)


def _fmt(x, spec=".2f"):
    return "n/a" if x is None else format(x, spec)


def claims(rows: list[dict], selection: str = "min-deviation", rule: str = "navgame") -> list[dict]:
    """Each §4.1 claim with the measured value and a verdict (G under decision rule ``rule``)."""
    dev = {(r["strategy_set"], r["algorithm"], r["selection"]): r["final_deviation_nm"] for r in rows
           if r["algorithm"] == "NG" or r.get("rule", "navgame") == rule}
    ng = {s: dev.get((s, "NG", "min-deviation")) for s in SETS}
    g = {s: dev.get((s, "G", selection)) for s in SETS}
    out = []
    ng_fall = _ratio(ng["A"], ng["E"])
    out.append({"claim": "deviation falls with more strategies, NG about 3x (A to E)",
                "measured": f"NG d(A)/d(E) = {_fmt(ng_fall)}",
                "verdict": _verdict_ratio(ng_fall, CLAIM_NG_FALL)})
    g_fall = _ratio(g["A"], g["E"])
    out.append({"claim": "deviation falls with more strategies, G about 2x (A to E)",
                "measured": f"G d(A)/d(E) = {_fmt(g_fall)}",
                "verdict": _verdict_ratio(g_fall, CLAIM_G_FALL)})
    few = [_pct_more(g[s], ng[s]) for s in FEW]
    out.append({"claim": "few strategies (A-C): G deviates 30-60 % more than NG",
                "measured": ", ".join(f"{s}: {_fmt(p, '+.0f')} %" for s, p in zip(FEW, few)),
                "verdict": _verdict_range(few, CLAIM_FEW)})
    many = [_pct_more(g[s], ng[s]) for s in MANY]
    out.append({"claim": "many strategies (D-E): G deviates 200-300 % more than NG",
                "measured": ", ".join(f"{s}: {_fmt(p, '+.0f')} %" for s, p in zip(MANY, many)),
                "verdict": _verdict_range(many, CLAIM_MANY)})
    return out


def _verdict_ratio(measured, claimed):
    if measured is None:
        return "not measurable"
    if claimed / 1.5 <= measured <= claimed * 1.5:
        return "reproduces"
    if measured > 1.0:
        return "direction reproduces, size does not"
    return "does not reproduce"


def _verdict_range(values, band):
    if any(v is None for v in values):
        return "not measurable"
    lo, hi = band
    inside = [lo <= v <= hi for v in values]
    if all(inside):
        return "reproduces"
    if all(v > 0 for v in values):
        return "direction reproduces (G deviates more), size does not"
    return "does not reproduce"


def write_reproduction(out: Path, scenario_path, scenario: Scenario, rows: list[dict],
                       wall: float, workers: int, control_overrides: dict | None = None) -> None:
    c = scenario.control
    overrides = ", ".join(f"{k} = {v}" for k, v in (control_overrides or {}).items())
    lines = ["# Reproduction of Lisowski 2023, §4.1 (generated by `navgame experiment paper`)", "",
             *([f"Control overrides: {overrides}.", ""] if overrides else []),
             f"Scenario `{Path(scenario_path).name}`: {scenario.title}. D_s = {c.safe_distance_nm} nm, "
             f"margin {c.safe_distance_margin_nm} nm, T_s = {c.safe_time_min} min, decision period {c.decision_period_s:g} s, decision horizon "
             f"{c.decision_horizon_min:g} min, weights c_d = {c.weights.distance}, c_t = {c.weights.time}, "
             f"c = {c.weights.range}, stop time {scenario.simulation.stop_time_s:g} s, seed "
             f"{scenario.simulation.seed}. {len(rows)} runs, {workers} worker processes, wall time "
             f"{wall:.1f} s.", "",
             "## Measured", "",
             "| set | n | algorithm | selection | rule | final deviation (nm) | min distance (nm) | D_s violations | back on course | targets clear | decisions | complete | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['strategy_set']} | {r['n_strategies']} | {r['algorithm']} | {r['selection']} | "
                     f"{r.get('rule', 'navgame')} | "
                     f"{_fmt(r['final_deviation_nm'], '.3f')} | {_fmt(r['min_distance_nm'], '.3f')} | "
                     f"{r['ds_violations']} | {r.get('back_on_course')} | {r.get('all_targets_clear')} | "
                     f"{r['decisions']} | {r['complete']} | {r['wall_time_s']:.1f} |")
    all_complete = all(r["complete"] for r in rows)
    violations = sum(r["ds_violations"] or 0 for r in rows)
    lines += ["", f"Every run complete: **{all_complete}**. Targets passed closer than D_s, over all "
              f"runs: **{violations}**.", "",
              "## The article's claims beside the measurement (G with `min-deviation`)", "",
              "| claim (§4.1) | measured | verdict |", "|---|---|---|"]
    lines += [f"| {x['claim']} | {x['measured']} | {x['verdict']} |" for x in claims(rows)]
    lines += ["", "### Same, G with `min-risk` (eq. 7 read literally)", "",
              "| claim (§4.1) | measured | verdict |", "|---|---|---|"]
    lines += [f"| {x['claim']} | {x['measured']} | {x['verdict']} |" for x in claims(rows, "min-risk")]
    for selection in ("min-deviation", "min-risk"):
        if any(r.get("rule") == "article" and r["selection"] == selection for r in rows):
            lines += ["", f"### Same, G with `{selection}` under the article's rule read literally "
                      "(`hedge = \"game\"`, `fallback = \"game\"`, `horizon_scope = \"pair\"`)", "",
                      "| claim (§4.1) | measured | verdict |", "|---|---|---|"]
            lines += [f"| {x['claim']} | {x['measured']} | {x['verdict']} |"
                      for x in claims(rows, selection, "article")]
    lines += ["", "Verdicts: a ratio 'reproduces' within a factor 1.5 of the article's value; a "
              "percentage range 'reproduces' when every measured set lies inside it.", "",
              "Figures: `figure_set_A.png` ... `figure_set_E.png` (NG green, G red, G min-risk dashed "
              "purple), `deviation_vs_strategies.png`.", ""]
    atomic_write_text(out / "REPRODUCTION.md", "\n".join(lines))
