"""Numba-jitted single-state kernels of the four-link model, for ODE right-hand sides.

The same closed forms as :mod:`sts_pipeline.model.fourlink` (thesis appendix C,
eq. 3.2, 5.2), written with explicit loops over one state. ``params`` is the
float64 vector ``FourLinkModel.params`` (layout ``fourlink.PARAM_LAYOUT``):
``[m1..m4, l1..l4, s1..s4, J1..J4, b_x, b_y, g, fixed_foot, phi1_fixed, p1..p4]``
(p_i: the centre of mass's offset perpendicular to link i, fourlink's module docstring).
With ``fixed_foot = 1`` the state is (phi2, phi3, phi4) and every output
drops the phi1 row/column, exactly like the fixed-foot ``FourLinkModel``.

tests/model/test_kernels.py checks every kernel against the numpy path.
"""

from __future__ import annotations

import numpy as np

from sts_pipeline.cache_load import cached_njit


@cached_njit  # njit(cache=True), loaded lean (sts_pipeline/cache_load.py)
def _expand(params, q, dq):
    fixed = params[19] != 0.0
    qf = np.empty(4)
    dqf = np.empty(4)
    if fixed:
        qf[0] = params[20]
        dqf[0] = 0.0
        for i in range(3):
            qf[i + 1] = q[i]
            dqf[i + 1] = dq[i]
    else:
        for i in range(4):
            qf[i] = q[i]
            dqf[i] = dq[i]
    return qf, dqf, 1 if fixed else 0


@cached_njit
def _coefficients(params):
    m = params[0:4]
    l = params[4:8]
    s = params[8:12]
    J = params[12:16]
    p = params[21:25]
    above = np.zeros(4)
    for i in range(3, -1, -1):
        if i < 3:
            above[i] = above[i + 1] + m[i + 1]
    C = np.empty((4, 4))
    D = np.zeros((4, 4))
    G = np.empty(4)
    H = np.empty(4)
    for i in range(4):
        C[i, i] = m[i] * (s[i] * s[i] + p[i] * p[i]) + J[i] + l[i] * l[i] * above[i]
        G[i] = m[i] * s[i] + l[i] * above[i]
        H[i] = m[i] * p[i]
        for j in range(i + 1, 4):
            C[i, j] = l[i] * (m[j] * s[j] + l[j] * above[j])
            C[j, i] = C[i, j]
            D[i, j] = l[i] * m[j] * p[j]
            D[j, i] = -D[i, j]
    return C, D, G, H


@cached_njit
def dynamics_terms(params, q, dq):
    """All state-dependent terms at one state (thesis eq. 2.14, 3.2, 5.2).

    Parameters
    ----------
    params : ``FourLinkModel.params``, shape (25,)
    q, dq : link angles [rad] and rates [rad/s], shape (n,), n = 4 (or 3 with the foot fixed)

    Returns
    -------
    A : inertia matrix (n, n) [kg m^2]
    b : Coriolis/centrifugal vector (n,) [N m]
    g : gravity vector, sign of eq. 2.14, (n,) [N m]
    Jb : chair Jacobian of eq. 3.2 (2, n); Q = Jb.T @ [F_bx, F_by]
    Jt : task Jacobian of approach one (3, n) (rows x, y, phi4; eq. 5.2);
        approach two (eq. 5.3) is ``Jt[1:]``
    Jdqd : J-dot q-dot of approach one (3,); approach two is ``Jdqd[1:]``
    """
    qf, dqf, o = _expand(params, q, dq)
    C, D, G, H = _coefficients(params)
    l = params[4:8]
    bx = params[16]
    by = params[17]
    grav = params[18]
    n = 4 - o
    sn = np.sin(qf)
    cs = np.cos(qf)
    A = np.empty((n, n))
    b = np.zeros(n)
    g = np.empty(n)
    Jb = np.zeros((2, n))
    Jt = np.zeros((3, n))
    Jdqd = np.zeros(3)
    for i in range(o, 4):
        ii = i - o
        for j in range(o, 4):
            # cos(phi_i - phi_j), sin(phi_i - phi_j) from the single sines/cosines
            cij = cs[i] * cs[j] + sn[i] * sn[j]
            sij = sn[i] * cs[j] - cs[i] * sn[j]
            A[ii, j - o] = C[i, j] * cij - D[i, j] * sij
            b[ii] += (C[i, j] * sij + D[i, j] * cij) * dqf[j] * dqf[j]
        g[ii] = -grav * (G[i] * sn[i] - H[i] * cs[i])
        Jt[0, ii] = l[i] * cs[i]
        Jt[1, ii] = l[i] * sn[i]
    Jt[2, n - 1] = 1.0
    for i in range(4):
        w2 = l[i] * dqf[i] * dqf[i]
        Jdqd[0] -= w2 * sn[i]
        Jdqd[1] += w2 * cs[i]
    for i in range(o, 3):
        lx = l[i] - bx if i == 2 else l[i]
        ly = l[i] - by if i == 2 else l[i]
        Jb[0, i - o] = lx * cs[i]
        Jb[1, i - o] = ly * sn[i]
    return A, b, g, Jb, Jt, Jdqd


@cached_njit
def forward_dynamics(params, q, dq, Gamma, F_bx, F_by):
    """q'' = A^-1 (Gamma - b + g + J_b^T F_b) at one state (eq. 2.15), shape (n,)."""
    A, b, g, Jb, _, _ = dynamics_terms(params, q, dq)
    rhs = Gamma - b + g + Jb[0] * F_bx + Jb[1] * F_by
    return np.linalg.solve(A, rhs)


@cached_njit
def inverse_dynamics(params, q, dq, ddq, F_bx, F_by):
    """Gamma = A q'' + b - g - J_b^T F_b at one state (eq. 2.14), shape (n,)."""
    A, b, g, Jb, _, _ = dynamics_terms(params, q, dq)
    return A @ ddq + b - g - Jb[0] * F_bx - Jb[1] * F_by


@cached_njit
def chair_points(params, q):
    """(x(P_x), y(P_y)) of the chair-force points at one state [m] (eq. 3.2)."""
    qf, _, _ = _expand(params, q, q)
    l = params[4:8]
    x = l[0] * np.sin(qf[0]) + l[1] * np.sin(qf[1]) + (l[2] - params[16]) * np.sin(qf[2])
    y = -(l[0] * np.cos(qf[0]) + l[1] * np.cos(qf[1]) + (l[2] - params[17]) * np.cos(qf[2]))
    return x, y


@cached_njit
def head_pose(params, q):
    """(x_head, y_head, phi4) at one state, shape (3,)."""
    qf, _, _ = _expand(params, q, q)
    l = params[4:8]
    out = np.zeros(3)
    for i in range(4):
        out[0] += l[i] * np.sin(qf[i])
        out[1] -= l[i] * np.cos(qf[i])
    out[2] = qf[3]
    return out
