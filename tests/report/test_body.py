"""The body in the report (issue 26, items 2-3): the Body block per subject, the headline
route difference judged out of sample, the mass check's reason, and old JSONs.

Fixture: tests/report_fixture.py with subject ``ci`` identified (tests/body_fixture.py), or
fallen back to the table; the plain fixture is the old JSONs (no identification, no
out-of-sample block, no ``body`` in the invdyn JSON).
"""

from __future__ import annotations

import re

import pytest
from body_fixture import (
    IN_SAMPLE_NM,
    STANDARD_ERRORS,
    TABLE_VALUES,
    VALUES,
    add_identified_body,
    mass_check,
    rise_rms,
)
from report_fixture import write_results_tree

from sts_pipeline.report.body import IN_SAMPLE_NOTE, QUANTITIES, headline, subject_html
from sts_pipeline.report.build import build_report
from sts_pipeline.report.checks import mass_html, mass_text
from sts_pipeline.report.collect import SubjectData
from sts_pipeline.report.html import fmt

JOINTS = ("hip", "knee", "ankle")


def _build(root, used: bool | None) -> dict:
    write_results_tree(root)
    res = root / "results"
    if used is not None:
        add_identified_body(res, used=used)
    out = root / "report"
    _, failed = build_report(results=res, out=out)
    assert not failed
    return {"html": (out / "index.html").read_text(), "out": out}


@pytest.fixture(scope="module")
def identified(tmp_path_factory):
    return _build(tmp_path_factory.mktemp("identified"), used=True)


@pytest.fixture(scope="module")
def fallback(tmp_path_factory):
    return _build(tmp_path_factory.mktemp("fallback"), used=False)


def _section(html: str, sid: str) -> str:
    return re.search(rf'<section id="{sid}">(.*?)</section>', html, re.S).group(1)


def _headline_rows(html: str) -> dict[str, list[tuple[str, str]]]:
    inv = _section(html, "invdyn")
    head = inv.split("(headline)")[1].split("</table>")[0]
    rows = {}
    for where, row in re.findall(r"<tr[^>]*><td[^>]*>(ci / trial0\d)</td>(.*?)</tr>", head, re.S):
        rows[where] = re.findall(r'<td class="([^"]*)">(.*?)</td>', row)
    return rows


def test_body_block_shows_identified_values_beside_the_table(identified):
    data = _section(identified["html"], "data")
    block = data.split("<h4>Body of ci</h4>")[1].split("<h4>")[0]
    assert "Body used: <b>identified</b>" in block
    assert "identified ± standard error" in block and "table (de_leva)" in block
    for key, label, _unit in QUANTITIES:
        cells = re.search(rf"<td[^>]*>{re.escape(label)} \[[^]]*\]</td>(.*?)</tr>", block)
        assert cells, label
        got = re.findall(r"<td[^>]*>(.*?)</td>", cells.group(1))
        v, t = VALUES[key], TABLE_VALUES[key]
        want = fmt(v) + (f" ± {fmt(STANDARD_ERRORS[key])}" if key in STANDARD_ERRORS else "")
        assert got == [want, fmt(t), fmt(v - t)], label
    # the configured mass against the plates', and the reason where the plates gave none
    assert re.search(r"<td[^>]*>trial01</td><td[^>]*>48.6 ± 0.31</td><td[^>]*>clip</td>", block)
    assert "fewer than 10 frames with the feet carrying the body" in block
    # the subject's pooled figures, the in-sample one labelled
    assert f"{IN_SAMPLE_NOTE}: 1.5 / 0.8 / 0.6" in block.replace("&#x27;", "'")
    assert "Subject model (body <b>identified</b>" in data
    assert "<h4>Body of nochair</h4>" not in data  # its model JSON has no identification


