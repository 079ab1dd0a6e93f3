"""Body, seated and path inverse kinematics; scaling invariance of a prediction."""

from __future__ import annotations

import math

import numpy as np
import pytest
from predict_factory import COHORT, read_rise, write_cohort
from scipy.optimize import brentq

from sts_pipeline.model.leg import leg_forward_kinematics
from sts_pipeline.predict.body import (
    MIN_KNEE_FLEXION_RAD,
    SOFT_KNEE_RAD,
    BodyRatios,
    build_body,
    path_inverse_kinematics,
    seat_off_posture,
    seated_posture,
)
from sts_pipeline.predict.prediction import (
    Scenario,
    Subject,
    predicted_reference,
    prediction_settings,
    simulate_prediction,
)
from sts_pipeline.predict.template import build_template

RATIOS = BodyRatios(length_per_height=(0.107, 0.234, 0.237, 0.487), b_per_thigh=(0.84, 0.107))


def test_build_body_lengths_and_added_mass():
    m = build_body(height_m=1.8, mass_kg=70.0, ratios=RATIOS)
    np.testing.assert_allclose(m.l, np.array(RATIOS.length_per_height) * 1.8)
    assert m.total_mass_kg == pytest.approx(70.0 * (2 * 0.0145 + 2 * 0.0465 + 2 * 0.1 + 0.678))
    heavy = build_body(height_m=1.8, mass_kg=70.0, ratios=RATIOS, added_mass_kg=10.0)
    assert heavy.total_mass_kg - m.total_mass_kg == pytest.approx(10.0)
    assert heavy.m[3] - m.m[3] == pytest.approx(10.0)
    assert build_body(height_m=1.8, mass_kg=70, ratios=RATIOS,
                      lengths_m=(0.2, 0.4, 0.42, 0.8)).l[2] == 0.42  # fmt: skip
    with pytest.raises(ValueError):
        build_body(height_m=1.8, mass_kg=70.0, ratios=RATIOS, added_mass_kg=-1.0)


def test_path_inverse_kinematics_round_trip_and_reach_limit():
    m = build_body(height_m=1.7, mass_kg=65.0, ratios=RATIOS)
    rng = np.random.default_rng(1)
    q = np.column_stack([np.full(50, 4.3), rng.uniform(2.9, 3.2, 50), rng.uniform(3.3, 4.7, 50),
                         rng.uniform(2.9, 3.6, 50)])  # fmt: skip
    q[:, 2] = np.maximum(q[:, 2], q[:, 1] + SOFT_KNEE_RAD + 0.01)  # knee forward, bent
    q_back, short = path_inverse_kinematics(m, m.head_pose(q), q[:, 0])
    np.testing.assert_allclose(q_back, q, atol=1e-9)
    assert np.all(short == 0)
    # a head out of reach: the knee stays bent by more than MIN_KNEE_FLEXION_RAD, smoothly
    straight = np.array([[4.3, math.pi, math.pi, math.pi]])
    for lift in (0.0, 0.01, 0.05):  # the straight leg, and beyond
        head = m.head_pose(straight) + np.array([0.0, lift, 0.0])
        q_s, short = path_inverse_kinematics(m, head, straight[:, 0])
        knee = q_s[0, 2] - q_s[0, 1]
        assert MIN_KNEE_FLEXION_RAD < knee < SOFT_KNEE_RAD
        hip_target = head[0, 1] - m.l[3] - (-m.l[0] * math.cos(4.3))
        hip = m.joint_positions(q_s[0])[3]
        ankle = m.joint_positions(q_s[0])[1]
        assert short[0] == pytest.approx(hip_target - (hip[1] - ankle[1]), abs=1e-9)
    # knee angle continuous and monotone through the soft limit
    lifts = np.linspace(-0.01, 0.01, 201)
    heads = m.head_pose(straight) + np.outer(lifts, [0.0, 1.0, 0.0])
    knees = np.diff(path_inverse_kinematics(m, heads, np.full(201, 4.3))[0][:, 1:3], axis=1)[:, 0]
    assert np.all(np.diff(knees) < 0) and np.abs(np.diff(knees)).max() < math.radians(0.5)


