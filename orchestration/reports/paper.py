"""Figures and ``REPRODUCTION.md`` of the paper experiment (article §4.1), over seeds.

The spread (smallest / median / largest over the seeds) of final deviation and smallest distance,
and the D_s violations, per strategy set, variant and free choice; the verdicts of
:mod:`.paper_verdicts` for every G variant, and how they change with the free choices. Figures:
per set the median run (by final deviation) drawn in full, the other seeds' own tracks faint.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..cosim.recording import load_recording
from ..files import atomic_write_text
from ..scenario.model import Scenario
from .figures import draw_trajectories, new_figure, save_figure, style_chart
from .paper_verdicts import SETS, choice_table, evaluate
from .seeds import spread_table

__all__ = ["ARTICLE_READING", "NAVGAME_DEFAULT", "median_run", "write_figures", "write_reproduction"]

#: The two readings set side by side: the article's (§3, before eq. 7: the own ship "determines its
#: area of acceptable strategies and from there selects the strategy i minimizing the risk of
#: collision": min-risk among the acceptable strategies, with the article's rule read literally
#: when there are none) and navgame's default G.
ARTICLE_READING = ("G", "min-risk", "article")
NAVGAME_DEFAULT = ("G", "min-deviation", "navgame")
_VARIANT_NAMES = {ARTICLE_READING: "the article's reading (G, min-risk, article's rule)",
                  NAVGAME_DEFAULT: "navgame's default G (min-deviation, navgame's rule)",
                  ("G", "min-risk", "navgame"): "G, min-risk, navgame's rule",
                  ("G", "min-deviation", "article"): "G, min-deviation, article's rule"}


def _variant(row) -> tuple[str, str, str]:
    return row["algorithm"], row["selection"], row.get("rule", "navgame")


def _cell(rows, strategy_set, variant, choice="") -> list[dict]:
    return [r for r in rows if r["strategy_set"] == strategy_set and _variant(r) == tuple(variant)
            and r.get("choice", "") == choice and r.get("complete")
            and r.get("final_deviation_nm") is not None]


def median_run(runs: list[dict]) -> dict | None:
    """The run whose final deviation is the median of ``runs`` (the lower one of an even count)."""
    if not runs:
        return None
    ordered = sorted(runs, key=lambda r: (abs(r["final_deviation_nm"]), r.get("seed", 0)))
    return ordered[(len(ordered) - 1) // 2]


def _spread_text(values, digits=2) -> str:
    if not values:
        return "n/a"
    return (f"{min(values):.{digits}f} / {float(np.median(values)):.{digits}f} / "
            f"{max(values):.{digits}f}")


def _draw_panel(ax, runs, runs_dir, names, ds, colour, label, linestyle="-", show_targets=True):
    """The median run in full, the other runs' own tracks faint; the median run's recording."""
    middle = median_run(runs)
    for r in runs:
        if r is not middle:
            draw_trajectories(ax, load_recording(runs_dir / r["run"]), names, ds, colour=colour,
                              label=None, show_targets=False, linestyle=linestyle, linewidth=0.7,
                              alpha=0.3)
    rec = load_recording(runs_dir / middle["run"])
    draw_trajectories(ax, rec, names, ds, colour=colour, show_targets=show_targets,
                      linestyle=linestyle, label=f"{label}, median run (seed {middle.get('seed')})")
    return rec


def write_figures(out: Path, scenario: Scenario, rows: list[dict], runs_dir: Path) -> None:
    """One figure per strategy set (a: NG green, b: navgame's G red, the article's reading dashed
    purple), each the median run with the other seeds faint; and the final deviation against the
    number of strategies, median with the smallest-to-largest range over the seeds."""
    names = scenario.target_names()
    ds = scenario.control.safe_distance_nm
    panels = [(("NG", "min-deviation", "navgame"), "tab:green", "(a) non-game control NG"),
              (NAVGAME_DEFAULT, "tab:red", "(b) game control G")]
    for s in SETS:
        available = [p for p in panels if _cell(rows, s, p[0])]
        if not available:
            continue
        fig, axes = new_figure(1, len(available), figsize=(6.5 * len(available), 7), squeeze=False)
        for ax, (variant, colour, label) in zip(axes[0], available):
            runs = _cell(rows, s, variant)
            rec = _draw_panel(ax, runs, runs_dir, names, ds, colour, f"own ship, {variant[0]}")
            title = (f"set {s}: {label}, {len(runs)} seed(s)\nfinal deviation min / median / max "
                     f"{_spread_text([abs(r['final_deviation_nm']) for r in runs])} nm, smallest distance "
                     f"{min(r['min_distance_nm'] for r in runs):.2f} nm")
            article = _cell(rows, s, ARTICLE_READING) if variant[0] == "G" else []
            if article:
                _draw_panel(ax, article, runs_dir, names, ds, "tab:purple", "article's reading",
                            linestyle="--", show_targets=False)
                title += (f"\narticle's reading (dashed): final deviation "
                          f"{_spread_text([abs(r['final_deviation_nm']) for r in article])} nm")
            ax.set_title(title, fontsize=8)
            style_chart(ax, rec, names)
            ax.legend(fontsize=7, loc="lower right")
        save_figure(fig, out / f"figure_set_{s}.png")
    fig, ax = new_figure(figsize=(6, 4))
    for variant, colour, style in ((("NG", "min-deviation", "navgame"), "tab:green", "-o"),
                                   (NAVGAME_DEFAULT, "tab:red", "-s"),
                                   (ARTICLE_READING, "tab:purple", "--^")):
        pts = []
        for s in SETS:
            devs = [abs(r["final_deviation_nm"]) for r in _cell(rows, s, variant)]
            if devs:
                n = _cell(rows, s, variant)[0]["n_strategies"]
                pts.append((n, float(np.median(devs)), min(devs), max(devs)))
        if pts:
            n, med, lo, hi = map(np.array, zip(*sorted(pts)))
            ax.errorbar(n, med, yerr=[med - lo, hi - med], fmt=style, color=colour, capsize=3,
                        label=" ".join(variant))
    ax.set_xlabel("number of strategies n = i + j")
    ax.set_ylabel("final deviation d (nm): median, min-max over seeds")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, out / "deviation_vs_strategies.png")


def _num(x, digits=3) -> str:
    return "n/a" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{digits}f}"


def _spread_lines(rows) -> list[str]:
    lines = ["| set | algorithm | selection | rule | choice | complete | runs < D_s | targets < D_s | "
             "min distance: min / median / max (nm) | worst seed | final deviation: min / median / max (nm) | back on course |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in spread_table(rows):
        cell = [r for r in rows if (r["strategy_set"], *_variant(r), r.get("choice", "")) ==
                (c["strategy_set"], c["algorithm"], c["selection"], c["rule"], c["choice"])]
        back = sum(bool(r.get("back_on_course")) for r in cell)
        lines.append(f"| {c['strategy_set']} | {c['algorithm']} | {c['selection']} | {c['rule']} | "
                     f"{c['choice'] or 'scenario'} | {c['complete']}/{c['runs']} | {c['runs_violating']} | "
                     f"{c['targets_violated']} | {_num(c['min_distance_min_nm'])} / "
                     f"{_num(c['min_distance_median_nm'])} / {_num(c['min_distance_max_nm'])} | "
                     f"{c['worst_seed']} | {_num(c['final_deviation_min_nm'], 2)} / "
                     f"{_num(c['final_deviation_median_nm'], 2)} / {_num(c['final_deviation_max_nm'], 2)} | "
                     f"{back}/{len(cell)} |")
    return lines


def _choice_text(choice: str) -> str:
    key, _, value = choice.partition("=")
    return {"decision_horizon_min": f"horizon {value} min",
            "safe_distance_margin_nm": f"margin {value} nm"}.get(key, choice)


def write_reproduction(out: Path, scenario_path, scenario: Scenario, rows: list[dict],
                       wall: float, workers: int, control_overrides: dict | None = None) -> None:
    """``REPRODUCTION.md``: set-up, the spread per set and variant, the verdicts over the seeds
    for every G variant, and the verdicts of the two readings against the free choices."""
    c = scenario.control
    overrides = ", ".join(f"{k} = {v}" for k, v in (control_overrides or {}).items())
    seeds = sorted({int(r.get("seed", 0)) for r in rows})
    choices = sorted({r.get("choice", "") for r in rows} - {""})
    lines = ["# Reproduction of Lisowski 2023, §4.1 (generated by `navgame experiment paper`)", "",
             *([f"Control overrides: {overrides}.", ""] if overrides else []),
             f"Scenario `{Path(scenario_path).name}`: {scenario.title}. D_s = {c.safe_distance_nm} nm, "
             f"margin {c.safe_distance_margin_nm} nm, T_s = {c.safe_time_min} min, decision period "
             f"{c.decision_period_s:g} s, decision horizon {c.decision_horizon_min:g} min, weights c_d = "
             f"{c.weights.distance}, c_t = {c.weights.time}, c = {c.weights.range}, stop time "
             f"{scenario.simulation.stop_time_s:g} s. Seeds {', '.join(map(str, seeds))} (each one "
             f"realisation of the ARPA noise). {len(rows)} runs, {workers} worker processes, wall "
             f"time {wall:.1f} s.", "",
             f"Every run complete: **{all(r['complete'] for r in rows)}**. Runs passing a target "
             f"closer than D_s: **{sum((r['ds_violations'] or 0) > 0 for r in rows)} of {len(rows)}**.", "",
             "## Spread over the seeds", "", *_spread_lines(rows), "",
             "Per run: `results.csv` (with its seed and choice) and `runs/<run>/`.", ""]
    g_variants = [v for v in _VARIANT_NAMES if any(_variant(r) == v for r in rows)]
    lines += ["## The article's claims over the seeds", ""]
    for variant in g_variants:
        lines += [f"### {_VARIANT_NAMES[variant]}", "",
                  "| claim (§4.1) | kind | measured: median [min to max] over seeds | verdict |",
                  "|---|---|---|---|"]
        lines += [f"| {x['claim']} | {x['kind']} | {x['measured']} | {x['verdict']} |"
                  for x in evaluate(rows, variant)]
        lines.append("")
    if choices:
        heads = [f"at {_choice_text(ch)}" for ch in choices]
        lines += ["## Verdicts against the free choices", "",
                  f"The scenario's settings (horizon {c.decision_horizon_min:g} min, margin "
                  f"{c.safe_distance_margin_nm:g} nm) beside the same runs with one choice changed.", "",
                  "| claim | G | scenario's settings | " + " | ".join(heads) + " | changes with |",
                  "|---|---|---|" + "---|" * len(heads) + "---|"]
        for variant in (ARTICLE_READING, NAVGAME_DEFAULT):
            if variant not in g_variants:
                continue
            for row in choice_table(rows, variant, choices):
                cells = [f"{row['base']['verdict']}: {row['base']['measured']}"]
                cells += [f"{row['at'][ch]['verdict']}: {row['at'][ch]['measured']}" for ch in choices]
                changes = ", ".join(_choice_text(ch) for ch in row["changes_with"]) or "neither"
                lines.append(f"| {row['claim']} | {' '.join(variant[1:])} | " + " | ".join(cells)
                             + f" | {changes} |")
        lines.append("")
    lines += ["Verdicts (`navgame.orchestration.reports.paper_verdicts`): each claim is tested per "
              "seed on its five strategy sets; it *reproduces* when it holds in every seed, *does not "
              "reproduce* when it holds in none, otherwise it *holds in k of N seeds*. A ratio "
              "\"approximately k times\" holds within a factor 1.5 of k; a percentage range holds "
              "when every set it names lies inside it; a trend holds when the quantity moves the "
              "article's way.", "",
              "Figures: `figure_set_A.png` ... `figure_set_E.png` (NG green, navgame's G red, the "
              "article's reading dashed purple; the median run drawn, the other seeds faint), "
              "`deviation_vs_strategies.png`.", ""]
    atomic_write_text(out / "REPRODUCTION.md", "\n".join(lines))
