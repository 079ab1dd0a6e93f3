"""The two verdicts from the judge to summary.csv and the page (issue 29, item 1).

Runs of the fixture tree (tests/report_fixture.py) are judged by ``sts_pipeline.verdict``
against the fixture's own measured rise, changed where the case needs it, and their JSONs
carry the judgement as ``sts simulate`` writes it: a run whose reference itself extends
the hip past the -20 deg limit is not impossible for it, a run with a worst hip error over
the reproduce threshold is not green; summary.csv and the glance carry both verdicts,
the table cell is short and the full reasons are in the footnotes.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from report_fixture import write_results_tree

from sts_pipeline import cli
from sts_pipeline.metrics import joint_angle_errors
from sts_pipeline.report.summary import VERDICT_COLUMNS
from sts_pipeline.verdict import VerdictLimits, judge

DOCS = Path(__file__).parents[2] / "docs" / "report.md"
MASS_KG = 48.0  # the fixture subject


def _reference(root: Path) -> np.ndarray:
    sag = pd.read_parquet(root / "results" / "sagittal" / "ci" / "trial02.parquet")
    return sag[[f"phi{i}_rad" for i in range(1, 5)]].to_numpy(dtype=float)


def _standing_ramp(n: int, deg: float) -> np.ndarray:
    """0 until two thirds of the trial, then rising smoothly to ``deg`` [rad]."""
    s = np.clip((np.arange(n) / (n - 1) - 2 / 3) * 3, 0.0, 1.0)
    return math.radians(deg) * (3 * s**2 - 2 * s**3)


def _bump(n: int, deg: float) -> np.ndarray:
    """A half-sine of ``deg`` over the trial [rad]."""
    return math.radians(deg) * np.sin(np.pi * np.arange(n) / (n - 1))


def _judge_into(json_path: Path, q: np.ndarray, q_ref: np.ndarray) -> dict:
    """Judge run ``q`` against ``q_ref`` and write the judgement into the run's JSON."""
    metrics = joint_angle_errors(q, q_ref)
    verdict = judge(metrics, limits=VerdictLimits(), body_mass_kg=MASS_KG)
    data = json.loads(json_path.read_text())
    data["metrics"].update(metrics)
    data.update(verdict.to_json_dict())
    json_path.write_text(json.dumps(data))
    return verdict.to_json_dict()


@pytest.fixture(scope="module")
def judged(tmp_path_factory):
    root = tmp_path_factory.mktemp("verdicts")
    write_results_tree(root)
    q_ref = _reference(root)
    n = len(q_ref)
    runs = root / "results" / "simulate" / "ci" / "trial02"
    # the person leans back standing: the measured hip reaches -22 deg (past -20)
    leaning = q_ref.copy()
    leaning[:, 3] += _standing_ramp(n, 22.0)
    accurate = leaning.copy()
    accurate[:, 3] += _standing_ramp(n, 1.0)  # the run: 1 deg further, -23 deg
    near = _judge_into(runs / "one_inertia_analytic.json", accurate, leaning)
    # a run 12 deg off at the hip mid-rise, within every limit of the possible
    off = q_ref.copy()
    off[:, 3] -= _bump(n, 12.0)
    far = _judge_into(runs / "two_general_analytic.json", off, q_ref)
    out = root / "results" / "report"
    argv = ["-q", "report", "--results", str(root / "results"), "--out", str(out),
            "--skipped", str(root / "skipped.json"), "--logs", str(root / "none")]  # fmt: skip
    rc = cli.main(argv)
    assert rc == 0
    csv = pd.read_csv(out / "summary.csv", keep_default_na=False)
    rows = {r["controller"] if r["method"] != "osc" else f"{r['approach']}_{r['posture']}": r
            for r in csv[csv["trial"] == "trial02"].to_dict("records")}  # fmt: skip
    return {"near": near, "far": far, "rows": rows, "page": (out / "index.html").read_text()}


def test_a_run_whose_reference_itself_passes_the_hip_limit_is_not_impossible(judged):
    """On the old absolute limit this run was 'implausible': hip -23.0 deg < -20 deg."""
    assert judged["near"]["verdict_possible"] == "possible", judged["near"]
    row = judged["rows"]["one_inertia"]
    assert (row["verdict"], row["verdict_possible"], row["verdict_reproduces"]) == (
        "plausible", "possible", "reproduces",
    )  # fmt: skip
    assert float(row["hip_angle_min_rad"]) == pytest.approx(math.radians(-23.0), abs=1e-3)


