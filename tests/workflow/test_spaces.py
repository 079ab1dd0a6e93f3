"""A workflow run whose raw_dir, results_dir and recording paths hold a space and non-ASCII
characters completes (issue 15: the shell commands were unquoted). Slow: the shared small
run of tests/workflow/conftest.py (``partial_run``), made in such folders."""

from __future__ import annotations

import pytest
from workflow_run import COHORT_DIR, RAW_DIR, RESULTS_DIR


@pytest.mark.slow
def test_workflow_completes_with_spaces_and_non_ascii(partial_run):
    work = partial_run.workdir
    assert " " in work.name and not work.name.isascii()
    assert all(" " in d and not d.isascii() for d in (RAW_DIR, RESULTS_DIR, COHORT_DIR))
    results = partial_run.results
    assert results == work / RESULTS_DIR
    assert (work / RAW_DIR / COHORT_DIR / "trial02.c3d").is_file()
    assert (results / "report/index.html").is_file()
    assert (results / "simulate/ci/trial02/one_inertia_analytic.json").is_file()
    assert (results / "logs/simulate/ci/trial02/one_inertia_analytic.log").is_file()
    assert not (work / "logs").exists()
