"""The Bezier dynamic-optimisation baseline (thesis chapter 6; Norman-Gerum's method).

A pure core, data in and data out (``sts baseline`` is its edge,
``sts_pipeline.stages.baseline``)::

    bezier   composite Bezier curves in (time, value) control points (eq. 6.1, 6.6-6.7)
    problem  the controls, their free coordinates and constraints, the initial curves
    cost     controls -> link states (two-link leg IK, ``model.leg``) -> eq. 6.3 + 6.8
    solver   rounds of SLSQP / trust-constr with degree elevation (eq. 6.4-6.7)
    run      one trial: run_baseline, metrics, the result table and summary JSON
    settings BaselineSettings, the options' one declaration (light: read by the workflow)

See docs/baseline.md.
"""

#: the public modules (imported where used, as in ``control``: ``settings``, read by the
#: workflow, then loads without the optimiser and scipy)
__all__ = ["bezier", "cost", "problem", "run", "settings", "solver"]
