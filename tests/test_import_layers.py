"""No import cycle in sts_pipeline, between modules or between packages, counting the imports
inside functions too: a deferred import is there for start-up time (a heavy dependency
loaded only when needed), never to dodge a cycle that a module-level import would make.

The imports are read from the source (AST), not by importing: ``if TYPE_CHECKING`` blocks
are annotations only and are left out.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "sts_pipeline"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")}


def _targets(node: ast.Import | ast.ImportFrom) -> list[str]:
    """The sts_pipeline modules an import statement loads (``from pkg import mod``: mod)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name in MODULES]
    if node.level or not node.module or node.module not in MODULES:
        return []
    return [
        f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in MODULES else node.module
        for a in node.names
    ]


def _is_type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def imports(source: str) -> list[tuple[str, int, bool]]:
    """(module, line, deferred) of every sts_pipeline import of a module's source."""
    found = []

    def visit(node: ast.AST, deferred: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if _is_type_checking(child):
                continue
            inner = deferred or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            if isinstance(child, ast.Import | ast.ImportFrom):
                found.extend((t, child.lineno, inner) for t in _targets(child))
            visit(child, inner)

    visit(ast.parse(source), False)
    return found


def graph(*, deferred: bool) -> dict[str, set[str]]:
    """module -> the sts_pipeline modules it imports (with or without function-level ones)."""
    edges = {m: set() for m in MODULES}
    for m, path in MODULES.items():
        for target, _, inner in imports(path.read_text()):
            if target != m and (deferred or not inner):
                edges[m].add(target)
    return edges


def package_of(module: str) -> str:
    """``sts_pipeline.io.files`` -> ``io``; a top-level module is its own package."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def packages(edges: dict[str, set[str]]) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for m, targets in edges.items():
        out.setdefault(package_of(m), set()).update(
            package_of(t) for t in targets if package_of(t) != package_of(m)
        )
    return out


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            strong(v)
    return found


def test_the_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_reader_sees_deferred_and_skips_type_checking_imports():
    source = (
        "from typing import TYPE_CHECKING\n"
        "from sts_pipeline import signal\n"
        "if TYPE_CHECKING:\n    from sts_pipeline.model.fourlink import FourLinkModel\n"
        "def f():\n    from sts_pipeline.io.files import read_json\n"
    )
    assert imports(source) == [
        ("sts_pipeline.signal", 2, False),
        ("sts_pipeline.io.files", 6, True),
    ]


@pytest.mark.parametrize("deferred", [False, True], ids=["module-level", "with-deferred"])
def test_no_module_import_cycle(deferred):
    assert cycles(graph(deferred=deferred)) == []


def test_no_package_import_cycle():
    """io, model, kinematics, dynamics, control... form layers: no package imports one that
    imports it back, even through a function-level import."""
    assert cycles(packages(graph(deferred=True))) == []


def test_no_deferred_import_would_close_a_cycle():
    """Each function-level import of a sts_pipeline module, moved to module level, leaves the
    module graph acyclic (named one by one, so a failure says which import dodges what)."""
    edges = graph(deferred=False)
    dodging = [
        f"{MODULES[m].relative_to(PACKAGE.parent)}:{line} imports {target}"
        for m, path in MODULES.items()
        for target, line, inner in imports(path.read_text())
        if inner and target != m and reaches(edges, target, m)
    ]
    assert dodging == []


def test_no_deferred_import_of_a_sibling_package_would_close_a_package_cycle():
    """Each function-level import of another package (``predict`` importing ``control``),
    moved to module level, leaves the package graph acyclic: a deferred import may put off
    a heavy dependency (numba, cvxpy, clarabel, opensim), never hide that two packages
    need each other."""
    edges = packages(graph(deferred=False))
    dodging = [
        f"{MODULES[m].relative_to(PACKAGE.parent)}:{line} imports {target}"
        for m, path in MODULES.items()
        for target, line, inner in imports(path.read_text())
        if inner
        and package_of(target) != package_of(m)
        and reaches(edges, package_of(target), package_of(m))
    ]
    assert dodging == []


def test_the_dodge_finder_names_a_deferred_import_that_closes_a_cycle():
    """io -> model at module level; model -> io inside a function closes io -> model -> io."""
    edges = {"io": {"model"}, "model": set(), "signal": set()}
    assert reaches(edges, "io", "model") and not reaches(edges, "model", "io")
    assert reaches(edges, "model", "model") and not reaches(edges, "signal", "io")


def reaches(edges: dict[str, set[str]], a: str, b: str) -> bool:
    """Whether ``b`` is reachable from ``a`` (or is ``a``) along ``edges``."""
    seen, todo = set(), [a]
    while todo:
        v = todo.pop()
        if v == b:
            return True
        if v not in seen:
            seen.add(v)
            todo.extend(edges.get(v, ()))
    return False
