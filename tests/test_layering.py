"""Data flows one way: ``rover_env`` imports nothing from ``agents`` or ``train``, ``agents``
nothing from ``train`` (checked on the source, every import statement, lazy ones included)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
FORBIDDEN = {"rover_env": ("agents", "train"), "agents": ("train",)}


def _imported_top_level_names(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_no_upward_imports(package):
    offenders = {
        str(path.relative_to(REPO)): sorted(_imported_top_level_names(path)
                                            & set(FORBIDDEN[package]))
        for path in sorted((REPO / package).rglob("*.py"))
    }
    assert {k: v for k, v in offenders.items() if v} == {}


def test_the_check_sees_lazy_imports(tmp_path):
    source = tmp_path / "m.py"
    source.write_text("def f():\n    from train.evaluate import main\n    import agents.fixed\n")
    assert _imported_top_level_names(source) == {"train", "agents"}
