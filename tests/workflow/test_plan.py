"""The workflow's planning and option functions (sts_pipeline/workflow): a small config in,
the files and options Snakemake gets out; and, on the CI config, the report's inputs and a
job's options against what ``snakemake -n -p`` plans with the real Snakefile."""

from __future__ import annotations

import copy
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.iocontainers import InputFiles, Wildcards

from sts_pipeline.config_schema import config_problem
from sts_pipeline.workflow import params, plan

REPO = Path(__file__).resolve().parents[2]


def wc(**values: str) -> Wildcards:
    return Wildcards(fromdict=values)


def validated(config: dict) -> dict:
    """The config with the schema's defaults filled in, as the Snakefile sees it."""
    config = copy.deepcopy(config)
    problem = config_problem(config, REPO / "workflow/schemas/config.schema.yaml", ["test"])
    assert problem is None, problem
    return config


@pytest.fixture(scope="module")
def ci() -> dict:
    return validated(yaml.safe_load((REPO / "config/ci.yaml").read_text()))


def small(**subject) -> dict:
    """Two subjects: ``a`` (chair plate 1, trials t1..t3) and ``b`` (no chair plate)."""
    a = {
        "trials": {
            "t1": "a/t1.c3d",
            "t2": {"markers": "a/t2.c3d", "forces": "a/t2f.c3d", "condition": "slow"},
            "t3": {"markers": "a/t3.c3d", "static": {"markers": "a/s.c3d", "forces": "a/sf"}},
        },
        "chair_plate": 1,
        "static": "a/static.c3d",
        **subject,
    }
    b = {"trials": {"u1": "b/u1.c3d"}, "chair_plate": "none", "simulate_trials": []}
    return {
        "raw_dir": "raw",
        "results_dir": "res",
        "subjects": {"a": a, "b": b},
        "simulate": {"qp": {"enabled": True, "knee_strength_sweep": [0.5, 1.0]}},
        "baseline": {"enabled": True},
        "invdyn": {"true_body": True},
        "opensim": {"enabled": False, "check": "off", "moco": {"enabled": True}},
        "synth": [{"subject": "a", "out": "syn/a", "trials": 2}, {"subject": "x", "out": "x"}],
    }


def test_trial_lists_default_to_every_trial():
    config = small(average_trials=["t2"])
    assert plan.average_trials(config, "a") == ["t2"]
    assert plan.average_trials(config, "b") == ["u1"]
    assert plan.simulate_trials(config, "a") == ["t1", "t2", "t3"]
    assert plan.simulate_trials(config, "b") == []  # an empty list: none
    assert plan.trial_condition(config, "a", "t2") == "slow"
    assert plan.trial_condition(config, "a", "t1") is None


def test_raw_inputs_take_the_trials_static_before_the_subjects():
    config = small()
    assert plan.raw_inputs(config, wc(subject="a", trial="t1")) == {
        "markers": "raw/a/t1.c3d",
        "static": "raw/a/static.c3d",
    }
    assert plan.raw_inputs(config, wc(subject="a", trial="t2"))["forces"] == "raw/a/t2f.c3d"
    assert plan.raw_inputs(config, wc(subject="a", trial="t3")) == {
        "markers": "raw/a/t3.c3d",
        "static": "raw/a/s.c3d",
        "static_forces": "raw/a/sf",
    }
    assert plan.raw_inputs(config, wc(subject="b", trial="u1")) == {"markers": "raw/b/u1.c3d"}


def test_ingest_options_quote_the_paths_in_flag_order():
    files = InputFiles(fromdict={"markers": "m.c3d", "static_forces": "s f", "forces": "f"})
    assert params.ingest_files(wc(), files) == " --forces f --static-forces 's f'"
    assert params.ingest_files(wc(), InputFiles(fromdict={"markers": "m"})) == ""


