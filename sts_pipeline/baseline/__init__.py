"""The Bezier dynamic-optimisation baseline (thesis chapter 6; Norman-Gerum's method).

A pure core, data in and data out (``sts baseline`` is its edge,
``sts_pipeline.stages.baseline``)::

    bezier   composite Bezier curves in (time, value) control points (eq. 6.1, 6.6-6.7)
    problem  the controls, their free coordinates and constraints, the initial curves
    cost     controls -> link states (two-link leg IK, ``model.leg``) -> eq. 6.3 + 6.8
    solver   rounds of SLSQP / trust-constr with degree elevation (eq. 6.4-6.7)
    run      one trial: run_baseline, metrics, the result table and summary JSON

See docs/baseline.md.
"""

from sts_pipeline.baseline.problem import BaselineSettings, TrialReference
from sts_pipeline.baseline.run import BaselineResult, run_baseline, trial_reference

__all__ = [
    "BaselineResult",
    "BaselineSettings",
    "TrialReference",
    "trial_reference",
    "run_baseline",
]
