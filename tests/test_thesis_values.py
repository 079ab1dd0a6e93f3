"""No thesis subject value reaches another subject's results without a warning (issue 28):
the head offset and chair height in the events JSON, b_x and b_y in the model JSON, both in
the report; a subject that gives its own values gets none of these warnings."""

from __future__ import annotations

from sagittal_factory import _run, make_trial

from sts_pipeline.model.subject import TrialData, build_subject_model
from sts_pipeline.report.body import subject_html
from sts_pipeline.report.collect import SubjectData
from sts_pipeline.report.html import esc
from sts_pipeline.thesis_values import THESIS_VALUES, thesis_value_warnings


def _thesis(warnings) -> set[str]:
    """The keys of THESIS_VALUES that ``warnings`` name as the thesis subject's value."""
    return {k for k in THESIS_VALUES for w in warnings if w.startswith(f"{k} ") and "thesis" in w}


def test_a_value_equal_to_the_thesis_one_warns_with_its_source():
    w = thesis_value_warnings({"head_offset_m": 0.1536, "chair_height_m": 0.46, "b_x_m": None})
    assert len(w) == 1 and "head_offset_m 0.1536 m" in w[0] and "thesis 3.2.2" in w[0]


def _model(events, **b):
    m, f, meta, _ = make_trial(chair=False)
    res = _run(m, f, meta, chair_plate=None, feet_plate=None, **events)
    doc = build_subject_model(
        trials=[TrialData(name="t", table=res.table, events=res.events)],
        subject="s", height_m=1.59, mass_kg=48.0, foot_length_m=0.17,
        chair_height_m=events.get("chair_height_m", 0.45), **b,
    ).document  # fmt: skip
    return res.events["warnings"], doc


def test_the_schema_defaults_warn_in_the_events_the_model_and_the_report():
    ev_warnings, doc = _model({})  # nothing given: the thesis's head offset, chair, b_x, b_y
    assert _thesis(ev_warnings) == {"head_offset_m", "chair_height_m"}
    assert _thesis(doc["warnings"]) == {"b_x_m", "b_y_m"}
    html = subject_html(SubjectData("s", {}, doc, {}, (), {}, {}))
    assert esc(thesis_value_warnings({"b_x_m": 0.3156})[0]) in html


def test_a_subject_with_its_own_values_gets_none_of_them():
    ev_warnings, doc = _model({"head_offset_m": 0.12, "chair_height_m": 0.5},
                              b_x_m=0.3, b_y_m=0.05)  # fmt: skip
    assert _thesis(ev_warnings) == set() and _thesis(doc["warnings"]) == set()
    assert "thesis subject" not in subject_html(SubjectData("s", {}, doc, {}, (), {}, {}))
