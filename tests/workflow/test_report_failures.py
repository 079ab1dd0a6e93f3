"""A failed job costs its own rows, not the report (issue 29, item 4).

Real Snakemake runs of a small copy of the CI cohort (config/ci.yaml's subject, one
simulate run, no baseline, QP or OpenSim): one trial's c3d truncated (``sts ingest``
exits 2), and a single-subject cohort with the prediction on (its leave-one-subject-out
validation exits 2). In both the workflow exits non-zero and its onerror handler builds
the report of everything that exists, with a "What failed" row carrying the job's
error line and log path. Once the trial is fixed, the next run recomputes it and the
report (a report built after a failure holds no complete.json, which the report rule
declares); before that, ``sts check`` names the missing outputs and points at the report.
"""

from __future__ import annotations

import html as htmllib
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from sts_pipeline.cli import main as sts_main
from sts_pipeline.report.sections import SECTIONS

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
FAST = {
    "simulate": {
        "approaches": ["one"],
        "postures": ["none"],
        "controllers": ["analytic"],
        "triple_pendulum": False,
        "qp": {"enabled": False},
    },
    "baseline": {"enabled": False},
    "invdyn": {"true_body": False},
    "opensim": {"enabled": False, "moco": {"enabled": False}},
}


def _synth(folder: Path, trials: int) -> None:
    """The CI cohort's trials (config/ci.yaml's synth entry) as raw files in ``folder``."""
    entry = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())["synth"][0]
    argv = ["synth", "--subject", entry["cohort"], "--trials", str(trials),
            "--seed", str(entry["seed"]), "--out", str(folder)]  # fmt: skip
    assert sts_main(argv) == 0


def _config(workdir: Path, trials: list[str], simulate: list[str], extra: dict) -> Path:
    """config/ci.yaml's subject with ``trials`` (raw files under raw/ci, no synth rule: the
    test writes them), the first averaged, ``simulate`` simulated, and FAST's methods."""
    ci = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    subject = dict(ci["subjects"]["ci"])
    subject["trials"] = {t: f"ci/{t}.c3d" for t in trials}
    subject["average_trials"] = trials[:1]
    subject["simulate_trials"] = simulate
    config = {"raw_dir": "raw", "results_dir": "results/t", "subjects": {"ci": subject}}
    config |= FAST | extra
    path = workdir / "config.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def _snakemake(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [*SNAKEMAKE, "--cores", "2", "--snakefile", str(REPO / "Snakefile"),
         "--directory", str(workdir), "--configfile", str(workdir / "config.yaml"), *args],
        capture_output=True, text=True, cwd=workdir,
    )  # fmt: skip


def _section(html: str, sid: str) -> str:
    start = html.index(f'<section id="{sid}">')
    return html[start : html.index("</section>", start)]


def _failed_rows(html: str) -> list[str]:
    """The rows of the "What failed" table, as HTML."""
    part = _section(html, "failed")
    return part.split('<tr class="failed">')[1:]


