"""Architecture contract (docs/architecture.md §2): the layers and the direction of their imports.

Every import of every source file is read with ``ast`` (module level and inside functions, relative
imports resolved), so a rule cannot be dodged by importing late.
"""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: source folder -> the package it is installed as (pyproject.toml's package-dir)
FOLDERS = {"models": "navgame.models", "fmus": "navgame.fmus", "orchestration": "navgame.orchestration",
           "tests": "tests"}
API_FOLDER = ROOT / "orchestration" / "api"           # installed as the top-level package navgame
BARE = {"models", "fmus", "orchestration", "scenarios"}
O = "navgame.orchestration"
#: orchestration subpackage -> the orchestration subpackages it must not import
FORBIDDEN_LAYERS = {
    "cosim": {"scenario", "runs", "studies", "reports", "interop", "cli"},
    "scenario": {"runs", "studies", "reports", "interop", "cli"},
    "interop": {"runs", "studies", "reports", "cli"},
    "runs": {"studies", "cli"},
    "reports": {"runs", "studies", "cli"},
    "studies": {"cli"},
}


def module_name(path: Path) -> str:
    if path.is_relative_to(API_FOLDER):
        parts = ("navgame",) + path.relative_to(API_FOLDER).with_suffix("").parts
    else:
        rel = path.relative_to(ROOT).with_suffix("")
        parts = tuple(FOLDERS[rel.parts[0]].split(".")) + rel.parts[1:]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def imports(path: Path) -> set[str]:
    """Absolute names of everything ``path`` imports (``from a import b`` gives ``a`` and ``a.b``)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    name = module_name(path)
    package = name if is_package(path) else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names)
    return found


def sources(folder: str) -> list[Path]:
    return sorted((ROOT / folder).rglob("*.py"))


def within(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def violations(files, forbidden) -> list[tuple[str, str]]:
    return [(str(p.relative_to(ROOT)), m) for p in files for m in sorted(imports(p))
            if any(within(m, f) for f in forbidden)]


def test_models_are_pure_numerics():
    assert violations(sources("models"), {"pythonfmu", "fmpy", "navgame.fmus", O, "matplotlib",
                                          "pydantic", "dask", "distributed"}) == []


def test_fmus_do_not_import_orchestration():
    assert violations(sources("fmus"), {O, "matplotlib", "dask", "distributed"}) == []


def test_no_bare_package_imports_anywhere():
    offending = [(str(p.relative_to(ROOT)), m) for folder in ("models", "fmus", "orchestration", "tests")
                 for p in sources(folder) for m in imports(p) if m.split(".")[0] in BARE]
    assert offending == []


@pytest.mark.parametrize("layer", sorted(FORBIDDEN_LAYERS))
def test_layers_import_only_downwards(layer):
    files = sources(f"orchestration/{layer}")
    assert files, f"no orchestration/{layer}/"
    assert violations(files, {f"{O}.{other}" for other in FORBIDDEN_LAYERS[layer]}) == []


def _outside(subpackage: str) -> list[Path]:
    return [p for p in sources("orchestration") if not p.is_relative_to(ROOT / "orchestration" / subpackage)]


def test_nothing_imports_the_api_folder_as_an_orchestration_module():
    # orchestration/api is installed as the top-level package navgame; under its folder's name it
    # would be a second copy of that package
    files = sources("models") + sources("fmus") + sources("orchestration") + sources("tests")
    assert violations(files, {f"{O}.api"}) == []


def test_only_reports_import_matplotlib():
    assert violations(_outside("reports") + sources("models") + sources("fmus"), {"matplotlib"}) == []


def test_only_the_cli_imports_argparse():
    assert violations(_outside("cli") + sources("models") + sources("fmus"), {"argparse"}) == []


def test_no_import_cycles():
    graph = {}
    for path in sources("orchestration"):
        if path.is_relative_to(API_FOLDER):
            continue
        name = module_name(path)
        graph[name] = set()
    for path in sources("orchestration"):
        if path.is_relative_to(API_FOLDER):
            continue
        name = module_name(path)
        for imported in imports(path):
            # a module, or a name in a package's namespace: the module that defines it
            target = imported if imported in graph else imported.rpartition(".")[0]
            if target in graph and target != name and not name.startswith(target + "."):
                graph[name].add(target)
    cycles = []
    state = {}

    def visit(node, stack):
        state[node] = "open"
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                cycles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert cycles == []


def test_the_cycle_check_can_fail(tmp_path, monkeypatch):
    # two files that import each other are a cycle for the same graph code
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("from .b import x\n")
    b.write_text("from .a import y\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    monkeypatch.setattr(sys.modules[__name__], "API_FOLDER", tmp_path / "api")
    monkeypatch.setitem(FOLDERS, "orchestration", O)
    (tmp_path / "orchestration").mkdir()
    a.rename(tmp_path / "orchestration" / "a.py")
    b.rename(tmp_path / "orchestration" / "b.py")
    with pytest.raises(AssertionError):
        test_no_import_cycles()


def test_public_modules_declare_all():
    missing = []
    for path in sources("orchestration"):
        if path.name in ("__init__.py", "__main__.py"):
            continue
        tree = ast.parse(path.read_text())
        declared = any(isinstance(n, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in n.targets)
                       for n in tree.body)
        if not declared:
            missing.append(str(path.relative_to(ROOT)))
    assert missing == []


def test_the_public_api_is_loaded_lazily():
    # its module level imports only the standard library; everything else on first use
    tree = ast.parse((API_FOLDER / "__init__.py").read_text())
    top = {alias.name.split(".")[0] for node in tree.body if isinstance(node, ast.Import) for alias in node.names}
    top |= {node.module.split(".")[0] for node in tree.body if isinstance(node, ast.ImportFrom) and node.module}
    assert top <= {"__future__", "importlib", "pathlib"}


#: What the numerics must not drag in (matplotlib is not listed: python-control imports it itself)
HEAVY = {"fmpy", "dask", "distributed", "pydantic", "pythonfmu", "tqdm", "libcosimpy"}


def _loaded_after(code: str) -> list[str]:
    probe = ("import sys\n" + code + "\nprint(sorted({m.split('.')[0] for m in sys.modules} & "
             f"{HEAVY!r}))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return eval(out.stdout.strip().splitlines()[-1])


def test_import_navgame_and_a_strategy_set_load_no_heavy_library():
    assert _loaded_after("import navgame\nnavgame.strategy_set('E')") == []


def test_what_an_fmu_imports_of_navgame_models_loads_no_orchestration_library():
    names = sorted(p.stem for p in sources("models") if p.stem != "__init__")
    assert _loaded_after("\n".join(f"import navgame.models.{n}" for n in names)) == []


def test_the_public_api_names_resolve():
    import navgame
    for name in navgame.__all__:
        assert getattr(navgame, name) is not None, name
    with pytest.raises(AttributeError):
        navgame.no_such_name
