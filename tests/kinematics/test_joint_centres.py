"""Tests of the joint centres: Plug-in Gait points, marker offsets, Harrington, head point."""

from __future__ import annotations

import numpy as np
import pytest
from sagittal_factory import _run, make_trial

from sts_pipeline.kinematics.joint_centres import (
    MarkerError,
    harrington_hjc,
    joint_centres,
    pelvis_frame,
)


def test_missing_markers_named():
    m, f, meta, _ = make_trial(drop=("LKJC", "LKNE"))
    with pytest.raises(MarkerError, match="L knee"):
        _run(m, f, meta)


def test_knee_from_lateral_marker(trial):
    m = make_trial(drop=("LKJC", "RKJC"))[0]
    jc = joint_centres(m, subject_data={"LKneeWidth": 0.010, "RKneeWidth": 0.010})
    # KNE sits 0.012 m lateral of the joint centre: width/2 + radius = 0.005 + 0.007
    ref = joint_centres(trial[0])
    assert np.allclose(jc.left["knee"], ref.left["knee"], atol=1e-12)
    assert np.allclose(jc.right["knee"], ref.right["knee"], atol=1e-12)


def test_harrington_regression():
    n = 3
    lasi = np.tile([0.0, 0.0, -0.12], (n, 1))
    rasi = np.tile([0.0, 0.0, 0.12], (n, 1))
    psi = np.tile([-0.15, 0.0, 0.0], (n, 1))
    fr = pelvis_frame(lasi=lasi, rasi=rasi, lpsi=psi + [0, 0, -0.04], rpsi=psi + [0, 0, 0.04])
    hjc = harrington_hjc(fr, side="R")
    pw, pd_ = 0.24, 0.15
    assert np.allclose(
        hjc, [-0.24 * pd_ - 0.0099, -0.30 * pw - 0.0109, 0.33 * pw + 0.0073], atol=1e-12
    )
    # rigid motion of the markers moves the hip with them
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    off = np.array([1.0, 2.0, 3.0])
    fr2 = pelvis_frame(
        lasi=lasi @ R.T + off,
        rasi=rasi @ R.T + off,
        lpsi=(psi + [0, 0, -0.04]) @ R.T + off,
        rpsi=(psi + [0, 0, 0.04]) @ R.T + off,
    )
    assert np.allclose(harrington_hjc(fr2, side="R"), hjc @ R.T + off, atol=1e-12)
    assert harrington_hjc(fr, side="L")[0, 2] == pytest.approx(-hjc[0, 2])


def test_head_substitute_without_hedo():
    m, f, meta, truth = make_trial(hedo=False)
    res = _run(m, f, meta)
    assert any("no HEDO" in w for w in res.events["warnings"])
    # C7 lies on the hip->head line: phi4 is unchanged
    assert np.allclose(res.table["phi4_rad"], truth["phi"][:, 3], atol=1e-9)
