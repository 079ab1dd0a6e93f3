"""The measurement, contact, invdyn, opensim-check and moco table kinds: known figures from a
tree with known errors (truth_tree.py), and `--check` failing on an edited figure of each of
docs/results.md's CI tables (issue 33)."""

from __future__ import annotations

import math
import os
import re
import shutil
from pathlib import Path

import pytest
from truth_tree import (
    HAT_MASS_ERR,
    PHI_RMS_RAD,
    SEAT_OFF_ERR_S,
    SHANK_ERR_M,
    TAU_OFFSET_NM,
    write_truth_tree,
)

from sts_pipeline import cli
from sts_pipeline.doctables.blocks import NUMBER, cells, find_blocks, last_digit_unit, marker
from sts_pipeline.doctables.kinds import BUILDERS

REPO = Path(__file__).resolve().parents[2]
CONFIG = "config/ci.yaml"
NEW_KINDS = ("measurement", "contact", "invdyn", "opensim-check", "moco")
E2E_CONFIG = os.environ.get("STS_E2E_CONFIG")


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    return write_truth_tree(tmp_path_factory.mktemp("truth_tree"))


def row_of(kind, tree):
    res, raw = tree
    table = BUILDERS[kind](res, {"synth": str(raw / "ci")})
    (row,) = table.rows
    return dict(zip(table.header, row, strict=True))


def test_measurement_figures_are_the_known_errors(tree):
    row = row_of("measurement", tree)
    assert row["subject (trials)"] == "ci (1)"
    shank, thigh, hat = row["shank / thigh / HAT − truth [mm]"].split(" / ")
    assert float(shank) == pytest.approx(1e3 * SHANK_ERR_M) and float(thigh) == float(hat) == 0
    assert float(row["mass − truth, largest [%]"]) == pytest.approx(100 * HAT_MASS_ERR)
    phi = f"{math.degrees(PHI_RMS_RAD):.2g}"  # printed with 2 significant digits
    assert row["link-angle RMS φ1/φ2/φ3/φ4, worst trial [deg]"] == "/".join([phi] * 4)
    assert float(row["seat-off − truth [ms]"]) == pytest.approx(1e3 * SEAT_OFF_ERR_S)
    assert row["b_x / b_y [m] (truth)"] == "0.3156 / 0.0403 (0.3156 / 0.0403)"


def test_invdyn_figures_are_the_known_offsets(tree):
    row = row_of("invdyn", tree)
    top = [float(v) for v in row["top-down − truth, hip/knee/ankle/toe [N m/side]"].split("/")]
    assert top == pytest.approx([TAU_OFFSET_NM] * 4)  # the toe's truth is the raw truth's
    reported = [float(v) for v in row["reported − truth, hip/knee/ankle"].split("/")]
    assert reported == pytest.approx([2 * TAU_OFFSET_NM] * 3)
    assert row["bottom-up − top-down, knee/ankle"] == "0.71/1.02"
    assert row["whole-body residual [% BW]"] == "0.61"


def test_contact_opensim_and_moco_figures_come_from_their_files(tree):
    contact = row_of("contact", tree)
    assert contact["Gaussian R² v / h"] == "1.0000 / 0.9949"
    assert contact["Kelvin-Voigt vertical μ1 / μ2 [N], c [N s/m]"] == "333 / 105, 683"
    assert contact["seat - plate COP, seated [mm]"] == "7.3"
    check = row_of("opensim-check", tree)
    assert check["Tool − invdyn, max interior [N m]"] == "0.0019"  # the worst coordinate
    assert check["max, all frames"] == "0.38"
    moco = row_of("moco", tree)
    assert moco["link-angle err max [deg]"] == f"{math.degrees(3.5e-4):.3g}"
    assert moco["τ − invdyn max toe/ankle/knee/hip [N m/side]"] == "7.96/7.56/5.69/3.88"
    assert moco["OSC same window: link-angle err max [deg], head err max [mm]"] == "6.16, 0.00011"


def test_a_missing_synth_folder_is_bad_input(tree, tmp_path, capsys):
    res, _ = tree
    page = tmp_path / "p.md"
    page.write_text(f"<!-- generated: ci-measurement config={CONFIG} synth=ci -->\n"
                    "<!-- end generated -->\n")  # fmt: skip
    argv = ["-q", "docs-tables", "--results", str(res), "--raw", str(tmp_path / "none"),
            "--config", CONFIG, str(page)]  # fmt: skip
    assert cli.main(argv) == 2
    assert "sts synth" in capsys.readouterr().err


