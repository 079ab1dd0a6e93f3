"""Inputs shared by ``sts template`` and ``sts validate-prediction``; not a stage.

``--results-dir`` and repeated ``--rise SUBJECT TRIAL`` name the cohort's selected rises;
the files come from the results layout (``io.layout``): the sagittal table and its events,
the subject's model JSON and Gaussian chair law (optional), and for the validation the
trial's inverse dynamics and baseline run.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from sts_pipeline.predict.rises import SEAT_OFF_RULES, MeasuredRise, read_cohort_rises
from sts_pipeline.predict.settings import RiseSelection, TemplateSettings
from sts_pipeline.settings import add_options
from sts_pipeline.signal import add_lowpass_argument

log = logging.getLogger(__name__)


def add_rise_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("the cohort's rises")
    g.add_argument("--results-dir", required=True, type=Path,
                   help="the results tree (docs/contracts.md) the rises are read from")  # fmt: skip
    g.add_argument(
        "--rise", nargs=2, action="append", required=True, metavar=("SUBJECT", "TRIAL"),
        help="a selected rise of the cohort: sagittal/SUBJECT/TRIAL.parquet (+ .events.json), "
        "model/SUBJECT.json, contact/SUBJECT/gaussian.json (optional); repeat per rise",
    )  # fmt: skip
    g.add_argument(
        "--condition", nargs=3, action="append", default=[],
        metavar=("SUBJECT", "TRIAL", "CONDITION"),
        help="how the rises of a trial were asked for (normal, asymmetric, fast, weak_legs "
        "...; default normal): recorded in the template's sources and the validation's rows",
    )  # fmt: skip
    add_options(g, RiseSelection)
    g.add_argument("--conditions", nargs="+", default=None, metavar="CONDITION",
                   help="use only the rises of these conditions (default all)")  # fmt: skip
    g.add_argument("--seat-off", choices=SEAT_OFF_RULES, default="auto",
                   help="the seat-off the rises are registered at: auto (default: where the "
                   "rises mix rules, e.g. foot plates beside kinematic, every rise takes its "
                   "recorded kinematic seat-off) or recorded (each rise's own); "
                   "docs/predict.md")  # fmt: skip
    add_lowpass_argument(g, what="the measured angles are smoothed (as simulate does)")


def add_template_arguments(group, *, what: str) -> None:
    """--scaling, --degree, --durations, --chair-fit, --head-path, --group-by (shared by sts
    template and sts validate-prediction; declared by ``predict.settings.TemplateSettings``)."""
    add_options(group, TemplateSettings, what=what)


def template_options(args: argparse.Namespace) -> dict:
    """The options of :func:`add_template_arguments` as ``build_template`` keywords (besides
    the scaling)."""
    return {"degree": args.degree, "durations": args.durations, "chair_fit": args.chair_fit,
            "head_path": args.head_path}  # fmt: skip


def chosen_scaling(args: argparse.Namespace, rises: list[MeasuredRise]) -> tuple[str, dict | None]:
    """``--scaling``, "auto" resolved by the leave-one-group-out head-path error
    (``select_scaling``); returns (scaling, the selection or None)."""
    if args.scaling != "auto":
        return args.scaling, None
    from sts_pipeline.predict.validation import select_scaling

    selection = select_scaling(rises, group_by=args.group_by, **template_options(args))
    log.info("scaling %s (%s)", selection["chosen"], selection["reason"])
    return selection["chosen"], selection


def read_rises(args: argparse.Namespace) -> tuple[list[MeasuredRise], list[Path]]:
    """The rises of ``--rise`` and the files read (for the provenance): ``read_cohort_rises``
    on the stage's options."""
    return read_cohort_rises(
        args.results_dir, args.rise, condition=args.condition, conditions=args.conditions,
        all_rises=args.all_rises, lowpass_hz=args.lowpass_hz,
        seat_off=getattr(args, "seat_off", "auto"),
    )  # fmt: skip
