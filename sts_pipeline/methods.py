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

from dataclasses import asdict, dataclass
from typing import Any

from sts_pipeline.control.registry import family_and_label


@dataclass(frozen=True)
class Method:
    """One method/variant: a simulate output or the baseline.

    Attributes
    ----------
    key : file stem ("one_inertia_analytic", "baseline")
    family : one of ``control.registry.FAMILIES``
    approach, posture : task approach and posture pseudo-inverse ("" when not applicable)
    controller : a ``control.registry`` controller, or "bezier", "moco_track"
    variant : the stem's last part (a ``control.registry`` variant; "bezier", "moco")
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
    approach, posture : ``control.registry`` names
    variant : a ``control.registry`` variant (its family and label) or another label given
        with ``sts simulate --label`` (the controller's family)
    controller : "analytic" | "qp"; None takes "analytic" for the variant "analytic" and
        "qp" otherwise (the workflow's variants)
    knee_strength : the what-if's knee torque limit as a fraction of the Schultz strength
    knee_min_rad : the knee-angle lower limit of a qplimit run [rad]
    """
    key = f"{approach}_{posture}_{variant}"
    if controller is None:
        controller = "analytic" if variant == "analytic" else "qp"
    family, label = family_and_label(
        approach, posture, variant, controller,
        knee_strength=knee_strength, knee_min_rad=knee_min_rad,
    )  # fmt: skip
    return Method(key, family, approach, posture, controller, variant, label)
