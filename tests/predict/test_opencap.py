"""The public OpenCap recording (five sit-stand cycles, kinematics only): every rise predicted
from a template of other people, joint angles and timing compared (skipped where the public
recordings are absent). The workflow's figures for it (the demo cohort's template) are in
docs/results.md."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from predict_factory import write_cohort
from shared_data import require

from sts_pipeline.cli import main
from sts_pipeline.predict.validation import METHODS


@pytest.mark.slow
def test_opencap_rises_predicted_from_a_template(tmp_path):
    (TRC,) = require("opencap-sts1/STS1_markers.trc")
    res = tmp_path / "res"
    ing = res / "ingest/oc/sts1"
    assert main(["-q", "ingest", str(TRC), "--out", str(ing), "--subject", "oc", "--trial",
                 "sts1"]) == 0  # fmt: skip
    sag = res / "sagittal/oc/sts1.parquet"
    assert main(["-q", "sagittal", "--ingest-dir", str(ing), "--out", str(sag), "--events-out",
                 str(res / "sagittal/oc/sts1.events.json"), "--foot-length-m", "0.17",
                 "--head-offset-m", "0", "--chair-plate", "none", "--feet-plate", "none",
                 "--body-mass-kg", "70", "--chair-height-m", "0.45"]) == 0  # fmt: skip
    assert main(["-q", "model", "--sagittal", str(sag), "--out", str(res / "model/oc.json"),
                 "--figure", str(res / "model/oc.png"), "--height-m", "1.75", "--mass-kg", "70",
                 "--foot-length-m", "0.17", "--chair-height-m", "0.45",
                 "--subject", "oc"]) == 0  # fmt: skip
    cohort = tmp_path / "cohort"
    pairs = write_cohort(cohort)
    rises = [a for s, t in pairs for a in ("--rise", s, t)]
    tpl = tmp_path / "template.json"
    assert main(["-q", "template", "--results-dir", str(cohort), *rises, "--out", str(tpl)]) == 0
    out = tmp_path / "opencap.csv"
    assert main(["-q", "validate-prediction", "--results-dir", str(res), "--rise", "oc", "sts1",
                 "--all-rises", "--template", str(tpl), "--out", str(out)]) == 0  # fmt: skip
    v = pd.read_csv(out.with_name("opencap_rises.csv"))  # per rise
    pred = v[v["method"] == "predicted"]
    assert len(pred) == 4 and (pred["status"] == "ok").all()  # rises 1-4 (0: censored start)
    subject = pd.read_csv(out)  # one row per subject and method: the mean over the rises
    assert len(subject) == len(METHODS) and set(subject["group"]) == {"oc"}
    row = subject[subject["method"] == "predicted"].iloc[0]
    assert row["n_rises"] == 4 and row["status"] == "ok"
    assert row["knee_rms_rad"] == pytest.approx(pred["knee_rms_rad"].mean(), rel=1e-5)
    assert set(v["method"]) == set(METHODS)
    for col in ("knee_rms_rad", "hip_rms_rad", "seat_off_err_s", "standing_err_s"):
        assert np.isfinite(pred[col]).all(), col
    # a real person predicted from a synthetic cohort: errors of 20-30 deg (measured: phase-
    # aligned 27-30 deg, the hip worst), not those of a wrong clock or a mirrored knee (90+)
    assert (np.degrees(pred["joint_rms_mean_phase_rad"]) < 45).all()
    assert (pred["standing_err_s"].abs() < 1.5).all()
    assert pred["peak_knee_measured_Nm_per_kg"].isna().all()  # no inverse dynamics: kinematics
