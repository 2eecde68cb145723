"""The FMI 3.0 variants of navgame's FMUs, built and run for real (issue 18, item 4).

``navgame build-fmus --fmi-version 3`` builds them with pythonfmu3 from the same slave classes;
fmpy validates them and simulates them; navgame's own master runs a system of them
(``navgame run --fmi-version 3``) with results identical to the FMI 2.0 FMUs', on the demo and
on Table 1; a wrong-type call, a refused step and the FMU state behave as FMI 3.0 says; and
both variants of an FMU run side by side in one process.
"""
from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from xml.etree import ElementTree
from pathlib import Path

import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from navgame.fmus.builder import FMU_SPECS
from navgame.orchestration.cosim.components import Fmu3Component, extract_fmu, interface_from_fmu
from navgame.orchestration.errors import EXIT_SIMULATION_FAILURE, FmuStatusError

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "scenarios" / "demo_two_ships.toml"
TABLE1 = ROOT / "scenarios" / "lisowski2023_table1.toml"
MODELS = [spec.model_identifier for spec in FMU_SPECS]
SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"


def navgame(*args):
    return subprocess.run([sys.executable, "-m", "navgame.orchestration.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=900)


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validates_the_fmi3_fmu_without_problems(fmu3_dir, model):
    path = fmu3_dir / f"{model}.fmu"
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path), validate=True)
    assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == model
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    with zipfile.ZipFile(path) as archive:
        documentation = archive.read("documentation/index.html").decode()
        names = archive.namelist()
    assert "FMI 3.0 co-simulation FMU" in documentation and "fmi3DoStep" in documentation
    assert f"resources/{model}_fmi3.py" in names and "resources/pythonfmu/fmi2slave.py" in names


def test_fmpy_simulates_the_fmi3_ship_exactly_as_the_fmi2_ship(fmu_dir, fmu3_dir):
    """Both variants in one process (the FMI 3.0 entry module has its own name: with the same
    name the second FMU got the first one's class, measured: AttributeError, fmi3Fatal)."""
    runs = {path.parent.name: simulate_fmu(str(path), stop_time=300.0, output_interval=1.0,
                                           start_values={"course_order": 0.5})
            for path in (fmu_dir / "ShipDynamics.fmu", fmu3_dir / "ShipDynamics.fmu")}
    two, three = runs.values()
    assert two.dtype.names == three.dtype.names and len(two) == len(three) == 301
    for name in two.dtype.names:
        assert (two[name] == three[name]).all(), name
    assert three["course"][-1] == pytest.approx(0.5, abs=0.02)   # the order was carried out


def _summary(out: Path) -> dict:
    summary = json.loads((out / "summary.json").read_text())
    summary.pop("wall_time_s")
    return summary


@pytest.mark.parametrize("scenario, extra", [(DEMO, ()), (TABLE1, ("--strategy-set", "E"))],
                         ids=["demo", "table1_E"])
def test_navgame_runs_the_fmi3_system_with_results_identical_to_fmi2(tmp_path, fmu_dir, fmu3_dir,
                                                                     scenario, extra):
    outs = {}
    for version, directory in ((2, fmu_dir), (3, fmu3_dir)):
        out = tmp_path / f"fmi{version}"
        proc = navgame("run", scenario, *extra, "--fmi-version", version, "--fmu-dir", directory,
                       "--out", out, "--no-progress")
        assert proc.returncode == 0, proc.stderr
        outs[version] = out
    for name in ("timeseries.csv", "decisions.csv"):
        if (outs[2] / name).exists() or (outs[3] / name).exists():
            assert (outs[3] / name).read_bytes() == (outs[2] / name).read_bytes(), name
    assert _summary(outs[3]) == _summary(outs[2])
    assert _summary(outs[3])["complete"] is True


