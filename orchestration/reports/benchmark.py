"""The encounter benchmark's report: aggregate table, figures and ``BENCHMARK.md``.

Aggregates are per (target behaviour, algorithm) over the complete runs of
:mod:`navgame.orchestration.benchmark`; the paired comparison puts G and NG side by side on the
same situations (a situation counts only when both runs completed). What the numbers show is
written from the numbers (:func:`findings`), whichever way they go.
"""
from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..files import atomic_write_text
from .figures import ALGORITHM_COLOURS, new_figure, save_figure

__all__ = ["CHECKS", "FIGURES", "PORT_CHECKS", "aggregate", "aggregate_table", "compliance_oracle_table", "findings",
           "no_port_keeps_clear", "oracle_table", "passing_bound_table", "paired", "runs_csv",
           "table_csv", "write_figures", "write_report"]

CHECKS = (("starboard_when_give_way", "give-way: starboard"),
          ("give_way_apparent", "give-way: readily apparent (Rule 8(b))"),
          ("no_port_for_starboard_bow", "no port for a ship on the starboard bow"),
          ("no_port_for_port_side", "stand-on acting: no port for a ship on the port side (Rule 17(c))"),
          ("stood_on", "stand-on: kept course and speed until released"),
          ("stood_on_sole_duty", "stand-on, in runs with no give-way duty"))


def _label_pairs(algorithms) -> list[tuple[str, str]]:
    """The (G, NG) controller label pairs present: ("G", "NG"), ("G-colregs", "NG-colregs")."""
    return [(g, "NG" + g[1:]) for g in algorithms if g.startswith("G") and "NG" + g[1:] in algorithms]
FIGURES = ("figure_safety.png", "figure_min_distance.png", "figure_cost.png")


def _complete(records):
    return [r for r in records if r.get("complete") and r.get("min_distance_nm") is not None]


def _rate(flags) -> float:
    flags = list(flags)
    return float(np.mean(flags)) if flags else math.nan


def _mean(values) -> float:
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.mean(values)) if values else math.nan


def _seed_spread(runs) -> dict:
    """The clear-start violation and collision rates per seed: how many seeds, smallest, largest."""
    seeds = sorted({r.get("seed", 1) for r in runs})
    per_seed = {seed: [r for r in runs if r.get("seed", 1) == seed] for seed in seeds}
    violation = [_rate(r["ds_violations"] > 0 for r in rs) for rs in per_seed.values()]
    collision = [_rate(r["collision"] for r in rs) for rs in per_seed.values()]
    return {"seeds": len(seeds),
            "violation_rate_clear_start_seed_min": min(violation, default=math.nan),
            "violation_rate_clear_start_seed_max": max(violation, default=math.nan),
            "collision_rate_clear_start_seed_min": min(collision, default=math.nan),
            "collision_rate_clear_start_seed_max": max(collision, default=math.nan)}


def aggregate(records, behaviour: str, algorithm: str, clear_start: set | None = None) -> dict:
    """The aggregate metrics of one (behaviour, algorithm) cell.

    ``clear_start``: the situations whose targets all start at least D_s away; the rates over
    them leave out the situations whose D_s violation is there at t = 0 (some trafficgen ones).
    """
    cell = [r for r in records if r["behaviour"] == behaviour and r["algorithm"] == algorithm]
    done = _complete(cell)
    clear = [r for r in done if clear_start is None or r["situation"] in clear_start]
    mins = np.array([r["min_distance_nm"] for r in done], float)
    result = {
        "behaviour": behaviour, "algorithm": algorithm, "runs": len(cell), "complete": len(done),
        "collision_rate": _rate(r["collision"] for r in done),
        "violation_rate": _rate(r["ds_violations"] > 0 for r in done),
        "clear_start_runs": len(clear),
        "violation_rate_clear_start": _rate(r["ds_violations"] > 0 for r in clear),
        "collision_rate_clear_start": _rate(r["collision"] for r in clear),
        "violations_per_run": _mean(r["ds_violations"] for r in done),
        **_seed_spread(clear),
        "min_distance_mean_nm": float(mins.mean()) if mins.size else math.nan,
        "min_distance_p05_nm": float(np.percentile(mins, 5)) if mins.size else math.nan,
        "min_distance_min_nm": float(mins.min()) if mins.size else math.nan,
        "final_deviation_mean_nm": _mean(abs(r["final_deviation_nm"]) for r in done
                                         if r.get("final_deviation_nm") is not None),
        "path_length_mean_nm": _mean(r.get("path_length_nm") for r in done),
        "time_lost_mean_s": _mean(r.get("time_lost_s") for r in done),
    }
    for key, _ in CHECKS:
        counted = [r["colregs"][key] for r in done if key in r.get("colregs", {})]
        applicable = sum(c["applicable"] for c in counted)
        passed = sum(c["passed"] for c in counted)
        result[f"{key}_applicable"] = applicable
        result[f"{key}_rate"] = passed / applicable if applicable else math.nan
    assessed = sum(r["colregs"]["assessed"] for r in done if "colregs" in r)
    compliant = sum(r["colregs"]["compliant"] for r in done if "colregs" in r)
    result["colregs_assessed"] = assessed
    result["colregs_compliance_rate"] = compliant / assessed if assessed else math.nan
    return result


