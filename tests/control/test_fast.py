"""The numba fast path's Dormand-Prince tableau is scipy's RK45 tableau, double for double.

``control.fast`` writes the tableau out instead of reading it from scipy.integrate (whose
import brings scipy.optimize, issue 30); the fast path's steps match scipy's RK45 only if
every coefficient is the same double (tests/control/test_simulate.py compares the paths).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import RK45

from sts_pipeline.control.fast import tableau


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
