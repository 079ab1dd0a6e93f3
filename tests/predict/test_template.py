"""Rise template: Bezier fit constraints, duration model, JSON and one-rise round trips."""

from __future__ import annotations

import json

import numpy as np
import pytest
from predict_factory import COHORT, Person, read_rise, write_cohort, write_person

from sts_pipeline.baseline.bezier import bernstein
from sts_pipeline.metrics import joint_angles
from sts_pipeline.predict.prediction import Subject, predicted_reference
from sts_pipeline.predict.template import (
    SETTLE_S,
    Template,
    build_template,
    curve,
    fit_phases,
)


def test_fit_phases_recovers_a_constrained_curve_and_keeps_its_joins():
    rng = np.random.default_rng(3)
    n, d = 5, (0.8, 1.1)
    u = np.linspace(0, 1, 60)
    ctrl = rng.normal(size=(3, n + 1))
    values = np.stack([bernstein(n, u) @ c for c in ctrl])
    fit = fit_phases(values, n, d)
    # junctions shared, rest at both ends, C1 in time at seat-off and standing
    assert fit[0, -1] == pytest.approx(fit[1, 0])
    assert fit[1, -1] == pytest.approx(fit[2, 0])
    assert fit[0, 1] == pytest.approx(fit[0, 0])
    assert fit[2, -1] == pytest.approx(fit[2, -2])
    assert (fit[0, -1] - fit[0, -2]) / d[0] == pytest.approx((fit[1, 1] - fit[1, 0]) / d[1])
    assert (fit[1, -1] - fit[1, -2]) / d[1] == pytest.approx((fit[2, 1] - fit[2, 0]) / SETTLE_S)
    # a curve that satisfies the constraints is recovered exactly
    again = fit_phases(np.stack([bernstein(n, u) @ c for c in fit]), n, d)
    np.testing.assert_allclose(again, fit, atol=1e-10)
    c = curve(fit, start_s=1.0, seat_off_s=1.8, standing_s=2.9)
    v, dv, _ = c.evaluate(np.array([1.0, 1.8 - 1e-9, 1.8 + 1e-9, 2.9 + SETTLE_S]))
    assert dv[1] == pytest.approx(dv[2], rel=1e-6, abs=1e-9)
    assert dv[0] == pytest.approx(0.0, abs=1e-9) and dv[3] == pytest.approx(0.0, abs=1e-9)


def test_template_json_round_trip(tmp_path):
    pairs = write_cohort(tmp_path)
    tpl = build_template([read_rise(tmp_path, s, t) for s, t in pairs], scaling="height")
    again = Template.from_json_dict(json.loads(json.dumps(tpl.to_json_dict())))
    for v in tpl.mean:
        np.testing.assert_array_equal(again.mean[v], tpl.mean[v])
        np.testing.assert_array_equal(again.std[v], tpl.std[v])
    assert again.durations == tpl.durations and again.body == tpl.body
    assert len(again.sources) == 3 and np.all(tpl.std["head_y"] > 0)
    assert again.chair_fit == tpl.chair_fit == "seat_off" and again.seated == tpl.seated
    # a template written before the chair-fit option predicts as it did then
    old = tpl.to_json_dict()
    del old["chair_fit"]
    assert Template.from_json_dict(old).chair_fit == "start"
    with pytest.raises(ValueError, match="chair_fit must be one of"):
        Template.from_json_dict({**old, "chair_fit": "knee"})
    # the head path: recorded, a template written before the option predicts as it did then
    assert again.head_path == tpl.head_path == "template"
    joint = build_template([read_rise(tmp_path, s, t) for s, t in pairs], scaling="height",
                           head_path="mean_angles_joint")  # fmt: skip
    assert Template.from_json_dict(joint.to_json_dict()).head_path == "mean_angles_joint"
    del old["head_path"]
    assert Template.from_json_dict(old).head_path == "template"
    with pytest.raises(ValueError, match="head_path must be one of"):
        Template.from_json_dict({**old, "head_path": "knee"})
    with pytest.raises(ValueError, match="not a rise template"):
        Template.from_json_dict({"kind": "other"})


