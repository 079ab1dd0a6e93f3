"""OpenSim in and out: the four-link model, its motion, loads and torques as OpenSim files.

The mapping (docs/opensim.md): a chain ground -> foot (pin ``toe`` on the floor) -> shank
(pin ``ankle``) -> thigh (pin ``knee``) -> hat (pin ``hip``), every pin about z (x
forward, y up, z = forward x up = the subject's right, the contract's lateral axis), each
body frame at its lower joint with the link along the body's -y axis, so that a body's
rotation about z from ground equals the thesis's absolute link angle phi_i (from the
downward vertical, counter-clockwise positive). The OpenSim coordinates are the relative angles

    toe = phi1, ankle = phi2 - phi1, knee = phi3 - phi2, hip = phi4 - phi3

and their generalised forces are the physical joint torques of ``FourLinkModel.joint_torques``
(both sides; counter-clockwise torque of the joint on the body above it):

    toe = Gamma1 + Gamma2 + Gamma3 + Gamma4, ankle = Gamma2 + Gamma3 + Gamma4,
    knee = Gamma3 + Gamma4, hip = Gamma4.

Modules: :mod:`.mapping` (these maps), :mod:`.model_xml` (the ``.osim`` document),
:mod:`.storage` (``.mot``/``.sto`` tables), :mod:`.loads` (ExternalLoads), and the parts
that need the ``opensim`` package (optional extra ``sts-pipeline[opensim]``), imported
lazily: :mod:`.check` (InverseDynamicsTool) and :mod:`.moco` (MocoTrack).
"""

from sts_pipeline.opensim.mapping import (
    BODIES,
    COORDINATES,
    coordinates_from_phi,
    generalized_forces_from_gamma,
    opensim_available,
    phi_from_coordinates,
)

__all__ = [
    "BODIES",
    "COORDINATES",
    "coordinates_from_phi",
    "generalized_forces_from_gamma",
    "opensim_available",
    "phi_from_coordinates",
]
