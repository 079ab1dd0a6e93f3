"""Every real-data test finds the public recordings through ``tests/shared_data.py``
(``STS_SHARED_DATA``, else ``../shared/data`` beside the project root; a clear skip, or a
failure in CI), never by a path of its own: a test that builds ``.. / "shared" / "data"``
itself skips in a git worktree and ignores ``STS_SHARED_DATA``."""

from __future__ import annotations

import ast
from pathlib import Path

TESTS = Path(__file__).resolve().parent


def _own_paths(source: str) -> list[int]:
    """Lines of the string constants (docstrings aside) naming the shared folder."""
    tree = ast.parse(source)
    docs = {
        id(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
    }
    return [
        node.lineno
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and id(node) not in docs
        and (node.value == "shared" or "shared/data" in node.value)
    ]


def test_the_search_finds_a_path_of_its_own():
    assert _own_paths('D = ROOT / ".." / "shared" / "data"\n') == [1]
    assert _own_paths('D = Path("../shared/data/opencap-s4")\n') == [1]
    assert not _own_paths('"""Reads ../shared/data."""\nD = shared_folder("opencap-s4")\n')


def test_real_data_tests_go_through_the_helper():
    found = {
        f"{path.relative_to(TESTS)}:{line}"
        for path in sorted(TESTS.rglob("*.py"))
        if path.name not in ("shared_data.py", Path(__file__).name)
        for line in _own_paths(path.read_text(encoding="utf-8"))
    }
    assert not found, f"use shared_data.shared_folder/require instead: {sorted(found)}"
