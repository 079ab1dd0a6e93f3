"""Temporary shim while the stage moves (issue 13): the edge of ``sts contact``."""

from sts_pipeline.contact import __doc__, add_arguments, run  # noqa: F401
