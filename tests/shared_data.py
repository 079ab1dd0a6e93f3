"""Where the real recordings of ../shared/data are (see its README): ``STS_SHARED_DATA`` when
set (a git worktree sits one level deeper than the project root), else ``../shared/data``
beside the project root, as CI has them (a clean clone with ../shared next to it).

A test needing a folder or file that is absent skips with the reason, unless
STS_REQUIRE_SHARED_DATA is set (CI sets it: .ci/run), when it fails, so that CI never skips the
real-data checks.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ENV = "STS_SHARED_DATA"
REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get(ENV) or REPO / ".." / "shared" / "data")


def shared_data() -> Path:
    """The folder of the public recordings (which may not exist)."""
    return SHARED_DATA


def _absent(reason: str) -> None:
    if os.environ.get("STS_REQUIRE_SHARED_DATA"):
        pytest.fail(reason + "; STS_REQUIRE_SHARED_DATA is set")
    pytest.skip(reason)


def shared_folder(name: str) -> Path:
    """The folder ``name`` of the shared recordings (skip, or fail in CI, when absent)."""
    folder = SHARED_DATA / name
    if not folder.is_dir():
        _absent(f"real recordings not found: {folder} (set {ENV})")
    return folder


def require(*relative: str) -> list[Path]:
    """The given files under :func:`shared_data`, or skip (fail in CI) naming what is absent."""
    paths = [SHARED_DATA / r for r in relative]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        _absent(f"public recordings absent: {', '.join(missing)} (set {ENV} in a worktree)")
    return paths
