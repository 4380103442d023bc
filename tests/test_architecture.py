"""The arrows of DESIGN.md: ``workers`` and ``results`` never import ``orchestrator``,
and never each other, and no two of their modules import each other in a cycle; every
check counts imports inside functions and under TYPE_CHECKING."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FORBIDDEN = {"workers": {"orchestrator", "results"}, "results": {"orchestrator", "workers"}}
ACYCLIC = ("workers", "results")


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


# --- cycles -------------------------------------------------------------------------------


def modules(root: Path, packages: tuple[str, ...]) -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package ``__init__``) of every module under ``packages``."""
    out = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            is_package = parts[-1] == "__init__"
            out[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return out


def import_graph(root: Path, packages: tuple[str, ...]) -> dict[str, dict[str, int]]:
    """Module -> {module it imports: line of the first such import}, over ``packages`` only.

    As import-linter's graph: ``from a.b import c`` points at ``a.b.c`` when that is a
    module, else at ``a.b``; a package's ``__init__`` is a module like the others.
    """
    known = modules(root, packages)
    graph: dict[str, dict[str, int]] = {}
    for name, (path, is_package) in known.items():
        edges: dict[str, int] = {}
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    here = name.split(".") if is_package else name.split(".")[:-1]
                    here = here[: len(here) - (node.level - 1)]
                    base = ".".join([*here, base] if base else here)
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
            else:
                continue
            for target in targets:
                if target in known and target != name:
                    edges.setdefault(target, node.lineno)
        graph[name] = edges
    return graph


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, successors = work[-1]
            for succ in successors:
                if succ not in index:
                    index[succ] = low[succ] = len(index)
                    stack.append(succ)
                    on_stack.add(succ)
                    work.append((succ, iter(sorted(graph[succ]))))
                    break
                if succ in on_stack:
                    low[node] = min(low[node], index[succ])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
    return found


def describe(graph: dict[str, dict[str, int]], component: list[str]) -> list[str]:
    """The imports that close ``component``: ``module:line -> module``."""
    members = set(component)
    return [f"{m}:{line} -> {t}" for m in component for t, line in sorted(graph[m].items()) if t in members]


def test_no_import_cycles_in_workers_and_results() -> None:
    graph = import_graph(ROOT, ACYCLIC)
    assert [describe(graph, c) for c in cycles(graph)] == []


def test_the_cycle_check_sees_lazy_and_type_checking_imports(tmp_path: Path) -> None:
    pkg = tmp_path / "workers"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from workers.sub import b\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("def f():\n    from .c import g\n")
    (pkg / "sub" / "c.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import workers.a\n"
    )
    (pkg / "d.py").write_text("import workers.a\n")  # imports into the cycle, not part of it
    graph = import_graph(tmp_path, ("workers",))
    assert graph["workers.sub.b"] == {"workers.sub.c": 2}
    assert cycles(graph) == [["workers.a", "workers.sub.b", "workers.sub.c"]]
    assert describe(graph, cycles(graph)[0]) == [
        "workers.a:1 -> workers.sub.b", "workers.sub.b:2 -> workers.sub.c", "workers.sub.c:3 -> workers.a",
    ]
    (pkg / "sub" / "c.py").write_text("import numpy\n")
    assert cycles(import_graph(tmp_path, ("workers",))) == []


def test_no_import_cycle_between_modules_of_orchestrator() -> None:
    graph = import_graph(ROOT, ("orchestrator",))
    assert "orchestrator.campaign.spec" in graph  # the walk found the package
    found = cycles(graph)
    assert found == [], [describe(graph, c) for c in found]
