"""Operational-space control of the four-link model (thesis chapter 4-5).

Modules: ``osc`` (analytic controller, eq. 4.19-4.34), ``reference`` (desired task
trajectory from measured angles), ``integrate`` (scipy RK45 closed loop, zero-order
hold), ``fast`` (numba Dormand-Prince fast path), ``qp`` (cvxpy/Clarabel QP controller).
``registry`` (every approach, posture, controller and QP variant: names, labels, families,
settings). ``simulate`` (one trial: settings, run, metrics, result table) ties them
together; ``trial`` (one trial in its window: failures recorded, verdicts, the JSON summary)
is the core of ``sts simulate``, whose edge is ``sts_pipeline.stages.simulate``.
"""

#: the public modules; ``fast``, ``qp_clarabel``, ``qp_data`` and ``qp_kernels`` are the fast
#: paths' and the QP backends' internals
__all__ = ["integrate", "osc", "qp", "qp_whatif", "reference", "registry", "simulate", "trial"]
