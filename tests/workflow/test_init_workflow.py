"""A lab's first day: `sts init` on each real folder of ../shared/data, then the workflow on
that config with no edit. The vaila child clip runs to the report (about 2 min on 2 loaded
cores); the three OpenCap folders run to inverse dynamics (the stages that read the subject's
values) and their whole workflow is planned (a dry run to the report), so CI stays short.
Their full runs, measured: docs/real_data.md, "Measured runs"."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from shared_data import shared_folder

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "--cores", "2"]


def _init(name: str, tmp_path: Path) -> tuple[Path, Path]:
    config, results = tmp_path / "lab.yaml", tmp_path / "results"
    subprocess.run([sys.executable, "-m", "sts_pipeline.cli", "-q", "init",
                    str(shared_folder(name)), "--out", str(config), "--results-dir",
                    str(results)], cwd=REPO, check=True)  # fmt: skip
    return config, results


def _snakemake(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*SNAKEMAKE, *args], cwd=REPO, capture_output=True, text=True)


@pytest.mark.slow
@pytest.mark.realdata
def test_init_config_runs_to_the_report(tmp_path):
    config, results = _init("vaila-child-pig", tmp_path)
    run = _snakemake("--configfile", str(config))
    assert run.returncode == 0, run.stderr[-3000:]
    html = (results / "report" / "index.html").read_text()
    assert "C3D_to_CSV_01" in html


@pytest.mark.slow
@pytest.mark.realdata
@pytest.mark.parametrize("name", ["opencap-sts1", "opencap-expert1", "opencap-s4"])
def test_init_config_runs_to_inverse_dynamics_and_plans_the_report(tmp_path, name):
    config, results = _init(name, tmp_path)
    run = _snakemake("--until", "invdyn", "--configfile", str(config))
    assert run.returncode == 0, run.stderr[-3000:]
    assert list((results / "invdyn").glob("*/*.parquet"))
    plan = _snakemake("-n", "--configfile", str(config))
    assert plan.returncode == 0, plan.stderr[-3000:]
    assert "report" in plan.stdout + plan.stderr
