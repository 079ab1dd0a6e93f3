"""Kinematics of a trial: joint centres, the sagittal projection, sit-to-stand events.

Pure cores over the ingest tables (lab frame, SI units); ``sts sagittal``
(:mod:`sts_pipeline.stages.sagittal`) reads the files and writes the results::

    from sts_pipeline.kinematics.joint_centres import joint_centres, head_point, MarkerError
    from sts_pipeline.kinematics.sagittal import sagittal_trial, SagittalOptions, SagittalResult
    from sts_pipeline.kinematics.events import detect_rises, chair_seat_off, Rise

docs/sagittal.md has the methods and the thesis sections they follow.
"""


class SagittalError(ValueError):
    """The trial cannot be projected or segmented (bad or unsuitable input)."""


#: the public modules, and the error they raise
__all__ = [
    "SagittalError",
    "arms",
    "axes",
    "body_load",
    "events",
    "joint_centres",
    "markerset",
    "plates",
    "rigid",
    "sagittal",
]
