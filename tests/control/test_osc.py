"""Analytic OSC controller: exact identities (thesis eq. 4.17-4.34, appendix E)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from control_factory import demo_trial

from sts_pipeline.control.osc import (
    AnalyticController,
    SingularConfigurationError,
    null_space_basis,
    null_space_projector,
    osc_accelerations,
    osc_torques,
    posture_jacobian,
    posture_pseudo_inverse,
    task_pseudo_inverse,
    weighted_pseudo_inverse,
)
from sts_pipeline.control.reference import build_reference, quintic_hermite
from sts_pipeline.control.settings import OscSettings

DEMO = demo_trial()
MODEL = DEMO.model


def _states(n=8, seed=1):
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(DEMO.time_s), n)
    q = DEMO.q[idx] + rng.normal(0, 0.1, (n, 4))
    dq = rng.normal(0, 1.0, (n, 4))
    return q, dq


def _settings(approach="one", posture="inertia", **kw):
    kw.setdefault("phi1_des_rad", float(DEMO.q[-1, 0]))
    return OscSettings.thesis_defaults(approach=approach, posture=posture, **kw)


def _reference(s):
    return build_reference(
        model=MODEL, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq, ddq=DEMO.ddq,
        approach=s.model_approach, rows=s.task_rows,
    )  # fmt: skip


def _controller(s, contact=DEMO.contact):
    return AnalyticController(model=MODEL, reference=_reference(s), settings=s, contact=contact)


def _consistency_residual(J, A, Jpinv):
    """max |J A^-1 (I - J^T J^+T)| (appendix E, eq. 3): zero for a dynamically consistent J^+."""
    n = A.shape[0]
    return np.abs(J @ np.linalg.solve(A, np.eye(n) - J.T @ Jpinv.T)).max()


@pytest.mark.parametrize("approach", ["one", "two"])
def test_inertia_task_inverse_is_dynamically_consistent_and_others_are_not(approach):
    s_in, s_w = _settings(approach), _settings(approach, task_inverse="weighted")
    for q, _ in zip(*_states(), strict=True):
        A = MODEL.mass_matrix(q)
        J = MODEL.task_jacobian(q, approach)
        assert _consistency_residual(J, A, task_pseudo_inverse(J, A, s_in)) < 1e-12
        assert _consistency_residual(J, A, task_pseudo_inverse(J, A, s_w)) > 1e-3


def test_inertia_posture_inverse_is_dynamically_consistent_moore_penrose_is_not():
    Jp = posture_jacobian()
    for q, _ in zip(*_states(), strict=True):
        A = MODEL.mass_matrix(q)
        inert = posture_pseudo_inverse(A, _settings(posture="inertia"))[:, None]
        mp = posture_pseudo_inverse(A, _settings(posture="moore_penrose"))[:, None]
        gen = posture_pseudo_inverse(A, _settings(posture="general"))[:, None]
        assert _consistency_residual(Jp, A, inert) < 1e-12
        assert _consistency_residual(Jp, A, mp) > 1e-3
        assert _consistency_residual(Jp, A, gen) > 1e-3
        # all satisfy J_p J_p^+ = 1 (eq. 4.33)
        for v in (inert, mp, gen):
            assert (Jp @ v)[0, 0] == pytest.approx(1.0, abs=1e-14)
        # the inertia-weighted one is the first column of A^-1 scaled (eq. 4.31)
        Ainv = np.linalg.inv(A)
        np.testing.assert_allclose(inert[:, 0], Ainv[:, 0] / Ainv[0, 0], rtol=1e-12)


@pytest.mark.parametrize("approach", ["one", "two"])
def test_projector_is_the_orthogonal_null_space_projector(approach):
    for q, _ in zip(*_states(), strict=True):
        J = MODEL.task_jacobian(q, approach)
        P = null_space_projector(J)
        assert np.abs(J @ P).max() < 1e-14
        np.testing.assert_allclose(P @ P, P, atol=1e-14)
        np.testing.assert_allclose(P, P.T, atol=1e-15)
        assert round(np.trace(P)) == 4 - J.shape[0]
        np.testing.assert_allclose(P, np.eye(4) - np.linalg.pinv(J) @ J, atol=1e-13)


@pytest.mark.parametrize("m", [2, 3])
def test_closed_form_null_space_basis_equals_the_svd_projector(m):
    """The cofactor basis is orthonormal, spans N(J) and gives scipy's projector N N^T."""
    rng = np.random.default_rng(11 + m)
    approach = "two" if m == 2 else "one"
    Js = [MODEL.task_jacobian(q, approach) for q in _states(20, seed=m)[0]]
    Js += [rng.normal(size=(m, 4)) * rng.uniform(0.01, 100.0, 4) for _ in range(200)]
    for J in Js:
        N = null_space_basis(J)
        assert N.shape == (4, 4 - m)
        assert np.abs(J @ N).max() < 1e-13 * np.abs(J).max()
        np.testing.assert_allclose(N.T @ N, np.eye(4 - m), atol=1e-13)
        S = scipy.linalg.null_space(J)
        np.testing.assert_allclose(N @ N.T, S @ S.T, atol=1e-12)


