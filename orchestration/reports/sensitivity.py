"""Figures 9-12 and ``REPRODUCTION_sensitivity.md`` of the sensitivity study (article §4.2).

The analysis functions take the rows of ``sensitivity.csv`` (one per component, delta, n) and a
column, ``s_static`` or ``s_dynamic``, and return numbers and verdicts; the writers draw and
print them. Measures used for the article's claims (Lisowski 2023, §4.2):

* size of a component's sensitivity: ``max |s|`` over its grid (the article's permissible
  range), averaged over the strategy counts n;
* trend of ``s`` with an error: the least-squares slope of ``s`` against ``delta``, per n;
* accuracy requirement: mean ``|s|`` (over n and both signs) at the required error over the same
  at the permissible error; the requirement holds when that ratio is at most 1/2.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib import colormaps

from navgame.models.sensitivity import ANGULAR_COMPONENTS, MEASURED_COMPONENTS, erroneous_safe_distance

from ..files import atomic_write_text
from .figures import new_figure, save_figure

__all__ = ["AXES_RANGE", "FIGURES", "NEAR_COLLISION_NM", "PERMISSIBLE", "READINGS", "REQUIREMENT",
           "SYMBOLS", "SYMLOG_ABOVE", "UNITS", "ZERO", "claims", "colliding_runs", "linear_ratio", "safety", "conclusion_angular",
           "conclusion_speed", "conclusion_strategies", "conclusion_trend", "curve",
           "halving_error", "notes", "requirement", "size", "slopes", "strategy_counts",
           "symmetric_magnitude", "value_at", "write_figures", "write_report", "write_reproduction"]

#: Figures 9-12 of the article: panel (a) and (b) of each.
FIGURES = {9: ("V0", "psi0"), 10: ("Vk", "psik"), 11: ("Dk", "Nk"), 12: ("Ds", "ts")}
SYMBOLS = {"V0": "V_0", "psi0": "psi_0", "Vk": "V_k", "psik": "psi_k", "Dk": "D_k",
           "Nk": "N_k", "Ds": "D_s", "ts": "t_s"}
UNITS = {"V0": "kn", "psi0": "deg", "Vk": "kn", "psik": "deg", "Dk": "nm", "Nk": "deg",
         "Ds": "%", "ts": "s"}
#: The article's permissible sensor errors and the accuracies that "halve the sensitivity".
PERMISSIBLE = {"V0": 0.5, "Vk": 0.5, "psi0": 0.5, "psik": 0.5, "Dk": 0.05, "Nk": 0.25}
REQUIREMENT = {"V0": 0.2, "Vk": 0.2, "psi0": 0.2, "psik": 0.2, "Dk": 0.02, "Nk": 0.1}
READINGS = {"s_static": "static", "s_dynamic": "dynamic"}
#: A panel whose |s| exceeds this gets a symmetric-log axis (linear within +-0.5).
SYMLOG_ABOVE = 5.0
#: |s| below this counts as no sensitivity at all (round-off of identical runs is 0 exactly).
ZERO = 1e-12


# -- measures ------------------------------------------------------------------------------------
def strategy_counts(rows) -> list[int]:
    return sorted({r["n"] for r in rows})


def curve(rows, component: str, n: int, key: str) -> tuple[np.ndarray, np.ndarray]:
    """``(delta, s)`` of one component and n, sorted by delta, NaNs dropped."""
    pts = sorted((r["delta"], r[key]) for r in rows
                 if r["component"] == component and r["n"] == n and _finite(r[key]))
    if not pts:
        return np.array([]), np.array([])
    d, s = zip(*pts)
    return np.array(d, float), np.array(s, float)


def _finite(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def _mean(values) -> float:
    values = [v for v in values if _finite(v)]
    return float(np.mean(values)) if values else math.nan


def value_at(rows, component: str, n: int, delta: float, key: str) -> float:
    for r in rows:
        if r["component"] == component and r["n"] == n and math.isclose(r["delta"], delta,
                                                                        abs_tol=1e-12):
            return r[key] if _finite(r[key]) else math.nan
    return math.nan


def size(rows, component: str, key: str) -> float:
    """``max |s|`` over the grid, averaged over n (NaN without data)."""
    per_n = []
    for n in strategy_counts(rows):
        _, s = curve(rows, component, n, key)
        if s.size:
            per_n.append(float(np.abs(s).max()))
    return _mean(per_n)


def slopes(rows, component: str, key: str) -> dict[int, float]:
    """Least-squares slope of ``s`` against ``delta`` per n (per unit of delta)."""
    out = {}
    for n in strategy_counts(rows):
        d, s = curve(rows, component, n, key)
        if d.size >= 2 and np.ptp(d) > 0:
            out[n] = float(np.polyfit(d, s, 1)[0])
    return out


def symmetric_magnitude(rows, component: str, delta: float, key: str) -> float:
    """Mean ``|s|`` at ``+delta`` and ``-delta`` over every n."""
    return _mean([abs(value_at(rows, component, n, sign * delta, key))
                  for n in strategy_counts(rows) for sign in (1.0, -1.0)])


def halving_error(rows, component: str, key: str) -> float:
    """Largest error (on the grid, linearly interpolated) up to which the mean ``|s|`` stays at
    or below half its value at the permissible error; NaN when that value is 0."""
    grid = sorted({abs(r["delta"]) for r in rows if r["component"] == component})
    grid = [g for g in grid if g <= PERMISSIBLE[component] + 1e-12]
    mags = [0.0 if g == 0 else symmetric_magnitude(rows, component, g, key) for g in grid]
    full = mags[-1] if mags else math.nan
    if not _finite(full) or full <= ZERO:
        return math.nan
    half = 0.5 * full
    for (g0, m0), (g1, m1) in zip(zip(grid, mags), zip(grid[1:], mags[1:])):
        if m1 > half:
            return g0 + (half - m0) / (m1 - m0) * (g1 - g0) if m1 != m0 else g0
    return grid[-1]


# -- the article's claims ------------------------------------------------------------------------
def _trend_verdict(values: dict[int, float], expected_sign: int) -> str:
    if not values:
        return "not measurable"
    if all(abs(v) <= ZERO for v in values.values()):
        return "does not reproduce (no sensitivity)"
    agree = sum(1 for v in values.values() if v * expected_sign > ZERO)
    if agree == len(values):
        return "reproduces"
    if agree > len(values) / 2:
        return f"reproduces for {agree} of {len(values)} n"
    return f"does not reproduce ({agree} of {len(values)} n agree)"


def conclusion_angular(rows, key: str) -> dict:
    sizes = {c: size(rows, c, key) for c in MEASURED_COMPONENTS}
    ranked = sorted((c for c in sizes if _finite(sizes[c])), key=lambda c: -sizes[c])
    measured = ", ".join(f"{SYMBOLS[c]} {sizes[c]:.3g}" for c in ranked)
    if (not any(c in ANGULAR_COMPONENTS for c in ranked)
            or not any(c not in ANGULAR_COMPONENTS for c in ranked) or sizes[ranked[0]] <= ZERO):
        verdict = "not measurable"
    else:
        angular = [sizes[c] for c in ranked if c in ANGULAR_COMPONENTS]
        linear = [sizes[c] for c in ranked if c not in ANGULAR_COMPONENTS]
        top_is_angular = ranked[0] in ANGULAR_COMPONENTS
        means_agree = _mean(angular) > _mean(linear)
        verdict = ("reproduces" if top_is_angular and means_agree
                   else "partly (the largest is angular, the angular mean is not larger)"
                   if top_is_angular else
                   "partly (the angular mean is larger, the largest is not angular)"
                   if means_agree else "does not reproduce")
    return {"claim": "sensitivity is greatest to angular errors (course, bearing)",
            "measured": f"max |s| over the permissible range, mean over n: {measured}",
            "verdict": verdict, "ranking": ranked, "sizes": sizes}


def conclusion_trend(rows, key: str, component: str, expected_sign: int, claim: str) -> dict:
    slope = slopes(rows, component, key)
    lo, hi = min(AXES_RANGE[component]), max(AXES_RANGE[component])
    s_lo = _mean([value_at(rows, component, n, lo, key) for n in strategy_counts(rows)])
    s_hi = _mean([value_at(rows, component, n, hi, key) for n in strategy_counts(rows)])
    unit = UNITS[component]
    measured = (f"mean s at {lo:+g} {unit}: {s_lo:+.3g}, at {hi:+g} {unit}: {s_hi:+.3g}; slope per n: "
                + ", ".join(f"{n}: {v:+.2g}" for n, v in slope.items()))
    return {"claim": claim, "measured": measured, "verdict": _trend_verdict(slope, expected_sign),
            "slopes": slope, "s_low": s_lo, "s_high": s_hi}


#: Extremes of the Ds and ts grids (the article's D_s range, t_s 30-120 s).
AXES_RANGE = {"Ds": (-40.0, 100.0), "ts": (-30.0, 60.0)}


def conclusion_speed(rows, key: str) -> dict:
    """Underestimating V0 is better: ``s(+delta) > s(-delta)``, mean over delta > 0, per n."""
    diffs = {}
    for n in strategy_counts(rows):
        d, s = curve(rows, "V0", n, key)
        pairs = [(s[i], s[np.flatnonzero(np.isclose(d, -x))[0]]) for i, x in enumerate(d)
                 if x > 0 and np.isclose(d, -x).any()]
        if pairs:
            diffs[n] = float(np.mean([over - under for over, under in pairs]))
    s_over = _mean([value_at(rows, "V0", n, PERMISSIBLE["V0"], key) for n in strategy_counts(rows)])
    s_under = _mean([value_at(rows, "V0", n, -PERMISSIBLE["V0"], key) for n in strategy_counts(rows)])
    measured = (f"mean s at +0.5 kn: {s_over:+.3g}, at -0.5 kn: {s_under:+.3g}; "
                "mean s(+d) - s(-d) per n: " + ", ".join(f"{n}: {v:+.2g}" for n, v in diffs.items()))
    return {"claim": "underestimating V0 is better than overestimating it",
            "measured": measured, "verdict": _trend_verdict(diffs, +1), "differences": diffs}


def conclusion_strategies(rows, key: str) -> dict:
    """Sensitivity falls with n: mean |s| over each grid, smallest n against largest n."""
    counts = strategy_counts(rows)
    per_component = {}
    for component in sorted({r["component"] for r in rows}, key=list(SYMBOLS).index):
        means = {n: _mean([abs(v) for v in curve(rows, component, n, key)[1]]) for n in counts}
        if any(_finite(v) and v > ZERO for v in means.values()):
            per_component[component] = means
    falls = [c for c, m in per_component.items() if m[counts[-1]] < m[counts[0]]]
    rises = [c for c, m in per_component.items() if m[counts[-1]] > m[counts[0]]]
    total = len(per_component)
    if not total:
        verdict = "not measurable"
    elif len(falls) == total:
        verdict = "reproduces"
    elif len(falls) > total / 2:
        verdict = f"reproduces for {len(falls)} of {total} components"
    else:
        verdict = f"does not reproduce (falls for {len(falls)} of {total} components)"
    measured = "; ".join(
        f"{SYMBOLS[c]} " + "/".join(f"{m[n]:.2g}" for n in counts) for c, m in per_component.items())
    return {"claim": "sensitivity decreases as the number n of strategies increases",
            "measured": f"mean |s| at n = {'/'.join(map(str, counts))}: {measured}",
            "verdict": verdict, "falls": falls, "rises": rises, "means": per_component}


#: A static ratio within this (relative) of :func:`linear_ratio` is the linear law's, not a finding.
LINEAR_TOLERANCE = 0.1


def linear_ratio(component: str) -> float:
    """The requirement ratio of a sensitivity proportional to the error: required / permissible
    (0.4 for every component of the article). The static reading is such a law: one decision on
    the initial situation, whose game value Q moves smoothly with a small error, so its ratio is
    0.4 by construction and cannot test the article's requirement."""
    return REQUIREMENT[component] / PERMISSIBLE[component]


