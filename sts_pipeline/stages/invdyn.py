"""Stage `invdyn`: inverse dynamics of one trial with measured and modelled chair force.

Reads the sagittal table of one trial (results/sagittal/S/T.parquet: link
angles phi1..4 and their quintic-spline rates and accelerations, chair and
foot-plate reactions when the plates exist; T.events.json beside it for the
seat-off time), the subject model (results/model/S.json) and optionally the
subject's Gaussian contact law (results/contact/S/gaussian.json). It writes

* results/invdyn/S/T.parquet: per frame the chair forces (Fbx/Fby _measured_N
  and _model_N), for each source src in (measured, model) the generalised
  forces Gamma{i}_{src}_Nm (thesis eq. 2.14, both sides, conjugate to the
  absolute angle phi_i) and the physical joint torques
  tau_{hip,knee,ankle,toe}_{src}_Nm_per_side, the post-processed toe torque
  tau_toe_post_Nm_per_side of thesis eq. 5.4 (with a foot plate), the
  difference e1_{joint}_Nm_per_side = measured - model (thesis fig. 5.10) and
  the whole-body residual wholebody_residual_{x,y}_N; with a foot plate the
  bottom-up torques tau_{joint}_bottomup_Nm_per_side (Newton-Euler from the
  measured foot reaction upward) and bottomup_minus_topdown_{joint}_Nm_per_side;
  ``reseated`` (after the selected rise's seat-on) and ``in_rise_window`` (before its stand-to-sit
  onset) per frame; the **reported** torques tau_{joint}_reported_Nm_per_side and their
  route per frame, reported_route_code (0 none, 1 top-down, 2 bottom-up; the legend in
  the JSON's ``reported.route_codes``): bottom-up wherever the feet are on a plate and
  the seat load reaches neither the body unmeasured (a chair plate while seated) nor
  the foot plates (--chair-on-foot-plates), else top-down (docs/model.md, "Which route
  is reported and why"); later stages use the reported torques;
* T.json beside it: which force sources were available, RMS and max of e1 per
  joint, and the whole-body consistency check measured ground reaction (feet
  + chair) against M (a_com - g) from the kinematics, as RMS in N and % of
  body weight; ``bottom_up`` (RMS and max of bottom-up - top-down per joint);
  ``reported`` (the route rule, frames per route, the chair-on-foot-plates decision,
  peaks of the reported torques, per kg); ``route_difference``, the headline figure:
  RMS(bottom-up - top-down) per joint after seat-off, flagged over the smaller of
  --route-gap-nm and --route-gap-fraction x the joint's peak reported torque.
  The summaries are over the frames before the stand-to-sit onset.

Before the dynamics the link angles are low-passed (--lowpass-hz, default 3.5 Hz,
4th-order zero-lag Butterworth) and their rates re-derived by quintic spline;
the plate forces get the same filter. The sagittal table's own rates come from
an unsmoothed interpolating spline (thesis 3.2.2), whose accelerations on noisy
markers are dominated by noise; --lowpass-hz 0 uses them unchanged.

Without a chair plate (e.g. the vaila recording) no measured chair force is
invented: the measured-force columns are NaN. The modelled force is the
Gaussian law where --contact is given, otherwise zero after seat-off (NaN
before, where the chair carries an unknown load) and the JSON says so; the
whole-body residual is then computed after seat-off only.

Where the measured chair force acts (--chair-point): ``cop`` (default) at the chair
plate's measured COP on the seat (sagittal column chair_seat_COPx_m at the seat height
chair_height_m of the events file), i.e. the force at the model's thigh points P_x, P_y
plus the couple (r_cop - P) x F on the thigh (column chair_couple_measured_Nm); where the
plate's COP is undefined (light or unloaded plate) at the nearest defined COP, so the
moment fades with the load; at P_x, P_y without a COP column; ``model``: always at P_x,
P_y (thesis eq. 3.2). The modelled force always acts at P_x, P_y. docs/contact.md, "Where the
measured chair force acts".

Torque signs: tau_j is the torque the joint exerts on the link above it,
counter-clockwise positive (x forward, y up): see docs/model.md; per side =
half the both-sides torque (legs doubled, thesis 3.2.1).
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import pandas as pd

from sts_pipeline.dynamics.settings import InvdynSettings
from sts_pipeline.dynamics.trial import TABLE_COLUMNS, invdyn_trial
from sts_pipeline.errors import DataError, InputError
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json
from sts_pipeline.io.layout import summary_path
from sts_pipeline.io.model_files import read_gaussian_contact, read_model
from sts_pipeline.io.plausibility import residual_notes
from sts_pipeline.io.trial import read_trial
from sts_pipeline.settings import add_options, from_args
from sts_pipeline.signal import add_lowpass_argument
from sts_pipeline.verdict import VerdictLimits

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sagittal",
        required=True,
        type=Path,
        help="sagittal table of the trial (T.events.json must sit beside it)",
    )
    parser.add_argument("--model", required=True, type=Path, help="subject model JSON")
    parser.add_argument(
        "--contact",
        type=Path,
        default=None,
        help="Gaussian contact law (results/contact/S/gaussian.json); without it the "
        "modelled chair force is zero after seat-off and unknown (NaN) before",
    )
    parser.add_argument("--out", required=True, type=Path, help="output parquet")
    parser.add_argument(
        "--json-out", type=Path, default=None, help="summary JSON (default: beside --out)"
    )
    add_options(parser, InvdynSettings)
    add_lowpass_argument(parser, what="inverse dynamics (the plate forces get the same filter)")


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    limits = VerdictLimits()
    settings = from_args(
        InvdynSettings, args, heel_behind_ankle_m=limits.heel_behind_ankle_m,
        toes_ahead_m=limits.toes_ahead_m, lowpass_hz=args.lowpass_hz,
    )  # fmt: skip
    sag = read_trial(args.sagittal, columns=TABLE_COLUMNS)
    table, events, ev_path = sag.table, sag.events, sag.events_path
    model_json = read_json(args.model)
    model = read_model(args.model)
    contact = read_gaussian_contact(args.contact) if args.contact else None
    trial = args.sagittal.stem
    try:
        out = invdyn_trial(
            table, events, model, contact, settings=settings, trial=trial,
            subject=model_json.get("subject") or args.sagittal.parent.name,
            identification=model_json.get("identification"), body=model_json.get("body"),
        )  # fmt: skip
    except DataError as exc:
        files = {"sagittal": args.sagittal, "events": ev_path, "contact": args.contact}
        raise InputError(files[exc.source], exc.message) from None
    summary = out.to_json_dict()
    out.notes.extend(residual_notes(args.sagittal, summary))  # summary["notes"] is out.notes
    for note in out.notes:
        log.info("%s: %s", trial, note)
    json_out = args.json_out or summary_path(args.out)
    inputs = [args.sagittal, ev_path, args.model] + ([args.contact] if args.contact else [])
    with AtomicGroup() as group:
        pd.DataFrame(out.columns()).to_parquet(group.path(args.out), index=False)
        group.path(json_out).write_text(dumps_json({**summary, "provenance": provenance(inputs)}))
    rms = summary["residual_rms_N"]
    log.info(
        "%s: e1 RMS per side %s N m; whole-body residual %s; %.2f s",
        trial,
        {k: None if v is None else round(v, 2) for k, v in summary["e1_rms_Nm_per_side"].items()},
        "n/a" if rms is None else f"{rms:.2f} N ({summary['residual_rms_pct_bw']:.2f} % BW)",
        time.perf_counter() - t0,
    )
