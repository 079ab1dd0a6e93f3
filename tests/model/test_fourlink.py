"""Independent checks of the four-link model: sympy Lagrange derivation, appendix C,
energy, finite differences, virtual work, fixed-foot variant, JSON round trip."""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import write_json
from sts_pipeline.io.model_files import read_model
from sts_pipeline.model import FourLinkModel, SegmentTable, winter_segments
from sts_pipeline.model.contact_geometry import ContactGeometry

THESIS_LENGTHS = (0.17, 0.3717, 0.3771, 0.7742)


def thesis_model(**kw) -> FourLinkModel:
    table = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=THESIS_LENGTHS)
    return FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403, **kw)


def random_model(rng: np.random.Generator) -> FourLinkModel:
    """Arbitrary parameters, so that no coincidence of Winter's ratios hides a wrong term."""
    m = rng.uniform(1.0, 30.0, 4)
    l = rng.uniform(0.1, 0.8, 4)
    s = l * rng.uniform(0.2, 0.8, 4)
    rho = l * rng.uniform(0.2, 0.6, 4)
    table = SegmentTable(
        mass_kg=m,
        length_m=l,
        com_m=s,
        radius_of_gyration_m=rho,
        inertia_kg_m2=m * rho**2,
        com_perp_m=l * rng.uniform(-0.3, 0.3, 4),  # off the link line: the D and H terms
    )
    return FourLinkModel.from_segments(
        table, b_x_m=rng.uniform(0, l[2]), b_y_m=rng.uniform(0, l[2]), g=rng.uniform(9, 10)
    )


def random_states(rng, n=20, dof=4):
    return (
        rng.uniform(-np.pi, 3 * np.pi, (n, dof)),
        rng.normal(0, 3, (n, dof)),
        rng.normal(0, 10, (n, dof)),
    )


# --------------------------------------------------------------------------- sympy
@functools.cache
def sympy_derivation():
    """Lagrange's equations of the second kind for the chain, from positions only."""
    q = sp.symbols("q1:5")
    dq = sp.symbols("dq1:5")
    ddq = sp.symbols("ddq1:5")
    m = sp.symbols("m1:5")
    l = sp.symbols("l1:5")
    s = sp.symbols("s1:5")
    J = sp.symbols("J1:5")
    p = sp.symbols("p1:5")  # centre of mass off the link line, anterior when upright
    g, bx, by, Fx, Fy = sp.symbols("g b_x b_y F_x F_y")

    def ddt(expr):
        return sum(sp.diff(expr, q[j]) * dq[j] + sp.diff(expr, dq[j]) * ddq[j] for j in range(4))

    x = y = sp.Integer(0)
    T = V = sp.Integer(0)
    joints = []
    for i in range(4):
        # s along the link (sin, -cos), p along it turned clockwise (-cos, -sin)
        cx = x + s[i] * sp.sin(q[i]) - p[i] * sp.cos(q[i])
        cy = y - s[i] * sp.cos(q[i]) - p[i] * sp.sin(q[i])
        vx, vy = ddt(cx), ddt(cy)
        T += sp.Rational(1, 2) * (m[i] * (vx**2 + vy**2) + J[i] * dq[i] ** 2)
        V += m[i] * g * cy
        x, y = x + l[i] * sp.sin(q[i]), y - l[i] * sp.cos(q[i])
        joints.append((x, y))
    knee, hip = joints[1], joints[2]
    # points on link 3 at b_x, b_y from the hip
    px = hip[0] - bx * sp.sin(q[2])
    py = hip[1] + by * sp.cos(q[2])
    Lg = T - V
    eom = [sp.expand(ddt(sp.diff(Lg, dq[i])) - sp.diff(Lg, q[i])) for i in range(4)]
    A = sp.Matrix(4, 4, lambda i, j: sp.diff(eom[i], ddq[j]))
    gvec = sp.Matrix([-sp.diff(V, q[i]) for i in range(4)])
    zero_dd = {d: 0 for d in ddq}
    b = sp.Matrix([eom[i].subs(zero_dd) + gvec[i] for i in range(4)])
    Q = sp.Matrix([Fx * sp.diff(px, q[i]) + Fy * sp.diff(py, q[i]) for i in range(4)])
    syms = dict(q=q, dq=dq, m=m, l=l, s=s, p=p, J=J, g=g, bx=bx, by=by, Fx=Fx, Fy=Fy)
    head = sp.Matrix([x, y, q[3]])
    return syms, A, b, gvec, Q, T, V, head, knee


