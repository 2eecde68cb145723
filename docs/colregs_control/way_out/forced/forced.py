"""Which random-target violations of D_s a target's last manoeuvre forced.

    python docs/colregs_control/way_out/forced/forced.py run ALG OUT.csv RUNS.csv [RUNS.csv ...]
    python docs/colregs_control/way_out/forced/forced.py summary G.csv NG.csv

``run`` reruns (inprocess) every random-target run of ``ALG``-colregs that the benchmark's
``RUNS.csv`` files (``navgame benchmark --rules colregs``) have inside D_s, checks that the rerun
comes as close as recorded, and takes the target that came closest. From its true track it finds her last manoeuvre before the closest approach (the last
sample where her course differs from that at the approach by more than 2 deg or her speed by
more than 0.1 m/s; the manoeuvre starts where her velocity last stood still before that). It then
asks :func:`navgame.models.reachability.best_passing_distance` what any own path at up to the own
ship's initial speed, free to change velocity at once, could still keep from her on her final
velocity: from the true positions at the manoeuvre's start, once it has settled, and 60, 120 and
180 s after its start (a controller that needs that long to see a manoeuvre, on the path the own
ship actually sailed until then). Below D_s, no causal controller at that position could have
kept D_s after her manoeuvre; it could only have been elsewhere before it.

``summary`` prints, per reaction time, how the violations split.
"""
import csv
import math
import sys
import tempfile

import numpy as np

DS_NM = 1.0
REACTIONS_S = (60, 120, 180)


def violations(alg, paths):
    for path in paths:
        for r in csv.DictReader(open(path)):
            if r["behaviour"] == "random" and r["algorithm"] == f"{alg}-colregs" and float(r["min_distance_nm"]) < DS_NM:
                yield r["situation"], int(r["seed"]), float(r["min_distance_nm"])


def last_manoeuvre(t, north, east, closest):
    """Sample indices (start, settled) of her last change of velocity before ``closest``."""
    vn, ve = np.gradient(north, t), np.gradient(east, t)
    course, speed = np.degrees(np.arctan2(ve, vn)), np.hypot(vn, ve)
    turned = np.abs((course[:closest + 1] - course[closest] + 180.0) % 360.0 - 180.0) > 2.0
    changed = np.flatnonzero(turned | (np.abs(speed[:closest + 1] - speed[closest]) > 0.1))
    settled = int(changed[-1]) + 1 if changed.size else 0
    start = settled
    while start > 0 and (abs((course[start] - course[start - 1] + 180.0) % 360.0 - 180.0) > 0.01
                         or abs(speed[start] - speed[start - 1]) > 0.001):
        start -= 1
    return start, settled, (vn[closest], ve[closest])


def run(alg, out, paths):
    from navgame.models.reachability import best_passing_distance
    from navgame.orchestration.runs.run import RunOptions, run_scenario
    from navgame.orchestration.scenario.model import scenario_from_dict
    from navgame.orchestration.studies.benchmark import BenchmarkConfig, benchmark_scenario
    from navgame.orchestration.studies.encounters import standard_situations
    situations = {s.name: s for s in standard_situations()}
    rows = []
    for name, seed, recorded in violations(alg, paths):
        data = benchmark_scenario(situations[name].data, BenchmarkConfig(rules=("colregs",)), alg, "random",
                                  name, seed, "colregs")
        with tempfile.TemporaryDirectory() as tmp:
            run_scenario(scenario_from_dict(data, name), name, tmp, RunOptions(engine="inprocess", progress=False),
                         overwrite=True)
            ts = list(csv.DictReader(open(f"{tmp}/timeseries.csv")))
        t = np.array([float(r["time"]) for r in ts])
        own_n, own_e = (np.array([float(r[f"own.{c}"]) for r in ts]) for c in ("north", "east"))
        own_speed = float(ts[0]["own.speed_over_ground"])
        closest = None
        for k in sorted({c[:-6] for c in ts[0] if c.endswith(".north") and not c.startswith(("own", "tracker"))}):
            n, e = (np.array([float(r[f"{k}.{c}"]) for r in ts]) for c in ("north", "east"))
            i = int(np.argmin(np.hypot(n - own_n, e - own_e)))
            d = math.hypot(n[i] - own_n[i], e[i] - own_e[i])
            if closest is None or d < closest[0]:
                closest = (d, k, i, n, e)
        d, k, i, n, e = closest
        if abs(d / 1852.0 - recorded) > 1e-3:
            sys.exit(f"{name} s{seed}: the rerun came to {d / 1852.0:.4f} nm, the benchmark recorded {recorded:.4f}")
        start, settled, (vn, ve) = last_manoeuvre(t, n, e, i)

        def bound_at(time_s):
            j = min(int(np.searchsorted(t, time_s)), i)
            return best_passing_distance(n[j] - own_n[j], e[j] - own_e[j], vn, ve, own_speed) / 1852.0

        row = dict(situation=name, seed=seed, algorithm=alg, min_distance_nm=round(d / 1852.0, 4),
                   recorded_nm=recorded, target=k, t_closest=t[i], t_start=t[start], t_settled=t[settled],
                   range_at_start_nm=round(math.hypot(n[start] - own_n[start], e[start] - own_e[start]) / 1852.0, 3),
                   bound_start_nm=round(bound_at(t[start]), 4), bound_settled_nm=round(bound_at(t[settled]), 4))
        row.update({f"bound_start_plus_{r}s_nm": round(bound_at(t[start] + r), 4) for r in REACTIONS_S})
        rows.append(row)
        print(row, flush=True)
    with open(out, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def summary(paths):
    for column in ["start", "settled"] + [f"start_plus_{r}s" for r in REACTIONS_S]:
        parts = []
        for path in paths:
            rows = list(csv.DictReader(open(path)))
            kept = [r for r in rows if float(r["t_settled"]) == 0.0]
            manoeuvred = [r for r in rows if float(r["t_settled"]) > 0.0]
            forced = [r for r in manoeuvred if float(r[f"bound_{column}_nm"]) < DS_NM]
            parts.append(f"{rows[0]['algorithm']}: {len(rows)} = {len(kept)} she kept course + {len(forced)} forced"
                         f" + {len(manoeuvred) - len(forced)} not forced")
        print(f"bound at {column:15s} " + " | ".join(parts))


if __name__ == "__main__":
    if sys.argv[1:2] == ["run"]:
        run(sys.argv[2], sys.argv[3], sys.argv[4:])
    elif sys.argv[1:2] == ["summary"]:
        summary(sys.argv[2:])
    else:
        sys.exit(__doc__)
