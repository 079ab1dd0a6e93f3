"""``sts predict --controller qp`` solves its QP with the backend it is given (config
``simulate.qp.backend``, passed by workflow/rules/common.smk), as ``sts simulate`` does."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from predict_factory import COHORT, read_rise, write_cohort

from sts_pipeline import cli
from sts_pipeline.errors import SimulationError
from sts_pipeline.io.files import dumps_json
from sts_pipeline.predict import outcome, prediction
from sts_pipeline.predict.template import build_template

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    root = tmp_path_factory.mktemp("tpl")
    tpl = build_template([read_rise(root, s, t) for s, t in write_cohort(root)])
    path = root / "template.json"
    path.write_text(dumps_json(tpl.to_json_dict()))
    return path


@pytest.mark.parametrize(
    ("extra", "backend"), [((), "clarabel"), (("--qp-backend", "cvxpy"), "cvxpy")]
)
def test_predict_qp_uses_the_given_backend(template, tmp_path, monkeypatch, extra, backend):
    seen = []

    def stop(ref, settings):  # the settings the stage simulates with, not the simulation
        seen.append(settings.qp.backend)
        raise SimulationError(None, "stopped by the test")

    monkeypatch.setattr(outcome, "simulate_prediction", stop)
    p = COHORT[0]
    out = tmp_path / "p.parquet"
    argv = ["-q", "predict", "--template", str(template), "--height-m", str(p.height_m),
            "--mass-kg", str(p.mass_kg), "--chair-height-m", str(p.chair_height_m),
            "--controller", "qp", *extra, "--out", str(out)]  # fmt: skip
    assert cli.main(argv) == 0
    assert seen == [backend]
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["settings"]["qp"]["backend"] == backend


def test_prediction_settings_carry_the_backend(template):
    from sts_pipeline.predict.template import Template

    tpl = Template.from_json_dict(json.loads(template.read_text()))
    p = COHORT[0]
    subject = prediction.Subject(height_m=p.height_m, mass_kg=p.mass_kg,
                                 chair_height_m=p.chair_height_m)  # fmt: skip
    ref = prediction.predicted_reference(tpl, subject)
    qp = prediction.prediction_settings(ref, controller="qp", approach="one", posture="inertia",
                                        qp_backend="cvxpy").qp  # fmt: skip
    assert qp.backend == "cvxpy"
    with pytest.raises(ValueError, match="QP backend"):
        prediction.prediction_settings(ref, controller="qp", approach="one", posture="inertia",
                                       qp_backend="nope")  # fmt: skip


def test_the_workflow_passes_simulate_qp_backend_to_predict(tmp_path):
    """A dry run of the CI cohort with QP predictions prints --qp-backend cvxpy on every
    sts predict command line."""
    config = yaml.safe_load((REPO / "config/ci.yaml").read_text())
    config["simulate"]["qp"]["backend"] = "cvxpy"
    config["predict"] = {"enabled": True, "controller": "qp", "validate": False,
                         "people": {"anna": {"height_m": 1.6, "mass_kg": 55.0,
                                             "chair_height_m": 0.45}}}  # fmt: skip
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump(config))
    run = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "-p", "--cores", "1", "--snakefile",
         str(REPO / "Snakefile"), "--directory", str(tmp_path), "--configfile", str(path)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    commands = [line for line in run.stdout.splitlines() if "sts predict --template" in line]
    assert commands and all("--qp-backend cvxpy" in c for c in commands), commands
