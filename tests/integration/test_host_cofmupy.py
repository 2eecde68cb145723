"""cofmupy (from the package index) runs the exported ``.ssp`` (issue 18, item 3).

cofmupy 1.0 pins fmpy 0.3.20 and pythonfmu 0.6.3, so it gets an environment of its own: a venv
of this interpreter that installs cofmupy and the modules it imports from the package index and
sees navgame's environment (numpy, scipy, control, filterpy, highspy: what the FMUs need) after
its own packages. ``tests/hosts/cofmupy_ssp.py`` makes cofmupy's configuration from the ``.ssp``
and runs it there.

cofmupy's FMI 2.0 handler sets and gets every port with ``fmi2SetReal``/``fmi2GetReal``, and its
FMI 3.0 handler gets every output with ``fmi3GetFloat64``: the default FMUs refuse that for
their Integer and Boolean variables (FMI allows no other answer), so cofmupy runs the FMUs built
with ``--lenient-real-access``. With them, and cofmupy's master set to one Jacobi group fed with
the outputs after initialisation, Table 1 (set D, G, seed 1, 1500 s) and the demo with its
``Schedule`` equal navgame's ``fmu`` engine within 1 m (measured 0 m), for FMI 2.0 and FMI 3.0.
The checks can fail: cofmupy's own grouping (Gauss-Seidel between groups, first inputs 0) is a
different master and more than 1 m off, and the default FMUs are refused.
"""
from __future__ import annotations

import csv
import os
import subprocess
import sys
import sysconfig
import tomllib
from pathlib import Path

import numpy as np
import pytest

from navgame.fmus.builder import FMU_SPECS, build_all
from navgame.orchestration.interop.ssp import export_ssp
from navgame.orchestration.runs.run import RunOptions, simulate
from navgame.orchestration.scenario.model import load_scenario, packaged_scenario, scenario_from_dict
from navgame.orchestration.scenario.wiring import system_from_scenario

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "tests" / "hosts" / "cofmupy_ssp.py"
CAPACITY = 20
#: cofmupy and the fmpy it pins, without their pinned dependencies (pythonfmu 0.6.3 and
#: pythonfmu3 0.3.3 build cofmupy's own Python FMUs, which this run has none of) ...
COFMUPY = ("cofmupy==1.0.0", "fmpy==0.3.20")
#: ... and what ``import cofmupy`` needs that navgame's environment does not have
COFMUPY_IMPORTS = ("dotmap==1.3.30", "pandas==3.1.2", "plotly==7.2.0", "rich==15.0.0", "confluent-kafka==2.16.2")


@pytest.fixture(scope="module")
def cofmupy_python(tmp_path_factory) -> str:
    """The interpreter of a venv with cofmupy installed from the package index."""
    env_dir = tmp_path_factory.mktemp("cofmupy_env")
    subprocess.run([sys.executable, "-m", "venv", str(env_dir)], check=True, timeout=300)
    python = str(env_dir / "bin" / "python")
    site = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    # navgame's packages after the venv's own: cofmupy's fmpy 0.3.20 comes first
    Path(site, "zz_navgame_environment.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    pip = [python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    for command in (pip + ["--no-deps", *COFMUPY], pip + list(COFMUPY_IMPORTS)):
        done = subprocess.run(command, capture_output=True, text=True, timeout=900)
        assert done.returncode == 0, done.stderr[-3000:]
    probe = subprocess.run([python, "-c", "import cofmupy, fmpy; print(cofmupy.__version__, fmpy.__version__)"],
                           capture_output=True, text=True, timeout=300)
    assert probe.stdout.split() == ["1.0.0", "0.3.20"], probe.stderr[-2000:]
    return python


@pytest.fixture(scope="module")
def lenient_fmus(tmp_path_factory) -> dict[int, Path]:
    dirs = {}
    for version in (2, 3):
        dirs[version] = tmp_path_factory.mktemp(f"lenient{version}")
        build_all(dirs[version], CAPACITY, fmi_version=version, lenient_real_access=True)
    return dirs


def table1():
    data = tomllib.loads(packaged_scenario("lisowski2023_table1.toml").read_text())
    data["simulation"]["stop_time_s"] = 1500
    data["control"].update(strategy_set="D", algorithm="G")
    return scenario_from_dict(data, "table1_set_D")


SCENARIOS = {"table1": table1, "demo": lambda: load_scenario(ROOT / "scenarios" / "demo_two_ships.toml")}


def _reference(scenario, fmu_dir: Path) -> np.ndarray:
    """The own ship's track on navgame's fmu engine (the default FMI 2.0 FMUs)."""
    recording, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    assert recording.complete, recording.error
    return np.column_stack([recording.column("own.north"), recording.column("own.east")])


def _ssp(scenario, fmu_dir: Path, out: Path) -> Path:
    """The scenario's ``.ssp`` carrying the FMUs of ``fmu_dir``."""
    system = system_from_scenario(scenario, capacity=CAPACITY)
    return export_ssp(system, {spec.model_identifier: fmu_dir / f"{spec.model_identifier}.fmu"
                               for spec in FMU_SPECS}, out, "system")


def _cofmupy_track(python: str, ssp: Path, out: Path, stop_time: float, *extra: str):
    done = subprocess.run([python, str(SCRIPT), str(ssp), str(out), "--stop-time", str(stop_time), *extra],
                          capture_output=True, text=True, timeout=1200, env={**os.environ, "PYTHONNOUSERSITE": "1"})
    if done.returncode != 0:
        return None, done.stderr
    with open(out) as f:
        rows = list(csv.DictReader(f))
    return np.array([[float(r["own.north"]), float(r["own.east"])] for r in rows]), done.stderr


@pytest.mark.slow
@pytest.mark.parametrize("fmi_version", [2, 3])
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_cofmupy_runs_the_ssp_as_navgame_does(cofmupy_python, lenient_fmus, fmu_dir, tmp_path, name,
                                              fmi_version):
    scenario = SCENARIOS[name]()
    reference = _reference(scenario, fmu_dir)
    ssp = _ssp(scenario, lenient_fmus[fmi_version], tmp_path)
    track, stderr = _cofmupy_track(cofmupy_python, ssp, tmp_path / "cofmupy.csv", scenario.simulation.stop_time_s)
    assert track is not None, stderr[-3000:]
    assert track.shape == reference.shape
    assert np.hypot(*(track - reference).T).max() <= 1.0


@pytest.mark.slow
def test_cofmupy_own_grouping_is_another_master(cofmupy_python, lenient_fmus, fmu_dir, tmp_path):
    """The check can fail: cofmupy's own order (groups one after another, first inputs 0)."""
    scenario = table1()
    reference, ssp = _reference(scenario, fmu_dir), _ssp(scenario, lenient_fmus[2], tmp_path)
    track, stderr = _cofmupy_track(cofmupy_python, ssp, tmp_path / "own_order.csv",
                                   scenario.simulation.stop_time_s, "--cofmupy-order")
    assert track is not None, stderr[-3000:]
    assert np.hypot(*(track - reference).T).max() > 1.0


@pytest.mark.slow
def test_cofmupy_is_refused_by_the_default_fmus_naming_the_call(cofmupy_python, fmu_dir, tmp_path):
    """cofmupy sets the tracker's Integer ``seed`` with fmi2SetReal: the FMI-conformant FMUs refuse."""
    ssp = _ssp(SCENARIOS["demo"](), fmu_dir, tmp_path)
    track, stderr = _cofmupy_track(cofmupy_python, ssp, tmp_path / "strict.csv", 60.0)
    assert track is None and "fmi2SetReal failed" in stderr
