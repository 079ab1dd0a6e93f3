"""A lab's first day: `sts init` on a real folder, then the workflow on that config, with no
edit, to the report (the smallest shared folder: the vaila child clip)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SHARED_DATA = Path(os.environ.get("STS_SHARED_DATA", REPO / ".." / "shared" / "data"))


@pytest.mark.slow
@pytest.mark.realdata
def test_init_config_runs_to_the_report(tmp_path):
    folder = SHARED_DATA / "vaila-child-pig"
    if not folder.is_dir():
        pytest.skip(f"real recordings not found: {folder} (set STS_SHARED_DATA)")
    config = tmp_path / "lab.yaml"
    results = tmp_path / "results"
    sts = [sys.executable, "-m", "sts_pipeline.cli"]
    subprocess.run([*sts, "-q", "init", str(folder), "--out", str(config),
                    "--results-dir", str(results)], cwd=REPO, check=True)  # fmt: skip
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "2", "--configfile", str(config)],
        cwd=REPO, capture_output=True, text=True,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-3000:]
    html = (results / "report" / "index.html").read_text()
    assert "C3D_to_CSV_01" in html
