"""Shared fixtures: FMUs are built once per test session into a temporary directory."""
from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """Directory holding freshly built navgame FMUs (default capacity)."""
    from navgame.fmus.builder import build_all
    out = tmp_path_factory.mktemp("fmus")
    build_all(out)
    return out


@pytest.fixture(scope="session")
def fmu3_dir(tmp_path_factory):
    """Directory holding freshly built FMI 3.0 variants of navgame's FMUs (default capacity)."""
    from navgame.fmus.builder import build_all
    out = tmp_path_factory.mktemp("fmus3")
    build_all(out, fmi_version=3)
    return out
