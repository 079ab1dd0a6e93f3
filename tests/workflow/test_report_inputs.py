"""The report lists every run the workflow made, whatever the config leaves to the schema.

Issue 13, acceptance 1: with a config that gives only ``subjects:`` (the simulation
settings from the schema's defaults) or a partial ``simulate:`` block, summary.csv has a
row for every simulate and baseline JSON that Snakemake produced: the report reads the
results tree, not the config.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def _config(tmp: Path, name: str, extra: dict) -> Path:
    """config/ci.yaml reduced to what the schema requires (and the synth entry of its raw
    data), plus ``extra``."""
    ci = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    config = {k: ci[k] for k in ("raw_dir", "results_dir", "synth", "subjects")}
    config.update(extra)
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def _run(workdir: Path, configfile: Path) -> Path:
    result = subprocess.run(
        [*SNAKEMAKE, "--cores", "2", "--snakefile", str(REPO / "Snakefile"),
         "--directory", str(workdir), "--configfile", str(configfile)],
        capture_output=True, text=True, cwd=workdir,
    )  # fmt: skip
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    results_dir = yaml.safe_load(configfile.read_text())["results_dir"]
    return workdir / results_dir


def _assert_one_row_per_json(results: Path) -> int:
    csv = pd.read_csv(results / "report" / "summary.csv")
    runs = csv[csv["status"] != "reference"]
    produced = {
        *((p.parts[-3], p.parts[-2], p.stem) for p in results.glob("simulate/*/*/*.json")),
        *((p.parts[-2], p.stem, "baseline") for p in results.glob("baseline/*/*.json")),
    }
    assert produced, "the workflow produced no simulate or baseline output"

    def stem(r: dict) -> str:
        if r["method"] == "baseline":
            return "baseline"
        if not isinstance(r["approach"], str):  # a method without approach/posture (moco)
            return r["controller"]
        return f"{r['approach']}_{r['posture']}_{r['controller']}"

    listed = {(r["subject"], r["trial"], stem(r)) for r in runs.to_dict("records")}
    assert listed == produced
    assert len(runs) == len(produced)
    # every run is listed with its result (Moco says skipped without the opensim package)
    assert runs["status"].isin(["ok", "failed", "skipped"]).all()
    return len(produced)


@pytest.mark.slow
def test_report_lists_every_run_of_a_partial_block_and_of_schema_defaults(tmp_path):
    start = time.perf_counter()
    partial = tmp_path / "partial"
    partial.mkdir()
    results = _run(partial, _config(tmp_path, "partial", {"simulate": {"approaches": ["one"]}}))
    # approach one x 4 postures + triple + QP, what-if, knee limit (schema defaults); baseline;
    # Moco (opensim.moco.enabled by default)
    assert _assert_one_row_per_json(results) == 4 + 1 + 3 + 1 + 1
    html = (results / "report" / "index.html").read_text()
    assert "no baseline output" not in html and "no QP output" not in html

    # only subjects: the defaults add approach two; the runs both configs share are reused
    # (same parameters, so Snakemake keeps them) to keep the test short
    full = tmp_path / "defaults"
    shutil.copytree(partial, full, ignore=shutil.ignore_patterns("locks", "incomplete"))
    results = _run(full, _config(tmp_path, "only_subjects", {}))
    assert _assert_one_row_per_json(results) == 4 + 4 + 1 + 3 + 1 + 1
    print(f"test_report_inputs: {time.perf_counter() - start:.0f} s")
