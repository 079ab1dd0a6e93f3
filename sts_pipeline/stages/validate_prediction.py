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


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_parquet
    from sts_pipeline.io.layout import ResultsLayout
    from sts_pipeline.predict.prediction import prediction_settings, simulate_prediction
    from sts_pipeline.predict.validation import (
        METHODS,
        TIMING_MODES,
        MethodMotion,
        leave_one_out,
        medians,
        per_condition,
        per_subject,
    )

    if args.degree < 2:
        raise InputError(None, f"--degree must be >= 2, got {args.degree}")
    rises, read = read_rises(args)
    layout = ResultsLayout(args.results_dir)
    torques = {}
    for r in rises:
        p = layout.invdyn(r.subject, r.trial)
        if args.template is not None and not p.is_file():
            torques[(r.subject, r.trial)] = None
            continue
        if (r.subject, r.trial) not in torques:
            torques[(r.subject, r.trial)] = _torques(p)
            read.append(p)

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

    selection = None
    scaling = args.scaling

    def simulate(ref):
        return simulate_prediction(ref, prediction_settings(ref))

    def tau_measured(r):
        return torques[(r.subject.split("/")[0], r.trial)]

    if args.template is not None:
        from sts_pipeline.io.files import read_json_as
        from sts_pipeline.predict.template import Template
        from sts_pipeline.predict.validation import against_template

        template = read_json_as(args.template, Template.from_json_dict, "rise template")
        read.append(args.template)
        scaling = template.scaling
        rows, motions = against_template(rises, template, simulate=simulate,
                                         tau_measured=tau_measured, baseline=baseline,
                                         progress=log.info)  # fmt: skip
    else:
        scaling, selection = chosen_scaling(args, rises)
        try:
            rows, motions = leave_one_out(
                rises, group_by=args.group_by, scaling=scaling, **template_options(args),
                simulate=simulate, tau_measured=tau_measured, baseline=baseline,
                progress=log.info,
            )  # fmt: skip
        except ValueError as exc:
            raise InputError(None, f"--rise: {exc}") from None
    subjects = per_subject(rows, by="group" if args.template is None else "subject")
    table = pd.DataFrame(subjects)
    frames = []
    for m in motions:
        r, mo = m["rise"], m["motion"]
        tt = np.linspace(r.start_s - 0.3, r.standing_s + 0.3, 120)
        d = {"group": m["group"], "method": m["method"], "time_from_start_s": tt - r.start_s}
        for i in range(4):
            d[f"phi{i + 1}_rad"] = np.interp(tt, mo.t, mo.q[:, i])
            d[f"phi{i + 1}_measured_rad"] = np.interp(tt, r.t, r.q[:, i])
        frames.append(pd.DataFrame(d))
    motions_df = pd.concat(frames, ignore_index=True)
    out = Path(args.out)
    summary = {
        "group_by": "template" if args.template is not None else args.group_by,
        "template": None if args.template is None else str(args.template),
        "scaling": scaling, "scaling_selection": selection,
        "durations": template.durations.method if args.template is not None else args.durations,
        "chair_fit": template.chair_fit if args.template is not None else args.chair_fit,
        "degree": args.degree, "n_groups": len({r["group"] for r in rows}),
        "n_rises": len({(r["group"], r["trial"], r["rise"]) for r in rows}),
        "medians": medians(subjects),
        "medians_over_rises": medians(rows),
        "timing_modes": {mode: {"prediction": p, "naive": n} for mode, (p, n) in
                         TIMING_MODES.items()},
        "timing_modes_note": "no timing input: both from height, mass and chair height (the "
        "duration model); measured rise time: both given the held-out rise's start -> "
        "standing, split at the template's seat-off fraction; predicted_five_sts: the "
        "trial's 5xSTS time (4 cycle periods + the mean rise) through the others' timing "
        "model; naive: the measured seat-off and standing (more than either mode)",
        "conditions": sorted({r["condition"] for r in rows}),
        "aggregation": "validation.csv: per held-out subject (group) and method, the mean over "
        "its rises of every per-rise number of validation_rises.csv (RMS: the mean of the "
        "rises' RMS errors; *_abs_*: the mean absolute error, the signed column the bias); "
        "medians: over the subjects of those means; medians_over_rises: over the rises",
        "lengths_m": {m["group"]: m["rise"].model.l.tolist() for m in motions},
        "lengths_m_note": "the prediction's body is built from height and the others' length "
        "ratios; the naive and baseline heads use the subject's measured model",
        "provenance": provenance(sorted(set(read))),
    }  # fmt: skip
    with AtomicGroup() as group:
        table.to_csv(group.path(out), index=False, float_format="%.6g")
        pd.DataFrame(rows).to_csv(group.path(rises_path(out)), index=False, float_format="%.6g")
        pd.DataFrame(per_condition(rows, by="group" if args.template is None else "subject")
                     ).to_csv(group.path(conditions_path(out)), index=False,
                              float_format="%.6g")  # fmt: skip
        group.path(out.with_suffix(".json")).write_text(dumps_json(summary))
        motions_path = out.with_name(ResultsLayout(".").validation_motions().name)
        motions_df.to_parquet(group.path(motions_path), index=False)
    med = summary["medians"]
    for method in METHODS:
        m = med[method]
        if m.get("n"):
            log.info("%s: median over %d subjects of the joint-angle RMS %.2f deg (%d rises)",
                     method, m["n"], np.degrees(m["joint_rms_mean_rad"]),
                     m["n_rises"])  # fmt: skip
    log.info("wrote %s (%d rows) and %s (%d rows)", out, len(table), rises_path(out), len(rows))
