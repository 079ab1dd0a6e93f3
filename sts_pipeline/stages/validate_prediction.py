"""Leave-one-subject-out validation of the prediction (issue 20; docs/predict.md).

Reads the cohort's selected rises (--results-dir, repeated --rise SUBJECT TRIAL: sagittal
table, events, model, Gaussian chair law), each trial's inverse dynamics
(invdyn/SUBJECT/TRIAL.parquet: the measured joint torques) and, where the workflow ran it,
the trial's Bezier baseline (baseline/SUBJECT/TRIAL.parquet). For every group (--group-by
subject; trial for a cohort of one subject, its trials standing in for subjects) the
template is built from the others (--scaling, --degree as ``sts template``) and the held-out
rises are predicted from height, mass and chair height only with the analytic OSC
controller; the naive predictor (the others' mean time-normalised link angles on the
measured phase durations) and the baseline are compared on the same split.

Beside them, the two timing modes of issue 31 on the same split: the prediction and the
naive predictor given the held-out rise's measured rise time (predicted_rise_time,
naive_rise_time), and the prediction given the trial's 5xSTS time through the others'
timing model (predicted_five_sts). --condition SUBJECT TRIAL CONDITION names a trial's
condition (every row carries it).

Writes --out (validation.csv: one row per held-out subject and method predicted | naive |
naive_predicted_timing | baseline | predicted_rise_time | naive_rise_time |
predicted_five_sts, each number the mean over the subject's rises, with n_rises),
validation_conditions.csv (per condition and method: the medians over the subjects of their
mean over that condition's rises), validation_rises.csv beside it (one row per held-out rise
and method: joint-angle RMS and max errors ankle, knee, hip [rad], their mean, the same
after mapping the events (*_rms_phase_rad), head-path RMS [m], seat-off and standing time
errors [s] and their absolute values, peak hip/knee/ankle torques per kg predicted and
measured and their relative error (signed and absolute), status), validation.json (medians
per method over the subjects and over the rises, the scaling, the provenance) and
validation_motions.parquet (group, method, time from the rise start, predicted and measured
link angles: the report's figures). With --template every rise is predicted from that
template instead (external validation, e.g. the OpenCap recording from the demo cohort's
template; one row per subject of the rises), --all-rises takes every complete rise of a
trial."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.model.joints import phi_cols
from sts_pipeline.stages.predict_inputs import (
    add_rise_arguments,
    add_template_arguments,
    chosen_scaling,
    read_rises,
    template_options,
)

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_rise_arguments(parser)
    v = parser.add_argument_group("validation")
    add_template_arguments(v, what="the templates")
    v.add_argument(
        "--template",
        type=Path,
        default=None,
        help="external validation: predict every rise from this template (e.g. a "
        "public recording from the demo cohort's template) instead of leaving one "
        "out; the inverse dynamics are then optional (kinematics only without)",
    )
    parser.add_argument("--out", required=True, type=Path,
                        help="validation.csv (per subject; validation_rises.csv, "
                        "validation.json and validation_motions.parquet beside it)")  # fmt: skip


def _torques(path: Path):
    from sts_pipeline.io.files import read_parquet
    from sts_pipeline.io.torques import reported_torques
    from sts_pipeline.predict.validation import BOTTOM_UP_JOINTS, MeasuredTorques

    df = read_parquet(path)
    rep = reported_torques(df)  # bottom-up where the feet are on plates; old files: top-down
    if rep is None:
        raise InputError(path, "no reported, measured- or modelled-force torque columns")
    empty = [j for j, col in zip(("hip", "knee", "ankle"), rep.tau_Nm_per_side[:, :3].T,
                                 strict=True) if not np.isfinite(col).any()]  # fmt: skip
    if empty:
        raise InputError(path, f"no {', '.join(empty)} torque ({rep.label})")
    bu = [f"tau_{j}_bottomup_Nm_per_side" for j in BOTTOM_UP_JOINTS]
    return MeasuredTorques(
        t=df["time_s"].to_numpy(float), tau=rep.tau_Nm_per_side[:, :3],
        bottom_up=df[bu].to_numpy(float) if set(bu) <= set(df.columns) else None,
        route=rep.label,
    )  # fmt: skip


def rises_path(out: Path) -> Path:
    """The per-rise table beside --out (validation.csv -> validation_rises.csv)."""
    return out.with_name(f"{out.stem}_rises{out.suffix}")


def conditions_path(out: Path) -> Path:
    """The per-condition table beside --out (validation.csv -> validation_conditions.csv)."""
    return out.with_name(f"{out.stem}_conditions{out.suffix}")


def _torque_reader(rises, layout, *, optional: bool, read: list):
    """The measured torques of a rise's trial (``invdyn/S/T.parquet``, each read once here);
    ``optional`` (external validation): None where the trial has no inverse dynamics. The
    files read are added to ``read``."""
    torques = {}
    for r in rises:
        p = layout.invdyn(r.subject, r.trial)
        if optional and not p.is_file():
            torques[(r.subject, r.trial)] = None
            continue
        if (r.subject, r.trial) not in torques:
            torques[(r.subject, r.trial)] = _torques(p)
            read.append(p)

    def tau_measured(r):
        return torques[(r.subject.split("/")[0], r.trial)]

    return tau_measured


def _baseline_reader(layout, read: list):
    """The reader of a rise's Bezier baseline (``baseline/S/T.parquet``) as a motion, None
    where the workflow did not run it; the files read are added to ``read``."""
    from sts_pipeline.io.files import read_parquet
    from sts_pipeline.predict.validation import MethodMotion

    def baseline(r):
        p = layout.baseline(r.subject.split("/")[0], r.trial)
        if not p.is_file():
            return None
        read.append(p)
        df = read_parquet(p)
        q = df[phi_cols()].to_numpy(float)
        tau = df[[f"tau_{j}_Nm_per_side" for j in ("hip", "knee", "ankle")]].to_numpy(float)
        return MethodMotion(
            t=df["time_s"].to_numpy(float),
            q=q,
            head_xy=r.model.head_pose(q)[:, :2],
            events_s=None,
            tau=tau,
        )

    return baseline


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json_as
    from sts_pipeline.io.layout import ResultsLayout
    from sts_pipeline.predict import validation
    from sts_pipeline.predict.prediction import simulate_prediction
    from sts_pipeline.predict.template import Template

    rises, read = read_rises(args)
    layout = ResultsLayout(args.results_dir)
    tau_measured = _torque_reader(rises, layout, optional=args.template is not None, read=read)
    baseline = _baseline_reader(layout, read)
    selection = None
    if args.template is not None:
        template = read_json_as(args.template, Template.from_json_dict, "rise template")
        read.append(args.template)
        scaling, durations, chair_fit = template.scaling, template.durations.method, (
            template.chair_fit)  # fmt: skip
        head_path = template.head_path
        rows, motions = validation.against_template(
            rises, template, simulate=simulate_prediction, tau_measured=tau_measured,
            baseline=baseline, progress=log.info,
        )  # fmt: skip
    else:
        scaling, selection = chosen_scaling(args, rises)
        durations, chair_fit, head_path = args.durations, args.chair_fit, args.head_path
        try:
            rows, motions = validation.leave_one_out(
                rises, group_by=args.group_by, scaling=scaling, **template_options(args),
                simulate=simulate_prediction, tau_measured=tau_measured, baseline=baseline,
                progress=log.info,
            )  # fmt: skip
        except ValueError as exc:
            raise InputError(None, f"--rise: {exc}") from None
    val = validation.Validation(
        rows=rows, motions=motions, group_by=args.group_by, degree=args.degree,
        template=None if args.template is None else str(args.template), scaling=scaling,
        scaling_selection=selection, durations=durations, chair_fit=chair_fit,
        head_path=head_path,
    )  # fmt: skip
    subjects = val.subjects()
    summary = {**val.to_json_dict(), "provenance": provenance(sorted(set(read)))}
    out = Path(args.out)
    with AtomicGroup() as group:
        pd.DataFrame(subjects).to_csv(group.path(out), index=False, float_format="%.6g")
        pd.DataFrame(rows).to_csv(group.path(rises_path(out)), index=False, float_format="%.6g")
        pd.DataFrame(val.conditions()).to_csv(group.path(conditions_path(out)), index=False,
                                              float_format="%.6g")  # fmt: skip
        group.path(out.with_suffix(".json")).write_text(dumps_json(summary))
        motions_path = out.with_name(ResultsLayout(".").validation_motions().name)
        val.motions_table().to_parquet(group.path(motions_path), index=False)
    med = summary["medians"]
    for method in validation.METHODS:
        m = med[method]
        if m.get("n"):
            log.info("%s: median over %d subjects of the joint-angle RMS %.2f deg (%d rises)",
                     method, m["n"], np.degrees(m["joint_rms_mean_rad"]),
                     m["n_rises"])  # fmt: skip
    log.info("wrote %s (%d rows) and %s (%d rows)", out, len(subjects), rises_path(out),
             len(rows))  # fmt: skip
