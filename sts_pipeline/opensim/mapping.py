"""Names and maps between the four-link model (absolute phi_i, Gamma_i) and OpenSim's pins.

See the package docstring (:mod:`sts_pipeline.opensim`) and docs/opensim.md.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from sts_pipeline.model.anthropometry import SEGMENT_NAMES

#: OpenSim body names, links 1..4 (the segment names of the model JSON).
BODIES: tuple[str, ...] = tuple(SEGMENT_NAMES)
#: OpenSim coordinate (and pin joint) names, from the ground up: the joint below each body.
COORDINATES: tuple[str, str, str, str] = ("toe", "ankle", "knee", "hip")


def opensim_available() -> bool:
    """Whether the optional ``opensim`` package can be imported (without importing it)."""
    return importlib.util.find_spec("opensim") is not None


def coordinates_from_phi(phi: np.ndarray) -> np.ndarray:
    """OpenSim coordinates (toe, ankle, knee, hip) from absolute link angles, (..., 4) [rad].

    ``toe = phi1``, ``ankle = phi2 - phi1``, ``knee = phi3 - phi2``, ``hip = phi4 - phi3``;
    the same map applies to rates and accelerations (it is linear).
    """
    phi = np.asarray(phi, dtype=float)
    return np.concatenate([phi[..., :1], np.diff(phi, axis=-1)], axis=-1)


def phi_from_coordinates(coords: np.ndarray) -> np.ndarray:
    """Absolute link angles from OpenSim coordinates (the inverse of ``coordinates_from_phi``)."""
    return np.cumsum(np.asarray(coords, dtype=float), axis=-1)


def generalized_forces_from_gamma(gamma: np.ndarray) -> np.ndarray:
    """OpenSim generalised forces (toe, ankle, knee, hip) from Gamma_1..4, (..., 4) [N m].

    By virtual work, the force conjugate to a relative coordinate is the sum of the
    absolute ones from that link to the top (``sum_{i >= k} Gamma_i``): the joint
    torques of ``FourLinkModel.joint_torques`` in ground-up order, both sides together.
    """
    gamma = np.asarray(gamma, dtype=float)
    return np.cumsum(gamma[..., ::-1], axis=-1)[..., ::-1]
