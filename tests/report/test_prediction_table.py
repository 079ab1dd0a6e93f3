"""The prediction section's validation table: absolute errors, the signed bias beside them."""

from __future__ import annotations

from sts_pipeline.report.prediction import _median_rows


def test_timing_and_torque_errors_are_absolute_with_the_bias_beside():
    med = {
        "predicted": {"n": 6, "n_rises": 21, "joint_rms_mean_rad": 0.25,
                      "seat_off_abs_err_s": 0.186, "seat_off_err_s": -0.12,
                      "standing_abs_err_s": 0.281, "standing_err_s": 0.154,
                      "peak_knee_abs_rel_err": 0.243, "peak_knee_rel_err": 0.243,
                      "peak_hip_abs_rel_err": 0.297, "peak_hip_rel_err": -0.198},
        "naive": {"n": 6, "n_rises": 21, "joint_rms_mean_rad": 0.11,
                  "seat_off_abs_err_s": None, "seat_off_err_s": None},
        "baseline": {"n": 0},
    }  # fmt: skip
    rows = _median_rows(med)
    assert len(rows) == 2  # a method without results is left out
    pred, naive = rows
    assert pred[1] == "6 (21)"
    assert pred[7] == "0.186 (−0.12)" and pred[8] == "0.281 (+0.154)"
    assert pred[9] == "24.3 (+24.3)" and pred[10] == "29.7 (−19.8)"
    assert naive[7] == "–" and naive[9] == "–"


def test_an_older_summary_without_absolute_errors_shows_its_bias_only():
    rows = _median_rows({"predicted": {"n": 11, "seat_off_err_s": 0.30}})
    assert rows[0][1] == "11" and rows[0][7] == "– (+0.3)"


def test_the_scenario_figure_plots_only_what_the_scenarios_vary(tmp_path):
    from sts_pipeline.report.prediction import scenario_figure

    def run(chair, knee=1.0, mass=0.0):
        return {"chair_height_m": chair, "knee_scale": knee, "added_mass_kg": mass,
                "peak": {"hip": 1.1, "knee": 0.7, "ankle": 0.7}, "duration_s": 2.0,
                "verdict": "plausible"}  # fmt: skip

    runs = [run(0.40), run(0.45), run(0.50)]  # the demo: a chair-height grid only
    assert scenario_figure(runs, tmp_path / "a.png") == ["chair_height_m"]
    assert (tmp_path / "a.png").stat().st_size > 0
    both = [*runs, run(0.45, knee=0.5), run(0.45, mass=10.0)]
    assert scenario_figure(both, tmp_path / "b.png") == [
        "chair_height_m", "knee_scale", "added_mass_kg"]  # fmt: skip
    assert scenario_figure([run(0.45)], tmp_path / "c.png") == ["chair_height_m"]


def test_the_section_says_how_the_template_fits_the_chair_and_builds_the_body(tmp_path):
    """The template paragraph names the chair fit and the HAT convention; a template written
    before the options says start / thesis (how it predicts)."""
    import json

    from predict_factory import read_rise, write_cohort

    from sts_pipeline.predict.template import build_template
    from sts_pipeline.report.collect import Results
    from sts_pipeline.report.prediction import section

    class _Context:
        def __init__(self, root):
            self.results = Results(root)

        def fig(self, name, caption, func):
            return f"<figure>{name}</figure>"

    pairs = write_cohort(tmp_path / "cohort")
    doc = build_template([read_rise(tmp_path / "cohort", s, t) for s, t in pairs],
                         scaling="height").to_json_dict()  # fmt: skip
    html = {}
    for name, d in (("new", doc), ("old", {k: v for k, v in doc.items() if k != "chair_fit"})):
        ctx = _Context(tmp_path / name)
        path = ctx.results.layout.template()
        path.parent.mkdir(parents=True)
        path.write_text(json.dumps(d))
        html[name] = section(ctx)
    assert "chair fit <b>seat_off</b>" in html["new"] and "body thesis_table_3_1" in html["new"]
    assert "chair fit <b>start</b>" in html["old"] and "seat_off</b>" not in html["old"]


def test_real_held_out_subjects_come_first_with_both_timing_modes(tmp_path):
    """--real-validation: the real cohort's medians and one row per held-out subject, before
    the cohort's own validation; the glance compares each mode with the naive predictor
    given the same information."""
    import json
    import math

    import pandas as pd

    from sts_pipeline.report.collect import Results
    from sts_pipeline.report.prediction import glance_items, section

    class _Context:
        def __init__(self, root, real=None):
            self.results = Results(root)
            self.real_validation = real

        def fig(self, name, caption, func):
            return f"<figure>{name}</figure>"

    def write(root, prefix, rms):
        val = root / "predict" / "validation.json"
        val.parent.mkdir(parents=True)
        med = {m: {"n": 3, "n_rises": 27, "joint_rms_mean_rad": math.radians(v)}
               for m, v in rms.items()}  # fmt: skip
        val.write_text(json.dumps({"medians": med, "n_groups": 3, "n_rises": 27,
                                   "group_by": "subject", "medians_over_rises": med}))  # fmt: skip
        pd.DataFrame(
            [
                {
                    "group": f"{prefix}{k}",
                    "method": m,
                    "joint_rms_mean_rad": math.radians(v + k),
                    "seat_off_abs_err_s": 0.1,
                }
                for k in range(3)
                for m, v in rms.items()
            ]
        ).to_csv(  # fmt: skip
            val.with_suffix(".csv"), index=False
        )
        return val

    rms = {"predicted": 18.7, "naive_predicted_timing": 20.0, "predicted_rise_time": 10.7,
           "naive_rise_time": 9.2}  # fmt: skip
    real = write(tmp_path / "real", "opencap_", rms)
    write(tmp_path / "demo", "synth_", {"predicted": 12.5, "naive": 5.9})
    html = section(_Context(tmp_path / "demo", real))
    assert html.index("Real held-out subjects") < html.index("Leave-one-subject-out validation")
    assert html.index("opencap_2") < html.index("synth_0")
    # this run's template paragraph gets its own heading after the real subjects, so that it
    # does not read as the real cohort's template; without a real cohort, no heading
    from predict_factory import read_rise, write_cohort

    from sts_pipeline.predict.template import build_template

    pairs = write_cohort(tmp_path / "cohort")
    doc = build_template([read_rise(tmp_path / "cohort", s, t) for s, t in pairs],
                         scaling="height").to_json_dict()  # fmt: skip
    (tmp_path / "demo" / "predict" / "template.json").write_text(json.dumps(doc))
    html = section(_Context(tmp_path / "demo", real))
    heading = html.index("<h3>This run's cohort</h3>")
    assert html.index("opencap_2") < heading < html.index("Template: ")
    assert "This run's cohort" not in section(_Context(tmp_path / "demo"))
    assert "Template: " in section(_Context(tmp_path / "demo"))
    assert "prediction, given the measured rise time" in html and "10.7" in html
    assert "Real held-out subjects" not in section(_Context(tmp_path / "demo"))
    lines = glance_items(_Context(tmp_path / "real"))
    assert len(lines) == 2
    assert "no timing input" in lines[0] and "beats the naive predictor" in lines[0]
    assert "measured rise time" in lines[1] and "does not beat" in lines[1]
    assert lines[1].startswith('<li class="warn">')
