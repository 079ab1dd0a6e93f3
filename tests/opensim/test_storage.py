"""The .mot/.sto writer: round trip, header, and refusal of non-finite values."""

from __future__ import annotations

import numpy as np
import pytest

from sts_pipeline.opensim.storage import read_table, write_table


def test_round_trip(tmp_path):
    t = np.linspace(0, 1, 11)
    cols = {"toe": np.sin(t) * 180, "hip": np.cos(t)}
    write_table(tmp_path / "a.mot", t, cols, name="a", in_degrees=True)
    df, header = read_table(tmp_path / "a.mot")
    assert list(df.columns) == ["time", "toe", "hip"]
    assert header["inDegrees"] == "yes" and header["nRows"] == "11" and header["nColumns"] == "3"
    np.testing.assert_allclose(df["toe"], cols["toe"], rtol=1e-11)


def test_nan_refused_unless_allowed(tmp_path):
    t = np.arange(3.0)
    cols = {"x_moment": np.array([1.0, np.nan, 2.0])}
    with pytest.raises(ValueError, match="x_moment"):
        write_table(tmp_path / "b.sto", t, cols, name="b", in_degrees=False)
    write_table(tmp_path / "b.sto", t, cols, name="b", in_degrees=False, allow_nan=True)
    df, _ = read_table(tmp_path / "b.sto")
    assert np.isnan(df["x_moment"][1]) and df["x_moment"][2] == 2.0


def test_not_a_storage_file(tmp_path):
    (tmp_path / "c.sto").write_text("time\tx\n0\t1\n")
    with pytest.raises(ValueError, match="endheader"):
        read_table(tmp_path / "c.sto")
