"""The synthetic cohort's calibration data (issue 31, item 3): sts_pipeline/synth/real_rises.json
regenerated from the public recordings through the workflow (ingest, sagittal, model of
config/real_cohort.yaml's normal-condition trials, in a temporary folder) agrees with the
committed file; and the statistics are what their definitions say on a known rise."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from shared_data import require, shared_data

from sts_pipeline.synth import real_rises as R

REPO = Path(__file__).resolve().parents[2]


def test_phase_times_register_at_seat_off():
    s = R.normalised_time(5)
    t = R.phase_times(1.0, 1.4, 2.2, s)
    assert s.shape == (9,) and s[4] == 1.0
    np.testing.assert_allclose(t[[0, 2, 4, 6, 8]], [1.0, 1.2, 1.4, 1.8, 2.2])


def test_statistics_of_two_rises():
    a = {"start_to_seat_off_s": 0.2, "seat_off_to_standing_s": 0.5, "rise_s": 0.7,
         "peak_trunk_flexion_rad": 0.4, "q_rad": np.zeros((3, 4))}  # fmt: skip
    b = {**a, "start_to_seat_off_s": 0.4, "rise_s": 0.9, "q_rad": np.ones((3, 4))}
    st = R.statistics([a, b])
    assert st["n"] == 2
    assert st["start_to_seat_off_s"]["mean"] == pytest.approx(0.3)
    assert st["start_to_seat_off_s"]["sd"] == pytest.approx(np.sqrt(0.02))
    assert st["seat_off_to_standing_s"]["sd"] == 0.0
    np.testing.assert_allclose(st["q_mean_rad"], 0.5)
    np.testing.assert_allclose(st["q_sd_rad"], np.sqrt(0.5))


def test_kinematic_rises_take_the_recorded_kinematic_seat_off():
    from sts_pipeline.predict.rises import MeasuredRise

    base = {f: None for f in MeasuredRise.__dataclass_fields__}
    base.update(subject="s", trial="t", start_s=1.0, seat_off_s=1.6, standing_s=2.2,
                seat_off_rule="chair_force", kinematic_seat_off_s=1.4, rise_index=0)  # fmt: skip
    rise = MeasuredRise(**base)
    (k,) = R.kinematic_rises([rise])
    assert (k.seat_off_s, k.seat_off_rule) == (1.4, "kinematic")
    assert k.durations_s == pytest.approx((0.4, 0.8))
    with pytest.raises(ValueError, match="s/t rise 0: its events record no kinematic"):
        R.kinematic_rises([MeasuredRise(**{**base, "kinematic_seat_off_s": None})])
    with pytest.raises(ValueError, match="outside its rise"):
        R.kinematic_rises([MeasuredRise(**{**base, "kinematic_seat_off_s": 2.5})])


def test_committed_file_is_self_consistent():
    doc = R.load()
    normal = doc["conditions"]["normal"]
    assert normal["n"] == sum(r["condition"] == "normal" for r in doc["rises"]) == 8
    assert normal["subjects"] == ["opencap_expert1", "opencap_sts1"]
    for r in doc["rises"]:
        assert r["start_s"] < r["seat_off_s"] < r["standing_s"]
    for c in doc["conditions"].values():
        m = c["rise_s"]["mean"]
        assert m == pytest.approx(
            c["start_to_seat_off_s"]["mean"] + c["seat_off_to_standing_s"]["mean"], abs=2e-6
        )
        assert np.asarray(c["q_mean_rad"]).shape == (len(doc["s"]), 4)
    assert len(doc["provenance"]["raw_sha256"]) >= 2 and doc["provenance"]["commit"]


NORMAL = {"opencap_sts1": ["STS1"], "opencap_expert1": ["STS1"]}


def test_regenerated_from_the_recordings(tmp_path):
    """The normal rises through the workflow's own rules, then the calibration command."""
    config = yaml.safe_load((REPO / "config" / "real_cohort.yaml").read_text())
    files = []
    for subject, trials in NORMAL.items():
        cfg = config["subjects"][subject]
        cfg["trials"] = {t: cfg["trials"][t] for t in trials}
        files += [e["markers"] for e in cfg["trials"].values()]
        files += [cfg["static"]["markers"]] if cfg.get("static") else []
    config["subjects"] = {s: config["subjects"][s] for s in NORMAL}
    require(*files)
    config["raw_dir"] = str(shared_data().resolve())
    config["results_dir"] = "results"
    configfile = tmp_path / "normal.yaml"
    configfile.write_text(yaml.safe_dump(config, sort_keys=False))
    targets = [f"results/model/{s}.json" for s in NORMAL]
    targets += [f"results/sagittal/{s}/{t}.{ext}" for s, ts in NORMAL.items() for t in ts
                for ext in ("parquet", "events.json")]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(REPO),
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}  # fmt: skip
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", *targets, "--cores", "2", "--snakefile",
         str(REPO / "Snakefile"), "--directory", str(tmp_path), "--configfile", str(configfile)],
        capture_output=True, text=True, cwd=tmp_path, env=env, timeout=900,
    )  # fmt: skip
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    out = tmp_path / "real_rises.json"
    assert R.main(["--results-dir", str(tmp_path / "results"), "--config", str(configfile),
                   "--out", str(out)]) == 0  # fmt: skip
    new, committed = R.load(out), R.load()
    committed["conditions"] = {"normal": committed["conditions"]["normal"]}
    assert R.compare(committed, new) == []
    raw = new["provenance"]["raw_sha256"]
    assert (
        raw["opencap-sts1/STS1_markers.trc"]
        == (committed["provenance"]["raw_sha256"]["opencap-sts1/STS1_markers.trc"])
    )


