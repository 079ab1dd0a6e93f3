"""Per-subject four-link model from the sagittal tables of its trials (thesis 3.2.1-3.2.3).

Reads the ``sagittal`` parquet tables given by --sagittal (each with its
``<stem>.events.json`` beside it) and writes --out (``results/model/{subject}.json``,
loadable by ``FourLinkModel.from_json``) and, with --figure, a plot like thesis
fig. 3.4 (shank and thigh lengths over time aligned at seat-off, per trial,
with the trial means, their mean and a +/-1 SD band).

- Shank length l2, thigh length l3 and ankle height a: per trial the mean over
  time of the frame-by-frame L/R means, then the mean of the trial means
  (``lengths_std_m``: SD of the trial means; with one trial, its SD over time).
- l1 = --foot-length-m (measured on the subject, thesis 3.2.1);
  l4 = h - a - l2 - l3.
- Masses, centres of mass and inertias of --body (default identified: the de_leva body,
  then every segment's mass, centre of mass along and across its line and inertia identified
  from the foot plates' whole-body force and moment balance, de Leva as the prior, and kept
  only where each rise judged with the body from the other rises agrees better than de Leva;
  de Leva where there are no foot plates, one rise only, or no gain, and the JSON's
  ``identification`` says why: docs/model.md "The identified body"; de_leva: de Leva
  1996 by --sex, the HAT composed with the arms in their recorded posture where the sagittal
  tables carry arm angles (--arms-from-markers auto: the circular mean over every rise's
  supported stance, seat-off to stand-to-sit onset, the frames the identification and the
  route difference use), else in --arms posture; thesis_table_3_1 and
  winter_gh: Winter, thesis Table 3.1) through the model core (``model.bodies``; legs and
  feet doubled), checked (``check_segments``: a body that fails is exit 2, naming the value;
  the two Winter bodies' failures are warnings). --hat-convention thesis|winter_gh is a
  deprecated alias of --body thesis_table_3_1|winter_gh.
- b_x, b_y from the quiet-sitting geometry and the seat COP of the trials
  that have a chair plate (docs/contracts.md): b_y = (x_hip - x_COP,seat) /
  sin(phi3), b_x = (y_hip - h_seat) / (-cos(phi3)), hip from the model at the
  mean seated angles; means over trials. Without a chair plate: --b-x-m,
  --b-y-m (defaults: thesis) and a warning.
- Contact geometry (L, R, x_ref) through ``contact_geometry.calibrate_geometry``
  at quiet sitting (before the selected rise's start) and at seat-off, over
  the chair-plate trials (else over the trials with a kinematic seat-off and
  an observed seated phase, flagged; else none).

Errors (exit 2, one line, nothing written): a table or events file missing or
without the needed columns, no height/mass, lengths that leave no HAT.
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from sts_pipeline.dynamics.identify import identify_subject, rise_spans, table_segments
from sts_pipeline.errors import InputError, check_options
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json, read_parquet
from sts_pipeline.io.layout import events_path
from sts_pipeline.kinematics.sagittal import FOOT_LENGTH_RANGE_M, toe_ankle_distance_m
from sts_pipeline.model.bodies import BodyCheckError, check_segments
from sts_pipeline.model.figures import segment_length_figure
from sts_pipeline.model.subject import (
    NEEDED,
    THESIS_B_X_M,
    THESIS_B_Y_M,
    ModelInputError,
    TrialData,
    build_subject_model,
    recorded_arm_posture,
)
from sts_pipeline.signal import add_lowpass_argument
from sts_pipeline.stages.options import (
    IDENTIFIED,
    add_body_arguments,
    body_choice,
    optional_float,
)
from sts_pipeline.thesis_values import THESIS_CHAIR_HEIGHT_M

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sagittal",
        nargs="+",
        required=True,
        type=Path,
        help="sagittal tables of the subject's trials (events JSON found beside each)",
    )
    parser.add_argument("--out", required=True, type=Path, help="model JSON")
    parser.add_argument("--figure", type=Path, default=None, help="segment-length figure (PNG)")
    parser.add_argument(
        "--height-m", type=optional_float, default=None, help="body height h [m] (default: events)"
    )
    parser.add_argument(
        "--mass-kg", type=optional_float, default=None, help="body mass [kg] (default: events)"
    )
    parser.add_argument("--foot-length-m", type=float, required=True, help="l1 [m], measured")
    parser.add_argument(
        "--chair-height-m",
        type=float,
        default=THESIS_CHAIR_HEIGHT_M,
        help="seat above the floor [m] (%(default)s, the thesis's chair)",
    )
    parser.add_argument(
        "--b-x-m",
        type=float,
        default=THESIS_B_X_M,
        help="F_bx offset from the hip [m], used only without a chair plate (0.3156)",
    )
    parser.add_argument(
        "--b-y-m",
        type=float,
        default=THESIS_B_Y_M,
        help="F_by offset from the hip [m], used only without a chair plate (0.0403)",
    )
    parser.add_argument(
        "--eta-seated", type=float, default=0.5, help="displacement ratio of quiet sitting (0.5)"
    )
    parser.add_argument("--subject", default=None, help="subject name (default: from events)")
    add_body_arguments(parser, identified=True)
    parser.add_argument(
        "--arms-from-markers",
        choices=("auto", "off"),
        default="auto",
        help="auto (default): the de Leva HAT's arms in their recorded posture where the "
        "sagittal tables carry arm angles (else --arms); off: always --arms",
    )
    add_lowpass_argument(parser, what="the body identification (as sts invdyn)")


#: A configured foot length this far from the markers' toe-to-ankle distance is warned about.
FOOT_LENGTH_TOLERANCE = 0.10


def _foot_length_check(trials, foot_length_m: float, warnings: list[str]) -> dict:
    """The toe-joint to ankle-centre distance of the sagittal tables (mean over trials) beside
    the configured l1: a wrong l1 moves every joint above the foot against the plates' COP
    (on opencap-s4, 0.17 m assumed against 0.134 m measured: about 9 N m per side at the
    ankle). Warns above ``FOOT_LENGTH_TOLERANCE``."""
    dists = [toe_ankle_distance_m(tr.table) for tr in trials]
    if not dists or None in dists or not np.isfinite(dists).all():
        return {"foot_length_markers_m": None}
    measured = float(np.mean(dists))
    lo, hi = FOOT_LENGTH_RANGE_M
    if not lo <= foot_length_m <= hi:
        warnings.append(
            f"--foot-length-m {foot_length_m:g} m is outside a person's toe-joint to ankle "
            f"range {lo:g}-{hi:g} m (a whole foot, heel to toe tip?): the markers give "
            f"{measured:.3f} m"
        )
    if abs(measured - foot_length_m) > FOOT_LENGTH_TOLERANCE * measured:
        warnings.append(
            f"--foot-length-m {foot_length_m:g} m differs from the markers' toe-to-ankle "
            f"distance {measured:.3f} m by {100 * (foot_length_m / measured - 1):+.0f} %: the "
            "model's joints above the foot sit off the plates' COP (set it to the measured one)"
        )
    return {"foot_length_markers_m": measured}


def _identified(table_model, trials, cutoff_hz: float, doc: dict) -> dict:
    """The model JSON entries of ``--body identified``: the identified body where the plates
    allow it (segments, mass), else the de Leva table with the reason (docs/model.md)."""
    segments = [
        seg
        for tr in trials
        for seg in table_segments(tr.name, tr.table, tr.events, cutoff_hz=cutoff_hz)
    ]
    out: dict = {"body_requested": IDENTIFIED, "mass_kg_configured": doc["mass_kg"]}
    if not segments:
        out["identification"] = {"used": False, "message": "no foot-plate data after a "
                                 "seat-off in any trial (no foot plate, or no rise found): "
                                 "the de Leva table is used"}  # fmt: skip
        out["warnings"] = [*doc["warnings"], out["identification"]["message"]]
        return out
    result = identify_subject(table_model, segments, cutoff_hz=cutoff_hz)
    ident = result.document
    if result.used:
        try:
            check_segments(result.model.segments, body=IDENTIFIED)
        except BodyCheckError as exc:
            ident = {**ident, "used": False, "message": f"identified body rejected: {exc}"}
    out["identification"] = ident
    if not ident["used"]:
        out["warnings"] = [*doc["warnings"], f"body not identified ({ident['message']}): the "
                           "de Leva table is used"]  # fmt: skip
        return out
    model = replace(table_model, segments=replace(result.model.segments, body=IDENTIFIED))
    out.update(model.to_json_dict())
    out["body"] = IDENTIFIED
    return out


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    check_options(args, non_negative=("lowpass_hz",))
    for flag in ("height_m", "mass_kg", "foot_length_m", "chair_height_m"):
        value = getattr(args, flag)
        if value is not None and not value > 0:
            raise InputError(None, f"--{flag.replace('_', '-')} must be positive, got {value}")
    trials = []
    inputs = []
    for p in args.sagittal:
        ev_path = events_path(p)
        table = read_parquet(p, columns=NEEDED)
        events = read_json(ev_path)
        if not events.get("rises"):
            raise InputError(ev_path, "no rises in the events file")
        sel = events.get("selected_rise", 0)
        if not isinstance(sel, int) or not 0 <= sel < len(events["rises"]):
            raise InputError(ev_path, f"selected_rise {sel!r} is not one of the rises")
        rise = events["rises"][sel]
        if not (
            isinstance(rise, dict)
            and isinstance(rise.get("start_s"), int | float)
            and "seat_off_s" in rise
        ):
            raise InputError(
                ev_path, f"the selected rise lacks start_s or seat_off_s: {rise!r:.60}"
            )
        t = table["time_s"].to_numpy(float)
        so = events.get("seat_off_s", events["rises"][sel].get("seat_off_s"))
        if not isinstance(so, int | float):
            raise InputError(ev_path, f"seat_off_s {so!r} is not a number")
        if not t[0] <= so <= t[-1]:
            span = f"{t[0]:g}..{t[-1]:g} s"
            raise InputError(ev_path, f"seat_off_s {so:.4g} s is outside {p}'s time span {span}")
        empty = [c for c in NEEDED if not np.isfinite(table[c].to_numpy(float)).any()]
        if empty:
            raise InputError(p, f"no finite value in column(s) {', '.join(empty)}")
        trials.append(TrialData(name=p.stem, table=table, events=events))
        inputs += [p, ev_path]
    ev0 = trials[0].events
    height = args.height_m if args.height_m is not None else ev0.get("height_m")
    mass = args.mass_kg if args.mass_kg is not None else ev0.get("body_mass_kg")
    if height is None or mass is None:
        raise InputError(args.sagittal[0], "height or mass unknown: pass --height-m and --mass-kg")
    subject = args.subject or ev0.get("subject") or args.out.stem
    choice = body_choice(args)
    identify = args.body in (None, IDENTIFIED) and args.hat_convention is None
    if identify:
        choice["body"] = "de_leva"
    recorded, arms_note = None, "not used: --arms-from-markers off"
    if args.arms_from_markers == "auto":
        spans = {tr.name: [(lo, hi) for _, lo, hi in
                           rise_spans(tr.events, float(tr.table["time_s"].iloc[-1]))]
                 for tr in trials}  # fmt: skip
        recorded = recorded_arm_posture(trials, spans=spans)
        arms_note = (
            "no arm angles in the sagittal tables' rises (no shoulder, elbow and wrist markers)"
        )
    try:
        result = build_subject_model(
            trials=trials,
            subject=subject,
            height_m=float(height),
            mass_kg=float(mass),
            foot_length_m=args.foot_length_m,
            chair_height_m=args.chair_height_m,
            b_x_m=args.b_x_m,
            b_y_m=args.b_y_m,
            eta_seated=args.eta_seated,
            recorded_arms=recorded,
            arms_note=None if recorded is not None else arms_note,
            **choice,
        )
    except (ModelInputError, ValueError) as exc:
        raise InputError(args.sagittal[0], str(exc)) from None
    doc = dict(result.document)
    doc.update(_foot_length_check(trials, args.foot_length_m, doc["warnings"]))
    if identify:
        doc.update(_identified(result.model, trials, args.lowpass_hz, doc))
    doc["provenance"] = provenance(inputs)
    with AtomicGroup() as group:
        group.path(args.out).write_text(dumps_json(doc))
        if args.figure is not None:
            segment_length_figure(trials, result.stats, group.path(args.figure))
    for w in doc["warnings"]:
        log.warning(w)
    lengths = [s["length_m"] for s in doc["segments"]]
    log.info(
        "%s: %d trial(s); lengths %s m; b_x %.4f b_y %.4f m; %.2f s",
        subject,
        len(trials),
        np.round(lengths, 4).tolist(),
        doc["b_x_m"],
        doc["b_y_m"],
        time.perf_counter() - t0,
    )
