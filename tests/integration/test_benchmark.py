"""The encounter benchmark through the real CLI on its reduced (CI) set: a local Dask cluster on
loopback, every run written once, a restart that reuses every run file, the report's tables and
figures, and bad options refused with exit status 2."""
from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys

import pytest

from navgame.models.behaviour import BEHAVIOURS
from navgame.orchestration.studies.encounters import reduced_set

NAVGAME = [sys.executable, "-m", "navgame.orchestration.cli"]


def _navgame(*args, timeout=900):
    return subprocess.run(NAVGAME + list(args), capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def benchmark_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "reduced"
    result = _navgame("benchmark", "--set", "reduced", "--out", str(out), "--workers", "2", "--no-progress")
    assert result.returncode == 0, result.stderr[-3000:]
    return out, result


def test_every_run_of_the_reduced_set_is_written_once(benchmark_dir):
    out, result = benchmark_dir
    situations = reduced_set()
    expected = {f"{s.name}__{a}__{b}__s1" for s in situations for a in ("G", "NG") for b in BEHAVIOURS}
    assert {p.stem for p in (out / "runs").glob("*.json")} == expected
    rows = list(csv.DictReader((out / "runs.csv").open()))
    assert {r["run_id"] for r in rows} == expected and len(rows) == len(expected)
    assert all(r["complete"] == "True" for r in rows)
    assert f"{len(expected)} runs (0 reused, {len(expected)} run now)" in result.stdout
    assert {s.family for s in situations} >= {"head-on", "crossing-give-way", "crossing-stand-on",
                                              "overtaking", "overtaken", "multi-ship", "trafficgen"}
    # one oracle per situation under the course-keeping and the COLREG-following targets
    oracles = {p.stem for p in (out / "oracle").glob("*.json")}
    assert oracles == {f"{s.name}__oracle__{b}" for s in situations for b in ("keep-course", "colregs")}


def test_the_oracle_splits_the_violations_between_controller_and_action_space(benchmark_dir):
    out, _ = benchmark_dir
    text = (out / "BENCHMARK.md").read_text()
    assert "## The oracle: the controller's fault or the action space's" in text
    rows = list(csv.DictReader((out / "oracle.csv").open()))
    assert {(r["behaviour"], r["algorithm"]) for r in rows} == {
        (b, a) for b in ("keep-course", "colregs") for a in ("G", "NG")}
    for r in rows:
        assert int(r["runs_oracle_clear"]) + int(r["runs_oracle_not_clear"]) == int(r["runs"])
        assert int(r["oracle_keeps_clear"]) <= int(r["situations"])
    records = [json.loads(p.read_text()) for p in (out / "oracle").glob("*.json")]
    for o in records:
        by_alteration = o["min_distance_by_alteration_nm"]
        assert o["best_min_distance_nm"] == pytest.approx(max(by_alteration.values()))
        assert o["keeps_clear"] == (o["best_min_distance_nm"] >= 1.0)


def test_no_oracle_candidate_keeps_more_than_the_passing_bound(benchmark_dir):
    # the bound (any own path, instant turns) caps what the oracle's real turns reach against
    # course-keeping targets; the report counts the violations on either side of it
    out, _ = benchmark_dir
    meta = json.loads((out / "benchmark.json").read_text())
    bounds = meta["passing_bound_nm"]
    kept = [json.loads(p.read_text()) for p in (out / "oracle").glob("*__keep-course.json")]
    assert kept and all(o["best_min_distance_nm"] <= bounds[o["situation"]] + 1e-9 for o in kept)
    rows = list(csv.DictReader((out / "passing_bound.csv").open()))
    assert {r["algorithm"] for r in rows} == {"G", "NG"}
    for r in rows:
        assert int(r["runs_clearable"]) + int(r["runs_unclearable"]) > 0
    assert "## What no manoeuvre can keep clear (course-keeping targets)" in (out / "BENCHMARK.md").read_text()


def test_run_records_hold_the_metrics_and_the_behaviours_acted(benchmark_dir):
    out, _ = benchmark_dir
    records = [json.loads(p.read_text()) for p in sorted((out / "runs").glob("*.json"))]
    for r in records:
        assert r["min_distance_nm"] > 0.0 and r["path_length_nm"] > 0.0
        assert r["collision"] == (r["min_distance_nm"] < 0.1)
        assert r["ds_violations"] == sum(d < r["safe_distance_nm"] for d in r["min_distance_by_target_nm"])
        assert set(r["colregs"]) >= {"starboard_when_give_way", "no_port_for_starboard_bow", "stood_on"}
    # a head-on give-way own ship under keep-course targets: assessed, and it turned to starboard
    head_on = next(r for r in records if r["family"] == "head-on" and r["behaviour"] == "keep-course"
                   and r["algorithm"] == "NG")
    assert head_on["colregs"]["assessed"] >= 1
    assert head_on["colregs"]["starboard_when_give_way"] == {"applicable": 1, "passed": 1}
    # the adversarial targets really changed the outcome against keep-course targets
    def mins(behaviour):
        return [r["min_distance_nm"] for r in sorted(records, key=lambda r: r["run_id"])
                if r["behaviour"] == behaviour]
    assert mins("adversarial") != mins("keep-course")
    assert sum(mins("adversarial")) < sum(mins("keep-course"))


def test_a_report_of_one_controller_says_there_is_no_pair_to_compare(benchmark_dir, tmp_path):
    # its runs are complete: "(no complete runs)" was wrong for a G-only benchmark
    out, _ = benchmark_dir
    only_g = tmp_path / "only_g"
    shutil.copytree(out, only_g)
    result = _navgame("benchmark", "--set", "reduced", "--algorithms", "G", "--out", str(only_g),
                      "--report-only", "--no-progress")
    assert result.returncode == 0, result.stderr[-3000:]
    text = (only_g / "BENCHMARK.md").read_text()
    assert "no G-NG pair to compare" in text and "(no complete runs)" not in text
    assert "no G-NG pair to compare" not in (out / "BENCHMARK.md").read_text()


def test_the_report_has_the_table_findings_and_figures(benchmark_dir):
    out, _ = benchmark_dir
    text = (out / "BENCHMARK.md").read_text()
    for behaviour in BEHAVIOURS:
        assert f"| {behaviour} | G |" in text and f"| {behaviour} | NG |" in text
        assert f"**{behaviour}**:" in text
    assert "## D_s violation rate per situation family" in text
    for name in ("figure_safety.png", "figure_min_distance.png", "figure_cost.png"):
        assert (out / name).stat().st_size > 10_000 and f"]({name})" in text
    table = list(csv.DictReader((out / "table.csv").open()))
    assert len(table) == 2 * len(BEHAVIOURS)
    assert json.loads((out / "benchmark.json").read_text())["runs"] == 2 * len(BEHAVIOURS) * len(reduced_set())


def test_a_restart_reuses_every_run(benchmark_dir):
    out, _ = benchmark_dir
    before = {p.name: p.read_bytes() for p in (out / "runs").glob("*.json")}
    result = _navgame("benchmark", "--set", "reduced", "--out", str(out), "--no-progress")
    assert result.returncode == 0, result.stderr[-2000:]
    assert f"({len(before)} reused, 0 run now)" in result.stdout
    assert {p.name: p.read_bytes() for p in (out / "runs").glob("*.json")} == before
    # a narrower invocation (one behaviour, a duplicate in the list) reuses its runs too
    result = _navgame("benchmark", "--set", "reduced", "--behaviours", "random,random", "--out",
                      str(out), "--no-progress")
    assert result.returncode == 0, result.stderr[-2000:]
    assert f"{2 * len(reduced_set())} runs ({2 * len(reduced_set())} reused, 0 run now)" in result.stdout
    # and so does a second seed: only its runs are new
    result = _navgame("benchmark", "--set", "reduced", "--behaviours", "keep-course", "--seeds", "1,2",
                      "--oracle", "none", "--out", str(out), "--no-progress")
    assert result.returncode == 0, result.stderr[-2000:]
    n = 2 * len(reduced_set())
    assert f"{2 * n} runs ({n} reused, {n} run now)" in result.stdout
    assert len(list((out / "runs").glob("*__s2.json"))) == n


def test_benchmark_seeds_take_ranges_as_navgame_seeds_does():
    from navgame.orchestration.cli.benchmark import _seeds
    assert _seeds(("1-3", "7")) == (1, 2, 3, 7)
    assert _seeds(("4",)) == (4,)


@pytest.mark.parametrize("args,needle", [
    (["--behaviours", "chase"], "--behaviours chase"),
    (["--algorithms", "G,XX"], "--algorithms"),
    (["--families", "submarine"], "--families submarine"),
    (["--workers", "0"], "--workers"),
    (["--set", "everything"], "--set"),
    (["--seeds", "1,x"], "--seeds"),
    (["--seeds", "1,1"], "--seeds"),
    (["--seeds", "1-3,2"], "--seeds"),
    (["--seeds", "3-1"], "--seeds"),
    (["--oracle", "chase"], "--oracle"),
    (["--hedge", "pray"], "--hedge"),
])
def test_bad_options_are_refused_with_exit_2(tmp_path, args, needle):
    out = tmp_path / "out"
    result = _navgame("benchmark", "--out", str(out), *args, timeout=120)
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert needle in result.stderr and "Traceback" not in result.stderr
    assert not out.exists()


def test_an_out_that_is_a_file_or_holds_other_things_is_refused(tmp_path):
    afile = tmp_path / "file"
    afile.write_text("keep me")
    other = tmp_path / "other"
    other.mkdir()
    (other / "mine.txt").write_text("keep me too")
    for out in (afile, other):
        result = _navgame("benchmark", "--set", "reduced", "--out", str(out), timeout=120)
        assert result.returncode == 2 and str(out) in result.stderr, result.stderr
    assert afile.read_text() == "keep me" and (other / "mine.txt").read_text() == "keep me too"
    assert sorted(p.name for p in other.iterdir()) == ["mine.txt"]


def test_the_fmu_engine_gives_the_inprocess_results(benchmark_dir, tmp_path):
    """The FMUs (through fmpy) reproduce the inprocess runs exactly, seeds of every size included."""
    out, _ = benchmark_dir
    fmu_out = tmp_path / "fmu"
    result = _navgame("benchmark", "--set", "reduced", "--families", "crossing-stand-on,trafficgen",
                      "--behaviours", "adversarial,random", "--engine", "fmu", "--out", str(fmu_out),
                      "--no-progress")
    assert result.returncode == 0, result.stderr[-3000:]
    fmu_runs = {p.stem: json.loads(p.read_text()) for p in (fmu_out / "runs").glob("*.json")}
    assert len(fmu_runs) == 2 * 2 * 2
    for run_id, record in fmu_runs.items():
        inproc = json.loads((out / "runs" / f"{run_id}.json").read_text())
        assert record["engine"] == "fmu" and inproc["engine"] == "inprocess"
        for key in ("min_distance_by_target_nm", "final_deviation_nm", "time_lost_s", "colregs", "decisions"):
            assert record[key] == inproc[key], (run_id, key)
