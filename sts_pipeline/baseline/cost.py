"""The baseline's cost (thesis eq. 6.3, 6.8-6.10) on the controls sampled on a time grid.

``controls_to_states`` turns the controls (hip position relative to the ankle and the
HAT angle, with their time derivatives) into link angles, rates and accelerations
through the two-link leg inverse kinematics of :mod:`sts_pipeline.model.leg`;
``BaselineCost`` integrates the squared joint torques of the model core's inverse
dynamics (with the chair force of a contact law while seated) plus the reach penalty.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sts_pipeline.model.leg import leg_inverse_kinematics


def controls_to_states(
    *,
    l2: float,
    l3: float,
    phi1: float,
    X: tuple[np.ndarray, np.ndarray, np.ndarray],
    Y: tuple[np.ndarray, np.ndarray, np.ndarray],
    phi4: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Link angles, rates and accelerations from the controls and their time derivatives.

    Parameters
    ----------
    l2, l3 : shank and thigh lengths [m]
    phi1 : fixed foot angle [rad]
    X, Y : (value, d/dt, d2/dt2) of the hip relative to the ankle, each shape S [m, m/s, m/s^2]
    phi4 : (value, d/dt, d2/dt2) of the HAT angle [rad, rad/s, rad/s^2]

    Returns
    -------
    q, dq, ddq : shape S + (4,) [rad, rad/s, rad/s^2]
    excess : reach excess, shape S [m]

    Notes
    -----
    Rates from the leg Jacobian, [dX, dY] = Jl [dphi2, dphi3] with
    Jl = [[l2 cos phi2, l3 cos phi3], [l2 sin phi2, l3 sin phi3]]; accelerations
    from [ddX, ddY] = Jl ddphi + [-l2 s2 dphi2^2 - l3 s3 dphi3^2, l2 c2 dphi2^2 + l3 c3 dphi3^2],
    solved in closed form (det Jl = l2 l3 sin(phi3 - phi2), the knee flexion).
    """
    phi2, phi3, excess = leg_inverse_kinematics(X[0], Y[0], l2, l3)
    c2, s2, c3, s3 = np.cos(phi2), np.sin(phi2), np.cos(phi3), np.sin(phi3)
    det = l2 * l3 * np.sin(phi3 - phi2)

    def solve(rx, ry):
        # inverse of [[l2 c2, l3 c3], [l2 s2, l3 s3]]
        return (l3 * s3 * rx - l3 * c3 * ry) / det, (-l2 * s2 * rx + l2 * c2 * ry) / det

    dphi2, dphi3 = solve(X[1], Y[1])
    rx = X[2] + l2 * s2 * dphi2**2 + l3 * s3 * dphi3**2
    ry = Y[2] - l2 * c2 * dphi2**2 - l3 * c3 * dphi3**2
    ddphi2, ddphi3 = solve(rx, ry)
    shape = np.shape(phi2)
    q = np.stack([np.full(shape, phi1), phi2, phi3, np.broadcast_to(phi4[0], shape)], axis=-1)
    dq = np.stack([np.zeros(shape), dphi2, dphi3, np.broadcast_to(phi4[1], shape)], axis=-1)
    ddq = np.stack([np.zeros(shape), ddphi2, ddphi3, np.broadcast_to(phi4[2], shape)], axis=-1)
    return q, dq, ddq, excess


def trapezoid_weights(t: np.ndarray) -> np.ndarray:
    """Quadrature weights w with sum(w f) = trapezoidal integral of f over t."""
    w = np.zeros_like(t)
    dt = np.diff(t)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    return w


@dataclass(frozen=True, kw_only=True)
class BaselineCost:
    """cost = cost_torque (eq. 6.3) + cost_error (eq. 6.8) on a batch of controls.

    cost_torque integrates the squared net ankle, knee and hip moments (both
    sides together, the model's sagittal joint torques) [N^2 m^2 s];
    cost_error = w_h int error_h^2 dt + w_l int error_l^2 dt with error_h the reach
    excess (eq. 6.9, intended form) and error_l = |a - a0| = 0 for the fixed foot.
    """

    model: Any
    contact: Any | None
    phi1: float
    weights: np.ndarray
    w_h: float = 1.0
    w_l: float = 1.0

    def integrand(
        self, controls: list[tuple[np.ndarray, np.ndarray, np.ndarray]]
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        l2, l3 = float(self.model.l[1]), float(self.model.l[2])
        q, dq, ddq, excess = controls_to_states(
            l2=l2, l3=l3, phi1=self.phi1, X=controls[0], Y=controls[1], phi4=controls[2]
        )
        if self.contact is not None:
            fbx, fby = self.contact.forces(self.model, q, dq)
        else:
            fbx = fby = np.zeros(q.shape[:-1])
        Gamma = self.model.inverse_dynamics(q, dq, ddq, fbx, fby)
        tau = self.model.joint_torques(Gamma)  # hip, knee, ankle, toe (both sides)
        error_l = np.zeros(q.shape[:-1])  # ankle height held at a0 (eq. 6.10)
        f = (tau[..., :3] ** 2).sum(-1) + self.w_h * excess**2 + self.w_l * error_l**2
        parts = {"q": q, "dq": dq, "ddq": ddq, "Gamma": Gamma, "tau": tau, "Fbx": fbx, "Fby": fby}
        parts["excess"] = excess
        return f, parts

    def __call__(self, controls: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
        f, _ = self.integrand(controls)
        return f @ self.weights

    def value_and_sample_gradient(
        self, controls: list[tuple[np.ndarray, np.ndarray, np.ndarray]], rel_step: float = 6e-6
    ) -> tuple[float, list[list[np.ndarray]]]:
        """Cost of one trajectory and its gradient w.r.t. the nine sample inputs.

        The integrand at sample j depends only on (X, Y, phi4) and their first two
        time derivatives at sample j, so one batch of 1 + 18 perturbed copies of
        the grid gives every partial derivative by central differences.

        Returns
        -------
        cost, G with G[k][c] of shape (N,): d cost / d (derivative c of control k)
        at each sample, quadrature weights included
        """
        x = np.stack([np.asarray(controls[k][c])[0] for k in range(3) for c in range(3)])
        N = x.shape[1]
        h = rel_step * np.maximum(1.0, np.abs(x))
        batch = np.broadcast_to(x, (19, 9, N)).copy()
        for j in range(9):
            batch[1 + j, j] += h[j]
            batch[10 + j, j] -= h[j]
        ctrl = [tuple(batch[:, 3 * k + c] for c in range(3)) for k in range(3)]
        f, _ = self.integrand(ctrl)
        df = (f[1:10] - f[10:19]) / (2 * h)
        G = [[df[3 * k + c] * self.weights for c in range(3)] for k in range(3)]
        return float(f[0] @ self.weights), G
