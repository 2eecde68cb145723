"""Where ``navgame run`` finds its FMUs: a directory given by the user, or a build cache.

The cache key is a hash of the navgame code that goes into the FMUs, the pythonfmu version and
the slot capacity, so a changed model is rebuilt and an unchanged one is reused.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pythonfmu

from navgame.fmus.builder import FMU_SPECS, PACKAGE_ROOTS, build_all

from ..errors import InvalidInputError

__all__ = ["cache_root", "ensure_fmus", "source_fingerprint"]


def source_fingerprint(capacity: int) -> str:
    digest = hashlib.sha256(f"pythonfmu={pythonfmu.__version__};capacity={capacity}".encode())
    for root in sorted(PACKAGE_ROOTS.values()):
        for path in sorted(root.rglob("*.py")):
            digest.update(str(path.relative_to(root.parent)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    base = os.environ.get("NAVGAME_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "navgame")
    return Path(base) / "fmus"


def ensure_fmus(capacity: int, fmu_dir: str | Path | None = None) -> dict[str, Path]:
    """Paths of every navgame FMU, building them into the cache when needed."""
    if fmu_dir is not None:
        fmu_dir = Path(fmu_dir)
        paths = {spec.model_identifier: fmu_dir / f"{spec.model_identifier}.fmu" for spec in FMU_SPECS}
        missing = [str(p) for p in paths.values() if not p.is_file()]
        if missing:
            raise InvalidInputError(f"--fmu-dir {fmu_dir}: missing {', '.join(missing)}")
        return paths
    directory = cache_root() / source_fingerprint(capacity)
    paths = {spec.model_identifier: directory / f"{spec.model_identifier}.fmu" for spec in FMU_SPECS}
    if not all(p.is_file() for p in paths.values()):
        build_all(directory, capacity)
    return paths
