"""The fast QP backend and the numba hold intervals against the cvxpy definition and scipy."""

from __future__ import annotations

import numpy as np
import pytest
from control_factory import demo_trial

from sts_pipeline.control import fast
from sts_pipeline.control.integrate import run_rk45
from sts_pipeline.control.settings import (
    IntegratorSettings,
    OscSettings,
    QpSettings,
    SimulationSettings,
)
from sts_pipeline.control.simulate import plant_accelerations, simulate_trial
from sts_pipeline.model.joints import SCHULTZ_STRENGTH_NM_PER_SIDE

DEMO = demo_trial(t_end_s=2.5)
FREE = (-np.inf, np.inf)
FOOT = ((float(DEMO.q[:, 0].min()) - 0.035, float(DEMO.q[:, 0].max()) + 0.035),)
KNEE_WEAK = (SCHULTZ_STRENGTH_NM_PER_SIDE["hip"], 0.15 * SCHULTZ_STRENGTH_NM_PER_SIDE["knee"],
             np.inf)  # fmt: skip
RUNS = {
    # the workflow's three QP runs; the knee limit at 1.2 rad binds during this short rise
    "qp": {},
    "qpweak": {"torque_limits_Nm_per_side": KNEE_WEAK, "angle_limits_rad": FOOT + (FREE,) * 3},
    "qplimit": {"angle_limits_rad": FOOT + (FREE, (1.2, np.inf), FREE)},
    # the balance constraint binds after seat-off (tests/control/test_qp_balance.py)
    "qpcop": {"angle_limits_rad": FOOT + (FREE,) * 3, "cop_limits_m": (-0.40, 0.05)},
}


def _run(backend, *, fast_path=True, t_end_s=1.2, **qp):
    osc = OscSettings.thesis_defaults(
        approach="one", posture="inertia", phi1_des_rad=float(DEMO.q[-1, 0])
    )
    settings = SimulationSettings(
        osc=osc, t_end_s=t_end_s, controller="qp", fast=fast_path,
        qp=QpSettings(backend=backend, **qp),
    )  # fmt: skip
    return simulate_trial(model=DEMO.model, contact=DEMO.contact, time_s=DEMO.time_s, q=DEMO.q,
                          dq=DEMO.dq, ddq=DEMO.ddq, settings=settings)  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("run", list(RUNS))
def test_fast_backend_trajectory_equals_the_cvxpy_definition(run):
    a, b = _run("clarabel", **RUNS[run]), _run("cvxpy", **RUNS[run])
    sa, sb = a.qp_stats, b.qp_stats
    assert (sa["backend"], sb["backend"]) == ("clarabel", "cvxpy")
    assert sa["n_steps"] == sb["n_steps"] == 1200
    assert np.abs(a.q - b.q).max() < 1e-8
    assert np.abs(a.gamma - b.gamma).max() < 1e-5
    # the same hierarchy decisions, step by step counts
    for key in ("n_level1", "n_level2_fallback", "n_torque_bound_active", "n_cop_limits_on",
                "n_cop_bound_active"):  # fmt: skip
        assert sa[key] == sb[key], key
    if run == "qp":
        assert sa["n_closed_form"] == sa["n_steps"]  # no bound: never a solver call
    else:
        assert sa["n_closed_form"] < sa["n_steps"]  # a bound binds: Clarabel was called
    if run == "qpweak":
        assert sa["n_level1"] > 0 and sa["n_torque_bound_active"] > 0
    if run == "qpcop":
        assert sa["n_level1"] > 0 and sa["n_cop_bound_active"] > 0
    for s in (sa, sb):
        times = s["solve_time_per_step_s"]
        assert 0 < times["median"] <= times["p99"] <= times["max"]


def test_numba_hold_interval_equals_scipy_rk45_on_the_plant():
    """One hold interval from a mid-rise state with a large Gamma: same steps, same states."""
    settings = IntegratorSettings()
    k = 90
    y0 = np.concatenate([DEMO.q[k], DEMO.dq[k]])
    gamma = np.array([5.0, -40.0, 30.0, 20.0])
    t_eval = np.array([0.0, 0.004, 0.01, 0.05, 0.2])
    plant = plant_accelerations(DEMO.model, DEMO.contact)

    def rhs(t, y):
        return np.concatenate([y[4:], plant(y[:4], y[4:], gamma)])

    ys_ref, nfev_ref, n_ref = run_rk45(rhs, y0, t_eval, settings, 4)
    ys, nfev, nsteps = fast.held_interval(DEMO.model, DEMO.contact, settings)(y0, t_eval, gamma)
    assert (nfev, nsteps) == (nfev_ref, n_ref) and nsteps > 3
    np.testing.assert_allclose(ys, ys_ref, rtol=0, atol=1e-11)
    # no chair: the plant without the contact force
    ys0, _, _ = fast.held_interval(DEMO.model, None, settings)(y0, t_eval, gamma)
    assert np.abs(ys0 - ys).max() > 1e-6


@pytest.mark.slow
def test_qp_run_on_numba_hold_equals_the_scipy_hold():
    a = _run("clarabel", t_end_s=0.6, **RUNS["qpweak"])
    b = _run("clarabel", fast_path=False, t_end_s=0.6, **RUNS["qpweak"])
    assert (a.path, b.path) == ("fast-zoh", "scipy-zoh")
    assert a.trajectory.nfev == b.trajectory.nfev
    assert np.abs(a.q - b.q).max() < 1e-11
