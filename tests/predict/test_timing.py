"""The timing a person can give (issue 31): the timing model maps a 5xSTS time and a 30-s
chair-stand count to the rise duration as fitted on the trials' cycles, and a prediction
given a timing input uses it and says where its timing came from."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from predict_factory import read_rise, write_cohort

from sts_pipeline.predict.prediction import Subject, predicted_reference
from sts_pipeline.predict.rises import trial_cycle_period_s
from sts_pipeline.predict.template import build_template
from sts_pipeline.predict.timing import (
    DURATION_MODEL,
    TimingInput,
    TimingValueError,
    fit_timing,
    five_times_sts_of,
)

#: the law the fake trials follow: rise duration = 0.4 s + 0.25 x cycle period
A_S, B = 0.4, 0.25


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    root = tmp_path_factory.mktemp("cohort")
    write_cohort(root)
    return [read_rise(root, s) for s in ("s1", "s2", "s3")]


def timed(rise, *, period_s: float, seat_off_fraction: float, trial: str):
    """``rise`` re-timed: its rise lasts A_S + B period_s, seat-off at the given fraction."""
    d = A_S + B * period_s
    return replace(rise, trial=trial, cycle_period_s=period_s,
                   seat_off_s=rise.start_s + seat_off_fraction * d,
                   standing_s=rise.start_s + d)  # fmt: skip


def trials(base):
    plan = zip(base, (1.2, 2.0, 2.8), (0.3, 0.4, 0.5), strict=True)  # period, seat-off share
    return [timed(r, period_s=p, seat_off_fraction=f, trial=f"t{k}")
            for k, (r, p, f) in enumerate(plan)]  # fmt: skip


def test_cycle_period_from_the_seat_offs():
    ev = {"rises": [{"seat_off_s": 1.0}, {"seat_off_s": 3.5}, {"seat_off_s": 6.0},
                    {"seat_off_s": None}]}  # fmt: skip
    assert trial_cycle_period_s(ev) == pytest.approx(2.5)
    assert trial_cycle_period_s({"rises": [{"seat_off_s": 1.0}]}) is None


def test_a_known_five_sts_time_maps_to_the_fitted_rise_duration(base):
    rises = trials(base)
    m = fit_timing(rises)
    assert m.method == "linear"
    assert (m.intercept_s, m.slope) == pytest.approx((A_S, B), abs=1e-9)
    assert m.rmse_s == pytest.approx(0.0, abs=1e-9)
    assert m.seat_off_fraction == pytest.approx(0.4)  # the median of 0.3, 0.4, 0.5
    for r in rises:
        d = r.rise_duration_s
        t5 = five_times_sts_of([r])  # seated to the fifth standing: 4 cycles + a rise
        assert t5 == pytest.approx(4 * r.cycle_period_s + d)
        assert m.rise_duration("five_times_sts", t5) == pytest.approx(d, abs=1e-9)
        # a 30-s count whose N-th standing is half a cycle before 30 s
        n = (30.0 - d) / r.cycle_period_s + 0.5
        assert m.rise_duration("chair_stand_30s", n) == pytest.approx(d, abs=1e-9)
        assert m.rise_duration("rise_duration", 0.8) == 0.8
    # a faster test, a shorter rise
    assert m.rise_duration("five_times_sts", 8.0) < m.rise_duration("five_times_sts", 12.0)
    assert m.rise_duration("chair_stand_30s", 15) < m.rise_duration("chair_stand_30s", 10)
    with pytest.raises(TimingValueError, match="no rise"):  # below the line's intercept
        m.rise_duration("five_times_sts", 0.3)


def test_the_timing_model_falls_back_and_refuses(base):
    two = trials(base)[:2]  # two trials: no line, the mean ratio
    m = fit_timing(two)
    assert m.method == "proportional" and m.intercept_s == 0.0
    ratios = [r.rise_duration_s / r.cycle_period_s for r in two]
    assert m.slope == pytest.approx(np.mean(ratios))
    assert fit_timing(base) is None  # one rise per trial: no cycle period
    with pytest.raises(TimingValueError, match="five-times"):
        m.rise_duration("five_times_sts", -1.0)

    with pytest.raises(ValueError, match="count must be >= 1"):
        m.rise_duration("chair_stand_30s", 0.5)
    with pytest.raises(ValueError, match="must be one of"):
        TimingInput(kind="tug", value=9.0)


def test_a_prediction_given_a_timing_input_says_so(base):
    rises = trials(base)
    tpl = build_template(rises, scaling="height")
    assert tpl.timing is not None and tpl.timing.method == "linear"
    person = Subject(height_m=1.70, mass_kg=65.0, chair_height_m=0.45)
    plain = predicted_reference(tpl, person)
    assert plain.timing["source"] == DURATION_MODEL and "no timing input" in plain.timing["note"]
    d1, d2 = tpl.durations.predict(chair_height_m=0.45, leg_length_m=plain.model.l[1:3].sum())
    assert plain.timing["rise_duration_s"] == pytest.approx(d1 + d2)
    for kind, value, want in (("rise_duration", 1.3, 1.3),
                              ("five_times_sts", 4 * 2.0 + A_S + B * 2.0, A_S + B * 2.0),
                              ("chair_stand_30s", 10.0, tpl.timing.rise_duration(
                                  "chair_stand_30s", 10.0))):  # fmt: skip
        ref = predicted_reference(tpl, replace(person, timing=TimingInput(kind=kind, value=value)))
        start, so, st = ref.events_s
        assert st - start == pytest.approx(want, abs=1e-9), kind
        assert (so - start) / (st - start) == pytest.approx(0.4, abs=0.01), kind
        assert ref.timing["source"] == kind and ref.timing["input"] == value
    with pytest.raises(TimingValueError, match="at least 0.1 s"):  # 0.2 s: phase 1 0.08 s
        predicted_reference(
            tpl, replace(person, timing=TimingInput(kind="rise_duration", value=0.2))
        )