def requirement(rows, component: str, key: str) -> dict:
    """Does measuring within REQUIREMENT halve the sensitivity at PERMISSIBLE? For the static
    reading, a ratio that is the linear law's (:func:`linear_ratio`) is said to hold by
    construction rather than to reproduce the article."""
    at_req = symmetric_magnitude(rows, component, REQUIREMENT[component], key)
    at_perm = symmetric_magnitude(rows, component, PERMISSIBLE[component], key)
    unit = UNITS[component]
    if not (_finite(at_req) and _finite(at_perm)):
        ratio, verdict = math.nan, "not measurable"
    elif at_perm <= ZERO:
        ratio, verdict = math.nan, "not measurable (no sensitivity at the permissible error)"
    else:
        ratio = at_req / at_perm
        verdict = "reproduces" if ratio <= 0.5 + 1e-9 else "does not reproduce"
        if key == "s_static" and abs(ratio / linear_ratio(component) - 1.0) <= LINEAR_TOLERANCE:
            verdict = (f"holds by construction (s proportional to the error gives "
                       f"{linear_ratio(component):.2f} whatever the model)")
    half = halving_error(rows, component, key)
    return {"claim": f"|delta {SYMBOLS[component]}| <= {REQUIREMENT[component]:g} {unit} halves the "
                     f"sensitivity at {PERMISSIBLE[component]:g} {unit}",
            "measured": (f"mean |s|: {at_req:.3g} at {REQUIREMENT[component]:g} {unit}, {at_perm:.3g} at "
                         f"{PERMISSIBLE[component]:g} {unit}, ratio {ratio:.2f}; halved up to "
                         f"{'n/a' if not _finite(half) else format(half, '.3g')} {unit}"),
            "verdict": verdict, "ratio": ratio, "halving_error": half}


