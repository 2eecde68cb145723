"""Where ``navgame run`` finds its FMUs: a directory given by the user, or a build cache.

The cache key is a hash of the navgame code that goes into the FMUs, the pythonfmu version and
the slot capacity, so a changed model is rebuilt and an unchanged one is reused.
"""
from __future__ import annotations

import hashlib
import os
import zipfile
from xml.etree import ElementTree
from pathlib import Path

import pythonfmu

from navgame.fmus.builder import FMI_VERSIONS, FMU_SPECS, PACKAGE_ROOTS, build_all

from ..errors import InvalidInputError

__all__ = ["cache_root", "ensure_fmus", "fmi_version_of", "source_fingerprint"]


def source_fingerprint(capacity: int, fmi_version: int = 2) -> str:
    builder = f"pythonfmu={pythonfmu.__version__}"
    if fmi_version != 2:
        import pythonfmu3
        builder += f";fmi={fmi_version};pythonfmu3={pythonfmu3.__version__}"
    digest = hashlib.sha256(f"{builder};capacity={capacity}".encode())
    for root in sorted(PACKAGE_ROOTS.values()):
        for path in sorted(root.rglob("*.py")):
            digest.update(str(path.relative_to(root.parent)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    base = os.environ.get("NAVGAME_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "navgame")
    return Path(base) / "fmus"


def fmi_version_of(fmu_path: Path) -> str:
    """The ``fmiVersion`` an FMU's model description declares ("2.0", "3.0", ...): the root
    element's attribute only (the engine reads and validates the whole description later)."""
    try:
        with zipfile.ZipFile(fmu_path) as archive, archive.open("modelDescription.xml") as xml:
            _, root = next(ElementTree.iterparse(xml, events=("start",)))
        return root.attrib["fmiVersion"]
    except (OSError, KeyError, StopIteration, zipfile.BadZipFile, ElementTree.ParseError) as exc:
        raise InvalidInputError(f"{fmu_path}: not a usable FMU ({type(exc).__name__}: {exc})") from None


def ensure_fmus(capacity: int, fmu_dir: str | Path | None = None, fmi_version: int = 2) -> dict[str, Path]:
    """Paths of every navgame FMU (FMI ``fmi_version``.0), building them into the cache when
    needed; FMUs given in ``fmu_dir`` must be of that FMI version."""
    if fmi_version not in FMI_VERSIONS:
        raise InvalidInputError(f"--fmi-version {fmi_version!r}: must be one of "
                                f"{', '.join(map(str, FMI_VERSIONS))}")
    if fmu_dir is not None:
        fmu_dir = Path(fmu_dir)
        paths = {spec.model_identifier: fmu_dir / f"{spec.model_identifier}.fmu" for spec in FMU_SPECS}
        missing = [str(p) for p in paths.values() if not p.is_file()]
        if missing:
            raise InvalidInputError(f"--fmu-dir {fmu_dir}: missing {', '.join(missing)}")
        for path in paths.values():
            declared = fmi_version_of(path)
            if declared.split(".")[0] != str(fmi_version):
                raise InvalidInputError(f"--fmu-dir {fmu_dir}: {path.name} is an FMI {declared} FMU, "
                                        f"not FMI {fmi_version}.0")
        return paths
    directory = cache_root() / source_fingerprint(capacity, fmi_version)
    paths = {spec.model_identifier: directory / f"{spec.model_identifier}.fmu" for spec in FMU_SPECS}
    if not all(p.is_file() for p in paths.values()):
        build_all(directory, capacity, fmi_version)
    return paths
