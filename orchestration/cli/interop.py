"""``navgame export osp|ssp`` and ``navgame import``: the FMUs in other tools, other tools' scenarios.

Invalid input (scenario,
traffic situation, output location) exits with status 2 and one message naming the file and
the problem; nothing is written then.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import EXIT_OK, InvalidInputError
from ..signals import POLICY
from .options import add_control_options, control_overrides, positive_float, positive_int

__all__ = ["cmd_export", "cmd_import", "register"]


def register(subparsers) -> None:
    """Add the ``export`` and ``import`` subcommands."""
    from navgame.fmus.builder import DEFAULT_MAX_TARGETS

    export = subparsers.add_parser(
        "export", help="export a scenario's system for other co-simulation tools (OSP/libcosim, SSP)")
    export.add_argument("format", choices=["osp", "ssp"],
                        help="osp: OspSystemStructure.xml + OspModelDescriptions + FMUs; ssp: one .ssp file")
    export.add_argument("scenario", help="scenario TOML file")
    export.add_argument("--out", required=True, help="output directory")
    add_control_options(export)
    export.add_argument("--max-targets", type=positive_int, default=DEFAULT_MAX_TARGETS)
    export.add_argument("--fmu-dir", default=None, help="export prebuilt FMUs from this directory")
    export.add_argument("--fmi-version", type=int, choices=(2, 3), default=2,
                        help="FMI version of the exported FMUs (default 2; 3: the FMI 3.0 variants, "
                             "ssp only)")
    export.add_argument("--overwrite", action="store_true", help="replace files already in --out")
    export.set_defaults(handler=cmd_export)

    imported = subparsers.add_parser(
        "import", help="convert a DNV TrafficSituation (JSON: maritime-schema 0.0.7, or trafficgen's own "
                       "output) into a scenario TOML file")
    imported.add_argument("traffic_situation",
                          help="TrafficSituation JSON file: maritime-schema 0.0.7's layout, or trafficgen's "
                               "(schemaVersion 0.2.0, as 'trafficgen gen-situation -o' writes it)")
    imported.add_argument("--out", required=True, help="scenario TOML file to write")
    imported.add_argument("--stop-time-s", type=positive_float, default=None,
                          help="simulated time (default: latest CPA on the initial courses + 30 min)")
    imported.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    imported.set_defaults(handler=cmd_import)


def cmd_export(args) -> int:
    """Export the scenario's system as OSP (directory) or SSP (one file) into ``--out``."""
    from ..cosim.fmu_cache import ensure_fmus
    from ..files import prepare_output_dir
    from ..interop.osp import export_osp, exported_files
    from ..interop.ssp import ssp_bytes, with_schedules, write_ssp
    from ..scenario.model import load_scenario
    from ..scenario.overrides import apply_overrides
    from ..scenario.wiring import system_from_scenario
    scenario = apply_overrides(load_scenario(args.scenario), **control_overrides(args))
    system = system_from_scenario(scenario, capacity=args.max_targets)
    name = Path(args.scenario).stem
    if args.format == "osp" and args.fmi_version != 2:
        raise InvalidInputError(f"--fmi-version {args.fmi_version}: the OSP export is of FMI 2.0 FMUs "
                                f"(libcosim runs those); export FMI 3.0 FMUs as ssp")
    fmu_paths = ensure_fmus(args.max_targets, args.fmu_dir, args.fmi_version)
    if args.format == "osp":
        prepare_output_dir(args.out, args.overwrite, exported_files(system, fmu_paths), what="an export")
        with POLICY.phase("writing", "defer", cut=True):
            structure = export_osp(system, fmu_paths, args.out)
        print(f"OSP configuration in {args.out}: {structure.name}, "
              f"{len(system.components)} simulators, {len(system.models())} FMUs with OspModelDescriptions"
              + (", timed events in events.json" if system.events else ""))
        return EXIT_OK
    exported = with_schedules(system, fmu_paths)
    data = ssp_bytes(exported, fmu_paths, name)    # refuses what SSP cannot carry, before writing
    prepare_output_dir(args.out, args.overwrite, [f"{name}.ssp"], what="an export")
    with POLICY.phase("writing", "defer", cut=True):
        path = write_ssp(data, args.out, name)
    schedules = len(exported.components) - len(system.components)
    print(f"SSP package {path}: {len(exported.components)} components, {len(exported.connections)} connections"
          + (f" ({schedules} Schedule components for the timed events)" if schedules else ""))
    return EXIT_OK


def cmd_import(args) -> int:
    """Convert a TrafficSituation file into a scenario TOML file."""
    from ..interop.maritime_schema import import_traffic_situation
    with POLICY.phase("writing", "defer", cut=True):   # reads, checks, then one atomic write
        scenario, out = import_traffic_situation(args.traffic_situation, args.out,
                                                 overwrite=args.overwrite, stop_time_s=args.stop_time_s)
    print(f"scenario {out}: own ship and {len(scenario.targets)} targets, "
          f"{scenario.simulation.stop_time_s:g} s")
    return EXIT_OK