def aggregate_table(records, behaviours, algorithms, clear_start: set | None = None) -> list[dict]:
    return [aggregate(records, b, a, clear_start) for b in behaviours for a in algorithms]


def paired(records, behaviour: str, labels: tuple[str, str] = ("G", "NG")) -> dict:
    """G against NG (``labels``: their controller labels) on the same situations and seeds under
    ``behaviour`` (both runs complete)."""
    g_label, ng_label = labels
    by = {}
    for r in _complete(records):
        if r["behaviour"] == behaviour:
            by.setdefault((r["situation"], r.get("seed", 1)), {})[r["algorithm"]] = r
    pairs = [(v[g_label], v[ng_label]) for v in by.values() if g_label in v and ng_label in v]
    if not pairs:
        return {"pairs": 0}
    dmin = np.array([g["min_distance_nm"] - n["min_distance_nm"] for g, n in pairs])
    return {
        "pairs": len(pairs),
        "min_distance_gain_mean_nm": float(dmin.mean()),
        "g_not_closer_fraction": float(np.mean(dmin >= -1e-6)),
        "g_violation_only": int(sum(g["ds_violations"] > 0 and n["ds_violations"] == 0 for g, n in pairs)),
        "ng_violation_only": int(sum(n["ds_violations"] > 0 and g["ds_violations"] == 0 for g, n in pairs)),
        "deviation_extra_mean_nm": float(np.mean([abs(g["final_deviation_nm"]) - abs(n["final_deviation_nm"])
                                                  for g, n in pairs])),
        "time_lost_extra_mean_s": float(np.mean([g.get("time_lost_s", 0.0) - n.get("time_lost_s", 0.0)
                                                 for g, n in pairs])),
    }


def _pct(x) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{100.0 * x:.1f} %"


def _num(x, digits=2) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def findings(table: list[dict], pairs: dict, labels: tuple[str, str] = ("G", "NG")) -> list[str]:
    """Plain sentences of what the measurements show, per behaviour, whichever way they go, for
    the G and NG of ``labels``; ``pairs`` maps behaviour to :func:`paired` of those labels."""
    cells = {(c["behaviour"], c["algorithm"]): c for c in table}
    lines = []
    g_label, ng_label = labels
    rules = "" if g_label == "G" else f" ({g_label[2:]} rules)"
    for behaviour in dict.fromkeys(c["behaviour"] for c in table):
        g, ng = cells.get((behaviour, g_label)), cells.get((behaviour, ng_label))
        if not g or not ng or not g["complete"] or not ng["complete"]:
            continue
        p = pairs.get(behaviour, {})
        # the verdict from the paired runs (same situations), else from the rates
        if p.get("pairs"):
            dv = p["g_violation_only"] - p["ng_violation_only"]
        else:
            dv = g["violation_rate"] - ng["violation_rate"]
        verdict = ("G is safer" if dv < 0 else "G is less safe" if dv > 0
                   else "G and NG are equally safe by this measure")
        text = (f"**{behaviour}**{rules}: {verdict}: D_s violated in {_pct(g['violation_rate'])} of G runs "
                f"against {_pct(ng['violation_rate'])} of NG runs ({_pct(g['violation_rate_clear_start'])} "
                f"against {_pct(ng['violation_rate_clear_start'])} of the {g['clear_start_runs']} situations "
                f"that start clear of D_s); collisions (< 0.1 nm) "
                f"{_pct(g['collision_rate'])} against {_pct(ng['collision_rate'])} "
                f"({_pct(g['collision_rate_clear_start'])} against {_pct(ng['collision_rate_clear_start'])}); mean minimum "
                f"distance {_num(g['min_distance_mean_nm'])} nm against {_num(ng['min_distance_mean_nm'])} nm "
                f"(5th percentile {_num(g['min_distance_p05_nm'])} against {_num(ng['min_distance_p05_nm'])}).")
        if p.get("pairs"):
            text += (f" Paired on {p['pairs']} situations and seeds, G passes on average "
                     f"{_num(p['min_distance_gain_mean_nm'])} nm "
                     f"{'further' if p['min_distance_gain_mean_nm'] >= 0 else 'closer'}, is not closer "
                     f"in {_pct(p['g_not_closer_fraction'])} of them; only G violates D_s in "
                     f"{p['g_violation_only']}, only NG in {p['ng_violation_only']}.")
        text += (f" Cost: mean final deviation {_num(g['final_deviation_mean_nm'])} nm against "
                 f"{_num(ng['final_deviation_mean_nm'])} nm, time lost "
                 f"{_num(g['time_lost_mean_s'] / 60.0, 1)} against {_num(ng['time_lost_mean_s'] / 60.0, 1)} min.")
        lines.append(text)
    return lines