@pytest.mark.slow
def test_a_corrupt_trial_is_listed_and_every_other_run_shown_then_recomputed(tmp_path, capsys):
    start = time.perf_counter()
    _synth(tmp_path / "raw" / "ci", trials=2)
    good = (tmp_path / "raw" / "ci" / "trial02.c3d").read_bytes()
    (tmp_path / "raw" / "ci" / "trial02.c3d").write_bytes(good[:3000])  # truncated c3d
    _config(tmp_path, ["trial01", "trial02"], ["trial01", "trial02"], {})
    results = tmp_path / "results" / "t"

    run = _snakemake(tmp_path)
    assert run.returncode != 0, "a failed job must leave the run visibly failed"
    html = (results / "report" / "index.html").read_text()
    assert not (results / "report" / "complete.json").exists()
    rows = _failed_rows(html)
    assert len(rows) == 1, rows
    log = results / "logs" / "ingest" / "ci" / "trial02.log"
    reason = log.read_text().strip().splitlines()[-1].split(": error: ", 1)[1]
    assert "truncated c3d" in reason
    for cell in ("ingest", "trial02", htmllib.escape(reason), str(log.relative_to(tmp_path))):
        assert cell in rows[0], cell
    assert "What failed</b>" in _section(html, "glance")
    assert "The workflow did not finish" in _section(html, "failed")
    # every other run as normal: trial01's simulation has a result
    summary = pd.read_csv(results / "report" / "summary.csv")
    runs = summary[summary["status"] != "reference"]
    assert runs[["trial", "status"]].values.tolist() == [["trial01", "ok"]]
    assert [sid for sid, _ in SECTIONS].index("failed") == 1  # right after the glance
    # sts check (it runs the Snakefile of its folder) names the missing outputs, the failed
    # job's among them, and points at the report
    for name in ("Snakefile", "workflow", "profiles"):
        (tmp_path / name).symlink_to(REPO / name)
    code = sts_main(["-q", "check", "--directory", str(tmp_path), "--configfile", "config.yaml"])
    out = capsys.readouterr().out
    assert code == 3
    assert "results/t/ingest/ci/trial02/meta.json: missing (rule ingest)" in out
    assert "results/t/report/complete.json: missing (rule report)" in out
    assert "a job failed: results/t/report/index.html lists what failed" in out
    # a rerun with nothing fixed retries the failed job (and fails again), not "nothing to do"
    dry = _snakemake(tmp_path, "-n")
    assert dry.returncode == 0 and "Nothing to be done" not in dry.stdout + dry.stderr
    planned = dry.stdout + dry.stderr
    assert "ingest/ci/trial02/meta.json" in planned and "report/complete.json" in planned
    first = time.perf_counter()

    # the input fixed: the rerun recomputes trial02 and the report, which then is complete
    (tmp_path / "raw" / "ci" / "trial02.c3d").write_bytes(good)
    run = _snakemake(tmp_path)
    assert run.returncode == 0, (run.stdout + run.stderr)[-3000:]
    assert (results / "report" / "complete.json").exists()
    html = (results / "report" / "index.html").read_text()
    assert _failed_rows(html) == [] and "Nothing failed" in _section(html, "failed")
    summary = pd.read_csv(results / "report" / "summary.csv")
    runs = summary[summary["status"] != "reference"]
    assert sorted(runs[["trial", "status"]].values.tolist()) == [
        ["trial01", "ok"],
        ["trial02", "ok"],
    ]
    dry = _snakemake(tmp_path, "-n")
    assert "Nothing to be done" in dry.stdout + dry.stderr
    end = time.perf_counter()
    print(f"corrupt trial: failed run {first - start:.0f} s, rerun {end - first:.0f} s")


@pytest.mark.slow
def test_a_single_subject_prediction_failure_still_gets_a_report(tmp_path):
    start = time.perf_counter()
    _synth(tmp_path / "raw" / "ci", trials=1)
    person = {"height_m": 1.6, "mass_kg": 50.0, "chair_height_m": 0.45}
    _config(tmp_path, ["trial01"], [], {"predict": {"enabled": True, "people": {"p": person}}})
    results = tmp_path / "results" / "t"

    run = _snakemake(tmp_path)
    assert run.returncode != 0
    html = (results / "report" / "index.html").read_text()
    failed_logs = [
        p for p in sorted((results / "logs" / "predict").rglob("*.log"))
        if ": error: " in p.read_text()
    ]  # fmt: skip
    assert failed_logs, "a cohort of one subject should fail a prediction job"
    rows = _failed_rows(html)
    assert len(rows) == len(failed_logs)
    for row, log in zip(rows, failed_logs, strict=True):
        reason = log.read_text().strip().splitlines()[-1].split(": error: ", 1)[1]
        assert "predict" in row and log.stem in row and str(log.relative_to(tmp_path)) in row
        assert htmllib.escape(reason) in row
    # what did not fail is shown: the subject's data and the jobs of the predictions
    assert "trial01" in _section(html, "data")
    assert "Prediction" in _section(html, "prediction")
    print(f"single-subject prediction: {time.perf_counter() - start:.0f} s")
