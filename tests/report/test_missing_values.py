"""No missing value leaks into the page as "nan", "NaN" or "None" (issue 29, item 5).

The page is rendered from the fixture tree (tests/report_fixture.py: a subject with
everything, one without a chair plate, skipped runs) and once more with subject ``ci``
identified (tests/body_fixture.py); its text outside ``<script>``/``<style>`` and URLs
is searched word by word. The cell helpers are checked on the missing values pandas
produces (NaN, pd.NA, None, NaN strings read back from CSV).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from body_fixture import add_identified_body
from page_words import missing_words
from report_fixture import write_results_tree

from sts_pipeline.report.build import build_report
from sts_pipeline.report.html import cell_text, comparison_table_html, fmt, table, verdict_cell
from sts_pipeline.report.summary import thesis_rows


def test_the_search_finds_what_it_is_for():
    assert missing_words("<td>thesis</td><td>nan</td>")
    assert missing_words("<p>value: None</p>") and missing_words("<td>1 / NaN</td>")
    assert not missing_words('<script>var x = NaN;</script><img src="nan.png"><p>none 2 mm</p>')
    assert not missing_words("<p>financial nano Nancy</p>")


@pytest.fixture(scope="module", params=["plain", "identified"])
def page(request, tmp_path_factory):
    root = tmp_path_factory.mktemp(f"nan_{request.param}")
    write_results_tree(root)
    res = root / "results"
    if request.param == "identified":
        add_identified_body(res, used=True)
    out = root / "report"
    _, failed = build_report(results=res, out=out, skipped_files=[root / "skipped.json"])
    assert not failed
    return (out / "index.html").read_text(encoding="utf-8")


def test_the_rendered_report_has_no_nan_or_none(page):
    assert "thesis: Bezier baseline" in page  # the thesis reference rows are on the page
    found = missing_words(page)
    assert not found, found


@pytest.mark.parametrize("missing", [None, math.nan, np.float32("nan"), pd.NA, np.nan])
def test_cells_render_a_missing_value_as_a_dash(missing):
    assert fmt(missing) == "–"
    assert cell_text(missing) == ""
    assert not missing_words(table(["a", "b"], [["x", missing]]))


def test_text_keeps_real_values():
    assert cell_text("ci") == "ci" and cell_text(0) == "0" and cell_text(2.5) == "2.5"
    assert cell_text("") == ""


def test_thesis_rows_read_from_csv_give_no_nan_in_the_comparison_table(tmp_path):
    # pandas 3 reads an empty string column back as NaN (its missing string)
    path = tmp_path / "summary.csv"
    pd.DataFrame(thesis_rows()).to_csv(path, index=False)
    back = pd.read_csv(path)
    assert back["subject"].isna().all()  # the case the report has to survive
    page = comparison_table_html(back)
    assert page.count("thesis: ") == len(thesis_rows())
    assert not missing_words(page), missing_words(page)
    for row in back.to_dict("records"):
        assert not missing_words(table(["verdict"], [[verdict_cell(row)]]))
