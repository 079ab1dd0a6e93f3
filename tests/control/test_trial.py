"""control/trial.py, the core of ``sts simulate``: one run in its window and its JSON
summary, a failure recorded as a result (the trajectory up to it), the error otherwise."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from control_factory import demo_trial

from sts_pipeline.control import trial as core
from sts_pipeline.control.settings import OscSettings, SimulationSettings
from sts_pipeline.errors import SimulationError
from sts_pipeline.methods import simulate_method
from sts_pipeline.verdict import VerdictLimits

DEMO = demo_trial(t_end_s=1.0)
T0 = 10.0  # the window starts at 10 s of the trial's clock
WINDOW = SimpleNamespace(
    to_json_dict=lambda: {"start_s": T0, "end_s": T0 + 1.0},
    start_reason="test window", chair_force="gaussian",
)  # fmt: skip
METHOD = simulate_method("one", "inertia", "analytic").to_json_dict()


def _run(**kw):
    osc = OscSettings.thesis_defaults(approach="one", posture="inertia",
                                      phi1_des_rad=float(DEMO.q[-1, 0]))  # fmt: skip
    settings = SimulationSettings(osc=osc, t_end_s=0.6)
    return core.simulate_window(
        model=DEMO.model, contact=DEMO.contact, t=DEMO.time_s + T0, q=DEMO.q, dq=DEMO.dq,
        ddq=DEMO.ddq, settings=settings, window=WINDOW, method=METHOD,
        limits=VerdictLimits(), lowpass_hz=3.5, **kw,
    )  # fmt: skip


def _failing_at(monkeypatch, t_fail_s: float):
    """simulate_trial that diverges at ``t_fail_s`` (window clock) for a run past it."""
    real = core.simulate_trial
    calls = []

    def simulate(**kw):
        calls.append(kw["settings"].t_end_s)
        if kw["settings"].t_end_s > t_fail_s:
            raise SimulationError(None, "diverged: |dq| > 50 rad/s", t_fail_s)
        return real(**kw)

    monkeypatch.setattr(core, "simulate_trial", simulate)
    return calls


def test_a_run_gives_its_table_and_summary():
    sim = _run()
    s = sim.to_json_dict()
    assert s["success"] and s["status"] == 0 and sim.failure is None
    assert s["t_start_s"] == T0 and s["t_end_s"] == pytest.approx(T0 + 0.6)
    table = sim.table()
    assert len(table) == 601 and table["time_s"].iloc[0] == pytest.approx(T0)
    assert s["method"] == METHOD and s["controller"] == "analytic"
    assert s["window_s"] == WINDOW.to_json_dict() and s["window_start_reason"] == "test window"
    # without an invdyn file: e2 against this model's inverse dynamics, e3 skipped
    assert s["metrics"]["e3_skipped"] == "no --invdyn file given"
    assert s["metrics"]["e2_route"] == "top-down, modelled chair force (this stage)"
    assert s["verdict"] == sim.verdict.verdict and "verdict_limits" in s
    assert np.allclose(s["settings"]["thesis_gains"]["k"], s["settings"]["osc"]["k_task_1_s2"])


def test_a_diverging_run_raises_unless_recorded(monkeypatch):
    _failing_at(monkeypatch, 0.3)
    with pytest.raises(SimulationError, match=r"diverged: .*\(at t = 0.3000 s\)"):
        _run()


def test_a_recorded_failure_keeps_the_trajectory_up_to_it(monkeypatch):
    calls = _failing_at(monkeypatch, 0.3)
    sim = _run(record_failure=True)
    s = sim.to_json_dict()
    assert not s["success"] and s["status"] == -1 and s["partial"]
    assert s["failure"]["kind"] == "diverged" and s["failure"]["detail"] == "|dq| > 50 rad/s"
    assert s["failure_time_s"] == pytest.approx(T0 + 0.3)
    assert s["message"] == f"diverged at t = {T0 + 0.3:.3f} s (|dq| > 50 rad/s)"
    # re-run to the last output sample before the failure, one sample back (partial_simulation)
    assert calls[1] == pytest.approx(0.298)
    assert s["failure"]["partial_end_s"] == pytest.approx(T0 + 0.298)
    assert sim.table()["time_s"].iloc[-1] == pytest.approx(T0 + 0.298)
    assert sim.verdict.verdict == "failed"


def test_the_error_names_the_stage_input():
    exc = SimulationError(None, "diverged: |dq| > 50 rad/s", 0.25)
    named = exc.naming("sagittal/s/t.parquet")
    assert str(named) == "sagittal/s/t.parquet: diverged: |dq| > 50 rad/s (at t = 0.2500 s)"
    assert named.time_s == 0.25
    assert str(SimulationError(None, "singular").naming("x")) == "x: singular"


def test_the_settings_json_carries_the_qp_only_for_a_qp_run():
    from sts_pipeline.control.settings import QpSettings

    osc = OscSettings.thesis_defaults(approach="two", posture="inertia", phi1_des_rad=3.0)
    out = core.settings_json(SimulationSettings(osc=osc))
    assert "qp" not in out and out["controller"] == "analytic"
    assert np.allclose(out["osc"]["k_task_1_s2"], out["thesis_gains"]["k"])
    qp = core.settings_json(SimulationSettings(osc=osc, controller="qp", qp=QpSettings()))
    assert qp["qp"]["backend"] == QpSettings().backend
