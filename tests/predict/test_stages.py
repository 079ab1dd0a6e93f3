"""The prediction stages end to end on a synthetic cohort: template, predict, LOSO."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from predict_factory import COHORT, read_rise, write_cohort, write_person

from sts_pipeline.cli import main
from sts_pipeline.control.simulate import empty_table
from sts_pipeline.predict.validation import METHODS


@pytest.fixture(scope="module")
def cohort(tmp_path_factory):
    root = tmp_path_factory.mktemp("cohort")
    pairs = write_cohort(root)
    rises = [a for s, t in pairs for a in ("--rise", s, t)]
    assert main(["-q", "template", "--results-dir", str(root), *rises, "--out",
                 str(root / "predict/template.json")]) == 0  # fmt: skip
    return root, rises


def test_template_chooses_its_scaling_by_cross_validation(cohort):
    root, _ = cohort
    tpl = json.loads((root / "predict/template.json").read_text())
    sel = tpl["scaling_selection"]
    assert sel["n_groups"] == 3 and set(sel["median_head_path_rms_m"]) == {"none", "height", "leg"}
    errors = sel["median_head_path_rms_m"]
    assert tpl["scaling"] == min(errors, key=errors.get)
    assert tpl["provenance"]["inputs"] and len(tpl["sources"]) == 3
    assert tpl["balance"]["n"] == 3


def predict_argv(root, out, *extra):
    p = COHORT[0]
    return ["-q", "predict", "--template", str(root / "predict/template.json"), "--height-m",
            str(p.height_m), "--mass-kg", str(p.mass_kg), "--chair-height-m",
            str(p.chair_height_m), "--out", str(out), *extra]  # fmt: skip


def test_predict_writes_simulates_contract_and_a_verdict(cohort, tmp_path):
    root, _ = cohort
    out = tmp_path / "base.parquet"
    assert main(predict_argv(root, out)) == 0
    table = pd.read_parquet(out)
    assert set(empty_table().columns) <= set(table.columns)
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["success"] and summary["verdict"] == "plausible", summary["verdict_reasons"]
    assert summary["method"]["key"] == "triple_none_predict_analytic"
    pred = summary["prediction"]
    assert pred["events_s"]["start_s"] < pred["events_s"]["seat_off_s"] < pred["events_s"][
        "standing_s"]  # fmt: skip
    # the head reaches standing height and the chair lets go
    assert table["head_y_m"].iloc[-1] > 0.85 * COHORT[0].height_m
    assert table["chair_Fby_N"].iloc[-1] == 0.0 and table["chair_Fby_N"].iloc[0] > 100
    assert summary["metrics"]["head_pos_err_max_m"] < 1e-3


def test_a_prediction_beyond_its_strength_is_implausible(cohort, tmp_path):
    """The analytic controller does not know strengths: the verdict must."""
    root, _ = cohort
    out = tmp_path / "weak.parquet"
    assert main(predict_argv(root, out, "--strength-nm", "126", "160", "60",
                             "--strength-scale", "1", "0.05", "1")) == 0  # fmt: skip
    s = json.loads(out.with_suffix(".json").read_text())
    assert s["verdict"] == "implausible"
    assert any(r.startswith("knee torque") and "exceeds the strength 8 N m" in r
               for r in s["verdict_reasons"]), s["verdict_reasons"]  # fmt: skip


def test_a_prediction_off_the_foot_is_implausible(cohort, tmp_path):
    """A support shorter than the cohort's COP excursions (toes 0 m ahead, heel 0 m behind
    the ankle) puts the COP off the foot: implausible with the reason."""
    root, _ = cohort
    out = tmp_path / "tiptoe.parquet"
    assert main(predict_argv(root, out, "--verdict-heel-behind-ankle-m", "0",
                             "--verdict-toes-ahead-m", "0")) == 0  # fmt: skip
    s = json.loads(out.with_suffix(".json").read_text())
    assert s["verdict"] == "implausible"
    assert any("off the foot" in r for r in s["verdict_reasons"]), s["verdict_reasons"]


def test_scenarios_change_what_they_should(cohort, tmp_path):
    root, _ = cohort
    runs = {}
    for name, extra in (("base", ()), ("chair", ("--scenario-chair-height-m", "0.40")),
                        ("heavy", ("--added-mass-kg", "15"))):  # fmt: skip
        out = tmp_path / f"{name}.parquet"
        assert main(predict_argv(root, out, "--scenario", name, *extra)) == 0
        runs[name] = json.loads(out.with_suffix(".json").read_text())
    pk = {k: abs(v["metrics"]["peak_tau_Nm_per_side"]["hip"]) for k, v in runs.items()}
    assert pk["heavy"] > pk["base"] * 1.1
    assert runs["chair"]["prediction"]["chair_height_m"] == 0.40
    assert runs["heavy"]["prediction"]["body_mass_kg"] == pytest.approx(
        runs["base"]["prediction"]["body_mass_kg"] + 15)  # fmt: skip
    # the default duration model (median over subjects) does not see the chair ...
    d = {k: v["prediction"]["rise_duration_s"] for k, v in runs.items()}
    assert d["chair"] == pytest.approx(d["base"])
    assert d["heavy"] == pytest.approx(d["base"])
    # ... a line fitted on the cohort's chairs (--durations linear) does
    _, rises = cohort
    linear = tmp_path / "template_linear.json"
    assert main(["-q", "template", "--results-dir", str(root), *rises, "--durations", "linear",
                 "--out", str(linear)]) == 0  # fmt: skip
    assert json.loads(linear.read_text())["durations"]["method"] == "linear"
    for name, extra in (("base", ()), ("chair", ("--scenario-chair-height-m", "0.40"))):
        argv = predict_argv(root, tmp_path / f"lin_{name}.parquet", "--scenario", name, *extra)
        argv[argv.index("--template") + 1] = str(linear)
        assert main(argv) == 0
        d[f"lin_{name}"] = json.loads((tmp_path / f"lin_{name}.json").read_text())[
            "prediction"]["rise_duration_s"]  # fmt: skip
    assert d["lin_chair"] != pytest.approx(d["lin_base"], abs=1e-3)


def test_loso_writes_one_row_per_subject_and_method(cohort, tmp_path):
    root, rises = cohort
    out = tmp_path / "validation.csv"
    assert main(["-q", "validate-prediction", "--results-dir", str(root), *rises,
                 "--out", str(out)]) == 0  # fmt: skip
    v = pd.read_csv(out)
    assert sorted(v["method"].unique()) == sorted(METHODS)
    assert len(v) == 3 * len(METHODS) and set(v["subject"]) == {"s1", "s2", "s3"}
    ok = v[v["status"] == "ok"]
    # no baseline run; no 5xSTS time (one rise per trial: no cycle period, no timing model)
    assert set(ok["method"]) == set(METHODS) - {"baseline", "predicted_five_sts"}
    # given the measured rise time, both predictors end the rise when the person did
    for m in ("predicted_rise_time", "naive_rise_time"):
        assert ok[ok["method"] == m]["standing_err_s"].abs().max() < 1e-6, m
    for col in ("knee_rms_rad", "hip_max_rad", "head_path_rms_m", "seat_off_err_s",
                "peak_knee_rel_err", "joint_rms_mean_phase_rad"):  # fmt: skip
        assert np.isfinite(ok[ok["method"] == "predicted"][col]).all(), col
    # the naive predictor has the measured timing; the prediction's is the duration model's,
    # which with two training subjects is their mean (a slope needs three)
    assert ok[ok["method"] == "naive"]["seat_off_err_s"].isna().all()
    pred = ok[ok["method"] == "predicted"].set_index("subject")
    dur = {p.name: p.duration_s for p in COHORT}
    for s, d in dur.items():
        others = np.mean([v for k, v in dur.items() if k != s])
        assert pred.loc[s, "standing_err_s"] == pytest.approx(others - d, abs=1e-6)
    summary = json.loads(out.with_suffix(".json").read_text())
    med = summary["medians"]["predicted"]
    # the CSV keeps 6 significant digits (float_format "%.6g"), the JSON full precision
    assert med["n"] == 3 and med["joint_rms_mean_rad"] == pytest.approx(
        ok[ok["method"] == "predicted"]["joint_rms_mean_rad"].median(), rel=1e-5)  # fmt: skip
    motions = pd.read_parquet(out.with_name("validation_motions.parquet"))
    assert {"group", "method", "time_from_start_s", "phi3_rad", "phi3_measured_rad"} <= set(
        motions.columns)  # fmt: skip


def test_loso_aggregates_a_subjects_rises(tmp_path):
    """validation.csv: one row per subject and method, the mean over the subject's rises
    (validation_rises.csv); s1's two rises, 0.3 s faster and 0.3 s slower than the
    duration the others predict, give a bias of 0 and a mean absolute error of 0.3 s."""
    from dataclasses import replace

    pairs = write_cohort(tmp_path)
    predicted_s = np.mean([p.duration_s for p in COHORT[1:]])  # s2, s3: 1.8 s
    write_person(tmp_path, replace(COHORT[0], duration_s=predicted_s + 0.3), trial="trial02")
    assert COHORT[0].duration_s == pytest.approx(predicted_s - 0.3)
    rises = [a for s, t in [*pairs, ("s1", "trial02")] for a in ("--rise", s, t)]
    out = tmp_path / "predict" / "validation.csv"
    assert main(["-q", "validate-prediction", "--results-dir", str(tmp_path), *rises,
                 "--out", str(out)]) == 0  # fmt: skip
    per_rise = pd.read_csv(out.with_name("validation_rises.csv"))
    v = pd.read_csv(out)
    assert len(per_rise) == 4 * len(METHODS) and len(v) == 3 * len(METHODS)
    assert set(zip(v["group"], v["method"], strict=True)) == {
        (s, m) for s in ("s1", "s2", "s3") for m in METHODS}  # fmt: skip
    pred = v[v["method"] == "predicted"].set_index("group")
    assert pred.loc["s1", "n_rises"] == 2 and pred.loc["s2", "n_rises"] == 1
    s1 = per_rise[(per_rise["subject"] == "s1") & (per_rise["method"] == "predicted")]
    assert sorted(s1["standing_err_s"]) == pytest.approx([-0.3, 0.3], abs=1e-6)
    assert pred.loc["s1", "standing_err_s"] == pytest.approx(0.0, abs=1e-6)
    assert pred.loc["s1", "standing_abs_err_s"] == pytest.approx(0.3, abs=1e-6)
    for col in ("joint_rms_mean_rad", "knee_max_rad", "peak_knee_rel_err", "head_path_rms_m"):
        assert pred.loc["s1", col] == pytest.approx(s1[col].mean(), rel=1e-5), col  # %.6g
    assert pred.loc["s2", "joint_rms_mean_rad"] == pytest.approx(
        per_rise[(per_rise["subject"] == "s2") & (per_rise["method"] == "predicted")][
            "joint_rms_mean_rad"].item(), rel=1e-5)  # fmt: skip
    # the baseline did not run: no numbers, the status says why
    assert (v[v["method"] == "baseline"]["status"] == "no baseline run").all()
    assert (v[v["method"] == "baseline"]["n_rises"] == 0).all()
    summary = json.loads(out.with_suffix(".json").read_text())
    med, over = summary["medians"]["predicted"], summary["medians_over_rises"]["predicted"]
    assert (med["n"], med["n_rises"], over["n"]) == (3, 4, 4)
    for col in ("joint_rms_mean_rad", "standing_abs_err_s"):
        assert med[col] == pytest.approx(pred[col].median(), rel=1e-5), col
        assert over[col] == pytest.approx(
            per_rise[per_rise["method"] == "predicted"][col].median(), rel=1e-5), col  # fmt: skip
    assert summary["medians"]["baseline"]["n"] == 0


def test_loso_needs_two_groups(cohort, tmp_path, capsys):
    root, _ = cohort
    code = main(["validate-prediction", "--results-dir", str(root), "--rise", "s1", "trial01",
                 "--out", str(tmp_path / "v.csv")])  # fmt: skip
    assert code == 2
    assert "at least two subjects" in capsys.readouterr().err
    assert not (tmp_path / "v.csv").exists()


def test_peak_torques_against_the_top_down_and_the_bottom_up_route(tmp_path):
    """compare(): the peak torque errors against the invdyn stage's main route and, for knee
    and ankle, against the bottom-up route; NaN where the table has no bottom-up columns."""
    from sts_pipeline.predict.validation import MeasuredTorques, MethodMotion, compare

    write_person(tmp_path, COHORT[0])
    r = read_rise(tmp_path, COHORT[0].name)
    inv = pd.read_parquet(tmp_path / "invdyn" / "s1" / "trial01.parquet")
    tau = inv[[f"tau_{j}_measured_Nm_per_side" for j in ("hip", "knee", "ankle")]].to_numpy()
    t = inv["time_s"].to_numpy()
    motion = MethodMotion(t=t, q=r.q, head_xy=None, tau=tau,
                          events_s=(r.start_s, r.seat_off_s, r.standing_s))  # fmt: skip
    both = MeasuredTorques(t=t, tau=1.25 * tau, bottom_up=0.8 * tau[:, 1:])
    row = compare(r, motion, tau_measured=both)
    for j in ("hip", "knee", "ankle"):
        assert row[f"peak_{j}_rel_err"] == pytest.approx(1 / 1.25 - 1)
        assert row[f"peak_{j}_Nm_per_kg"] > 0
    for j in ("knee", "ankle"):
        assert row[f"peak_{j}_bottomup_rel_err"] == pytest.approx(1 / 0.8 - 1)
        assert row[f"peak_{j}_bottomup_Nm_per_kg"] == pytest.approx(
            0.8 * row[f"peak_{j}_Nm_per_kg"])  # fmt: skip
    assert "peak_hip_bottomup_rel_err" not in row  # the chair acts on the thigh
    row = compare(r, motion, tau_measured=MeasuredTorques(t=t, tau=tau))
    assert np.isnan(row["peak_knee_bottomup_rel_err"]) and row["peak_knee_rel_err"] == 0


def test_predict_with_a_timing_input(cohort, tmp_path, capsys):
    """--rise-duration-s sets the rise and the JSON says so; without it the JSON says the
    duration model timed it; a 5xSTS time needs a timing model (the cohort's trials have one
    rise each: none), and --condition must name a --rise."""
    root, rises = cohort
    runs = {}
    for name, extra in (("model", ()), ("given", ("--rise-duration-s", "1.2"))):
        assert main(predict_argv(root, tmp_path / f"{name}.parquet", *extra)) == 0
        runs[name] = json.loads((tmp_path / f"{name}.json").read_text())["prediction"]
    assert runs["model"]["timing"]["source"] == "duration_model"
    assert "no timing input" in runs["model"]["timing"]["note"]
    assert runs["given"]["timing"]["source"] == "rise_duration"
    assert runs["given"]["rise_duration_s"] == pytest.approx(1.2)
    assert runs["model"]["rise_duration_s"] != pytest.approx(1.2, abs=0.05)
    capsys.readouterr()
    out = tmp_path / "five.parquet"
    assert main(predict_argv(root, out, "--five-sts-s", "10")) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no timing model" in err[0] and not out.exists()
    assert main(["-q", "template", "--results-dir", str(root), *rises, "--condition", "s9",
                 "trial01", "fast", "--out", str(tmp_path / "t.json")]) == 2  # fmt: skip
    assert "no --rise names" in capsys.readouterr().err


def test_a_template_without_a_chair_law_borrows_one(cohort, tmp_path, capsys):
    """A template of rises without a chair plate has no chair law: its prediction says so
    and simulates no chair force; --chair-law-from takes another template's law."""
    root, _ = cohort
    doc = json.loads((root / "predict/template.json").read_text())
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps({**doc, "contact": None}))
    runs = {}
    for name, extra in (
        ("none", ()),
        ("borrowed", ("--chair-law-from", str(root / "predict/template.json"))),
    ):
        argv = predict_argv(root, tmp_path / f"{name}.parquet", *extra)
        argv[argv.index("--template") + 1] = str(bare)
        assert main(argv) == 0
        runs[name] = (json.loads((tmp_path / f"{name}.json").read_text())["prediction"],
                      pd.read_parquet(tmp_path / f"{name}.parquet"))  # fmt: skip
    law, table = runs["none"]
    assert law["chair_law"]["source"] == "none" and "no chair force" in law["chair_law"]["note"]
    assert table["chair_Fby_N"].abs().max() == 0.0
    law, table = runs["borrowed"]
    assert law["chair_law"]["source"].endswith("template.json")
    assert table["chair_Fby_N"].iloc[0] > 100  # the seat carries the seated body
    argv = predict_argv(root, tmp_path / "x.parquet", "--chair-law-from", str(bare))
    assert main(argv) == 2
    assert "has no chair law either" in capsys.readouterr().err
