"""A new numeric option with a config key is one field: a throwaway field added to a declared
settings class (monkeypatched, no second source file touched) is in the workflow's schema
with its default and bounds, validates, fails one line when out of range or misspelt,
becomes the job's flag, is an option of its stage with its range, and is in the settings the
stage hands its core (issue 27)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from sts_pipeline import config_schema as schema
from sts_pipeline import settings
from sts_pipeline.errors import InputError
from sts_pipeline.opensim.settings import MocoSettings
from sts_pipeline.settings import Range, from_args, option
from sts_pipeline.stages import moco as moco_stage
from sts_pipeline.stages.options import check_ranges
from sts_pipeline.workflow import params

REPO = Path(__file__).resolve().parents[2]
SCHEMA_FILE = REPO / "workflow/schemas/config.schema.yaml"


@dataclass(frozen=True)
class ToyMoco(MocoSettings):
    toy_weight_1: float = option(
        2.5, unit="1", config="opensim.moco.", range=Range(0, 10, "a throwaway weight"),
        help="a throwaway weight (default %(default)s)",
    )  # fmt: skip


@pytest.fixture
def toy(monkeypatch):
    declared = tuple(ToyMoco if c is MocoSettings else c for c in schema.DECLARED)
    monkeypatch.setattr(schema, "DECLARED", declared)
    monkeypatch.setattr(moco_stage, "MocoSettings", ToyMoco)
    return ToyMoco


def ci_config() -> dict:
    return yaml.safe_load((REPO / "config/ci.yaml").read_text())


def test_the_field_is_in_the_schema_with_its_default_and_bounds(toy):
    node = schema.config_schema(SCHEMA_FILE)["properties"]["opensim"]["properties"]["moco"]
    got = node["properties"]["toy_weight_1"]
    assert (got["type"], got["minimum"], got["maximum"], got["default"]) == ("number", 0, 10, 2.5)
    assert node["additionalProperties"] is False
    # without the field, the key is unknown
    assert (
        "toy_weight_1"
        not in schema.config_schema(SCHEMA_FILE, [MocoSettings])["properties"]["opensim"][
            "properties"
        ]["moco"]["properties"]
    )


def test_the_config_validates_and_fails_in_one_line(toy):
    config = ci_config()
    assert schema.config_problem(config, SCHEMA_FILE, ["config/ci.yaml"]) is None
    assert config["opensim"]["moco"]["toy_weight_1"] == 2.5  # the default filled in
    config = ci_config()
    config.setdefault("opensim", {}).setdefault("moco", {})["toy_weight_1"] = 11
    got = schema.config_problem(config, SCHEMA_FILE, ["config/ci.yaml"])
    assert got == ("config error in config/ci.yaml: opensim.moco.toy_weight_1: 11 is greater "
                   "than the maximum of 10")  # fmt: skip
    config = ci_config()
    config.setdefault("opensim", {}).setdefault("moco", {})["toy_wieght_1"] = 1
    got = schema.config_problem(config, SCHEMA_FILE, ["config/ci.yaml"])
    assert got == ("config error in config/ci.yaml: opensim.moco.toy_wieght_1: unknown key "
                   "(not in the schema, no option declares it)")  # fmt: skip
    assert "\n" not in got


def test_the_field_reaches_the_job_the_option_and_the_core_settings(toy):
    config = ci_config()
    config.setdefault("opensim", {}).setdefault("moco", {})["toy_weight_1"] = 3.0
    assert schema.config_problem(config, SCHEMA_FILE, ["config/ci.yaml"]) is None
    words = params.flags(config, toy)({})  # the moco rule's settings params
    assert "--toy-weight-1 3.0" in words
    parser = argparse.ArgumentParser()
    moco_stage.add_arguments(parser)
    assert "a throwaway weight (default 2.5)" in parser.format_help()
    required = ["--sagittal", "s", "--invdyn", "i", "--model", "m", "--window-from", "w",
                "--out", "o"]  # fmt: skip
    args = parser.parse_args([*required, *words.split()])
    check_ranges("moco", args, parser)
    # what sts moco hands MocoTrack (stages/moco.py: from_args(MocoSettings, args))
    assert from_args(moco_stage.MocoSettings, args).toy_weight_1 == 3.0
    with pytest.raises(InputError, match=r"--toy-weight-1 must be in \[0, 10\]"):
        check_ranges("moco", parser.parse_args([*required, "--toy-weight-1", "12"]), parser)


def test_declared_defaults_are_what_the_field_says():
    f, opt = settings.declared(ToyMoco)["toy_weight_1"]
    assert settings.default_of(f, opt) == ToyMoco().toy_weight_1 == 2.5
