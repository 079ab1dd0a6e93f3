"""Small workflow runs for the workflow tests (imported by name: tests/ is on sys.path).

``partial_run`` (the fixture in tests/workflow/conftest.py): config/ci.yaml reduced to what
the schema requires plus a partial ``simulate:`` block (approach one), in a folder whose
raw_dir, results_dir and recording paths hold a space and non-ASCII characters.
test_report_inputs checks that its report lists every run, test_spaces the quoting
(issue 15): one run instead of one per test.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
#: the folders of the run, with a space and non-ASCII characters (test_spaces)
RAW_DIR, RESULTS_DIR, COHORT_DIR = "raw dir é", "results dir ü", "ci/ci ø"


@dataclass(frozen=True)
class WorkflowRun:
    """A finished run: its working folder, config file and results folder."""

    workdir: Path
    configfile: Path
    results: Path


def ci_config(tmp: Path, name: str, extra: dict) -> Path:
    """config/ci.yaml reduced to what the schema requires (its synth entry and subjects, in
    the spaced folders), plus ``extra``."""
    ci = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    config = {"raw_dir": RAW_DIR, "results_dir": RESULTS_DIR}
    config["synth"] = [{**ci["synth"][0], "out": COHORT_DIR}]
    subjects = ci["subjects"]
    for entry in subjects.values():
        entry["trials"] = {t: f"{COHORT_DIR}/{t}.c3d" for t in entry["trials"]}
    config["subjects"] = subjects
    config.update(extra)
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False, allow_unicode=True))
    return path


def run_workflow(workdir: Path, configfile: Path) -> WorkflowRun:
    """``snakemake --cores 2`` in ``workdir``, with this checkout's ``sts`` on PATH."""
    env = {**os.environ, "PYTHONPATH": str(REPO),
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}  # fmt: skip
    result = subprocess.run(
        [*SNAKEMAKE, "--cores", "2", "--snakefile", str(REPO / "Snakefile"),
         "--directory", str(workdir), "--configfile", str(configfile)],
        capture_output=True, text=True, cwd=workdir, env=env, timeout=1800,
    )  # fmt: skip
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    results_dir = yaml.safe_load(configfile.read_text(encoding="utf-8"))["results_dir"]
    return WorkflowRun(workdir, configfile, workdir / results_dir)
