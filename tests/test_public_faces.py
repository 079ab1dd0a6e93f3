"""Every package of sts_pipeline says what it offers: ``__all__`` in its ``__init__``, each
entry a submodule of the package or a name its ``__init__`` defines or imports: read from
the source, and checked once more by a star import of each package (in its own test, so a
face naming nothing fails both)."""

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


def unknown_names(package: Path) -> list[str]:
    """The entries of the package's ``__all__`` that are neither a submodule (a ``.py`` file
    or a subpackage) nor a name its ``__init__`` binds."""
    face, bound = public_face(package / "__init__.py")
    modules = {p.stem for p in package.glob("*.py")}
    modules |= {p.parent.name for p in package.glob("*/__init__.py")}
    return [n for n in face or () if n not in modules and n not in bound]


@pytest.mark.parametrize("package", PACKAGES, ids=lambda p: p.name)
def test_package_declares_its_public_face(package):
    face, _ = public_face(package / "__init__.py")
    assert face, f"sts_pipeline.{package.name} has no __all__"
    assert len(face) == len(set(face)), "a name listed twice"
    unknown = unknown_names(package)
    assert unknown == [], f"sts_pipeline.{package.name}.__all__ names nothing: {unknown}"


@pytest.mark.parametrize("package", PACKAGES, ids=lambda p: p.name)
def test_every_name_of_the_face_imports(package):
    """The same at run time: ``from sts_pipeline.<package> import *`` imports each submodule
    ``__all__`` lists and fails on a name the package does not have."""
    exec(f"from sts_pipeline.{package.name} import *", {})  # noqa: S102


def test_a_face_naming_nothing_fails(tmp_path):
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "sub" / "__init__.py").write_text("")
    (package / "mod.py").write_text("")
    (package / "__init__.py").write_text(
        'from .mod import x\nY = 1\n__all__ = ["mod", "sub", "x", "Y", "gone"]\n'
    )
    assert unknown_names(package) == ["gone"]


def test_the_reader_sees_a_missing_name(tmp_path):
    init = tmp_path / "__init__.py"
    init.write_text('from x import a\n__all__ = ["a", "b"]\n')
    face, bound = public_face(init)
    assert face == ["a", "b"] and bound == {"a"}
