"""Temporary shim while the stage moves (issue 13): the edge of ``sts synth``."""

from sts_pipeline.synth import __doc__, add_arguments, run  # noqa: F401