def claims(rows, key: str) -> list[dict]:
    """The five conclusions and the accuracy requirements of §4.2, measured on column ``key``."""
    out = [conclusion_angular(rows, key),
           conclusion_trend(rows, key, "Ds", +1,
                            "sensitivity increases with stricter safety requirements (larger D_s)"),
           conclusion_trend(rows, key, "ts", -1, "sensitivity decreases as the step time t_s increases"),
           conclusion_speed(rows, key),
           conclusion_strategies(rows, key)]
    present = {r["component"] for r in rows}
    out += [requirement(rows, c, key) for c in REQUIREMENT if c in present]
    return out


def colliding_runs(records: dict[str, dict]) -> set[str]:
    """Run ids of the runs that pass a target closer than :data:`NEAR_COLLISION_NM`."""
    return {rid for rid, rec in records.items() if _finite(rec.get("min_distance_nm"))
            and rec["min_distance_nm"] < NEAR_COLLISION_NM}


def without_colliding(rows, records: dict[str, dict]) -> list[dict]:
    """The rows whose run and whose error-free run of the same set both stay clear of
    :data:`NEAR_COLLISION_NM` (a collision's risk is not a sensitivity to a sensor error)."""
    bad = colliding_runs(records)
    bad_sets = {records[rid].get("strategy_set") for rid in bad if records[rid].get("component") is None}
    return [r for r in rows if r["run_id"] not in bad and r.get("strategy_set") not in bad_sets]


