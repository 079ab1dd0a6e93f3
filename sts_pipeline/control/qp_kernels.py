"""Numba kernels of the QP controller's control step (the numbers of ``qp.StepData``).

One call per control step assembles what ``QpController.step_data`` documents (the model
core's ``dynamics_terms`` and ``head_pose``, the task reference's power-basis table, the task
law eq. 4.19, the posture law eq. 4.30 and pseudo-inverse eq. 4.31-4.33, the joint-angle
look-ahead, the feet's vertical force of the balance constraint); ``inequality_rows`` and
``closed_form`` are the fast backend's ``G ddq <= h`` and its closed-form KKT step. The
Python around a 1 kHz step (a dozen small numpy calls of ~1-5 us each) was most of the
step's cost; the numbers are the same to rounding (tests/control/test_qp_backends.py).
"""

from __future__ import annotations

import numpy as np

from sts_pipeline.cache_load import cached_njit
from sts_pipeline.control import registry
from sts_pipeline.model.kernels import dynamics_terms, head_pose

# posture codes: 0 = none (or the fixed foot): min ||L^T ddq||, W = L L^T the task weight
POSTURE_CODE = {p.name: p.code for p in registry.POSTURES}


@cached_njit  # njit(cache=True), loaded lean (sts_pipeline/cache_load.py)
def _reference(breaks, table, t):
    """x_des, dx_des, ddx_des at t from the power-basis table (``TaskReference.task``)."""
    k = breaks.shape[0]
    i = np.searchsorted(breaks, t, side="right") - 1
    i = min(max(i, 0), k - 2)
    s = t - breaks[i]
    s2 = s * s
    powers = np.array((s2 * s2 * s, s2 * s2, s2 * s, s2, s, 1.0))
    return powers @ table[i]


@cached_njit
def step_numbers(params, q, dq, F_bx, F_by, t, breaks, table, r0, K, Xi, posture, kp, xip,
                 phi1_des, gen, task_w, fixed_phi1, D_lo, alim_lo, D_hi, alim_hi, horizon,
                 G_com, weight, cop_min_load, ddq_prev, use_cop):  # fmt: skip
    """The numbers of one control step (``qp.StepData``), see ``QpController.step_data``.

    Returns (A, bias, J, r, Wsec, c, lo, hi, Fy_row, Fy0, cop_on, regular): ``regular`` is
    False for a numerically singular task Jacobian (s_min(J) <= 1e-8 s_max(J)).
    """
    n = q.shape[0]
    m = K.shape[0]
    A, b, g, Jb, Jt3, Jd3 = dynamics_terms(params, q, dq)
    bias = b - g - (Jb[0] * F_bx + Jb[1] * F_by)
    J = np.ascontiguousarray(Jt3[r0 : r0 + m])
    x = head_pose(params, q)[r0 : r0 + m]
    ref = _reference(breaks, table, t)
    # s_min(J) <= 1e-8 s_max(J), from the eigenvalues of J J^T
    e = np.linalg.eigvalsh(J @ J.T)
    regular = bool(e[0] > 1e-16 * e[-1])
    # task law eq. 4.19: r = ddx_des + Xi (dx_des - J dq) + K (x_des - x) - dJ dq
    r = ref[2 * m : 3 * m] + Xi * (ref[m : 2 * m] - J @ dq) + K * (ref[:m] - x) - Jd3[r0 : r0 + m]
    c = np.zeros(n)
    if posture == 0:
        if task_w.shape[0] == 0:
            W = A.copy()
        else:
            W = np.diag(task_w[:n].copy())
        Wsec = np.ascontiguousarray(np.linalg.cholesky(W).T)
    else:
        Wsec = np.eye(n)
        ddxp = -xip * dq[0] + kp * (phi1_des - q[0])  # eq. 4.30
        if posture == 1:  # eq. 4.31: the first column of A^-1 over its top entry
            u = np.linalg.inv(A)[:, 0]
            c = u / u[0] * ddxp
        elif posture == 2:  # eq. 4.32, W = I: e1
            c[0] = ddxp
        else:  # eq. 4.33, the tuned vector
            c = gen[:n] * ddxp
    # joint angles one horizon ahead, D (q + h dq): bounds on Dh ddq
    ahead = np.empty(4)
    if n == 3:
        ahead[0] = fixed_phi1
        ahead[1:] = q + horizon * dq
    else:
        ahead[:] = q + horizon * dq
    lo = alim_lo - D_lo @ ahead
    hi = alim_hi - D_hi @ ahead
    # balance: Fy = Fy_row ddq + Fy0 (M a_com,y = sum G_k (sin phi ddphi + cos phi dphi^2))
    Fy_row = np.zeros(n)
    Fy0 = 0.0
    cop_on = False
    if use_cop:
        Fy_row = G_com * np.sin(q)
        Fy0 = np.sum(G_com * np.cos(q) * dq * dq) + weight - F_by
        load = np.sum(Fy_row * ddq_prev) + Fy0
        cop_on = cop_min_load == 0.0 or load >= cop_min_load * weight
    return A, bias, J, r, Wsec, c, lo, hi, Fy_row, Fy0, cop_on, regular


