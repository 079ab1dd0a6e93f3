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

import numpy as np
import pandas as pd

from sts_pipeline.dynamics.ground import foot_support
from sts_pipeline.dynamics.identify import rise_spans, trial_out_of_sample
from sts_pipeline.dynamics.invdyn import (
    chair_moment_about_origin,
    feet_reaction,
    residual_window,
    trial_inverse_dynamics,
    zero_after_seat_off,
)
from sts_pipeline.dynamics.routes import (
    CHAIR_ON_FEET_CHOICES,
    ROUTE_GAP_FRACTION,
    ROUTE_GAP_NM,
    detect_chair_on_feet,
    flagged_joints,
    reported_torques,
    route_difference,
    seated_frames,
)
from sts_pipeline.errors import InputError, check_options
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json, read_parquet
from sts_pipeline.io.layout import events_path, summary_path
from sts_pipeline.io.model_files import read_gaussian_contact, read_model
from sts_pipeline.io.plausibility import check_events, residual_notes
from sts_pipeline.signal import add_lowpass_argument, smooth_trial
from sts_pipeline.verdict import VerdictLimits

log = logging.getLogger(__name__)

ANGLES = [f"phi{i}_rad" for i in range(1, 5)]
RATES = [f"dphi{i}_rad_s" for i in range(1, 5)]
ACCELS = [f"ddphi{i}_rad_s2" for i in range(1, 5)]
#: --chair-point choices (the config key invdyn.chair_point).
CHAIR_POINTS = ("cop", "model")


