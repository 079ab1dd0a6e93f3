"""`sts docs-tables` on the report fixture's results: write, rerun, check, catch an edit."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
from report_fixture import KNOWN_ANGLE_ERR_MAX_RAD, write_results_tree

from sts_pipeline import cli
from sts_pipeline.doctables.blocks import cells, find_blocks
from sts_pipeline.doctables.tables import prediction_table, summary_path
from sts_pipeline.report.collect import Results, SkipRegistry, collect
from sts_pipeline.report.summary import build_summary

REPO = Path(__file__).resolve().parents[2]
CONFIG = "config/ci.yaml"
PAGE = f"""# Results

Prose that interprets the table.

<!-- generated: ci-simulation config={CONFIG} subject=ci trial=trial02 -->
<!-- end generated -->

<!-- generated: ci-verdicts config={CONFIG} subject=ci trial=trial02 -->
<!-- end generated -->

<!-- generated: demo-simulation config=config/config.yaml subject=thesis trial=trial05 -->
| stays | as it is |
<!-- end generated -->
"""


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """The fixture tree with its summary.csv, tabulated by the report's own code (the
    page and figures are left out: they take most of `sts report`'s time)."""
    root = tmp_path_factory.mktemp("doctables")
    write_results_tree(root)
    collected = collect(Results(root / "results"), SkipRegistry.from_files(()))
    summary = build_summary(collected.subjects, collected.outcomes)
    (root / "results" / "report").mkdir()
    summary.to_csv(summary_path(root / "results"), index=False, float_format="%.9g")
    return root / "results"


def docs_tables(results, page, *extra):
    return cli.main(
        ["-q", "docs-tables", "--results", str(results), "--config", CONFIG, str(page), *extra]
    )


@pytest.fixture
def written(results, tmp_path):
    """A page whose CI blocks were written from the fixture's results."""
    page = tmp_path / "results.md"
    page.write_text(PAGE)
    assert docs_tables(results, page, "--commit", "abc1234") == 0
    return page


def simulation_rows(page):
    block = next(b for b in find_blocks(page.read_text()) if b.block_id == "ci-simulation")
    return {row[0]: row for row in cells(block.lines)[1:]}


def test_the_tables_hold_the_fixture_results(written):
    blocks = {b.block_id: b for b in find_blocks(written.read_text())}
    assert blocks["ci-simulation"].options["commit"] == "abc1234"
    assert blocks["ci-simulation"].options["config"] == CONFIG
    assert blocks["demo-simulation"].lines == ("| stays | as it is |",)  # another config
    rows = simulation_rows(written)
    inertia = next(r for name, r in rows.items() if "one (x, y, φ), inertia-weighted" in name)
    known = math.degrees(KNOWN_ANGLE_ERR_MAX_RAD["one_inertia_analytic"])
    assert float(inertia[2]) == pytest.approx(known, rel=1e-2)
    assert any(r[1] == "reference" for r in rows.values())  # the thesis rows follow
    assert "Prose that interprets the table." in written.read_text()


def test_a_second_run_changes_nothing(results, written):
    before = written.read_text()
    assert docs_tables(results, written, "--commit", "other") == 0
    assert written.read_text() == before


def test_check_passes_on_an_unedited_copy(results, written, capsys):
    assert docs_tables(results, written, "--check") == 0
    assert capsys.readouterr().out == ""


def test_check_fails_on_an_edited_figure(results, written, capsys):
    rows = simulation_rows(written)
    inertia = next(r for name, r in rows.items() if "one (x, y, φ), inertia-weighted" in name)
    edited = f"| {inertia[2]} |"
    wrong = f"| {float(inertia[2]) * 1.2:.3g} |"
    text = written.read_text()
    assert text.count(edited) >= 1
    written.write_text(text.replace(edited, wrong, 1))
    assert docs_tables(results, written, "--check") == 3
    out = capsys.readouterr().out
    assert "ci-simulation" in out and "max angle err [deg]" in out
    assert docs_tables(results, written, "--check", "--rel-tol", "0.5") == 0  # within 50 %


def test_check_fails_on_a_changed_verdict(results, written):
    text = written.read_text()
    written.write_text(text.replace("| implausible |", "| plausible |", 1))
    assert docs_tables(results, written, "--check") == 3


def test_no_block_of_the_config_is_bad_input(results, tmp_path, capsys):
    page = tmp_path / "other.md"
    page.write_text("# nothing generated here\n")
    assert docs_tables(results, page) == 2
    assert "no generated block with config=config/ci.yaml" in capsys.readouterr().err


def test_a_trial_without_runs_is_bad_input_and_the_page_is_kept(results, tmp_path, capsys):
    page = tmp_path / "results.md"
    page.write_text(PAGE.replace("trial=trial02", "trial=trial99"))
    assert docs_tables(results, page) == 2
    assert "no run of subject ci trial trial99" in capsys.readouterr().err
    assert page.read_text() == PAGE.replace("trial=trial02", "trial=trial99")


def test_prediction_table_from_the_medians(tmp_path):
    medians = {"joint_rms_mean_rad": math.radians(11.6), "seat_off_abs_err_s": 0.12}
    path = tmp_path / "predict" / "validation.json"
    path.parent.mkdir()
    none = {"joint_rms_mean_rad": None, "n": 0}  # e.g. no baseline run: no row
    path.write_text(json.dumps({"n_groups": 6, "n_rises": 21,
                                "medians": {"predicted": medians, "baseline": none}}))  # fmt: skip
    table = prediction_table(tmp_path, {})
    assert table.header[0] == "method (6 subjects, 21 rises)"
    assert [r[0] for r in table.rows] == ["prediction"]
    row = dict(zip(table.header, table.rows[0], strict=True))
    assert row["joint RMS [deg]"] == "11.6"
    assert row["seat-off err [s]"] == "0.12"
    assert row["head path [mm]"] == "–"


def test_every_table_of_results_md_says_where_its_figures_come_from():
    """docs/results.md: each table is generated, hand-typed (with date and commit) or a
    timing: the comment line right above it says which."""
    lines = (REPO / "docs" / "results.md").read_text().split("\n")
    unmarked = []
    for i, line in enumerate(lines):
        if line.startswith("|") and not lines[i - 1].startswith("|"):
            above = lines[i - 1]
            ok = above.startswith(("<!-- generated: ", "<!-- timing: ")) or re.match(
                r"<!-- hand-typed \d{4}-\d\d-\d\d at [0-9a-f]{7}: ", above
            )
            if not ok:
                unmarked.append(f"line {i + 1}: {line[:60]}")
    assert unmarked == []


def test_markers_name_the_commit_that_made_the_results(results, tmp_path):
    """Without --commit a rewritten marker takes the results' own commit (their report's
    complete.json), not the checkout's: a tree made by other code says so."""
    complete = results / "report" / "complete.json"
    page = tmp_path / "results.md"
    page.write_text(PAGE)
    try:
        complete.write_text('{"complete": true, "source_commit": "feed123-dirty"}')
        assert docs_tables(results, page) == 0
    finally:
        complete.unlink()
    blocks = {b.block_id: b for b in find_blocks(page.read_text())}
    assert blocks["ci-simulation"].options["commit"] == "feed123-dirty"
