"""Where the real recordings of ../shared/data are: beside the project root, as CI has them
(a clean clone with ../shared next to it), or STS_SHARED_DATA.

A test needing a folder that is absent skips with the reason, unless STS_REQUIRE_SHARED_DATA
is set (CI sets it: .ci/run), when it fails, so that CI never skips the real-data checks.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("STS_SHARED_DATA") or REPO / ".." / "shared" / "data")


def shared_folder(name: str) -> Path:
    """The folder ``name`` of the shared recordings (skip, or fail in CI, when absent)."""
    folder = SHARED_DATA / name
    if not folder.is_dir():
        reason = f"real recordings not found: {folder} (set STS_SHARED_DATA)"
        if os.environ.get("STS_REQUIRE_SHARED_DATA"):
            pytest.fail(reason + "; STS_REQUIRE_SHARED_DATA is set")
        pytest.skip(reason)
    return folder