def table_csv(table: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(table[0]), lineterminator="\n")
    writer.writeheader()
    for row in table:
        writer.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v)
                         for k, v in row.items()})
    return buffer.getvalue()


def runs_csv(records) -> str:
    keys = ("run_id", "situation", "family", "algorithm", "behaviour", "seed", "targets", "complete",
            "collision", "ds_violations", "min_distance_nm", "final_deviation_nm", "path_length_nm",
            "time_lost_s", "decisions", "wall_time_s")
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=keys, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for r in records:
        writer.writerow({k: r.get(k) for k in keys})
    return buffer.getvalue()


# -- figures ---------------------------------------------------------------------------------------
def _grouped_bars(ax, table, behaviours, algorithms, key, scale=1.0, ylabel=""):
    width = 0.8 / len(algorithms)
    x = np.arange(len(behaviours))
    cells = {(c["behaviour"], c["algorithm"]): c for c in table}
    for i, algorithm in enumerate(algorithms):
        values = [scale * cells[(b, algorithm)][key] for b in behaviours]
        ax.bar(x + (i - (len(algorithms) - 1) / 2) * width, np.nan_to_num(values), width,
               color=ALGORITHM_COLOURS.get(algorithm), label=algorithm)
    ax.set_xticks(x, behaviours)
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)
    ax.legend()


def write_figures(out: Path, records, table, behaviours, algorithms) -> list[Path]:
    paths = [out / name for name in FIGURES]
    fig, axes = new_figure(1, 2, figsize=(11, 4))
    _grouped_bars(axes[0], table, behaviours, algorithms, "violation_rate", 100.0, "runs violating D_s (%)")
    _grouped_bars(axes[1], table, behaviours, algorithms, "collision_rate", 100.0,
                  "runs with a collision, < 0.1 nm (%)")
    fig.suptitle("Safety of G and NG per target behaviour")
    save_figure(fig, paths[0])

    fig, ax = new_figure(figsize=(11, 4.5))
    done = _complete(records)
    positions, data, colours = [], [], []
    for i, behaviour in enumerate(behaviours):
        for j, algorithm in enumerate(algorithms):
            values = [r["min_distance_nm"] for r in done
                      if r["behaviour"] == behaviour and r["algorithm"] == algorithm]
            positions.append(i + (j - (len(algorithms) - 1) / 2) * 0.35)
            data.append(values or [math.nan])
            colours.append(ALGORITHM_COLOURS.get(algorithm))
    parts = ax.boxplot(data, positions=positions, widths=0.3, patch_artist=True, showfliers=True)
    for patch, colour in zip(parts["boxes"], colours):
        patch.set_facecolor(colour)
        patch.set_alpha(0.6)
    safe = {r.get("safe_distance_nm") for r in records} - {None}
    ax.axhline(1.0 if not safe else min(safe), color="0.3", ls="--", lw=0.8, label="D_s")
    ax.axhline(0.1, color="k", ls=":", lw=0.8, label="collision, 0.1 nm")
    ax.set_xticks(range(len(behaviours)), behaviours)
    ax.set_ylabel("minimum distance (nm)")
    ax.set_title("Minimum own–target distance per run (" + ", ".join(
        f"{a} {ALGORITHM_COLOURS.get(a, '').replace('tab:', '')}" for a in algorithms) + ")")
    ax.legend(loc="upper right")
    ax.grid(axis="y", alpha=0.3)
    save_figure(fig, paths[1])

    fig, axes = new_figure(1, 2, figsize=(11, 4))
    _grouped_bars(axes[0], table, behaviours, algorithms, "final_deviation_mean_nm", 1.0,
                  "mean final deviation (nm)")
    _grouped_bars(axes[1], table, behaviours, algorithms, "time_lost_mean_s", 1.0 / 60.0,
                  "mean time lost (min)")
    fig.suptitle("What the safety costs")
    save_figure(fig, paths[2])
    return paths


