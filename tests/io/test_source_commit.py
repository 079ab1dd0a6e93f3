"""The commit a results tree records (io.files.source_commit, in report/complete.json)."""

import subprocess
from pathlib import Path

import pytest

import sts_pipeline
from sts_pipeline.io.files import source_commit

ROOT = Path(sts_pipeline.__file__).resolve().parents[1]


def test_the_checkout_commit_is_recorded():
    if not (ROOT / ".git").exists():
        pytest.skip(f"{ROOT} is not a git checkout (an installed package records None)")
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                          capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
    assert source_commit() == head + ("-dirty" if dirty else "")