@pytest.mark.parametrize(
    ("value", "arg"), [(None, "none"), ("none", "none"), (2, "2"), ([1, 3], "1,3")]
)
def test_plate_arg(value, arg):
    assert plan.plate_arg(value) == arg


def test_contact_only_for_a_subject_with_a_chair_plate():
    config = small()
    assert plan.contact_input(config, wc(subject="a")) == "res/contact/a/gaussian.json"
    assert plan.contact_input(config, wc(subject="b")) == []
    assert params.contact_arg(wc(), InputFiles(fromdict={"contact": "c d.json"})) == (
        "--contact 'c d.json'"
    )
    assert params.contact_arg(wc(), InputFiles(fromdict={"contact": []})) == ""


def test_every_job_of_a_kind_follows_its_switch():
    config = small()
    assert plan.all_whatifs(config) == [f"res/whatif/a/{t}_knee.json" for t in ("t1", "t2", "t3")]
    assert plan.all_baselines(config) == [f"res/baseline/a/{t}.json" for t in ("t1", "t2", "t3")]
    assert plan.all_moco(config)[0] == "res/simulate/a/t1/moco.json"
    assert plan.all_opensim(config) == [] and plan.opensim_check_files(config) == []
    config["simulate"]["qp"]["knee_strength_sweep"] = []
    config["baseline"]["enabled"] = False
    config["opensim"]["moco"]["enabled"] = False
    assert plan.all_whatifs(config) == plan.all_baselines(config) == plan.all_moco(config) == []


def test_truth_only_of_configured_synthetic_subjects():
    config = small()
    assert plan.all_truth(config) == [
        "res/truth/a.json",
        "res/truth/a/trial01.parquet",
        "res/truth/a/trial02.parquet",
    ]
    assert plan.true_model_file(config, wc(subject="a")) == "raw/syn/a/true_model.json"
    assert len(plan.all_true_body_invdyn(config)) == 2 * 3  # table and JSON per trial of a
    config["invdyn"]["true_body"] = False
    assert plan.all_true_body_invdyn(config) == []


def test_synth_files_and_options_by_layout():
    entry = {"out": "o", "trials": 1, "layout": "opensim", "sit_back": True,
             "variants": {"trial01": "slow"}}  # fmt: skip
    assert plan.synth_outputs({"raw_dir": "r"}, entry) == [
        "r/o/static.trc", "r/o/cohort.json", "r/o/true_model.json",
        "r/o/trial01.trc", "r/o/trial01.mot", "r/o/trial01.truth.json",
    ]  # fmt: skip
    # the declared options (SynthSettings: trials, seed, layout, motion; a key left out: its
    # default)
    got = params.synth_options(entry)
    assert got == ("--trials 1 --seed 0 --layout opensim --motion designed "
                   "--variants trial01=slow --sit-back")  # fmt: skip
    entry.update(layout="plug-in-gait", sit_back=False, variants=None, seed=7, motion="real")
    assert params.synth_options(entry) == (
        "--trials 1 --seed 7 --layout plug-in-gait --motion real"
    )
    assert plan.synth_outputs({"raw_dir": "r"}, entry)[-2:] == [
        "r/o/trial01.c3d",
        "r/o/trial01.truth.json",
    ]


def test_config_problems_name_their_keys(ci):
    assert plan.config_problems(ci) == []
    bad = copy.deepcopy(ci)
    bad["subjects"]["ci"]["simulate_trials"] = ["nope"]
    bad["synth"][0]["subject"] = "ghost"
    assert plan.config_problems(bad) == [
        "subjects.ci.simulate_trials: unknown trial(s) nope (trials: trial01, trial02)",
        "synth[0].subject: 'ghost' is not in subjects",
    ]


