"""The method registry (control/registry.py) is the only list of method names: the CLI's
choices, the schema's enums, the workflow's variant flags and run list, the method block's
labels and families, the report's groups and the dispatch all follow it (issue 27 item 3).

The labels, flags and run list of the four workflow variants are compared with the strings
the code wrote before the registry (the method blocks of results/ci, common.smk's flags).
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from sts_pipeline import cli
from sts_pipeline.config_schema import config_schema
from sts_pipeline.control import registry
from sts_pipeline.methods import simulate_method
from sts_pipeline.stages.config_keys import CONFIG_KEYS, WORKFLOW_KEYS

REPO = Path(__file__).resolve().parents[2]
#: the schema the workflow validates with: the file plus every declared option
SCHEMA = config_schema(REPO / "workflow/schemas/config.schema.yaml")
SIMULATE = SCHEMA["properties"]["simulate"]["properties"]

# (stage, option, registry kind): every option whose value is a method name
CHOICES = [
    ("simulate", "approach", "approach"),
    ("simulate", "posture", "posture"),
    ("simulate", "controller", "controller"),
    ("whatif", "approach", "approach"),
    ("whatif", "posture", "posture"),
    ("predict", "approach", "approach"),
    ("predict", "posture", "posture"),
    ("predict", "controller", "controller"),
]


def choices(stage: str, dest: str) -> tuple[str, ...]:
    parser, _ = cli._build_parser([stage])
    sub = next(a for a in parser._actions if a.dest == "stage").choices[stage]
    return tuple(next(a for a in sub._actions if a.dest == dest).choices)


@pytest.mark.parametrize(("stage", "dest", "kind"), CHOICES, ids=lambda v: str(v))
def test_cli_choices_are_the_registry(stage, dest, kind):
    assert choices(stage, dest) == registry.names(kind)


def test_a_name_outside_the_registry_is_rejected_in_one_line():
    """argparse's usage block, then one error line naming the option and the choices."""
    result = subprocess.run(
        [sys.executable, "-m", "sts_pipeline.cli", "simulate", "--sagittal", "s.parquet",
         "--model", "m.json", "--out", "o.parquet", "--controller", "qpstrong"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert result.returncode == 2
    errors = [line for line in result.stderr.splitlines() if "error:" in line]
    names = ", ".join(repr(n) for n in registry.names("controller"))
    assert errors == [
        f"sts simulate: error: argument --controller: invalid choice: 'qpstrong' "
        f"(choose from {names})"
    ]


def test_schema_enums_are_the_registry():
    configurable = tuple(a.name for a in registry.APPROACHES if a.configurable)
    assert tuple(SIMULATE["approaches"]["items"]["enum"]) == configurable
    assert tuple(SIMULATE["postures"]["items"]["enum"]) == registry.names("posture")
    assert tuple(SIMULATE["controllers"]["items"]["enum"]) == registry.names("controller")
    predict = SCHEMA["properties"]["predict"]["properties"]
    assert tuple(predict["controller"]["enum"]) == registry.names("controller")


@pytest.mark.parametrize("variant", registry.VARIANTS, ids=lambda v: v.name)
def test_a_variants_config_keys_are_in_the_schema_and_the_key_table(variant):
    qp = SIMULATE["qp"]["properties"]
    listed = {k.key for k in CONFIG_KEYS} | set(WORKFLOW_KEYS)
    for key in variant.config_keys():
        assert key in qp, f"simulate.qp.{key} (variant {variant.name}) is not in the schema"
        assert f"simulate.qp.{key}" in listed
    if variant.switch:
        assert qp[variant.switch]["type"] == "boolean"
    assert variant.controller in registry.CONTROLLER
    assert variant.family in registry.FAMILIES


def schema_qp_defaults() -> dict:
    return {k: v["default"] for k, v in SIMULATE["qp"]["properties"].items() if "default" in v}


@pytest.mark.parametrize("variant", registry.VARIANTS, ids=lambda v: v.name)
def test_every_variant_has_a_label_a_family_and_flags(variant):
    """Each variant at each configurable approach and posture: the method block's family is
    the variant's, its label names the approach and posture as the report writes them, the
    QP figures' legend is the variant's, and the workflow's flags parse."""
    qp = schema_qp_defaults()
    for a in registry.APPROACHES:
        for p in registry.POSTURES:
            if a.fixed_foot and p.name != "none":
                continue
            m = simulate_method(a.name, p.name, variant.name, controller=variant.controller)
            assert m.family in registry.FAMILIES
            if a.fixed_foot:
                assert m.family == "triple" and m.label.endswith(variant.name)
                continue
            assert m.family == variant.family
            assert registry.APPROACH_LABEL[a.name] in m.label
            assert registry.POSTURE_LABEL[p.name] in m.label
            assert "{" not in m.label and "{" not in registry.legend(m.family, m.label)
    flags = registry.variant_options(variant.name, qp).split()
    parser, _ = cli._build_parser(["simulate"])
    args = parser.parse_args(["simulate", "--sagittal", "s", "--model", "m", "--out", "o",
                              *flags])  # fmt: skip
    assert args.controller == variant.controller
    settings = variant.settings(qp)
    if settings["torque_limit_scale"] is not None:
        assert args.torque_limit_scale == pytest.approx(settings["torque_limit_scale"])
    if settings["angle_limits"] is not None:
        for got, want in zip(args.angle_limits, settings["angle_limits"], strict=True):
            assert got == want or (math.isnan(got) and math.isnan(want))
    label = args.label or registry.default_variant(
        args.controller, torque_limited=args.torque_limit_scale is not None
    )
    assert label == variant.name  # the run's JSON says which variant it is


def test_the_four_variants_write_what_they_wrote_before():
    """Labels and families as the method blocks of results/ci (before the registry), the
    workflow's flags as common.smk wrote them."""
    one, inertia = "approach one (x, y, φ)", "inertia-weighted"
    expected = {
        "analytic": ("osc", f"OSC {one}, {inertia}"),
        "qp": ("qp", f"QP {one}, {inertia}"),
        "qpweak": ("qp_whatif", f"QP what-if: knee strength 15 %, {one}, {inertia}"),
        "qplimit": ("qp_limit", f"QP knee-angle limit 0 deg, {one}, {inertia}"),
    }
    for name, (family, label) in expected.items():
        m = simulate_method("one", "inertia", name, knee_strength=0.15, knee_min_rad=0.0)
        assert (m.family, m.label) == (family, label)
    triple = simulate_method("triple", "none", "analytic")
    assert (triple.family, triple.label) == ("triple", "triple pendulum (foot fixed), analytic")
    other = simulate_method("triple", "none", "predict_analytic", controller="analytic")
    assert other.family == "triple"
    two = simulate_method("two", "general", "predict_qp", controller="qp")
    assert (two.family, two.label) == ("qp", "approach two (y, φ), general (tuned), predict_qp")
    qp = {"control_rate_hz": 1000, "what_if_knee_strength": 0.15, "knee_min_rad": 0.0}
    assert registry.variant_options("analytic", qp) == "--controller analytic"
    assert registry.variant_options("qp", qp) == "--controller qp --control-rate-hz 1000"
    assert registry.variant_options("qpweak", qp) == (
        "--controller qp --control-rate-hz 1000 --torque-limit-scale 1 0.15 inf --label qpweak"
    )
    assert registry.variant_options("qplimit", qp) == (
        "--controller qp --control-rate-hz 1000 --angle-limits nan nan nan nan 0.0 nan nan "
        "nan --label qplimit"
    )
    assert registry.legend("qp_whatif", expected["qpweak"][1]) == "QP what-if (knee strength 15 %)"
    assert registry.legend("qp", "") == "QP (inactive bounds)"
    assert registry.legend("triple", "") == "analytic controller"
    assert registry.default_variant("qp", torque_limited=False) == "qp"


def test_the_workflow_run_list():
    """approach x posture x controller, the triple pendulum, then the QP variants that are
    switched on, each once (the stems common.smk planned before the registry)."""
    switches = {v.switch: False for v in registry.VARIANTS if v.switch}
    sim = {"approaches": ["one", "two"], "postures": ["inertia", "general"],
           "controllers": ["analytic"], "triple_pendulum": True,
           "qp": {"enabled": True, **switches}}  # fmt: skip
    stems = ["_".join(r) for r in registry.workflow_runs(sim)]
    unswitched = [f"one_inertia_{v.name}" for v in registry.VARIANTS
                  if v.workflow and v.switch is None]  # fmt: skip
    assert stems == ["one_inertia_analytic", "one_general_analytic", "two_inertia_analytic",
                     "two_general_analytic", "triple_none_analytic", *unswitched]  # fmt: skip
    assert unswitched[:2] == ["one_inertia_qp", "one_inertia_qpweak"]
    sim["qp"].update(dict.fromkeys(switches, True))
    sim["controllers"] = ["analytic", "qp"]
    stems = ["_".join(r) for r in registry.workflow_runs(sim)]
    assert stems.count("one_inertia_qp") == 1 and "one_inertia_qplimit" in stems
    assert len(stems) == 9 + len(switches) + len(unswitched) - 1
    sim["qp"]["enabled"] = False
    assert {v for *_, v in registry.workflow_runs(sim)} == {"analytic", "qp"}  # controllers


def test_the_dispatch_is_the_registry():
    """One runner per controller, one J_p^+ and one kernel code per posture."""
    from sts_pipeline.control import fast, osc, qp_kernels, settings, simulate

    assert tuple(simulate._CONTROLLERS) == registry.names("controller")
    assert tuple(osc._POSTURE_INVERSES) == registry.names("posture")
    assert settings.APPROACHES == registry.names("approach")
    codes = {p.name: p.code for p in registry.POSTURES}
    assert qp_kernels.POSTURE_CODE == codes == fast._POSTURE_CODE
    assert len(set(codes.values())) == len(codes)


def test_the_workflow_and_the_report_derive_their_names():
    """No method-name literal left where the registry is meant to be read."""
    common = (REPO / "workflow/rules/common.smk").read_text()
    for kind in ("approach", "posture", "variant"):
        assert f'registry.wildcard("{kind}")' in common
    for name in ("qpweak", "qplimit", "moore_penrose"):
        assert f'"{name}"' not in common, name
    from sts_pipeline.report import collect, run_sections

    assert collect.FAMILIES is registry.FAMILIES
    assert run_sections.APPROACH_LABEL is registry.APPROACH_LABEL


def test_the_registry_loads_without_the_numerical_stack():
    code = (
        "import sys, sts_pipeline.control.registry\n"
        "heavy = [m for m in ('numpy', 'scipy', 'numba', 'pandas') if m in sys.modules]\n"
        "print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()  # fmt: skip
    assert out == ""
