"""The report's checks of the data (body mass, bottom-up inverse dynamics) and the Moco row.

The fixture tree (tests/report_fixture.py) gains what sts sagittal / invdyn / moco write
for issues 14 and 19: a ``body_mass_check`` above the threshold on ci/trial01 and within
it on ci/trial02, bottom-up torques with a known offset on ci/trial02 (the simulated
trial), and a Moco JSON skipped for want of the opensim package.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from report_fixture import write_results_tree

from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.report.build import build_report
from sts_pipeline.report.checks import mass_check, mass_html, mass_text

OFFSET_NM = {"hip": 0.5, "knee": 1.5, "ankle": -2.0, "toe": 0.25}


def _edit_json(path: Path, **changes) -> None:
    data = json.loads(path.read_text())
    data.update(changes)
    path.write_text(json.dumps(data))


def _check(given: float, plates: float) -> dict:
    diff = 100 * (plates - given) / given
    return {
        "given_kg": given, "plates_kg": plates, "difference_pct": diff, "threshold_pct": 5.0,
        "warning": abs(diff) > 5.0, "window_s": [2.6, 2.9], "method": "quiet standing / g",
    }  # fmt: skip


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("checks")
    write_results_tree(root)
    res = root / "results"
    _edit_json(res / "sagittal/ci/trial01.events.json", body_mass_check=_check(48.0, 57.6))
    _edit_json(res / "sagittal/ci/trial02.events.json", body_mass_check=_check(48.0, 48.5))
    inv_path = res / "invdyn/ci/trial02.parquet"
    inv = pd.read_parquet(inv_path)
    for j in JOINT_NAMES:
        top = inv[f"tau_{j}_measured_Nm_per_side"]
        inv[f"tau_{j}_bottomup_Nm_per_side"] = top + OFFSET_NM[j]
        inv[f"bottomup_minus_topdown_{j}_Nm_per_side"] = OFFSET_NM[j] + 0.0 * top
    inv.to_parquet(inv_path, index=False)
    _edit_json(
        inv_path.with_suffix(".json"),
        bottom_up={
            "top_down_source": "measured",
            "difference_rms_Nm_per_side": {j: abs(v) for j, v in OFFSET_NM.items()},
            "difference_max_abs_Nm_per_side": {j: abs(v) for j, v in OFFSET_NM.items()},
        },
    )
    moco = res / "simulate/ci/trial02/moco.json"
    moco.write_text(
        json.dumps(
            {
                "skipped": True,
                "reason": "Moco row not run: opensim not installed (pip install "
                "'sts-pipeline[opensim]')",
                "method": {"key": "moco", "family": "moco", "approach": "", "posture": "",
                           "controller": "moco_track", "variant": "moco",
                           "label": "OpenSim Moco (MocoTrack)"},
            }
        )
    )  # fmt: skip
    out = root / "report"
    summary, failed = build_report(results=res, out=out, skipped_files=[root / "skipped.json"])
    assert not failed
    return {"html": (out / "index.html").read_text(), "summary": summary, "out": out}


def _section(html: str, sid: str) -> str:
    return re.search(rf'<section id="{sid}">(.*?)</section>', html, re.S).group(1)


def test_body_mass_warning_block_and_line(report):
    inv = _section(report["html"], "invdyn")
    warn = re.findall(r'<div class="warn">(.*?)</div>', inv, re.S)
    assert len(warn) == 1 and "ci / trial01" in warn[0]
    assert "plates imply 565 N = 57.6 kg, given 48.0 kg (+20.0 %, threshold 5 %)" in warn[0]
    assert "ci / trial02: body mass plates imply 476 N = 48.5 kg, given 48.0 kg (+1.0 %" in inv
    assert "nochair / walk01: body mass not checked" in inv
    glance = _section(report["html"], "glance")
    assert "Body mass warning" in glance and "trial01" in glance and "57.6 kg" in glance
    assert "48.5 kg" not in glance  # within the threshold: no warning at a glance


def test_bottom_up_table_and_figure(report):
    inv = _section(report["html"], "invdyn")
    row = re.search(r"<tr[^>]*><td[^>]*>ci / trial02</td>(.*?)</tr>", inv, re.S).group(1)
    cells = re.findall(r"<td[^>]*>(.*?)</td>", row)
    assert cells[0] == "measured"
    for j, cell in zip(JOINT_NAMES, cells[1:], strict=True):
        assert cell == f"{abs(OFFSET_NM[j]):.3g} / {abs(OFFSET_NM[j]):.3g}", j
    assert (
        "ci / trial01</td><td"
        not in inv.split("Bottom-up inverse dynamics")[1].split("</table>")[0]
    )  # no bottom_up block in trial01's JSON: no row
    assert (report["out"] / "figures" / "ci_trial02_bottom_up.png").stat().st_size > 10_000


def test_moco_row_not_run_without_opensim(report):
    glance = _section(report["html"], "glance")
    assert "Moco row not run: opensim not installed" in glance
    row = report["summary"][report["summary"]["method"] == "moco"].iloc[0]
    assert row["status"] == "skipped" and row["reason"].startswith("Moco row not run")
    comparison = _section(report["html"], "comparison")
    assert "skipped: Moco row not run: opensim not installed" in comparison


def test_mass_helpers():
    c = _check(75.0, 90.0)
    assert mass_text(c) == "plates imply 883 N = 90.0 kg, given 75.0 kg (+20.0 %, threshold 5 %)"
    assert mass_html("s / t", c).startswith('<div class="warn">')
    assert mass_html("s / t", _check(75.0, 76.0)).startswith("<p>")
    assert mass_check({"body_mass_check": None}, {"body_mass_check": c}) == c
    assert mass_check({}, None) is None
    assert np.isclose(c["difference_pct"], 20.0)
