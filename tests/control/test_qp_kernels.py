"""The QP step's numba kernels against the same numbers written with the model and osc APIs."""

from __future__ import annotations

import numpy as np
import pytest
from control_factory import demo_trial

from sts_pipeline.control.osc import (
    SingularConfigurationError,
    posture_acceleration,
    posture_pseudo_inverse,
    task_acceleration,
)
from sts_pipeline.control.qp import QpController, joint_angle_map
from sts_pipeline.control.qp_kernels import closed_form
from sts_pipeline.control.settings import OscSettings, QpSettings
from sts_pipeline.control.simulate import trial_reference

DEMO = demo_trial(t_end_s=2.5)
INF = np.inf
ANGLES = ((4.0, 4.5), (-INF, INF), (0.0, INF), (-1.0, 0.3))
COP = (-0.25, 0.05)


def _reference_numbers(qpc: QpController, t, q, dq):
    """StepData's numbers from FourLinkModel methods and the osc laws (no kernels)."""
    model, s = qpc.model, qpc.settings
    n = model.n_dof
    rows = list(s.task_rows)
    A = model.mass_matrix(q)
    F_bx, F_by = DEMO.contact.forces(model, q, dq)
    bias = model.bias_forces(q, dq) - model.gravity_forces(q) - model.chair_forces(q, F_bx, F_by)
    full = model.without_fixed_foot()
    Jt = model.task_jacobian(q, "one")[rows]
    x = model.head_pose(q)[rows]
    x_des, dx_des, ddx_des = qpc.reference.task(np.array([t]))
    r = task_acceleration(x_des[0], dx_des[0], ddx_des[0], x, Jt @ dq, s.k_task_vector,
                          s.xi_task_vector) - model.task_bias(q, dq, "one")[rows]  # fmt: skip
    if s.posture == "none" or model.fixed_foot:
        W = A if s.task_inverse == "inertia" else np.diag(np.asarray(s.task_weights)[:n])
        Wsec, c = np.linalg.cholesky(W).T, np.zeros(n)
    else:
        Wsec = np.eye(n)
        c = posture_pseudo_inverse(A, s) * posture_acceleration(q[0], dq[0], s)
    D = joint_angle_map(model)
    ahead = model.full_q(q) + qpc.qp.angle_horizon_s * model.full_dq(dq)
    lim = np.asarray(ANGLES)
    lo_rows = [k for k in range(4) if np.isfinite(lim[k, 0]) and not (model.fixed_foot and k == 0)]
    hi_rows = [k for k in range(4) if np.isfinite(lim[k, 1]) and not (model.fixed_foot and k == 0)]
    lo = lim[lo_rows, 0] - D[lo_rows] @ ahead
    hi = lim[hi_rows, 1] - D[hi_rows] @ ahead
    out = {"A": A, "bias": bias, "J": Jt, "r": r, "Wsec": Wsec, "c": c, "lo": lo, "hi": hi}
    if not model.fixed_foot:  # Fy = M (a_com,y + g) - F_by, linear in ddq
        ddq0, e = np.zeros(n), np.eye(n)
        fy = lambda ddq: full.whole_body_external_force(q, dq, ddq)[1] - F_by  # noqa: E731
        out["Fy0"] = fy(ddq0)
        out["Fy_row"] = np.array([fy(e[i]) - out["Fy0"] for i in range(n)])
    return out


CASES = [
    ("one", "inertia", "inertia"),
    ("one", "moore_penrose", "inertia"),
    ("one", "general", "inertia"),
    ("one", "none", "inertia"),
    ("one", "none", "weighted"),
    ("two", "inertia", "inertia"),
    ("triple", "none", "inertia"),
]


@pytest.mark.parametrize(("approach", "posture", "task_inverse"), CASES)
def test_step_kernel_equals_the_model_and_osc_formulas(approach, posture, task_inverse):
    osc = OscSettings.thesis_defaults(
        approach=approach, posture=posture, phi1_des_rad=float(DEMO.q[-1, 0]),
        task_inverse=task_inverse,
        task_weights=(2.0, 0.5, 3.0, 1.5) if task_inverse == "weighted" else None,
    )  # fmt: skip
    ref = trial_reference(
        model=DEMO.model, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq, ddq=DEMO.ddq, osc=osc
    )
    triple = approach == "triple"
    model = DEMO.model.with_fixed_foot(float(DEMO.q[0, 0])) if triple else DEMO.model
    qp = QpSettings(angle_limits_rad=ANGLES, cop_limits_m=None if triple else COP)
    qpc = QpController(model=model, reference=ref, settings=osc, contact=DEMO.contact, qp=qp)
    rng = np.random.default_rng(11)
    cols = slice(1, 4) if triple else slice(0, 4)
    for _ in range(8):
        k = rng.integers(0, len(DEMO.time_s))
        t = float(DEMO.time_s[k]) + rng.uniform(-0.004, 0.004)
        q = DEMO.q[k, cols] + rng.normal(0, 0.03, model.n_dof)
        dq = DEMO.dq[k, cols] + rng.normal(0, 0.3, model.n_dof)
        d = qpc.step_data(t, q, dq)
        want = _reference_numbers(qpc, t, q, dq)
        for name, value in want.items():
            np.testing.assert_allclose(getattr(d, name), value, rtol=1e-10, atol=1e-9,
                                       err_msg=name)  # fmt: skip
        # one row per finite side (the fixed foot has no toe row)
        assert d.lo.shape == (2 if triple else 3,) and d.hi.shape == (1 if triple else 2,)


def test_step_kernel_raises_for_a_singular_or_non_finite_state():
    osc = OscSettings.thesis_defaults(approach="one", posture="inertia", phi1_des_rad=3.0)
    ref = trial_reference(
        model=DEMO.model, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq, ddq=DEMO.ddq, osc=osc
    )
    qpc = QpController(model=DEMO.model, reference=ref, settings=osc, contact=None,
                       qp=QpSettings())  # fmt: skip
    with pytest.raises(SingularConfigurationError):
        qpc.step_data(0.1, np.array([np.nan, 3.0, 3.0, 3.0]), np.zeros(4))


def test_closed_form_is_the_kkt_optimum_and_checks_every_row():
    rng = np.random.default_rng(2)
    Wsec, c = rng.normal(size=(4, 4)) + 3 * np.eye(4), rng.normal(size=4)
    J, rhs = rng.normal(size=(3, 4)), rng.normal(size=3)
    ddq, ok = closed_form(Wsec, c, J, rhs, np.zeros((0, 4)), np.zeros(0))
    # min ||Wsec x - c||^2 s.t. J x = rhs: x = x_p + N z with N the null space of J
    x_p = np.linalg.lstsq(J, rhs, rcond=None)[0]
    N = np.linalg.svd(J)[2][3:].T
    z = np.linalg.lstsq(Wsec @ N, c - Wsec @ x_p, rcond=None)[0]
    np.testing.assert_allclose(ddq, x_p + N @ z, atol=1e-10)
    assert ok
    G = np.vstack([np.eye(4), -np.eye(4)])
    _, ok = closed_form(Wsec, c, J, rhs, G, np.concatenate([ddq + 1, -ddq + 1]))
    assert ok
    h = np.concatenate([ddq + 1, -ddq + 1])
    h[6] = -ddq[2] - 1e-9  # the last row but one is violated
    assert not closed_form(Wsec, c, J, rhs, G, h)[1]