@cached_njit
def inequality_rows(A, bias, T_b, limits, Dh_hi, hi, Dh_lo, lo, use_cop, cop_on, cop_lo, cop_hi,
                    Fy_row, Fy0):  # fmt: skip
    """G, h of ``G ddq <= h``: torque bounds +-T_b (A ddq + bias) <= limit, angle bounds
    Dh_hi ddq <= hi and -Dh_lo ddq <= -lo, COP rows Mz - hi Fy <= 0 and lo Fy - Mz <= 0
    (Mz = 1^T (A ddq + bias)); the COP rows read 0 <= 1 on a step without them."""
    n = A.shape[0]
    kt, kh, kl = limits.shape[0], hi.shape[0], lo.shape[0]
    k = 2 * kt + kh + kl + (2 if use_cop else 0)
    G = np.zeros((k, n))
    h = np.zeros(k)
    if kt:
        TA = T_b @ A
        Tb = T_b @ bias
        G[:kt] = TA
        G[kt : 2 * kt] = -TA
        h[:kt] = limits - Tb
        h[kt : 2 * kt] = limits + Tb
    i = 2 * kt
    G[i : i + kh] = Dh_hi
    h[i : i + kh] = hi
    i += kh
    G[i : i + kl] = -Dh_lo
    h[i : i + kl] = -lo
    i += kl
    if use_cop:
        if cop_on:
            mz_row = A.sum(axis=0)  # Mz = sum Gamma, A symmetric
            mz0 = bias.sum()
            G[i] = mz_row - cop_hi * Fy_row
            G[i + 1] = cop_lo * Fy_row - mz_row
            h[i] = cop_hi * Fy0 - mz0
            h[i + 1] = mz0 - cop_lo * Fy0
        else:
            h[i] = 1.0
            h[i + 1] = 1.0
    return G, h


@cached_njit
def closed_form(Wsec, c, J, rhs, G, h):
    """The equality-constrained level-2 optimum and whether it satisfies ``G ddq <= h``.

    ``[[H, J^T], [J, 0]] [ddq; -lambda] = [-f; rhs]`` with ``H = Wsec^T Wsec``,
    ``f = -Wsec^T c`` (one LAPACK solve).
    """
    n, m = Wsec.shape[1], J.shape[0]
    K = np.zeros((n + m, n + m))
    b = np.zeros(n + m)
    K[:n, :n] = Wsec.T @ Wsec
    K[:n, n:] = J.T
    K[n:, :n] = J
    b[:n] = Wsec.T @ c
    b[n:] = rhs
    ddq = np.linalg.solve(K, b)[:n].copy()
    feasible = True
    for i in range(G.shape[0]):
        if not G[i] @ ddq <= h[i]:
            feasible = False
            break
    return ddq, feasible