def test_duration_model_recovers_a_linear_law(tmp_path):
    """Durations linear in chair height / leg length: the model's slope is recovered."""
    leg = lambda p: 0.7488 * p.height_m / 1.59  # l2 + l3 of the factory's body  # noqa: E731
    people = [Person(f"p{k}", h, 60.0, c, 0.0) for k, (h, c) in
              enumerate([(1.59, 0.40), (1.70, 0.50), (1.80, 0.44), (1.65, 0.52)])]  # fmt: skip
    people = [Person(p.name, p.height_m, p.mass_kg, p.chair_height_m,
                     3.0 - 2.0 * p.chair_height_m / leg(p)) for p in people]  # fmt: skip
    for p in people:
        write_person(tmp_path, p)
    rises = [read_rise(tmp_path, p.name) for p in people]
    for method in ("linear", "subject_linear", "theil_sen"):
        m = build_template(rises, durations=method).durations
        assert m.fitted_slope and m.method == method
        # seat-off at 40 % of the duration: d1 = 0.4 (3 - 2 f), d2 = 0.6 (3 - 2 f)
        assert m.slope_s == pytest.approx((-0.8, -1.2), rel=1e-6)
        assert m.intercept_s == pytest.approx((1.2, 1.8), rel=1e-6)
    # the default: the median over subjects, no slope
    m = build_template(rises).durations
    assert m.method == "median" and not m.fitted_slope and m.slope_s == (0.0, 0.0)
    d = np.array([r.durations_s for r in rises])
    assert m.intercept_s == pytest.approx(tuple(np.median(d, axis=0)), rel=1e-9)
    with pytest.raises(ValueError, match="durations must be one of"):
        build_template(rises, durations="mean")


def test_duration_models_and_one_slow_subject(tmp_path):
    """One slow subject at the edge of the chair/leg range tilts the least-squares line for
    everyone; the median and Theil-Sen are not pulled (they ignore it or bound its weight)."""
    hc = [(1.59, 0.42), (1.70, 0.46), (1.80, 0.47), (1.65, 0.47), (1.75, 0.45)]
    people = [Person(f"p{k}", h, 60.0, c, 2.0) for k, (h, c) in enumerate(hc)]
    people.append(Person("slow", 1.62, 60.0, 0.40, 3.6))  # lowest chair/leg, slowest
    for p in people:
        write_person(tmp_path, p)
    rises = [read_rise(tmp_path, p.name) for p in people]
    fast = [r for r in rises if r.subject != "slow"]
    f = [r.chair_height_m / r.leg_length_m for r in fast]
    total = {m: np.array([sum(build_template(rises, durations=m).durations.predict(
        chair_height_m=r.chair_height_m, leg_length_m=r.leg_length_m)) for r in fast])
        for m in ("median", "theil_sen", "linear")}  # fmt: skip
    assert np.ptp(f) > 0.02
    assert np.max(np.abs(total["median"] - 2.0)) < 1e-6
    assert np.max(np.abs(total["theil_sen"] - 2.0)) < 0.05
    assert np.max(np.abs(total["linear"] - 2.0)) > 0.2