# -- the report ------------------------------------------------------------------------------------
def _spread(cell: dict, rate: str) -> str:
    """``; seeds 1.2-3.4 %`` when the cell has more than one seed."""
    if cell.get("seeds", 1) < 2:
        return ""
    lo, hi = cell[f"{rate}_rate_clear_start_seed_min"], cell[f"{rate}_rate_clear_start_seed_max"]
    return f"; {cell['seeds']} seeds {_pct(lo)}–{_pct(hi)}"


def _markdown_table(table) -> list[str]:
    lines = ["| behaviour | algorithm | runs | D_s violated (clear start) | collisions (clear start) | min dist. mean / p5 / min (nm) | "
             "final dev. (nm) | path (nm) | time lost (min) | COLREG compliant | "
             + " | ".join(label for _, label in CHECKS) + " |",
             "|" + "---|" * (10 + len(CHECKS))]
    for c in table:
        checks = " | ".join(f"{_pct(c[f'{key}_rate'])} of {c[f'{key}_applicable']}" for key, _ in CHECKS)
        lines.append(
            f"| {c['behaviour']} | {c['algorithm']} | {c['complete']}/{c['runs']} | {_pct(c['violation_rate'])} "
            f"({_pct(c['violation_rate_clear_start'])}{_spread(c, 'violation')}) | {_pct(c['collision_rate'])} "
            f"({_pct(c['collision_rate_clear_start'])}{_spread(c, 'collision')}) | {_num(c['min_distance_mean_nm'])} / {_num(c['min_distance_p05_nm'])} / "
            f"{_num(c['min_distance_min_nm'])} | {_num(c['final_deviation_mean_nm'])} | "
            f"{_num(c['path_length_mean_nm'], 1)} | {_num(c['time_lost_mean_s'] / 60.0, 1)} | "
            f"{_pct(c['colregs_compliance_rate'])} of {c['colregs_assessed']} | {checks} |")
    return lines


def _family_table(records, behaviours, algorithms) -> list[str]:
    families = sorted({r["family"] for r in records})
    head = " | ".join(f"{b} {a}" for b in behaviours for a in algorithms)
    lines = [f"| family (situations) | {head} |", "|" + "---|" * (1 + len(behaviours) * len(algorithms))]
    done = _complete(records)
    for family in families:
        cells = []
        for b in behaviours:
            for a in algorithms:
                rs = [r for r in done if r["family"] == family and r["behaviour"] == b and r["algorithm"] == a]
                cells.append(_pct(_rate(r["ds_violations"] > 0 for r in rs)))
        count = len({r["situation"] for r in records if r["family"] == family})
        lines.append(f"| {family} ({count}) | " + " | ".join(cells) + " |")
    return lines


def _action_space_of(algorithm: str) -> str | None:
    """The action space in an algorithm label ("G-colregs" -> "colregs"; "G" -> None)."""
    return None if "-" not in algorithm else algorithm.split("-", 1)[1]


def _oracle_index(oracles) -> dict:
    """Oracle records by (situation, behaviour, seed, action space)."""
    return {(o["situation"], o["behaviour"], o.get("seed"), o.get("action_space")): o for o in oracles}


def _oracle_of(index: dict, run: dict) -> dict | None:
    """The oracle judging ``run``: of its seed (random targets), else of every seed; None if none."""
    space = _action_space_of(run["algorithm"])
    return index.get((run["situation"], run["behaviour"], run.get("seed"), space),
                     index.get((run["situation"], run["behaviour"], None, space)))


