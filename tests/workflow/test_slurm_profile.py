"""The Slurm profile plans the whole cohort, with per-rule resources from measured benchmarks.

The executor plugin is a test dependency (pyproject ``[test]``), so ``.ci/run`` installs it and
this dry run loads the real ``slurm`` executor; without the plugin Snakemake rejects the profile.
"""

from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
PROFILE = REPO / "profiles" / "slurm"


def _tool():
    spec = importlib.util.spec_from_file_location(
        "slurm_resources", REPO / "benchmarks" / "slurm_resources.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def cohort_plan(tmp_path_factory) -> str:
    work = tmp_path_factory.mktemp("slurm")
    shutil.copytree(REPO / "config", work / "config")
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            "-n",
            "--snakefile",
            str(REPO / "Snakefile"),
            "--directory",
            str(work),
            "--workflow-profile",
            str(PROFILE),
            "--configfile",
            str(work / "config" / "cohort.yaml"),
        ],
        capture_output=True,
        text=True,
        cwd=work,
    )
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    return result.stdout


def test_profile_plans_the_whole_cohort(cohort_plan):
    total = re.search(r"^total\s+(\d+)$", cohort_plan, re.MULTILINE)
    assert total and int(total.group(1)) > 200, cohort_plan[-2000:]
    assert "slurm_partition=" in cohort_plan  # the profile's defaults reached the jobs


def test_every_measured_rule_gets_its_derived_resources(cohort_plan):
    derived = _tool().derive(pd.read_csv(PROFILE / "measured.tsv", sep="\t"))
    seen: dict[str, set[tuple[int, int]]] = {}
    for block in cohort_plan.split("\nrule ")[1:]:
        rule = block.split(":", 1)[0].strip()
        res = re.search(r"resources: (.*)", block)
        if rule not in derived or res is None:
            continue
        fields = dict(kv.split("=", 1) for kv in res.group(1).split(", "))
        seen.setdefault(rule, set()).add((int(fields["runtime"]), int(fields["mem_mb"])))
    planned = {r for r in derived if r in seen}
    assert {"simulate", "baseline", "invdyn", "report"} <= planned, sorted(seen)
    for rule in planned:
        want = (derived[rule]["runtime"], derived[rule]["mem_mb"])
        assert seen[rule] == {want}, (rule, seen[rule], want)


def test_profile_matches_its_measurements():
    """The committed profile is what the derivation gives from the committed table."""
    tool = _tool()
    text = (PROFILE / "config.yaml").read_text()
    block = tool.render_block(tool.derive(pd.read_csv(PROFILE / "measured.tsv", sep="\t")))
    assert tool.replace_block(text, block) == text
    assert yaml.safe_load(text)["executor"] == "slurm"


def test_derivation_is_generous_and_rounded():
    tool = _tool()
    table = pd.DataFrame(
        {"rule": ["a", "b"], "jobs": [1, 3], "max_wall_s": [3.0, 600.0]}
        | {"max_rss_mb": [90.0, 700.0]}
    )
    got = tool.derive(table)
    assert got["a"] == {"runtime": tool.MIN_RUNTIME_MIN, "mem_mb": tool.MIN_MEM_MB}
    assert got["b"]["runtime"] == 50  # 5 x 600 s = 50 min
    assert got["b"]["mem_mb"] == 1500  # 2 x 700 MB = 1400, up to the next 250 MB
