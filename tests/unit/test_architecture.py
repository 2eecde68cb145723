"""Architecture contract (DESIGN.md §2): models/ is pure numerics; no bare top-level imports."""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FORBIDDEN_IN_MODELS = {"pythonfmu", "fmpy", "navgame.fmus", "navgame.orchestration", "matplotlib"}
BARE = {"models", "fmus", "orchestration", "scenarios"}


def _imports(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module


def test_models_import_no_fmi_or_orchestration():
    offending = [(p.name, m) for p in (ROOT / "models").glob("*.py") for m in _imports(p)
                 if any(m == f or m.startswith(f + ".") for f in FORBIDDEN_IN_MODELS)]
    assert offending == []


def test_no_bare_package_imports_anywhere():
    offending = []
    for folder in ("models", "fmus", "orchestration", "tests"):
        for path in (ROOT / folder).rglob("*.py"):
            offending += [(str(path.relative_to(ROOT)), m) for m in _imports(path)
                          if m.split(".")[0] in BARE]
    assert offending == []


def test_fmus_do_not_import_orchestration():
    offending = [(p.name, m) for p in (ROOT / "fmus").glob("*.py") for m in _imports(p)
                 if m.startswith("navgame.orchestration")]
    assert offending == []
