"""Temporary shim while the stage moves (issue 13): the edge of ``sts sagittal``."""

from sts_pipeline.sagittal import __doc__, add_arguments, run  # noqa: F401
