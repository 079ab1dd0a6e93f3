"""The "What failed" section: every failed job and failed run, with its one-line reason.

A failed job is a workflow log (``<logs>/<stage>/...log``, the layout of the rules' ``log:``
paths) whose last CLI line is ``sts <stage>: error: <reason>`` (or ``internal error``,
``interrupted``): the job wrote no output (stages commit their outputs atomically), and
a rerun of the job overwrites its log. A failed run is a simulate or baseline result that
says it failed (``--record-failure``: diverged at t = ...; an unreadable JSON). Both come
from what exists under the results and logs directories only; the section says when the
page was built after the workflow stopped on a failure (``sts report --partial``, the
workflow's ``onerror`` handler, docs/report.md "When a job fails").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sts_pipeline.report.collect import Results, log_error_line, run_json
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import table
from sts_pipeline.report.render import Markup, line, render

#: the workflow's stages in pipeline order (the order of the rows)
STAGE_ORDER = ("synth", "truth", "ingest", "sagittal", "model", "contact", "invdyn",
               "invdyn_true_body", "simulate", "whatif", "baseline", "opensim", "moco",
               "predict")  # fmt: skip

#: stages whose logs are named by a job rather than a subject (``predict/template.log``,
#: ``predict/<person>/<scenario>.log``)
JOB_NAMED = ("predict",)

#: the report's own log: the job that is writing this page
OWN_LOG = "report.log"


@dataclass(frozen=True)
class Failure:
    """One failed job or run.

    Attributes
    ----------
    stage : the workflow stage (the log's first folder, or the run's stage)
    subject, trial : where it failed (empty for a per-subject or cohort job)
    method : the run's key (simulate) or the job's name (predict), else empty
    reason : the one-line reason (the log's error line, or the run's message)
    where : the log file, or the output JSON that records the failure
    """

    stage: str
    subject: str
    trial: str
    method: str
    reason: str
    where: str

    @property
    def key(self) -> tuple[str, str, str, str]:
        return (self.stage, self.subject, self.trial, self.method)


def _identity(rel: Path) -> tuple[str, str, str, str] | None:
    """(stage, subject, trial, method) of a log path relative to the logs folder."""
    parts = [*rel.parts[:-1], rel.stem]
    if len(parts) < 2:
        return None  # a top-level log (the report's own)
    stage, rest = parts[0], parts[1:]
    if stage in JOB_NAMED:
        return (stage, "", "", "/".join(rest))
    trial = rest[1] if len(rest) > 1 else ""
    return (stage, rest[0], trial, "/".join(rest[2:]))


def job_failures(results: Results) -> list[Failure]:
    """Every job log under the logs folder whose last CLI line is an error."""
    if results.logs is None:
        return []
    found = []
    for path in sorted(results.logs.rglob("*.log")):
        rel = path.relative_to(results.logs)
        ident = _identity(rel)
        line = log_error_line(path) if ident is not None and str(rel) != OWN_LOG else None
        if line is None:
            continue
        kind, message = line
        reason = message if kind == "error" and message else f"{kind}: {message or 'no message'}"
        found.append(Failure(*ident, reason=reason, where=str(path)))
    return found


def run_failures(ctx: Context) -> list[Failure]:
    """The runs whose output records a failure (diverged, unreadable), not a failed job."""
    found = []
    for o in ctx.outcomes:
        if o.status != "failed" or (o.summary is None and "(log " in o.reason):
            continue  # a failed job's run: listed from its log
        stage = "baseline" if o.method.family == "baseline" else "simulate"
        js = run_json(ctx.results.layout, stage, o.subject, o.trial, o.method.key)
        method = "" if stage == "baseline" else o.method.key
        found.append(Failure(stage, o.subject, o.trial, method, o.reason, ctx.results.rel(js)))
    return found


def _order(f: Failure) -> tuple:
    rank = STAGE_ORDER.index(f.stage) if f.stage in STAGE_ORDER else len(STAGE_ORDER)
    return (rank, f.stage, f.subject, f.trial, f.method)


def failures(ctx: Context) -> list[Failure]:
    """Every failed job and failed run, in pipeline order, each once."""
    merged = {f.key: f for f in (*run_failures(ctx), *job_failures(ctx.results))}
    return sorted(merged.values(), key=_order)


def glance_items(ctx: Context) -> list[str]:
    """The glance's line about failures (none when nothing failed)."""
    found = failures(ctx)
    if not found and not ctx.partial:
        return []
    stages = ", ".join(dict.fromkeys(f.stage for f in found))
    text = f"{len(found)} job(s) or run(s) failed ({stages})" if found else "no failure found"
    if ctx.partial:
        text += "; the workflow stopped on a failure, this page shows what exists"
    return [line("failed", text=text)]


def section(ctx: Context) -> str:
    """The "What failed" section: the banner of a partial run and one row per failure."""
    found = failures(ctx)
    rows_html = ""
    if found:
        rows_html = table(["stage", "subject", "trial", "method / job", "reason", "log or output"],
                          rows(found), left=6, row_classes=["failed"] * len(found))  # fmt: skip
    return render("sections/failed.html", partial=ctx.partial, table=Markup(rows_html))


def rows(found: Sequence[Failure]) -> list[list[str | None]]:
    """The table rows (a dash where a field does not apply)."""
    return [
        [f.stage, f.subject or None, f.trial or None, f.method or None, f.reason, f.where]
        for f in found
    ]
