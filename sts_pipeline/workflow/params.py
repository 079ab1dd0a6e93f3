"""The options of each workflow job, from the validated config.

The declared options (the settings classes' fields: flag, config key, default) come
through :func:`flags`; the rest are the subject's body and recording, the prediction's
people and scenarios, and the paths of the results tree. Every function takes the config
(and the job's wildcards, input or output, as Snakemake passes them); none reads a
Snakemake global (``workflow/rules/common.smk`` binds the config).
"""

from __future__ import annotations

import os
import shlex
from collections.abc import Callable, Mapping
from typing import Any

from sts_pipeline.control import registry
from sts_pipeline.control.settings import OscSettings, QpSettings
from sts_pipeline.settings import config_flags
from sts_pipeline.stages.options import VERDICT_PREFIX
from sts_pipeline.verdict import VerdictLimits
from sts_pipeline.workflow.plan import (
    layout,
    logs_dir,
    path,
    plate_arg,
    predict_rises,
    predict_scenarios,
    trial_condition,
)

#: the controller gains of an approach (config simulate.gains.{approach})
GAINS = ("k_task_1_s2", "xi_task_1_s", "k_posture_1_s2", "xi_posture_1_s")


def flags(
    config: Mapping, cls: type, *more: Any, prefix: str = "", exclude=(), **keys: str
) -> Callable[[Any], str]:
    """A rule's params: options of settings classes from their config keys, as the fields
    declare them (``sts_pipeline.settings.config_flags``: flag, config key, the default when
    the config lacks the key). ``flags(config, A, B)``: every field of A, then of B, with a
    config key (but ``exclude``), so a new field with a config key reaches the job by itself;
    ``flags(config, A, "x", "y")``: those fields of A, in that order. ``{wildcard}`` parts of
    a key come from the job's wildcards, or from ``keys``."""
    classes = [cls, *(m for m in more if isinstance(m, type))]
    names = [m for m in more if isinstance(m, str)] or None

    def params(wildcards) -> str:
        filled = {**dict(wildcards.items()), **keys}
        words = (
            config_flags(config, c, names, keys=filled, prefix=prefix, exclude=exclude)
            for c in classes
        )
        return " ".join(w for w in words if w)

    return params


def verdict(config: Mapping) -> Callable[[Any], str]:
    """The plausibility limits (config verdict:) as sts simulate / baseline / moco options."""
    return flags(config, VerdictLimits, *config["verdict"], prefix=VERDICT_PREFIX)


