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
from pathlib import Path

import numpy as np

from sts_pipeline.contact.settings import ContactSettings
from sts_pipeline.dynamics.settings import ModelOptions
from sts_pipeline.dynamics.subject_model import ModelSettings, subject_model
from sts_pipeline.errors import DataError, InputError
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance
from sts_pipeline.io.trial import need_rise, read_trial, seat_off_s
from sts_pipeline.model.figures import segment_length_figure
from sts_pipeline.model.subject import NEEDED, TrialData
from sts_pipeline.settings import add_options
from sts_pipeline.signal import add_lowpass_argument
from sts_pipeline.stages.options import (
    IDENTIFIED,
    add_body_arguments,
    body_choice,
)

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
    add_options(parser, ModelOptions)
    add_options(parser, ContactSettings, only=("eta_seated",))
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


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    trials = []
    inputs = []
    for p in args.sagittal:
        trial = read_trial(p, columns=NEEDED)
        need_rise(trial)
        seat_off_s(trial)  # the body identification starts from it
        trials.append(TrialData(name=trial.name, table=trial.table, events=trial.events))
        inputs += trial.files()
    ev0 = trials[0].events
    height = args.height_m if args.height_m is not None else ev0.get("height_m")
    mass = args.mass_kg if args.mass_kg is not None else ev0.get("body_mass_kg")
    if height is None or mass is None:
        raise InputError(args.sagittal[0], "height or mass unknown: pass --height-m and --mass-kg")
    subject = args.subject or ev0.get("subject") or args.out.stem
    choice = body_choice(args)
    identify = args.body in (None, IDENTIFIED) and args.hat_convention is None
    settings = ModelSettings(
        foot_length_m=args.foot_length_m,
        chair_height_m=args.chair_height_m,
        b_x_m=args.b_x_m,
        b_y_m=args.b_y_m,
        eta_seated=args.eta_seated,
        **{**choice, "body": "de_leva"} if identify else choice,
        identified=IDENTIFIED if identify else None,
        arms_from_markers=args.arms_from_markers,
        lowpass_hz=args.lowpass_hz,
    )
    try:
        built = subject_model(
            trials, subject=subject, height_m=height, mass_kg=mass, settings=settings
        )
    except DataError as exc:
        raise InputError(args.sagittal[0], exc.message) from None
    doc = {**built.document, "provenance": provenance(inputs)}
    with AtomicGroup() as group:
        group.path(args.out).write_text(dumps_json(doc))
        if args.figure is not None:
            segment_length_figure(trials, built.stats, group.path(args.figure))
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
