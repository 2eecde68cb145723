"""The FMUs run where navgame is not installed: a fresh virtual environment with fmpy and the
requirements the FMUs carry, running the exported Table 1 ``.ssp`` with fmpy's ``simulate_ssp``.

The environment is new every time (``python -m venv``); the packages come from a wheelhouse in
navgame's cache (``$NAVGAME_CACHE_DIR`` or ``~/.cache/navgame``), filled from PyPI the first
time (``pip wheel``) and installed offline after that (``--no-index``). Without network and
without a filled wheelhouse the test is skipped, saying so; it is the suite's only test that
ever needs the network.
"""
import hashlib
import json
import os
import platform
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from navgame.orchestration.cosim.fmu_cache import cache_root
from navgame.orchestration.interop.ssp import export_ssp
from navgame.orchestration.scenario.model import load_scenario
from navgame.orchestration.scenario.wiring import system_from_scenario

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "scenarios" / "lisowski2023_table1.toml"
STOP_TIME_S = 900

#: The script run in the fresh environment: the README's fmpy commands, then checks.
RUN_SSP = r"""
import importlib.util, json, sys
assert importlib.util.find_spec("navgame") is None, "navgame is importable in the fresh environment"
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

ssp, stop = sys.argv[1], float(sys.argv[2])
ssd = read_ssd(ssp)
start_values = ParameterSet(name="start values", parameters=[
    Parameter(name=f"{e.name}.{p.name}", type=p.type, value=p.value)
    for e in ssd.system.elements for b in e.parameterBindings for s in b.parameterValues for p in s.parameters])
result = simulate_ssp(ssp, stop_time=stop, step_size=1.0, parameter_set=start_values)

import navgame                      # loaded by the FMUs from their own resources/
print(json.dumps({"rows": len(result), "north": result["own.north"].tolist(), "east": result["own.east"].tolist(),
                  "decisions": int(result["controller.decision_count"][-1]),
                  "course_order": result["controller.course_order"].tolist(),
                  "navgame_from": list(navgame.__path__), "python": sys.executable}))
"""


def fmu_requirements(ssp: Path) -> list[str]:
    """The union of the ``requirements.txt`` files inside the FMUs of an ``.ssp``."""
    import io
    wanted = set()
    with zipfile.ZipFile(ssp) as archive:
        for name in archive.namelist():
            if name.endswith(".fmu"):
                with zipfile.ZipFile(io.BytesIO(archive.read(name))) as fmu:
                    text = fmu.read("resources/requirements.txt").decode()
                    wanted |= {line.strip() for line in text.splitlines() if line.strip()}
    return sorted(wanted)


def clean_env() -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PYTHONNOUSERSITE"] = "1"
    return env


def run(args, **kwargs):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, env=clean_env(), **kwargs)


def wheelhouse_for(packages: list[str], python: Path, cwd: Path) -> Path:
    key = hashlib.sha256(f"{sys.version_info[:2]};{platform.machine()};{';'.join(packages)}".encode()).hexdigest()[:16]
    house = cache_root().parent / "wheelhouse" / key
    if (house / ".complete").exists():
        return house
    house.mkdir(parents=True, exist_ok=True)
    proc = run([python, "-m", "pip", "wheel", "--quiet", "--wheel-dir", house, *packages], cwd=cwd, timeout=900)
    if proc.returncode != 0:
        pytest.skip(f"cannot fill the wheelhouse from PyPI (no network?): {proc.stderr.strip()[-300:]}")
    (house / ".complete").write_text("\n".join(packages) + "\n")
    return house


@pytest.mark.slow
def test_table1_runs_from_the_exported_ssp_in_a_fresh_environment_without_navgame(fmu_dir, tmp_path):
    scenario = load_scenario(TABLE1)
    system = system_from_scenario(scenario, capacity=20)
    ssp = export_ssp(system, {m: fmu_dir / f"{m}.fmu" for m in system.models()}, tmp_path, "table1")
    requirements = fmu_requirements(ssp)
    assert {"numpy", "scipy", "control", "filterpy"} <= set(requirements)
    env_dir = tmp_path / "fresh-venv"
    proc = run([sys.executable, "-m", "venv", env_dir], timeout=300)
    assert proc.returncode == 0, proc.stderr
    python = env_dir / "bin" / "python"
    packages = ["fmpy"] + requirements
    house = wheelhouse_for(packages, python, tmp_path)
    proc = run([python, "-m", "pip", "install", "--quiet", "--no-index", "--find-links", house, *packages],
               cwd=tmp_path, timeout=900)
    assert proc.returncode == 0, proc.stderr[-2000:]
    proc = run([python, "-c", RUN_SSP, ssp, STOP_TIME_S], cwd=tmp_path, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert Path(result["python"]).parent.parent == env_dir
    assert all("resources" in entry for entry in result["navgame_from"])       # the FMUs' own copy
    assert result["rows"] == STOP_TIME_S                                         # complete
    travelled = (result["north"][-1] ** 2 + result["east"][-1] ** 2) ** 0.5
    assert travelled > 0.8 * STOP_TIME_S * 12 * 1852 / 3600                      # the own ship moved
    assert result["decisions"] == STOP_TIME_S // 60                              # the controller decided
    assert max(result["course_order"]) > 0.3                                     # ... and altered course