def test_one_rise_template_reproduces_it(tmp_path):
    """Round trip: a cohort of one trial, predicted for its own subject, reproduces the rise."""
    p = COHORT[1]
    write_person(tmp_path, p)
    rise = read_rise(tmp_path, p.name)
    tpl = build_template([rise], scaling="height")
    ref = predicted_reference(tpl, Subject(height_m=p.height_m, mass_kg=p.mass_kg,
                                           chair_height_m=p.chair_height_m))  # fmt: skip
    start, so, st = ref.events_s
    assert (so - start, st - so) == pytest.approx(rise.durations_s, abs=1e-9)
    tt = np.linspace(0.0, st - start, 100)
    q_p = np.column_stack([np.interp(tt + start, ref.t, ref.q[:, i]) for i in range(4)])
    q_m = np.column_stack([np.interp(tt + rise.start_s, rise.t, rise.q[:, i]) for i in range(4)])
    err = np.degrees(joint_angles(q_p) - joint_angles(q_m))
    assert np.sqrt(np.mean(err**2, axis=0)).max() < 0.2  # deg (a 5 cm higher chair: 8.6 deg)
    assert np.abs(err).max() < 0.5
    np.testing.assert_allclose(ref.q_seated, rise.at(rise.start_s), atol=np.radians(0.3))
    # the head path too
    h_p = ref.model.head_pose(q_p)[:, :2]
    h_m = rise.model.head_pose(q_m)[:, :2]
    assert np.abs(h_p - h_m).max() < 0.005


def test_scaling_selection_prefers_a_scaling_where_bodies_scale(tmp_path):
    """Three bodies of one shape (every length, the chair and the seated height scale with
    height; same durations): scaling the head path by height or leg length predicts the
    held-out subject exactly, no scaling does not."""
    from sts_pipeline.predict.validation import select_scaling

    people = [Person(f"p{k}", h, 60.0, 0.45 * h / 1.7, 1.6) for k, h in enumerate((1.5, 1.7, 1.9))]
    for p in people:
        write_person(tmp_path, p)
    sel = select_scaling([read_rise(tmp_path, p.name) for p in people])
    e = sel["median_head_path_rms_m"]
    assert sel["chosen"] in ("height", "leg")
    assert e["height"] < 1e-3 and e["leg"] < 1e-3
    assert e["none"] > 0.02


def test_the_template_builds_bodies_with_the_cohorts_body(tmp_path):
    """A cohort modelled with the de Leva body (sts model --body de_leva --sex male) gets
    predicted bodies built the same way, not the thesis's; a template written before ``body``
    (only ``hat_convention``) still loads; a mixed cohort (the thesis subject's Table 3.1
    beside de Leva subjects, as in the demo) predicts with the default de Leva body."""
    from dataclasses import replace

    from sts_pipeline.model.bodies import de_leva_segments

    pairs = write_cohort(tmp_path)
    rises = [read_rise(tmp_path, s, t) for s, t in pairs]
    dl = [replace(r, body="de_leva", sex="male") for r in rises]
    tpl = build_template(dl, scaling="height")
    assert (tpl.body.body, tpl.body.sex, tpl.body.hat_convention) == ("de_leva", "male", "de_leva")
    again = Template.from_json_dict(json.loads(json.dumps(tpl.to_json_dict())))
    assert (again.body.body, again.body.sex) == ("de_leva", "male")
    ref = predicted_reference(again, Subject(height_m=1.7, mass_kg=65.0, chair_height_m=0.45))
    row = de_leva_segments(sex="male", height_m=1.7, mass_kg=65.0, lengths_m=ref.model.l)
    assert ref.model.J[3] == pytest.approx(row.inertia_kg_m2[3])
    thesis = build_template(rises, scaling="height")
    assert thesis.body.body == "thesis_table_3_1"
    ref_t = predicted_reference(thesis, Subject(height_m=1.7, mass_kg=65.0, chair_height_m=0.45))
    assert ref_t.model.J[3] > 5 * ref.model.J[3]  # Table 3.1's HAT: docs/model.md
    old = tpl.to_json_dict()
    for key in ("body", "sex", "arms"):
        del old["body"][key]
    old["body"]["hat_convention"] = "winter_gh"
    assert Template.from_json_dict(old).body.body == "winter_gh"
    mixed = build_template([dl[0], *rises[1:]], scaling="height")
    assert mixed.body.body == "de_leva"