def appendix_c_as_printed(syms):
    """Thesis appendix C, term by term as printed (A, b, g with its display sign, J_b^T)."""
    q, dq, m, l, s, J = (syms[k] for k in ("q", "dq", "m", "l", "s", "J"))
    g, bx, by = syms["g"], syms["bx"], syms["by"]
    c = sp.cos
    sn = sp.sin
    m1, m2, m3, m4 = m
    l1, l2, l3, l4 = l
    s1, s2, s3, s4 = s
    J1, J2, J3, J4 = J
    p1, p2, p3, p4 = q
    d1, d2, d3, d4 = dq
    k12 = m2 * l1 * s2 + m3 * l1 * l2 + m4 * l1 * l2
    k13 = m3 * l1 * s3 + m4 * l1 * l3
    k14 = m4 * l1 * s4
    k23 = m3 * l2 * s3 + m4 * l2 * l3
    k24 = m4 * l2 * s4
    k34 = m4 * l3 * s4
    A = sp.Matrix(
        [
            [
                m1 * s1**2 + m2 * l1**2 + m4 * l1**2 + J1,
                c(p1 - p2) * k12,
                c(p1 - p3) * k13,
                c(p1 - p4) * k14,
            ],
            [
                c(p1 - p2) * k12,
                m2 * s2**2 + m3 * l2**2 + m4 * l2**2 + J2,
                c(p2 - p3) * k23,
                c(p2 - p4) * k24,
            ],
            [c(p1 - p3) * k13, c(p2 - p3) * k23, m3 * s3**2 + m4 * l3**2 + J3, c(p3 - p4) * k34],
            [c(p1 - p4) * k14, c(p2 - p4) * k24, c(p3 - p4) * k34, m4 * s4**2 + J4],
        ]
    )
    b = sp.Matrix(
        [
            d2**2 * sn(p1 - p2) * k12 + d3**2 * sn(p1 - p3) * k13 + d4**2 * sn(p1 - p4) * k14,
            -(d1**2) * sn(p1 - p2) * k12 + d3**2 * sn(p2 - p3) * k23 + d4**2 * sn(p2 - p4) * k24,
            -(d1**2) * sn(p1 - p3) * k13 - d2**2 * sn(p2 - p3) * k23 + d4**2 * sn(p3 - p4) * k34,
            -(d1**2) * sn(p1 - p4) * k14 - d2**2 * sn(p2 - p4) * k24 - d3**2 * sn(p3 - p4) * k34,
        ]
    )
    minus_g = sp.Matrix(
        [
            (m1 * s1 + m2 * l1 + m3 * l1 + m4 * l1) * g * sn(p1),
            (m2 * s2 + m3 * l2 + m4 * l2) * g * sn(p2),
            (m3 * s3 + m4 * l3) * g * sn(p3),
            m4 * s4 * g * sn(p4),
        ]
    )
    JbT = sp.Matrix(
        [
            [l1 * c(p1), l1 * sn(p1)],
            [l2 * c(p2), l2 * sn(p2)],
            [(l3 - bx) * c(p3), (l3 - by) * sn(p3)],
            [0, 0],
        ]
    )
    return A, b, -minus_g, JbT


def _subs_model(syms, model: FourLinkModel) -> dict:
    d = {syms["g"]: model.g_m_s2, syms["bx"]: model.b_x_m, syms["by"]: model.b_y_m}
    pairs = (("m", model.m), ("l", model.l), ("s", model.s), ("p", model.p), ("J", model.J))
    for key, vals in pairs:
        d.update(dict(zip(syms[key], vals, strict=True)))
    return d


