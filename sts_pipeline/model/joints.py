"""Joint names, torque sign conventions and joint strengths: one definition for the package.

Torques of the model core (``FourLinkModel.joint_torques``) are the counter-clockwise
positive torque of each joint on its upper link, in the order ``JOINT_NAMES``.
``EXTENSION_SIGN`` turns them into (hip extension, knee extension, ankle plantarflexion,
toe heel-lowering) positive, the convention of the report's figures (docs/model.md).
"""

from __future__ import annotations

import numpy as np

#: Order of the physical joint torques returned by ``joint_torques``.
JOINT_NAMES: tuple[str, str, str, str] = ("hip", "knee", "ankle", "toe")

#: Multiply ``joint_torques`` (counter-clockwise positive torque of the joint on
#: its upper link) by this to get (hip extension, knee extension, ankle
#: plantarflexion, toe heel-lowering) positive; see docs/model.md.
EXTENSION_SIGN: np.ndarray = np.array([1.0, -1.0, 1.0, 1.0])
EXTENSION_SIGN.setflags(write=False)

#: The same signs by joint name.
EXTENSION_SIGN_BY_JOINT: dict[str, float] = {
    j: float(s) for j, s in zip(JOINT_NAMES, EXTENSION_SIGN, strict=True)
}

#: Joint strengths per side [N m] (thesis 5.1 after Schultz et al.), the torque limits
#: that the QP controller's what-if scales.
SCHULTZ_STRENGTH_NM_PER_SIDE: dict[str, float] = {"hip": 126.0, "knee": 160.0, "ankle": 44.0}

#: Links 1..4 (foot, shank, thigh, HAT) in the order of the angles phi1..phi4.
LINK_NUMBERS: tuple[int, int, int, int] = (1, 2, 3, 4)
_PHI_TEMPLATES = ("phi{i}_rad", "dphi{i}_rad_s", "ddphi{i}_rad_s2")


def phi_cols(order: int = 0) -> list[str]:
    """The sagittal table's columns of the link angles (``order`` 0), their rates (1) or
    accelerations (2): ``phi1_rad .. phi4_rad``, ``dphi1_rad_s ..``, ``ddphi1_rad_s2 ..``
    (docs/contracts.md, "sagittal")."""
    return [_PHI_TEMPLATES[order].format(i=i) for i in LINK_NUMBERS]
