"""The ``libcosim`` engine: the exported OSP system run by OSP's libcosim (through libcosimpy).

The system is exported with :func:`~navgame.orchestration.export_osp.export_osp` into a
temporary directory and loaded with ``CosimExecution.from_osp_config_file``, so what runs is
exactly what a user gets from ``navgame export osp``. libcosim's pieces stay separate, as in
libcosim itself:

* **algorithm**: ``fixedStep`` from the OSP file (fixed-step Jacobi; libcosim feeds the outputs
  after initialisation into the first step, as navgame's own master does);
* **manipulator**: timed events (manoeuvres) are the exported libcosim scenario file
  ``events.json``, loaded into a scenario manager (``override`` actions, applied by libcosim at
  the first communication point at or after their time: the master's rule);
* **observers**: a buffered time-series observer records every Real and Integer probe at every
  step, including the values after initialisation; libcosim's time-series observer has no
  Boolean support, so Boolean probes are read from a last-value observer after each step, and
  their value at the start time is the FMU's declared start value (``cosim_execution_step``
  initialises and steps in one call, so nothing can be read in between).

The execution is stepped in chunks (one step at a time when there are Boolean probes) so that
progress is reported and SIGINT/SIGTERM stop the run cleanly. The result is a
:class:`~navgame.orchestration.master.Recording` like the other engines produce; a failing step
ends it incomplete with libcosim's error message. Before libcosim sees the system, every
component is initialised once through fmpy (:func:`preflight`): libcosim 0.11 aborts the
process when an FMU fails during initialisation.
"""
from __future__ import annotations

import ctypes
import gc
import tempfile
from pathlib import Path

import numpy as np

from ..cosim.engines import created_components
from ..cosim.recording import Recording
from ..cosim.structure import SystemDescription
from ..errors import InvalidInputError, NavgameError
from .osp import EVENTS, export_osp
from .typed import typed_system

__all__ = ["CHUNK_STEPS", "new_recording", "preflight", "record_execution", "run_libcosim"]

CHUNK_STEPS = 64


def _libcosim():
    try:
        from libcosimpy import CosimEnums, CosimExecution, CosimLogging, CosimManipulator, CosimObserver
        from libcosimpy._internal import get_last_error_message, libcosimc, wrap_function
    except ImportError as exc:  # pragma: no cover - libcosimpy is a dependency
        raise InvalidInputError(f"--engine libcosim needs libcosimpy ({exc})") from None
    return {"enums": CosimEnums, "execution": CosimExecution.CosimExecution, "logging": CosimLogging,
            "manipulator": CosimManipulator.CosimManipulator, "observer": CosimObserver.CosimObserver,
            "last_error": get_last_error_message, "lib": libcosimc, "wrap": wrap_function}


def _samples(cosim, observer, kind: str, slave: int, reference: int, count: int) -> list:
    """``count`` time-series samples from step 0 (libcosimpy's own reader drops the last one)."""
    c_type = ctypes.c_double if kind == "Real" else ctypes.c_int
    name = "cosim_observer_slave_get_real_samples" if kind == "Real" else \
        "cosim_observer_slave_get_integer_samples"
    values = (c_type * count)()
    steps = (ctypes.c_int64 * count)()
    times = (ctypes.c_int64 * count)()
    function = cosim["wrap"](lib=cosim["lib"](), funcname=name, restype=ctypes.c_int64,
                             argtypes=[ctypes.POINTER(cosim["observer"]), ctypes.c_int, ctypes.c_uint32,
                                       ctypes.c_int64, ctypes.c_size_t, c_type * count,
                                       ctypes.c_int64 * count, ctypes.c_int64 * count])
    got = function(observer.ptr(), slave, reference, 0, count, values, steps, times)
    if got < 0:
        raise RuntimeError(f"libcosim time series of slave {slave}, reference {reference}: "
                           f"{cosim['last_error']()}")
    if list(steps[:got]) != list(range(got)):
        raise RuntimeError(f"libcosim time series of slave {slave} has gaps: steps {list(steps[:got])[:5]}...")
    return values[:got]


class _Probes:
    """Where each probe lives in the execution: slave index, value reference, type, start value."""

    def __init__(self, execution, system: SystemDescription, typed, names: dict[str, str]):
        indices = {info.name.decode(): info.index for info in execution.slave_infos()}
        self.entries = []
        for column, probe in enumerate(system.probes):
            var = typed.variable(probe.component, probe.variable)
            slave = indices.get(names.get(probe.component, probe.component))
            if slave is None:
                raise InvalidInputError(f"the libcosim execution has no simulator for '{probe.component}'")
            self.entries.append((column, slave, var.valueReference, var.type, var.start))
        self.booleans: dict[int, list[tuple[int, int]]] = {}
        for column, slave, reference, kind, _ in self.entries:
            if kind == "Boolean":
                self.booleans.setdefault(slave, []).append((column, reference))

    def start_time_series(self, observer, enums) -> None:
        for _, slave, reference, kind, _ in self.entries:
            if kind != "Boolean":
                kind_enum = enums.CosimVariableType.REAL if kind == "Real" else enums.CosimVariableType.INTEGER
                if not observer.start_time_series(slave, reference, kind_enum):
                    raise RuntimeError(f"libcosim cannot observe slave {slave} reference {reference}")

    def initial_booleans(self, row: np.ndarray) -> None:
        for column, _, _, kind, start in self.entries:
            if kind == "Boolean":
                row[column] = 1.0 if str(start).lower() in ("true", "1") else 0.0

    def read_booleans(self, observer, row: np.ndarray) -> None:
        for slave, items in self.booleans.items():
            values = observer.last_boolean_values(slave, [reference for _, reference in items])
            for (column, _), value in zip(items, values):
                row[column] = 1.0 if value else 0.0


