"""Temporary shim (issue 13): delete once tests/dynamics/test_invdyn.py imports from signal.

The sagittal core moved to :mod:`sts_pipeline.kinematics` and its edge to
:mod:`sts_pipeline.stages.sagittal`; nothing in the package imports this module.
"""

from sts_pipeline.signal import quintic_derivatives  # noqa: F401
