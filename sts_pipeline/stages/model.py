"""Temporary shim while the stage moves (issue 13): the edge of ``sts model``."""

from sts_pipeline.subject_model import __doc__, add_arguments, run  # noqa: F401
