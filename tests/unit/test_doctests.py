"""Every docstring example (``>>>``) of the listed packages runs and gives the output it shows.

The modules are discovered with :mod:`pkgutil` (a new module is tested without being listed
here) and run with the standard :mod:`doctest` module, one test per module: the models, the FMU
slaves, every orchestration module (subpackages included) and the public API ``navgame``.
To cover another package, add it to ``PACKAGES``.
"""
import doctest
import functools
import importlib
import pkgutil

import pytest

import navgame
import navgame.fmus
import navgame.models
import navgame.orchestration

PACKAGES = (navgame.models, navgame.fmus, navgame.orchestration)


def modules(packages=PACKAGES) -> list[str]:
    """Dotted names of ``navgame`` and of the modules of ``packages`` and their subpackages
    (``__main__`` modules, which run a command when imported, left out, and the folder
    ``orchestration/api``, which is installed as ``navgame`` itself)."""
    found = {info.name for package in packages
             for info in pkgutil.walk_packages(package.__path__, package.__name__ + ".")}
    return sorted({"navgame"} | {name for name in found if not name.endswith(".__main__")
                                 and not name.startswith("navgame.orchestration.api")})


@functools.cache
def run_doctests(name: str) -> tuple[doctest.TestResults, str]:
    """Run the examples of module ``name``; returns (failed, attempted) and doctest's report."""
    module = importlib.import_module(name)
    runner = doctest.DocTestRunner(verbose=False)
    report: list[str] = []
    for test in doctest.DocTestFinder().find(module):
        runner.run(test, out=report.append)
    return doctest.TestResults(runner.failures, runner.tries), "".join(report)


@pytest.mark.parametrize("name", modules())
def test_module_examples_hold(name):
    (failed, attempted), report = run_doctests(name)
    assert failed == 0, f"{failed} of {attempted} examples of {name} failed:\n{report}"


def test_examples_are_found():
    assert modules(), "no modules discovered"
    assert sum(run_doctests(name)[0].attempted for name in modules()) > 0
