"""sts-pipeline: sit-to-stand motion analysis from raw c3d to operational-space-control simulation.

The reference method is the thesis in ``../shared/reference/thesis.txt``; see
``docs/`` for the architecture, the notation and every deviation from the thesis.
"""

__version__ = "0.1.0"