def oracle_table(records, oracles, behaviours, algorithms, clear_start: set | None = None) -> list[dict]:
    """Per (behaviour with an oracle, algorithm): the D_s violations in situations the oracle can
    keep clear (the controller's fault) and in those it cannot (the action space's).

    An oracle record with a ``seed`` (random targets) judges the runs of that seed only; one
    without judges every seed. ``situations`` and ``oracle_keeps_clear`` count oracle records
    (situations, or situation-seeds)."""
    index = _oracle_index(oracles)
    keeps = {key: bool(o["keeps_clear"]) for key, o in index.items()}

    def oracle_of(run):
        oracle = _oracle_of(index, run)
        return None if oracle is None else bool(oracle["keeps_clear"])

    rows = []
    for behaviour in behaviours:
        for algorithm in algorithms:
            space = _action_space_of(algorithm)
            units = {(s, seed) for s, b, seed, a in keeps if b == behaviour and a == space
                     and (clear_start is None or s in clear_start)}
            if not units:
                continue
            runs = [r for r in _complete(records) if r["behaviour"] == behaviour
                    and r["algorithm"] == algorithm and oracle_of(r) is not None
                    and (clear_start is None or r["situation"] in clear_start)]
            fault = [r for r in runs if oracle_of(r)]
            beyond = [r for r in runs if not oracle_of(r)]
            rows.append({"behaviour": behaviour, "algorithm": algorithm, "situations": len(units),
                         "oracle_keeps_clear": sum(keeps[(s, behaviour, seed, space)] for s, seed in units),
                         "runs": len(runs),
                         "violations_oracle_clear": sum(r["ds_violations"] > 0 for r in fault),
                         "runs_oracle_clear": len(fault),
                         "violations_oracle_not_clear": sum(r["ds_violations"] > 0 for r in beyond),
                         "runs_oracle_not_clear": len(beyond),
                         "controller_faults": sorted({f"{r['situation']} (seed {r.get('seed', 1)})"
                                                      for r in fault if r["ds_violations"] > 0})})
    return rows


#: The behaviour whose targets move as the passing bound assumes (constant velocity).
BOUND_BEHAVIOUR = "keep-course"


def passing_bound_table(records, bounds: dict, safe_distance_nm: float, algorithms,
                        clear_start: set | None = None) -> list[dict]:
    """Per algorithm, with course-keeping targets: the D_s violations in the situations some
    own manoeuvre could keep clear and in those none can (``bounds``: situation -> the most any
    own-ship path keeps, nm, :func:`navgame.orchestration.studies.oracle.passing_bound_nm`).

    >>> runs = [{"situation": s, "behaviour": "keep-course", "algorithm": "G", "seed": seed,
    ...          "complete": True, "min_distance_nm": d, "ds_violations": int(d < 1.0)}
    ...         for s, seed, d in (("a", 1, 0.9), ("a", 2, 1.1), ("b", 1, 0.8), ("b", 2, 0.9))]
    >>> row, = passing_bound_table(runs, {"a": 1.2, "b": 0.95}, 1.0, ["G"])
    >>> row["situations_unclearable"], row["violations_clearable"], row["runs_clearable"]
    (1, 1, 2)
    >>> row["violation_rate_clearable_seed_min"], row["violation_rate_clearable_seed_max"]
    (0.0, 1.0)
    """
    names = {s for s in bounds if clear_start is None or s in clear_start}
    unclearable = sorted(s for s in names if bounds[s] < safe_distance_nm)
    rows = []
    for algorithm in algorithms:
        runs = [r for r in _complete(records) if r["behaviour"] == BOUND_BEHAVIOUR
                and r["algorithm"] == algorithm and r["situation"] in names]
        if not runs:
            continue
        clearable = [r for r in runs if r["situation"] not in unclearable]
        beyond = [r for r in runs if r["situation"] in unclearable]
        per_seed = [_rate(r["ds_violations"] > 0 for r in clearable if r.get("seed", 1) == seed)
                    for seed in sorted({r.get("seed", 1) for r in clearable})]
        rows.append({"behaviour": BOUND_BEHAVIOUR, "algorithm": algorithm,
                     "situations": len({r["situation"] for r in runs}),
                     "situations_unclearable": len({r["situation"] for r in beyond}),
                     "violations_clearable": sum(r["ds_violations"] > 0 for r in clearable),
                     "runs_clearable": len(clearable),
                     "violation_rate_clearable": _rate(r["ds_violations"] > 0 for r in clearable),
                     "violation_rate_clearable_seed_min": min(per_seed, default=math.nan),
                     "violation_rate_clearable_seed_max": max(per_seed, default=math.nan),
                     "violations_unclearable": sum(r["ds_violations"] > 0 for r in beyond),
                     "runs_unclearable": len(beyond),
                     "unclearable": [f"{s} ({bounds[s]:.3f} nm)" for s in unclearable
                                     if any(r["situation"] == s for r in beyond)]})
    return rows


