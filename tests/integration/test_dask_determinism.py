"""Determinism across Dask workers (issue 9, part 5): the same scenario and seed, run as tasks
pinned to each of the two workers of a local Dask cluster on loopback and once in the test
process, give byte-identical ``timeseries.csv`` files.

The scenario is Table 1 cut to its first 5 targets and 5 minutes with the packaged ``[control]``
table (G, set E), so the seed reaches the own ship's track through the tracker's noise and the
controller's decisions; the engine is the sweep's default (``fmu``).
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from navgame.orchestration.runs.run import RunOptions, run_scenario
from navgame.orchestration.scenario.model import load_scenario
from navgame.orchestration.studies.dask_sweep import dask_client

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "scenarios" / "lisowski2023_table1.toml"
N_TARGETS = 5
STOP_TIME_S = 300


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    head, *blocks = TABLE1.read_text().split("[[targets]]")
    assert "stop_time_s = 5400" in head and "seed = 1" in head and "[control]" in head
    path = tmp_path_factory.mktemp("dask_determinism") / "table1_short.toml"
    path.write_text(head.replace("stop_time_s = 5400", f"stop_time_s = {STOP_TIME_S}")
                    + "".join("[[targets]]" + block for block in blocks[:N_TARGETS]))
    return load_scenario(path)


def test_same_seed_is_byte_identical_across_dask_workers_and_the_test_process(tmp_path, fmu_dir,
                                                                             scenario):
    options = RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False, figure=False)
    with dask_client(workers=2) as client:
        client.wait_for_workers(2, timeout=60)
        pids = client.run(os.getpid)                        # worker address -> pid
        assert len(pids) == 2 and len(set(pids.values()) | {os.getpid()}) == 3
        futures = {}
        for i, address in enumerate(sorted(pids)):
            assert address.startswith("tcp://127.0.0.1:")
            futures[address] = client.submit(run_scenario, scenario, "table1_short",
                                             str(tmp_path / f"worker_{i}"), options,
                                             key=f"dask-determinism-{i}", pure=False,
                                             workers=[address], allow_other_workers=False)
        # meanwhile the same run in this process
        local_summary, _ = run_scenario(scenario, "table1_short", tmp_path / "local", options)
        summaries = {address: future.result(timeout=300)[0] for address, future in futures.items()}
        # each task ran (and holds its result) on the worker it was pinned to
        assert client.who_has(list(futures.values())) == {
            future.key: (address,) for address, future in futures.items()}
    assert local_summary["complete"] and all(s["complete"] for s in summaries.values())
    files = {name: (tmp_path / name / "timeseries.csv").read_bytes()
             for name in ("local", "worker_0", "worker_1")}
    assert len(files["local"].splitlines()) == STOP_TIME_S + 2      # header + t = 0 ... stop
    assert b"controller.course_order" in files["local"].splitlines()[0]
    assert files["worker_0"] == files["local"]
    assert files["worker_1"] == files["local"]
    # the summaries agree too, but for the wall time
    strip = lambda s: {k: v for k, v in s.items() if k != "wall_time_s"}  # noqa: E731
    assert all(strip(s) == strip(local_summary) for s in summaries.values())
