"""Stage entry points, one module per ``sts <stage>``: options -> settings -> read -> core -> write.

Each module provides ``add_arguments(parser)`` and ``run(args)`` and nothing else that
another module imports: the numerical work lives in the concept packages (model,
kinematics, contact, dynamics, control, baseline, report, synth), and no stage imports
another stage.
"""

#: shared by the edges (and the tests); each stage module is reached through
#: ``sts_pipeline.cli.STAGES``, never imported by another module
__all__ = ["config_keys", "options"]
