"""Predicting a sit-to-stand nobody measured (issue 20, docs/predict.md).

``rises`` (one measured rise as the template sees it), ``template`` (composite Bezier task
variables with their spread, phase-duration model, body ratios, chair law), ``body`` (a
subject's four-link model from height and mass, the seated and path inverse kinematics),
``prediction`` (template + subject + scenario -> reference -> OSC/QP simulation), ``outcome``
(one prediction run, judged, with its JSON summary: the core of ``sts predict``),
``validation`` (leave-one-subject-out against the measurement, the naive predictor and the
Bezier baseline). Pure cores: no paths, no config.
"""

#: the public modules
__all__ = ["body", "outcome", "prediction", "rises", "template", "validation"]
