"""After the end-to-end CI-cohort run (`make e2e`): a second run does nothing, and deleting one
trial's output reruns only what depends on it. Skipped unless STS_E2E_CONFIG names the config
of a completed run (make e2e sets it)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
CONFIG = os.environ.get("STS_E2E_CONFIG")

pytestmark = pytest.mark.skipif(
    not CONFIG, reason="needs a completed workflow run (make e2e sets STS_E2E_CONFIG)"
)


def snakemake(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "1", f"--configfile={CONFIG}", *args],
        capture_output=True,
        text=True,
        cwd=REPO,
    )


def planned_jobs(*targets: str) -> dict[str, int]:
    result = snakemake("-n", *targets)
    assert result.returncode == 0, result.stderr[-2000:]
    if "Nothing to be done" in result.stdout + result.stderr:
        return {}
    table = result.stdout.split("Job stats:")[1].split("\n\n")[0]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.M)}


def test_second_run_does_nothing():
    assert planned_jobs() == {}


def _first_subject() -> tuple[str, dict, Path]:
    config = yaml.safe_load((REPO / CONFIG).read_text())
    subject, cfg = next(iter(config["subjects"].items()))
    return subject, cfg, REPO / config["results_dir"]


def test_changed_events_file_reruns_every_stage_that_reads_it():
    """The events JSON is a declared input of every rule whose stage reads it (model, contact,
    invdyn, simulate, baseline), so changing it schedules them, and nothing upstream."""
    subject, cfg, results = _first_subject()
    averaged = cfg.get("average_trials") or list(cfg["trials"])
    simulated = cfg.get("simulate_trials") or list(cfg["trials"])
    trial = next(t for t in simulated if t in averaged)
    events = results / "sagittal" / subject / f"{trial}.events.json"
    original, stat = events.read_bytes(), events.stat()
    try:
        changed = json.loads(original)
        changed["test_marker"] = "changed by test_e2e_rerun"
        events.write_text(json.dumps(changed))
        jobs = planned_jobs()
    finally:
        events.write_bytes(original)
        os.utime(events, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    expected = {"model", "invdyn", "simulate", "baseline", "report"}
    if str(cfg.get("chair_plate", "none")) != "none":
        expected.add("contact")
    assert expected <= set(jobs), jobs
    assert "sagittal" not in jobs and "ingest" not in jobs
    assert planned_jobs() == {}  # restored: nothing to do again


def test_every_output_hashes_the_events_file_it_read():
    """Provenance: each JSON of a stage that reads the events file lists its content hash."""
    subject, cfg, results = _first_subject()
    simulated = cfg.get("simulate_trials") or list(cfg["trials"])
    for trial in simulated:
        events = str((results / "sagittal" / subject / f"{trial}.events.json").relative_to(REPO))
        outputs = [results / "invdyn" / subject / f"{trial}.json"]
        outputs += sorted((results / "simulate" / subject / trial).glob("*.json"))
        outputs += [p for p in [results / "baseline" / subject / f"{trial}.json"] if p.is_file()]
        assert len(outputs) > 2
        for out in outputs:
            inputs = json.loads(out.read_text())["provenance"]["inputs"]
            assert events in inputs, f"{out} does not hash {events}"


def test_deleting_one_trial_output_reruns_only_its_dependants(tmp_path):
    """Snakemake leaves a deleted intermediate file alone while everything downstream is
    newer (by design: snakemake/snakemake#1978), so the user asks for the file; only that job
    reruns, and since it reproduces the same bytes nothing downstream has to."""
    config = yaml.safe_load((REPO / CONFIG).read_text())
    subject, cfg = next(iter(config["subjects"].items()))
    simulated = set(cfg.get("simulate_trials") or cfg["trials"])
    trial = next(t for t in cfg["trials"] if t not in simulated)
    target = REPO / config["results_dir"] / "invdyn" / subject / f"{trial}.parquet"
    backup = tmp_path / target.name
    shutil.copy2(target, backup)
    target.unlink()
    try:
        assert planned_jobs() == {}  # Snakemake's policy for deleted intermediates
        relative = str(target.relative_to(REPO))
        assert planned_jobs(relative) == {"invdyn": 1, "total": 1}
        rebuilt = snakemake(relative)
        assert rebuilt.returncode == 0, rebuilt.stderr[-2000:]
        assert target.read_bytes() == backup.read_bytes()  # the stage is deterministic
        # Snakemake compares content: the same bytes need no rerun of the report downstream
        assert planned_jobs() == {}
    finally:
        if not target.is_file():
            shutil.copy2(backup, target)


def test_report_of_the_run_has_no_missing_value_words():
    """The real page of the run, not only the fixture's (tests/report/test_missing_values.py):
    no "nan", "NaN" or "None" in its visible text (issue 29, item 5)."""
    from page_words import missing_words

    config = yaml.safe_load((REPO / CONFIG).read_text())
    page = REPO / config.get("results_dir", "results") / "report" / "index.html"
    assert page.is_file(), page
    assert missing_words(page.read_text()) == []
