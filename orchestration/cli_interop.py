"""``navgame export osp|ssp`` and ``navgame import``: the FMUs in other tools, other tools' scenarios.

Registered through :data:`navgame.orchestration.cli.COMMAND_MODULES`. Invalid input (scenario,
traffic situation, output location) exits with status 2 and one message naming the file and
the problem; nothing is written then.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from .errors import EXIT_OK, InvalidInputError


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{value} must be a finite number > 0")
    return value


def register(subparsers) -> None:
    """Add the ``export`` and ``import`` subcommands."""
    from navgame.fmus.builder import DEFAULT_MAX_TARGETS

    from .cli import _positive_int
    export = subparsers.add_parser(
        "export", help="export a scenario's system for other co-simulation tools (OSP/libcosim, SSP)")
    export.add_argument("format", choices=["osp", "ssp"],
                        help="osp: OspSystemStructure.xml + OspModelDescriptions + FMUs; ssp: one .ssp file")
    export.add_argument("scenario", help="scenario TOML file")
    export.add_argument("--out", required=True, help="output directory")
    export.add_argument("--algorithm", choices=["G", "NG"])
    export.add_argument("--strategy-set", choices=["A", "B", "C", "D", "E"])
    export.add_argument("--selection", choices=["min-deviation", "min-risk"])
    export.add_argument("--seed", type=int)
    export.add_argument("--max-targets", type=_positive_int, default=DEFAULT_MAX_TARGETS)
    export.add_argument("--fmu-dir", default=None, help="export prebuilt FMUs from this directory")
    export.add_argument("--overwrite", action="store_true", help="replace files already in --out")
    export.set_defaults(handler=cmd_export)

    imported = subparsers.add_parser(
        "import", help="convert a DNV TrafficSituation (JSON: maritime-schema 0.0.7, or trafficgen's own "
                       "output) into a scenario TOML file")
    imported.add_argument("traffic_situation",
                          help="TrafficSituation JSON file: maritime-schema 0.0.7's layout, or trafficgen's "
                               "(schemaVersion 0.2.0, as 'trafficgen gen-situation -o' writes it)")
    imported.add_argument("--out", required=True, help="scenario TOML file to write")
    imported.add_argument("--stop-time-s", type=_positive_float, default=None,
                          help="simulated time (default: latest CPA on the initial courses + 30 min)")
    imported.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    imported.set_defaults(handler=cmd_import)


def cmd_export(args) -> int:
    from .export_common import prepare_export_dir
    from .export_osp import export_osp, exported_files
    from .export_ssp import ssp_bytes, write_ssp
    from .fmu_cache import ensure_fmus
    from .run import apply_overrides
    from .scenario import load_scenario
    from .system import system_from_scenario
    scenario = load_scenario(args.scenario)
    if args.seed is not None and args.seed < 0:
        raise InvalidInputError(f"--seed {args.seed}: must be >= 0")
    scenario = apply_overrides(scenario, algorithm=args.algorithm, strategy_set=args.strategy_set,
                               selection=args.selection, seed=args.seed)
    if len(scenario.targets) > args.max_targets:
        raise InvalidInputError(f"{args.scenario}: {len(scenario.targets)} targets exceed the FMU capacity "
                                f"of {args.max_targets} (use --max-targets)")
    system = system_from_scenario(scenario, capacity=args.max_targets)
    name = Path(args.scenario).stem
    fmu_paths = ensure_fmus(args.max_targets, args.fmu_dir)
    if args.format == "osp":
        prepare_export_dir(args.out, exported_files(system, fmu_paths), args.overwrite)
        structure = export_osp(system, fmu_paths, args.out)
        print(f"OSP configuration in {args.out}: {structure.name}, "
              f"{len(system.components)} simulators, {len(system.models())} FMUs with OspModelDescriptions"
              + (", timed events in events.json" if system.events else ""))
        return EXIT_OK
    data = ssp_bytes(system, fmu_paths, name)    # refuses what SSP cannot carry, before writing
    prepare_export_dir(args.out, [f"{name}.ssp"], args.overwrite)
    path = write_ssp(data, args.out, name)
    print(f"SSP package {path}: {len(system.components)} components, {len(system.connections)} connections")
    return EXIT_OK


def cmd_import(args) -> int:
    from .maritime_schema import import_traffic_situation
    scenario, out = import_traffic_situation(args.traffic_situation, args.out, overwrite=args.overwrite,
                                             stop_time_s=args.stop_time_s)
    print(f"scenario {out}: own ship and {len(scenario.targets)} targets, "
          f"{scenario.simulation.stop_time_s:g} s")
    return EXIT_OK
