"""The `sts` command: help for every stage and exit codes."""

from __future__ import annotations

import subprocess
import sys

import pytest

from sts_pipeline import cli


def run_sts(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "sts_pipeline.cli", *args], capture_output=True, text=True
    )


def test_top_level_help_lists_every_stage():
    result = run_sts("--help")
    assert result.returncode == 0
    for name, _, _ in cli.STAGES:
        assert name in result.stdout


@pytest.mark.parametrize("stage", [s[0] for s in cli.STAGES])
def test_stage_help(stage, capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main([stage, "--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: sts " + stage)
    assert "--" in out  # documents at least one option


def test_no_stage_prints_help(capsys):
    assert cli.main([]) == 0
    assert "stages" in capsys.readouterr().out


def test_unknown_stage_is_a_usage_error():
    result = run_sts("no-such-stage")
    assert result.returncode == 2
    assert "invalid choice" in result.stderr
