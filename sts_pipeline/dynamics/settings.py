"""The inverse-dynamics stage's settings (``InvdynSettings``), apart from the computation
that uses them: light imports only, so that the workflow (``workflow/rules/common.smk``)
reads their declarations without loading pandas or scipy (``benchmarks/dryrun_time.py``);
``dynamics.trial`` imports them from here.
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.dynamics.routes import CHAIR_ON_FEET_CHOICES, ROUTE_GAP_FRACTION, ROUTE_GAP_NM
from sts_pipeline.person import CHAIR_RANGE, FOOT_RANGE, HEIGHT_RANGE, MASS_RANGE
from sts_pipeline.settings import Range, option, optional_float
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ
from sts_pipeline.thesis_values import THESIS_B_X_M, THESIS_B_Y_M, THESIS_CHAIR_HEIGHT_M

#: --chair-point choices (the config key invdyn.chair_point).
CHAIR_POINTS = ("cop", "model")


@dataclass(frozen=True)
class InvdynSettings:
    """The options of one trial's inverse dynamics.

    Attributes
    ----------
    heel_behind_ankle_m, toes_ahead_m : the foot's support for the chair-on-feet COP test [m]
        (the verdict's, ``verdict.VerdictLimits``: no default here, so there is one)
    chair_point : where the measured chair force acts, one of ``CHAIR_POINTS``
    chair_on_foot_plates : ``routes.CHAIR_ON_FEET_CHOICES`` (auto, yes, no)
    route_gap_nm : flag RMS(bottom-up - top-down) after seat-off over this [N m per side] ...
    route_gap_fraction : ... or over this fraction of the joint's peak reported torque
    lowpass_hz : cut-off of the angles' and plate forces' low-pass, 0 = none [Hz]
    """

    heel_behind_ankle_m: float
    toes_ahead_m: float
    chair_point: str = option(
        "cop", choices=CHAIR_POINTS, config="invdyn.chair_point",
        help="where the measured chair force acts: cop = at the chair plate's measured COP "
        "on the seat (default; the model points where the COP is undefined), model = at the "
        "model's fixed thigh points P_x, P_y (thesis eq. 3.2)",
    )  # fmt: skip
    chair_on_foot_plates: str = option(
        "auto", choices=CHAIR_ON_FEET_CHOICES, config="subjects.{subject}.chair_on_foot_plates",
        schema={"oneOf": [{"const": "auto"}, {"type": "boolean"}]},  # YAML true/false
        help="whether the chair stands on (or the seat load otherwise reaches) the foot plates: "
        "then bottom-up torques while seated are invalid and not reported; auto (default) = "
        "detected from the seated feet load (>= 0.9 body weight) or the feet COP (>= 5 cm "
        "behind the heel)",
    )  # fmt: skip
    route_gap_nm: float = option(
        ROUTE_GAP_NM, unit="N m", config="invdyn.route_gap_Nm",
        range=Range(0, 1000, "route-gap threshold [N m per side]", lo_open=True),
        help="flag RMS(bottom-up - top-down) after seat-off over this [N m per side] "
        "(default %(default)g) ...",
    )  # fmt: skip
    route_gap_fraction: float = option(
        ROUTE_GAP_FRACTION, unit="1", config="invdyn.route_gap_fraction",
        range=Range(0, 1, "a fraction of the peak torque", lo_open=True),
        help="... or over this fraction of the joint's peak |reported torque| after seat-off, "
        "whichever is smaller (default %(default)g)",
    )  # fmt: skip
    lowpass_hz: float = KINEMATICS_LOWPASS_HZ  # the option: signal.Lowpass


@dataclass(frozen=True, kw_only=True)
class ModelOptions:
    """The subject's measures of ``sts model`` (config ``subjects.*``, passed by
    ``workflow.params``; no config key here): the options' one declaration."""

    height_m: float | None = option(
        None, type=optional_float, unit="m", range=HEIGHT_RANGE,
        help="body height h [m] (default: events)",
    )  # fmt: skip
    mass_kg: float | None = option(
        None, type=optional_float, unit="kg", range=MASS_RANGE,
        help="body mass [kg] (default: events)",
    )  # fmt: skip
    foot_length_m: float = option(required=True, unit="m", range=FOOT_RANGE,
                                  help="l1 [m], measured")  # fmt: skip
    chair_height_m: float = option(
        THESIS_CHAIR_HEIGHT_M, unit="m", range=CHAIR_RANGE,
        help="seat above the floor [m] (%(default)s, the thesis's chair)",
    )  # fmt: skip
    b_x_m: float = option(
        THESIS_B_X_M, unit="m",
        range=Range(-1, 1, "chair-force point from the hip along the thigh [m]"),
        help="F_bx offset from the hip [m], used only without a chair plate (0.3156)",
    )  # fmt: skip
    b_y_m: float = option(
        THESIS_B_Y_M, unit="m",
        range=Range(-1, 1, "chair-force point from the hip across the thigh [m]"),
        help="F_by offset from the hip [m], used only without a chair plate (0.0403)",
    )  # fmt: skip
