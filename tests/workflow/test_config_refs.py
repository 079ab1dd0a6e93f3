"""Config references the schema cannot check stop before any job, naming the key (issue 15);
logs live under results_dir."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]


def dry_run(config: dict, tmp_path: Path) -> subprocess.CompletedProcess:
    shutil.copytree(REPO / "config", tmp_path / "config", dirs_exist_ok=True)
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump(config, allow_unicode=True))
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--cores", "1", "--snakefile",
         str(REPO / "Snakefile"), "--directory", str(tmp_path), "--configfile", str(path)],
        capture_output=True, text=True,
    )  # fmt: skip


def ci() -> dict:
    return yaml.safe_load((REPO / "config/ci.yaml").read_text())


def rename_trial(config: dict, name: str) -> None:
    trials = config["subjects"]["ci"]["trials"]
    trials[name] = trials.pop("trial01")
    config["subjects"]["ci"]["average_trials"] = [name, "trial02"]


def rename_subject(config: dict, name: str) -> None:
    config["subjects"][name] = config["subjects"].pop("ci")
    config["synth"][0]["subject"] = name


CASES = [
    ("simulate-unknown", lambda c: c["subjects"]["ci"].update(simulate_trials=["trial99"]),
     "subjects.ci.simulate_trials: unknown trial(s) trial99"),
    ("average-unknown", lambda c: c["subjects"]["ci"].update(average_trials=["trial01", "x"]),
     "subjects.ci.average_trials: unknown trial(s) x"),
    ("trial-with-dot", lambda c: rename_trial(c, "trial.01"), "subjects.ci.trials.trial.01"),
    ("subject-with-space", lambda c: rename_subject(c, "sub one"), "subjects.sub one"),
    ("synth-unknown-subject", lambda c: c["synth"][0].update(subject="nobody"),
     "synth[0].subject: 'nobody' is not in subjects"),
    # a run the config's simulate block does not make: it planned an extra simulate job
    # (a valid run name) or failed with MissingInputException (any other name)
    ("moco-window-not-configured",
     lambda c: c["opensim"]["moco"].update(window_from="one_general_qp"),
     "opensim.moco.window_from: 'one_general_qp' is not a configured simulate run "
     "(runs: one_none_analytic, one_inertia_analytic"),
    ("moco-window-not-a-run", lambda c: c["opensim"]["moco"].update(window_from="oneinertia"),
     "opensim.moco.window_from: 'oneinertia' is not a configured simulate run"),
]  # fmt: skip


@pytest.mark.parametrize(("edit", "expected"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_reference_names_the_key(edit, expected, tmp_path):
    config = ci()
    edit(config)
    result = dry_run(config, tmp_path)
    message = result.stdout + result.stderr
    assert result.returncode != 0
    assert "config error: " in message and expected in message, message[-1500:]
    assert "Job stats" not in message and "KeyError" not in message


def test_non_ascii_subject_plans_and_logs_go_under_results(tmp_path):
    config = ci()
    rename_subject(config, "suïet")
    result = dry_run(config, tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "results/ci/logs/sagittal/suïet/trial02.log" in result.stdout
    assert "log: logs/" not in result.stdout
