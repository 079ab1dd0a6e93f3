"""Figures the page quotes from the thesis and the literature, written from their
definitions: the text never restates a constant (issue 27, item 5).

The Schultz et al. strengths are ``model.joints.SCHULTZ_STRENGTH_NM_PER_SIDE``; the thesis's
figures are ``summary.THESIS_ROWS`` (the rows of the comparison table).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from sts_pipeline.model.joints import SCHULTZ_STRENGTH_NM_PER_SIDE
from sts_pipeline.report.html import fmt
from sts_pipeline.report.summary import THESIS_ROWS, thesis_row_for


def thesis_row(controller: str) -> Mapping[str, Any]:
    """The thesis's row of a controller (``"bezier"``: the baseline of chapter 6)."""
    return next(r for r in THESIS_ROWS if r["controller"] == controller)


#: the thesis's Bezier baseline (6.2): cost before and after, iterations
THESIS_BASELINE = thesis_row("bezier")
#: the thesis's approach one (5.1): its link-angle error, the 2 deg the joint angles must meet
THESIS_ANGLE_ERR_MAX_RAD: float = thesis_row_for(
    {"method": "osc", "approach": "one", "posture": "inertia"}
)["angle_err_max_rad"]
#: the thesis's triple pendulum (5.1 and appendix F): its largest angle deviation
THESIS_TRIPLE = thesis_row_for({"method": "triple"})

#: figures of thesis 5.1 (approach one) the comparison table has no column for, SI units:
#: head velocity and acceleration, HAT angular velocity and acceleration errors
_THESIS_DETAIL_ONLY: Mapping[str, Mapping[str, float]] = {
    "one": {
        "head_vel_err_max_m_s": 0.016,
        "head_acc_err_max_m_s2": 0.34,
        "head_phi_rate_err_max_rad_s": math.radians(1.5),
        "head_phi_acc_err_max_rad_s2": math.radians(31.0),
    },
}


def thesis_detail(approach: str) -> Mapping[str, Any]:
    """The thesis's figures for the error-metric table of an approach, SI units: its row of
    the comparison table (``THESIS_ROWS``) and the figures of 5.1 without a column there."""
    row = next(
        (r for r in THESIS_ROWS if r["approach"] == approach and r["controller"] == "analytic"),
        {},
    )
    return {**row, **_THESIS_DETAIL_ONLY.get(approach, {})}


def strength(joint: str) -> str:
    """Schultz et al.'s strength of a joint [N m per side] as the page writes it: "160"."""
    return fmt(SCHULTZ_STRENGTH_NM_PER_SIDE[joint])


def strengths() -> str:
    """All three, "hip 126, knee 160, ankle 44"."""
    return ", ".join(f"{j} {strength(j)}" for j in SCHULTZ_STRENGTH_NM_PER_SIDE)


def sci(value: float) -> str:
    """A cost as the thesis writes it: 877560.0 -> "8.7756e5"."""
    mantissa, exponent = f"{value:e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


def thesis_costs() -> str:
    """The baseline's cost before and after, "8.7756e5 → 8.0016e5"."""
    return f"{sci(THESIS_BASELINE['cost_initial'])} → {sci(THESIS_BASELINE['cost_final'])}"


def thesis_angle() -> str:
    """The thesis's link-angle error [deg] as the page writes it: "2"."""
    return fmt(math.degrees(THESIS_ANGLE_ERR_MAX_RAD))
