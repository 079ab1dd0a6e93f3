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


def test_a_long_stage_logs_while_its_imports_take_seconds():
    """A stage whose imports take seconds logs while they run (issue 30: no job silent for
    more than 15 s), and nothing when they are quick (bad input stays one line); not with -q
    or --help."""
    code = (
        "import sys, time, logging; from sts_pipeline import cli; "
        "cli.IMPORT_NOTICE_S = 0.2; "
        "cli._build_parser = lambda argv: (time.sleep(float(sys.argv[1])), "
        "print('numpy' in sys.modules, file=sys.stderr), sys.exit(0)); "
        "cli.main(sys.argv[2:])"
    )

    def stderr_of(import_s: float, *argv: str) -> list[str]:
        done = subprocess.run([sys.executable, "-c", code, str(import_s), *argv],
                              capture_output=True, text=True, check=True)  # fmt: skip
        return done.stderr.strip().splitlines()

    lines = stderr_of(0.5, "compile", "--out", "x.json")
    assert len(lines) == 2 and " INFO sts_pipeline: sts compile (pid " in lines[0], lines
    assert "importing its modules: 0 s" in lines[0] and lines[1] == "False"
    assert stderr_of(0.0, "compile", "--out", "x.json") == ["False"]  # quick: silent
    assert stderr_of(0.5, "-q", "simulate", "--out", "x") == ["False"]
    assert len(stderr_of(0.5, "simulate", "--help")) == 1
    assert len(stderr_of(0.5, "ingest", "--out", "x")) == 2  # every stage
    assert set(cli.ANNOUNCED_STAGES) == {name for name, _, _ in cli.STAGES}
