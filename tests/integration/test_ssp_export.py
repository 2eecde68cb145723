"""``navgame export ssp``: an SSP 1.0 package fmpy validates and runs, and what it holds."""
import subprocess
import sys
import zipfile
from dataclasses import replace
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd

from navgame.fmus.schedule_slave import SCHEDULE_CAPACITY
from navgame.orchestration.cosim.structure import ComponentSpec, Connection, SystemDescription, TimedEvent
from navgame.orchestration.errors import InvalidInputError
from navgame.orchestration.interop.ssp import (OMS_ANNOTATIONS, PARAMETER_SET_NAME, SSC, SSD, fmpy_parameter_set,
                                               prefix_free_names, with_schedules)

ROOT = Path(__file__).resolve().parents[2]
TABLE1 = ROOT / "scenarios" / "lisowski2023_table1.toml"
DEMO = ROOT / "scenarios" / "demo_two_ships.toml"


def navgame(*args):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def ssp(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp")
    proc = navgame("export", "ssp", TABLE1, "--out", out, "--fmu-dir", fmu_dir, "--strategy-set", "D")
    assert proc.returncode == 0, proc.stderr
    return out / "lisowski2023_table1.ssp"


def test_package_holds_the_ssd_and_the_fmus_and_fmpy_validates_it(ssp):
    with zipfile.ZipFile(ssp) as archive:
        assert sorted(archive.namelist()) == ["SystemStructure.ssd", "resources/ArpaTracker.fmu",
                                              "resources/GameController.fmu", "resources/ShipDynamics.fmu"]
    ssd = read_ssd(str(ssp), validate=True)      # fmpy checks it against the SSP 1.0 schema
    names = [e.name for e in ssd.system.elements]
    assert names[:3] == ["own", "target_1_", "target_2"] and "target_10" in names and len(names) == 17
    assert len(ssd.system.connections) == 163


def test_start_values_are_inline_parameter_sets_fmpy_can_apply(ssp):
    parameters = {p.name: p for p in fmpy_parameter_set(ssp).parameters}
    assert parameters["own.speed"].type == "Real"
    assert float(parameters["own.speed"].value) == pytest.approx(12 * 1852 / 3600)
    assert parameters["tracker.seed"].value == "1"
    assert float(parameters["controller.own_alteration_step"].value) == np.radians(5.0)   # set D
    present = sorted(n for n in parameters if n.endswith(".present"))
    assert len(present) == 14 and all(parameters[n].value == "true" for n in present)   # no 'false'
    assert "target_1_.speed" in parameters and "target_1.speed" not in parameters


def test_every_component_s_start_values_belong_to_one_named_parameter_set(ssp):
    """One set name for the whole system (issue 18): ecos applies one named set to every
    component (``init(parameter_set="start values")``); with a name per component no single
    call applied them and every ship started at the origin (Table 1 own track 14.2 km off)."""
    with zipfile.ZipFile(ssp) as archive:
        root = ElementTree.fromstring(archive.read("SystemStructure.ssd"))
    sets = [e for e in root.iter() if e.tag.endswith("}ParameterSet")]
    components = [e for e in root.iter() if e.tag.endswith("}Component")]
    assert len(sets) == len(components) == 17
    assert {e.get("name") for e in sets} == {PARAMETER_SET_NAME} == {"start values"}


def test_connectors_are_connected_variables_and_probes_only(ssp):
    ssd = read_ssd(str(ssp))
    own = next(e for e in ssd.system.elements if e.name == "own")
    kinds = {c.name: c.kind for c in own.connectors}
    assert kinds["course_order"] == "input" and kinds["north"] == "output" and "speed" not in kinds
    target = next(e for e in ssd.system.elements if e.name == "target_3")
    assert "course_order" not in {c.name for c in target.connectors}      # unconnected input: a parameter


def test_fmpy_simulate_ssp_runs_the_package(ssp):
    from fmpy.ssp.simulation import simulate_ssp
    result = simulate_ssp(str(ssp), stop_time=120.0, step_size=1.0, parameter_set=fmpy_parameter_set(ssp))
    assert len(result) == 120
    assert result["own.north"][-1] == pytest.approx(121 * 12 * 1852 / 3600, rel=0.02)
    assert result["controller.decision_count"][-1] == 2


def test_timed_events_become_a_schedule_component(fmu_dir, tmp_path):
    """The demo's manoeuvres (own.course_order at 60 s ...) are exported as a Schedule FMU
    connected to that input (issue 18; the export refused such scenarios before)."""
    out = tmp_path / "demo"
    proc = navgame("export", "ssp", DEMO, "--out", out, "--fmu-dir", fmu_dir)
    assert proc.returncode == 0, proc.stderr
    assert "Schedule components for the timed events" in proc.stdout
    ssp = out / "demo_two_ships.ssp"
    with zipfile.ZipFile(ssp) as archive:
        assert "resources/Schedule.fmu" in archive.namelist()
    ssd = read_ssd(str(ssp))
    schedule = next(e for e in ssd.system.elements if e.name == "schedule_own_course_order")
    assert [c.name for c in schedule.connectors] == ["value"]
    assert any(c.startElement == "schedule_own_course_order" and c.endElement == "own"
               and c.endConnector == "course_order" for c in ssd.system.connections)
    parameters = {p.name: p.value for p in fmpy_parameter_set(ssp).parameters}
    assert int(parameters["schedule_own_course_order.event_count"]) >= 1
    # the Schedule's connector has no unit of its own (the FMU's placeholder "1" against the
    # input's rad is a unit mismatch that OMSimulator refuses); the ship's connectors keep theirs
    root = ElementTree.fromstring(zipfile.ZipFile(ssp).read("SystemStructure.ssd"))
    units = {(component.get("name"), connector.get("name")): connector[0].get("unit")
             for component in root.iter(f"{{{SSD}}}Component") for connector in component.iter(f"{{{SSD}}}Connector")}
    assert units[("schedule_own_course_order", "value")] is None and units[("own", "north")] == "m"


def test_the_system_carries_omsimulator_s_vendor_annotation_with_the_step(ssp):
    """OMSimulator loads no SSP system without its own annotation naming a master (measured:
    '[NewSystem] internal error', then an abort); with it, Table 1 and the demo run there as in
    navgame (7e-9 m, the rounding of its CSV)."""
    root = ElementTree.fromstring(zipfile.ZipFile(ssp).read("SystemStructure.ssd"))
    system = root.find(f"{{{SSD}}}System")
    annotation = system.find(f"{{{SSD}}}Annotations/{{{SSC}}}Annotation")
    assert annotation.get("type") == "org.openmodelica"
    master = annotation.find(f"{{{OMS_ANNOTATIONS}}}Annotations/{{{OMS_ANNOTATIONS}}}SimulationInformation/"
                             f"{{{OMS_ANNOTATIONS}}}FixedStepMaster")
    assert master.get("description") == "oms-ma" and float(master.get("stepSize")) == 1.0
    assert [child.tag.split("}")[1] for child in system] == ["Elements", "Connections", "Annotations"]


def _ship_system(events, connections=()):
    return SystemDescription(
        components=(ComponentSpec("own", "ShipDynamics"), ComponentSpec("controller", "GameController")),
        connections=connections, events=events, probes=(), step=1.0, n_steps=10)


def test_an_input_with_timed_events_that_is_also_connected_is_refused(fmu_dir):
    paths = {"ShipDynamics": fmu_dir / "ShipDynamics.fmu", "GameController": fmu_dir / "GameController.fmu"}
    system = _ship_system((TimedEvent(60.0, "own", "course_order", 0.5),),
                          (Connection("controller", "course_order", "own", "course_order"),))
    with pytest.raises(InvalidInputError, match="'own.course_order', which is also connected"):
        with_schedules(system, paths)
    many = _ship_system(tuple(TimedEvent(float(t), "own", "course_order", 0.1)
                              for t in range(SCHEDULE_CAPACITY + 1)))
    with pytest.raises(InvalidInputError, match=f"at most {SCHEDULE_CAPACITY}"):
        with_schedules(many, paths)
    assert with_schedules(_ship_system(()), paths) == _ship_system(())


def test_a_schedule_starts_from_the_input_s_declared_start_when_the_system_gives_none(fmu_dir):
    """A speed order with no start value in the system starts at ShipDynamics' -1 ("no order",
    the ship keeps its speed), not at 0 ("stop")."""
    paths = {"ShipDynamics": fmu_dir / "ShipDynamics.fmu", "GameController": fmu_dir / "GameController.fmu"}
    system = _ship_system((TimedEvent(60.0, "own", "speed_order", 3.0),
                           TimedEvent(30.0, "own", "course_order", 0.2)))
    system = replace(system, components=(ComponentSpec("own", "ShipDynamics", {"course_order": 0.4}),
                                          system.components[1]))
    starts = {spec.name: spec.start_values for spec in with_schedules(system, paths).components}
    assert starts["schedule_own_speed_order"]["initial_value"] == -1.0
    assert starts["schedule_own_course_order"]["initial_value"] == 0.4


@pytest.mark.parametrize("names, expected", [
    (["own", "target_1", "target_10", "tracker"], ["own", "target_1_", "target_10", "tracker"]),
    (["a", "a_", "ab"], ["c1_a", "c2_a_", "c3_ab"]),
    (["x", "y"], ["x", "y"]),
])
def test_prefix_free_names(names, expected):
    mapped = prefix_free_names(names)
    assert [mapped[n] for n in names] == expected
    values = [mapped[n] for n in names]
    assert not any(i != j and b.startswith(a) for i, a in enumerate(values) for j, b in enumerate(values))
