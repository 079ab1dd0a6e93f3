"""The knee-strength sweep on the page: rows and the curve (Agg backend)."""

from __future__ import annotations

import math

import pandas as pd

from sts_pipeline.report.whatif import _row, sweep_curve


def _sweep() -> pd.DataFrame:
    nan = math.nan
    return pd.DataFrame({
        "knee_strength": [0.05, 0.15, 0.5],
        "knee_limit_Nm_per_side": [8.0, 24.0, 80.0],
        "success": [False, True, True],
        "stands": [False, True, True],
        "head_lag_max_m": [nan, 0.0049, 0.0002],
        "peak_knee_torque_Nm_per_side": [nan, 24.0, 31.7],
        "n_bound_active": [nan, 612.0, 0.0],
        "n_level1": [nan, 417.0, 0.0],
        "wall_time_s": [3.0, 2.0, 1.0],
    })  # fmt: skip


def test_rows_say_what_happened_at_each_strength():
    rows = [_row(r) for _, r in _sweep().iterrows()]
    assert [r[2] for r in rows] == ["diverged", "stands", "stands"]
    assert rows[0][3] == "–" and rows[0][5] == "–"  # a diverged run has no lag, no counts
    assert rows[1][3] == "4.9" and rows[1][5] == "612"


def test_sweep_curve_is_drawn(tmp_path):
    out = tmp_path / "whatif.png"
    sweep_curve(_sweep(), out)
    assert out.stat().st_size > 10_000
