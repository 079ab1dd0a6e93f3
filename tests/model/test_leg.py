"""Two-link leg kinematics (model.leg): closed form, model FK and numerical cross-check."""

from __future__ import annotations

import numpy as np
import pytest
from baseline_factory import DEG, synthetic_trial

from sts_pipeline.model.leg import (
    leg_forward_kinematics,
    leg_inverse_kinematics,
    leg_inverse_kinematics_numerical,
)


@pytest.fixture(scope="module")
def trial():
    return synthetic_trial()


def test_leg_ik_round_trip_closed_form_model_fk_and_numerical(trial):
    model, ref, _ = trial
    l2, l3 = model.l[1], model.l[2]
    rng = np.random.default_rng(0)
    phi2 = rng.uniform(160, 185, 50) * DEG
    flex = rng.uniform(1, 110, 50) * DEG
    phi3 = phi2 + flex
    q = np.column_stack([np.full(50, ref.phi[0, 0]), phi2, phi3, np.full(50, np.pi)])
    pos = model.joint_positions(q)
    X, Y = (pos[:, 3] - pos[:, 1]).T
    assert np.allclose(leg_forward_kinematics(phi2, phi3, l2, l3), (X, Y), atol=1e-14)
    a2, a3, excess = leg_inverse_kinematics(X, Y, l2, l3)
    assert np.all(excess == 0)
    assert np.max(np.abs(a2 - phi2)) < 1e-10 and np.max(np.abs(a3 - phi3)) < 1e-10
    guess = np.column_stack([phi2, phi3]) + 0.05
    num = leg_inverse_kinematics_numerical(model, ref.phi[0, 0], X[:10], Y[:10], guess[:10])
    assert np.max(np.abs(num - np.column_stack([phi2, phi3])[:10])) < 1e-9


def test_leg_ik_reports_the_reach_excess():
    phi2, phi3, excess = leg_inverse_kinematics(np.array([0.0]), np.array([1.0]), 0.4, 0.4)
    assert np.isclose(excess[0], 0.2)
    assert np.isclose(phi2[0], np.pi, atol=1e-5) and np.isclose(phi3[0], np.pi, atol=1e-5)
