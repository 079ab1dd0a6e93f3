"""Which stage option each config key becomes, and where the core states the same default.

A settings field that declares its option (``sts_pipeline.settings.option``; the classes of
``sts_pipeline.config_schema.DECLARED``) names its config key itself: its flag, default and
range are the CLI's and the core's by construction, the schema's too (the workflow writes
the field into the schema before validating), and the workflow passes the key through them
(``common.smk`` ``flags``); a core function repeating its default is named in the field
(``option(core=...)``). The table below is for the options not declared that way.

The workflow passes a config key to ``sts <stage>`` as one option (workflow/rules/common.smk
and the rule files build the command lines); the stage's argparse default and the core's
default (a settings field or a keyword argument) state the same value a second and third
time. This table names the three places, never the values, so that one test
(tests/workflow/test_config_keys.py) reads the schema's default and bounds, argparse's
default and range (the option's declared ``Range``) and fails when they disagree.

A key is a dotted schema path: ``*`` any name (a subject), ``[]`` the items of a list.
``core`` names ``"module:Callable.param"`` (a dataclass field is a parameter of the class).
``unlike`` says why an option's default is not the key's (then the defaults are not
compared, only the bounds).
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.control import registry


@dataclass(frozen=True)
class ConfigKey:
    """One config key, the stage option it becomes and the core defaults of that option."""

    key: str
    stage: str
    dest: str
    core: tuple[str, ...] = ()
    unlike: str = ""

    @property
    def path(self) -> tuple[str, ...]:
        return tuple(self.key.split("."))


_SAG = "sts_pipeline.kinematics.settings:SagittalOptions"
_SUBJECT = "sts_pipeline.model.subject:build_subject_model"

CONFIG_KEYS: tuple[ConfigKey, ...] = (
    ConfigKey("subjects.*.height_m", "model", "height_m"),
    ConfigKey("subjects.*.mass_kg", "model", "mass_kg"),
    ConfigKey("subjects.*.mass_kg", "sagittal", "body_mass_kg"),
    ConfigKey("subjects.*.foot_length_m", "model", "foot_length_m"),
    ConfigKey("subjects.*.foot_length_m", "sagittal", "foot_length_m"),
    ConfigKey("subjects.*.chair_height_m", "model", "chair_height_m"),
    ConfigKey("subjects.*.chair_height_m", "sagittal", "chair_height_m",
              (f"{_SAG}.chair_height_m",)),
    ConfigKey("subjects.*.head_offset_m", "sagittal", "head_offset_m", (f"{_SAG}.head_offset_m",)),
    ConfigKey("subjects.*.chair_plate", "sagittal", "chair_plate", (f"{_SAG}.chair_plate",)),
    ConfigKey("subjects.*.feet_plate", "sagittal", "feet_plate", (f"{_SAG}.feet_plate",)),
    ConfigKey("subjects.*.rise", "sagittal", "rise", (f"{_SAG}.rise",)),
    ConfigKey("subjects.*.forward_axis", "sagittal", "forward_axis", (f"{_SAG}.forward_axis",)),
    ConfigKey("subjects.*.b_x_m", "model", "b_x_m", (f"{_SUBJECT}.b_x_m",)),
    ConfigKey("subjects.*.b_y_m", "model", "b_y_m", (f"{_SUBJECT}.b_y_m",)),
    ConfigKey("subjects.*.body", "model", "body", unlike="None: --body's own default, named"),
    ConfigKey("subjects.*.sex", "model", "sex", (f"{_SUBJECT}.sex",)),
    ConfigKey("subjects.*.arms", "model", "arms", (f"{_SUBJECT}.arms",)),
    ConfigKey("subjects.*.seat_off_event", "sagittal", "seat_off_event"),
    *(  # the QP variants' settings (control.registry)
        ConfigKey(f"simulate.qp.{key}", "simulate", dest,
                  unlike=f"an entry of the {v.name} run's --{dest.replace('_', '-')} "
                  "(control.registry)")
        for v in registry.VARIANTS
        for dest, values in (("torque_limit_scale", v.torque_limit_scale),
                             ("angle_limits", v.angle_limits))
        for key in dict.fromkeys(x for x in values or () if isinstance(x, str))
    ),
    ConfigKey("predict.people.*.height_m", "predict", "height_m"),
    ConfigKey("predict.people.*.mass_kg", "predict", "mass_kg"),
    ConfigKey("predict.people.*.chair_height_m", "predict", "chair_height_m"),
    ConfigKey("predict.people.*.lengths_m.[]", "predict", "lengths_m"),
    ConfigKey("predict.people.*.strength_nm.[]", "predict", "strength_nm"),
    ConfigKey("predict.scenarios.chair_height_m.[]", "predict", "scenario_chair_height_m",
              unlike="a scenario's seat; the option's default is the base case's (none)"),
    ConfigKey("predict.scenarios.strength_scale.[].[]", "predict", "strength_scale",
              unlike="a scenario's scale; the option's default is the base case's 1 1 1"),
    ConfigKey("predict.scenarios.added_mass_kg.[]", "predict", "added_mass_kg",
              unlike="a scenario's mass; the option's default is the base case's 0"),
)  # fmt: skip

#: Schema keys with a default that no stage option carries (the workflow reads them itself:
#: which runs and files to plan), so no second copy of their default exists.
WORKFLOW_KEYS = (
    "raw_dir",
    "results_dir",
    "synth",
    "synth.[].sit_back",
    "invdyn.true_body",
    "simulate.approaches",
    "simulate.postures",
    "simulate.controllers",
    "simulate.triple_pendulum",
    "simulate.qp.enabled",
    *(f"simulate.qp.{v.switch}" for v in registry.VARIANTS if v.switch),  # control.registry
    "simulate.qp.knee_strength_sweep",
    "baseline.enabled",
    "opensim.enabled",
    "opensim.moco.enabled",
    "opensim.moco.window_from",
    "predict.enabled",
    "predict.trials",
    "predict.validate",
    "predict.scenarios.chair_height_m",
    "predict.scenarios.strength_scale",
    "predict.scenarios.added_mass_kg",
)
