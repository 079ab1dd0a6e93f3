"""The thesis figures the report quotes (report/quoted.py) against the thesis's own text
(../shared/reference/thesis.txt), an independent copy of them."""

from __future__ import annotations

import math
import re

import pytest
from shared_data import SHARED_DATA, _absent

from sts_pipeline.report import quoted

THESIS = SHARED_DATA.parent / "reference" / "thesis.txt"


@pytest.fixture(scope="module")
def thesis() -> str:
    if not THESIS.is_file():
        _absent(f"the thesis text is not found: {THESIS}")
    return " ".join(THESIS.read_text(encoding="utf-8").split())


def test_the_baseline_costs_are_the_thesis_s(thesis):
    before, after = quoted.thesis_costs().split(" → ")
    found = re.search(r"decrease from \$?([\d.]+)e\+0?(\d)\$? to \$?([\d.]+)e\+0?(\d)", thesis)
    assert found, "the thesis's cost sentence (6.2)"
    assert before == f"{found[1]}e{found[2]}" and after == f"{found[3]}e{found[4]}"


def test_the_approach_one_details_are_the_thesis_s(thesis):
    d = quoted.thesis_detail("one")
    sentence = {  # thesis 5.1, the end-effector's errors of approach one
        f"{d['head_vel_err_max_m_s'] * 1000:g} mm/s": "tracks the target velocity accurately up to",
        f"{d['head_acc_err_max_m_s2']:g} m/s^2": "the biggest error arises with",
        f"{math.degrees(d['head_phi_rate_err_max_rad_s']):g} deg/s": "Angular velocity errors are "
        "less than",
        f"{math.degrees(d['head_phi_acc_err_max_rad_s2']):g} deg/s^2": "angular acceleration "
        "errors less than",
    }
    for figure, words in sentence.items():
        assert f"{words} {figure}" in thesis, figure