def test_prediction_rises_scenarios_and_options():
    config = small()
    config["predict"] = {
        "enabled": True,
        "trials": "simulate",
        "all_rises": True,
        "controller": "qp",
        "scenarios": {"chair_height_m": [0.4], "strength_scale": [[0.5, 1.0, 1.0]],
                      "added_mass_kg": [2.5]},
        "people": {"p": {"height_m": 1.7, "mass_kg": 70, "chair_height_m": 0.45,
                         "lengths_m": [0.4, 0.45]}},
    }  # fmt: skip
    config["simulate"]["qp"]["backend"] = "fast"
    assert plan.predict_rises(config) == [("a", "t1"), ("a", "t2"), ("a", "t3")]
    assert params.rise_options(config) == (
        "--rise a t1 --rise a t2 --condition a t2 slow --rise a t3 --all-rises"
    )
    off = {**config, "predict": {**config["predict"], "all_rises": False}}
    assert params.rise_options(off) == "--rise a t1 --rise a t2 --condition a t2 slow --rise a t3"
    assert plan.predict_scenarios(config) == {
        "base": "",
        "chair400mm": "--scenario-chair-height-m 0.4",
        "strength_50_100_100": "--strength-scale 0.5 1.0 1.0",
        "mass2500g": "--added-mass-kg 2.5",
    }
    assert params.predict_options(config, wc(person="p", scenario="mass2500g")) == (
        "--subject p --height-m 1.7 --mass-kg 70 --chair-height-m 0.45 "
        "--scenario mass2500g --added-mass-kg 2.5 --controller qp --qp-backend fast "
        "--lengths-m 0.4 0.45"
    )
    files = plan.all_predictions(config)
    assert len(files) == 4 + 1 and files[-1] == "res/predict/validation.csv"
    # each rise's sagittal, events, model (once) and contact fit; then invdyn and baseline
    assert plan.rise_files(config)[:4] == [
        "res/sagittal/a/t1.parquet",
        "res/sagittal/a/t1.events.json",
        "res/model/a.json",
        "res/contact/a/gaussian.json",
    ]
    assert len(plan.rise_files(config)) == 3 * 2 + 2
    assert len(plan.validation_files(config)) == 8 + 3 * 2


def test_job_limits_and_their_fallbacks():
    assert params.job_limits({"limits": {"wall_s": 61, "memory_gb": 2.5}}) == (
        "--max-wall-s 61 --max-memory-gb 2.5",
        2560,
        2,
    )
    assert params.job_limits({"limits": {"wall_s": 0, "memory_gb": 0}})[1:] == (1000, 10080)


def _planned(ci_path: Path, tmp_path: Path) -> str:
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "-p", "--forceall", "--cores", "1",
         "--snakefile", str(REPO / "Snakefile"), "--directory", str(tmp_path),
         "--configfile", str(ci_path)],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip


def test_ci_plan_is_what_the_functions_say(ci, tmp_path):
    """The report job's inputs and a simulate job's options in ``snakemake -n -p`` with the
    Snakefile, against the functions called here on the same validated config."""
    out = _planned(REPO / "config/ci.yaml", tmp_path)
    report = out[out.index("\nrule report:") :]
    planned = report.split("input: ", 1)[1].split("\n", 1)[0].split(", ")
    expected = [*plan.report_inputs(ci), *plan.all_truth(ci), *plan.all_true_body_invdyn(ci)]
    assert sorted(planned) == sorted(dict.fromkeys(expected))
    commands = re.findall(r"Shell command: (sts simulate .*)", out)
    for approach, posture, controller in (("one", "inertia", "qplimit"),
                                          ("two", "general", "analytic")):  # fmt: skip
        stem = f"/{approach}_{posture}_{controller}.parquet "
        (command,) = [c for c in commands if stem in c]
        run = wc(approach=approach, posture=posture, controller=controller)
        words = [params.controller_gains(ci, run), params.qp_backend_option(ci, run),
                 params.controller_options(ci, run), params.verdict(ci)(run)]  # fmt: skip
        assert ("--general-inverse" in words[0]) == (posture == "general")
        assert bool(words[1]) == (controller == "qplimit")
        for w in filter(None, words):
            assert f" {w} " in command, (w, command)
