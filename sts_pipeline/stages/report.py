"""Temporary shim while the stage moves (issue 13): the edge of ``sts report``."""

from sts_pipeline.report import __doc__, add_arguments, run  # noqa: F401
