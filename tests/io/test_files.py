"""Atomic writes and checked reads (sts_pipeline.io.files)."""

from __future__ import annotations

import json
import os

import numpy as np
import pandas as pd
import pytest

from sts_pipeline import __version__
from sts_pipeline.errors import InputError
from sts_pipeline.io.files import (
    STAGING_LOG_ENV,
    AtomicGroup,
    atomic_path,
    discard_staged,
    read_json,
    read_parquet,
    sha256_file,
    write_json,
)


def test_atomic_path_keeps_old_file_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("good")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("stage failed")
    assert target.read_text() == "good"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_atomic_group_is_all_or_nothing(tmp_path):
    with pytest.raises(ValueError), AtomicGroup() as group:
        group.path(tmp_path / "a.txt").write_text("a")
        group.path(tmp_path / "b.txt").write_text("b")
        raise ValueError("late failure")
    assert list(tmp_path.iterdir()) == []
    with AtomicGroup() as group:
        group.path(tmp_path / "a.txt").write_text("a")
        group.path(tmp_path / "sub" / "b.txt").write_text("b")
    assert (tmp_path / "a.txt").read_text() == "a"
    assert (tmp_path / "sub" / "b.txt").read_text() == "b"


def test_write_json_adds_provenance_and_rejects_nan(tmp_path):
    src = tmp_path / "input.bin"
    src.write_bytes(b"abc")
    out = tmp_path / "x.json"
    write_json(
        out, {"value_m": np.float64(1.5), "bad": float("nan"), "arr": np.arange(3)}, inputs=[src]
    )
    data = json.loads(out.read_text())  # strict JSON: NaN became null
    assert data["value_m"] == 1.5 and data["bad"] is None and data["arr"] == [0, 1, 2]
    assert data["provenance"]["package_version"] == __version__
    assert data["provenance"]["inputs"][str(src)] == sha256_file(src)
    assert sha256_file(src) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"


def test_checked_reads(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        read_json(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        read_json(bad)
    table = tmp_path / "t.parquet"
    pd.DataFrame({"time_s": [0.0, 0.01], "phi1_rad": [3.1, 3.2]}).to_parquet(table)
    assert list(read_parquet(table, columns=["time_s"]).columns) == ["time_s", "phi1_rad"]
    with pytest.raises(InputError, match="missing column"):
        read_parquet(table, columns=["phi9_rad"])
    garbage = tmp_path / "g.parquet"
    garbage.write_text("garbage")
    with pytest.raises(InputError, match="not a readable parquet"):
        read_parquet(garbage)


def test_text_columns_are_rejected_unless_named(tmp_path):
    table = tmp_path / "sweep.parquet"
    pd.DataFrame({"knee_strength": [0.05, 0.1], "message": ["diverged", ""]}).to_parquet(table)
    with pytest.raises(InputError, match="message not numeric"):
        read_parquet(table)
    got = read_parquet(table, text=["message"])  # a contract's text column (sts whatif)
    assert got["message"].tolist() == ["diverged", ""]


class _Died(BaseException):
    """The writer dies (a SIGKILL between two system calls)."""


def test_discard_staged_removes_what_a_killed_writer_staged(tmp_path, monkeypatch):
    """What the job limits' supervisor does after killing its child (guards.run_limited):
    the staged files of the logged targets go, another writer's staged file stays."""
    log = tmp_path / "staged"
    monkeypatch.setenv(STAGING_LOG_ENV, str(log))
    out = tmp_path / "out"
    group = AtomicGroup()
    group.path(out / "run.parquet").write_text("partial")
    group.path(out / "run.json").write_text("{}")
    other = out / ".other.parquet.abcdefgh.tmp"  # another job's, in the same folder
    other.write_text("theirs")
    assert len(list(out.iterdir())) == 3
    assert discard_staged(log, os.getpid()) is False  # no group of it was finished
    assert sorted(p.name for p in out.iterdir()) == [other.name]


def test_discard_staged_finishes_a_journalled_group(tmp_path, monkeypatch):
    """Killed after its journal, between the renames: the group is finished whole."""
    log = tmp_path / "staged"
    monkeypatch.setenv(STAGING_LOG_ENV, str(log))
    out = tmp_path / "out"
    out.mkdir()
    (out / "run.json").write_text("old")
    real_replace = os.replace

    def replace(src, dst):
        if str(dst).endswith("run.json"):
            raise _Died
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(_Died), AtomicGroup() as group:
        group.path(out / "run.parquet").write_text("new table")
        group.path(out / "run.json").write_text("new summary")
    monkeypatch.setattr(os, "replace", real_replace)
    assert (out / "run.json").read_text() == "old"  # a mix until someone settles
    assert discard_staged(log, os.getpid()) is True
    assert sorted(p.name for p in out.iterdir()) == ["run.json", "run.parquet"]
    assert (out / "run.json").read_text() == "new summary"
