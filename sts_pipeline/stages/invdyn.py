"""Temporary shim while the stage moves (issue 13): the edge of ``sts invdyn``."""

from sts_pipeline.invdyn import __doc__, add_arguments, run  # noqa: F401
