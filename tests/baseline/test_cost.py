"""The baseline's cost (thesis eq. 6.3, 6.8): controls -> states, fixed foot, static parts."""

from __future__ import annotations

import numpy as np
import pytest
from baseline_factory import synthetic_trial

from sts_pipeline.baseline.cost import BaselineCost, controls_to_states
from sts_pipeline.baseline.problem import build_problem
from sts_pipeline.baseline.settings import BaselineSettings


@pytest.fixture(scope="module")
def trial():
    return synthetic_trial()


def test_controls_to_states_rates_match_differentiated_ik(trial):
    model, ref, _ = trial
    l2, l3 = model.l[1], model.l[2]
    t = np.linspace(0, 1, 401)
    X = 0.1 * np.sin(2 * t) - 0.2
    Y = 0.5 + 0.1 * t**2
    P = np.pi + 0.3 * np.cos(3 * t)
    q, dq, ddq, _ = controls_to_states(
        l2=l2,
        l3=l3,
        phi1=3.5,
        X=(X, 0.2 * np.cos(2 * t), -0.4 * np.sin(2 * t)),
        Y=(Y, 0.2 * t, np.full_like(t, 0.2)),
        phi4=(P, -0.9 * np.sin(3 * t), -2.7 * np.cos(3 * t)),
    )
    dt = t[1] - t[0]
    fd1 = np.gradient(q, dt, axis=0)
    fd2 = np.gradient(dq, dt, axis=0)
    assert np.allclose(fd1[2:-2], dq[2:-2], atol=2e-4)
    assert np.allclose(fd2[2:-2], ddq[2:-2], atol=2e-3)
    assert np.all(q[:, 0] == 3.5) and np.all(dq[:, 0] == 0) and np.all(ddq[:, 0] == 0)


def test_full_model_with_phi1_held_equals_the_fixed_foot_model(trial):
    model, ref, _ = trial
    q, dq, ddq = ref.phi.copy(), ref.dphi.copy(), ref.ddphi.copy()
    dq[:, 0] = ddq[:, 0] = 0.0
    phi1 = q[0, 0]
    q[:, 0] = phi1
    full = model.inverse_dynamics(q, dq, ddq)
    fixed = model.with_fixed_foot(phi1).inverse_dynamics(q[:, 1:], dq[:, 1:], ddq[:, 1:])
    assert np.allclose(full[:, 1:], fixed, rtol=1e-12, atol=1e-9)


def test_static_parts_cost_is_gravity_torque_squared(trial):
    model, ref, _ = trial
    prob, phi1, _ = build_problem(model=model, reference=ref, settings=BaselineSettings())
    cost = BaselineCost(model=model, contact=None, phi1=phi1, weights=np.ones(1))
    ctrl = [(np.array([[v]]), np.zeros((1, 1)), np.zeros((1, 1))) for v in prob.initial_values]
    f, parts = cost.integrand(ctrl)
    q = parts["q"][0, 0]
    tau = model.joint_torques(model.inverse_dynamics(q, np.zeros(4), np.zeros(4)))
    assert np.isclose(f[0, 0], np.sum(tau[:3] ** 2), rtol=1e-12)
    # gravity torque only: -g(q) cumulated
    assert np.allclose(parts["Gamma"][0, 0], -model.gravity_forces(q), atol=1e-9)
