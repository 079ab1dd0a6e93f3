"""The options of the rise template, its validation and the predictions (``TemplateSettings``,
``PredictSettings``), apart from the cores that use them: the standard library only, so that
the workflow (``workflow/rules/common.smk``, ``config_schema``) reads their declarations
without loading numpy, scipy or pandas (``benchmarks/dryrun_time.py``);
``predict.template`` and ``predict.validation`` import the choices and defaults from here.
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.control import registry
from sts_pipeline.person import CHAIR_RANGE, HEIGHT_RANGE, MASS_RANGE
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


@dataclass(frozen=True, kw_only=True)
class RiseSelection:
    """Which rises of a trial ``sts template`` and ``sts validate-prediction`` take."""

    all_rises: bool = option(
        False, action="store_true", config="predict.",
        help="every complete rise of each trial's events, not only the selected one",
    )  # fmt: skip


# a predicted person and a scenario are per-person and per-scenario values of the config
# (predict.people.*, predict.scenarios: structure, like the subjects, passed by
# workflow.params.predict_options); their options are declared here, without a config key
_STRENGTH = Range(0, 1000, "a joint strength per side [N m]", lo_open=True)


@dataclass(frozen=True, kw_only=True)
class PersonOptions:
    """The person of ``sts predict``: the options' one declaration."""

    height_m: float = option(required=True, unit="m", range=HEIGHT_RANGE,
                             help="body height [m]")  # fmt: skip
    mass_kg: float = option(required=True, unit="kg", range=MASS_RANGE,
                            help="body mass [kg]")  # fmt: skip
    chair_height_m: float = option(required=True, unit="m", range=CHAIR_RANGE,
                                   help="seat height [m]")  # fmt: skip
    lengths_m: tuple[float, ...] | None = option(
        None, unit="m", nargs=4, metavar="L",
        range=Range(0, 1.5, "a body segment length", lo_open=True),
        help="measured link lengths foot shank thigh HAT [m] (default: the "
        "template's length/height ratios x height)",
    )  # fmt: skip
    strength_nm: tuple[float, ...] | None = option(
        None, unit="N m", nargs=3, metavar=("HIP", "KNEE", "ANKLE"), range=_STRENGTH,
        help="joint strengths per side [N m] (default Schultz et al.: 126 160 44)",
    )  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class TimingOptions:
    """The timing a person gave (at most one; docs/predict.md)."""

    rise_duration_s: float | None = option(
        None, unit="s", range=Range(0, 10, "a rise duration [s]", lo_open=True),
        help="the measured rise duration, rise start -> standing [s]",
    )  # fmt: skip
    five_sts_s: float | None = option(
        None, unit="s", range=Range(0, 120, "a five-times-sit-to-stand time [s]", lo_open=True),
        help="a five-times-sit-to-stand time, seated to the fifth standing [s]; "
        "mapped to the rise duration by the template's timing model",
    )  # fmt: skip
    chair_stands_30s: float | None = option(
        None, unit="1", range=Range(1, 60, "full stands in 30 s"),
        help="a 30-second chair-stand count (full stands by 30 s); mapped to the "
        "rise duration by the template's timing model",
    )  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class ScenarioOptions:
    """One scenario of ``sts predict`` (the base case by default)."""

    scenario_chair_height_m: float | None = option(
        None, unit="m", range=CHAIR_RANGE,
        help="the scenario's seat height [m] (default: --chair-height-m)",
    )  # fmt: skip
    strength_scale: tuple[float, ...] = option(
        (1.0, 1.0, 1.0), unit="1", nargs=3, metavar=("HIP", "KNEE", "ANKLE"),
        range=Range(0, 10, "a fraction of the joint strength"),
        help="scale of the strengths (default 1 1 1)",
    )  # fmt: skip
    added_mass_kg: float = option(
        0.0, unit="kg", range=Range(0, 200, "mass carried on the trunk [kg]"),
        help="mass added at the trunk's centre of mass (default 0 kg)",
    )  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class PredictLimits:
    """The QP limits of ``sts predict`` (no config key)."""

    knee_min_rad: float = option(
        0.0, unit="rad", range=Range(-1.6, 1.6, "knee-angle limit [rad]; nan: none", nan=True),
        help="QP: knee-angle lower limit [rad] (default 0: no hyperextension); nan: none",
    )  # fmt: skip
    cop_limits_m: tuple[float, ...] | None = option(
        None, unit="m", nargs=2, metavar=("LO", "HI"),
        range=Range(-1, 1, "COP x in K0 [m]: within a metre of the toes"),
        help="QP: keep the feet COP x (K0, simulate's feet_COPx_m) in [LO, HI] m "
        "instead of --balance's foot (default: --balance)",
    )  # fmt: skip
