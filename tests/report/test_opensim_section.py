"""The report's OpenSim section (issue 29 item 5): the Moco run's solver table and figures,
the OpenSim inverse-dynamics check's table and figure, each present when its outputs exist
and one line saying why when they do not (fixture tree, tests/report_fixture.py)."""

from __future__ import annotations

import json
import re
import shutil

import numpy as np
import pandas as pd
import pytest
from report_fixture import write_results_tree

from sts_pipeline.io.layout import ResultsLayout
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.opensim.check import check_table
from sts_pipeline.opensim.mapping import COORDINATES
from sts_pipeline.report import figures as rf
from sts_pipeline.report.build import build_report
from sts_pipeline.report.opensim_section import (
    NOT_CONFIGURED_ID,
    NOT_CONFIGURED_MOCO,
    id_check_figure,
)

MOCO = {"key": "moco", "family": "moco", "approach": "", "posture": "",
        "controller": "moco_track", "variant": "moco",
        "label": "OpenSim Moco (MocoTrack)"}  # fmt: skip
TOOL_OFFSET_NM = {"toe": 0.2, "ankle": -0.4, "knee": 0.6, "hip": 0.8}  # both sides


def _section(html: str) -> str:
    return re.search(r'<section id="opensim">(.*?)</section>', html, re.S).group(1)


def _add_moco(res):
    run = res / "simulate/ci/trial02"
    shutil.copyfile(run / "one_inertia_analytic.parquet", run / "moco.parquet")
    doc = json.loads((run / "one_inertia_analytic.json").read_text())
    doc.update(method=MOCO, success=True, status=0, message="Ipopt: Solve_Succeeded", nit=37,
               wall_time_s=12.5, solver_time_s=11.75,
               solver={"name": "MocoCasADiSolver", "n_mesh_intervals": 75})  # fmt: skip
    (run / "moco.json").write_text(json.dumps(doc))


def _curves(lay: ResultsLayout) -> pd.DataFrame:
    inv = pd.read_parquet(lay.invdyn("ci", "trial02"))
    t = inv["time_s"].to_numpy(float)
    ours = np.column_stack([2 * inv[f"tau_{c}_measured_Nm_per_side"] for c in COORDINATES])
    tool = ours + np.array([TOOL_OFFSET_NM[c] for c in COORDINATES])
    return check_table(t, ours, tool, ours)


def _add_id_check(lay: ResultsLayout):
    check = {
        "skipped": False, "chair_source": "measured",
        "inverse_dynamics_tool": {"max_abs_diff_Nm": {c: abs(v) for c, v in TOOL_OFFSET_NM.items()},
                                  "max_abs_diff_all_frames_Nm": {c: 3.0 for c in COORDINATES}},
        "inverse_dynamics_solver": {"max_abs_diff_Nm": {c: 1e-10 for c in COORDINATES}},
    }  # fmt: skip
    path = lay.opensim_trial("ci", "trial02", "check")
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps(check))
    _curves(lay).to_parquet(lay.opensim_trial("ci", "trial02", "check_table"), index=False)
    skipped = {"skipped": True, "reason": "opensim not installed (pip install ...)"}
    lay.opensim_trial("ci", "trial01", "check").write_text(json.dumps(skipped))


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    pages = {}
    for name in ("plain", "opensim"):
        root = tmp_path_factory.mktemp(name)
        write_results_tree(root)
        res = root / "results"
        if name == "opensim":
            _add_moco(res)
            _add_id_check(ResultsLayout(res))
        out = root / "report"
        _, failed = build_report(results=res, out=out, skipped_files=[root / "skipped.json"])
        assert not failed
        pages[name] = {"html": (out / "index.html").read_text(), "out": out, "res": res}
    return pages


def test_absent_outputs_are_one_line_each(built):
    sec = _section(built["plain"]["html"])
    assert NOT_CONFIGURED_MOCO in sec and NOT_CONFIGURED_ID in sec
    assert "<table" not in sec and "moco_angles.png" not in sec


def test_moco_table_and_figures(built):
    sec = _section(built["opensim"]["html"])
    assert NOT_CONFIGURED_MOCO not in sec
    row = re.search(r"<tr><td class=\"l\">ci / trial02</td>(.*?)</tr>", sec, re.S).group(1)
    cells = re.findall(r"<td[^>]*>(.*?)</td>", row)
    assert cells[:6] == ["yes", "Ipopt: Solve_Succeeded", "37", "11.8", "12.5", "75"]
    figs = built["opensim"]["out"] / "figures"
    for name in ("ci_trial02_moco_angles.png", "ci_trial02_moco_torques.png"):
        assert name in sec and (figs / name).stat().st_size > 10_000


def test_id_check_table_and_skipped_line(built):
    sec = _section(built["opensim"]["html"])
    assert NOT_CONFIGURED_ID not in sec
    assert "ci / trial01: check skipped: opensim not installed" in sec
    row = re.search(r"<td class=\"l\">ci / trial02</td><td class=\"l\">measured</td>(.*?)</tr>",
                    sec, re.S).group(1)  # fmt: skip
    cells = re.findall(r"<td[^>]*>(.*?)</td>", row)
    # per side: half the both-sides figures, in JOINT_NAMES order (hip, knee, ankle, toe)
    assert cells == ["0.4 (1.5) / 5e-11", "0.3 (1.5) / 5e-11", "0.2 (1.5) / 5e-11",
                     "0.1 (1.5) / 5e-11"]  # fmt: skip
    assert (built["opensim"]["out"] / "figures" / "ci_trial02_opensim_id.png").is_file()


def test_id_check_figure_axes(built, monkeypatch):
    kept = []
    monkeypatch.setattr(rf, "_save", lambda fig, path: kept.append(fig))
    curves = _curves(ResultsLayout(built["opensim"]["res"]))
    id_check_figure(curves, 1.2, "unused.png", 48.0)
    (fig,) = kept
    right = [ax for ax in fig.axes if ax.get_subplotspec().colspan.start == 1]
    for ax, j in zip(right, JOINT_NAMES, strict=True):
        expected = 0.5 * abs(TOOL_OFFSET_NM[j])
        assert ax.get_title().startswith(f"max |tool − ours| {expected:g} N·m")
        np.testing.assert_allclose(np.abs(ax.get_lines()[0].get_ydata()), expected, atol=1e-12)
    left = [ax for ax in fig.axes if ax.get_subplotspec().colspan.start == 0]
    assert [ax.child_axes[0].get_ylabel() for ax in left] == ["[N·m/kg]"] * 4
    rf.plt.close(fig)
