"""The knee-strength sweep on the page: rows and the curve (Agg backend)."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import pandas as pd

from sts_pipeline.io.layout import summary_path
from sts_pipeline.report.collect import Results
from sts_pipeline.report.whatif import RULES, _row, consistency_html, section, sweep_curve


def _sweep() -> pd.DataFrame:
    nan = math.nan
    return pd.DataFrame({
        "knee_strength": [0.05, 0.15, 0.5],
        "knee_limit_Nm_per_side": [8.0, 24.0, 80.0],
        "success": [False, True, True],
        "stands": [False, True, True],
        "head_lag_max_m": [nan, 0.0049, 0.0002],
        "peak_knee_torque_Nm_per_side": [nan, 24.0, 31.7],
        "n_bound_active": [nan, 612.0, 0.0],
        "n_level1": [nan, 417.0, 0.0],
        "wall_time_s": [3.0, 2.0, 1.0],
        "message": ["diverged at 1.2 s", "", ""],  # text, as sts whatif writes it
    })  # fmt: skip


class _Context:
    """What ``section`` uses of a report Context: the results tree, one simulated trial."""

    def __init__(self, root):
        self.results = Results(root)

    def simulated_trials(self):
        yield SimpleNamespace(name="ci", model={"mass_kg": 60.0}, settings={}), "trial02", None

    def fig(self, name, caption, func):
        return f"<figure>{name}</figure>"


def _context(tmp_path, block: dict | None) -> _Context:
    """A results tree with the sweep table and its JSON (``block`` as its ``consistency``)."""
    ctx = _Context(tmp_path / "results")
    file = ctx.results.layout.whatif("ci", "trial02")
    file.parent.mkdir(parents=True)
    _sweep().to_parquet(file)
    summary = {"n_stands": 2} if block is None else {"n_stands": 2, "consistency": block}
    summary_path(file).write_text(json.dumps(summary))
    return ctx


def test_rows_say_what_happened_at_each_strength():
    rows = [_row(r) for _, r in _sweep().iterrows()]
    assert [r[2] for r in rows] == ["diverged", "stands", "stands"]
    assert rows[0][3] == "–" and rows[0][5] == "–"  # a diverged run has no lag, no counts
    assert rows[1][3] == "4.9" and rows[1][5] == "612"


def test_sweep_curve_is_drawn(tmp_path):
    out = tmp_path / "whatif.png"
    sweep_curve(_sweep(), out)
    assert out.stat().st_size > 10_000


def _block(**broken: bool) -> dict:
    """A ``consistency`` block as ``sweep_consistency`` writes it, with the given checks."""
    checks = {name: True for name in RULES} | broken
    bad = [k for k, v in checks.items() if not v]
    return {**checks, "consistent": not bad, "inconsistent": bad}


def test_an_inconsistent_sweep_is_a_warning_naming_the_check_and_its_rule():
    html = consistency_html(_block(peak_knee_torque_with_strength=False))
    assert html.startswith('<div class="warn">') and "Inconsistent sweep" in html
    assert "on 1 check " in html
    assert "<code>peak_knee_torque_with_strength</code>" in html
    assert "must not rise when the knee strength falls" in html
    assert "head_lag_falls_with_strength" not in html  # a passed check is not listed


def test_a_consistent_sweep_is_one_line():
    html = consistency_html(_block())
    assert html.startswith("<p>") and html.count("<p>") == 1
    assert "warn" not in html and "on all 6 checks" in html


def test_a_sweep_json_without_the_block_says_nothing():
    assert consistency_html(None) == "" and consistency_html({}) == ""


def test_the_section_reads_the_block_from_the_sweep_json(tmp_path):
    ctx = _context(tmp_path, _block(stands_with_strength=False, success_with_strength=False))
    html = section(ctx)
    assert "Inconsistent sweep" in html and "on 2 checks" in html
    assert "<code>stands_with_strength</code>" in html
    assert "<code>success_with_strength</code>" in html
    assert "must not stop standing" in html and "<table" in html


def test_the_section_of_an_old_sweep_json_has_no_consistency_text(tmp_path):
    html = section(_context(tmp_path, None))
    assert "knee-strength sweep" in html and "<table" in html
    assert "onsisten" not in html
