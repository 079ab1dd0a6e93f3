"""The body-mass check names what happened (issue 29 item 5): the regression's reason says
which spans it had and why they were too few, a plate-less subject says so, a subject with
a configured plate but no check says the events JSON is old, a checked one gives N and kg."""

from __future__ import annotations

import numpy as np

from sts_pipeline.kinematics.body_load import MIN_REGRESSION_FRAMES, G, regress_body_mass
from sts_pipeline.report.checks import mass_html, mass_text, unchecked_reason


def _signals(n: int = 200, rate_hz: float = 100.0):
    t = np.arange(n) / rate_hz
    a_y = 0.2 * np.sin(2 * np.pi * t)
    return t, 60.0 * (G + a_y), a_y


def test_no_rise_means_no_span():
    t, fy, a_y = _signals()
    est = regress_body_mass(t, fy, a_y, windows_s=[])
    assert est.mass_kg is None
    assert est.reason == (
        "no span where the feet carry the whole body (no rise with a seat-off in the clip)"
    )


def test_too_few_frames_names_the_span_and_the_masked_frames():
    t, fy, a_y = _signals()
    valid = np.ones_like(t, dtype=bool)
    valid[100:] = False  # a plate hides load from 1.0 s on
    est = regress_body_mass(t, fy, a_y, windows_s=[(0.95, 1.5)], valid=valid)
    assert est.mass_kg is None
    assert est.reason == (
        f"only 5 frames with the feet carrying the whole body (need {MIN_REGRESSION_FRAMES}) "
        "in 0.95-1.50 s; 51 of its 56 frames without a usable plate force"
    )
    ok = regress_body_mass(t, fy, a_y, windows_s=[(0.0, 1.5)])
    assert ok.reason is None and abs(ok.mass_kg - 60.0) < 1e-9


def test_unchecked_reasons_follow_the_configured_plate():
    assert unchecked_reason({"feet_plate": "none"}).startswith("no foot plate (feet_plate: none)")
    assert unchecked_reason({}).startswith("no foot plate")
    old = unchecked_reason({"feet_plate": [1, 2]})
    assert old.startswith("foot plate 1, 2 configured, but the events JSON has no body_mass_check")
    html = mass_html("s / t", None, {"feet_plate": 3})
    assert "body mass not checked: foot plate 3 configured" in html
    assert "no foot plate or no quiet standing" not in html


def test_checked_mass_gives_newtons_and_kilograms():
    check = {"given_kg": 60.0, "plates_kg": 59.94, "difference_pct": -0.1, "threshold_pct": 5.0,
             "source": "static_trial", "plates_se_kg": 0.00457}  # fmt: skip
    assert mass_text(check) == (
        "plates imply 588 N = 59.9 kg (standard error 0.00457 kg, static trial), given 60.0 kg "
        "(-0.1 %, threshold 5 %)"
    )
