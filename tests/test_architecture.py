"""The arrows of DESIGN.md: ``workers`` and ``results`` never import ``orchestrator``,
and never each other, counting imports inside functions and under TYPE_CHECKING."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FORBIDDEN = {"workers": {"orchestrator", "results"}, "results": {"orchestrator", "workers"}}


def imported_packages(path: Path) -> set[tuple[int, str]]:
    """``(line, top-level package)`` of every import in a file, wherever it stands."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            out |= {(node.lineno, alias.name.split(".")[0]) for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add((node.lineno, node.module.split(".")[0]))
    return out


def violations(package: str) -> list[str]:
    found = []
    for path in sorted((ROOT / package).rglob("*.py")):
        for line, imported in sorted(imported_packages(path)):
            if imported in FORBIDDEN[package]:
                found.append(f"{path.relative_to(ROOT)}:{line} imports {imported}")
    return found


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_arrows_only_point_down(package: str) -> None:
    assert violations(package) == []


def test_the_check_sees_a_lazy_import(tmp_path: Path) -> None:
    bad = tmp_path / "m.py"
    bad.write_text("def f():\n    from orchestrator.store.sqlite import Store\n    import results.stats\n")
    assert imported_packages(bad) == {(2, "orchestrator"), (3, "results")}
