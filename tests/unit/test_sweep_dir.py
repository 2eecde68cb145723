"""A sweep's output directory (orchestration/studies/store.py, open_sweep_dir): new, empty, a
finished sweep of the same kind, or one interrupted before its report, and nothing else."""
from __future__ import annotations

import json

import pytest

from navgame.orchestration.errors import InvalidInputError
from navgame.orchestration.studies.store import open_sweep_dir

FORMAT = "navgame-test-run-1"


def _run_file(out, run_format=FORMAT):
    (out / "runs").mkdir(parents=True, exist_ok=True)
    (out / "runs" / "a.json").write_text(json.dumps({"format": run_format, "run_id": "a"}))


def test_new_empty_and_finished_sweeps_are_accepted(tmp_path):
    open_sweep_dir(tmp_path / "new", "sweep.json", "sweep", FORMAT)
    open_sweep_dir(tmp_path, "sweep.json", "sweep", FORMAT)                  # empty
    (tmp_path / "sweep.json").write_text("{}")
    (tmp_path / "other.txt").write_text("kept")
    open_sweep_dir(tmp_path, "sweep.json", "sweep", FORMAT)


def test_a_sweep_interrupted_before_its_report_is_resumed(tmp_path):
    _run_file(tmp_path)
    open_sweep_dir(tmp_path, "sweep.json", "sweep", FORMAT)


@pytest.mark.parametrize("content", ["foreign file", "run files of another sweep", "broken run file"])
def test_anything_else_is_refused(tmp_path, content):
    if content == "foreign file":
        (tmp_path / "thesis.tex").write_text("mine")
    elif content == "run files of another sweep":
        _run_file(tmp_path, "navgame-other-run-1")
    else:
        (tmp_path / "runs").mkdir()
        (tmp_path / "runs" / "a.json").write_text("{not json")
    with pytest.raises(InvalidInputError, match="holds something other than a navgame sweep"):
        open_sweep_dir(tmp_path, "sweep.json", "sweep", FORMAT)
    with pytest.raises(InvalidInputError, match="exists and is not a directory"):
        open_sweep_dir(tmp_path / "runs" / "a.json", "sweep.json", "sweep", FORMAT) \
            if content != "foreign file" else open_sweep_dir(tmp_path / "thesis.tex", "sweep.json", "sweep")