def _optional_time(events: dict, key: str, path: Path) -> float | None:
    value = events.get(key)
    if value is None:
        return None
    if not isinstance(value, int | float):
        raise InputError(path, f"{key} {value!r} is not a number")
    return float(value)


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
    parser.add_argument(
        "--chair-point",
        choices=CHAIR_POINTS,
        default="cop",
        help="where the measured chair force acts: cop = at the chair plate's measured COP "
        "on the seat (default; the model points where the COP is undefined), model = at the "
        "model's fixed thigh points P_x, P_y (thesis eq. 3.2)",
    )
    parser.add_argument(
        "--chair-on-foot-plates",
        choices=CHAIR_ON_FEET_CHOICES,
        default="auto",
        help="whether the chair stands on (or the seat load otherwise reaches) the foot plates: "
        "then bottom-up torques while seated are invalid and not reported; auto (default) = "
        "detected from the seated feet load (>= 0.9 body weight) or the feet COP (>= 5 cm "
        "behind the heel)",
    )
    parser.add_argument(
        "--route-gap-nm",
        type=float,
        default=ROUTE_GAP_NM,
        help="flag RMS(bottom-up - top-down) after seat-off over this [N m per side] "
        f"(default {ROUTE_GAP_NM:g}) ...",
    )
    parser.add_argument(
        "--route-gap-fraction",
        type=float,
        default=ROUTE_GAP_FRACTION,
        help="... or over this fraction of the joint's peak |reported torque| after seat-off, "
        f"whichever is smaller (default {ROUTE_GAP_FRACTION:g})",
    )
    add_lowpass_argument(parser, what="inverse dynamics (the plate forces get the same filter)")


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    check_options(
        args, positive=("route_gap_nm", "route_gap_fraction"), non_negative=("lowpass_hz",)
    )
    table = read_parquet(args.sagittal, columns=["time_s", *ANGLES, *RATES, *ACCELS])
    ev_path = events_path(args.sagittal)
    events = read_json(ev_path)
    model_json = read_json(args.model)
    model = read_model(args.model)
    contact = read_gaussian_contact(args.contact) if args.contact else None

    t = table["time_s"].to_numpy(float)
    check_events(ev_path, events, args.sagittal, t)  # the events belong to this table
    q = table[ANGLES].to_numpy(float)
    dq = table[RATES].to_numpy(float)
    ddq = table[ACCELS].to_numpy(float)
    if t.size < 2 or not np.isfinite(q).any():
        raise InputError(args.sagittal, "no finite link angles")
    seat_off = events.get("seat_off_s")
    if seat_off is not None and not isinstance(seat_off, int | float):
        raise InputError(ev_path, f"seat_off_s {seat_off!r} is not a number")
    seat_off = float(seat_off) if seat_off is not None else None
    seat_on, sit_down = (_optional_time(events, k, ev_path) for k in ("seat_on_s", "sit_down_s"))
    notes: list[str] = []
    reseated = t >= seat_on if seat_on is not None else np.zeros(t.size, dtype=bool)
    in_window = t < sit_down if sit_down is not None else np.ones(t.size, dtype=bool)
    if seat_on is not None:
        notes.append(
            f"re-seated from {seat_on:.3f} s (seat-on): frames marked 'reseated'; the "
            f"summaries stop at the stand-to-sit onset {sit_down:.3f} s"
        )

    force_cols = [
        c
        for c in ("chair_Fx_N", "chair_Fy_N", "feet_Fx_N", "feet_Fy_N", "feet_COPx_m", "feet_Mz_Nm")
        if c in table.columns
    ]
    signals = {c: table[c].to_numpy(float) for c in force_cols}
    has_chair = {"chair_Fx_N", "chair_Fy_N"} <= set(table.columns)
    chair_point, cop_frames = _chair_moment(args, table, events, ev_path, model, signals, has_chair)
    if args.lowpass_hz and args.lowpass_hz > 0:
        if not np.isfinite(q).all():
            raise InputError(args.sagittal, "link angles contain NaN: cannot low-pass them")
        # COP is not filtered (it is a ratio); the moment about the origin is
        signals.pop("feet_COPx_m", None)
        try:
            q, dq, ddq, signals = smooth_trial(t, q, signals, cutoff_hz=args.lowpass_hz)
        except ValueError as exc:
            raise InputError(args.sagittal, str(exc)) from None
        if "feet_COPx_m" in table.columns:
            signals["feet_COPx_m"] = table["feet_COPx_m"].to_numpy(float)
        smoothing = f"{args.lowpass_hz:g} Hz zero-lag Butterworth on phi and plate forces"
    else:
        smoothing = "none (sagittal table's quintic-spline rates)"

    F_meas = np.stack([signals["chair_Fx_N"], signals["chair_Fy_N"]], axis=1) if has_chair else None
    if not has_chair:
        notes.append("no chair plate: measured chair force unavailable (left empty), not invented")

    if contact is not None:
        geom = contact.geometry or model.contact_geometry
        if geom is None:
            raise InputError(args.contact, "no contact_geometry in the contact or model file")
        # the law itself gives no shear without seat contact (F_bx = 0 where lambda >= 1)
        fx, fy = contact.forces(model.with_contact_geometry(geom), q, dq)
        F_model = np.stack([fx, fy], axis=1)
        model_source = "gaussian"
    else:
        if seat_off is None:
            raise InputError(ev_path, "no seat_off_s: cannot place the zero chair force")
        # 0 while off the seat in every rise of the clip (not only the selected one)
        F_model = zero_after_seat_off(t, seat_off, seat_on, rises=events.get("rises"))
        model_source = "zero_after_seat_off"
        notes.append(
            "no contact law given: modelled chair force = 0 after seat-off, NaN while seated"
        )

    feet, feet_note = feet_reaction(signals, t.size)
    has_feet = feet is not None
    if feet_note is not None:
        notes.append(feet_note)
    mask, window = residual_window(t, has_chair=has_chair, seat_off_s=seat_off, seat_on_s=seat_on)
    mask &= in_window

    res = trial_inverse_dynamics(
        model,
        time_s=t,
        q=q,
        dq=dq,
        ddq=ddq,
        F_measured_N=F_meas,
        F_model_N=F_model,
        feet=feet,
        residual_mask=mask,
        chair_Mz_origin_Nm=signals.get("chair_Mz_Nm"),
    )
    seated = seated_frames(t, seat_off_s=seat_off, seat_on_s=seat_on, rises=events.get("rises"))
    # the headline's frames: every rise's supported stance (seat-off to stand-to-sit onset)
    stance = np.zeros(t.size, dtype=bool)
    for _, lo, hi in rise_spans(events, float(t[-1])):
        stance |= (t >= lo) & (t < hi)
    if not stance.any():
        stance = ~seated & in_window
    reported, gap = _reported(args, model, res, q, seated, seat_off, stance, has_chair, feet)
    if gap is not None and gap["any_flagged"]:
        notes.append(
            "bottom-up and top-down differ after seat-off by more than the threshold at "
            + ", ".join(
                f"{j} ({gap['rms_Nm_per_side'][j]:.1f} N m RMS > "
                f"{gap['threshold_Nm_per_side'][j]:.1f})"
                for j in flagged_joints(gap)
            )
            + ": the body model, the mass or the plates are off"
        )
    trial = args.sagittal.stem
    subject = model_json.get("subject") or args.sagittal.parent.name
    summary = {
        "subject": subject,
        "trial": trial,
        "seat_off_s": seat_off,
        "smoothing": smoothing,
        "forces_available": {
            "chair_measured": has_chair,
            "chair_model": model_source,
            "feet": has_feet,
        },
        "chair_point": {
            "option": args.chair_point,
            "measured_force_at": chair_point,
            "frames_at_cop": cop_frames,
        },
        "tau_toe_post_source": (
            None if not has_feet else ("measured" if has_chair else f"model ({model_source})")
        ),
        "residual_window": window if has_feet else None,
        **res.residual_summary(),
        "body_weight_N": res.body_weight_N,
        **res.e1_summary(in_window),
        "peak_abs_tau_Nm_per_side": res.peak_torque_summary(in_window),
        "bottom_up": res.bottom_up_summary(in_window) if has_feet else None,
        "reported": reported.summary(frames=in_window, mass_kg=model.total_mass_kg),
        "route_difference": gap,
        "route_difference_out_of_sample": trial_out_of_sample(
            model_json.get("identification"), args.sagittal.stem
        ),
        "body": model_json.get("body"),
        "seat_on_s": seat_on,
        "body_mass_check": events.get("body_mass_check"),
        "summary_window": {
            "end_s": sit_down,
            "description": "whole trial"
            if sit_down is None
            else "up to the stand-to-sit onset (sit_down_s of the selected rise)",
        },
        "torque_sign": "tau_j on the link above joint j, counter-clockwise positive (x fwd, y up)",
        "notes": notes,
    }
    notes += residual_notes(args.sagittal, summary)  # in summary["notes"] too (same list)
    for note in notes:
        log.info("%s: %s", trial, note)
    json_out = args.json_out or summary_path(args.out)
    inputs = [args.sagittal, ev_path, args.model] + ([args.contact] if args.contact else [])
    with AtomicGroup() as group:
        columns = {
            **res.columns(),
            **reported.columns(),
            "reseated": reseated,
            "in_rise_window": in_window,
        }
        pd.DataFrame(columns).to_parquet(group.path(args.out), index=False)
        group.path(json_out).write_text(dumps_json({**summary, "provenance": provenance(inputs)}))
    rms = summary["residual_rms_N"]
    log.info(
        "%s: e1 RMS per side %s N m; whole-body residual %s; %.2f s",
        trial,
        {k: None if v is None else round(v, 2) for k, v in summary["e1_rms_Nm_per_side"].items()},
        "n/a" if rms is None else f"{rms:.2f} N ({summary['residual_rms_pct_bw']:.2f} % BW)",
        time.perf_counter() - t0,
    )


