"""The model core imports no module that imports it back (issue 13), lazy imports included."""

from __future__ import annotations

import ast
from pathlib import Path

import sts_pipeline.model

PACKAGE = "sts_pipeline.model"


def import_graph() -> dict[str, set[str]]:
    """module -> the modules of ``sts_pipeline.model`` (and the package itself) it imports
    anywhere in its source: at the top, inside functions, under TYPE_CHECKING."""
    root = Path(sts_pipeline.model.__file__).parent
    modules = {f"{PACKAGE}.{p.stem}": p for p in root.glob("*.py") if p.stem != "__init__"}
    modules[PACKAGE] = root / "__init__.py"  # ``from sts_pipeline.model import X`` runs it
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            deps |= {t for t in targets if t in modules and t != name}
        graph[name] = deps
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as a list of modules, or None."""
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                return stack[stack.index(dep) :] + [dep]
            if dep not in state and (cycle := visit(dep)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_model_modules_import_no_cycle():
    graph = import_graph()
    assert f"{PACKAGE}.fourlink" in graph and f"{PACKAGE}.contact_geometry" in graph
    assert find_cycle(graph) is None, " -> ".join(find_cycle(graph))


def test_find_cycle_sees_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None