def _passing_bound_lines(rows) -> list[str]:
    lines = ["| behaviour | algorithm | situations (clear start) | no manoeuvre keeps D_s | "
             "D_s violated where some manoeuvre could keep it (seed spread) | where none can |",
             "|---|---|---|---|---|---|"]
    for o in rows:
        lines.append(f"| {o['behaviour']} | {o['algorithm']} | {o['situations']} | "
                     f"{o['situations_unclearable']} | {o['violations_clearable']} of {o['runs_clearable']}, "
                     f"{_pct(o['violation_rate_clearable'])} ({_pct(o['violation_rate_clearable_seed_min'])}–"
                     f"{_pct(o['violation_rate_clearable_seed_max'])}) | "
                     f"{o['violations_unclearable']} of {o['runs_unclearable']} |")
    named = sorted({s for o in rows for s in o["unclearable"]})
    if named:
        lines += ["", "Situations no manoeuvre of the own ship keeps clear (the bound from the "
                  "oracle's start): " + "; ".join(f"`{s}`" for s in named) + "."]
    return lines


#: The COLREG checks a turn to port fails, whose failures the no-port oracle can excuse.
PORT_CHECKS = ("starboard_when_give_way", "no_port_for_starboard_bow", "no_port_for_port_side")


def no_port_keeps_clear(oracle: dict, safe_distance_nm: float) -> bool:
    """Whether some constant own strategy of the oracle that does not turn to port (alteration
    >= 0, any speed) passes every target at ``safe_distance_nm`` or more; its keys are
    ``"30"``, ``"-10@50%"`` (:func:`navgame.orchestration.studies.oracle.oracle_record`)."""
    distances = oracle.get("min_distance_by_alteration_nm") or {}
    return any(not key.startswith("-") and value >= safe_distance_nm - 1e-9
               for key, value in distances.items())


def compliance_oracle_table(records, oracles, behaviours, algorithms, clear_start: set | None = None) -> list[dict]:
    """Per (behaviour with an oracle, ``-colregs`` algorithm) and check of :data:`PORT_CHECKS`:
    the runs that failed it, split by whether a constant strategy that never turns to port keeps
    D_s against the targets as they actually move (:func:`no_port_keeps_clear`). Where one does,
    the port turn was not needed (the controller's fault); where none does, it may be Rule 2(b)
    (safety before the Rules), though a smarter sequence might still have complied."""
    index = _oracle_index(oracles)
    rows = []
    for behaviour in behaviours:
        for algorithm in algorithms:
            if _action_space_of(algorithm) is None:
                continue
            runs = []
            for r in _complete(records):
                if r["behaviour"] != behaviour or r["algorithm"] != algorithm or not r.get("colregs") \
                        or (clear_start is not None and r["situation"] not in clear_start):
                    continue
                oracle = _oracle_of(index, r)
                if oracle is not None:
                    runs.append((r, no_port_keeps_clear(oracle, r.get("safe_distance_nm", 1.0))))
            if not runs:
                continue
            for check in PORT_CHECKS:
                # run files from before a check was added lack it: not applicable there
                counts = [r["colregs"].get(check, {"applicable": 0, "passed": 0}) for r, _ in runs]
                failed = [(r, clear) for (r, clear), c in zip(runs, counts) if c["passed"] < c["applicable"]]
                rows.append({"behaviour": behaviour, "algorithm": algorithm, "check": check,
                             "runs_applicable": sum(c["applicable"] > 0 for c in counts),
                             "runs_failed": len(failed),
                             "failed_no_port_clear": sum(clear for _, clear in failed),
                             "failed_no_port_not_clear": sum(not clear for _, clear in failed),
                             "controller_faults": sorted({f"{r['situation']} (seed {r.get('seed', 1)})"
                                                          for r, clear in failed if clear})})
    return rows


def _compliance_oracle_lines(rows) -> list[str]:
    names = dict(CHECKS)
    lines = ["| behaviour | algorithm | check | runs where it applies | runs failing it | of those, a no-port strategy keeps D_s (controller) | none does (Rule 2(b)) |",
             "|---|---|---|---|---|---|---|"]
    for o in rows:
        lines.append(f"| {o['behaviour']} | {o['algorithm']} | {names.get(o['check'], o['check'])} | "
                     f"{o['runs_applicable']} | {o['runs_failed']} | {o['failed_no_port_clear']} | "
                     f"{o['failed_no_port_not_clear']} |")
    faults = sorted({(o["behaviour"], o["algorithm"], f) for o in rows for f in o["controller_faults"]})
    if faults:
        lines += ["", "Runs turning to port where a no-port strategy keeps D_s: "
                  + "; ".join(f"{a} under {b}: `{f}`" for b, a, f in faults[:40])
                  + (f" (and {len(faults) - 40} more)" if len(faults) > 40 else "") + "."]
    return lines