def test_seated_posture_puts_the_hip_on_the_chair():
    m = build_body(height_m=1.7, mass_kg=65.0, ratios=RATIOS)
    for chair in (0.38, 0.45, 0.52):
        q = seated_posture(m, chair_height_m=chair, hip_above_seat_m=0.1, phi1_rad=4.3,
                           phi2_rad=3.0, phi4_rad=3.2)  # fmt: skip
        hip = m.joint_positions(q)[3]
        knee = m.joint_positions(q)[2]
        assert hip[1] == pytest.approx(chair + 0.1)
        assert hip[0] < knee[0]  # the thigh points forward from the hip
        X, Y = leg_forward_kinematics(q[1], q[2], m.l[1], m.l[2])
        assert math.hypot(X, Y) < m.l[1] + m.l[2]


def test_seat_off_posture_keeps_the_thighs_on_the_seat_and_the_com_over_the_feet():
    """The seat-off posture: foot and shank as the template's, the hip its offset above the
    seat, and the centre of mass where the template posture has it (checked against a
    numerical root of com_x(phi4), not the closed form); a lower chair leans the trunk
    further forward."""
    m = build_body(height_m=1.7, mass_kg=65.0, ratios=RATIOS)
    q_t = np.array([4.71, 3.35, 4.45, 2.70])  # a seat-off posture: trunk 25 deg forward
    target = m.com(q_t)[0]
    phi4 = {}
    for chair in (0.40, 0.45, 0.50):
        q, miss = seat_off_posture(m, chair_height_m=chair, hip_above_seat_m=0.17,
                                   q_template=q_t)  # fmt: skip
        assert q[:2] == pytest.approx(q_t[:2])
        assert m.joint_positions(q)[3][1] == pytest.approx(chair + 0.17)
        root = brentq(lambda a, q=q: m.com(np.r_[q[:3], a])[0] - target, math.pi / 2, math.pi)
        assert q[3] == pytest.approx(root, abs=1e-9) and miss == pytest.approx(0, abs=1e-12)
        phi4[chair] = q[3]
    assert phi4[0.40] < phi4[0.45] < phi4[0.50]  # phi4 < pi: forward; smaller = further
    # a centre of mass no trunk lean reaches (the template's hip above its knee, the trunk
    # horizontal; the chair's hip far behind the knee): the trunk horizontal, the miss reported
    q, miss = seat_off_posture(m, chair_height_m=0.40, hip_above_seat_m=0.05,
                               q_template=np.array([4.71, 3.35, 3.25, math.pi / 2]))  # fmt: skip
    assert q[3] == pytest.approx(math.pi / 2) and miss > 0.05


@pytest.mark.parametrize("fit", ["seat_off", "start"])
def test_the_seat_off_posture_fits_the_chair(tmp_path, fit):
    """Chair fit "seat_off": at seat-off the predicted hip is its offset above the seat and
    the centre of mass where the template's seat-off posture has it, at every chair; "start"
    (the seated offset blended away over the rise) has neither: the comparison can fail.
    (Which way the trunk leans and what that does to the torques depends on the cohort's
    geometry; the measured cohort's figures: docs/predict.md, "Chair fit".)"""
    pairs = write_cohort(tmp_path)
    tpl = build_template([read_rise(tmp_path, s, t) for s, t in pairs], scaling="height",
                         chair_fit=fit)  # fmt: skip
    subject = Subject(height_m=1.70, mass_kg=65.0, chair_height_m=0.45)
    above = 1.70 * tpl.seated["hip_above_seat_at_seat_off_mean"]
    hip_off, com = {}, {}
    for chair in (0.40, 0.50):
        ref = predicted_reference(tpl, subject, Scenario(chair_height_m=chair), lowpass_hz=0)
        so = int(round(ref.events_s[1] * 100))
        hip_off[chair] = ref.model.joint_positions(ref.q[so])[3][1] - (chair + above)
        com[chair] = ref.model.com(ref.q[so])[0]
        if fit == "seat_off":
            assert ref.q_seat_off is not None
            np.testing.assert_allclose(ref.q[so], ref.q_seat_off, atol=1e-9)
        else:
            assert ref.q_seat_off is None
    if fit == "seat_off":
        assert max(abs(v) for v in hip_off.values()) < 1e-9
        assert com[0.40] == pytest.approx(com[0.50], abs=1e-9)
    else:
        assert abs(hip_off[0.40] - hip_off[0.50]) > 0.02
        assert abs(com[0.40] - com[0.50]) > 0.005


