"""Lab-frame detection from markers and plates (sts_pipeline.io.labframe)."""

from __future__ import annotations

import numpy as np
import pytest
from c3d_factory import OPENSIM_AXES, VICON_AXES, body_to_lab, standing_points

from sts_pipeline.errors import InputError
from sts_pipeline.io.labframe import detect_lab_frame, side_pairs

# (forward, left, up) in lab coordinates: the lab frame is never assumed
FRAMES = {
    "vicon_z_up_facing_-y": VICON_AXES,
    "opensim_y_up_facing_+x": OPENSIM_AXES,
    "z_up_facing_+x": ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    "x_down_is_up_facing_+z": ((0, 0, 1), (0, 1, 0), (-1, 0, 0)),
    "y_down_is_up_facing_-z": ((0, 0, -1), (1, 0, 0), (0, -1, 0)),
}


@pytest.mark.parametrize("name", list(FRAMES))
def test_axes_detected_in_any_lab_convention(name):
    axes = FRAMES[name]
    labels, pts = standing_points(50, lab_axes=axes)
    lab = detect_lab_frame(labels=labels, points=pts)
    r = body_to_lab(axes)
    np.testing.assert_array_equal(lab.vertical_axis, r[:, 2])
    np.testing.assert_array_equal(lab.forward_axis, r[:, 0])
    np.testing.assert_allclose(lab.lateral_axis, -r[:, 1])  # forward x up = the subject's right
    assert "snapped" in lab.method


def test_labels_of_vicon_frame():
    labels, pts = standing_points(20, lab_axes=VICON_AXES)
    lab = detect_lab_frame(labels=labels, points=pts)
    assert (lab.vertical_label, lab.forward_label) == ("+z", "-y")


def test_rotated_subject_forward_not_snapped():
    yaw = np.radians(30.0)
    fwd = (np.cos(yaw), np.sin(yaw), 0.0)
    left = (-np.sin(yaw), np.cos(yaw), 0.0)
    labels, pts = standing_points(20, lab_axes=(fwd, left, (0, 0, 1)))
    lab = detect_lab_frame(labels=labels, points=pts)
    np.testing.assert_allclose(lab.forward_axis, fwd, atol=1e-9)
    assert lab.forward_label == "+x~30deg"


def test_mirrored_lr_labels_sign_fixed_by_toe_heel():
    labels, pts = standing_points(20, lab_axes=VICON_AXES)
    swapped = [
        ("R" + n[1:]) if n[0] == "L" else ("L" + n[1:]) if n[0] == "R" else n for n in labels
    ]
    lab = detect_lab_frame(labels=swapped, points=pts)
    np.testing.assert_array_equal(lab.forward_axis, [0, -1, 0])
    assert "flipped" in lab.method


def test_forward_from_cues_only_and_from_pairs_only():
    labels, pts = standing_points(20, lab_axes=OPENSIM_AXES)
    keep = [i for i, n in enumerate(labels) if n in ("LTOE", "LHEE", "HEDO", "C7")]
    lab = detect_lab_frame(labels=[labels[i] for i in keep], points=pts[:, keep])
    np.testing.assert_array_equal(lab.forward_axis, [1, 0, 0])
    assert "no L/R marker pairs" in lab.method
    keep = [i for i, n in enumerate(labels) if n in ("LANK", "RANK", "LFHD", "RFHD")]
    lab = detect_lab_frame(labels=[labels[i] for i in keep], points=pts[:, keep])
    np.testing.assert_array_equal(lab.forward_axis, [1, 0, 0])
    assert "sign from the L/R labels only" in lab.method


def test_unresolvable_forward_is_input_error():
    labels, pts = standing_points(20)
    keep = [i for i, n in enumerate(labels) if n in ("LANK", "HEDO", "C7")]
    with pytest.raises(InputError, match="cannot determine the forward direction"):
        detect_lab_frame(labels=[labels[i] for i in keep], points=pts[:, keep], source="x.c3d")


def test_vertical_from_plates_without_marker_names():
    labels, pts = standing_points(20, lab_axes=OPENSIM_AXES)
    # no upper-body names, only one foot's toe and heel (for the forward direction)
    anon = [n if n in ("LTOE", "LHEE") else f"p{i}" for i, n in enumerate(labels)]
    with pytest.raises(InputError, match="cannot determine the vertical axis"):
        detect_lab_frame(labels=anon, points=pts)
    lab = detect_lab_frame(
        labels=anon,
        points=pts,
        plate_normals=[np.array([0.0, -1.0, 0.0])],  # sign of a normal is arbitrary
        plate_origins=[np.zeros(3)],
        plate_forces=[np.tile([0.0, -700.0, 0.0], (30, 1))],
    )
    np.testing.assert_array_equal(lab.vertical_axis, [0, 1, 0])
    assert "plate normals" in lab.method


def test_plate_forces_contradicting_markers_is_input_error():
    labels, pts = standing_points(20, lab_axes=VICON_AXES)
    with pytest.raises(InputError, match="plate forces act along y"):
        detect_lab_frame(labels=labels, points=pts, plate_forces=[np.tile([0, 600.0, 0], (10, 1))])
    ok = detect_lab_frame(
        labels=labels, points=pts, plate_forces=[np.tile([0, 0, -600.0], (10, 1))]
    )
    assert "cross-check" in ok.method


def test_side_pairs_recognises_vicon_and_opencap_names():
    names = ["LASI", "RASI", "r_knee", "L_knee", "r.ASIS", "L.ASIS", "RawCentreFP1", "RBAK",
             "LeftFemurCOM", "RightFemurCOM"]  # fmt: skip
    got = {k for _, _, k in side_pairs(names)}
    assert got == {"asi", "knee", "asis", "femurcom"}


def test_seated_with_feet_far_forward_and_no_head():
    """Foot->pelvis vector 52 deg from the vertical: flat feet still give the vertical."""
    body = {  # (forward, left, up) [m]
        "LTOE": (0.75, 0.1, 0.03), "RTOE": (0.75, -0.1, 0.03),
        "LHEE": (0.55, 0.1, 0.04), "RHEE": (0.55, -0.1, 0.04),
        "LANK": (0.60, 0.12, 0.08), "RANK": (0.60, -0.12, 0.08),
        "LHJC": (0.05, 0.09, 0.45), "RHJC": (0.05, -0.09, 0.45),
        "LASI": (0.12, 0.12, 0.55), "RASI": (0.12, -0.12, 0.55),
        "LPSI": (-0.08, 0.05, 0.58), "RPSI": (-0.08, -0.05, 0.58),
        "r_shank_antsup": (0.58, -0.1, 0.35),  # a shank marker, not a foot marker
    }  # fmt: skip
    r = body_to_lab(OPENSIM_AXES)
    labels = list(body)
    pts = np.tile(np.array([body[n] for n in labels]) @ r.T, (5, 1, 1))
    lab = detect_lab_frame(labels=labels, points=pts)
    np.testing.assert_array_equal(lab.vertical_axis, r[:, 2])
    np.testing.assert_array_equal(lab.forward_axis, r[:, 0])
    assert "52 deg off" in lab.method and "foot markers (6)" in lab.method