def test_closed_forms_equal_sympy_lagrange_derivation():
    syms, A, b, gvec, Q, *_ = sympy_derivation()
    rng = np.random.default_rng(1)
    args = [*syms["q"], *syms["dq"], syms["Fx"], syms["Fy"]]
    for _ in range(3):
        model = random_model(rng)
        sub = _subs_model(syms, model)
        fA, fb, fg, fQ = (sp.lambdify(args, M.subs(sub), "numpy") for M in (A, b, gvec, Q))
        q, dq, _ = random_states(rng, n=5)
        for qi, dqi in zip(q, dq, strict=True):
            F = rng.normal(0, 300, 2)
            a = (*qi, *dqi, *F)
            np.testing.assert_allclose(model.mass_matrix(qi), np.array(fA(*a), float), 1e-12, 1e-12)
            np.testing.assert_allclose(
                model.bias_forces(qi, dqi), np.array(fb(*a), float).ravel(), 1e-12, 1e-10
            )
            np.testing.assert_allclose(
                model.gravity_forces(qi), np.array(fg(*a), float).ravel(), 1e-12, 1e-10
            )
            np.testing.assert_allclose(
                model.chair_forces(qi, *F), np.array(fQ(*a), float).ravel(), 1e-12, 1e-10
            )


def test_appendix_c_differs_from_derivation_only_in_A11():
    """docs/model.md lists the differences; this pins them down exactly."""
    syms, A, b, gvec, Q, *_ = sympy_derivation()
    on_line = {pi: 0 for pi in syms["p"]}  # the thesis's centres of mass lie on the links
    A, b, gvec, Q = (M.subs(on_line) for M in (A, b, gvec, Q))
    A_c, b_c, g_c, JbT_c = appendix_c_as_printed(syms)
    dA = (A_c - A).applyfunc(lambda e: sp.simplify(sp.expand_trig(e)))
    expected = sp.zeros(4, 4)
    m3, l1 = syms["m"][2], syms["l"][0]
    expected[0, 0] = -m3 * l1**2  # the printed A11 misses the thigh mass
    assert sp.simplify(dA - expected) == sp.zeros(4, 4)
    assert (b_c - b).applyfunc(lambda e: sp.simplify(sp.expand_trig(e))) == sp.zeros(4, 1)
    assert (g_c - gvec).applyfunc(sp.simplify) == sp.zeros(4, 1)
    Q_c = JbT_c * sp.Matrix([syms["Fx"], syms["Fy"]])
    assert (Q_c - Q).applyfunc(sp.simplify) == sp.zeros(4, 1)
    # the printed A is not even positive definite for the thesis subject
    model = thesis_model()
    f_printed = sp.lambdify([*syms["q"]], A_c.subs(_subs_model(syms, model)))
    q = np.random.default_rng(0).uniform(0, 2 * np.pi, (200, 4))
    min_eig = [np.linalg.eigvalsh(np.array(f_printed(*qi), float)).min() for qi in q]
    assert min(min_eig) < -0.1


def test_kinetic_energy_from_segments_equals_quadratic_form_and_sympy():
    syms, _, _, _, _, T, V, _, _ = sympy_derivation()
    rng = np.random.default_rng(2)
    model = random_model(rng)
    sub = _subs_model(syms, model)
    fT = sp.lambdify([*syms["q"], *syms["dq"]], T.subs(sub))
    fV = sp.lambdify([*syms["q"]], V.subs(sub))
    q, dq, _ = random_states(rng, n=10)
    ke = model.kinetic_energy(q, dq)
    quad = 0.5 * np.einsum("ni,nij,nj->n", dq, model.mass_matrix(q), dq)
    np.testing.assert_allclose(ke, quad, rtol=1e-12)
    np.testing.assert_allclose(ke, [fT(*a, *b) for a, b in zip(q, dq, strict=True)], rtol=1e-12)
    np.testing.assert_allclose(
        model.potential_energy(q), [fV(*a) for a in q], rtol=1e-12, atol=1e-10
    )


