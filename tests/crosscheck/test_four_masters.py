"""Table 1 (set D, G and NG, seed 1) through four fixed-step Jacobi masters.

* navgame's master with the ``fmu`` engine (FMUs through fmpy) and the ``inprocess`` engine,
* libcosim (``--engine libcosim``: the exported OspSystemStructure run by libcosim's fixedStep),
* fmpy's ``simulate_ssp`` on the exported ``.ssp``,

and, as a check of the ``.ssp`` itself, libcosim loading that ``.ssp`` (``from_ssp_file``).

navgame's master (both engines), libcosim from the OSP files and libcosim from the ``.ssp`` agree
bit for bit (so within 1e-6 m for the own ship, as required).

fmpy's ``simulate_ssp`` cannot agree with them, and the reason was measured, not assumed: it
starts every connector at 0.0 and feeds those zeros into the first step, where the other three
feed the outputs after initialisation. The tracker's first radar scan at t = 0 then sees the own
ship at rest and every target at the origin, which perturbs the tracks; the first decision that
sees the perturbed tracks (t = 60 s) can choose a different alteration. Everything else in
the two schemes is the same: navgame's master run with fmpy's start (outputs read as zero until
a component has stepped, :class:`ZeroUntilStepped`) reproduces ``simulate_ssp`` to the bit. That
is what is asserted for the fourth master, together with the measured size of the start-up
difference (so a future fmpy that feeds initial outputs makes this test fail and be tightened).
"""
import tomllib
from pathlib import Path

import numpy as np
import pytest

from navgame.orchestration.cosim.engines import created_components
from navgame.orchestration.cosim.master import JacobiMaster
from navgame.orchestration.interop.libcosim_engine import record_execution
from navgame.orchestration.interop.ssp import export_ssp, fmpy_parameter_set, prefix_free_names
from navgame.orchestration.interop.typed import typed_system
from navgame.orchestration.runs.run import RunOptions, simulate
from navgame.orchestration.scenario.model import packaged_scenario, scenario_from_dict
from navgame.orchestration.scenario.wiring import system_from_scenario

STOP_TIME_S = 1500
CAPACITY = 20
OWN_AXES = ("own.north", "own.east")


def table1(algorithm: str):
    data = tomllib.loads(packaged_scenario("lisowski2023_table1.toml").read_text())
    data["simulation"]["stop_time_s"] = STOP_TIME_S
    data["control"].update(strategy_set="D", algorithm=algorithm)
    return scenario_from_dict(data, "table1_set_D")


class ZeroUntilStepped:
    """A component whose outputs read as zero until its first ``do_step`` (fmpy's SSP start)."""

    def __init__(self, inner):
        self.inner = inner
        self.stepped = False

    def initialize(self, *args):
        return self.inner.initialize(*args)

    def get_values(self, kind, vrs):
        values = self.inner.get_values(kind, vrs)
        return values if self.stepped else [type(v)(0) for v in values]

    def set_values(self, kind, vrs, values):
        return self.inner.set_values(kind, vrs, values)

    def do_step(self, time, step):
        self.stepped = True
        return self.inner.do_step(time, step)

    def terminate(self):
        return self.inner.terminate()


@pytest.fixture(scope="module", params=["G", "NG"])
def runs(request, fmu_dir, tmp_path_factory):
    from fmpy.ssp.simulation import simulate_ssp
    scenario = table1(request.param)
    out = {}
    for engine in ("fmu", "inprocess", "libcosim"):
        recording, _ = simulate(scenario, RunOptions(engine=engine, fmu_dir=str(fmu_dir), progress=False))
        assert recording.complete, (engine, recording.error)
        out[engine] = recording
    system = system_from_scenario(scenario, capacity=CAPACITY)
    fmu_paths = {m: fmu_dir / f"{m}.fmu" for m in system.models()}
    ssp = export_ssp(system, fmu_paths, tmp_path_factory.mktemp("ssp"), "table1")
    out["ssp"] = simulate_ssp(str(ssp), stop_time=system.stop_time, step_size=system.step,
                              parameter_set=fmpy_parameter_set(ssp))
    out["ssp_names"] = prefix_free_names([c.name for c in system.components])
    out["libcosim_ssp"] = libcosim_from_ssp(ssp, system, fmu_paths, out["ssp_names"])
    with created_components(system, "inprocess", None, CAPACITY) as (components, interfaces):
        wrapped = {name: ZeroUntilStepped(c) for name, c in components.items()}
        out["fmpy_start"] = JacobiMaster(system, wrapped, interfaces).run()
    out["algorithm"] = request.param
    return out


def libcosim_from_ssp(ssp, system, fmu_paths, names):
    from libcosimpy.CosimExecution import CosimExecution
    execution = CosimExecution.from_ssp_file(str(ssp))
    try:
        return record_execution(execution, system, typed_system(system, fmu_paths), names=names)
    finally:
        del execution


