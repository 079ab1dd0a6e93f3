"""A workflow run whose raw_dir, results_dir and recording paths hold a space and non-ASCII
characters completes (issue 15: the shell commands were unquoted). Slow: one small run."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]

CONFIG = {
    "raw_dir": "raw dir é",
    "results_dir": "results dir ü",
    "synth": [{"subject": "ci", "cohort": "ci", "trials": 2, "seed": 7, "out": "ci/ci ø"}],
    "subjects": {
        "ci": {
            "height_m": 1.59, "mass_kg": 48.0, "foot_length_m": 0.17, "chair_height_m": 0.45,
            "head_offset_m": 0.1536, "chair_plate": 1, "feet_plate": 2,
            "trials": {"trial01": "ci/ci ø/trial01.c3d", "trial02": "ci/ci ø/trial02.c3d"},
            "simulate_trials": ["trial02"],
        }
    },
    "simulate": {"approaches": ["one"], "postures": ["inertia"], "controllers": ["analytic"],
                 "triple_pendulum": False, "qp": {"enabled": False}},
    "baseline": {"enabled": False},
    "contact": {"starts": 2},
}  # fmt: skip


@pytest.mark.slow
def test_workflow_completes_with_spaces_and_non_ascii(tmp_path):
    work = tmp_path / "my study ä"
    work.mkdir()
    config = work / "cfg.yaml"
    config.write_text(yaml.safe_dump(CONFIG, allow_unicode=True))
    env = {**os.environ, "PYTHONPATH": str(REPO),
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}  # fmt: skip
    result = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "2", "--snakefile", str(REPO / "Snakefile"),
         "--directory", str(work), "--configfile", str(config)],
        capture_output=True, text=True, env=env, timeout=1800,
    )  # fmt: skip
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    results = work / "results dir ü"
    assert (results / "report/index.html").is_file()
    assert (results / "simulate/ci/trial02/one_inertia_analytic.json").is_file()
    assert (results / "logs/simulate/ci/trial02/one_inertia_analytic.log").is_file()
    assert not (work / "logs").exists()
