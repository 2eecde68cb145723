"""Run an exported ``.ssp`` in cofmupy and write chosen outputs as CSV.

    python tests/hosts/cofmupy_ssp.py SYSTEM.ssp OUT.csv --stop-time 1500 [--step 1]
        [--channels own.north,own.east] [--cofmupy-order]

A host run in its own process and environment: cofmupy 1.0 pins fmpy 0.3.20 and pythonfmu 0.6.3,
so it cannot share navgame's; ``tests/integration/test_host_cofmupy.py`` installs it from the
package index into an environment of its own. cofmupy reads no SSP: its configuration (FMUs
with their start values, connections) is made here from the ``.ssp``'s ``SystemStructure.ssd``
with fmpy's SSD reader, and the FMUs are the ones inside the archive.

Two settings make cofmupy's master the one navgame and libcosim run (fixed-step Jacobi, inputs
fed with the outputs after initialisation), unless ``--cofmupy-order``:

* one group of all FMUs: cofmupy orders the FMUs by its connection graph and steps the groups one
  after another (Gauss-Seidel between groups), which is a different master;
* the outputs after initialisation are put into the connected inputs: cofmupy starts every
  input at 0 (or its configured value) for the first step.

And one that any cofmupy user needs: an input the system does not connect is configured with its
declared start value, since cofmupy would set it to 0 on every step.

Columns: ``time`` and the ``--channels`` (``component.variable``), one row per communication
point from the start.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import zipfile
from pathlib import Path


def number(parameter):
    """An SSV parameter's value (or a model variable's start) as a Python value of its type:
    cofmupy's FMI 2.0 handler passes it to ``setReal`` whatever the type, its FMI 3.0 handler to
    the setter of the type (``setInt32`` takes no float)."""
    value = getattr(parameter, "value", None)
    if value is None:
        value = parameter.start
    if parameter.type == "Boolean":
        return str(value).lower() in ("true", "1")
    if parameter.type in ("Integer", "Int32"):
        return int(value)
    return float(value)


def cofmupy_config(ssp: Path, unpacked: Path) -> dict:
    """cofmupy's configuration of the system in ``ssp`` (its FMUs unpacked into ``unpacked``)."""
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd
    with zipfile.ZipFile(ssp) as archive:
        archive.extractall(unpacked)
    system = read_ssd(str(ssp)).system
    fmus = []
    for element in system.elements:
        initialization = {}
        for binding in element.parameterBindings:
            for parameter_set in binding.parameterValues:
                for parameter in parameter_set.parameters:
                    initialization[parameter.name] = number(parameter)
        # cofmupy sets every input on every step, from 0 unless it is configured: an input the
        # system leaves at its declared start (a ship's speed_order, -1 = "no order") gets it
        for variable in read_model_description(str(unpacked / element.source)).modelVariables:
            if variable.causality == "input" and variable.name not in initialization:
                initialization[variable.name] = number(variable)
        fmus.append({"id": element.name, "path": str(unpacked / element.source),
                     "initialization": initialization})
    connections = [{"source": {"type": "fmu", "id": c.startElement, "variable": c.startConnector},
                    "target": {"type": "fmu", "id": c.endElement, "variable": c.endConnector}}
                   for c in system.connections]
    return {"fmus": fmus, "connections": connections, "cosim_method": "jacobi", "iterative": False}


def feed_initial_outputs(master) -> None:
    """Put every connected output's value after initialisation into its inputs."""
    for (source, output), targets in master.connections.items():
        value = master.fmu_handlers[source].get_variable(output)
        for target, variable in targets:
            master._input_dict[target][variable] = list(value)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ssp")
    parser.add_argument("out")
    parser.add_argument("--stop-time", type=float, required=True)
    parser.add_argument("--step", type=float, default=1.0)
    parser.add_argument("--channels", default="own.north,own.east")
    parser.add_argument("--cofmupy-order", action="store_true",
                        help="keep cofmupy's own grouping and zero first inputs")
    args = parser.parse_args()
    from cofmupy import Coordinator
    channels = [tuple(c.split(".", 1)) for c in args.channels.split(",")]
    with tempfile.TemporaryDirectory(prefix="cofmupy_ssp_") as tmp:
        coordinator = Coordinator()
        coordinator.start(cofmupy_config(Path(args.ssp), Path(tmp)))
        master = coordinator.master
        if not args.cofmupy_order:
            master.sequence_order = [[fmu["id"] for fmu in master.fmu_config_list]]
            feed_initial_outputs(master)

        def row():
            values = [master.fmu_handlers[c].get_variable(v)[0] for c, v in channels]
            return [master.current_time, *values]
        rows = [row()]
        steps = round(args.stop_time / args.step)
        for _ in range(steps):
            coordinator.do_step(args.step)
            rows.append(row())
    with open(args.out, "w") as f:
        f.write(",".join(["time", *(f"{c}.{v}" for c, v in channels)]) + "\n")
        f.writelines(",".join(repr(float(x)) for x in r) + "\n" for r in rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