def ssp_column(runs, column: str) -> np.ndarray:
    """A recording column from simulate_ssp's result (its row i holds the values at t_(i+1))."""
    component, variable = column.split(".", 1)
    return np.asarray(runs["ssp"][f"{runs['ssp_names'][component]}.{variable}"], dtype=float)


def test_fmu_inprocess_and_libcosim_masters_agree_to_the_bit(runs):
    reference = runs["fmu"]
    for engine in ("inprocess", "libcosim", "libcosim_ssp"):
        other = runs[engine]
        assert other.columns == reference.columns and other.rows == reference.rows == STOP_TIME_S + 1
        for axis in OWN_AXES:
            assert np.max(np.abs(other.column(axis) - reference.column(axis))) <= 1e-6, (engine, axis)
        np.testing.assert_array_equal(other.values[:other.rows], reference.values[:reference.rows])
    # a real encounter: the controller decided every minute and altered course
    assert reference.column("controller.decision_count")[-1] == STOP_TIME_S // 60
    assert np.max(reference.column("controller.course_alteration")) > np.radians(20)


def test_simulate_ssp_is_navgames_master_with_fmpys_zero_start(runs):
    zero_start = runs["fmpy_start"]
    assert zero_start.complete and len(runs["ssp"]) == STOP_TIME_S
    checked = 0
    for i, column in enumerate(zero_start.columns):
        component, variable = column.split(".", 1)
        if f"{runs['ssp_names'][component]}.{variable}" in runs["ssp"].dtype.names:
            np.testing.assert_array_equal(ssp_column(runs, column), zero_start.values[1:zero_start.rows, i],
                                          err_msg=column)
            checked += 1
    assert checked >= 100           # every connected variable and probe of the system
    for axis in OWN_AXES:
        assert np.max(np.abs(ssp_column(runs, axis) - zero_start.column(axis)[1:])) <= 1e-6


def test_simulate_ssp_start_up_difference_is_measured_and_starts_at_the_first_scan(runs):
    reference, zero_start = runs["fmu"], runs["fmpy_start"]
    # the first step is the only place the schemes differ: the tracker's scan at t = 0
    first_track = "tracker.track[1].range"
    assert reference.column(first_track)[1] != zero_start.column(first_track)[1]
    deviation = np.hypot(ssp_column(runs, "own.north") - reference.column("own.north")[1:],
                         ssp_column(runs, "own.east") - reference.column("own.east")[1:])
    late = np.flatnonzero(deviation > 1e-6)
    print(f"\n{runs['algorithm']}: simulate_ssp vs navgame/libcosim own-ship max |d| = "
          f"{deviation.max():.1f} m, first > 1e-6 m at t = {late[0] + 1 if late.size else None} s")
    # identical until a decision has used the perturbed tracks (decisions every 60 s)
    assert late.size == 0 or late[0] + 1 > 60
    # measured 429 m (G) and 811 m (NG) over 1500 s with the present controller (622 m and 147 m
    # with an earlier one; `pytest -s -k start_up` prints it): if fmpy starts feeding initial outputs,
    # this fails and the four-master agreement can be asserted to 1e-6 m directly
    assert deviation.max() > 1e-6


def test_the_demo_ssp_with_its_schedule_runs_alike_in_libcosim_and_simulate_ssp(fmu_dir, tmp_path):
    """The demo's timed course order travels in the ``.ssp`` as a ``Schedule`` component: libcosim
    (``from_ssp_file``) and fmpy's ``simulate_ssp`` give the own ship's track of navgame's fmu
    engine to the bit (measured 0 m; the demo has no controller, so fmpy's zero first step
    changes nothing the own ship does). Without the Schedule the turn at 60 s would be missing."""
    from fmpy.ssp.simulation import simulate_ssp

    from navgame.orchestration.interop.ssp import with_schedules
    from navgame.orchestration.scenario.model import load_scenario
    scenario = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "demo_two_ships.toml")
    reference, _ = simulate(scenario, RunOptions(engine="fmu", fmu_dir=str(fmu_dir), progress=False))
    system = system_from_scenario(scenario, capacity=CAPACITY)
    fmu_paths = {m: fmu_dir / f"{m}.fmu" for m in ("ShipDynamics", "ArpaTracker", "Schedule")}
    ssp = export_ssp(system, fmu_paths, tmp_path, "demo")
    scheduled = with_schedules(system, fmu_paths)
    names = prefix_free_names([c.name for c in scheduled.components])
    libcosim = libcosim_from_ssp(ssp, scheduled, fmu_paths, names)
    fmpy_run = simulate_ssp(str(ssp), stop_time=system.stop_time, step_size=system.step,
                            parameter_set=fmpy_parameter_set(ssp))
    for axis in OWN_AXES:
        expected = reference.column(axis)
        np.testing.assert_array_equal(libcosim.column(axis), expected)
        np.testing.assert_array_equal(np.asarray(fmpy_run[f"{names['own']}.{axis.split('.')[1]}"]), expected[1:])
    assert np.degrees(reference.column("own.course")[-1]) == pytest.approx(30.0, abs=1.0)   # it turned