def own_safe_distance(record: dict, safe_distance_nm: float) -> float:
    """The D_s a run's controller was given: the scenario's, or, in a D_s sweep point, the
    scenario's changed by ``delta`` per cent (the error is the controller's parameter)."""
    if record.get("component") == "Ds" and _finite(record.get("delta")):
        return erroneous_safe_distance(safe_distance_nm, record["delta"] / 100.0)   # delta in %
    return safe_distance_nm


def safety(records: dict[str, dict], safe_distance_nm: float) -> dict:
    """How safe the sweep's runs were: per strategy set, runs, runs passing a target closer than
    the scenario's D_s, closer than the D_s the run's controller was given
    (:func:`own_safe_distance`), closer than :data:`NEAR_COLLISION_NM`, and the smallest distance;
    and per component (None: the error-free runs) the runs closer than the scenario's D_s."""
    per_set: dict[str, dict] = {}
    by_component: dict[str | None, dict] = {}
    for rec in records.values():
        cell = per_set.setdefault(rec.get("strategy_set"), {"runs": 0, "violating": 0, "below_own": 0,
                                                              "colliding": 0, "smallest": math.inf})
        comp = by_component.setdefault(rec.get("component"), {"runs": 0, "violating": 0})
        cell["runs"] += 1
        comp["runs"] += 1
        d = rec.get("min_distance_nm")
        if _finite(d):
            cell["violating"] += d < safe_distance_nm
            comp["violating"] += d < safe_distance_nm
            cell["below_own"] += d < own_safe_distance(rec, safe_distance_nm)
            cell["colliding"] += d < NEAR_COLLISION_NM
            cell["smallest"] = min(cell["smallest"], d)
    keys = ("runs", "violating", "below_own", "colliding")
    total = {k: sum(c[k] for c in per_set.values()) for k in keys}
    total["smallest"] = min((c["smallest"] for c in per_set.values()), default=math.nan)
    return {"total": total, "per_set": dict(sorted(per_set.items())),
            "by_component": dict(sorted(by_component.items(), key=lambda kv: str(kv[0])))}


