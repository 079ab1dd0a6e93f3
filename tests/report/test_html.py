"""Tests of the report's HTML helpers: the figure plan."""

from __future__ import annotations

from sts_pipeline.report.html import FigurePlan


def test_a_failing_figure_is_reported_not_fatal(tmp_path):
    plan = FigurePlan(tmp_path)
    good = plan.add("good.png", "a good one", lambda p: p.write_bytes(b"png"))
    bad = plan.add("bad.png", "a bad one", lambda p: 1 / 0)
    plan.run()
    page = plan.substitute(f"<main>{good}{bad}</main>")
    assert plan.failed == {"bad.png": "ZeroDivisionError: division by zero"}
    assert '<img src="figures/good.png"' in page
    assert "figure not available: ZeroDivisionError" in page and "bad.png" not in page
    assert "<!--FIG:" not in page
