"""Temporary shim while the stage moves (issue 13): the edge of ``sts simulate``."""

from sts_pipeline.simulate import __doc__, add_arguments, run  # noqa: F401