def _reported(args, model, res, q, seated, seat_off, stance, has_chair, feet):
    """The reported torques (route per frame) and the headline route difference over
    ``stance`` (None without a foot plate)."""
    source = "measured" if has_chair else "model"
    chair_on_feet = None
    if feet is not None:
        t = res.time_s
        before = seated_frames(t, seat_off_s=seat_off)  # the seat-on part is not "quiet"
        phi1 = float(np.nanmedian(q[before, 0] if before.any() else q[:, 0]))
        heel_x, _ = foot_support(
            model,
            phi1,
            heel_behind_ankle_m=VerdictLimits().heel_behind_ankle_m,
            toes_ahead_m=VerdictLimits().toes_ahead_m,
        )
        chair_on_feet = detect_chair_on_feet(
            option=args.chair_on_foot_plates,
            time_s=t,
            seated=before,
            feet_Fy_N=feet.Fy_N,
            feet_Mz_origin_Nm=feet.Mz_origin_Nm,
            body_weight_N=res.body_weight_N,
            heel_x_m=heel_x,
        )
    reported = reported_torques(
        seated=seated,
        has_chair_plate=has_chair,
        chair_on_feet=chair_on_feet,
        tau_bottom_up=res.tau_bottom_up_Nm_per_side,
        tau_top_down=res.tau_Nm_per_side[source],
        top_down_source=source,
    )
    if feet is None:
        return reported, None
    gap = route_difference(
        res.bottom_up_difference(),
        reported.tau_Nm_per_side,
        frames=~seated & stance,
        threshold_Nm=args.route_gap_nm,
        threshold_fraction=args.route_gap_fraction,
        window="after seat-off (before a re-seating and the stand-to-sit onset), every rise",
    )
    return reported, gap


def _chair_moment(args, table, events, ev_path, model, signals, has_chair):
    """Put ``chair_Mz_Nm`` (moment of the measured chair force about the K0 origin, at its
    seat COP; at the nearest defined COP where it is undefined) into ``signals`` for
    --chair-point cop; return (what the measured force is applied at, frames at the COP)."""
    if not has_chair:
        return None, 0
    if args.chair_point == "model":
        return "model points P_x, P_y (eq. 3.2)", 0
    if "chair_seat_COPx_m" not in table.columns:
        return "model points P_x, P_y (eq. 3.2): the sagittal table has no chair COP", 0
    height = events.get("chair_height_m")
    if not isinstance(height, int | float) or not np.isfinite(height):
        raise InputError(
            ev_path,
            f"chair_height_m {height!r} is not a number: the seat height the chair COP lies "
            "at (or use --chair-point model)",
        )
    F = np.stack([signals["chair_Fx_N"], signals["chair_Fy_N"]], axis=1)
    cop = table["chair_seat_COPx_m"].to_numpy(float)
    at_cop = np.isfinite(cop)
    if not at_cop.any():
        return "model points P_x, P_y (eq. 3.2): the chair COP is never defined", 0
    # where the COP is undefined (a light or unloaded plate) the force stays at the nearest
    # measured COP, so that its moment goes to 0 with the load instead of jumping
    frames = np.arange(cop.size)
    held = np.interp(frames, frames[at_cop], cop[at_cop])
    signals["chair_Mz_Nm"] = chair_moment_about_origin(held, F, float(height))
    return "measured COP on the seat (chair_seat_COPx_m at chair_height_m)", int(at_cop.sum())