def test_a_worst_joint_angle_error_over_the_threshold_is_not_green(judged):
    row = judged["rows"]["two_general"]
    assert (row["verdict"], row["verdict_possible"], row["verdict_reproduces"]) == (
        "implausible", "possible", "deviates",
    )  # fmt: skip
    assert row["verdict_reproduces_reasons"] == "hip angle error up to 12.0 deg (limit 10 deg)"
    page = judged["page"]
    # the glance line is red and names both verdicts; no cell of the row is green
    line = re.search(r'<li class="(\w+)"><b>OSC approach two[^<]*general[^<]*</b>.*?</li>', page)
    assert line is not None and line.group(1) == "implausible"
    assert "possible ✔, deviates ✘ (hip angle error up to 12.0 deg)" in line.group(0)
    for tr in re.findall(r"<tr[^>]*>(?:(?!</tr>).)*approach two[^<]*general(?:(?!</tr>).)*</tr>",
                         page):  # fmt: skip
        assert 'class="good' not in tr


def test_verdict_cells_are_short_and_the_full_reasons_are_footnotes(judged):
    page = judged["page"]
    cell = re.search(r'<td class="implausible l">((?:(?!</td>).)*deviates(?:(?!</td>).)*)</td>',
                     page)  # fmt: skip
    assert cell is not None
    shown = re.sub(r"<[^>]+>", " ", cell.group(1))
    assert "limit" not in shown  # the limit is in the footnote, not the cell
    note = re.search(r'href="#(why-c\d+)"', cell.group(1)) or re.search(
        r'href="#(why-g\d+)"', cell.group(1)
    )
    assert note is not None
    full = re.search(rf'<li id="{note.group(1)}">(.*?)</li>', page)
    assert full is not None and "hip angle error up to 12.0 deg (limit 10 deg)" in full.group(1)


def test_a_verdict_cell_as_the_page_writes_it():
    """The cells' macros (templates/cells.html) write what the Python strings wrote before:
    escaped as ``esc`` escapes (``&#x27;``), the footnote link after the last line."""
    from sts_pipeline.report.html import table, verdict_cell

    def td(row, note=None):
        return re.search(r"<td[^>]*>(.*)</td>", table(["v"], [[verdict_cell(row, note, "c")]]))[1]

    both = {"verdict": "implausible", "verdict_possible": "possible",
            "verdict_reproduces": "deviates", "verdict_reasons": "x",
            "verdict_reproduces_reasons": "hip <angle> 12.0 deg (limit 10 deg); b"}  # fmt: skip
    note = '<a class="note" href="#why-c3">[3]</a>'
    assert (
        td(both, 3)
        == f"<b>implausible</b><br>✔ possible<br>✘ deviates: hip &lt;angle&gt; 12.0 deg +1 {note}"
    )
    failed = {"verdict": "failed", "verdict_reasons": "solver 'x' & y"}
    assert td(failed) == '<b>failed</b><br><span class="muted">solver &#x27;x&#x27; &amp; y</span>'
    assert verdict_cell({"verdict": ""}) == "–" and verdict_cell({"status": "reference"}) == ""


def test_the_verdict_columns_are_in_summary_csv_and_documented():
    """Every verdict column of summary.csv is named in docs/report.md's summary.csv section."""
    text = DOCS.read_text()
    section = text[text.index("## summary.csv") : text.index("## Joint angles")]
    named = {"verdict", "verdict_possible", "verdict_reproduces", "verdict_possible_reasons",
             "verdict_reproduces_reasons"}  # fmt: skip
    assert set(VERDICT_COLUMNS) >= named
    for column in VERDICT_COLUMNS:
        assert f"`{column}`" in section, column


def test_the_glance_says_whether_the_prediction_beats_the_naive_predictor(tmp_path):
    """The demo's numbers (23.2 deg against 7.7 deg) give a red line with the gap; a
    prediction that beats the naive predictor says by how much, not in red."""
    from sts_pipeline.report.collect import Results
    from sts_pipeline.report.prediction import glance_items

    class _Context:
        def __init__(self, root):
            self.results = Results(root)

    lines = {}
    for name, ours in (("loses", 23.2), ("wins", 5.2)):
        ctx = _Context(tmp_path / name)
        path = ctx.results.layout.validation().with_suffix(".json")
        path.parent.mkdir(parents=True)
        medians = {"predicted": {"joint_rms_mean_rad": math.radians(ours)},
                   "naive": {"joint_rms_mean_rad": math.radians(7.7)}}  # fmt: skip
        path.write_text(json.dumps({"medians": medians, "n_groups": 3}))
        (lines[name],) = glance_items(ctx)
    assert lines["loses"].startswith('<li class="warn">')
    assert "median joint RMS 23.2 deg" in lines["loses"]
    assert "does not beat the naive predictor" in lines["loses"]
    assert "7.7 deg): 15.5 deg worse, 3.01 x its error" in lines["loses"]
    assert lines["wins"].startswith("<li>") and "by 2.5 deg" in lines["wins"]
    assert glance_items(_Context(tmp_path / "none")) == []  # no validation: no line
