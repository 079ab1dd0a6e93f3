"""Every package of sts_pipeline says what it offers: ``__all__`` in its ``__init__``, each
entry a submodule of the package or a name its ``__init__`` defines or imports (read from
the source: importing would load the heavy modules the lazy packages keep out)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "sts_pipeline"
PACKAGES = sorted(p.parent for p in PACKAGE.glob("*/__init__.py"))


def public_face(init: Path) -> tuple[list[str] | None, set[str]]:
    """(``__all__`` or None, the names the module's top level binds)."""
    tree = ast.parse(init.read_text())
    face, bound = None, set()
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            face = list(ast.literal_eval(node.value))
        elif isinstance(node, ast.ImportFrom | ast.Import):
            bound |= {(a.asname or a.name).split(".")[0] for a in node.names}
        elif isinstance(node, ast.FunctionDef | ast.ClassDef):
            bound.add(node.name)
        elif isinstance(node, ast.Assign):
            bound |= {t.id for t in node.targets if isinstance(t, ast.Name)}
    return face, bound


@pytest.mark.parametrize("package", PACKAGES, ids=lambda p: p.name)
def test_package_declares_its_public_face(package):
    face, bound = public_face(package / "__init__.py")
    assert face, f"sts_pipeline.{package.name} has no __all__"
    assert len(face) == len(set(face)), "a name listed twice"
    modules = {p.stem for p in package.glob("*.py")}
    modules |= {p.parent.name for p in package.glob("*/__init__.py")}
    unknown = [n for n in face if n not in modules and n not in bound]
    assert unknown == [], f"sts_pipeline.{package.name}.__all__ names nothing: {unknown}"


def test_the_reader_sees_a_missing_name(tmp_path):
    init = tmp_path / "__init__.py"
    init.write_text('from x import a\n__all__ = ["a", "b"]\n')
    face, bound = public_face(init)
    assert face == ["a", "b"] and bound == {"a"}
