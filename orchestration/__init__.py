"""navgame's orchestration: from a scenario file to co-simulation runs, studies and reports.

The subpackages, in the direction their imports go (docs/architecture.md §2)::

    cli/       the ``navgame`` command: one module per command, shared options
    studies/   the paper experiment, the sensitivity sweep, the encounter benchmark, run files
    reports/   figures and report writers (the only place matplotlib is used)
    runs/      one run end to end: engine choice, --set, signals, summary, result files
    interop/   other tools' formats and masters: OSP, SSP, libcosim, maritime-schema, trafficgen
    scenario/  the scenario format, overrides, and the wiring of a scenario into a system
    cosim/     system structure, components, the Jacobi master, recording, engines, FMU cache

plus :mod:`.errors` (typed errors, each an exit status) and :mod:`.files` (atomic writes).
The data flow of one run: ``scenario.model.load_scenario`` -> ``scenario.wiring.system_from_scenario``
-> ``runs.engine.run_system`` (components from ``cosim.engines``, stepped by
``cosim.master.JacobiMaster`` into a ``cosim.recording.Recording``) -> ``runs.results.summarise``
and ``runs.results.write_results``.
"""