@pytest.mark.parametrize("k", [0.9, 1.15])
def test_a_subject_scaled_by_k_gets_a_head_path_scaled_by_k(tmp_path, k):
    """Height, chair and (for the same body shape) every length scaled by k: the predicted and
    the simulated head paths scale by k (height scaling), the timing is unchanged."""
    pairs = write_cohort(tmp_path)
    tpl = build_template([read_rise(tmp_path, s, t) for s, t in pairs], scaling="height")
    p = COHORT[0]
    base = Subject(height_m=p.height_m, mass_kg=p.mass_kg, chair_height_m=p.chair_height_m)
    big = Subject(height_m=k * p.height_m, mass_kg=p.mass_kg * k**3,
                  chair_height_m=k * p.chair_height_m)  # fmt: skip
    ra, rb = predicted_reference(tpl, base), predicted_reference(tpl, big)
    assert rb.events_s == pytest.approx(ra.events_s)
    np.testing.assert_allclose(rb.model.head_pose(rb.q)[:, :2], k * ra.model.head_pose(ra.q)[:, :2],
                               atol=1e-9)  # fmt: skip
    sa = simulate_prediction(ra, prediction_settings(ra, approach="triple", posture="none"))
    sb = simulate_prediction(rb, prediction_settings(rb, approach="triple", posture="none"))
    assert sb.trajectory.success and sa.trajectory.success
    np.testing.assert_allclose(sb.head[:, :2], k * sa.head[:, :2], atol=1e-4 * k)
    # the comparison can fail: a 5 cm higher chair lifts the seated head by more than 3 cm
    rc = predicted_reference(tpl, base, Scenario(chair_height_m=p.chair_height_m + 0.05))
    assert np.abs(rc.model.head_pose(rc.q)[:50, 1] - ra.model.head_pose(ra.q)[:50, 1]).min() > 0.03


def _mean_angles(tpl, ref):
    """The template's mean link angles on the reference's clock, the foot held as it is."""
    from sts_pipeline.predict.template import curve

    start, so, st = ref.events_s
    q = np.column_stack([curve(tpl.mean[f"phi{i}"], start_s=start, seat_off_s=so,
                               standing_s=st).evaluate(ref.t)[0] for i in range(1, 5)])  # fmt: skip
    q[:, 0] = ref.q[:, 0]
    return q


@pytest.mark.parametrize("head_path", ["mean_angles", "mean_angles_joint"])
def test_the_mean_angles_head_path_gives_the_mean_angles_on_another_body(tmp_path, head_path):
    """Head path ``mean_angles`` (``_joint``): the head pose of the template's mean angles
    through the person's own body, so the path inverse kinematics gives the mean angles back
    wherever the chair fit's offsets are blended away (after standing), on a body whose
    proportions are not the template's (thigh 15 % longer, trunk 15 % shorter); the
    template's head path on that body does not (> 2 deg: the comparison can fail). With
    ``mean_angles_joint`` the offsets are the angles' own: the reference passes through the
    seated and the seat-off postures that fit the chair."""
    pairs = write_cohort(tmp_path)
    rises = [read_rise(tmp_path, s, t) for s, t in pairs]
    h = 1.70
    lengths = np.array(build_template(rises, scaling="leg").body.length_per_height) * h
    lengths = lengths * np.array([1.0, 1.0, 1.15, 0.85])
    subject = Subject(height_m=h, mass_kg=65.0, chair_height_m=0.45, lengths_m=tuple(lengths))
    err = {}
    for hp in ("template", head_path):
        tpl = build_template(rises, scaling="leg", head_path=hp)
        ref = predicted_reference(tpl, subject, lowpass_hz=0)
        after = ref.t >= ref.events_s[2]
        err[hp] = np.degrees(np.abs(ref.q - _mean_angles(tpl, ref))[after, 1:]).max()
    assert err[head_path] < 0.05  # measured 0.015: the soft reach limit near the straight knee
    assert err["template"] > 2.0
    if head_path == "mean_angles_joint":
        k0, kso = (int(round(e * 100)) for e in ref.events_s[:2])
        np.testing.assert_allclose(ref.q[k0], ref.q_seated, atol=1e-9)
        np.testing.assert_allclose(ref.q[kso], ref.q_seat_off, atol=1e-9)
