"""Knee-strength sweep: one QP run per strength, outcomes that follow the bound."""

from __future__ import annotations

import pytest
from control_factory import demo_trial

from sts_pipeline.control.osc import OscSettings
from sts_pipeline.control.qp import QpSettings
from sts_pipeline.control.qp_whatif import knee_strength_sweep
from sts_pipeline.control.simulate import SimulationSettings

DEMO = demo_trial(t_end_s=2.5)
FOOT = ((float(DEMO.q[:, 0].min()) - 0.035, float(DEMO.q[:, 0].max()) + 0.035),)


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
