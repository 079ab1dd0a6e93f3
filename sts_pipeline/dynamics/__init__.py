"""Inverse dynamics of the measured motions (the ``invdyn`` stage's core).

``invdyn``: joint torques of one trial with the measured and the modelled chair force,
thesis eq. 5.4 and the whole-body consistency check. The equations of motion themselves
are the model core's (``sts_pipeline.model.FourLinkModel``).
"""

#: the public modules
__all__ = ["ground", "identify", "invdyn", "routes"]
