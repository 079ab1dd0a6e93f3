"""Two-link leg kinematics (shank, thigh): hip position relative to the ankle <-> angles.

A pure function of the link lengths and the points: the closed-form inverse kinematics
with the knee forward (used by the Bezier baseline, thesis 6.2, whose controls are the
hip position relative to the ankle), its forward kinematics and a numerical cross-check
on the four-link model's ``joint_positions``.

Angles are absolute link angles (from the downward vertical, counter-clockwise
positive; standing ~ pi), as everywhere in the model core (docs/model.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import optimize


def leg_inverse_kinematics(
    X: np.ndarray, Y: np.ndarray, l2: float, l3: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closed-form inverse kinematics of the two-link leg (shank, thigh), knee forward.

    Parameters
    ----------
    X, Y : hip position relative to the ankle, any shape [m]
    l2, l3 : shank and thigh lengths [m]

    Returns
    -------
    phi2, phi3 : absolute shank and thigh angles (from the downward vertical,
        counter-clockwise positive; standing ~ pi) [rad]
    excess : distance beyond reach, max(0, |(X, Y)| - (l2 + l3)) [m] (eq. 6.9 intended)

    Notes
    -----
    With e(phi) = (sin phi, -cos phi), the direction of (X, Y) is psi = pi +
    atan2(-X, Y) (continuous around standing). The law of cosines gives the
    angle alpha at the ankle between shank and ankle-hip line and the interior
    knee angle gamma; the knee in front of the ankle-hip line (human knee)
    is phi2 = psi - alpha and phi3 = phi2 + pi - gamma. Points out of reach are
    projected onto the reachable annulus (the straight leg), and ``excess``
    reports by how much.
    """
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    d = np.hypot(X, Y)
    d_max = l2 + l3
    excess = np.maximum(d - d_max, 0.0)
    dc = np.clip(d, abs(l2 - l3) + 1e-12, d_max * (1.0 - 1e-12))
    psi = np.pi + np.arctan2(-X, Y)
    cos_alpha = np.clip((l2**2 + dc**2 - l3**2) / (2 * l2 * dc), -1.0, 1.0)
    cos_gamma = np.clip((l2**2 + l3**2 - dc**2) / (2 * l2 * l3), -1.0, 1.0)
    phi2 = psi - np.arccos(cos_alpha)
    phi3 = phi2 + np.pi - np.arccos(cos_gamma)
    return phi2, phi3, excess


def leg_forward_kinematics(
    phi2: np.ndarray, phi3: np.ndarray, l2: float, l3: float
) -> tuple[np.ndarray, np.ndarray]:
    """Hip position relative to the ankle, (X, Y) = l2 e(phi2) + l3 e(phi3) [m]."""
    return l2 * np.sin(phi2) + l3 * np.sin(phi3), -l2 * np.cos(phi2) - l3 * np.cos(phi3)


def leg_inverse_kinematics_numerical(
    model: Any, phi1: float, X: np.ndarray, Y: np.ndarray, guess: np.ndarray
) -> np.ndarray:
    """Numerical cross-check of the closed form: solve FK(model) = hip target.

    The thesis used MATLAB's fsolve (nonlinear least squares); here one
    ``scipy.optimize.least_squares`` per sample on the model core's
    ``joint_positions`` (not the closed form).

    Parameters
    ----------
    model : FourLinkModel (four links)
    phi1 : fixed foot angle [rad]
    X, Y : targets relative to the ankle, shape (N,) [m]
    guess : initial (phi2, phi3), shape (N, 2) [rad]

    Returns
    -------
    (phi2, phi3) : shape (N, 2) [rad]
    """
    out = np.empty((np.size(X), 2))
    for k, (x, y) in enumerate(zip(np.ravel(X), np.ravel(Y), strict=True)):

        def resid(p, x=x, y=y):
            pos = model.joint_positions(np.array([phi1, p[0], p[1], np.pi]))
            rel = pos[3] - pos[1]
            return [rel[0] - x, rel[1] - y]

        sol = optimize.least_squares(resid, guess[k], xtol=1e-15, ftol=1e-15, gtol=1e-15)
        out[k] = sol.x
    return out
