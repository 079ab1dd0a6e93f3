"""Nothing a user can type hangs or runs unbounded (issue 15).

* the options' declared ranges (stages/options.py stage_ranges) are the table of
  docs/cli_errors.md;
* the integrators stop on a NaN/inf right-hand side and after ``max_steps`` steps, on the
  fast (numba) and the scipy path, whatever the option check lets through;
* the residual plausibility check of io/plausibility.py: a warning note or nothing.
"""

from __future__ import annotations

import argparse
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from control_factory import demo_trial

from sts_pipeline.control.settings import IntegratorSettings, OscSettings, SimulationSettings
from sts_pipeline.control.simulate import simulate_trial
from sts_pipeline.errors import InputError, SimulationError
from sts_pipeline.io.plausibility import residual_notes
from sts_pipeline.stages.options import DISTINCT, Range, check_ranges, stage_ranges

REPO = Path(__file__).resolve().parents[2]
DEMO = demo_trial(t_end_s=1.0)


def _stage_parser(stage: str) -> argparse.ArgumentParser:
    """The options of ``sts <stage>`` as cli.main builds them (limits of the long stages)."""
    import importlib

    from sts_pipeline import cli, guards

    parser = argparse.ArgumentParser()
    importlib.import_module(dict((n, m) for n, m, _ in cli.STAGES)[stage]).add_arguments(parser)
    if stage in guards.GUARDED_STAGES:
        guards.add_limit_arguments(parser)
    return parser


def _all_ranges() -> dict[str, dict[str, Range]]:
    from sts_pipeline import cli

    stages = [n for n, _, _ in cli.STAGES]
    return {s: stage_ranges(s, _stage_parser(s)) for s in stages}


def test_docs_table_is_the_ranges_table():
    """docs/cli_errors.md's rows are the declared fields' ranges, stage by stage."""
    text = (REPO / "docs/cli_errors.md").read_text()
    rows = set(re.findall(r"^\| ([\w-]+) \| `--([\w-]+)` \| `([^`]+)` \|", text, re.MULTILINE))
    expected = {
        (stage, dest.replace("_", "-"), rule.text())
        for stage, table in _all_ranges().items()
        for dest, rule in table.items()
    }
    assert rows == expected
    for stage, pairs in DISTINCT.items():
        for first, second, _ in pairs:
            flags = [f"`--{n.replace('_', '-')}`" for n in (first, second)]
            assert f"| {stage} | {flags[0]}, {flags[1]} | different |" in text


def test_range_ends_nan_and_inf():
    closed = Range(0, 1, "x")
    assert closed.allows(0) and closed.allows(1) and not closed.allows(1.0000001)
    opened = Range(0, 1, "x", lo_open=True, hi_open=True)
    assert not opened.allows(0) and not opened.allows(1) and opened.allows(0.5)
    assert not closed.allows(float("nan")) and not closed.allows(float("inf"))
    assert Range(0, 1, "x", nan=True).allows(float("nan"))
    limited = Range(0, 1, "x", inf=True)
    assert limited.allows(float("inf")) and not limited.allows(float("-inf"))


def test_unlisted_float_options_must_be_finite():
    args = argparse.Namespace(some_gain=float("nan"), name="x", flag=True, count=3)
    with pytest.raises(InputError, match="--some-gain must be a finite number, got nan"):
        check_ranges("simulate", args)
    check_ranges("simulate", argparse.Namespace(some_gain=2.0, name="x", flag=True))
    check_ranges("simulate", argparse.Namespace(k=None, xi=[1.0, 2.0, 3.0]))


def test_every_numeric_option_has_a_range():
    """A new numeric option must get a row (and a docs row): no silent 1e30 again."""
    import importlib

    from sts_pipeline import cli

    missing = []
    for name, module_name, _ in cli.STAGES:
        parser = argparse.ArgumentParser()
        importlib.import_module(module_name).add_arguments(parser)
        ranged = stage_ranges(name, parser)
        for action in parser._actions:
            kind = getattr(action.type, "__name__", None)
            if kind in ("float", "int", "optional_float") and action.dest not in ranged:
                missing.append(f"{name} --{action.dest}")
    assert missing == []


def _simulate(*, fast: bool, value: float = 50.0, **integ):
    osc = OscSettings.thesis_defaults(
        approach="one", posture="inertia", phi1_des_rad=float(DEMO.q[-1, 0]),
        k_task_1_s2=(value, value, value),
    )  # fmt: skip
    settings = SimulationSettings(osc=osc, fast=fast, t_end_s=1.0)
    if integ:
        settings = replace(settings, integrator=replace(settings.integrator, **integ))
    return simulate_trial(
        model=DEMO.model, contact=DEMO.contact, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq,
        ddq=DEMO.ddq, settings=settings,
    )  # fmt: skip


@pytest.mark.parametrize("fast", [True, False], ids=["fast", "scipy"])
@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_non_finite_gain_stops_at_once(fast, value):
    """Both paths used to spin for ever (a NaN step never compares below the minimum)."""
    with (
        np.errstate(invalid="ignore"),
        pytest.raises(SimulationError, match="non-finite derivative at the initial state"),
    ):
        _simulate(fast=fast, value=value)


@pytest.mark.parametrize("fast", [True, False], ids=["fast", "scipy"])
def test_step_budget_stops_the_integration(fast):
    with pytest.raises(SimulationError, match="more than 5 steps") as info:
        _simulate(fast=fast, max_steps=5)
    assert info.value.time_s is not None and 0.0 <= info.value.time_s < 1.0
    assert _simulate(fast=fast).trajectory.n_steps < IntegratorSettings().max_steps


def test_residual_warnings_and_nothing(tmp_path, caplog):
    path = tmp_path / "trial.parquet"
    large = residual_notes(path, {"residual_rms_pct_bw": 97.0})
    assert large == [
        "plausibility warning: whole-body residual RMS 97 % of body weight (above 15 %): "
        "forces and motion disagree: plates, scale, body mass, or unfiltered accelerations"
    ]
    notes = residual_notes(path, {"residual_rms_pct_bw": 20.0})
    assert notes == [
        "plausibility warning: whole-body residual RMS 20 % of body weight (above 15 %): "
        "marker-force sync, scale or COP errors?"
    ]
    assert "residual RMS 20 %" in caplog.text and "trial.parquet" in caplog.text
    assert residual_notes(path, {"residual_rms_pct_bw": 0.9}) == []
    assert residual_notes(path, {"residual_rms_pct_bw": None}) == []
