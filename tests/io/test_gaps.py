"""Gap detection and cubic filling (sts_pipeline.io.gaps)."""

from __future__ import annotations

import numpy as np
import pytest

from sts_pipeline.errors import InputError
from sts_pipeline.io.gaps import check_required, fill_gaps, missing_mask

RATE = 100.0


def cubic_track(n: int = 200) -> np.ndarray:
    """One marker on a cubic polynomial in time: a not-a-knot cubic spline reproduces it exactly."""
    t = np.arange(n) / RATE
    x = 0.1 + 0.3 * t - 0.2 * t**2 + 0.05 * t**3
    y = -0.4 + 0.1 * t**3
    z = 0.9 - 0.05 * t + 0.02 * t**2
    return np.stack([x, y, z], axis=1)[:, None, :]


def test_missing_mask_nan_and_all_zero_only():
    p = np.ones((4, 1, 3))
    p[1, 0, 2] = np.nan  # any NaN coordinate
    p[2, 0, :] = 0.0  # Vicon's occluded marker
    p[3, 0, :2] = 0.0  # two zeros are a real position
    assert missing_mask(p)[:, 0].tolist() == [False, True, True, False]


def test_short_gap_filled_exactly_for_cubic_motion():
    truth = cubic_track()
    pts = truth.copy()
    pts[50:58, 0, :] = np.nan  # 8 frames = 0.08 s
    pts[120:123, 0, :] = 0.0  # 3 zero frames
    rep = fill_gaps(pts, labels=["M"], rate_hz=RATE, max_gap_s=0.1)
    assert rep.filled == {"M": 11}
    assert rep.unfilled == {}
    np.testing.assert_allclose(rep.points_m, truth, atol=1e-12)


def test_gap_limit_is_inclusive_in_frames():
    truth = cubic_track()
    at_limit = truth.copy()
    at_limit[60:70, 0, :] = np.nan  # 10 frames = 0.10 s: filled
    assert fill_gaps(at_limit, labels=["M"], rate_hz=RATE, max_gap_s=0.1).filled == {"M": 10}
    over = truth.copy()
    over[60:71, 0, :] = np.nan  # 11 frames: kept
    rep = fill_gaps(over, labels=["M"], rate_hz=RATE, max_gap_s=0.1)
    assert rep.filled == {}
    assert rep.unfilled == {"M": [[0.60, 0.70]]}
    assert rep.long_gaps == {"M": [[0.60, 0.70]]}
    assert np.isnan(rep.points_m[60:71]).all()
    np.testing.assert_array_equal(rep.points_m[:60], truth[:60])


def test_long_gap_kept_while_short_gap_of_same_marker_filled():
    truth = cubic_track()
    pts = truth.copy()
    pts[20:25, 0, :] = np.nan
    pts[100:140, 0, :] = 0.0
    rep = fill_gaps(pts, labels=["M"], rate_hz=RATE, max_gap_s=0.1)
    assert rep.filled == {"M": 5}
    assert rep.unfilled == {"M": [[1.0, 1.39]]}
    np.testing.assert_allclose(rep.points_m[20:25], truth[20:25], atol=1e-12)
    assert np.isnan(rep.points_m[100:140]).all()  # zeros became NaN, not kept as 0


def test_leading_and_trailing_gaps_stay_nan():
    pts = cubic_track()
    pts[:3, 0, :] = np.nan
    pts[-2:, 0, :] = np.nan
    rep = fill_gaps(pts, labels=["M"], rate_hz=RATE, max_gap_s=0.1)
    assert rep.filled == {}
    assert rep.unfilled == {"M": [[0.0, 0.02], [1.98, 1.99]]}
    assert rep.long_gaps == {}  # short: not an error for a required marker
    assert np.isnan(rep.points_m[:3]).all() and np.isnan(rep.points_m[-2:]).all()


def test_other_markers_untouched():
    a, b = cubic_track(), cubic_track() + 1.0
    pts = np.concatenate([a, b], axis=1)
    pts[30:80, 0, :] = np.nan
    rep = fill_gaps(pts, labels=["A", "B"], rate_hz=RATE, max_gap_s=0.1)
    np.testing.assert_array_equal(rep.points_m[:, 1], b[:, 0])
    assert "B" not in rep.unfilled and "B" not in rep.filled


def test_required_marker_long_gap_names_marker_and_span():
    pts = cubic_track()
    pts[100:150, 0, :] = np.nan
    rep = fill_gaps(pts, labels=["LHJC"], rate_hz=RATE, max_gap_s=0.1)
    with pytest.raises(InputError, match=r"LHJC .* from t = 1\.000 s to 1\.490 s"):
        check_required(rep, labels=["LHJC"], required=["LHJC"], source="f.c3d", max_gap_s=0.1)
    check_required(rep, labels=["LHJC"], required=[], source="f.c3d", max_gap_s=0.1)
    with pytest.raises(InputError, match="required marker RKJC is not in the file"):
        check_required(rep, labels=["LHJC"], required=["RKJC"], source="f.c3d", max_gap_s=0.1)
