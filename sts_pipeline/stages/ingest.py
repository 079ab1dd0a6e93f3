"""Temporary shim while the stage moves (issue 13): the edge of ``sts ingest``."""

from sts_pipeline.ingest import __doc__, add_arguments, run  # noqa: F401
