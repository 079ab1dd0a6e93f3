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
