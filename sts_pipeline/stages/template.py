"""Build the cohort's rise template (issue 20; docs/predict.md).

Reads the cohort's selected rises (--results-dir, repeated --rise SUBJECT TRIAL: the
sagittal table and events JSON, the subject's model JSON and Gaussian chair law) and writes
one JSON (--out, e.g. results/predict/template.json): head x, y relative to the toe (divided
by the --scaling length), HAT angle phi4, foot angle phi1 and, for the naive predictor,
shank and thigh angles phi2, phi3, each as a two-segment composite Bezier curve of degree
--degree with control points at the events (rise start, seat-off, standing), the mean and
between-subject SD of every control point; a model of the phase durations (--durations: the
median over subjects by default, or a line in chair height / leg length); the timing model
that maps a 5xSTS time or a 30-s chair-stand count to the rise duration (fitted on the
trials' sit-stand-sit cycles: predict/timing.py); the seated posture; body proportions; the
chair law per N of body weight; the rises used (subject, trial, rise index, condition:
--condition SUBJECT TRIAL CONDITION; --all-rises takes every complete rise of a trial,
--conditions only some) and a count per subject and condition; the provenance. --scaling
auto picks none, height or leg length by leave-one-group-out head-path error (--group-by
subject, or trial when a cohort has one subject) and records the errors
(``scaling_selection``)."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from sts_pipeline.predict.template import build_template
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
    t = parser.add_argument_group("template")
    add_template_arguments(t, what="the template")
    parser.add_argument("--out", required=True, type=Path, help="the template JSON")


def run(args: argparse.Namespace) -> None:
    from dataclasses import replace

    from sts_pipeline.io.files import write_json

    rises, read = read_rises(args)
    scaling, selection = chosen_scaling(args, rises)
    tpl = replace(build_template(rises, scaling=scaling, **template_options(args)),
                  scaling_selection=selection)  # fmt: skip
    write_json(args.out, tpl.to_json_dict(), inputs=read)
    d = tpl.durations
    log.info("wrote %s: %d rise(s) of %d subject(s), scaling %s, phase durations (%s) "
             "%.2f + %.2f s", args.out, len(rises), len({r.subject for r in rises}), scaling,
             d.method, d.intercept_s[0], d.intercept_s[1])  # fmt: skip