# ---------------------------------------------------- the CI tables of docs/results.md
def ci_blocks(text: str):
    """docs/results.md's CI blocks of the new kinds."""
    blocks = find_blocks(text)
    return [b for b in blocks if b.options.get("config") == CONFIG and b.kind in NEW_KINDS]


def check(results: Path, raw: Path, page: Path, *extra: str) -> int:
    argv = ["-q", "docs-tables", "--check", "--results", str(results), "--raw", str(raw),
            "--config", CONFIG, str(page), *extra]  # fmt: skip
    return cli.main(argv)


def first_figure(block) -> tuple[int, int, str]:
    """The page line of a block's first row, the column and the first nonzero number of
    that row after the row's name."""
    row = cells([block.lines[2]])[0]  # header, separator, first row
    for column, cell_text in enumerate(row[1:], start=1):
        for token in NUMBER.findall(cell_text):
            if float(token) != 0:
                return block.begin + 3, column, token
    raise AssertionError(f"{block.block_id}: no figure in its first row")


def edited(text: str, where: tuple[int, int, str], delta: float) -> str:
    """The page with that number of that cell moved by ``delta``."""
    line, column, token = where
    lines = text.split("\n")
    parts = lines[line].split("|")  # parts[0] is the text before the first pipe
    new = f"{float(token) + delta:.6g}"
    parts[column + 1] = re.sub(
        rf"(?<![\d.]){re.escape(token)}(?!\d)", new, parts[column + 1], count=1
    )
    lines[line] = "|".join(parts)
    assert lines[line] != text.split("\n")[line]
    return "\n".join(lines)


def assert_each_edit_is_caught(results: Path, raw: Path, page: Path, capsys) -> None:
    """Every CI block of the new kinds: a figure 20 % off (at least 3 units of its last
    printed digit) fails `--check` (exit 3, the block named), passes under a tolerance of
    that size, and the same figure one unit of its last digit off passes."""
    text = page.read_text()
    blocks = ci_blocks(text)
    assert sorted(b.kind for b in blocks) == sorted(NEW_KINDS)
    assert check(results, raw, page) == 0
    assert capsys.readouterr().out == ""
    for block in blocks:
        where = first_figure(block)
        value, unit = float(where[2]), last_digit_unit(where[2])
        wrong = max(0.2 * abs(value), 3 * unit)
        page.write_text(edited(text, where, wrong))
        assert check(results, raw, page) == 3, block.block_id
        assert f"{block.block_id}:" in capsys.readouterr().out
        loose = f"{1.01 * wrong / (abs(value) + wrong):.4g}"
        assert check(results, raw, page, "--rel-tol", loose) == 0, block.block_id
        page.write_text(edited(text, where, unit))
        assert check(results, raw, page) == 0, block.block_id
        capsys.readouterr()
    page.write_text(text)


def test_an_edited_figure_of_each_ci_table_fails_the_check(tree, tmp_path, capsys):
    """docs/results.md's own CI markers, written from the known tree."""
    res, raw = tree
    text = (REPO / "docs" / "results.md").read_text()
    head = "\n\n".join(f"{marker(b.block_id, b.options)}\n<!-- end generated -->"
                       for b in ci_blocks(text))  # fmt: skip
    page = tmp_path / "results.md"
    page.write_text(f"# CI\n\n{head}\n")
    assert cli.main(["-q", "docs-tables", "--results", str(res), "--raw", str(raw),
                     "--config", CONFIG, str(page)]) == 0  # fmt: skip
    assert_each_edit_is_caught(res, raw, page, capsys)


@pytest.mark.skipif(
    E2E_CONFIG != CONFIG, reason="needs the CI cohort's run (make e2e sets STS_E2E_CONFIG)"
)
def test_the_committed_ci_tables_against_the_ci_run(tmp_path, capsys):
    """After `make e2e`: the committed page agrees with results/ci, and an edited figure of
    each CI table of the new kinds is caught."""
    page = tmp_path / "results.md"
    shutil.copy(REPO / "docs" / "results.md", page)
    assert_each_edit_is_caught(REPO / "results" / "ci", REPO / "raw", page, capsys)
