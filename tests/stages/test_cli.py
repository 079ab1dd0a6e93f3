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


def test_a_long_stage_logs_before_its_imports():
    """A long stage's first log line comes before its heavy imports (issue 30: no job silent
    for more than 15 s); not with -q or --help, nor for a short stage."""
    code = (
        "import sys, logging; from sts_pipeline import cli; "
        "cli._build_parser = lambda argv: (print('numpy' in sys.modules, file=sys.stderr), "
        "sys.exit(0)); cli.main(sys.argv[1:])"
    )

    def stderr_of(*argv: str) -> list[str]:
        done = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True,
                              text=True, check=True)  # fmt: skip
        return done.stderr.strip().splitlines()

    lines = stderr_of("compile", "--out", "x.json")
    assert len(lines) == 2 and " INFO sts_pipeline: sts compile: starting (pid " in lines[0]
    assert lines[1] == "False"  # the line came before numpy (the stage's imports)
    assert stderr_of("-q", "simulate", "--out", "x")[-1] == "False"
    assert len(stderr_of("-q", "simulate", "--out", "x")) == 1
    assert len(stderr_of("simulate", "--help")) == 1
    assert len(stderr_of("ingest", "--out", "x")) == 1
    assert set(cli.ANNOUNCED_STAGES) <= {name for name, _, _ in cli.STAGES}
