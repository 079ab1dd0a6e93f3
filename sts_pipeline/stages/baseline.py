"""Temporary shim while the stage moves (issue 13): the edge of ``sts baseline``."""

from sts_pipeline.baseline import __doc__, add_arguments, run  # noqa: F401
