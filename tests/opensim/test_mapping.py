"""The coordinate and generalised-force maps between the four-link model and OpenSim."""

from __future__ import annotations

import numpy as np

from sts_pipeline.model import FourLinkModel, winter_segments
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.opensim import (
    COORDINATES,
    coordinates_from_phi,
    generalized_forces_from_gamma,
    phi_from_coordinates,
)

RNG = np.random.default_rng(3)


def test_coordinates_round_trip_and_known_values():
    phi = np.array([4.31, 2.975, 4.447, 3.222])
    c = coordinates_from_phi(phi)
    np.testing.assert_allclose(c, [4.31, 2.975 - 4.31, 4.447 - 2.975, 3.222 - 4.447])
    q = RNG.normal(size=(7, 4))
    np.testing.assert_allclose(phi_from_coordinates(coordinates_from_phi(q)), q, atol=1e-15)


def test_generalized_forces_conserve_virtual_work():
    """Gamma . dphi = F . dtheta for any virtual displacement (the definition of F)."""
    gamma = RNG.normal(size=(5, 4))
    dtheta = RNG.normal(size=(5, 4))
    dphi = phi_from_coordinates(dtheta)
    F = generalized_forces_from_gamma(gamma)
    np.testing.assert_allclose((gamma * dphi).sum(1), (F * dtheta).sum(1), atol=1e-12)


def test_generalized_forces_are_the_joint_torques():
    model = FourLinkModel.from_segments(
        winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=[0.17, 0.37, 0.38, 0.77]),
        b_x_m=0.3156,
        b_y_m=0.0403,
    )
    gamma = RNG.normal(size=(3, 4))
    tau = model.joint_torques(gamma)  # hip, knee, ankle, toe
    F = generalized_forces_from_gamma(gamma)
    for j, c in enumerate(COORDINATES):
        np.testing.assert_allclose(F[:, j], tau[:, JOINT_NAMES.index(c)])
