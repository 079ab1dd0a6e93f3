"""Temporary shim while the stage moves (issue 13): the edge of ``sts anthropometry``."""

from sts_pipeline.model.cli import __doc__, add_arguments, run  # noqa: F401