# -- figures -------------------------------------------------------------------------------------
def write_figures(out: Path, rows) -> list[Path]:
    """``figure_9.png`` ... ``figure_12.png``: s against delta, one colour per n; dynamic solid,
    static dashed."""
    colours = dict(zip(strategy_counts(rows), colormaps["viridis"](np.linspace(0.0, 0.9, 5))))
    present = {r["component"] for r in rows}
    paths = []
    for number, panel_components in FIGURES.items():
        if not any(c in present for c in panel_components):
            continue
        fig, axes = new_figure(1, 2, figsize=(11, 4.2))
        for ax, component, letter in zip(axes, panel_components, "ab"):
            for n, colour in colours.items():
                for key, style in (("s_dynamic", "-o"), ("s_static", "--^")):
                    d, s = curve(rows, component, n, key)
                    if d.size:
                        ax.plot(d, s, style, color=colour, ms=3.5, lw=1.3 if key == "s_dynamic" else 0.9,
                                label=f"n = {n}, {READINGS[key]}")
            ax.axhline(0.0, color="0.5", lw=0.5)
            ax.set_xlabel(f"delta {SYMBOLS[component]} ({UNITS[component]})")
            ax.set_ylabel(f"s_{SYMBOLS[component].replace('_', '')}")
            values = [abs(r[k]) for r in rows if r["component"] == component
                      for k in READINGS if _finite(r[k])]
            wide = bool(values) and max(values) > SYMLOG_ABOVE
            if wide:
                ax.set_yscale("symlog", linthresh=0.5)
            ax.set_title(f"({letter}) {SYMBOLS[component]}" + (" (symlog scale)" if wide else ""),
                         fontsize=10)
            ax.grid(True, lw=0.3)
        handles, labels = axes[0].get_legend_handles_labels()
        if not handles:
            handles, labels = axes[1].get_legend_handles_labels()
        fig.legend(handles, labels, loc="center right", fontsize=7, frameon=False)
        fig.suptitle(f"Figure {number}: collision-risk sensitivity (eq. 10), game control G; "
                     "solid: dynamic (closed loop), dashed: static (initial decision)", fontsize=9)
        fig.subplots_adjust(right=0.82, wspace=0.28)
        path = out / f"figure_{number}.png"
        save_figure(fig, path)
        paths.append(path)
    return paths


# -- markdown ------------------------------------------------------------------------------------
def _table(rows, key: str) -> list[str]:
    counts = strategy_counts(rows)
    lines = ["| component | delta | " + " | ".join(f"n = {n}" for n in counts) + " |",
             "|---|---|" + "---|" * len(counts)]
    for component in [c for c in SYMBOLS if any(r["component"] == c for r in rows)]:
        deltas = sorted({r["delta"] for r in rows if r["component"] == component})
        for d in deltas:
            cells = [value_at(rows, component, n, d, key) for n in counts]
            lines.append(f"| {SYMBOLS[component]} | {d:+g} {UNITS[component]} | "
                         + " | ".join("n/a" if not _finite(c) else f"{c:+.4f}" for c in cells) + " |")
    return lines


