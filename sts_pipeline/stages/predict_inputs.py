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

from sts_pipeline.errors import InputError
from sts_pipeline.io.layout import ResultsLayout
from sts_pipeline.predict.rises import (
    SEAT_OFF_RULES,
    MeasuredRise,
    measured_rise,
    one_seat_off_rule,
)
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


def rise_files(layout: ResultsLayout, subject: str, trial: str) -> list[Path]:
    """The files one rise is read from (the contact law only where it exists)."""
    files = [layout.sagittal(subject, trial), layout.events(subject, trial), layout.model(subject)]
    if layout.contact(subject).is_file():
        files.append(layout.contact(subject))
    return files


def read_rises(args: argparse.Namespace) -> tuple[list[MeasuredRise], list[Path]]:
    """The rises of ``--rise`` and the files read (for the provenance)."""
    from sts_pipeline.io.files import read_json
    from sts_pipeline.io.trial import read_trial

    layout = ResultsLayout(args.results_dir)
    conditions = {(s, t): c for s, t, c in args.condition}
    unknown = sorted(set(conditions) - {tuple(r) for r in args.rise})
    if unknown:
        raise InputError(None, f"--condition names trials that no --rise names: {unknown}")
    rises, read = [], []
    for subject, trial in args.rise:
        condition = conditions.get((subject, trial), "normal")
        if args.conditions is not None and condition not in args.conditions:
            continue
        files = rise_files(layout, subject, trial)
        sag = read_trial(files[0], events=files[1])
        table, events, doc = sag.table, sag.events, read_json(files[2])
        contact = read_json(files[3]) if len(files) > 3 else None
        which = [None]
        if args.all_rises:
            every = events.get("rises") or []
            complete = [k for k, r in enumerate(every) if r.get("complete", True)]
            which = [k for k in complete if every[k].get("onset_observed", True)]
            censored = sorted(set(complete) - set(which))
            if censored:
                log.warning(
                    "%s/%s: rise(s) %s left out: the clip starts with the movement under way "
                    "(censored rise start)", subject, trial, censored,
                )  # fmt: skip
        try:
            for k in which:
                rises.append(measured_rise(
                    subject=subject, trial=trial, table=table, events=events, model_doc=doc,
                    contact=contact, lowpass_hz=args.lowpass_hz, rise_index=k,
                    condition=condition,
                ))  # fmt: skip
        except (ValueError, KeyError) as exc:
            raise InputError(files[1], f"rise {subject}/{trial}: {exc}") from None
        if not which:
            raise InputError(files[1], f"rise {subject}/{trial}: no complete rise")
        read += files
    if not rises:
        raise InputError(None, f"no --rise of the conditions {args.conditions}")
    rises, note = one_seat_off_rule(rises, getattr(args, "seat_off", "auto"))
    if note:
        log.info("seat-off: %s", note)
    return rises, read