def test_null_space_basis_of_a_rank_deficient_jacobian_falls_back_to_the_svd():
    J = MODEL.task_jacobian(DEMO.q[50], "one")
    J[2] = 2.0 * J[0] - J[1]  # rank 2: the null space is two-dimensional
    N, S = null_space_basis(J), scipy.linalg.null_space(J)
    assert N.shape == S.shape == (4, 2)
    np.testing.assert_allclose(N @ N.T, S @ S.T, atol=1e-12)
    assert null_space_basis(np.zeros((2, 4))).shape == (4, 4)


def test_controller_chair_force_equals_the_contact_law():
    """The one-state chair force of the right-hand side (numba kernels) equals ``forces``."""
    s = _settings("one", "inertia")
    ctl = _controller(s)
    n_seated = 0
    for q, dq in zip(DEMO.q[::7], DEMO.dq[::7], strict=True):
        F = ctl._chair_force(q, dq)
        expected = DEMO.contact.forces(MODEL, q, dq)
        np.testing.assert_allclose(F, expected, rtol=1e-12, atol=1e-9)
        n_seated += expected[1] > 10.0
    assert 0 < n_seated < len(DEMO.q[::7])  # seated and standing states both covered


@pytest.mark.parametrize("approach", ["one", "two"])
def test_task_reference_at_one_instant_equals_the_ppoly(approach):
    s = _settings(approach)
    ref = _reference(s)
    rng = np.random.default_rng(5)
    # inside intervals, on knots, at both ends and beyond them (extrapolation)
    ts = np.concatenate([rng.uniform(0.0, 3.0, 50), DEMO.time_s[::37], [0.0, 3.0, -0.01, 3.02]])
    for t in ts:
        for k, got in enumerate(ref.task(float(t))):
            want = ref.x(t, k)
            assert got.shape == (len(s.task_rows),)
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12 * max(1, 10**k))


def test_singular_task_jacobian_and_non_finite_state_raise_singular_configuration():
    """A stretched leg (the y row of J vanishes) and a NaN state: SingularConfigurationError,
    which the scipy path's right-hand side turns into a rejected step."""
    q = np.full(4, np.pi)
    J, A = MODEL.task_jacobian(q, "one"), MODEL.mass_matrix(q)
    assert np.abs(J[1]).max() < 1e-15
    with pytest.raises(SingularConfigurationError, match="singular task Jacobian"):
        weighted_pseudo_inverse(J, A)
    with pytest.raises(SingularConfigurationError):
        task_pseudo_inverse(J, A, _settings("one"), A_inv=np.linalg.inv(A))
    s = _settings("one", "inertia")
    ctl = _controller(s)
    with pytest.raises(SingularConfigurationError):
        ctl.closed_loop_accelerations(0.5, np.full(4, np.nan), np.zeros(4))
    assert np.all(np.isfinite(ctl.closed_loop_accelerations(0.5, DEMO.q[50], DEMO.dq[50])))


def test_weighted_pseudo_inverse_is_a_right_inverse():
    rng = np.random.default_rng(3)
    J = rng.normal(size=(2, 4))
    W = np.diag(rng.uniform(0.1, 10, 4))
    np.testing.assert_allclose(J @ weighted_pseudo_inverse(J, W), np.eye(2), atol=1e-13)


def _terms(q, dq, s, t=1.2, offset=0.01):
    ref = _reference(s)
    x_des, dx_des, ddx_des = ref.task(t)
    return osc_accelerations(
        A=MODEL.mass_matrix(q), Jt=MODEL.task_jacobian(q, s.model_approach),
        Jt_dot_dq=MODEL.task_bias(q, dq, s.model_approach),
        x=MODEL.head_pose(q)[list(s.task_rows)], x_des=x_des + offset, dx_des=dx_des,
        ddx_des=ddx_des, dq=dq, phi1=q[0], settings=s,
    )  # fmt: skip


@pytest.mark.parametrize("approach", ["one", "two"])
@pytest.mark.parametrize("posture", ["none", "inertia", "moore_penrose", "general"])
def test_commanded_accelerations_realise_the_task_law(approach, posture):
    s = _settings(approach, posture)
    for q, dq in zip(*_states(), strict=True):
        tm = _terms(q, dq, s)
        J = MODEL.task_jacobian(q, approach)
        # J ddq + dJ dq = ddx_t* exactly (eq. 4.14 with J ddq_corr = 0)
        np.testing.assert_allclose(
            J @ tm.ddq + MODEL.task_bias(q, dq, approach), tm.ddx_star, atol=1e-10
        )
        assert np.abs(J @ tm.ddq_posture).max() < 1e-10


