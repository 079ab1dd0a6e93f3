"""Where the public recordings are (../shared/data, see its README): ``STS_SHARED_DATA`` when
set (a git worktree sits one level deeper than the project root), else ``../shared/data``
relative to the project root. Tests that need them skip with a clear reason where absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ENV = "STS_SHARED_DATA"


def shared_data() -> Path:
    """The folder of the public recordings (which may not exist)."""
    env = os.environ.get(ENV)
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[1] / ".." / "shared" / "data"


def require(*relative: str) -> list[Path]:
    """The given files under :func:`shared_data`, or skip the test naming what is absent."""
    paths = [shared_data() / r for r in relative]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        pytest.skip(f"public recordings absent: {', '.join(missing)} (set {ENV} to the "
                    "folder of ../shared/data in a worktree)")  # fmt: skip
    return paths
