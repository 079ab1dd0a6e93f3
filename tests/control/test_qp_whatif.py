"""Knee-strength sweep: one QP run per strength, outcomes that follow the strength."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from control_factory import demo_trial

from sts_pipeline import cli
from sts_pipeline.control import qp_whatif
from sts_pipeline.control.qp_whatif import WhatIfOutcome, knee_strength_sweep, sweep_consistency
from sts_pipeline.control.settings import OscSettings, QpSettings, SimulationSettings

DEMO = demo_trial(t_end_s=2.5)
FOOT = ((float(DEMO.q[:, 0].min()) - 0.035, float(DEMO.q[:, 0].max()) + 0.035),)
CHECKS = ("success_with_strength", "stands_with_strength", "failure_later_with_strength",
          "peak_knee_torque_with_strength", "bound_steps_fall_with_strength",
          "head_lag_falls_with_strength")  # fmt: skip


def _sweep(strengths, t_end_s=1.5):
    osc = OscSettings.thesis_defaults(
        approach="one", posture="inertia", phi1_des_rad=float(DEMO.q[-1, 0])
    )
    inf = float("inf")
    qp = QpSettings(angle_limits_rad=FOOT + ((-inf, inf),) * 3)
    settings = SimulationSettings(osc=osc, t_end_s=t_end_s, controller="qp", qp=qp)
    seen = []
    out = knee_strength_sweep(
        model=DEMO.model, contact=DEMO.contact, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq,
        ddq=DEMO.ddq, settings=settings, strengths=strengths, progress=seen.append,
    )  # fmt: skip
    assert seen == out
    return out


@pytest.mark.slow
def test_sweep_outcomes_follow_the_knee_bound():
    weak, strong = _sweep([0.15, 0.5])
    assert [o.knee_limit_Nm_per_side for o in (weak, strong)] == [24.0, 80.0]
    assert weak.success and strong.success
    # the strong knee never reaches its bound: the plain QP (lag: the 1 kHz hold's share)
    assert strong.n_bound_active == 0 and strong.n_level1 == 0
    assert strong.head_lag_max_m < 5e-4
    assert strong.peak_knee_torque_Nm_per_side < 80.0
    # the weak knee saturates, the task gives way (level 1) and the head lags behind
    assert weak.n_bound_active > 0 and weak.n_level1 > 0
    assert weak.peak_knee_torque_Nm_per_side == pytest.approx(24.0, rel=1e-6)
    assert weak.head_lag_max_m > 3 * strong.head_lag_max_m, (weak, strong)


@pytest.mark.slow
def test_a_knee_too_weak_to_rise_does_not_stand():
    (o,) = _sweep([0.15], t_end_s=0.3)
    assert o.success and o.stands and o.n_bound_active == 0  # before the rise: no load
    with pytest.raises(ValueError, match="QP settings"):
        knee_strength_sweep(
            model=DEMO.model, contact=DEMO.contact, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq,
            ddq=DEMO.ddq, settings=SimulationSettings(osc=OscSettings.thesis_defaults(
                approach="one", posture="inertia", phi1_des_rad=1.0)), strengths=[0.1],
        )  # fmt: skip
    (f,) = _sweep([0.002], t_end_s=1.5)  # 0.32 N m: the run ends, the model is still low
    assert f.success and not f.stands and f.failure_time_s is None
    assert f.head_height_end_error_m > 0.1 and f.head_lag_max_m > 0.1


def _point(strength, *, success=True, stands=True, lag=2e-4, torque=30.0, bound=0, t_fail=None):
    return WhatIfOutcome(
        knee_strength=strength, knee_limit_Nm_per_side=160 * strength, success=success,
        stands=stands and success, head_lag_max_m=lag if success else None,
        head_height_end_error_m=0.0 if success else None,
        peak_knee_torque_Nm_per_side=torque if success else None,
        n_bound_active=bound if success else None, n_level1=0 if success else None,
        failure_time_s=t_fail, message="", wall_time_s=0.1,
    )  # fmt: skip


def test_sweep_consistency_names_the_check_that_fails():
    good = [_point(0.05, success=False, t_fail=1.5), _point(0.1, success=False, t_fail=2.7),
            _point(0.15, lag=4e-3, torque=24.0, bound=600), _point(0.3)]  # fmt: skip
    assert sweep_consistency(good[::-1]) == {**dict.fromkeys(CHECKS, True), "consistent": True,
                                             "inconsistent": []}  # fmt: skip
    cases = {
        "success_with_strength": [_point(0.1, stands=False), _point(0.2, success=False)],
        "stands_with_strength": [_point(0.1), _point(0.2, stands=False)],
        "failure_later_with_strength": [_point(0.1, success=False, t_fail=2.0),
                                        _point(0.2, success=False, t_fail=1.0)],
        "peak_knee_torque_with_strength": [_point(0.1, torque=24.0), _point(0.2, torque=20.0)],
        "bound_steps_fall_with_strength": [_point(0.1, bound=3), _point(0.2, bound=10)],
        "head_lag_falls_with_strength": [_point(0.1, lag=1e-3), _point(0.2, lag=5e-3)],
    }  # fmt: skip
    for name, points in cases.items():
        c = sweep_consistency(points)
        assert c["inconsistent"] == [name] and not c["consistent"], (name, c)


def test_a_non_finite_outcome_is_a_failed_row(monkeypatch):
    real = qp_whatif.simulate_trial

    def nan_torques(**kw):
        r = real(**kw)
        tau = r.tau.copy()
        tau[len(tau) // 2, 1] = np.nan
        return replace(r, tau=tau)

    monkeypatch.setattr(qp_whatif, "simulate_trial", nan_torques)
    (o,) = _sweep([0.5], t_end_s=0.2)
    assert not o.success and not o.stands and o.peak_knee_torque_Nm_per_side is None
    assert o.message.startswith("non-finite outcome: 1 NaN/inf")


@pytest.mark.slow
def test_ci_knee_strength_sweep_follows_the_strength(ci_inputs):
    """sts whatif on the ci subject: a row per strength, failures reported as rows, outcomes
    that follow the strength."""
    w = ci_inputs
    strengths = [0.5, 0.05, 0.15, 0.1, 0.3]
    argv = (f"whatif --sagittal {w}/sagittal/trial02.parquet --model {w}/model.json --contact "
            f"{w}/contact/gaussian.json --out {w}/whatif/trial02_knee.parquet "
            "--knee-strengths " + " ".join(map(str, strengths))).split()  # fmt: skip
    assert cli.main(["-q", *argv]) == 0
    table = pd.read_parquet(w / "whatif/trial02_knee.parquet")
    summary = json.loads((w / "whatif/trial02_knee.json").read_text())
    assert table["knee_strength"].tolist() == strengths  # one row per strength, as given
    done, failed = table[table["success"]], table[~table["success"]]
    assert len(done) >= 2 and len(failed) >= 1  # both kinds of row are exercised
    numbers = ["head_lag_max_m", "head_height_end_error_m", "peak_knee_torque_Nm_per_side"]
    assert np.isfinite(done[numbers].to_numpy()).all()
    assert (failed["message"].str.len() > 0).all() and failed["failure_time_s"].notna().all()
    assert not failed["stands"].any()
    c = summary["consistency"]
    assert c["consistent"], c
    # the knee never exceeds its bound, and the strongest knee is not at it
    assert (done["peak_knee_torque_Nm_per_side"]
            <= done["knee_limit_Nm_per_side"] * (1 + 1e-6)).all()  # fmt: skip
    strongest = done.sort_values("knee_strength").iloc[-1]
    assert strongest["stands"] and strongest["n_bound_active"] == 0
    assert summary["n_stands"] == int(table["stands"].sum())


def _outcome(strength: float, *, stands: bool, success: bool = True) -> WhatIfOutcome:
    return WhatIfOutcome(
        knee_strength=strength, knee_limit_Nm_per_side=160.0 * strength, success=success,
        stands=stands, head_lag_max_m=0.01 if success else None,
        head_height_end_error_m=0.0 if success else None,
        peak_knee_torque_Nm_per_side=160.0 * strength if success else None,
        n_bound_active=1 if success else None, n_level1=0 if success else None,
        failure_time_s=None if success else 0.4, message="ok" if success else "diverged",
        wall_time_s=0.1,
    )  # fmt: skip


def test_the_sweep_summary_counts_the_points_that_stand():
    """WhatIfSweep on hand-made points: the table has one row per point in the given order,
    the JSON counts the standing points and names the weakest of them."""
    osc = OscSettings.thesis_defaults(approach="one", posture="inertia", phi1_des_rad=3.0)
    settings = SimulationSettings(osc=osc, controller="qp", qp=QpSettings())
    points = (_outcome(0.3, stands=True), _outcome(0.1, stands=False, success=False),
              _outcome(0.2, stands=True))  # fmt: skip
    sweep = qp_whatif.WhatIfSweep(
        outcomes=points, settings=settings, knee_strengths=(0.3, 0.1, 0.2), hip_strength=1.0,
        stand_tolerance_m=0.05, window_s={"start_s": 0.0, "end_s": 3.0}, wall_time_s=1.5,
    )  # fmt: skip
    assert sweep.table()["knee_strength"].tolist() == [0.3, 0.1, 0.2]
    s = sweep.to_json_dict()
    assert s["n_stands"] == 2 and s["weakest_standing"] == 0.2
    assert s["consistency"] == sweep_consistency(points) and s["consistency"]["consistent"]
    assert s["settings"]["qp"]["backend"] == settings.qp.backend and s["wall_time_s"] == 1.5
    none = qp_whatif.WhatIfSweep(**{**sweep.__dict__, "outcomes": points[1:2]})
    assert none.to_json_dict()["weakest_standing"] is None