def test_check_mode_reports_a_difference(tmp_path, capsys):
    doc = R.load()
    doc["conditions"]["normal"]["rise_s"]["mean"] += 0.01
    bad = tmp_path / "bad.json"
    bad.write_text(R.dumps_json(doc))
    if not (REPO / "results" / "real_cohort").is_dir():
        pytest.skip("no results/real_cohort in this checkout (run config/real_cohort.yaml)")
    assert R.main(["--check", "--out", str(bad)]) == 1
    assert "normal rise_s mean" in capsys.readouterr().out


def test_fit_measures_a_rise_as_sts_sagittal_does(tmp_path):
    """``design.measured_rise`` (what the fit to the real rises scores, on the true motion)
    against the events ``sts sagittal`` finds in the generated c3d of the same trial (f170's
    fitted rise): rise start, kinematic seat-off (the real rises' definition) and standing."""
    from dataclasses import fields

    from sts_pipeline import cli
    from sts_pipeline.synth import build_subject
    from sts_pipeline.synth.cohort import subject_specs
    from sts_pipeline.synth.design import measured_rise
    from sts_pipeline.synth.motion import RiseParameters

    cfg = yaml.safe_load((REPO / "config" / "cohort.yaml").read_text())["subjects"]["f170"]
    out = tmp_path / "f170"
    argv = ["-q", "synth", "--subject", "f170", "--trials", "1", "--seed", "3", "--out"]
    assert cli.main([*argv, str(out), "--motion", "real"]) == 0
    assert cli.main(["-q", "ingest", str(out / "trial01.c3d"), "--out", str(tmp_path / "i")]) == 0
    argv = [
        "-q",
        "sagittal",
        "--ingest-dir",
        str(tmp_path / "i"),
        "--out",
        str(tmp_path / "s.parquet"),
    ]
    for key in ("foot_length_m", "head_offset_m", "chair_plate", "feet_plate", "height_m",
                "chair_height_m"):  # fmt: skip
        argv += [f"--{key.replace('_', '-')}", str(cfg[key]).strip("[]").replace(" ", "")]
    assert cli.main([*argv, "--body-mass-kg", str(cfg["mass_kg"])]) == 0
    ev = yaml.safe_load((tmp_path / "s.events.json").read_text())
    rise = ev["rises"][ev["selected_rise"]]
    kin = ev["seat_off_threshold"]["kinematic_seat_off"][ev["selected_rise"]]["seat_off_s"]
    truth = yaml.safe_load((out / "trial01.truth.json").read_text())
    names = {f.name for f in fields(RiseParameters)}
    params = RiseParameters(**{k: v for k, v in truth["rise_parameters"].items() if k in names})
    subject = build_subject(subject_specs("real")["f170"])
    got = measured_rise(subject, subject.spec.leg_path, params, R.normalised_time())
    p1, p2 = got["phases_s"]
    assert kin - rise["start_s"] == pytest.approx(p1, abs=0.03)
    assert rise["standing_s"] - kin == pytest.approx(p2, abs=0.03)
    # the recorded seat-off stays the chair force's (the truth's lambda = 1)
    assert rise["seat_off_s"] == pytest.approx(truth["seat_off_s"], abs=0.01)
