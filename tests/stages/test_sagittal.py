"""Tests of the ``sts sagittal`` edge: both files written, bad input exits 2 with no output."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import pandas as pd
import pytest
from sagittal_factory import make_trial

from sts_pipeline import cli


@pytest.fixture(scope="module")
def trial():
    return make_trial()


def _write_ingest(folder: Path, markers, forces, meta):
    folder.mkdir(parents=True)
    markers.to_parquet(folder / "markers.parquet", index=False)
    forces.to_parquet(folder / "forces.parquet", index=False)
    (folder / "meta.json").write_text(json.dumps(meta))


def test_cli_writes_both_files(tmp_path, trial, capsys):
    _write_ingest(tmp_path / "ing", *trial[:3])
    out = tmp_path / "sag" / "t1.parquet"
    argv = ["sagittal", "--ingest-dir", str(tmp_path / "ing"), "--out", str(out)]
    rc = cli.main([*argv, "--chair-plate", "1", "--feet-plate", "2"])
    assert rc == 0
    ev = json.loads((tmp_path / "sag" / "t1.events.json").read_text())
    assert "provenance" in ev and ev["seat_off_method"] == "chair_force"
    tab = pd.read_parquet(out)
    assert list(tab.columns[:3]) == ["time_s", "toe_x_m", "toe_y_m"]


def test_cli_without_plate_options_uses_no_plate_and_says_so(tmp_path, trial, caplog):
    """The plate roles are the lab's: without --chair-plate/--feet-plate no plate is used
    (config subjects.*.chair_plate / feet_plate default none), and the log says so."""
    _write_ingest(tmp_path / "ing", *trial[:3])
    out = tmp_path / "sag" / "t1.parquet"
    with caplog.at_level(logging.WARNING):
        assert cli.main(["sagittal", "--ingest-dir", str(tmp_path / "ing"), "--out", str(out)]) == 0
    ev = json.loads((tmp_path / "sag" / "t1.events.json").read_text())
    assert ev["seat_off_method"] == "kinematic"
    assert any("force plate(s) recorded, none used" in r.getMessage() for r in caplog.records)


@pytest.mark.parametrize(
    ("drop", "extra", "expect"),
    [
        (("LAJC", "LANK"), [], "L ankle"),
        ((), ["--forward-axis", "+y"], "cannot be resolved"),
        ((), ["--chair-plate", "2", "--feet-plate", "1"], "no usable chair"),
        ((), ["--foot-length-m", "0.05"], "exceeds the foot length"),
    ],
)
def test_cli_error_exit_2_no_output(tmp_path, capsys, drop, extra, expect):
    m, f, meta, _ = make_trial(drop=drop)
    _write_ingest(tmp_path / "ing", m, f, meta)
    out = tmp_path / "sag" / "t1.parquet"
    argv = ["sagittal", "--ingest-dir", str(tmp_path / "ing"), "--out", str(out),
            "--chair-plate", "1", "--feet-plate", "2", *extra]  # fmt: skip
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expect in err[0]
    assert not (tmp_path / "sag").exists() or not any((tmp_path / "sag").iterdir())


def test_cli_no_rise_exit_2(tmp_path, capsys):
    m, f, meta, _ = make_trial(duration=1.2)  # still seated: the hip never rises
    _write_ingest(tmp_path / "ing", m, f, meta)
    out = tmp_path / "sag" / "t1.parquet"
    argv = ["sagittal", "--ingest-dir", str(tmp_path / "ing"), "--out", str(out)]
    assert cli.main(argv + ["--chair-plate", "none"]) == 2
    assert "no rise found" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize(
    ("value", "expect"),
    [
        ("2", 2),
        ("none", None),
        ("1,2", (1, 2)),
        (" 3 , 4 ", (3, 4)),
        ("1,none", "'none' cannot be part of a plate list"),
        ("2,2", "plate listed twice"),
        ("1,0", "plate index must be >= 1"),
    ],
)
def test_plate_list_option(value, expect):
    import argparse

    from sts_pipeline.stages.options import plate_list

    if isinstance(expect, str) and not expect.isdigit():
        with pytest.raises(argparse.ArgumentTypeError, match=expect):
            plate_list(value)
    else:
        assert plate_list(value) == expect


def test_feet_plate_list_on_the_command_line(tmp_path, trial, capsys):
    _write_ingest(tmp_path / "ing", *trial[:3])
    out = tmp_path / "sag" / "t1.parquet"
    argv = ["sagittal", "--ingest-dir", str(tmp_path / "ing"), "--out", str(out)]
    with pytest.raises(SystemExit) as exc:  # argparse rejects the value: usage, exit 2
        cli.main([*argv, "--feet-plate", "2,2"])
    assert exc.value.code == 2 and not out.exists()
    assert "argument --feet-plate: plate listed twice in '2,2'" in capsys.readouterr().err
    assert cli.main([*argv, "--feet-plate", "2,1", "--chair-plate", "none"]) == 0
    ev = json.loads(out.with_name("t1.events.json").read_text())
    assert ev["feet_plate"] == [2, 1] and ev["chair_plate"] is None


def _static_pose(markers: pd.DataFrame) -> pd.DataFrame:
    """A static trial's pose as ingest writes it: one row, the markers' median positions."""
    return markers.drop(columns="time_s").median().to_frame().T


def test_a_static_trial_without_a_map_goes_through_the_shipped_map_that_fits(tmp_path, trial):
    m, f, meta, _ = trial
    _write_ingest(tmp_path / "ing", m, f, meta)
    _static_pose(m).to_parquet(tmp_path / "ing" / "static.parquet", index=False)
    out = tmp_path / "sag" / "t1.parquet"
    assert cli.main(["sagittal", "--ingest-dir", str(tmp_path / "ing"), "--out", str(out)]) == 0
    ev = json.loads((tmp_path / "sag" / "t1.events.json").read_text())
    used = [w for w in ev["warnings"] if "without --marker-set" in w]
    assert len(used) == 1 and "'plug-in-gait'" in used[0], ev["warnings"]
    assert not any("unused" in w for w in ev["warnings"])


def test_a_static_trial_no_map_fits_is_an_error_naming_what_is_missing(tmp_path, capsys):
    m, f, meta, _ = make_trial(drop=("LAJC", "LANK"))
    _write_ingest(tmp_path / "ing", m, f, meta)
    _static_pose(m).to_parquet(tmp_path / "ing" / "static.parquet", index=False)
    out = tmp_path / "sag" / "t1.parquet"
    assert cli.main(["sagittal", "--ingest-dir", str(tmp_path / "ing"), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no shipped map computes every role" in err[0]
    assert "plug-in-gait" in err[0] and "LANK" in err[0], err[0]
    assert not out.exists()
