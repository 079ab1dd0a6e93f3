"""The numerical core: four-link model, Winter anthropometry, chair-contact geometry and laws.

Public API (docs/model.md, docs/notation.md)::

    from sts_pipeline.model import FourLinkModel, winter_segments, SegmentTable
    from sts_pipeline.model.contact_geometry import ContactGeometry, calibrate_geometry
    from sts_pipeline.model.contact_ratios import stretch_ratio, displacement_ratio, ...
    from sts_pipeline.model.contact_laws import GaussianContact, KelvinVoigtContact, gauss5
    from sts_pipeline.model.kernels import dynamics_terms  # numba, one state
    from sts_pipeline.model.subject import build_subject_model  # the ``sts model`` core

Importing this package does not compile the numba kernels (they live in
``kernels`` and ``contact_laws`` and compile lazily, cached on disk).
"""

from sts_pipeline.model.anthropometry import SegmentTable, winter_segments, winter_table
from sts_pipeline.model.contact_geometry import ContactGeometry
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import EXTENSION_SIGN, JOINT_NAMES, SCHULTZ_STRENGTH_NM_PER_SIDE

__all__ = [
    "EXTENSION_SIGN",
    "JOINT_NAMES",
    "SCHULTZ_STRENGTH_NM_PER_SIDE",
    "ContactGeometry",
    "FourLinkModel",
    "SegmentTable",
    "winter_segments",
    "winter_table",
]
