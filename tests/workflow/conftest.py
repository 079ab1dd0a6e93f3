"""The finished workflow run shared by the workflow tests (tests/workflow_run.py)."""

from __future__ import annotations

import pytest
from workflow_run import WorkflowRun, ci_config, run_workflow


@pytest.fixture(scope="session")
def partial_run(tmp_path_factory) -> WorkflowRun:
    """The partial-``simulate:`` CI run in a folder named with a space and an umlaut."""
    tmp = tmp_path_factory.mktemp("partial_run")
    work = tmp / "my study ä"
    work.mkdir()
    config = ci_config(tmp, "partial", {"simulate": {"approaches": ["one"]}})
    return run_workflow(work, config)
