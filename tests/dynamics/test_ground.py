"""The simulated ground reaction: statics, a Newton-Euler foot balance, the support fraction."""

from __future__ import annotations

import math

import numpy as np
import pytest
from control_factory import demo_trial

from sts_pipeline.dynamics.ground import (
    GroundReaction,
    cop_outside_fraction,
    foot_support,
    ground_reaction,
)

DEMO = demo_trial(t_end_s=3.0)


def test_quiet_standing_puts_the_cop_under_the_centre_of_mass():
    """Static, no chair: the floor carries the body weight and the COP is the COM's x."""
    m = DEMO.model
    q = DEMO.q[-5:]  # standing, at rest
    z = np.zeros_like(q)
    g = ground_reaction(m, q, z, z, np.zeros((len(q), 2)))
    np.testing.assert_allclose(g.Fy_N, m.total_mass_kg * m.g_m_s2, rtol=1e-12)
    np.testing.assert_allclose(g.Fx_N, 0.0, atol=1e-9)
    np.testing.assert_allclose(g.COPx_m, m.com(q)[:, 0], atol=1e-12)


def test_toe_moment_equals_a_newton_euler_balance_of_the_static_foot():
    """With the foot still (no rocking), the floor's moment on the foot about the toe from
    the Lagrangian inverse dynamics (sum Gamma) equals the foot's own moment balance: the
    ankle torque, the shank's force on the foot at the ankle and the foot's weight."""
    trial = demo_trial(t_end_s=3.0, rate_hz=1000.0, foot_rock_rad=0.0)
    m, q, dq, ddq = trial.model, trial.q, trial.dq, trial.ddq
    F_chair = np.stack(trial.contact.forces(m, q, dq), axis=-1)
    g = ground_reaction(m, q, dq, ddq, F_chair)
    # Newton-Euler of the three links above the foot: the force the foot exerts on the shank
    mass, com = m.m, m.segment_com(q)
    acc = np.gradient(np.gradient(com, trial.time_s, axis=0), trial.time_s, axis=0)
    gvec = np.array([0.0, -m.g_m_s2])
    F_ankle = np.einsum("k,nkd->nd", mass[1:], acc[:, 1:] - gvec) - F_chair
    tau_ankle = m.joint_torques(m.inverse_dynamics(q, dq, ddq, F_chair[:, 0], F_chair[:, 1]))[:, 2]
    r_ankle = m.joint_positions(q)[:, 1]
    r_c1 = com[:, 0]
    w1 = np.tile(mass[0] * gvec, (len(q), 1))  # the foot's weight

    def cross(a, b):
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]

    mz = tau_ankle + cross(r_ankle, F_ankle) - cross(r_c1, w1)
    inner = slice(20, -20)  # finite differences at the ends are one-sided
    np.testing.assert_allclose(g.Mz_Nm[inner], mz[inner], atol=0.03)
    # and the floor force is the foot's balance too: F_floor = F_ankle - m1 g
    np.testing.assert_allclose(g.Fy_N[inner], (F_ankle[:, 1] - mass[0] * gvec[1])[inner], atol=0.2)


def test_support_runs_from_behind_the_ankle_to_the_toe():
    phi1 = float(DEMO.q[0, 0])
    heel, toe = foot_support(DEMO.model, phi1, heel_behind_ankle_m=0.05, toes_ahead_m=0.04)
    ankle_x = DEMO.model.joint_positions(DEMO.q[0])[1, 0]
    assert toe == 0.04
    assert heel == pytest.approx(ankle_x - 0.05)


def test_outside_fraction_counts_unloaded_samples_out_and_a_pulling_floor_in():
    cop = np.array([-0.1, -0.3, 0.05, np.nan, np.nan, -0.05, -1.5])
    fy = np.array([400.0, 400.0, 400.0, 1.0, -200.0, 400.0, 50.0])
    g = GroundReaction(Fx_N=np.zeros(7), Fy_N=fy, Mz_Nm=cop * fy, COPx_m=cop)
    # loaded: 0, 1, 2, 5; pulling: 4; outside: 1 (behind the heel), 2 (ahead of the toe), 4;
    # sample 6 carries 50 N < 25 % of 470 N: not judged (a seated foot load)
    frac = cop_outside_fraction(g, (-0.2, 0.0), body_weight_N=470.0, min_load_bw=0.25)
    assert frac == pytest.approx(3 / 5)
    # with every sample above 5 % of body weight judged, sample 6 counts (outside)
    assert cop_outside_fraction(g, (-0.2, 0.0), body_weight_N=470.0) == pytest.approx(4 / 6)
    empty = GroundReaction(*(np.full(2, math.nan),) * 4)
    assert math.isnan(cop_outside_fraction(empty, (-0.2, 0.0), body_weight_N=470.0))
