"""What a result file is: the method identity that simulate and baseline write into their JSON.

Every simulate and baseline summary JSON carries a ``"method"`` block (docs/contracts.md)::

    "method": {"key": "one_inertia_qpweak", "family": "qp_whatif", "approach": "one",
               "posture": "inertia", "controller": "qp", "variant": "qpweak",
               "label": "QP what-if: knee strength 15 %, approach one (x, y, φ), inertia-weighted"}

so readers such as the report need nothing but the file: no config, no parsing of file
names. ``key`` is the output's file stem (``{approach}_{posture}_{variant}`` for simulate,
``baseline`` for the baseline); ``family`` groups the variants the report sections show
together (osc, qp, qp_whatif, qp_limit, triple, baseline, moco).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

APPROACH_LABEL = {
    "one": "approach one (x, y, φ)",
    "two": "approach two (y, φ)",
    "triple": "triple pendulum",
}
POSTURE_LABEL = {
    "none": "no posture control",
    "inertia": "inertia-weighted",
    "moore_penrose": "Moore-Penrose",
    "general": "general (tuned)",
}
# The posture inverse the thesis retained per approach (5.1: inertia; 5.2: general).
THESIS_POSTURE = {"one": "inertia", "two": "general"}
FAMILIES = ("osc", "qp", "qp_whatif", "qp_limit", "triple", "baseline", "moco")


@dataclass(frozen=True)
class Method:
    """One method/variant: a simulate output or the baseline.

    Attributes
    ----------
    key : file stem ("one_inertia_analytic", "baseline")
    family : "osc" | "qp" | "qp_whatif" | "qp_limit" | "triple" | "baseline" | "moco"
    approach, posture : task approach and posture pseudo-inverse ("" when not applicable)
    controller : "analytic" | "qp" | "bezier"
    variant : the stem's last part ("analytic", "qp", "qpweak", "qplimit"; "bezier")
    label : human-readable variant name
    """

    key: str
    family: str
    approach: str
    posture: str
    controller: str
    variant: str
    label: str

    def to_json_dict(self) -> dict[str, str]:
        return asdict(self)

    @classmethod
    def from_json_dict(cls, data: dict[str, Any]) -> Method:
        """The block written by ``to_json_dict``; KeyError/TypeError when it is not one."""
        return cls(**{f: str(data[f]) for f in cls.__dataclass_fields__})


def baseline_method() -> Method:
    return Method(
        key="baseline",
        family="baseline",
        approach="triple",
        posture="",
        controller="bezier",
        variant="bezier",
        label="Bezier baseline (dynamic optimisation, foot fixed)",
    )


def moco_method() -> Method:
    """The OpenSim Moco peer method: MocoTrack of the measured coordinates (docs/opensim.md)."""
    return Method(
        key="moco",
        family="moco",
        approach="",
        posture="",
        controller="moco_track",
        variant="moco",
        label="OpenSim MocoTrack (torque actuators, effort + tracking, same model and rise)",
    )


def simulate_method(
    approach: str,
    posture: str,
    variant: str,
    *,
    controller: str | None = None,
    knee_strength: float | None = None,
    knee_min_rad: float | None = None,
) -> Method:
    """The identity of a simulate run.

    Parameters
    ----------
    approach : "one" | "two" | "triple"
    posture : posture pseudo-inverse ("none" | "inertia" | "moore_penrose" | "general")
    variant : "analytic" | "qp" | "qpweak" (torque-limited what-if) | "qplimit" (joint-angle
        limits) or another label given with ``sts simulate --label``
    controller : "analytic" | "qp"; None takes "analytic" for the variant "analytic" and
        "qp" otherwise (the workflow's variants)
    knee_strength : the what-if's knee torque limit as a fraction of the Schultz strength
    knee_min_rad : the knee-angle lower limit of a qplimit run [rad]
    """
    key = f"{approach}_{posture}_{variant}"
    if controller is None:
        controller = "analytic" if variant == "analytic" else "qp"
    plabel = POSTURE_LABEL.get(posture, posture)
    if approach == "triple":
        return Method(
            key, "triple", approach, posture, controller, variant,
            "triple pendulum (foot fixed), " + variant,
        )  # fmt: skip
    alabel = APPROACH_LABEL.get(approach, approach)
    pct = "" if knee_strength is None else f" {100 * knee_strength:.0f} %"
    lim = "" if knee_min_rad is None else f" {math.degrees(knee_min_rad):.0f} deg"
    family, label = {
        "analytic": ("osc", f"OSC {alabel}, {plabel}"),
        "qp": ("qp", f"QP {alabel}, {plabel}"),
        "qpweak": ("qp_whatif", f"QP what-if: knee strength{pct}, {alabel}, {plabel}"),
        "qplimit": ("qp_limit", f"QP knee-angle limit{lim}, {alabel}, {plabel}"),
    }.get(variant, ("osc" if controller == "analytic" else "qp", f"{alabel}, {plabel}, {variant}"))
    return Method(key, family, approach, posture, controller, variant, label)
