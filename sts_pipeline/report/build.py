"""Build the report: collect the results tree, tabulate, write the page, figures and CSV.

The directory is built in a staging directory beside ``out`` and renamed into place at
the end, so an interrupted run leaves the previous report intact. A report of a workflow
that finished also holds ``complete.json`` (``io.layout.REPORT_COMPLETE``); one built after the
workflow stopped on a failed job (``partial``) does not, so the workflow's report rule,
which declares that file, reruns next time (docs/report.md, "When a job fails").
"""

from __future__ import annotations

import logging
import shutil
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import dumps_json, provenance, source_commit
from sts_pipeline.io.layout import REPORT_COMPLETE
from sts_pipeline.report.collect import Results, SkipRegistry, collect
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import FigurePlan, page
from sts_pipeline.report.sections import PAGE
from sts_pipeline.report.summary import build_summary

log = logging.getLogger(__name__)

DEFAULT_TITLE = "Sit-to-stand: operational-space control vs. measurement"


def build_report(
    *,
    results: Path,
    out: Path,
    title: str = DEFAULT_TITLE,
    skipped_files: Sequence[Path] = (),
    logs_dir: Path | None = None,
    partial: bool = False,
    real_validation: Path | None = None,
) -> tuple[pd.DataFrame, dict[str, str]]:
    """Read the results tree, write index.html, figures/ and summary.csv under ``out``, and
    ``complete.json`` unless ``partial`` (the workflow stopped on a failed job: the page
    says so and the report rule reruns on the next workflow run). ``real_validation``: a
    real cohort's validation.json, shown first in the prediction section.

    Returns the summary table and the figures that failed (file name -> error).
    """
    if not results.is_dir():
        raise InputError(results, "results directory not found")
    skips = SkipRegistry.from_files(skipped_files)
    logs = logs_dir if logs_dir is not None and logs_dir.is_dir() else None
    collected = collect(Results(results, logs=logs), skips)
    summary = build_summary(collected.subjects, collected.outcomes)
    n_ok = int((summary["status"] == "ok").sum())
    log.info(
        "%d run(s) found: %d with results, %d skipped/failed",
        len(collected.outcomes),
        n_ok,
        len(collected.outcomes) - n_ok,
    )

    out.parent.mkdir(parents=True, exist_ok=True)
    staging = out.parent / f".{out.name}.staging"
    if staging.exists():
        shutil.rmtree(staging)
    (staging / "figures").mkdir(parents=True)
    try:
        plan = FigurePlan(staging)
        ctx = Context(collected, summary, plan, tuple(skipped_files), partial=partial,
                      real_validation=real_validation)  # fmt: skip
        bodies = {s.id: s.write(ctx) for s in PAGE if not s.after_figures}
        plan.run()
        bodies.update({s.id: s.write(ctx) for s in PAGE if s.after_figures})
        sections = [(s.id, s.title, bodies[s.id]) for s in PAGE]
        text = plan.substitute(page(title, sections, [s.name for s in collected.subjects]))
        (staging / "index.html").write_text(text, encoding="utf-8")
        summary.to_csv(staging / "summary.csv", index=False, na_rep="", float_format="%.9g")
        if not partial:
            done = {"complete": True, "source_commit": source_commit(), "provenance": provenance()}
            (staging / REPORT_COMPLETE).write_text(dumps_json(done))
        _replace(out, staging)
    finally:
        if staging.exists():
            shutil.rmtree(staging)
    log.info(
        "wrote %s (%d figures, %d failed) and %s",
        out / "index.html",
        len(plan.jobs),
        len(plan.failed),
        out / "summary.csv",
    )
    return summary, dict(plan.failed)


def _replace(out: Path, staging: Path) -> None:
    """Move the staging directory to ``out``, replacing a previous report."""
    if out.exists():
        old = out.parent / f".{out.name}.old"
        if old.exists():
            shutil.rmtree(old)
        out.rename(old)
        staging.rename(out)
        shutil.rmtree(old)
    else:
        staging.rename(out)
