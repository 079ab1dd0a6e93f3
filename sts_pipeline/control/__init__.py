"""Operational-space control of the four-link model (thesis chapter 4-5).

Modules: ``osc`` (analytic controller, eq. 4.19-4.34), ``reference`` (desired task
trajectory from measured angles), ``integrate`` (scipy RK45 closed loop, zero-order
hold), ``fast`` (numba Dormand-Prince fast path), ``qp`` (cvxpy/Clarabel QP controller).
The stage ``sts simulate`` (``sts_pipeline.simulate``) ties them together.
"""
