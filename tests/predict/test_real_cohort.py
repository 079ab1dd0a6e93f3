"""The real cohort (issue 31; config/real_cohort.yaml): three adults' rises from
../shared/data (or STS_SHARED_DATA) through ingest, sagittal and model as the workflow runs
them, a template that records its rises, subjects and conditions, and the leave-one-subject-
out validation over the real subjects in both timing modes (skipped where the recordings
are absent). The figures are in docs/results.md."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from shared_data import require

from sts_pipeline.cli import main
from sts_pipeline.predict.validation import METHODS

#: subject -> (height, mass, foot length, chair height, marker set, static, trials), as in
#: config/real_cohort.yaml (expert1 with two of its four conditions, to keep the test short)
SUBJECTS = {
    "sts1": (1.75, 70.0, 0.17, 0.50, None, None, {"STS1": ("opencap-sts1/STS1_markers.trc",
                                                            None, "normal")}),
    "expert1": (1.63, 59.0, 0.13, 0.365, "opencap", ("opencap-expert1/static1.trc", None),
                {"STS1": ("opencap-expert1/STS1.trc", None, "normal"),
                 "STSFast1": ("opencap-expert1/STSFast1.trc", None, "fast")}),
    "s4": (1.68, 60.0, 0.131, 0.37, "opencap",
           ("opencap-s4/static1.trc", "opencap-s4/static1_grf.mot"),
           {"STSAsym1": ("opencap-s4/STSAsym1.trc", "opencap-s4/STSAsym1_grf.mot",
                         "asymmetric")}),
}  # fmt: skip


def _files():
    out = []
    for *_, static, trials in SUBJECTS.values():
        out += [f for f in (static or ()) if f]
        out += [f for m, f, _ in trials.values() for f in (m, f) if f]
    return out


@pytest.fixture(scope="module")
def cohort(tmp_path_factory):
    require(*_files())
    from shared_data import shared_data

    data, res = shared_data(), tmp_path_factory.mktemp("real")
    rises = []
    for s, (h, m, foot, chair, markers, static, trials) in SUBJECTS.items():
        for trial, (trc, mot, cond) in trials.items():
            ing = res / f"ingest/{s}/{trial}"
            argv = ["-q", "ingest", str(data / trc), "--out", str(ing), "--subject", s,
                    "--trial", trial]  # fmt: skip
            if mot:
                argv += ["--forces", str(data / mot)]
            if static:
                argv += ["--static", str(data / static[0])]
                if static[1]:
                    argv += ["--static-forces", str(data / static[1])]
            assert main(argv) == 0
            argv = ["-q", "sagittal", "--ingest-dir", str(ing),
                    "--out", str(res / f"sagittal/{s}/{trial}.parquet"),
                    "--events-out", str(res / f"sagittal/{s}/{trial}.events.json"),
                    "--foot-length-m", str(foot), "--head-offset-m", "0", "--chair-plate",
                    "none", "--feet-plate", "1,2" if mot else "none", "--body-mass-kg", str(m),
                    "--height-m", str(h), "--chair-height-m", str(chair)]  # fmt: skip
            if markers:
                argv += ["--marker-set", markers]
            assert main(argv) == 0
            rises += ["--rise", s, trial, "--condition", s, trial, cond]
        first = next(iter(trials))
        assert main(["-q", "model", "--sagittal", str(res / f"sagittal/{s}/{first}.parquet"),
                     "--out", str(res / f"model/{s}.json"), "--height-m", str(h), "--mass-kg",
                     str(m), "--foot-length-m", str(foot), "--chair-height-m", str(chair),
                     "--subject", s]) == 0  # fmt: skip
        for trial in trials:
            assert main(["-q", "invdyn", "--sagittal", str(res / f"sagittal/{s}/{trial}.parquet"),
                         "--model", str(res / f"model/{s}.json"),
                         "--out", str(res / f"invdyn/{s}/{trial}.parquet")]) == 0  # fmt: skip
    return res, [*rises, "--all-rises"]


@pytest.mark.slow
def test_a_template_of_real_rises_records_its_sources(cohort, tmp_path):
    res, rises = cohort
    out = tmp_path / "template.json"
    assert main(["-q", "template", "--results-dir", str(res), *rises, "--out", str(out)]) == 0
    tpl = json.loads(out.read_text())
    src = pd.DataFrame(tpl["sources"])
    assert set(src["subject"]) == set(SUBJECTS)
    assert set(zip(src["subject"], src["trial"], strict=True)) == {
        (s, t) for s, v in SUBJECTS.items() for t in v[-1]}  # fmt: skip
    want = {t: c for v in SUBJECTS.values() for t, (_, _, c) in v[-1].items()}
    assert all(c == want[t] for t, c in zip(src["trial"], src["condition"], strict=True))
    # every complete rise whose onset was observed: 3-5 per trial, each once
    per_trial = src.groupby(["subject", "trial"])["rise"].agg(["count", "nunique"])
    assert per_trial["count"].between(3, 5).all()
    assert (per_trial["count"] == per_trial["nunique"]).all()
    cohort_doc = tpl["cohort"]
    assert cohort_doc["subjects"] == src["subject"].value_counts().to_dict()
    assert set(cohort_doc["conditions"]) == {"normal", "fast", "asymmetric"}
    # real people rise in well under the synthetic cohort's 2-2.8 s; fast faster than normal
    d = src["durations_s"].map(sum)
    assert d.between(0.4, 1.6).all()
    ex = src[src["subject"] == "expert1"].assign(d=d)
    assert ex[ex["condition"] == "fast"]["d"].mean() < ex[ex["condition"] == "normal"]["d"].mean()
    # the timing model is fitted on the four trials' cycles and says how well it fits
    timing = tpl["timing"]
    assert len(timing["trials"]) == 4 and timing["method"] == "linear"
    assert timing["rmse_s"] < 0.3 and 0.2 < timing["seat_off_fraction"] < 0.8


@pytest.mark.slow
def test_loso_over_the_real_subjects(cohort, tmp_path):
    res, rises = cohort
    out = tmp_path / "validation.csv"
    assert main(["-q", "validate-prediction", "--results-dir", str(res), *rises,
                 "--out", str(out)]) == 0  # fmt: skip
    v = pd.read_csv(out)
    assert set(v["group"]) == set(SUBJECTS) and set(v["method"]) == set(METHODS)
    per_rise = pd.read_csv(out.with_name("validation_rises.csv"))
    ok = per_rise[per_rise["status"] == "ok"]
    for m in ("predicted", "predicted_rise_time", "naive_rise_time", "predicted_five_sts"):
        assert (ok["method"] == m).sum() == (per_rise["method"] == m).sum(), m
    # given the measured rise time, both end the rise when the person did
    timed = ok[ok["method"].isin(["predicted_rise_time", "naive_rise_time"])]
    assert timed["standing_err_s"].abs().max() < 1e-6
    # the clock matters on real people: the measured rise time helps the prediction
    rms = ok.groupby("method")["joint_rms_mean_rad"].median()
    assert rms["predicted_rise_time"] < rms["predicted"]
    assert np.degrees(rms).lt(60).all()  # not a mirrored knee or a wrong clock
    cond = pd.read_csv(out.with_name("validation_conditions.csv"))
    assert set(cond["condition"]) == {"normal", "fast", "asymmetric"}
    summary = json.loads(out.with_suffix(".json").read_text())
    assert set(summary["timing_modes"]) == {"no timing input", "measured rise time"}


@pytest.mark.slow
def test_the_real_cohort_config_plans_template_and_validation(tmp_path):
    """config/real_cohort.yaml validates and plans the template, the validation with every
    rise and condition, and no simulation of the measured trials."""
    import subprocess
    import sys
    from pathlib import Path

    from shared_data import shared_data

    require("opencap-sts1/STS1_markers.trc", "opencap-expert1/STS1.trc", "opencap-s4/STSAsym1.trc")
    repo = Path(__file__).resolve().parents[2]
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "-p", "--cores", "1", "--snakefile",
         str(repo / "Snakefile"), "--directory", str(tmp_path), "--configfile",
         str(repo / "config/real_cohort.yaml"), "--config", f"raw_dir={shared_data()}"],
        capture_output=True, text=True, cwd=repo,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    out = run.stdout
    for rule in ("template", "validate_prediction", "predict", "report"):
        assert f"\nrule {rule}:" in out, rule
    assert "\nrule simulate:" not in out and "\nrule baseline:" not in out
    validate = next(line for line in out.splitlines() if "sts validate-prediction" in line)
    assert validate.count("--rise ") == 6 and "--all-rises" in validate
    for cond in ("normal", "asymmetric", "fast", "weak_legs"):
        assert f" {cond} " in validate, cond