@pytest.mark.parametrize("approach", ["one", "two"])
def test_task_inverse_weighting_has_no_influence_with_posture_control(approach):
    """(I - P) J_w^+ = J^# for every weighting: eq. 4.24 does not depend on W (thesis 4.5.1)."""
    rng = np.random.default_rng(7)
    for posture in ("inertia", "moore_penrose", "general"):
        s0 = _settings(approach, posture)
        for q, dq in zip(*_states(), strict=True):
            w = tuple(rng.uniform(1e-3, 1e4, 4))
            s1 = _settings(approach, posture, task_inverse="weighted", task_weights=w)
            np.testing.assert_allclose(
                _terms(q, dq, s0).ddq, _terms(q, dq, s1).ddq, rtol=1e-9, atol=1e-9
            )
    # ... but it does without posture control (ddq = J_w^+ r, a different null-space part)
    q, dq = _states(1)[0][0], _states(1)[1][0]
    a = _terms(q, dq, _settings(approach, "none")).ddq
    b = _terms(q, dq, _settings(approach, "none", task_inverse="weighted")).ddq
    assert np.abs(a - b).max() > 1e-3


def test_zero_error_at_rest_gives_gravity_compensation():
    q = DEMO.q[0].copy()
    dq = np.zeros(4)
    s = _settings("one", "inertia", phi1_des_rad=float(q[0]))
    x = MODEL.head_pose(q)
    tm = osc_accelerations(
        A=MODEL.mass_matrix(q), Jt=MODEL.task_jacobian(q, "one"), Jt_dot_dq=np.zeros(3), x=x,
        x_des=x, dx_des=np.zeros(3), ddx_des=np.zeros(3), dq=dq, phi1=q[0], settings=s,
    )  # fmt: skip
    assert np.abs(tm.ddq).max() == 0.0
    gamma = osc_torques(
        A=MODEL.mass_matrix(q), b=MODEL.bias_forces(q, dq), g=MODEL.gravity_forces(q),
        Q=np.zeros(4), ddq=tm.ddq,
    )  # fmt: skip
    np.testing.assert_allclose(gamma, -MODEL.gravity_forces(q), atol=1e-12)


def test_torques_cancel_the_chair_force_in_the_forward_dynamics():
    s = _settings("one", "inertia")
    ctl = _controller(s)
    q, dq, t = DEMO.q[40] + 0.01, DEMO.dq[40], 0.4  # seated: chair force present
    F = DEMO.contact.forces(MODEL, q)
    assert F[1] > 100.0
    gamma = ctl.torques(t, q, dq)
    np.testing.assert_allclose(
        MODEL.forward_dynamics(q, dq, gamma, *F), ctl.accelerations(t, q, dq), atol=1e-9
    )
    no_chair = _controller(s, contact=None)
    np.testing.assert_allclose(
        gamma - no_chair.torques(t, q, dq), -MODEL.chair_forces(q, *F), atol=1e-9
    )


def test_triple_pendulum_inverts_the_square_task_jacobian():
    fixed = MODEL.with_fixed_foot(float(DEMO.q[0, 0]))
    s = _settings("triple", "none")
    q3 = DEMO.q[100, 1:] + 0.02
    J = fixed.task_jacobian(q3, "one")
    assert J.shape == (3, 3)
    A = fixed.mass_matrix(q3)
    np.testing.assert_allclose(task_pseudo_inverse(J, A, s) @ J, np.eye(3), atol=1e-12)


def test_settings_validation():
    with pytest.raises(ValueError, match="triple"):
        _settings("triple", "inertia")
    with pytest.raises(ValueError, match="J_p J_p"):
        _settings("one", "general", general_inverse=(0.5, 0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="task gains"):
        _settings("two", "none", k_task_1_s2=(1.0, 2.0, 3.0))


def test_quintic_hermite_reproduces_a_quintic_and_the_knot_data():
    t = np.array([0.0, 0.13, 0.4, 0.41, 1.0])
    c = np.array([0.3, -1.0, 2.0, 0.5, -0.7, 1.1])  # a quintic
    p = np.polynomial.Polynomial(c)
    pp = quintic_hermite(t, p(t), p.deriv(1)(t), p.deriv(2)(t))
    tt = np.linspace(0, 1, 97)
    for k in range(3):
        np.testing.assert_allclose(pp(tt, k), p.deriv(k)(tt), rtol=1e-9, atol=1e-9)


def test_square_task_inverse_is_exact_away_from_singularity_and_damped_at_it():
    from sts_pipeline.control.osc import DLS_EPS, dls_damping, square_task_inverse

    fixed = MODEL.with_fixed_foot(float(DEMO.q[0, 0]))
    J = fixed.task_jacobian(DEMO.q[100, 1:], "one")
    assert np.linalg.svd(J, compute_uv=False)[-1] > DLS_EPS
    np.testing.assert_allclose(square_task_inverse(J), np.linalg.inv(J), rtol=1e-12)
    straight = fixed.task_jacobian(np.array([np.pi, np.pi, np.pi]), "one")  # stretched leg
    assert np.linalg.svd(straight, compute_uv=False)[-1] < 1e-12
    inv = square_task_inverse(straight)
    lam2 = dls_damping(0.0)
    np.testing.assert_allclose(
        inv, straight.T @ np.linalg.inv(straight @ straight.T + lam2 * np.eye(3)), rtol=1e-12
    )
    assert np.all(np.isfinite(inv))