def _fill_time_series(cosim, observer, probes: _Probes, recording: Recording, rows: int) -> None:
    for column, slave, reference, kind, _ in probes.entries:
        if kind != "Boolean":
            values = _samples(cosim, observer, kind, slave, reference, rows)
            recording.values[:len(values), column] = values


def preflight(system: SystemDescription, fmu_paths: dict[str, Path], capacity: int) -> None:
    """Initialise every component once through fmpy with its start values.

    libcosim initialises the FMUs on worker threads and does not catch a failure there: an FMU
    that refuses its parameters ends the whole process (``std::terminate``). The same FMU files
    are initialised here first, so such a failure becomes an
    :class:`~navgame.orchestration.errors.FmuStatusError` naming the component.
    """
    with created_components(system, "fmu", fmu_paths, capacity) as (components, interfaces):
        for spec in system.components:
            values = [(interfaces[spec.name].variable(name, spec.name), value)
                      for name, value in spec.start_values.items()]
            # an instance that failed (fmi2Fatal) must not be called again, not even terminated
            components[spec.name].initialize(system.start_time, system.stop_time, values)
            components[spec.name].terminate()


def new_recording(system: SystemDescription) -> Recording:
    """An empty recording of ``system``'s probes (rows filled by :func:`record_execution`)."""
    n = system.n_steps
    return Recording([p.column for p in system.probes],
                     system.start_time + system.step * np.arange(n + 1, dtype=float),
                     np.zeros((n + 1, len(system.probes))))


def run_libcosim(system: SystemDescription, fmu_paths: dict[str, Path], capacity: int, progress=None,
                 should_stop=None) -> Recording:
    """Export ``system`` as OSP, run it with libcosim and return the recording (incomplete on failure)."""
    cosim = _libcosim()
    cosim["logging"].log_output_level(cosim["logging"].CosimLogLevel.WARNING)
    typed = typed_system(system, fmu_paths)
    try:
        preflight(system, fmu_paths, capacity)
    except NavgameError as exc:
        recording = new_recording(system)
        recording.error = str(exc)
        return recording
    with tempfile.TemporaryDirectory(prefix="navgame_osp_") as tmp:
        structure = export_osp(system, fmu_paths, tmp)
        try:
            execution = cosim["execution"].from_osp_config_file(str(structure))
        except AssertionError:
            raise InvalidInputError(f"libcosim cannot load the exported system: {cosim['last_error']()}") from None
        events = Path(tmp) / EVENTS
        try:
            return record_execution(execution, system, typed, events=events if events.exists() else None,
                                    progress=progress, should_stop=should_stop)
        finally:
            del execution
            gc.collect()  # destroy the execution (and free the FMU instances) before the files go


def record_execution(execution, system: SystemDescription, typed, *, names: dict[str, str] | None = None,
                     events: Path | None = None, progress=None, should_stop=None) -> Recording:
    """Step a loaded libcosim ``execution`` of ``system`` to its stop time, recording the probes.

    ``names`` maps component names to simulator names where they differ (an SSP export's
    prefix-free names); ``events`` is a libcosim scenario file to load into a scenario manager.
    """
    cosim = _libcosim()
    n = system.n_steps
    recording = new_recording(system)
    probes = _Probes(execution, system, typed, names or {})
    series = cosim["observer"].create_time_series(n + 1)
    execution.add_observer(series)
    probes.start_time_series(series, cosim["enums"])
    last = None
    if probes.booleans:
        last = cosim["observer"].create_last_value()
        execution.add_observer(last)
    if events is not None:
        manager = cosim["manipulator"].create_scenario_manager()
        execution.add_manipulator(manager)
        if not execution.load_scenario(manager, str(events)):
            raise InvalidInputError(f"libcosim cannot load the timed events: {cosim['last_error']()}")
    probes.initial_booleans(recording.values[0])
    chunk = 1 if last is not None else CHUNK_STEPS
    done = 0
    reason = should_stop() if should_stop is not None else None
    if reason:   # a stop asked for while libcosim loaded: honoured before the first step
        recording.interrupted_by = reason
        recording.error = f"interrupted by {reason} at t = {system.start_time:g} s"
        recording.rows = 0       # libcosim has recorded no sample before a step: nothing to keep
        return recording
    while done < n:
        steps = min(chunk, n - done)
        if not execution.step(steps):
            message = cosim["last_error"]().strip()
            done = _steps_done(execution, system)
            recording.error = (f"libcosim: the step from t = {system.start_time + done * system.step:g} s "
                               f"failed: {message}")
            break
        done += steps
        if last is not None:
            probes.read_booleans(last, recording.values[done])
        if progress is not None:
            progress(done)
        reason = should_stop() if should_stop is not None else None
        if reason and done < n:
            recording.interrupted_by = reason
            recording.error = f"interrupted by {reason} at t = {system.start_time + done * system.step:g} s"
            break
    recording.complete = done == n and recording.error is None
    recording.rows = done + 1
    _fill_time_series(cosim, series, probes, recording, recording.rows)
    return recording


def _steps_done(execution, system) -> int:
    """Completed communication steps according to the execution's clock (after a failure)."""
    elapsed_ns = int(execution.status().current_time) - int(round(system.start_time * 1e9))
    return max(0, int(round(elapsed_ns / (system.step * 1e9))))