def test_head_position_matches_sympy_and_joint_positions():
    syms, *_, head, knee = sympy_derivation()
    rng = np.random.default_rng(3)
    model = random_model(rng)
    fh = sp.lambdify([*syms["q"]], head.subs(_subs_model(syms, model)))
    q, _, _ = random_states(rng, n=5)
    for qi in q:
        np.testing.assert_allclose(model.head_pose(qi), np.array(fh(*qi), float).ravel(), 1e-12)
    pos = model.joint_positions(q)
    np.testing.assert_allclose(pos[:, 4], model.head_pose(q)[:, :2], atol=1e-14)
    np.testing.assert_allclose(
        np.linalg.norm(np.diff(pos, axis=1), axis=-1), np.broadcast_to(model.l, (5, 4)), 1e-12
    )


def test_task_jacobians_and_bias_match_sympy():
    syms, *_, head, _ = sympy_derivation()
    q, dq = syms["q"], syms["dq"]
    Jh = head.jacobian(sp.Matrix(q))
    Jdqd = sp.Matrix(
        [
            sum(sp.diff(Jh[r, :] * sp.Matrix(dq), q[k])[0] * dq[k] for k in range(4))
            for r in range(3)
        ]
    )
    rng = np.random.default_rng(12)
    model = random_model(rng)
    sub = _subs_model(syms, model)
    fJ = sp.lambdify([*q], Jh.subs(sub))
    fb = sp.lambdify([*q, *dq], Jdqd.subs(sub))
    qs, dqs, _ = random_states(rng, n=5)
    for qi, dqi in zip(qs, dqs, strict=True):
        J_ref = np.array(fJ(*qi), float)
        b_ref = np.array(fb(*qi, *dqi), float).ravel()
        np.testing.assert_allclose(model.task_jacobian(qi, "one"), J_ref, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(model.task_jacobian(qi, "two"), J_ref[1:], atol=1e-14)
        np.testing.assert_allclose(model.task_bias(qi, dqi, "one"), b_ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(model.task_bias(qi, dqi, "two"), b_ref[1:], atol=1e-12)


# --------------------------------------------------------------------------- structure
def test_mass_matrix_symmetric_positive_definite():
    rng = np.random.default_rng(4)
    model = thesis_model()
    q, _, _ = random_states(rng, n=200)
    A = model.mass_matrix(q)
    np.testing.assert_allclose(A, np.swapaxes(A, -1, -2), atol=0)
    assert np.all(np.linalg.eigvalsh(A) > 0)


def test_gravity_is_minus_gradient_of_potential():
    rng = np.random.default_rng(5)
    model = random_model(rng)
    q, _, _ = random_states(rng, n=10)
    h = 1e-6
    for qi in q:
        fd = np.array(
            [
                (model.potential_energy(qi + h * e) - model.potential_energy(qi - h * e)) / (2 * h)
                for e in np.eye(4)
            ]
        )
        np.testing.assert_allclose(model.gravity_forces(qi), -fd, rtol=1e-7, atol=1e-6)


def _fd_jacobian(f, q, h=1e-6):
    return np.stack([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(q.size)], axis=-1)


@pytest.mark.parametrize("approach", ["one", "two"])
def test_task_jacobian_and_bias_against_finite_differences(approach):
    rng = np.random.default_rng(6)
    model = random_model(rng)
    rows = [0, 1, 2] if approach == "one" else [1, 2]
    q, dq, _ = random_states(rng, n=10)
    h = 1e-5
    for qi, dqi in zip(q, dq, strict=True):
        J = model.task_jacobian(qi, approach)
        np.testing.assert_allclose(
            J, _fd_jacobian(lambda x: model.head_pose(x)[rows], qi), rtol=1e-7, atol=1e-8
        )
        Jd_fd = (
            model.task_jacobian(qi + h * dqi, approach)
            - model.task_jacobian(qi - h * dqi, approach)
        ) / (2 * h)
        np.testing.assert_allclose(
            model.task_jacobian_dot(qi, dqi, approach), Jd_fd, rtol=1e-6, atol=1e-7
        )
        # second time derivative of the pose along q(t) = q + t dq (no acceleration)
        x = [model.head_pose(qi + t * dqi)[rows] for t in (-h, 0.0, h)]
        acc_fd = (x[0] - 2 * x[1] + x[2]) / h**2
        bias = model.task_bias(qi, dqi, approach)
        np.testing.assert_allclose(bias, acc_fd, rtol=1e-4, atol=1e-3)
        np.testing.assert_allclose(bias, model.task_jacobian_dot(qi, dqi, approach) @ dqi, 1e-12)


def test_posture_jacobian():
    model = thesis_model()
    np.testing.assert_array_equal(model.posture_jacobian(), [[1.0, 0.0, 0.0, 0.0]])
    with pytest.raises(ValueError):
        model.with_fixed_foot(4.2).posture_jacobian()


def test_chair_jacobian_and_virtual_work():
    rng = np.random.default_rng(7)
    model = random_model(rng)
    q, _, _ = random_states(rng, n=10)
    for qi in q:

        def px(x):
            return model.chair_points(x)[0][0]

        def py(x):
            return model.chair_points(x)[1][1]

        Jb = model.chair_jacobian(qi)
        np.testing.assert_allclose(Jb[0], _fd_jacobian(px, qi), rtol=1e-7, atol=1e-8)
        np.testing.assert_allclose(Jb[1], _fd_jacobian(py, qi), rtol=1e-7, atol=1e-8)
        F = rng.normal(0, 300, 2)
        work = lambda x, F=F: F[0] * px(x) + F[1] * py(x)  # noqa: E731
        np.testing.assert_allclose(
            model.chair_forces(qi, *F), _fd_jacobian(work, qi), rtol=1e-6, atol=1e-5
        )
    # the points lie on link 3 at b_x, b_y from the hip
    pos = model.joint_positions(q)
    p_x, p_y = model.chair_points(q)
    np.testing.assert_allclose(np.linalg.norm(pos[:, 3] - p_x, axis=-1), model.b_x_m, 1e-12)
    np.testing.assert_allclose(np.linalg.norm(pos[:, 3] - p_y, axis=-1), model.b_y_m, 1e-12)


def test_com_kinematics_against_finite_differences():
    rng = np.random.default_rng(8)
    model = random_model(rng)
    q, dq, ddq = random_states(rng, n=5)
    h = 1e-5
    for qi, dqi, ddqi in zip(q, dq, ddq, strict=True):

        def traj(t, qi=qi, dqi=dqi, ddqi=ddqi):
            return qi + t * dqi + 0.5 * t**2 * ddqi

        c = [model.com(traj(t)) for t in (-h, 0.0, h)]
        np.testing.assert_allclose(model.com_velocity(qi, dqi), (c[2] - c[0]) / (2 * h), 1e-7, 1e-8)
        acc_fd = (c[0] - 2 * c[1] + c[2]) / h**2
        np.testing.assert_allclose(model.com_acceleration(qi, dqi, ddqi), acc_fd, 1e-4, 1e-3)
        seg = [model.segment_com(traj(t)) for t in (-h, h)]
        np.testing.assert_allclose(
            model.segment_com_velocity(qi, dqi), (seg[1] - seg[0]) / (2 * h), 1e-7, 1e-8
        )


def test_inverse_forward_dynamics_round_trip_vectorised():
    rng = np.random.default_rng(9)
    model = thesis_model()
    q, dq, ddq = random_states(rng, n=50)
    fx, fy = rng.normal(0, 100, 50), rng.uniform(0, 400, 50)
    G = model.inverse_dynamics(q, dq, ddq, fx, fy)
    assert G.shape == (50, 4)
    np.testing.assert_allclose(model.forward_dynamics(q, dq, G, fx, fy), ddq, rtol=1e-9, atol=1e-9)
    # one state gives the same row as the stack
    np.testing.assert_allclose(model.inverse_dynamics(q[3], dq[3], ddq[3], fx[3], fy[3]), G[3])


def test_static_standing_gravity_compensation_and_joint_torques():
    """Zero motion: Gamma = -g; joint torques are the moments of the weight above each joint."""
    model = thesis_model()
    q = np.array([4.0, 3.0, 3.3, 3.1])
    G = model.inverse_dynamics(q, np.zeros(4), np.zeros(4))
    np.testing.assert_allclose(G, -model.gravity_forces(q))
    tau = model.joint_torques(G)  # hip, knee, ankle, toe
    pos, com = model.joint_positions(q), model.segment_com(q)
    for k, joint in enumerate([3, 2, 1, 0]):  # hip, knee, ankle, toe
        above = slice(joint, 4)
        # static balance of the links above the joint: tau = sum m g (x_com - x_joint)
        moment = np.sum(model.m[above] * model.g_m_s2 * (com[above, 0] - pos[joint, 0]))
        np.testing.assert_allclose(tau[k], moment, rtol=1e-12)
    np.testing.assert_allclose(model.joint_torques_per_side(G), tau / 2)
    ext = model.joint_torques_extension_positive(G, per_side=False)
    np.testing.assert_allclose(ext, tau * [1, -1, 1, 1])
    dorsi = model.joint_torques_extension_positive(G, ankle="dorsiflexion")
    np.testing.assert_allclose(dorsi, tau / 2 * [1, -1, -1, 1])
    # standing, leaning forward over the feet: plantarflexor moment at the ankle
    stand = np.array([4.3, np.pi - 0.05, np.pi, np.pi])
    t_stand = model.joint_torques_extension_positive(
        model.inverse_dynamics(stand, np.zeros(4), np.zeros(4))
    )
    assert t_stand[2] > 0
    # seated with the trunk leaning forward and no chair force: hip extensor moment
    sit = np.array([4.3, np.pi, 1.5 * np.pi, np.pi - 0.3])
    t_sit = model.joint_torques_extension_positive(
        model.inverse_dynamics(sit, np.zeros(4), np.zeros(4))
    )
    assert t_sit[0] > 0 and t_sit[1] > 0  # hip and knee extensor moments


def test_linear_momentum_equals_mass_times_com_velocity():
    rng = np.random.default_rng(10)
    model = random_model(rng)
    q, dq, ddq = random_states(rng, n=5)
    M = model.total_mass_kg
    # linear momentum from segment kinematics vs M v_com
    v = model.segment_com_velocity(q, dq)
    np.testing.assert_allclose(
        np.einsum("k,nkd->nd", model.m, v), M * model.com_velocity(q, dq), rtol=1e-12
    )


# --------------------------------------------------------------------------- energy
def _energy_drift(model: FourLinkModel, q0, dq0, t_end=2.0):
    n = model.n_dof

    def rhs(t, y):
        return np.concatenate([y[n:], model.forward_dynamics(y[:n], y[n:], np.zeros(n))])

    sol = solve_ivp(
        rhs,
        (0, t_end),
        np.concatenate([q0, dq0]),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=False,
        t_eval=np.linspace(0, t_end, 201),
    )
    assert sol.success, sol.message
    q, dq = sol.y[:n].T, sol.y[n:].T
    E = model.total_energy(q, dq)
    ke = model.kinetic_energy(q, dq)
    return np.max(np.abs(E - E[0])) / max(abs(E[0]), ke.max()), ke.max()


def test_energy_conservation_unforced_four_link():
    model = thesis_model()
    drift, ke_max = _energy_drift(
        model, np.array([4.2, 3.0, 3.6, 2.9]), np.array([0.5, -1.0, 1.5, 2.0]), t_end=2.0
    )
    assert ke_max > 10.0  # the motion is not trivial
    assert drift < 1e-8


def test_energy_conservation_unforced_fixed_foot():
    model = thesis_model().with_fixed_foot(4.2)
    drift, ke_max = _energy_drift(model, np.array([3.0, 3.6, 2.9]), np.array([-1, 1.5, 2.0]), 1.0)
    assert ke_max > 5.0
    assert drift < 1e-8


# --------------------------------------------------------------------------- fixed foot
def test_fixed_foot_variant_is_the_full_model_with_phi1_held():
    rng = np.random.default_rng(11)
    full = random_model(rng)
    phi1 = 4.1
    red = full.with_fixed_foot(phi1)
    assert red.n_dof == 3
    q3, dq3, ddq3 = random_states(rng, n=10, dof=3)
    q4 = np.column_stack([np.full(10, phi1), q3])
    dq4 = np.column_stack([np.zeros(10), dq3])
    ddq4 = np.column_stack([np.zeros(10), ddq3])
    fx, fy = rng.normal(0, 100, 10), rng.uniform(0, 400, 10)
    np.testing.assert_allclose(red.mass_matrix(q3), full.mass_matrix(q4)[:, 1:, 1:])
    G4 = full.inverse_dynamics(q4, dq4, ddq4, fx, fy)
    G3 = red.inverse_dynamics(q3, dq3, ddq3, fx, fy)
    np.testing.assert_allclose(G3, G4[:, 1:], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(red.forward_dynamics(q3, dq3, G3, fx, fy), ddq3, 1e-9, 1e-9)
    np.testing.assert_allclose(red.joint_positions(q3), full.joint_positions(q4))
    np.testing.assert_allclose(red.head_pose(q3), full.head_pose(q4))
    J3 = red.task_jacobian(q3, "one")
    assert J3.shape == (10, 3, 3)
    np.testing.assert_allclose(J3, full.task_jacobian(q4, "one")[:, :, 1:])
    np.testing.assert_allclose(red.task_bias(q3, dq3, "two"), full.task_bias(q4, dq4, "two"))
    np.testing.assert_allclose(red.chair_forces(q3, fx, fy), full.chair_forces(q4, fx, fy)[:, 1:])
    # hip, knee, ankle torques agree with the full model (toe torque is a reaction here)
    np.testing.assert_allclose(red.joint_torques(G3), full.joint_torques(G4)[:, :3], atol=1e-9)
    assert red.without_fixed_foot().n_dof == 4


def test_shape_errors():
    model = thesis_model()
    with pytest.raises(ValueError):
        model.mass_matrix(np.zeros(3))
    with pytest.raises(ValueError):
        model.with_fixed_foot(4.0).mass_matrix(np.zeros(4))
    with pytest.raises(ValueError):
        model.task_jacobian(np.zeros(4), "three")
    with pytest.raises(ValueError):
        thesis_model(fixed_foot=True)


# --------------------------------------------------------------------------- JSON
def test_json_round_trip(tmp_path):
    geom = ContactGeometry(seat_height_m=0.45, L_m=0.14, R_m=0.11, x_ref_m=-0.2)
    model = thesis_model(contact_geometry=geom)
    path = tmp_path / "model" / "s01.json"
    data = {"subject": "s01", **model.to_json_dict(), "ankle_height_m": 0.067}
    write_json(path, data)
    back = read_model(path)
    for name in ("m", "l", "s", "J"):
        np.testing.assert_array_equal(getattr(back, name), getattr(model, name))
    assert (back.b_x_m, back.b_y_m, back.g_m_s2) == (model.b_x_m, model.b_y_m, model.g_m_s2)
    assert back.contact_geometry == geom
    assert back.segments.names == ("foot", "shank", "thigh", "hat")
    np.testing.assert_array_equal(back.params, model.params)


def test_json_segments_in_any_order(tmp_path):
    model = thesis_model()
    data = model.to_json_dict()
    data["segments"] = data["segments"][::-1]
    path = tmp_path / "m.json"
    write_json(path, data)
    np.testing.assert_array_equal(read_model(path).m, model.m)


def test_json_bad_file_is_input_error(tmp_path):
    path = tmp_path / "bad.json"
    write_json(path, {"segments": [{"name": "foot"}], "b_x_m": 0.3, "b_y_m": 0.04})
    with pytest.raises(InputError, match="bad.json"):
        read_model(path)
    with pytest.raises(InputError, match="not found"):
        read_model(tmp_path / "missing.json")
