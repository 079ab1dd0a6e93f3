"""Desired task trajectory from measured link angles (thesis 4.5.1).

The measured angles come as samples of phi_i with their quintic-spline rates
and accelerations (sagittal stage). Between samples q(t) is the quintic
Hermite polynomial through (phi, dphi, ddphi) at both ends: for a quintic
spline on the sample knots this reproduces the spline exactly (a quintic is
fixed by value, slope and curvature at both ends). The task reference follows
from the subject model at the samples,

    x_des = head_pose(q),  dx_des = J_t(q) dq,  ddx_des = J_t(q) ddq + dJ_t dq,

and is again stored as a quintic Hermite piecewise polynomial, so x_des,
dx_des and ddx_des are exactly consistent (derivatives of one polynomial) and
the same coefficients feed the scipy path and the numba fast path.

The joint samples come from ``signal.joint_samples``; which part of a trial is simulated
from ``kinematics.windows`` (both below control, so predict and baseline use them too).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from sts_pipeline.splines import PPoly


def quintic_hermite(t: np.ndarray, y: np.ndarray, dy: np.ndarray, ddy: np.ndarray) -> PPoly:
    """Piecewise quintic through values, first and second derivatives at the knots.

    Parameters
    ----------
    t : knots, strictly increasing, shape (k,)
    y, dy, ddy : values and derivatives at the knots, shape (k,) or (k, d)

    Returns
    -------
    PPoly with coefficients of shape (6, k - 1[, d]), C2 continuous.
    """
    t = np.asarray(t, dtype=float)
    if np.any(np.diff(t) <= 0):
        raise ValueError("knots must be strictly increasing")
    y, dy, ddy = (np.asarray(a, dtype=float) for a in (y, dy, ddy))
    h = np.diff(t).reshape((-1,) + (1,) * (y.ndim - 1))
    y0, y1, v0, v1, a0, a1 = y[:-1], y[1:], dy[:-1], dy[1:], ddy[:-1], ddy[1:]
    d = y1 - y0
    c5 = (12 * d - 6 * (v0 + v1) * h + (a1 - a0) * h**2) / (2 * h**5)
    c4 = (-30 * d + (16 * v0 + 14 * v1) * h + (3 * a0 - 2 * a1) * h**2) / (2 * h**4)
    c3 = (20 * d - (12 * v0 + 8 * v1) * h - (3 * a0 - a1) * h**2) / (2 * h**3)
    c = np.stack([c5, c4, c3, a0 / 2, v0, y0])
    return PPoly(c, t)


@dataclass(frozen=True, kw_only=True)
class TaskReference:
    """Desired joint and task motion over a trial.

    Attributes
    ----------
    q : piecewise quintic of the reference link angles (n columns) [rad]
    x : piecewise quintic of the task coordinates (m columns) [m, rad]
    rows : which of head_pose (x, y, phi4) the task columns are
    t_start_s, t_end_s : validity interval [s]
    """

    q: PPoly
    x: PPoly
    rows: tuple[int, ...]
    t_start_s: float
    t_end_s: float

    def task(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x_des, dx_des, ddx_des at t."""
        if np.ndim(t) == 0:  # one instant (the ODE right-hand side): one small product
            breaks, table = self._power_table
            i = min(max(bisect.bisect_right(breaks, t) - 1, 0), len(breaks) - 2)
            s = t - breaks[i]
            s2 = s * s
            xs = np.array((s2 * s2 * s, s2 * s2, s2 * s, s2, s, 1.0)) @ table[i]
            m = xs.shape[-1] // 3
            return xs[:m], xs[m : 2 * m], xs[2 * m :]
        return self.x(t), self.x(t, 1), self.x(t, 2)

    @cached_property
    def _power_table(self) -> tuple[list[float], np.ndarray]:
        """Knots and per-interval power-basis coefficients of [x, dx, ddx], built once.

        Interval i holds x(t) = sum_k c[i, k] s^(5-k), s = t - knot_i, with the
        coefficients of the derivatives (``PPoly.derivative``) padded to degree 5:
        shape (k - 1, 6, 3 m). Outside the knots the end intervals extrapolate, as
        ``PPoly(extrapolate=True)`` does.
        """
        parts = [self.x, self.x.derivative(1), self.x.derivative(2)]
        k = self.x.c.shape[0]
        c = np.concatenate(
            [np.concatenate([np.zeros((k - p.c.shape[0],) + p.c.shape[1:]), p.c]) for p in parts],
            axis=-1,
        )
        return [float(v) for v in self.x.x], np.ascontiguousarray(c.transpose(1, 0, 2))

    def joints(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q_ref, dq_ref, ddq_ref at t."""
        return self.q(t), self.q(t, 1), self.q(t, 2)


def build_reference(
    *,
    model,
    time_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    approach: str,
    rows: tuple[int, ...],
) -> TaskReference:
    """Task reference from joint samples through the model's kinematics (thesis 4.5.1).

    Parameters
    ----------
    model : FourLinkModel (or its fixed-foot variant; q then has its DOFs)
    time_s : sample times, shape (k,) [s]
    q, dq, ddq : link angles, rates, accelerations at the samples, shape (k, n)
    approach : "one" or "two", passed to ``model.task_jacobian``/``task_bias``
    rows : the head_pose rows of the task (x, y, phi4) -> e.g. (0, 1, 2) or (1, 2)
    """
    time_s = np.asarray(time_s, dtype=float)
    pose = np.asarray(model.head_pose(q))  # (k, 3)
    J = np.asarray(model.task_jacobian(q, approach))  # (k, m, n)
    Jd_dq = np.asarray(model.task_bias(q, dq, approach))  # (k, m)
    x = pose[:, list(rows)]
    dx = np.einsum("kmn,kn->km", J, dq)
    ddx = np.einsum("kmn,kn->km", J, ddq) + Jd_dq
    return TaskReference(
        q=quintic_hermite(time_s, q, dq, ddq),
        x=quintic_hermite(time_s, x, dx, ddx),
        rows=tuple(rows),
        t_start_s=float(time_s[0]),
        t_end_s=float(time_s[-1]),
    )
