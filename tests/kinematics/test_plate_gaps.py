"""Missing force samples stay missing (issue 32, class 1): a plate without data at a sample
is never summed as a measured 0 N, and a marker frame's mean ignores missing samples."""

from __future__ import annotations

import numpy as np
import pandas as pd

from sts_pipeline.kinematics.plates import plate_sagittal
from sts_pipeline.kinematics.sagittal import SagittalFrame

RATE_A, RATE_M = 1000.0, 100.0
FRAME = SagittalFrame(
    forward=np.array([1.0, 0.0, 0.0]),
    vertical=np.array([0.0, 0.0, 1.0]),
    x0_m=0.0,
    floor_m=0.0,
    floor_method="test",
)


def forces(t: np.ndarray, loads: dict[int, float]) -> pd.DataFrame:
    cols = {"time_s": t}
    for p, fz in loads.items():
        cols |= {f"fp{p}_Fx_N": np.full(t.size, 10.0), f"fp{p}_Fy_N": np.zeros(t.size),
                 f"fp{p}_Fz_N": np.full(t.size, fz), f"fp{p}_COPx_m": np.full(t.size, 0.05 * p),
                 f"fp{p}_COPy_m": np.zeros(t.size), f"fp{p}_COPz_m": np.zeros(t.size)}  # fmt: skip
    return pd.DataFrame(cols)


def test_a_second_without_one_plate_is_missing_not_zero():
    t_a = np.arange(0.0, 3.0, 1.0 / RATE_A)
    t_m = np.arange(0.0, 3.0, 1.0 / RATE_M)
    df = forces(t_a, {1: 300.0, 2: 250.0})
    gap = (t_a >= 1.0) & (t_a < 2.0)
    for c in ("Fx_N", "Fy_N", "Fz_N", "COPx_m", "COPy_m", "COPz_m"):
        df.loc[gap, f"fp2_{c}"] = np.nan
    ps = plate_sagittal(df, plate=[1, 2], frame=FRAME, plate_meta=None, t_m=t_m, rate_m=RATE_M)
    inside = (t_m > 1.0 + 0.5 / RATE_M) & (t_m < 2.0 - 0.5 / RATE_M)
    outside = (t_m < 1.0 - 0.5 / RATE_M) | (t_m > 2.0 + 0.5 / RATE_M)
    assert np.isnan(ps.fy[inside]).all() and np.isnan(ps.fx[inside]).all()
    assert np.isnan(ps.cop_x[inside]).all()
    np.testing.assert_allclose(ps.fy[outside], 550.0)
    np.testing.assert_allclose(ps.fx[outside], 20.0)
    # the two plates' COP where both have data: the moment-weighted point on the floor
    np.testing.assert_allclose(ps.cop_x[outside], (0.05 * 300 + 0.10 * 250) / 550.0)


def test_a_file_ending_early_leaves_the_last_frames_missing_and_the_edge_frame_right():
    """A force file shorter than the markers (NaN padding) is no 0 N at its end: frames with
    no sample are NaN, the frame the file ends inside is the mean of its real samples."""
    t_a = np.arange(0.0, 3.0, 1.0 / RATE_A)
    t_m = np.arange(0.0, 3.0, 1.0 / RATE_M)
    df = forces(t_a, {1: 473.0})
    df.loc[t_a > 2.5, ["fp1_Fx_N", "fp1_Fy_N", "fp1_Fz_N"]] = np.nan
    ps = plate_sagittal(df, plate=1, frame=FRAME, plate_meta=None, t_m=t_m, rate_m=RATE_M)
    assert np.isnan(ps.fy[t_m > 2.5 + 0.5 / RATE_M + 1e-9]).all()
    edge = np.argmin(np.abs(t_m - 2.5))
    np.testing.assert_allclose(ps.fy[edge], 473.0)
    np.testing.assert_allclose(ps.fy[t_m < 2.49], 473.0)


def test_missing_spans_are_warned_with_their_times():
    t = np.arange(0.0, 1.0, 0.01)
    fy = np.full(t.size, 500.0)
    fy[20:30] = np.nan
    fy[-5:] = np.nan
    from sts_pipeline.kinematics.plates import missing_force_warnings

    w = missing_force_warnings("feet", [1, 2], t, fy)
    assert w == [
        "feet plate(s) 1, 2: no force data from 0.200 to 0.290 s (10 frame(s)): left missing, "
        "not read as 0 N",
        "feet plate(s) 1, 2: no force data from 0.950 to 0.990 s (5 frame(s)): left missing, "
        "not read as 0 N",
    ]
    assert missing_force_warnings("chair", 1, t, np.full(t.size, 1.0)) == []
