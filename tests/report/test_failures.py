"""The "What failed" list: failed jobs from their logs, failed runs from their JSON, once each."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from sts_pipeline.methods import simulate_method
from sts_pipeline.report.collect import Collected, Outcome, Results, SkipRegistry
from sts_pipeline.report.context import Context
from sts_pipeline.report.failures import failures, glance_items, section
from sts_pipeline.report.html import FigurePlan


def _log(logs: Path, rel: str, *lines: str) -> Path:
    path = logs / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(["12:00:00 INFO starting", *lines]) + "\n")
    return path


def _context(tmp: Path, outcomes=(), *, partial: bool = False) -> Context:
    results = Results(tmp / "results", logs=tmp / "results" / "logs")
    collected = Collected(results, SkipRegistry(), [], list(outcomes))
    return Context(collected, pd.DataFrame(), FigurePlan(tmp / "fig"), partial=partial)


def test_failed_jobs_come_from_their_error_lines_in_pipeline_order(tmp_path):
    logs = tmp_path / "results" / "logs"
    _log(logs, "simulate/s1/t2/one_none_analytic.log", "sts simulate: error: singular J")
    _log(logs, "predict/template.log", "sts template: error: --rise: needs two subjects")
    _log(logs, "ingest/s1/t2.log", "sts ingest: error: raw/t2.c3d: truncated c3d file")
    _log(logs, "model/s1.log", "sts model: interrupted")
    _log(logs, "ingest/s1/t1.log", "12:00:01 INFO wrote markers.parquet")  # succeeded
    _log(logs, "report.log", "sts report: error: an older report failed")  # the report's own
    found = failures(_context(tmp_path))
    assert [(f.stage, f.subject, f.trial, f.method, f.reason) for f in found] == [
        ("ingest", "s1", "t2", "", "raw/t2.c3d: truncated c3d file"),
        ("model", "s1", "", "", "interrupted: no message"),
        ("simulate", "s1", "t2", "one_none_analytic", "singular J"),
        ("predict", "", "", "template", "--rise: needs two subjects"),
    ]
    assert found[0].where == str(logs / "ingest/s1/t2.log")


def test_a_recorded_failure_is_listed_once_and_a_log_failure_not_twice(tmp_path):
    logs = tmp_path / "results" / "logs"
    _log(logs, "simulate/s1/t1/one_none_analytic.log", "sts simulate: error: diverged")
    diverged = Outcome(
        "s1", "t1", simulate_method("two", "inertia", "analytic"), "failed",
        "diverged at t = 1.234 s (joint rate above the limit)", {"success": False}, None,
    )  # fmt: skip
    from_log = Outcome(
        "s1", "t1", simulate_method("one", "none", "analytic"), "failed",
        "simulate error: diverged (log x)", None, None,
    )  # fmt: skip
    found = failures(_context(tmp_path, [diverged, from_log]))
    assert [(f.method, f.reason) for f in found] == [
        ("one_none_analytic", "diverged"),
        ("two_inertia_analytic", "diverged at t = 1.234 s (joint rate above the limit)"),
    ]
    assert found[1].where == "simulate/s1/t1/two_inertia_analytic.json"


def test_the_glance_and_section_say_what_failed_or_that_nothing_did(tmp_path):
    ctx = _context(tmp_path)
    assert glance_items(ctx) == []
    assert "Nothing failed" in section(ctx) and "did not finish" not in section(ctx)
    _log(tmp_path / "results" / "logs", "invdyn/s1/t1.log", "sts invdyn: error: <no chair>")
    ctx = _context(tmp_path, partial=True)
    (line,) = glance_items(ctx)
    assert "1 job(s) or run(s) failed (invdyn)" in line and "stopped on a failure" in line
    html = section(ctx)
    assert "did not finish" in html and "&lt;no chair&gt;" in html and "<no chair>" not in html
    assert html.count('<tr class="failed">') == 1