def _invocation(i: dict) -> str:
    if i.get("report_only"):
        return (f"Invocation {i['number']}: report rebuilt from {i['reused']} run files, nothing "
                f"run (code {i.get('code')}), wall time {i['wall_time_s']:.0f} s.")
    where = f"scheduler {i['scheduler']}" if i.get("scheduler") else f"{i['workers']} local Dask workers"
    return (f"Invocation {i['number']}: {i['executed']} runs executed, {i['reused']} reused, "
            f"{where}, wall time {i['wall_time_s']:.0f} s.")


def _safety_lines(records: dict[str, dict], safe_distance_nm: float) -> list[str]:
    result = safety(records, safe_distance_nm)
    t = result["total"]
    culprits = ", ".join(f"{name or 'error-free'} {c['violating']} of {c['runs']}"
                         for name, c in result["by_component"].items() if c["violating"])
    lines = ["## Safety of the runs", "",
             f"Of {t['runs']} closed-loop runs, **{t['violating']}** pass a target closer than D_s = "
             f"{safe_distance_nm:g} nm, **{t['below_own']}** closer than the D_s their controller was "
             f"given (the D_s points change it), and **{t['colliding']}** closer than "
             f"{NEAR_COLLISION_NM:g} nm (collisions); smallest distance {_fmt_nm(t['smallest'])}. "
             f"Runs closer than {safe_distance_nm:g} nm by the error they carry: {culprits or 'none'}.",
             "",
             f"| set | runs | < D_s = {safe_distance_nm:g} nm | < own D_s | < 0.1 nm | smallest distance (nm) |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {name} | {c['runs']} | {c['violating']} | {c['below_own']} | {c['colliding']} | "
              f"{_fmt_nm(c['smallest'])} |" for name, c in result["per_set"].items()]
    return lines + [""]


def _fmt_nm(x) -> str:
    return "n/a" if not _finite(x) else f"{x:.3f} nm"


def write_reproduction(out: Path, rows, meta: dict, notes: list[str] | None = None,
                       records: dict[str, dict] | None = None) -> Path:
    """``REPRODUCTION_sensitivity.md``: set-up, the runs' safety, the claims beside both
    readings (the dynamic one also without the runs that collide), the tables."""
    static, dynamic = claims(rows, "s_static"), claims(rows, "s_dynamic")
    clean = without_colliding(rows, records or {})
    dynamic_clean = claims(clean, "s_dynamic")
    lines = [
        "# Reproduction of Lisowski 2023, §4.2: sensitivity of safe control "
        "(generated by `navgame sensitivity`)", "",
        f"Scenario `{Path(meta['scenario']).name}` ({meta['title']}), game control G, seed "
        f"{meta['seed']}, D_s = {meta['safe_distance_nm']:g} nm, t_s = "
        f"{meta['decision_period_s']:g} s, stop time {meta['stop_time_s']:g} s, random sensor errors "
        f"{'on' if meta['noise'] else 'off (sigmas 0: the bias alone)'}, engine {meta['engine']}. "
        f"{meta['runs']} closed-loop runs"
        + (f" (navgame code fingerprint {meta['runs_code']})" if meta.get("runs_code") else "")
        + ". "
        + " ".join(_invocation(i) for i in meta.get("invocations", [])), "",
        "Definitions (README, *Sensitivity (article §4.2)*): s = (r(x_e) - r(x)) / r(x) (eq. 10).",
        "**static**: r is the game value Q (eq. 7) of the decision on the initial Table 1 situation "
        "with x in error (for t_s: of the second decision, after the first was sailed for t_s); "
        "**dynamic**: r is the largest true eq. (6) risk met over a closed-loop run with the error "
        "injected as an ArpaTracker bias (D_s, t_s: the controller's parameter), against the "
        "error-free run.", "",
        *(_safety_lines(records, meta["safe_distance_nm"]) if records else []),
        "## The article's conclusions and accuracy requirements beside the measurements", "",
        f"The last column drops the points whose run, or whose set's error-free run, collides "
        f"(< {NEAR_COLLISION_NM:g} nm): {len(rows) - len(clean)} of {len(rows)} points.", "",
        "| claim (§4.2) | static: measured | static | dynamic: measured | dynamic | dynamic without colliding runs |",
        "|---|---|---|---|---|---|"]
    for s, d, dc in zip(static, dynamic, dynamic_clean):
        cells = [s["claim"], s["measured"], f"**{s['verdict']}**", d["measured"], f"**{d['verdict']}**",
                 f"**{dc['verdict']}**"]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    lines += ["", "Verdicts: a trend reproduces when its sign agrees for every n (a majority is "
              "said so); the angular claim when the largest sensitivity is angular and the angular "
              "mean exceeds the linear one; a requirement when mean |s| at the required error is at "
              "most half of mean |s| at the permissible one. A static requirement ratio within "
              f"{LINEAR_TOLERANCE:.0%} of required / permissible is what any s proportional to the "
              "error gives, so it is said to hold by construction, not to reproduce.", ""]
    if notes:
        lines += ["## Why (reading the measurements)", ""] + [f"- {n}" for n in notes] + [""]
    lines += ["## s_dynamic by component, error and n", ""] + _table(rows, "s_dynamic")
    lines += ["", "## s_static by component, error and n", ""] + _table(rows, "s_static")
    lines += ["", "Figures: `figure_9.png` (V_0, psi_0), `figure_10.png` (V_k, psi_k), "
              "`figure_11.png` (D_k, N_k), `figure_12.png` (D_s, t_s). Data: `sensitivity.csv`; "
              "one file per run in `runs/`.", ""]
    path = out / "REPRODUCTION_sensitivity.md"
    atomic_write_text(path, "\n".join(lines))
    return path


