"""The Snakemake workflow: it parses, the configs validate, bad configs fail early."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]

SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def dry_run(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run(
        [*SNAKEMAKE, "-n", "--cores", "1", "--snakefile", str(REPO / "Snakefile"), *args],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


@pytest.mark.parametrize("configfile", [None, "config/ci.yaml"])
def test_dry_run_plans_every_stage(configfile, tmp_path):
    args = ["--directory", str(tmp_path)]
    shutil.copytree(REPO / "config", tmp_path / "config")
    if configfile:
        args += ["--configfile", str(tmp_path / configfile)]
    result = dry_run(*args)
    assert result.returncode == 0, result.stderr[-2000:]
    for rule in (
        "ingest",
        "sagittal",
        "model",
        "contact",
        "invdyn",
        "simulate",
        "baseline",
        "report",
    ):
        assert f"\n{rule} " in result.stdout or f"\n{rule}  " in result.stdout, rule
    assert "synth_" in result.stdout


def test_ci_config_replaces_default_subjects(tmp_path):
    shutil.copytree(REPO / "config", tmp_path / "config")
    result = dry_run("--directory", str(tmp_path), "--configfile", str(tmp_path / "config/ci.yaml"))
    assert result.returncode == 0, result.stderr[-2000:]
    assert "thesis" not in result.stdout.replace("config", "")  # no demo subject leaks in


def test_invalid_config_fails_before_any_job(tmp_path):
    config = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    config["subjects"]["ci"]["mass_kg"] = -3
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    result = dry_run("--directory", str(tmp_path), "--configfile", str(bad))
    assert result.returncode != 0
    message = result.stdout + result.stderr
    assert "mass_kg" in message and "-3" in message
    assert "Job stats" not in message
