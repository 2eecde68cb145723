"""``navgame export osp``: files libcosim loads without a warning, and whose groups it needs."""
import json
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from fmpy import read_model_description

from navgame.orchestration.interop.osp import (GROUP_KIND_ORDER, OSP_MODEL_DESCRIPTION_NAMESPACE,
                                               OSP_NAMESPACE, group_connections, variable_groups)
from navgame.orchestration.interop.typed import typed_system
from navgame.orchestration.scenario.model import load_scenario
from navgame.orchestration.scenario.wiring import system_from_scenario

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "scenarios" / "lisowski2023_table1.toml"
DEMO = ROOT / "scenarios" / "demo_two_ships.toml"
OSP = "{%s}" % OSP_NAMESPACE
MODELS = ("ShipDynamics", "ArpaTracker", "GameController")

LOAD_AND_STEP = """
import sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
log_output_level(CosimLogLevel.TRACE)
execution = CosimExecution.from_osp_config_file(sys.argv[1])
print("SLAVES", execution.num_slaves())
print("STEPPED", execution.step(5))
"""


def navgame(*args):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def exported(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("osp") / "table1"
    proc = navgame("export", "osp", TABLE1, "--out", out, "--fmu-dir", fmu_dir)
    assert proc.returncode == 0, proc.stderr
    return out


def libcosim_load(structure: Path):
    return subprocess.run([sys.executable, "-c", LOAD_AND_STEP, str(structure)], capture_output=True,
                          text=True, timeout=600)


def test_export_writes_fmus_structure_and_one_model_description_per_fmu(exported):
    names = sorted(p.name for p in exported.iterdir())
    assert names == sorted([f"{m}.fmu" for m in MODELS] + [f"{m}_OspModelDescription.xml" for m in MODELS]
                           + ["OspSystemStructure.xml"])
    root = ET.parse(exported / "OspSystemStructure.xml").getroot()
    assert root.tag == f"{OSP}OspSystemStructure" and root.get("version") == "0.1"
    assert root.find(f"{OSP}Algorithm").text == "fixedStep"
    assert float(root.find(f"{OSP}BaseStepSize").text) == 1.0
    simulators = root.find(f"{OSP}Simulators")
    assert [s.get("name") for s in simulators][:2] == ["own", "target_1"] and len(simulators) == 17


def test_libcosim_loads_and_steps_it_without_a_warning_at_trace_level(exported):
    proc = libcosim_load(exported / "OspSystemStructure.xml")
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log[-3000:]
    assert "SLAVES 17" in log and "STEPPED True" in log
    assert "[info]" in log                       # the log really was captured at this level
    bad = [line for line in log.splitlines() if any(f"[{level}]" in line for level in ("warning", "error", "fatal"))]
    assert bad == []


def test_libcosim_needs_the_model_descriptions_for_the_group_connections(exported, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(exported, copy)
    (copy / "ArpaTracker_OspModelDescription.xml").unlink()
    proc = libcosim_load(copy / "OspSystemStructure.xml")
    assert proc.returncode != 0 and "Cannot find extended model description for tracker" in proc.stdout + proc.stderr


def test_model_descriptions_follow_osp_is_and_name_real_variables(exported):
    for model in MODELS:
        md = read_model_description(str(exported / f"{model}.fmu"))
        variables = {v.name: v for v in md.modelVariables}
        root = ET.parse(exported / f"{model}_OspModelDescription.xml").getroot()
        ns = "{%s}" % OSP_MODEL_DESCRIPTION_NAMESPACE
        assert root.tag == f"{ns}OspModelDescription" and root.get("version") == "1.0"
        units = {u.get("name") for u in root.find(f"{ns}UnitDefinitions")}
        assert units == {u.name for u in md.unitDefinitions}
        kinds = [group.tag[len(ns):] for group in root.find(f"{ns}VariableGroups")]
        assert kinds == sorted(kinds, key=GROUP_KIND_ORDER.index)          # xs:sequence order
        for group in root.find(f"{ns}VariableGroups"):
            for var in group:
                assert var.get("ref") in variables
                assert var.get("unit") in (None, variables[var.get("ref")].unit)
                assert var.get("unit") is None or var.get("unit") in units
        groups = {g.name: g for g in variable_groups(md)}
        if model == "ShipDynamics":
            assert groups["position"].variables == ("north", "east")
            assert groups["course"].kind == "AngularDisplacement"
            assert groups["yaw_rate"].kind == "AngularVelocity"
        if model == "ArpaTracker":
            assert groups["target[3].position"].variables == ("target[3].north", "target[3].east")
            assert groups["track[2]"].kind == "Generic" and groups["track[2]"].variables[0] == "track[2].status"


def test_connections_cover_exactly_the_systems_connections(fmu_dir):
    system = system_from_scenario(load_scenario(TABLE1), capacity=20)
    typed = typed_system(system, {m: fmu_dir / f"{m}.fmu" for m in MODELS})
    grouped, single = group_connections(typed)
    groups = {model: {g.name: g for g in variable_groups(md)} for model, md in typed.model_descriptions.items()}
    expanded = {(c.source, c.source_variable, c.target, c.target_variable) for c in single}
    for source, source_group, target, target_group in grouped:
        a = groups[typed.model_of(source)][source_group].variables
        b = groups[typed.model_of(target)][target_group].variables
        expanded |= {(source, x, target, y) for x, y in zip(a, b)}
    assert expanded == {(c.source, c.source_variable, c.target, c.target_variable) for c in system.connections}
    assert len(grouped) == 30                    # 16 positions and 14 tracks
    kinds = {typed.variable(c.target, c.target_variable).type for c in system.connections}
    assert kinds == {"Real", "Integer"}          # track[k].status is an Integer connection


def test_initial_values_carry_the_scenario_with_fmi_types(exported):
    root = ET.parse(exported / "OspSystemStructure.xml").getroot()
    sims = {s.get("name"): s for s in root.find(f"{OSP}Simulators")}
    tracker = {iv.get("variable"): iv[0] for iv in sims["tracker"].find(f"{OSP}InitialValues")}
    assert tracker["seed"].tag == f"{OSP}Integer" and tracker["seed"].get("value") == "1"
    assert tracker["target[14].present"].tag == f"{OSP}Boolean" and tracker["target[14].present"].get("value") == "true"
    assert tracker["target[15].present"].get("value") == "false"
    own = {iv.get("variable"): iv[0] for iv in sims["own"].find(f"{OSP}InitialValues")}
    assert float(own["speed"].get("value")) == pytest.approx(12 * 1852 / 3600)
    target_2 = {iv.get("variable"): float(iv[0].get("value")) for iv in sims["target_2"].find(f"{OSP}InitialValues")}
    assert target_2["initial_north"] == pytest.approx(6.0 * 1852 * 0.7986355, rel=1e-6)   # 6 nm at 037 deg


def test_timed_events_become_a_libcosim_scenario_file(fmu_dir, tmp_path):
    out = tmp_path / "demo"
    assert navgame("export", "osp", DEMO, "--out", out, "--fmu-dir", fmu_dir).returncode == 0
    events = json.loads((out / "events.json").read_text())
    assert events["end"] == 1200.0
    assert events["events"] == [{"time": 60.0, "model": "own", "variable": "course_order", "action": "override",
                                 "value": pytest.approx(0.5235987755982988)}]


def test_export_refuses_to_overwrite_and_bad_scenarios_exit_2_writing_nothing(exported, fmu_dir, tmp_path):
    before = (exported / "OspSystemStructure.xml").read_bytes()
    proc = navgame("export", "osp", TABLE1, "--out", exported, "--fmu-dir", fmu_dir)
    assert proc.returncode == 2 and "already holds" in proc.stderr and "--overwrite" in proc.stderr
    assert (exported / "OspSystemStructure.xml").read_bytes() == before
    bad = tmp_path / "bad.toml"
    bad.write_text(DEMO.read_text().replace("bearing_deg = 45", "bearing_deg = 400"))
    out = tmp_path / "never"
    proc = navgame("export", "osp", bad, "--out", out, "--fmu-dir", fmu_dir)
    assert proc.returncode == 2 and str(bad) in proc.stderr and "targets[1].bearing_deg" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1 and not out.exists()