def test_headline_is_out_of_sample_flagged_over_the_threshold(identified):
    rows = _headline_rows(identified["html"])
    assert set(rows) == {"ci / trial01", "ci / trial02"}
    for where, cells in rows.items():
        r = rise_rms(where.split(" / ")[1])
        assert cells[0][1].startswith("identified body, out of sample (1 rise(s))")
        heads = cells[1:4]
        for j, (cls, text) in zip(JOINTS, heads, strict=True):
            over = r["out_of_sample"][j] > 10.0  # thresholds min(10, 0.2 x 60 N m) = 10
            assert cls == ("bad" if over else "")
            assert text == f"{fmt(r['out_of_sample'][j])} (≤ 10)" + (" over" if over else "")
        assert [c for c, _ in heads] == ["bad", "", ""]  # the fixture's hip only
        table_text = " / ".join(fmt(r["table"][j]) for j in JOINTS)
        assert cells[4][1] == f"{table_text}; over at hip"
        assert cells[5][1] == " / ".join(fmt(r["in_sample"][j]) for j in JOINTS)
        # the in-sample figures (all under threshold) are not what the headline judges
        for j, (_, text) in zip(JOINTS, heads, strict=True):
            assert text.split(" ")[0] != fmt(r["in_sample"][j]), j
    inv = _section(identified["html"], "invdyn")
    assert IN_SAMPLE_NOTE in inv.replace("&#x27;", "'")
    fig = identified["out"] / "figures" / "route_difference_out_of_sample.png"
    assert fig.stat().st_size > 10_000
    assert inv.index("(headline)") < inv.index("route_difference_out_of_sample.png")


def test_fallback_says_why_and_judges_with_the_table_body(fallback):
    data = _section(fallback["html"], "data")
    block = data.split("<h4>Body of ci</h4>")[1].split("<h4>")[0]
    assert re.search(
        r'<div class="warn">Body used: <b>de_leva</b> \(the table\), not the requested '
        r"identified body: the recordings move too little to identify hat_com_along_m",
        block,
    )
    assert "identified (not used) ± standard error" in block
    rows = _headline_rows(fallback["html"])
    for where, cells in rows.items():
        r = rise_rms(where.split(" / ")[1])
        assert cells[0][1] == "de_leva table body (not fitted to the trial)"
        assert cells[1] == ("bad", f"{fmt(r['table']['hip'])} (≤ 10) over")
        assert cells[5][1] == "–"  # nothing was fitted: no in-sample figure
    assert not (fallback["out"] / "figures" / "route_difference_out_of_sample.png").exists()


def test_old_jsons_give_no_body_block_and_the_old_headline(tmp_path):
    html = _build(tmp_path, used=None)["html"]
    assert "<h4>Body of" not in html
    inv = _section(html, "invdyn")
    assert "judged with" not in inv.split("(headline)")[1].split("</table>")[0]
    assert "route_difference_out_of_sample.png" not in html


def test_stale_wording_is_gone(identified):
    inv = _section(identified["html"], "invdyn")
    assert "the top-down result the later stages use" not in inv
    assert "bottom-up wherever the feet are on plates" in inv
    assert "no foot plate or no quiet standing" not in identified["html"]
    assert (
        "ci / trial02: body mass not checked: no body mass from the plates: clip: fewer than "
        "10 frames" in inv
    )


def test_mass_text_and_headline_units():
    ok = mass_check(51.0)
    assert mass_text(ok) == (
        "plates imply 500 N = 51.0 kg (standard error 0.31 kg, clip), given 48.0 kg (+6.2 %, "
        "threshold 5 %)"
    )
    assert mass_html("s / t", ok).startswith('<div class="warn">')  # over 5 %
    none = mass_check(None, "clip: no frames")
    assert mass_text(none) == "no body mass from the plates: clip: no frames"
    assert mass_html("s / t", none).startswith('<p class="muted">s / t: body mass not checked')
    assert headline("s / t", {}) is None
    h = headline("s / t", {"route_difference": {"rms_Nm_per_side": IN_SAMPLE_NM}})
    assert h.judged_with == "" and h.table is None and not h.flagged("hip")  # old invdyn JSON
    empty = SubjectData("s", {}, {"body": "de_leva"}, {}, (), {}, {})
    assert subject_html(empty) == ""
