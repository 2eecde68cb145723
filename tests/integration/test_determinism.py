"""Determinism through the real CLI (issue 9, part 5).

The same scenario and seed give a byte-identical ``timeseries.csv`` across two runs of the fmu
engine and across the fmu and inprocess engines; another seed gives other tracker noise (a
different file), while what does not depend on the sensors (the uncontrolled targets' tracks)
stays identical. The scenario is Table 1 cut to its first 5 targets and 10 minutes, with the
packaged ``[control]`` table (G, set E), so the seed reaches the own ship's track through the
tracker and the controller's decisions.
"""
from __future__ import annotations

import csv
import io
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "scenarios" / "lisowski2023_table1.toml"
N_TARGETS = 5
STOP_TIME_S = 600


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory) -> Path:
    head, *blocks = TABLE1.read_text().split("[[targets]]")
    assert "stop_time_s = 5400" in head and "seed = 1" in head
    path = tmp_path_factory.mktemp("determinism") / "table1_short.toml"
    path.write_text(head.replace("stop_time_s = 5400", f"stop_time_s = {STOP_TIME_S}")
                    + "".join("[[targets]]" + block for block in blocks[:N_TARGETS]))
    data = tomllib.loads(path.read_text())
    assert len(data["targets"]) == N_TARGETS and data["control"]["algorithm"] == "G"
    return path


@pytest.fixture(scope="module")
def run(scenario_file, fmu_dir, tmp_path_factory):
    """``run(name, engine, seed)`` -> bytes of ``timeseries.csv`` (each run once per module)."""
    out_root = tmp_path_factory.mktemp("runs")
    done: dict[tuple, bytes] = {}

    def _run(name: str, engine: str, seed: int | None = None) -> bytes:
        key = (name, engine, seed)
        if key not in done:
            out = out_root / name
            args = [sys.executable, "-m", "navgame.orchestration.cli", "run", str(scenario_file),
                    "--engine", engine, "--out", str(out), "--no-progress"]
            if engine == "fmu":
                args += ["--fmu-dir", str(fmu_dir)]
            if seed is not None:
                args += ["--seed", str(seed)]
            proc = subprocess.run(args, capture_output=True, text=True, timeout=600)
            assert proc.returncode == 0, proc.stderr
            done[key] = (out / "timeseries.csv").read_bytes()
        return done[key]
    return _run


def _columns(data: bytes) -> dict[str, list[str]]:
    rows = list(csv.reader(io.StringIO(data.decode())))
    return {name: [row[i] for row in rows[1:]] for i, name in enumerate(rows[0])}


def test_two_fmu_runs_with_the_same_seed_are_byte_identical(run):
    first, second = run("fmu_a", "fmu"), run("fmu_b", "fmu")
    assert len(first.splitlines()) == STOP_TIME_S + 2          # header + t = 0 ... stop
    assert first == second


def test_fmu_and_inprocess_engines_are_byte_identical(run):
    assert run("fmu_a", "fmu") == run("inprocess", "inprocess")


def test_another_seed_gives_other_tracker_noise_only(run):
    seed_1, seed_2 = _columns(run("fmu_a", "fmu")), _columns(run("fmu_seed_2", "fmu", seed=2))
    assert seed_1.keys() == seed_2.keys()
    noisy = [name for name in seed_1 if seed_1[name] != seed_2[name]]
    # the sensors: gyro and log readings and every track differ ...
    assert {"tracker.own.measured_course", "tracker.own.measured_speed"} <= set(noisy)
    for k in range(1, N_TARGETS + 1):
        assert f"tracker.track[{k}].range" in noisy and f"tracker.track[{k}].dcpa" in noisy
    # ... the targets, which nothing steers, sail the same tracks whatever the seed
    for k in range(1, N_TARGETS + 1):
        for axis in ("north", "east", "course"):
            assert seed_1[f"target_{k}.{axis}"] == seed_2[f"target_{k}.{axis}"]
    assert seed_1["time"] == seed_2["time"]


def test_the_seed_given_on_the_command_line_is_the_scenario_seed(run):
    """``--seed 1`` is the scenario's own seed: the same file as no ``--seed`` at all."""
    assert run("fmu_a", "fmu") == run("fmu_seed_1", "fmu", seed=1)
