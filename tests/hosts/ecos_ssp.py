"""Run an exported ``.ssp`` in ecos (ecospy) and write the own ship's track as CSV.

    python tests/hosts/ecos_ssp.py SYSTEM.ssp TRACK.csv --stop-time 5400 [--parameter-set NAME]

A host run of its own process (ecos loads the pythonfmu FMUs into it, as any host does). ecos
links ``libtbb.so.12``; the ``tbb`` wheel of the test extras provides it under
``<prefix>/lib``, preloaded here, so no system package is needed. ``--parameter-set`` is the
set ``init`` applies (navgame's export names every component's set ``start values``); ecos
applies none unless one is named. Columns: ``time,own.north,own.east``.
"""
from __future__ import annotations

import argparse
import ctypes
import os
import sys


def preload_tbb() -> None:
    """Load ``libtbb.so.12`` from the environment (the ``tbb`` wheel) if the system has none."""
    path = os.path.join(sys.prefix, "lib", "libtbb.so.12")
    if os.path.exists(path):
        ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ssp")
    parser.add_argument("track")
    parser.add_argument("--stop-time", type=float, required=True)
    parser.add_argument("--step", type=float, default=1.0)
    parser.add_argument("--parameter-set", default=None)
    args = parser.parse_args()
    preload_tbb()
    from ecospy import EcosSimulation
    rows = []
    with EcosSimulation(step_size=args.step, ssp_path=args.ssp) as sim:
        if not sim.init(0, args.parameter_set):
            print("ecos: init failed", file=sys.stderr)
            return 1
        rows.append((sim.get_time(), sim.get_real("own::north"), sim.get_real("own::east")))
        while sim.get_time() < args.stop_time - 1e-9:
            sim.step()
            rows.append((sim.get_time(), sim.get_real("own::north"), sim.get_real("own::east")))
        sim.terminate()
    with open(args.track, "w") as f:
        f.write("time,own.north,own.east\n")
        f.writelines(f"{t!r},{n!r},{e!r}\n" for t, n, e in rows)
    return 0


if __name__ == "__main__":
    status = main()
    # Leave without interpreter finalisation, as navgame's CLI does (orchestration/cli.py:
    # run_cli): pythonfmu 0.7 can abort there after its FMUs were freed ("corrupted double-linked
    # list", status -6; pythonfmu issues #228/#229). Seen once here in CI (the demo test, under
    # load) with the whole track already written: every FMI call, terminate and the freeing of
    # the instances had run.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