def _oracle_lines(rows) -> list[str]:
    lines = ["| behaviour | algorithm | situations, per seed for random targets (clear start) | oracle keeps D_s | runs violating D_s where the oracle keeps it (controller) | where it cannot (action space) |",
             "|---|---|---|---|---|---|"]
    for o in rows:
        lines.append(f"| {o['behaviour']} | {o['algorithm']} | {o['situations']} | {o['oracle_keeps_clear']} | "
                     f"{o['violations_oracle_clear']} of {o['runs_oracle_clear']} | "
                     f"{o['violations_oracle_not_clear']} of {o['runs_oracle_not_clear']} |")
    faults = [(o["behaviour"], o["algorithm"], f) for o in rows for f in o["controller_faults"]]
    if faults:
        lines += ["", "Runs violating D_s where the oracle keeps it: "
                  + "; ".join(f"{a} under {b}: `{f}`" for b, a, f in faults[:40])
                  + (f" (and {len(faults) - 40} more)" if len(faults) > 40 else "") + "."]
    return lines


def _oracle_start(oracles) -> str:
    """The oracles' start time(s) in seconds, as text (``"60"``, or ``"0/60"`` when mixed)."""
    return "/".join(f"{t:g}" for t in sorted({float(o.get("start_time_s", 0.0)) for o in oracles}))


def _write_rows_csv(path: Path, rows, listed: str) -> None:
    """A report table's rows as CSV, without its ``listed`` column (a list of run names)."""
    atomic_write_text(path, table_csv([{k: v for k, v in o.items() if k != listed} for o in rows]))