def write_report(out: Path, rows, records: dict[str, dict], meta: dict) -> None:
    """Figures and the reproduction report of a finished (or partly finished) sweep."""
    write_figures(out, rows)
    write_reproduction(out, rows, meta, notes(rows, records, meta["safe_distance_nm"]), records)


#: A pass closer than this (nm) is reported as a near-collision.
NEAR_COLLISION_NM = 0.1


def _fallback_2(record: dict) -> float:
    return float((record.get("time_at_fallback_s") or {}).get("2", 0.0))


def notes(rows, records: dict[str, dict], safe_distance_nm: float) -> list[str]:
    """Readings of the measured pattern, each stated from the data it rests on."""
    out = []
    measured = [r for r in rows if r["component"] in MEASURED_COMPONENTS and r["delta"] != 0.0
                and _finite(r["s_dynamic"])]
    zeros = [r for r in measured if abs(r["s_dynamic"]) <= ZERO]
    if measured:
        out.append(f"Dynamic: {len(zeros)} of {len(measured)} points with a sensor error have "
                   "s = 0 exactly: no decision of the run changed. A decision is a choice among "
                   "discrete strategies, so a bias changes nothing until it flips one decision, "
                   "and a flip changes the rest of the passage. The dynamic curves are therefore "
                   "steps, not lines: |s| need not shrink with |delta|, which is why the accuracy "
                   "ratios of the dynamic reading scatter around and above 1/2.")
    if measured:
        per_n = {n: (sum(1 for r in measured if r["n"] == n and abs(r["s_dynamic"]) > ZERO),
                     sum(1 for r in measured if r["n"] == n)) for n in strategy_counts(rows)}
        out.append("Sensor-error points with s != 0, per n: "
                   + ", ".join(f"n = {n}: {k} of {m}" for n, (k, m) in per_n.items())
                   + ". With the `min-deviation` rule the chosen alteration is the smallest "
                   "acceptable one, within one strategy step of the acceptability boundary; the "
                   "finer the set, the closer the decision sits to that boundary and the smaller "
                   "the error that flips it.")
    silent = [c for c in MEASURED_COMPONENTS
              if any(r["component"] == c for r in measured)
              and all(abs(r["s_dynamic"]) <= ZERO for r in measured if r["component"] == c)]
    rare = [c for c in ("psi0", "Nk") if c not in silent and any(r["component"] == c for r in measured)]
    reasons = {
        "psi0": "a gyro bias reaches the decisions only through the ArpaTracker's extrapolation of "
                "the own position over one communication step (centimetres): targets are tracked "
                "in the ground frame from GPS and true radar bearings, the GameController takes "
                "its alterations from the reference course (the measured own course enters only "
                "with advance_time > 0) and the autopilot steers the true heading",
        "Nk": "a common bearing bias rotates every target about the own ship, and the tracked "
              "velocities with them: range, DCPA and TCPA on the present courses do not change, "
              "those of the alternative courses by centimetres per second",
    }
    for c in silent + rare:
        if c in reasons:
            what = "no decision changed" if c in silent else "it changed a decision only rarely"
            out.append(f"{SYMBOLS[c]}: {what}; {reasons[c]}. The article's {SYMBOLS[c]} error "
                       "(an autopilot steering the gyro course, bearings referenced to the gyro) "
                       "is not in this model, so this is not a measurement of robustness."
                       if c == "psi0" else f"{SYMBOLS[c]}: {what}; {reasons[c]}.")
    for n in strategy_counts(rows):
        base = next((r for r in rows if r["n"] == n and r["delta"] == 0.0), None)
        record = records.get(base["run_id"]) if base else None
        if record and _finite(record.get("min_distance_nm")) and \
                record["min_distance_nm"] < safe_distance_nm:
            out.append(f"The error-free run of n = {n} (set {record['strategy_set']}) itself passes "
                       f"target {record.get('closest_target')} at {record['min_distance_nm']:.2f} nm "
                       f"(D_s = {safe_distance_nm:g} nm), after {_fallback_2(record):.0f} s of "
                       "decisions at fallback level 2 (no strategy acceptable even against "
                       "course-keeping targets). An error that steers the run out of that squeeze "
                       "lowers the risk met, so negative s are common for this n.")
    near = [rec for rec in records.values() if _finite(rec.get("min_distance_nm"))
            and rec["min_distance_nm"] < NEAR_COLLISION_NM]
    if near:
        order = list(SYMBOLS)
        keys = sorted({(-1, 0.0) if rec.get("component") is None else
                       (order.index(rec["component"]), rec["delta"]) for rec in near})
        causes = ["no error" if i < 0 else f"{SYMBOLS[order[i]]} {d:+g} {UNITS[order[i]]}"
                  for i, d in keys]
        targets = sorted({rec.get("closest_target") for rec in near})
        out.append(f"{len(near)} runs pass a target closer than {NEAR_COLLISION_NM:g} nm (closest "
                   f"{min(r['min_distance_nm'] for r in near):.3f} nm; target(s) "
                   f"{', '.join(map(str, targets))}), with the errors {', '.join(causes)}; they "
                   f"spent {min(map(_fallback_2, near)):.0f}-{max(map(_fallback_2, near)):.0f} s at "
                   "fallback level 2, where the order is the game solution over all strategies "
                   "(the most probable strategy of the LP's mixed one), which can hold a course "
                   "onto a target. These runs carry the largest dynamic s.")
    static_sizes = {c: size(rows, c, "s_static") for c in MEASURED_COMPONENTS}
    angular = [v for c, v in static_sizes.items() if c in ANGULAR_COMPONENTS and _finite(v)]
    linear = [v for c, v in static_sizes.items() if c not in ANGULAR_COMPONENTS and _finite(v)]
    if angular and linear and max(angular) < max(linear):
        out.append("Static: at the initial situation every target is several miles off with its "
                   "CPA many minutes away, so Q (eq. 7) is carried by the range term c (D_k/D_s)^2 "
                   "of eq. (6) and by TCPA: it moves with errors of D_k and V_0, hardly with "
                   "courses and bearings (a 0.25 deg bearing error moves a target 8 nm off by 65 m).")
    ds = slopes(rows, "Ds", "s_static")
    if ds and all(v > 0 for v in ds.values()):
        out.append("Static D_s: eq. (6) divides DCPA and D_k by D_s, so the same geometry is "
                   "riskier against a stricter D_s; the computed Q rises with D_s whatever the "
                   "decision, which is the article's conclusion read from the computed risk.")
    return out
