"""The numba fast path: its Dormand-Prince tableau is scipy's RK45 tableau, double for
double, and its Gamma on the output grid is the numpy controller's.

``control.fast`` writes the tableau out instead of reading it from scipy.integrate (whose
import brings scipy.optimize, issue 30); the fast path's steps match scipy's RK45 only if
every coefficient is the same double (tests/control/test_simulate.py compares the paths).
Gamma on the grid comes from the integration kernel's controller (Cholesky solves, J^#),
not from ``osc.AnalyticController`` (A^-1, N N^T) called per sample: the two agree to
rounding, checked here at the same states.
"""

from __future__ import annotations

import numpy as np
import pytest
from control_factory import demo_trial
from scipy.integrate import RK45

from sts_pipeline.control import fast
from sts_pipeline.control.fast import tableau
from sts_pipeline.control.osc import AnalyticController
from sts_pipeline.control.settings import IntegratorSettings, OscSettings
from sts_pipeline.control.simulate import trial_reference

DEMO = demo_trial(t_end_s=3.0)


def test_tableau_is_scipys() -> None:
    A, B, C, E, P = tableau()
    assert A.shape == (6, 6) and not A[:, 5].any()
    for got, ref in ((A[:, :5], RK45.A), (B, RK45.B), (C, RK45.C), (E, RK45.E), (P, RK45.P)):
        assert got.dtype == np.float64
        np.testing.assert_array_equal(got, np.asarray(ref, dtype=float))


def test_tableau_is_a_consistent_fifth_order_pair() -> None:
    A, B, C, E, P = tableau()
    np.testing.assert_allclose(A.sum(axis=1), C, atol=1e-15)  # row sums = nodes
    assert abs(B.sum() - 1.0) < 1e-15
    for q in range(1, 6):  # order conditions sum b_i c_i^(q-1) = 1/q up to order 5
        assert abs(B @ C ** (q - 1) - 1.0 / q) < 1e-14
    assert abs(E.sum()) < 1e-15  # B* - B: both weight sets sum to one
    # the interpolant at the step's end is the fifth-order solution: row sums = B, 0
    np.testing.assert_allclose(P.sum(axis=1), [*B, 0.0], atol=1e-14)


@pytest.mark.parametrize(
    ("approach", "posture", "osc_kw"),
    [
        ("one", "inertia", {}),
        ("two", "general", {"general_inverse": (1.0, -0.1, 0.1, 0.0)}),
        ("one", "none", {}),  # eq. 4.28: the inertia-weighted task inverse
        ("one", "moore_penrose", {"task_inverse": "weighted", "task_weights": (1, 2, 3, 4)}),
        ("two", "none", {"task_inverse": "weighted", "task_weights": (1, 2, 3, 4)}),
        ("triple", "none", {}),
    ],
)
@pytest.mark.parametrize("chair", [True, False])
def test_grid_gamma_is_the_numpy_controllers(approach, posture, osc_kw, chair) -> None:
    d = DEMO
    osc = OscSettings.thesis_defaults(
        approach=approach, posture=posture, phi1_des_rad=float(d.q[-1, 0]), **osc_kw
    )
    ref = trial_reference(model=d.model, time_s=d.time_s, q=d.q, dq=d.dq, ddq=d.ddq, osc=osc)
    triple = approach == "triple"
    model = d.model.with_fixed_foot(float(d.q[0, 0])) if triple else d.model
    cols = slice(1, 4) if triple else slice(0, 4)
    contact = d.contact if chair else None
    traj = fast.integrate_fast(
        model=model, reference=ref, osc=osc, contact=contact, q0=d.q[0, cols].copy(),
        dq0=d.dq[0, cols].copy(), t_end_s=2.5, settings=IntegratorSettings(),
    )  # fmt: skip
    ctl = AnalyticController(model=model, reference=ref, settings=osc, contact=contact)
    numpy_gamma = np.array([ctl.torques(*s) for s in zip(traj.t, traj.q, traj.dq, strict=True)])
    assert traj.gamma.shape == numpy_gamma.shape == (len(traj.t), model.n_dof)
    scale = np.abs(numpy_gamma).max()
    assert scale > 10.0  # N m: a rise, not a trivial load
    err = np.abs(traj.gamma - numpy_gamma).max() / scale
    assert err < 1e-10, err
    # the chair's share is in it: without Q the difference is the chair force's torques
    if chair:
        bare = fast.integrate_fast(
            model=model, reference=ref, osc=osc, contact=None, q0=d.q[0, cols].copy(),
            dq0=d.dq[0, cols].copy(), t_end_s=2.5, settings=IntegratorSettings(),
        )  # fmt: skip
        assert np.abs(bare.gamma - traj.gamma).max() > 1.0