def write_report(out: Path, records, meta: dict, oracles=()) -> Path:
    """``table.csv``, ``runs.csv``, the figures and ``BENCHMARK.md`` in ``out``."""
    out = Path(out)
    config = meta["config"]
    behaviours = [b for b in config["behaviours"]]
    algorithms = [a if r == "article" else f"{a}-{r}" for r in config.get("rules", ["article"])
                  for a in config["algorithms"]]
    starts = meta.get("initial_min_range_nm")
    safe = config.get("safe_distance_nm", 1.0)
    clear_start = None if starts is None else {name for name, d in starts.items() if d >= safe}
    table = aggregate_table(records, behaviours, algorithms, clear_start)
    label_pairs = _label_pairs(algorithms)
    pairs = {labels: {b: paired(records, b, labels) for b in behaviours} for labels in label_pairs}
    atomic_write_text(out / "table.csv", table_csv(table))
    atomic_write_text(out / "runs.csv", runs_csv(records))
    figures = write_figures(out, records, table, behaviours, algorithms) if _complete(records) else []
    lines = [
        "# Encounter benchmark: game (G) against non-game (NG) control per target behaviour", "",
        f"Generated by `navgame benchmark` ({meta['label']} set): {meta['situations']} situations "
        f"({', '.join(meta['families'])}) × {len(algorithms)} algorithms × {len(behaviours)} target "
        f"behaviours = {meta['runs']} runs ({meta['executed']} run now, {meta['reused']} reused, "
        f"{len(meta['failures'])} failed or incomplete) in {meta['wall_time_s']:.0f} s "
        f"({meta['workers'] or 'scheduler'} Dask workers, {config['engine']} engine"
        + (", report rebuilt from the run files" if meta.get("report_only") else "")
        + (f"; runs made by navgame code {', '.join(meta['run_codes'])}" if meta.get("run_codes")
           and meta["run_codes"] != ["None"] else "") + ").", "",
        f"Own ship control for every run: strategy set {config['strategy_set']}, D_s "
        f"{config['safe_distance_nm']} nm (+{config['safe_distance_margin_nm']} nm margin on predicted "
        f"CPAs), T_s {config['safe_time_min']} min, t_s {config['decision_period_s']} s, decision horizon "
        f"{config['decision_horizon_min']} min, G's hedge at level 1 `{config.get('hedge', 'game')}`, fallback (b) `{config.get('fallback', 'game')}`, "
        f"horizon scope `{config.get('horizon_scope', 'pair')}`, "
        f"seeds {', '.join(map(str, config.get('seeds', [1])))}. A collision is a closest approach below 0.1 nm; a "
        "D_s violation a target passed closer than D_s. Final deviation is the own ship's cross-track "
        "distance from its initial course line at the end. "
        + ("With the article's rules the ships keep their speed (the controllers alter course "
           "only), so the path length is the same for every run of a situation (speed × run "
           "time). " if algorithms == [a for a in config["algorithms"]] else
           f"With colregs rules the own ship also changes speed and alters to either side "
           f"(strategy set `{config.get('colregs_strategy_set', 'colregs')}`). ")
        + "The cost of a detour is the time lost: the time the own "
        "ship would need, at its initial speed, to make good along its initial course line the "
        "distance it fell behind a ship that never altered.", "",
        "## What the numbers show", ""]
    found = [text for labels in label_pairs for text in findings(table, pairs[labels], labels)]
    if not found and not label_pairs and _complete(records):   # one controller: nothing to pair
        found = ["one controller per rules only (no G-NG pair to compare): see the tables below"]
    lines += [f"- {text}" for text in found] or ["- (no complete runs)"]
    lines += ["", "## Per behaviour and algorithm", ""] + _markdown_table(table)
    if clear_start is not None:
        lines += ["", f"In parentheses: over the {len(clear_start)} of {len(starts)} situations whose "
                  "targets all start at least D_s away (the others violate D_s at t = 0)."]
    oracle_rows = oracle_table(records, oracles, behaviours, algorithms, clear_start)
    if oracle_rows:
        lines += ["", "## The oracle: the controller's fault or the action space's", "",
                  "For each situation (clear start) the oracle runs every constant own alteration of "
                  f"strategy set {config['strategy_set']}"
                  + ("" if "colregs" not in config.get("rules", ["article"]) else
                     f" (for the -colregs controllers every constant alteration and speed of the "
                     f"`{config.get('colregs_strategy_set', 'colregs')}` action space)")
                  + f" from t = {_oracle_start(oracles)} s, with perfect "
                  "information, against the targets as they actually move (their behaviour components "
                  "react to it), and keeps the largest smallest distance, a closest approach still to "
                  "come at the end of the run included (`navgame.orchestration.studies.oracle`). A violation in "
                  "a situation the oracle keeps clear of D_s is the controller's fault; one it "
                  "cannot is the action space's (constant alterations only: a smarter sequence might "
                  "still do better, so this counts the action space's share generously).", ""]
        lines += _oracle_lines(oracle_rows)
        _write_rows_csv(out / "oracle.csv", oracle_rows, "controller_faults")
    bounds = meta.get("passing_bound_nm")
    bound_rows = [] if bounds is None else passing_bound_table(records, bounds, safe, algorithms, clear_start)
    if bound_rows:
        lines += ["", "## What no manoeuvre can keep clear (course-keeping targets)", "",
                  "For each situation, the most any path of the own ship keeps from targets that "
                  "keep course and speed, the own ship at most at its initial speed, free to turn "
                  "and change speed at once, from the oracle's start at t = "
                  f"{meta.get('passing_bound_start_s', 0.0):g} s (`navgame.models.reachability`: exact "
                  "for one target, an upper bound for several; the ship's own turning and speed "
                  "dynamics only lower it). Where it is below D_s, no controller and no action "
                  "space keeps the situation clear: only the other ship can.", ""]
        lines += _passing_bound_lines(bound_rows)
        _write_rows_csv(out / "passing_bound.csv", bound_rows, "unclearable")
    compliance_rows = compliance_oracle_table(records, oracles, behaviours, algorithms, clear_start)
    if compliance_rows:
        lines += ["", "## Turns to port: the controller's fault or Rule 2(b)", "",
                  "A run fails a check below when the own ship turned to port for a ship it had to "
                  "give way to, or for a ship on its starboard bow. Of those runs: whether some "
                  "constant strategy of the oracle above that never turns to port (any speed) keeps "
                  "D_s against the targets as they actually move. Where one does, the port turn was "
                  "not needed to keep D_s; where none does, safety may have required it (Rule 2(b)), "
                  "though a smarter sequence of actions might still have complied.", ""]
        lines += _compliance_oracle_lines(compliance_rows)
        _write_rows_csv(out / "compliance_oracle.csv", compliance_rows, "controller_faults")
    lines += ["", "COLREG checks are of the own ship towards each target whose encounter was assessed "
              "(risk of collision within the assessment range; `navgame.models.compliance.assess_colregs`): "
              "rate passed of applicable.", "",
              "## D_s violation rate per situation family", ""] + _family_table(records, behaviours, algorithms)
    if figures:
        lines += ["", "## Figures", ""] + [f"![{p.stem}]({p.name})" for p in figures]
    if meta["failures"]:
        lines += ["", "## Failed or incomplete runs", ""]
        lines += [f"- `{rid}`: {why}" for rid, why in sorted(meta["failures"].items())]
    lines += ["", "Per-run values: `runs.csv` and `runs/*.json`; the aggregate: `table.csv`.", ""]
    path = out / "BENCHMARK.md"
    atomic_write_text(path, "\n".join(lines))
    return path
