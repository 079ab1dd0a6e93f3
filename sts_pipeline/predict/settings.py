"""The options of the rise template, its validation and the predictions (``TemplateSettings``,
``PredictSettings``), apart from the cores that use them: the standard library only, so that
the workflow (``workflow/rules/common.smk``, ``config_schema``) reads their declarations
without loading numpy, scipy or pandas (``benchmarks/dryrun_time.py``);
``predict.template`` and ``predict.validation`` import the choices and defaults from here.
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.control import registry
from sts_pipeline.settings import Range, option

#: what the head position is divided by
SCALINGS = ("none", "height", "leg")
#: the Bezier degree per phase
DEFAULT_DEGREE = 5
#: phase-duration models (``template.fit_durations``); the default chosen by the
#: leave-one-subject-out error of the durations on the demo cohort (docs/predict.md, "Phase
#: durations")
DURATION_MODELS = ("median", "linear", "subject_linear", "theil_sen")
DEFAULT_DURATIONS = "median"
#: how a prediction fits the chair (docs/predict.md, "Chair fit"): ``start``, the seated
#: posture at the rise start only (blended into the template's path over the rise);
#: ``seat_off``, the seated posture and the seat-off posture (thighs on the seat, the trunk
#: leaning to put the centre of mass where the template has it)
CHAIR_FITS = ("start", "seat_off")
DEFAULT_CHAIR_FIT = "seat_off"
#: what a prediction's head reference is made of (docs/predict.md, "Head path"):
#: ``template``, the template's mean head x, y (times the person's scale length) and phi4,
#: the chair fit's offsets added to the head pose; ``mean_angles``, the head pose of the
#: template's mean link angles through the person's own body (forward kinematics), the chair
#: fit's offsets added to the head pose; ``mean_angles_joint``, the same with the chair fit's
#: offsets added to the link angles before the forward kinematics
HEAD_PATHS = ("template", "mean_angles", "mean_angles_joint")
DEFAULT_HEAD_PATH = "template"
#: what the validation (and --scaling auto) holds out
GROUPS = ("subject", "trial")
DEFAULT_GROUP_BY = "subject"

_T = "sts_pipeline.predict.template:build_template."
_S = "sts_pipeline.predict.validation:select_scaling."
_L = "sts_pipeline.predict.validation:leave_one_out."


@dataclass(frozen=True, kw_only=True)
class TemplateSettings:
    """The options shared by ``sts template`` and ``sts validate-prediction`` (config
    ``predict.``); the help's ``{what}`` names what the stage builds."""

    scaling: str = option(
        "auto", choices=("auto", *SCALINGS), config="predict.",
        help="what the head position of {what} is divided by (default %(default)s: chosen by "
        "leave-one-group-out head-path error)",
    )  # fmt: skip
    degree: int = option(
        DEFAULT_DEGREE, config="predict.", core=(_T + "degree", _S + "degree"),
        range=Range(2, 12, "Bezier degree per phase: each raises the least-squares size"),
        help="Bezier degree per phase, >= 2 (default %(default)s)",
    )  # fmt: skip
    durations: str = option(
        DEFAULT_DURATIONS, choices=DURATION_MODELS, config="predict.",
        core=(_T + "durations", _S + "durations", _L + "durations"),
        help="phase-duration model of {what}: median (default; the median over subjects of "
        "their mean durations), linear (least squares over the rises in chair height / leg "
        "length), subject_linear (over the subjects' means), theil_sen (robust line through "
        "the subjects' means); docs/predict.md",
    )  # fmt: skip
    chair_fit: str = option(
        DEFAULT_CHAIR_FIT, choices=CHAIR_FITS, config="predict.",
        core=(_T + "chair_fit", "sts_pipeline.predict.template:Template.chair_fit",
              _S + "chair_fit", _L + "chair_fit"),
        help="how the predictions of {what} fit the chair: seat_off (default: the seated "
        "posture and the seat-off posture, thighs on the seat and the trunk leaning to keep "
        "the template's centre of mass over the feet) or start (the seated posture only, "
        "blended into the template over the rise); docs/predict.md, 'Chair fit'",
    )  # fmt: skip
    head_path: str = option(
        DEFAULT_HEAD_PATH, choices=HEAD_PATHS, config="predict.",
        core=(_T + "head_path", "sts_pipeline.predict.template:Template.head_path",
              _S + "head_path", _L + "head_path"),
        help="what the head reference of the predictions of {what} is made of: template "
        "(default: the template's mean head path times the person's scale length), "
        "mean_angles (the head pose of the template's mean link angles through the person's "
        "body) or mean_angles_joint (the same, the chair fit's offsets added to the angles); "
        "docs/predict.md, 'Head path'",
    )  # fmt: skip
    group_by: str = option(
        DEFAULT_GROUP_BY, choices=GROUPS, config="predict.", core=(_S + "group_by",),
        help="what is held out, in --scaling auto and the validation (default %(default)s; "
        "trial: a cohort of one subject)",
    )  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class PredictSettings:
    """The options of ``sts predict`` the workflow sets from the config (``predict.``)."""

    controller: str = option(
        "analytic", choices=registry.names("controller"), config="predict.",
        help="analytic OSC (default) or the QP with the strength bounds",
    )  # fmt: skip
