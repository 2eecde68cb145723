"""Each built FMU tells a host what it needs (issue 18): ``documentation/index.html`` names the
embedded interpreter's ``libpython``, how to preload it, and the packages of
``resources/requirements.txt``."""
import sys
import zipfile

import pytest

from navgame.fmus.builder import FMU_SPECS


@pytest.mark.parametrize("spec", FMU_SPECS, ids=lambda s: s.model_identifier)
def test_the_fmu_documents_what_the_host_process_needs(fmu_dir, spec):
    with zipfile.ZipFile(fmu_dir / f"{spec.model_identifier}.fmu") as archive:
        page = archive.read("documentation/index.html").decode("utf-8")
        requirements = archive.read("resources/requirements.txt").decode("utf-8").split()
    version = f"{sys.version_info.major}.{sys.version_info.minor}"
    assert f"libpython{version}" in page and "LD_PRELOAD" in page and "_Py_NoneStruct" in page
    assert requirements == list(spec.requirements)
    assert all(package in page for package in requirements)
