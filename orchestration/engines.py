"""Engines: how a system is run.

``fmu`` (the FMU files through fmpy) and ``inprocess`` (the same slave classes, no FMI) create
components that navgame's :class:`~navgame.orchestration.master.JacobiMaster` steps;
``libcosim`` hands the exported OSP system to libcosim's own fixed-step master
(:mod:`navgame.orchestration.libcosim_engine`). :func:`run_system` is the one entry point.
"""
from __future__ import annotations

import shutil
from contextlib import contextmanager
from pathlib import Path

from .components import (FmuComponent, InprocessComponent, extract_fmu, interface_from_fmu,
                         load_slave_class)
from .errors import InvalidInputError
from .master import JacobiMaster, Recording
from .system import SystemDescription

#: Engines whose components navgame's Jacobi master steps.
COMPONENT_ENGINES = ("fmu", "inprocess")
#: Every engine of ``navgame run --engine``.
ENGINES = COMPONENT_ENGINES + ("libcosim",)
#: Engines that run the built FMU files (and so need them).
FMU_ENGINES = ("fmu", "libcosim")


def inprocess_slave_class(model: str, capacity: int):
    """The slave class of ``model``, with the slot capacity the FMU would be built with."""
    cls = load_slave_class(model)
    if hasattr(cls, "capacity") and cls.capacity != capacity:
        cls = type(model, (cls,), {"capacity": capacity})
    return cls


@contextmanager
def created_components(system: SystemDescription, engine: str, fmu_paths: dict[str, Path] | None,
                       capacity: int):
    """Yield ``(components, interfaces)`` for ``system``; unpacked FMUs are removed afterwards."""
    if engine not in COMPONENT_ENGINES:
        raise InvalidInputError(f"--engine {engine!r}: components exist only for "
                                f"{', '.join(COMPONENT_ENGINES)}")
    components, interfaces, unzipped = {}, {}, []
    try:
        if engine == "fmu":
            loaded = {}
            for model in sorted(system.models()):
                if fmu_paths is None or model not in fmu_paths:
                    raise InvalidInputError(f"no FMU given for model '{model}'")
                interface, md = interface_from_fmu(fmu_paths[model])
                if interface.model_identifier != model:
                    raise InvalidInputError(f"{fmu_paths[model]}: model identifier "
                                            f"'{interface.model_identifier}', expected '{model}'")
                unzip_dir = extract_fmu(fmu_paths[model])
                unzipped.append(unzip_dir)
                loaded[model] = (interface, md, unzip_dir)
            for spec in system.components:
                interface, md, unzip_dir = loaded[spec.model]
                components[spec.name] = FmuComponent(spec.name, fmu_paths[spec.model], unzip_dir, md)
                interfaces[spec.name] = interface
        else:
            classes = {model: inprocess_slave_class(model, capacity) for model in system.models()}
            for spec in system.components:
                component = InprocessComponent(spec.name, classes[spec.model])
                components[spec.name] = component
                interfaces[spec.name] = component.interface
        yield components, interfaces
    finally:
        for directory in unzipped:
            shutil.rmtree(directory, ignore_errors=True)


def run_system(system: SystemDescription, engine: str, fmu_paths: dict[str, Path] | None, capacity: int,
               progress=None, should_stop=None) -> Recording:
    """Run ``system`` to its stop time with ``engine`` and return the recording."""
    if engine not in ENGINES:
        raise InvalidInputError(f"--engine {engine!r}: choose one of {', '.join(ENGINES)}")
    if engine == "libcosim":
        from .libcosim_engine import run_libcosim
        if fmu_paths is None:
            raise InvalidInputError("--engine libcosim needs the FMU files")
        return run_libcosim(system, fmu_paths, capacity, progress=progress, should_stop=should_stop)
    with created_components(system, engine, fmu_paths, capacity) as (components, interfaces):
        return JacobiMaster(system, components, interfaces).run(progress=progress, should_stop=should_stop)
