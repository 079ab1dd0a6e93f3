"""Which stage option each config key becomes, and where the core states the same default.

A settings field that declares its option (``sts_pipeline.settings.option``; the classes of
``DECLARED``) names its config key itself: its flag, default and range are the CLI's and
the core's by construction, and the workflow passes the key through them
(``common.smk`` ``flags``). The table below is for the options not declared that way.

The workflow passes a config key to ``sts <stage>`` as one option (workflow/rules/common.smk
and the rule files build the command lines); the stage's argparse default and the core's
default (a settings field or a keyword argument) state the same value a second and third
time. This table names the three places, never the values, so that one test
(tests/workflow/test_config_keys.py) reads the schema's default and bounds, argparse's
default and ``stages.options.RANGES`` and fails when they disagree.

A key is a dotted schema path: ``*`` any name (a subject), ``[]`` the items of a list.
``core`` names ``"module:Callable.param"`` (a dataclass field is a parameter of the class).
``unlike`` says why an option's default is not the key's (then the defaults are not
compared, only the bounds).
"""

from __future__ import annotations

from dataclasses import dataclass

from sts_pipeline.control import registry

#: The settings classes whose fields declare their options and config keys (module:Class);
#: tests/workflow/test_config_keys.py compares each declared key with the schema.
DECLARED = (
    "sts_pipeline.control.osc:OscSettings",
    "sts_pipeline.control.integrate:IntegratorSettings",
    "sts_pipeline.control.simulate:SimulationSettings",
    "sts_pipeline.control.qp:QpSettings",
    "sts_pipeline.verdict:VerdictLimits",
    "sts_pipeline.baseline.problem:BaselineSettings",
    "sts_pipeline.dynamics.trial:InvdynSettings",
    "sts_pipeline.signal:Lowpass",
)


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


_LOWPASS_CORE = {
    "contact": ("sts_pipeline.contact.trials:trial_contact.lowpass_hz",),
    "baseline": ("sts_pipeline.baseline.run:trial_reference.lowpass_hz",),
    "template": ("sts_pipeline.predict.rises:measured_rise.lowpass_hz",),
    "predict": ("sts_pipeline.predict.prediction:predicted_reference.lowpass_hz",),
}
_QP = "sts_pipeline.control.qp:QpSettings"
_SAG = "sts_pipeline.kinematics.sagittal:SagittalOptions"
_SUBJECT = "sts_pipeline.model.subject:build_subject_model"
_MOCO = "sts_pipeline.opensim.moco:MocoSettings"
_TEMPLATE = "sts_pipeline.predict.template"
_VALIDATION = "sts_pipeline.predict.validation:select_scaling"
_LOO = "sts_pipeline.predict.validation:leave_one_out"

CONFIG_KEYS: tuple[ConfigKey, ...] = (
    ConfigKey("synth.[].trials", "synth", "trials"),
    ConfigKey("synth.[].seed", "synth", "seed"),
    ConfigKey("synth.[].layout", "synth", "layout"),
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
    ConfigKey("ingest.max_gap_s", "ingest", "max_gap_s",
              ("sts_pipeline.io.recording:ingest_recording.max_gap_s",
               "sts_pipeline.io.gaps:fill_gaps.max_gap_s")),
    ConfigKey("ingest.cop_min_force_N", "ingest", "cop_min_force_n",
              ("sts_pipeline.io.recording:ingest_recording.cop_min_force_n",)),
    ConfigKey("sagittal.seat_off_threshold_bw", "sagittal", "seat_off_threshold_bw",
              (f"{_SAG}.seat_off_threshold_bw",)),
    ConfigKey("sagittal.kinematic_seat_off", "sagittal", "kinematic_seat_off",
              (f"{_SAG}.kinematic_seat_off",)),
    ConfigKey("sagittal.mass_check_pct", "sagittal", "mass_check_pct", (f"{_SAG}.mass_check_pct",)),
    *(
        ConfigKey("kinematics.lowpass_hz", stage, "lowpass_hz", _LOWPASS_CORE.get(stage, ()))
        for stage in ("model", "contact", "invdyn", "simulate", "whatif", "baseline", "template",
                      "predict", "validate-prediction", "export-opensim", "moco")
    ),
    ConfigKey("contact.eta_seated", "model", "eta_seated",
              (f"{_SUBJECT}.eta_seated",
               "sts_pipeline.model.contact_geometry:ContactGeometry.eta_seated")),
    ConfigKey("contact.starts", "contact", "starts"),
    ConfigKey("simulate.qp.backend", "predict", "qp_backend", (f"{_QP}.backend",)),
    *(  # the QP variants' settings (control.registry)
        ConfigKey(f"simulate.qp.{key}", "simulate", dest,
                  unlike=f"an entry of the {v.name} run's --{dest.replace('_', '-')} "
                  "(control.registry)")
        for v in registry.VARIANTS
        for dest, values in (("torque_limit_scale", v.torque_limit_scale),
                             ("angle_limits", v.angle_limits))
        for key in dict.fromkeys(x for x in values or () if isinstance(x, str))
    ),
    ConfigKey("simulate.qp.knee_strength_sweep.[]", "whatif", "knee_strengths"),
    ConfigKey("opensim.check", "export-opensim", "check"),
    ConfigKey("opensim.moco.mesh_interval_s", "moco", "mesh_interval_s",
              (f"{_MOCO}.mesh_interval_s",)),
    ConfigKey("opensim.moco.tolerance", "moco", "tolerance", (f"{_MOCO}.tolerance",)),
    ConfigKey("opensim.moco.tracking_weight", "moco", "tracking_weight",
              (f"{_MOCO}.tracking_weight",)),
    ConfigKey("opensim.moco.effort_weight", "moco", "effort_weight", (f"{_MOCO}.effort_weight",)),
    *(
        ConfigKey(f"predict.{key}", stage, key, core)
        for stage in ("template", "validate-prediction")
        for key, core in (
            ("scaling", ()),
            ("degree", (f"{_TEMPLATE}:build_template.degree", f"{_VALIDATION}.degree")),
            ("durations", (f"{_TEMPLATE}:build_template.durations",
                           f"{_VALIDATION}.durations", f"{_LOO}.durations")),
            ("chair_fit", (f"{_TEMPLATE}:build_template.chair_fit",
                           f"{_TEMPLATE}:Template.chair_fit", f"{_VALIDATION}.chair_fit",
                           f"{_LOO}.chair_fit")),
            ("head_path", (f"{_TEMPLATE}:build_template.head_path",
                           f"{_TEMPLATE}:Template.head_path", f"{_VALIDATION}.head_path",
                           f"{_LOO}.head_path")),
            ("group_by", (f"{_VALIDATION}.group_by",)),
        )
    ),
    ConfigKey("predict.controller", "predict", "controller"),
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
    *(
        ConfigKey(f"limits.{key}", stage, dest)
        for key, dest in (("wall_s", "max_wall_s"), ("memory_gb", "max_memory_gb"))
        for stage in ("contact", "simulate", "whatif", "baseline", "moco")
    ),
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
    "predict.all_rises",  # a flag (--all-rises of template and validate-prediction)
    "predict.scenarios.chair_height_m",
    "predict.scenarios.strength_scale",
    "predict.scenarios.added_mass_kg",
)
