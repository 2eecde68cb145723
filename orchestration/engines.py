"""Engines: how the components of a system are created (fmu through fmpy, or inprocess)."""
from __future__ import annotations

import shutil
from contextlib import contextmanager
from pathlib import Path

from .components import (FmuComponent, InprocessComponent, extract_fmu, interface_from_fmu,
                         load_slave_class)
from .errors import InvalidInputError
from .system import SystemDescription

ENGINES = ("fmu", "inprocess")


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
    if engine not in ENGINES:
        raise InvalidInputError(f"--engine {engine!r}: choose one of {', '.join(ENGINES)}")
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
