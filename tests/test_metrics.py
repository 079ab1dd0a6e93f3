"""Clinical joint angles: hand-built postures whose ankle, knee and hip angles are known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sts_pipeline.metrics import (
    foot_flat_angle,
    joint_angle_errors,
    joint_angles,
    link_errors,
)

L = (0.17, 0.42, 0.40, 0.80)  # foot (toe->ankle), shank, thigh, HAT [m]
H_ANKLE = 0.07  # ankle above the floor with the foot flat [m]


def _link_angle(lower: np.ndarray, upper: np.ndarray) -> float:
    """phi of the segment lower->upper by the DESIGN.md convention: the upper joint sits at
    lower + l (sin phi, -cos phi)."""
    dx, dy = upper - lower
    return math.atan2(dx, -dy) % (2 * math.pi)


def _posture(*, shank_fwd_deg: float, knee_deg: float, hip_deg: float, heel_lift_deg=0.0):
    """Joint positions built from a clinician's description, then their link angles.

    The foot is flat (or rotated about the toe by ``heel_lift_deg``, the heel up); the
    shank leans forward from the vertical by ``shank_fwd_deg``; the thigh turns backward
    from the shank's line by ``knee_deg`` (knee flexion); the trunk (hip -> head) turns
    forward from the thigh's line by ``hip_deg`` (hip flexion). Sitting upright with the
    shank vertical is (0, 90, 90).
    """
    toe = np.zeros(2)
    back = math.asin(H_ANKLE / L[0])  # toe->ankle line above the backward horizontal
    a = back + math.radians(heel_lift_deg)  # heel lift raises the ankle about the toe
    ankle = toe + L[0] * np.array([-math.cos(a), math.sin(a)])
    # the shank's lean is absolute: a lifted heel changes the ankle angle, not the shank
    s = math.radians(shank_fwd_deg)
    shank_dir = np.array([math.sin(s), math.cos(s)])
    knee = ankle + L[1] * shank_dir
    # thigh: the shank's direction rotated backward (counter-clockwise) by the knee flexion
    k = s - math.radians(knee_deg)
    thigh_dir = np.array([math.sin(k), math.cos(k)])
    hip = knee + L[2] * thigh_dir
    # trunk: the thigh's direction rotated forward (clockwise) by the hip flexion
    t = k + math.radians(hip_deg)
    head = hip + L[3] * np.array([math.sin(t), math.cos(t)])
    pts = [toe, ankle, knee, hip, head]
    return np.array([_link_angle(pts[i], pts[i + 1]) for i in range(4)])


@pytest.mark.parametrize(
    ("shank", "knee", "hip", "lift", "ankle"),
    [
        (0.0, 0.0, 0.0, 0.0, 0.0),  # anatomical standing
        (0.0, 90.0, 90.0, 0.0, 0.0),  # sitting upright, shank vertical
        (15.0, 100.0, 110.0, 0.0, 15.0),  # seated, feet drawn back, trunk leaning forward
        (10.0, 40.0, 60.0, 0.0, 10.0),  # mid-rise
        (0.0, -8.0, -10.0, 0.0, 0.0),  # knee hyperextended, hip extended
        (-5.0, 5.0, 5.0, 12.0, -17.0),  # heel lifted 12 deg, shank leaning back 5 deg
    ],
)
def test_joint_angles_of_hand_built_postures(shank, knee, hip, lift, ankle):
    q = _posture(shank_fwd_deg=shank, knee_deg=knee, hip_deg=hip, heel_lift_deg=lift)
    got = np.degrees(joint_angles(q, phi1_flat_rad=foot_flat_angle(L[0], H_ANKLE)))
    np.testing.assert_allclose(got, [ankle, knee, hip], atol=1e-9)


def test_standing_is_all_pi_and_zero():
    q = np.array([foot_flat_angle(L[0], H_ANKLE), math.pi, math.pi, math.pi])
    np.testing.assert_allclose(joint_angles(q, phi1_flat_rad=q[0]), 0.0, atol=1e-12)


def test_foot_flat_angle_puts_the_ankle_behind_and_above_the_toe():
    phi1 = foot_flat_angle(L[0], H_ANKLE)
    ankle = L[0] * np.array([math.sin(phi1), -math.cos(phi1)])
    assert ankle[0] < 0
    assert ankle[1] == pytest.approx(H_ANKLE)


def test_joint_angle_errors_are_relative_not_link_errors():
    """Shank and thigh both 5 deg off in opposite directions: the link errors are 5 deg, the
    knee error 10 deg (the case of the issue: the knee reads twice the link error)."""
    n = 51  # odd: the middle sample is the peak
    q_ref = np.tile(_posture(shank_fwd_deg=10, knee_deg=60, hip_deg=70), (n, 1))
    q = q_ref.copy()
    d = np.radians(5.0) * np.sin(np.linspace(0, math.pi, n))
    q[:, 1] -= d
    q[:, 2] += d
    m = link_errors(q, q_ref)
    assert max(m["angle_err_max_rad"].values()) == pytest.approx(math.radians(5))
    assert m["joint_angle_err_max_rad"]["knee"] == pytest.approx(math.radians(10))
    assert m["joint_angle_err_max_rad"]["ankle"] == pytest.approx(math.radians(5))
    assert m["joint_angle_err_max_rad"]["hip"] == pytest.approx(math.radians(5))
    # knee flexion rises by 10 deg at most: the minimum is the reference's 60 deg
    assert math.degrees(m["joint_angle_min_rad"]["knee"]) == pytest.approx(60.0)
    assert math.degrees(m["joint_angle_max_rad"]["knee"]) == pytest.approx(70.0)


def test_joint_angle_errors_none_without_finite_samples():
    q = np.full((3, 4), np.nan)
    m = joint_angle_errors(q, q)
    assert m["joint_angle_err_max_rad"]["knee"] is None
    assert m["joint_angle_min_rad"]["knee"] is None


def test_reference_peaks_are_taken_on_the_runs_clock():
    """The verdict's reference torques: the largest magnitude per joint of the reference
    samples inside the run's time span, None for a joint without a finite sample."""
    from sts_pipeline.metrics import reference_peaks

    t_ref = np.linspace(0.0, 3.0, 301)
    tau = np.zeros((301, 4))
    tau[:, 1] = -40.0 * np.sin(np.pi * t_ref / 3.0)  # knee: -40 N m at t = 1.5 s
    tau[10, 1] = 500.0  # a seated spike at t = 0.1 s, outside the run
    tau[:, 3] = np.nan  # the triple pendulum has no toe torque
    peaks = reference_peaks(np.array([1.0, 2.0]), (t_ref, tau))
    assert peaks["knee"] == pytest.approx(40.0, rel=1e-12)
    assert peaks["hip"] == 0.0 and peaks["toe"] is None
