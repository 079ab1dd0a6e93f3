"""`sts export-opensim` on the CI cohort's first trial, made here through the CLI.

The chain synth -> ingest -> sagittal -> model -> invdyn -> export-opensim runs in a
temporary folder with the options of config/ci.yaml. The export must load in OpenSim
(Model.initSystem, TimeSeriesTable) and OpenSim's InverseDynamicsTool on it must agree
with ``sts invdyn`` within 0.05 N m away from the first and last five frames
(docs/opensim.md: spline end conditions); InverseDynamicsSolver on our own rates must
agree to round-off. Without opensim the export still works and the check says skipped.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
import yaml

from sts_pipeline.cli import main as sts_main
from sts_pipeline.io.layout import OPENSIM_TRIAL_FILES, ResultsLayout
from sts_pipeline.opensim.mapping import opensim_available
from sts_pipeline.opensim.storage import read_table
from sts_pipeline.opensim.tracking import TABLE_COLUMNS
from sts_pipeline.verdict import VerdictLimits, judge

pytestmark = pytest.mark.slow
REPO = Path(__file__).resolve().parents[2]
TOLERANCE_NM = 0.05


def _sts(*args) -> None:
    assert sts_main([str(a) for a in args]) == 0, args


def _export_trial(lay: ResultsLayout, out_dir) -> None:
    args = ["export-opensim", "--model", lay.model("ci"), "--osim", lay.opensim_model("ci")]
    args += ["--sagittal", lay.sagittal("ci", "trial01"), "--invdyn", lay.invdyn("ci", "trial01")]
    _sts(*args, "--out-dir", out_dir, "--lowpass-hz", 3.5)


@pytest.fixture(scope="module")
def ci_trial(tmp_path_factory):
    cfg = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())["subjects"]["ci"]
    root = tmp_path_factory.mktemp("ci")
    lay = ResultsLayout(root / "results")
    _sts("synth", "--subject", "ci", "--trials", 1, "--seed", 7, "--out", root / "raw")
    _sts(
        "ingest",
        root / "raw" / "trial01.c3d",
        "--out",
        lay.ingest_dir("ci", "trial01"),
        "--subject",
        "ci",
        "--trial",
        "trial01",
    )
    _sts(
        "sagittal",
        "--ingest-dir",
        lay.ingest_dir("ci", "trial01"),
        "--out",
        lay.sagittal("ci", "trial01"),
        "--events-out",
        lay.events("ci", "trial01"),
        "--foot-length-m",
        cfg["foot_length_m"],
        "--head-offset-m",
        cfg["head_offset_m"],
        "--chair-plate",
        cfg["chair_plate"],
        "--feet-plate",
        cfg["feet_plate"],
        "--body-mass-kg",
        cfg["mass_kg"],
        "--chair-height-m",
        cfg["chair_height_m"],
    )
    _sts(
        "model",
        "--sagittal",
        lay.sagittal("ci", "trial01"),
        "--out",
        lay.model("ci"),
        "--height-m",
        cfg["height_m"],
        "--mass-kg",
        cfg["mass_kg"],
        "--subject",
        "ci",
        "--foot-length-m",
        cfg["foot_length_m"],
        "--chair-height-m",
        cfg["chair_height_m"],
    )
    _sts(
        "invdyn",
        "--sagittal",
        lay.sagittal("ci", "trial01"),
        "--model",
        lay.model("ci"),
        "--out",
        lay.invdyn("ci", "trial01"),
        "--lowpass-hz",
        3.5,
    )
    _sts("export-opensim", "--model", lay.model("ci"), "--osim-out", lay.opensim_model("ci"))
    _export_trial(lay, lay.opensim_dir("ci"))
    return lay


def test_every_file_written(ci_trial):
    for kind in OPENSIM_TRIAL_FILES:
        assert ci_trial.opensim_trial("ci", "trial01", kind).stat().st_size > 0, kind
    mot, header = read_table(ci_trial.opensim_trial("ci", "trial01", "coordinates"))
    assert header["inDegrees"] == "yes" and list(mot.columns) == [
        "time",
        "toe",
        "ankle",
        "knee",
        "hip",
    ]
    sto, _ = read_table(ci_trial.opensim_trial("ci", "trial01", "invdyn"))
    assert list(sto.columns)[1:] == ["toe_moment", "ankle_moment", "knee_moment", "hip_moment"]


@pytest.mark.skipif(not opensim_available(), reason="opensim not installed")
def test_opensim_reads_the_export_and_agrees(ci_trial):
    import opensim

    model = opensim.Model(str(ci_trial.opensim_model("ci")))
    model.initSystem()
    for kind in ("coordinates", "loads_table", "invdyn"):
        table = opensim.TimeSeriesTable(str(ci_trial.opensim_trial("ci", "trial01", kind)))
        assert table.getNumRows() == 400
    loads = opensim.ExternalLoads(str(ci_trial.opensim_trial("ci", "trial01", "loads")), True)
    assert loads.getSize() == 3

    check = json.loads(ci_trial.opensim_trial("ci", "trial01", "check").read_text())
    assert check["skipped"] is False
    tool = check["inverse_dynamics_tool"]
    assert tool["worst_interior_Nm"] < TOLERANCE_NM, tool["max_abs_diff_Nm"]
    assert min(tool["n_frames_compared"].values()) > 300
    # the end frames differ (spline end conditions), which is why they are left out
    assert max(tool["max_abs_diff_all_frames_Nm"].values()) > TOLERANCE_NM
    assert check["inverse_dynamics_solver"]["worst_interior_Nm"] < 1e-6


def test_check_skipped_without_opensim(ci_trial, tmp_path, monkeypatch):
    """Without the package (simulated) the export is complete and the check says why not."""
    from sts_pipeline.stages import export_opensim

    monkeypatch.setattr(export_opensim, "opensim_available", lambda: False)
    _export_trial(ci_trial, tmp_path)
    check = json.loads((tmp_path / "trial01_id_check.json").read_text())
    assert check["skipped"] is True and "opensim not installed" in check["reason"]
    assert (tmp_path / "trial01_loads.xml").is_file() and (tmp_path / "trial01.mot").is_file()
    code = sts_main(
        [
            "export-opensim",
            "--model",
            str(ci_trial.model("ci")),
            "--osim-out",
            str(tmp_path / "x.osim"),
            "--check",
            "on",
        ]
    )
    assert code == 2 and not (tmp_path / "x.osim").exists()


def test_bad_invocation_is_one_line(ci_trial, capsys):
    code = sts_main(
        [
            "export-opensim",
            "--model",
            str(ci_trial.model("ci")),
            "--sagittal",
            str(ci_trial.sagittal("ci", "trial01")),
        ]
    )
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--invdyn" in err[0]


def _moco(lay, out, window, *extra):
    args = ["moco", "--sagittal", lay.sagittal("ci", "trial01"), "--invdyn"]
    args += [lay.invdyn("ci", "trial01"), "--model", lay.model("ci"), "--window-from", window]
    args += ["--out", out, "--lowpass-hz", 3.5, *extra]
    return sts_main([str(a) for a in args])


@pytest.mark.skipif(not opensim_available(), reason="opensim not installed")
def test_moco_tracks_the_rise_in_simulate_contract(ci_trial, tmp_path):
    """A short coarse MocoTrack around seat-off: it converges, tracks, and its torques are
    those of inverse dynamics with the measured chair force (e3) within a few N m."""
    window = tmp_path / "window.json"
    window.write_text(json.dumps({"t_start_s": 1.6, "t_end_s": 2.6}))
    out = tmp_path / "moco.json"
    # a worst joint-angle error bound no tracking meets (a torque bound below the rise's
    # would widen to the measured motion's own peak: a run is not blamed for the rise)
    strict = ("--verdict-joint-angle-err-max-rad", 1e-6)
    assert _moco(ci_trial, out, window, "--mesh-interval-s", 0.05, *strict) == 0
    res = json.loads(out.read_text())
    assert res["success"] is True and res["status"] == 0
    # judged as sts simulate judges: the same function, the given limits, the same reasons
    limits = VerdictLimits(**res["verdict_limits"])
    assert limits.joint_angle_err_max_rad == 1e-6
    assert (res["verdict"], res["verdict_possible"], res["verdict_reproduces"]) == (
        "implausible", "possible", "deviates",
    )  # fmt: skip
    assert any("angle error up to" in r for r in res["verdict_reproduces_reasons"])
    again = judge(res["metrics"], limits=limits, body_mass_kg=48.0)
    assert list(again.reasons) == res["verdict_reasons"]
    assert res["metrics"]["feet_cop_outside_fraction"] is not None  # the COP was judged
    assert judge(res["metrics"], limits=VerdictLimits(), body_mass_kg=48.0).verdict == (
        "plausible"
    )  # a tracked measured rise is humanly possible under the default limits
    assert res["method"]["family"] == "moco" and res["method"]["key"] == "moco"
    assert res["solver"]["n_mesh_intervals"] == 20 and res["solver"]["tolerance"] == 1e-4
    m = res["metrics"]
    assert max(m["angle_err_max_rad"].values()) < 2e-3
    assert max(m["e3_rms_Nm_per_side"].values()) < 5.0
    table = pd.read_parquet(out.with_suffix(".parquet"))
    for col in ("time_s", "phi1_rad", "dphi4_rad_s", "ddphi2_rad_s2", "head_x_m_des",
                "Gamma1_Nm", "tau_knee_Nm_per_side", "chair_Fby_N", "feet_COPx_m"):  # fmt: skip
        assert col in table.columns
    assert list(table.columns) == list(TABLE_COLUMNS)
    assert table["time_s"].iloc[0] == pytest.approx(1.6)
    assert table["time_s"].iloc[-1] == pytest.approx(2.6)


def test_moco_skipped_without_opensim(ci_trial, tmp_path, monkeypatch):
    """With the package hidden (``import opensim`` fails), the stage writes the skipped
    JSON and an empty table, and the report built on them says the Moco row was not run."""
    import shutil
    import sys

    from sts_pipeline.io.layout import summary_path
    from sts_pipeline.report.build import build_report

    monkeypatch.setitem(sys.modules, "opensim", None)  # import opensim -> ImportError
    assert not opensim_available()
    root = tmp_path / "results"
    shutil.copytree(ci_trial.root, root)
    window = tmp_path / "window.json"
    window.write_text(json.dumps({"t_start_s": 1.6, "t_end_s": 2.6}))
    out = summary_path(ResultsLayout(root).simulate("ci", "trial01", "moco"))
    assert _moco(ResultsLayout(root), out, window) == 0
    res = json.loads(out.read_text())
    assert res["skipped"] is True
    assert res["reason"].startswith("Moco row not run: opensim not installed")
    assert res["method"]["family"] == "moco"
    table = pd.read_parquet(out.with_suffix(".parquet"))  # the rule's declared output
    assert len(table) == 0 and list(table.columns) == list(TABLE_COLUMNS)
    summary, _ = build_report(results=root, out=tmp_path / "report")
    row = summary[summary["method"] == "moco"].iloc[0]
    assert row["status"] == "skipped" and row["trial"] == "trial01"
    page = (tmp_path / "report" / "index.html").read_text()
    assert "Moco row not run: opensim not installed" in page
