"""The layers of DESIGN.md Sec. 1: components import nothing of fmus/orchestrator,
fmus nothing of orchestrator (the master's own rule is in test_orchestrator_imports.py)."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent


def _top_level_imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package,forbidden", [
    ("components", {"fmus", "orchestrator", "pythonfmu", "fmpy", "matplotlib", "xarray"}),
    ("fmus", {"orchestrator"}),
])
def test_layer_imports(package, forbidden):
    files = sorted((ROOT / package).rglob("*.py"))
    assert files
    bad = {str(f.relative_to(ROOT)): sorted(_top_level_imports(f) & forbidden) for f in files}
    assert {k: v for k, v in bad.items() if v} == {}