def test_fmi3_is_refused_where_it_cannot_run(tmp_path, fmu_dir, fmu3_dir):
    proc = navgame("run", DEMO, "--fmi-version", 3, "--engine", "inprocess", "--out", tmp_path / "a")
    assert proc.returncode == 2 and "--fmi-version 3" in proc.stderr and "Traceback" not in proc.stderr
    proc = navgame("run", DEMO, "--fmi-version", 3, "--fmu-dir", fmu_dir, "--out", tmp_path / "b")
    assert proc.returncode == 2 and "is an FMI 2.0 FMU, not FMI 3.0" in proc.stderr
    proc = navgame("run", DEMO, "--fmu-dir", fmu3_dir, "--out", tmp_path / "c")
    assert proc.returncode == 2 and "is an FMI 3.0 FMU, not FMI 2.0" in proc.stderr
    proc = navgame("build-fmus", "--fmi-version", 4, "--out", tmp_path / "d")
    assert proc.returncode == 2 and "--fmi-version" in proc.stderr
    assert not any((tmp_path / name).exists() for name in "abcd")


def _component(fmu3_dir, model, name):
    path = fmu3_dir / f"{model}.fmu"
    interface, md = interface_from_fmu(path)
    return interface, Fmu3Component(name, path, extract_fmu(path), md)


def test_a_refused_step_is_fmi3_error_and_the_run_stops_with_partial_results(tmp_path, fmu3_dir):
    interface, fmu = _component(fmu3_dir, "ShipDynamics", "own3")
    fault = interface.variables["fault_step_error_time"]
    fmu.initialize(0.0, 60.0, [(fault, 2.0)])
    fmu.do_step(0.0, 1.0)
    fmu.do_step(1.0, 1.0)
    with pytest.raises(FmuStatusError) as info:
        fmu.do_step(2.0, 1.0)
    assert info.value.status == 3 and "injected fault" in str(info.value)
    fmu.terminate()
    out = tmp_path / "fault"
    proc = navgame("run", DEMO, "--fmi-version", 3, "--fmu-dir", fmu3_dir, "--out", out, "--no-progress",
                   "--set", "own.fault_step_error_time=30")
    assert proc.returncode == EXIT_SIMULATION_FAILURE, proc.stderr
    assert "fmi3DoStep" in proc.stderr and json.loads((out / "summary.json").read_text())["complete"] is False


def test_the_fmu_state_is_saved_restored_and_serialised_through_fmi3(fmu3_dir):
    path = fmu3_dir / "ShipDynamics.fmu"
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="state3")
    fmu.instantiate()
    fmu.enterInitializationMode()
    fmu.setFloat64([vr["course_order"]], [0.6])
    fmu.exitInitializationMode()
    for t in range(10):
        fmu.doStep(float(t), 1.0)
    state = fmu.getFMUState()
    serialized = fmu.serializeFMUState(state)
    ahead = []
    for t in range(10, 40):
        fmu.doStep(float(t), 1.0)
        ahead.append(fmu.getFloat64([vr["north"], vr["east"], vr["course"], vr["time"]]))
    fmu.setFMUState(fmu.deserializeFMUState(serialized))
    assert fmu.getFloat64([vr["time"]]) == [10.0]
    again = []
    for t in range(10, 40):
        fmu.doStep(float(t), 1.0)
        again.append(fmu.getFloat64([vr["north"], vr["east"], vr["course"], vr["time"]]))
    assert again == ahead and ahead[-1][3] == 40.0
    fmu.freeFMUState(state)
    with pytest.raises(FMICallException):
        fmu.setFMUState(fmu.deserializeFMUState(b"not a state of this FMU"))
    fmu.doStep(40.0, 1.0)        # the instance goes on after the refusal
    fmu.terminate()
    fmu.freeInstance()


