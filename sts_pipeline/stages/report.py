"""Comparison report: one static HTML page with its figures, plus summary.csv.

Reads everything the other stages wrote under --results (docs/contracts.md) and
nothing else: model/{S}.json, sagittal/{S}/{T}.parquet + .events.json,
ingest/{S}/{T}/meta.json, contact/{S}/gaussian.json, kelvin_voigt.json,
mean_forces.parquet (+ figures/*.png), invdyn/{S}/{T}.parquet + .json,
simulate/{S}/{T}/{approach}_{posture}_{variant}.parquet + .json and
baseline/{S}/{T}.parquet + .json. The subjects and trials are the ones found there;
the runs are the simulate and baseline JSON files found, each naming its method in
its "method" block (a JSON without one is listed as an unreadable result).

Writes (under --out): index.html (self-contained, readable offline; figures are
PNG/GIF files in figures/ referenced relatively), figures/*.png, figures/*.gif and
summary.csv (one row per run found plus the thesis's reference rows; SI units and
radians, empty where no value exists).

Missing inputs never stop the report: a stage output marked ``"skipped": true`` with
a ``"reason"`` in its JSON, or listed in a --skipped file (JSON or YAML: a list of
{stage, subject, [trial], [run], reason}) appears as "skipped: <reason>"; a job log
(--logs) whose output JSON is absent and that ends in the CLI's error line appears
as "failed: <that line>"; an absent upstream output as "output not found: <path>".
The page also tabulates, per subject and trial, which stages ran and why not, and lists
every failed job and failed run with its one-line reason ("What failed"). With
--real-validation a real cohort's leave-one-subject-out figures come first in the
prediction section. Without
--partial it also writes complete.json; --partial (the workflow's onerror handler: a job
failed) marks the page as built from what exists and writes no complete.json. Only
an unusable --results directory or an unreadable skip file is an error (exit 2).
See docs/report.md.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from sts_pipeline.report.build import DEFAULT_TITLE, build_report


@dataclass(frozen=True)
class ReportSettings:
    """The options of ``sts report``, parsed once."""

    results: Path
    out: Path
    title: str
    skipped: tuple[Path, ...]
    logs: Path
    partial: bool
    real_validation: Path | None = None

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> ReportSettings:
        out = args.out if args.out is not None else args.results / "report"
        return cls(args.results, out, args.title, tuple(args.skipped), args.logs, args.partial,
                   args.real_validation)  # fmt: skip


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--results",
        type=Path,
        default=Path("results"),
        help="results directory written by the other stages (default: results)",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="output directory (default: <results>/report)"
    )
    parser.add_argument("--title", default=DEFAULT_TITLE, help="page title (default: %(default)r)")
    parser.add_argument(
        "--skipped",
        type=Path,
        action="append",
        default=[],
        metavar="FILE",
        help="JSON/YAML list of {stage, subject, [trial], [run], reason} for outputs "
        "the workflow skipped (repeatable)",
    )
    parser.add_argument(
        "--logs",
        type=Path,
        default=Path("logs"),
        help="the workflow's log directory (logs/<stage>/<subject>/...): the error line of a "
        "failed job whose output is absent becomes a failed run (default: logs; ignored if "
        "absent)",
    )
    parser.add_argument(
        "--partial",
        action="store_true",
        help="the workflow stopped on a failed job (its onerror handler): say so on the page "
        "and write no complete.json, so the report rule reruns next time",
    )
    parser.add_argument(
        "--real-validation", type=Path, default=None, metavar="JSON",
        help="a real cohort's validation.json (e.g. results/real_cohort/predict/validation.json "
        "of config/real_cohort.yaml): its held-out real subjects come first in the prediction "
        "section (issue 31)",
    )  # fmt: skip


def run(args: argparse.Namespace) -> None:
    settings = ReportSettings.from_args(args)
    build_report(
        results=settings.results,
        out=settings.out,
        title=settings.title,
        skipped_files=settings.skipped,
        logs_dir=settings.logs,
        partial=settings.partial,
        real_validation=settings.real_validation,
    )
