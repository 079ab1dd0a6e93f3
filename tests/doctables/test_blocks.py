"""Generated blocks: parsing, rendering, the tolerance of a comparison."""

from __future__ import annotations

import pytest

from sts_pipeline.doctables.blocks import (
    BlockError,
    cells_agree,
    differences,
    find_blocks,
    last_digit_unit,
    marker,
    numbers_agree,
    render,
    replace_blocks,
)
from sts_pipeline.doctables.tables import Table

PAGE = """# page
text
<!-- generated: demo-simulation config=config/config.yaml subject=thesis trial=trial05 -->
| a | b |
|---|---|
| x | 1.50 |
<!-- end generated -->
more text
"""


def test_find_blocks_reads_id_kind_options_and_lines():
    (block,) = find_blocks(PAGE)
    assert block.block_id == "demo-simulation"
    assert block.kind == "simulation"
    assert block.options == {
        "config": "config/config.yaml",
        "subject": "thesis",
        "trial": "trial05",
    }
    assert block.builder_options == {"subject": "thesis", "trial": "trial05"}
    assert block.lines == ("| a | b |", "|---|---|", "| x | 1.50 |")


@pytest.mark.parametrize(
    "page",
    [
        "<!-- generated: demo-simulation config=c -->\n| a |\n",
        "| a |\n<!-- end generated -->\n",
        "<!-- generated: a-b config=c -->\n<!-- generated: a-c config=c -->\n",
    ],
)
def test_unbalanced_markers_are_refused(page):
    with pytest.raises(BlockError, match="line"):
        find_blocks(page)


def test_replace_keeps_the_text_around_the_block():
    (block,) = find_blocks(PAGE)
    table = Table(("a", "b"), (("y", "2"),), ())
    head = marker(block.block_id, {**block.options, "commit": "abc1234"})
    out = replace_blocks(PAGE, {block.begin: (head, render(table))})
    assert out.startswith("# page\ntext\n<!-- generated: demo-simulation config=config/config")
    assert "commit=abc1234 -->\n| a | b |\n|---|---|\n| y | 2 |\n<!-- end generated -->\n" in out
    assert out.endswith("more text\n")
    assert find_blocks(out)[0].options["commit"] == "abc1234"


def test_render_escapes_pipes_and_folds_whitespace():
    lines = render(Table(("a|b",), (("x\n y",),), ()))
    assert lines == ["| a\\|b |", "|---|", "| x y |"]


@pytest.mark.parametrize(
    "token, unit", [("5.36", 0.01), ("64", 1.0), ("2.6e-05", 1e-6), ("0.000733", 1e-6)]
)
def test_last_digit_unit(token, unit):
    assert last_digit_unit(token) == pytest.approx(unit)


def test_numbers_agree_within_relative_tolerance_or_last_digit():
    assert numbers_agree("100", "100.9", 0.01)  # 0.9 % off
    assert not numbers_agree("100", "102", 0.01)
    assert numbers_agree("5.36", "5.37", 0.0)  # one unit of the last digit
    assert not numbers_agree("5.36", "5.38", 0.0)
    assert not numbers_agree("5.36", "6.40", 0.01)  # the stale figure


def test_cells_compare_text_exactly_and_numbers_with_tolerance():
    assert cells_agree("64/33/48", "64.2/33/48", 0.01)
    assert not cells_agree("64/33/48", "40/29/20", 0.01)
    assert not cells_agree("ok", "failed", 0.01)
    assert not cells_agree("knee -7.5 deg", "hip -7.5 deg", 0.01)
    assert not cells_agree("1/2", "1/2/3", 0.01)


def test_differences_name_row_and_column():
    old = ["| run | err |", "|---|---|", "| a | 5.36 |", "| b | 1.00 |"]
    new = ["| run | err |", "|---|---|", "| a | 6.40 |", "| b | 1.00 |"]
    assert list(differences(old, old)) == []
    (line,) = differences(old, new)
    assert line == "row 1 'a', column 'err': docs '5.36', results '6.40'"
    assert "rows" in next(differences(old, new[:3]))
