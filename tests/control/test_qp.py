"""QP controller (both backends): equals the analytic controller with inactive bounds."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from control_factory import demo_trial

from sts_pipeline.control.integrate import integrate_zoh
from sts_pipeline.control.osc import AnalyticController
from sts_pipeline.control.qp import QpController, torque_map
from sts_pipeline.control.settings import IntegratorSettings, OscSettings, QpSettings
from sts_pipeline.control.simulate import plant_accelerations, trial_reference
from sts_pipeline.errors import SimulationError

DEMO = demo_trial(t_end_s=2.5)


BACKENDS = ("clarabel", "cvxpy")


def _setup(approach, posture, qp=None):
    s = OscSettings.thesis_defaults(
        approach=approach, posture=posture, phi1_des_rad=float(DEMO.q[-1, 0])
    )
    ref = trial_reference(
        model=DEMO.model, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq, ddq=DEMO.ddq, osc=s
    )
    model = DEMO.model.with_fixed_foot(float(DEMO.q[0, 0])) if approach == "triple" else DEMO.model
    ana = AnalyticController(model=model, reference=ref, settings=s, contact=DEMO.contact)
    qpc = QpController(
        model=model, reference=ref, settings=s, contact=DEMO.contact, qp=qp or QpSettings()
    )
    return model, ana, qpc


CASES = [
    ("one", "none"),
    ("one", "inertia"),
    ("one", "moore_penrose"),
    ("one", "general"),
    ("two", "inertia"),
    ("two", "general"),
    ("triple", "none"),
]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(("approach", "posture"), CASES)
def test_qp_with_inactive_bounds_equals_the_analytic_controller(approach, posture, backend):
    model, ana, qpc = _setup(approach, posture, QpSettings(backend=backend))
    if backend == "cvxpy":
        assert qpc.backend.level2_problem.is_dpp() and qpc.backend.level1_problem.is_dpp()
    rng = np.random.default_rng(5)
    cols = slice(1, 4) if approach == "triple" else slice(0, 4)
    for _ in range(6):
        k = rng.integers(0, len(DEMO.time_s))
        q = DEMO.q[k, cols] + rng.normal(0, 0.05, model.n_dof)
        dq = DEMO.dq[k, cols] + rng.normal(0, 0.3, model.n_dof)
        t = float(DEMO.time_s[k])
        ddq, gamma = qpc.solve_step(t, q, dq)
        np.testing.assert_allclose(ddq, ana.accelerations(t, q, dq), atol=1e-6)
        np.testing.assert_allclose(gamma, ana.torques(t, q, dq), atol=1e-5)
    st = qpc.statistics()
    assert st["n_level1"] == 0 and st["backend"] == backend
    # the fast backend needs no solver call when no bound exists
    assert st["n_closed_form"] == (6 if backend == "clarabel" else 0)


def _bound_case(approach, scale, backend="cvxpy"):
    model, ana, _ = _setup(approach, "none" if approach == "triple" else "inertia")
    t, k = 1.0, 100
    cols = slice(1, 4) if approach == "triple" else slice(0, 4)
    q, dq = DEMO.q[k, cols], DEMO.dq[k, cols]
    T = torque_map(model)
    tau = T @ ana.torques(t, q, dq)
    knee_limit = scale * abs(tau[1])
    posture = "none" if approach == "triple" else "inertia"
    qp = QpSettings(torque_limits_Nm_per_side=(1e3, knee_limit, 1e3), backend=backend)
    _, _, qpc = _setup(approach, posture, qp)
    ddq, gamma = qpc.solve_step(t, q, dq)
    assert abs((T @ gamma)[1]) <= knee_limit * (1 + 1e-6)
    # equations of motion hold (eq. 2.14 with the modelled chair force)
    F = DEMO.contact.forces(model, q, dq)
    np.testing.assert_allclose(model.inverse_dynamics(q, dq, ddq, *F), gamma, atol=1e-6)
    return model, ana, qpc, (t, q, dq), ddq


@pytest.mark.parametrize("backend", BACKENDS)
def test_redundancy_absorbs_a_knee_bound_task_still_exact(backend):
    """Approach one has a 1-D null space: a mild knee bound changes the posture, not the task."""
    _, ana, qpc, (t, q, dq), ddq = _bound_case("one", 0.8, backend)
    st = qpc.statistics()
    assert st["n_level1"] == 0 and st["n_torque_bound_active"] == 1
    assert st["n_closed_form"] == 0  # the closed form violates the bound: solver called
    d = qpc.step_data(t, q, dq)
    np.testing.assert_allclose(d.J @ ddq, d.r, atol=1e-7)
    assert np.abs(ddq - ana.accelerations(t, q, dq)).max() > 1e-2


@pytest.mark.parametrize("backend", BACKENDS)
def test_binding_torque_bound_keeps_strict_task_priority(backend):
    """Triple pendulum (no redundancy): the bound forces level 1; the residual is its optimum."""
    _, _, qpc, (t, q, dq), ddq = _bound_case("triple", 0.5, backend)
    st = qpc.statistics()
    assert st["n_level1"] == 1 and st["n_torque_bound_active"] == 1
    d = qpc.step_data(t, q, dq)
    res2 = np.linalg.norm(d.J @ ddq - d.r)
    # the level-1 optimum from the cvxpy definition, whatever backend made ddq
    ref = QpController(model=qpc.model, reference=qpc.reference, settings=qpc.settings,
                       contact=qpc.contact, qp=replace(qpc.qp, backend="cvxpy"))  # fmt: skip
    s1 = ref.backend.level1(d, t)
    assert s1.status == "optimal"
    res1 = np.linalg.norm(d.J @ s1.ddq - d.r)
    assert res2 == pytest.approx(res1, rel=1e-5, abs=1e-7)
    assert res2 > 1e-3  # the bound really costs task accuracy


@pytest.mark.parametrize("backend", BACKENDS)
def test_infeasible_qp_raises_simulation_error_with_time(backend):
    bad = ((0.5, -0.5),) * 4  # lower limit above upper limit
    _, _, qpc = _setup("one", "inertia", QpSettings(angle_limits_rad=bad, backend=backend))
    with pytest.raises(SimulationError, match="not solved") as info:
        qpc.solve_step(0.25, DEMO.q[25], DEMO.dq[25])
    assert info.value.time_s == pytest.approx(0.25)


def test_qp_closed_loop_equals_analytic_closed_loop_under_zero_order_hold():
    model, ana, qpc = _setup("one", "inertia", QpSettings(control_rate_hz=200.0))
    plant = plant_accelerations(model, DEMO.contact)
    settings = IntegratorSettings(dt_out_s=0.005)
    kw = {"plant": plant, "q0": DEMO.q[0], "dq0": DEMO.dq[0], "t_end_s": 1.2,
          "control_rate_hz": 200.0, "settings": settings}  # fmt: skip
    a = integrate_zoh(control=ana.torques, **kw)
    b = integrate_zoh(control=qpc.torques, **kw)
    assert np.abs(a.q - b.q).max() < 1e-6
    assert b.n_control == 240


@pytest.mark.parametrize("backend", BACKENDS)
def test_knee_angle_limit_keeps_the_knee_out_of_hyperextension(backend):
    """The qplimit run's bound: knee (phi3 - phi2) >= 0 over the look-ahead horizon."""
    qp = QpSettings(angle_limits_rad=((-np.inf, np.inf), (-np.inf, np.inf), (0.0, np.inf),
                                      (-np.inf, np.inf)), angle_horizon_s=0.05,
                    backend=backend)  # fmt: skip
    _, ana, qpc = _setup("one", "inertia", qp)
    t = 2.0
    # a nearly straight standing leg whose knee is extending fast (0.01 rad flexed, -1 rad/s)
    q = np.array([DEMO.q[-1, 0], np.pi - 0.02, np.pi - 0.01, np.pi])
    dq = np.array([0.0, 0.5, -0.5, 0.0])
    h = qp.angle_horizon_s

    def knee_ahead(ddq):
        return (q[2] - q[1]) + h * (dq[2] - dq[1]) + 0.5 * h**2 * (ddq[2] - ddq[1])

    assert knee_ahead(ana.accelerations(t, q, dq)) < -1e-3  # unbounded: into hyperextension
    ddq, gamma = qpc.solve_step(t, q, dq)
    assert knee_ahead(ddq) >= -1e-7
    F = DEMO.contact.forces(qpc.model, q, dq)
    np.testing.assert_allclose(qpc.model.inverse_dynamics(q, dq, ddq, *F), gamma, atol=1e-6)
