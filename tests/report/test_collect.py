"""Tests of the report's collector: runs from their method block, skip files, job logs."""

from __future__ import annotations

import json

import pytest
import yaml
from report_fixture import write_results_tree

from sts_pipeline.errors import InputError
from sts_pipeline.methods import Method, simulate_method
from sts_pipeline.report.collect import Results, SkipRegistry, collect, method_of, read_run


def test_method_block_round_trip_and_labels():
    weak = simulate_method("one", "inertia", "qpweak", knee_strength=0.6)
    assert method_of({"method": weak.to_json_dict()}) == weak
    assert weak.family == "qp_whatif" and "60 %" in weak.label
    limit = simulate_method("one", "inertia", "qplimit", knee_min_rad=0.0)
    assert limit.family == "qp_limit" and "0 deg" in limit.label
    assert simulate_method("triple", "none", "analytic").family == "triple"
    assert method_of({}) is None and method_of({"method": {"key": "x"}}) is None
    assert isinstance(method_of({"method": weak.to_json_dict()}), Method)


def test_skip_registry_most_specific_first(tmp_path):
    path = tmp_path / "skipped.yaml"
    path.write_text(
        yaml.safe_dump(
            [
                {"stage": "simulate", "subject": "s", "reason": "general"},
                {
                    "stage": "simulate",
                    "subject": "s",
                    "trial": "t",
                    "run": "one_none_analytic",
                    "reason": "specific",
                },
            ]
        )
    )
    reg = SkipRegistry.from_files([path])
    assert reg.reason("simulate", "s", "t", "one_none_analytic") == "specific"
    assert reg.reason("simulate", "s", "t", "two_none_analytic") == "general"
    assert reg.reason("contact", "s") is None
    assert reg.runs("s", "t") == [("simulate", "one_none_analytic")]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([{"subject": "s"}]))
    with pytest.raises(InputError, match="without 'stage'"):
        SkipRegistry.from_files([bad])


def test_a_json_without_method_block_is_unreadable_not_guessed(tmp_path):
    write_results_tree(tmp_path)
    res = tmp_path / "results"
    path = res / "simulate" / "ci" / "trial02" / "two_general_analytic.json"
    data = json.loads(path.read_text())
    del data["method"]
    path.write_text(json.dumps(data))
    o = read_run(Results(res), SkipRegistry(), stage="simulate", subject="ci", trial="trial02",
                 key="two_general_analytic")  # fmt: skip
    assert o is not None and o.status == "failed"
    assert o.method.family == "" and o.method.approach == ""  # nothing taken from the name
    assert "simulate/ci/trial02/two_general_analytic.json" in o.reason
    assert '"method" block' in o.reason
    runs = collect(Results(res), SkipRegistry()).outcomes
    ok = [r for r in runs if r.status == "ok"]
    assert len(ok) == 12 and all(r.method.key != "two_general_analytic" for r in ok)


def test_subjects_and_trials_come_from_the_results(tmp_path):
    write_results_tree(tmp_path)
    got = collect(Results(tmp_path / "results"), SkipRegistry())
    assert [s.name for s in got.subjects] == ["ci", "nochair"]
    ci, nochair = got.subjects
    assert list(ci.trials) == ["trial01", "trial02"] and ci.simulate_trials == ["trial02"]
    assert ci.has_chair and ci.settings["chair_height_m"] == 0.45
    assert nochair.has_chair is False
    assert "no chair plate" in nochair.reasons["contact"]
