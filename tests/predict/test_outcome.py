"""predict/outcome.py and predict/validation.Validation, the cores of ``sts predict`` and
``sts validate-prediction`` (their stage runs are tests/predict/test_stages.py)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from sts_pipeline.dynamics.ground import foot_support
from sts_pipeline.predict import outcome
from sts_pipeline.predict.prediction import SHORTFALL_NOTE_M
from sts_pipeline.predict.validation import Validation, motions_table
from sts_pipeline.verdict import VerdictLimits


def test_the_balance_bounds_are_the_verdicts_foot_half_a_millimetre_inside():
    from control_factory import demo_trial

    demo = demo_trial(t_end_s=0.5)
    ref = SimpleNamespace(model=demo.model, q=demo.q)
    limits = VerdictLimits()
    heel, toe = foot_support(demo.model, float(demo.q[0, 0]),
                             heel_behind_ankle_m=limits.heel_behind_ankle_m,
                             toes_ahead_m=limits.toes_ahead_m)  # fmt: skip
    lo, hi = outcome.foot_cop_limits(ref, limits)
    assert lo == pytest.approx(heel + 0.0005) and hi == pytest.approx(toe - 0.0005)
    assert lo < hi


def test_notes_only_beyond_a_centimetre():
    near = SimpleNamespace(shortfall_max_m=SHORTFALL_NOTE_M, seat_off_com_miss_m=0.0)
    assert outcome.prediction_notes(near) == []
    far = SimpleNamespace(shortfall_max_m=0.034, seat_off_com_miss_m=0.021)
    notes = outcome.prediction_notes(far)
    assert len(notes) == 2 and "34 mm out of this leg's reach" in notes[0]
    assert notes[1].endswith("misses by 21 mm")


def _rise(start_s=1.0, standing_s=2.0):
    t = np.linspace(0.0, 3.0, 301)
    q = np.stack([t, 2 * t, 3 * t, 4 * t], axis=1)  # linear: interpolation is exact
    return SimpleNamespace(t=t, q=q, start_s=start_s, standing_s=standing_s,
                           model=SimpleNamespace(l=np.array([0.17, 0.4, 0.4, 0.8])))  # fmt: skip


def test_the_motions_table_runs_from_before_the_start_to_after_standing():
    rise = _rise()
    motion = SimpleNamespace(t=rise.t, q=rise.q + 0.1)
    df = motions_table([{"rise": rise, "motion": motion, "group": "s1", "method": "predicted"}])
    assert len(df) == 120 and set(df["group"]) == {"s1"} and set(df["method"]) == {"predicted"}
    assert df["time_from_start_s"].iloc[0] == pytest.approx(-0.3)
    assert df["time_from_start_s"].iloc[-1] == pytest.approx(1.3)
    t = df["time_from_start_s"] + rise.start_s
    for i in range(4):
        np.testing.assert_allclose(df[f"phi{i + 1}_measured_rad"], (i + 1) * t, atol=1e-12)
        np.testing.assert_allclose(df[f"phi{i + 1}_rad"], (i + 1) * t + 0.1, atol=1e-12)


def test_the_validation_summary_counts_groups_and_rises():
    rows = [{"group": g, "subject": g, "trial": "t1", "rise": k, "method": "predicted",
             "status": "ok", "n_train": 1, "condition": "normal", "joint_rms_mean_rad": v}
            for g, k, v in (("s1", 0, 0.1), ("s1", 1, 0.5), ("s2", 0, 0.2))]  # fmt: skip
    motion = SimpleNamespace(t=_rise().t, q=_rise().q)
    motions = [{"rise": _rise(), "motion": motion, "group": g, "method": "predicted"}
               for g in ("s1", "s2")]  # fmt: skip
    kw = {
        "rows": rows,
        "motions": motions,
        "group_by": "subject",
        "scaling": "height",
        "scaling_selection": None,
        "durations": "mean",
        "chair_fit": "seat_off",
        "degree": 5,
    }
    loo = Validation(template=None, **kw).to_json_dict()
    assert loo["group_by"] == "subject" and loo["n_groups"] == 2 and loo["n_rises"] == 3
    # per subject first (s1: mean 0.3), then the median over the subjects
    assert loo["medians"]["predicted"]["joint_rms_mean_rad"] == pytest.approx(0.25)
    assert loo["medians_over_rises"]["predicted"]["joint_rms_mean_rad"] == pytest.approx(0.2)
    assert loo["lengths_m"]["s1"] == [0.17, 0.4, 0.4, 0.8]
    ext = Validation(template="tpl.json", **kw)
    assert ext.to_json_dict()["group_by"] == "template" and ext.by == "subject"
    assert [r["n_rises"] for r in ext.subjects()] == [2, 1]