def test_the_fmi3_variants_export_as_ssp_and_osp_refuses_them(tmp_path, fmu3_dir):
    """SSP 1.0 types a connector Real/Integer/Boolean: an FMI 3.0 Float64/Int32 is written as
    Real/Integer (the cofmupy host test runs such an .ssp). The OSP export is for libcosim's FMI
    2.0 and refuses FMI 3.0."""
    proc = navgame("export", "ssp", TABLE1, "--fmi-version", 3, "--fmu-dir", fmu3_dir, "--out", tmp_path / "ssp")
    assert proc.returncode == 0, proc.stderr
    with zipfile.ZipFile(tmp_path / "ssp" / "lisowski2023_table1.ssp") as archive:
        ssd = archive.read("SystemStructure.ssd").decode()
        assert read_model_description(archive.open("resources/ShipDynamics.fmu")).fmiVersion == "3.0"
    assert "Float64" not in ssd and "Int32" not in ssd
    root = ElementTree.fromstring(ssd)
    types = {(component.get("name"), connector.get("name")): connector[0].tag.split("}")[1]
             for component in root.iter(f"{{{SSD_NS}}}Component")
             for connector in component.iter(f"{{{SSD_NS}}}Connector")}
    assert types[("tracker", "track[1].status")] == "Integer" and types[("own", "north")] == "Real"
    proc = navgame("export", "osp", TABLE1, "--fmi-version", 3, "--fmu-dir", fmu3_dir, "--out", tmp_path / "osp")
    assert proc.returncode == 2 and "OSP export is of FMI 2.0 FMUs" in proc.stderr
    assert not (tmp_path / "osp").exists()


REFUSED_INITIALISATION = """
import sys
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
path = sys.argv[1]
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
messages = []
fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="ShipDynamics",
                instanceName="bad%s%n")
fmu.instantiate(loggingOn=True, logMessage=lambda env, status, category, message: messages.append(message))
fmu.enterInitializationMode()
fmu.setFloat64([vr["speed"]], [-5.0])
for call in (fmu.exitInitializationMode, lambda: fmu.doStep(0.0, 1.0)):
    try:
        call()
        print("accepted")
    except Exception as exc:
        print("refused", exc)
print(b" | ".join(messages).decode().replace(chr(10), " "))
fmu.terminate()
fmu.freeInstance()
again = FMU3Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="ShipDynamics", instanceName="ok")
again.instantiate(loggingOn=True, logMessage=lambda env, status, category, message: None)
again.enterInitializationMode()
again.exitInitializationMode()
refused = 0
for ref in (4294967295, 99999):          # no variable (2^32 - 1 arrives in Python as -1)
    for call in (lambda: again.getFloat64([ref]), lambda: again.setFloat64([ref], [1.0]),
                 lambda: again.getInt32([ref]), lambda: again.getBoolean([ref])):
        try:
            call()
        except Exception:
            refused += 1
print("refused references", refused)
again.doStep(0.0, 1.0)
print("north", again.getFloat64([vr["north"]])[0])
again.terminate()
again.freeInstance()
"""


def test_a_refused_initialisation_is_logged_and_the_host_survives_freeing_it(fmu3_dir):
    """In a subprocess (a crash would be the failure): invalid parameters make
    fmi3ExitInitializationMode fail, the message (instance name with printf directives, kept
    as they are: FMI 3.0's logger is no format) names the parameter, doStep is refused, the
    instance frees safely, and a new instance of the FMU refuses value references that name no
    variable and still runs."""
    done = subprocess.run([sys.executable, "-c", REFUSED_INITIALISATION, str(fmu3_dir / "ShipDynamics.fmu")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = done.stdout.splitlines()
    assert lines[0].startswith("refused") and "fmi3ExitInitializationMode" in lines[0]
    assert lines[1].startswith("refused") and "fmi3DoStep" in lines[1]
    assert "bad%s%n: invalid parameters: parameter speed = -5.0 must be >= 0" in lines[2]
    assert lines[3] == "refused references 8"
    assert lines[4] == "north 6.173333333333334"