def job_limits(config: Mapping) -> tuple[str, int, int]:
    """(--max-wall-s/--max-memory-gb options, mem_mb, runtime in minutes) of a long job
    (contact, simulate, whatif, baseline, moco), from config limits: the job stops with one
    line (sts_pipeline/guards.py) and a scheduler can plan the resources."""
    limits = config["limits"]
    options = f"--max-wall-s {limits['wall_s']} --max-memory-gb {limits['memory_gb']}"
    return (
        options,
        int(limits["memory_gb"] * 1024) or 1000,
        -(-int(limits["wall_s"]) // 60) or 10080,
    )


def output_folder(wildcards, output) -> str:
    """The folder of a rule's first output (for stages that take an output directory)."""
    return os.path.dirname(output[0])


def input_folder(wildcards, input) -> str:
    """The folder of a rule's first input."""
    return os.path.dirname(input[0])


def ingest_files(wildcards, input) -> str:
    """The --forces/--static/--static-forces options of an ingest job (paths quoted)."""
    names = input.keys()
    return "".join(
        f" --{key.replace('_', '-')} {shlex.quote(str(getattr(input, key)))}"
        for key in ("forces", "static", "static_forces")
        if key in names
    )


def contact_arg(wildcards, input) -> str:
    return f"--contact {shlex.quote(str(input.contact))}" if input.contact else ""


def sagittal_params(config: Mapping, wildcards) -> str:
    """The subject's body and plates and config sagittal: as sts sagittal options."""
    cfg, sag = config["subjects"][wildcards.subject], config["sagittal"]
    return (
        f"--foot-length-m {cfg['foot_length_m']} --head-offset-m {cfg['head_offset_m']} "
        f"--chair-plate {plate_arg(cfg['chair_plate'])} "
        f"--feet-plate {plate_arg(cfg['feet_plate'])} --body-mass-kg {cfg['mass_kg']} "
        f"--height-m {cfg['height_m']} "
        f"--chair-height-m {cfg['chair_height_m']} "
        f"--rise {cfg['rise']} --forward-axis {cfg['forward_axis']} "
        f"--seat-off-threshold-bw {sag['seat_off_threshold_bw']} "
        f"--kinematic-seat-off {sag['kinematic_seat_off']} "
        f"--mass-check-pct {sag['mass_check_pct']}"
        + (f" --marker-set '{cfg['marker_set']}'" if cfg.get("marker_set") else "")
        + (
            f" --seat-off-event {shlex.quote(cfg['seat_off_event'])}"
            if cfg.get("seat_off_event")
            else ""
        )
    )


def model_params(config: Mapping, wildcards) -> str:
    """The subject's body as sts model options."""
    cfg = config["subjects"][wildcards.subject]
    return (
        f"--height-m {cfg['height_m']} --mass-kg {cfg['mass_kg']} "
        f"--foot-length-m {cfg['foot_length_m']} --chair-height-m {cfg['chair_height_m']} "
        f"--b-x-m {cfg['b_x_m']} --b-y-m {cfg['b_y_m']} "
        f"--body {cfg['body']} --sex {cfg['sex']} --arms {cfg['arms']} "
        f"--eta-seated {config['contact']['eta_seated']} "
        f"--subject {shlex.quote(wildcards.subject)} "
        f"--lowpass-hz {config['kinematics']['lowpass_hz']}"
    )


def synth_options(entry: Mapping) -> str:
    """Layout, motion and sit-back flags of an `sts synth` job (the designed motion adds
    no flag, so the commands of the configs that keep it are unchanged)."""
    options = f"--layout {entry['layout']}"
    if entry.get("motion", "designed") != "designed":
        options += f" --motion {entry['motion']}"
    variants = ",".join(f"{t}={v}" for t, v in (entry.get("variants") or {}).items())
    options += f" --variants {variants}" if variants else ""
    return options + (" --sit-back" if entry["sit_back"] else "")


def controller_options(config: Mapping, wildcards) -> str:
    """Controller flags of the run's variant (``registry.variant_options``): e.g. the QP
    what-if weakens the knee (thesis 5.1: Schultz et al.), qplimit bounds the knee angle
    from below; the settings come from config simulate.qp."""
    return registry.variant_options(wildcards.controller, config["simulate"]["qp"])


def controller_gains(config: Mapping, wildcards) -> str:
    """Gains and posture target of the run's approach (config simulate.gains, thesis
    Tables 5.1 / 5.2 by default; the triple pendulum has no posture gains), the general
    pseudo-inverse only for the posture 'general' runs."""
    general = ("general_inverse",) if wildcards.posture == "general" else ()
    return flags(config, OscSettings, *GAINS, *general, "phi1_des_rad")(wildcards)


def qp_backend_option(config: Mapping, wildcards) -> str:
    """The QP settings of a QP run (config simulate.qp), none for the other controllers."""
    if registry.VARIANT[wildcards.controller].controller != "qp":
        return ""
    # the control rate comes with the variant's flags (registry.variant_options)
    return flags(config, QpSettings, exclude=("control_rate_hz",))(wildcards)


def whatif_strengths(config: Mapping, wildcards) -> str:
    return " ".join(str(s) for s in config["simulate"]["qp"]["knee_strength_sweep"])


# ---------------------------------------------------------------- prediction (issue 20)
def rise_options(config: Mapping, wildcards=None) -> str:
    """--rise SUBJECT TRIAL for every template rise, --condition SUBJECT TRIAL CONDITION
    where the config names one, --all-rises when predict.all_rises."""
    opts = []
    for s, t in predict_rises(config):
        opts.append(f"--rise {shlex.quote(s)} {shlex.quote(t)}")
        cond = trial_condition(config, s, t)
        if cond:
            opts.append(f"--condition {shlex.quote(s)} {shlex.quote(t)} {shlex.quote(cond)}")
    if config.get("predict", {}).get("all_rises", False):
        opts.append("--all-rises")
    return " ".join(opts)


def predict_options(config: Mapping, wildcards) -> str:
    """Person, scenario and controller options of one sts predict job (the QP solved as
    the simulate runs solve it: simulate.qp.backend)."""
    predict = config.get("predict", {})
    p = predict["people"][wildcards.person]
    controller = predict.get("controller", "analytic")
    opts = [
        f"--subject {shlex.quote(wildcards.person)} --height-m {p['height_m']}",
        f"--mass-kg {p['mass_kg']} --chair-height-m {p['chair_height_m']}",
        f"--scenario {wildcards.scenario} {predict_scenarios(config)[wildcards.scenario]}",
        f"--controller {controller}",
    ]
    if controller == "qp":
        opts.append(f"--qp-backend {config['simulate']['qp']['backend']}")
    if p.get("lengths_m"):
        opts.append("--lengths-m " + " ".join(str(v) for v in p["lengths_m"]))
    if p.get("strength_nm"):
        opts.append("--strength-nm " + " ".join(str(v) for v in p["strength_nm"]))
    if predict.get("chair_law_from"):
        opts.append(f"--chair-law-from {shlex.quote(predict['chair_law_from'])}")
    return " ".join(opts)


# ---------------------------------------------------------------- report (issue 29)
def report_options(config: Mapping) -> str:
    """The results tree, the report folder and the job logs as sts report options (and
    another config's real-data validation, when predict.real_validation names one)."""
    real = config.get("predict", {}).get("real_validation")
    return (
        f"--results {shlex.quote(config['results_dir'])} "
        f"--out {shlex.quote(path(layout(config).report_dir()))} "
        f"--logs {shlex.quote(logs_dir(config))}"
    ) + (f" --real-validation {shlex.quote(real)}" if real else "")
