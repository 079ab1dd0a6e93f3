"""The report lists every run the workflow made, whatever the config leaves to the schema.

Issue 13, acceptance 1: with a config that gives only ``subjects:`` (the simulation
settings from the schema's defaults) or a partial ``simulate:`` block, summary.csv has a
row for every simulate and baseline JSON that Snakemake produced: the report reads the
results tree, not the config.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

import pandas as pd
import pytest
from workflow_run import ci_config, run_workflow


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
def test_report_lists_every_run_of_a_partial_block_and_of_schema_defaults(partial_run, tmp_path):
    start = time.perf_counter()
    results = partial_run.results
    # approach one x 4 postures + triple + QP, what-if, knee limit (schema defaults); baseline;
    # Moco (opensim.moco.enabled by default)
    assert _assert_one_row_per_json(results) == 4 + 1 + 3 + 1 + 1
    html = (results / "report" / "index.html").read_text()
    assert "no baseline output" not in html and "no QP output" not in html

    # only subjects: the defaults add approach two; the runs both configs share are reused
    # (same parameters, so Snakemake keeps them) to keep the test short
    full = tmp_path / "defaults"
    ignore = shutil.ignore_patterns("locks", "incomplete")
    shutil.copytree(partial_run.workdir, full, ignore=ignore)
    results = run_workflow(full, ci_config(tmp_path, "only_subjects", {})).results
    assert _assert_one_row_per_json(results) == 4 + 4 + 1 + 3 + 1 + 1
    print(f"test_report_inputs: {time.perf_counter() - start:.0f} s")
