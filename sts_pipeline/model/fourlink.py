"""The planar four-link (quadruple pendulum) model of thesis section 3.2 and appendix C.

Links 1..4 = feet, shanks, thighs, HAT (head-arms-trunk), joints toe, ankle,
knee, hip; the end effector is the top of the HAT (head). Link angles phi_i are
absolute, measured from the downward vertical, counter-clockwise positive in
the x (anterior) - y (up) plane, so the joint above link i sits at
``sum_k l_k (sin phi_k, -cos phi_k)`` (toe joint at the origin of K0); standing
is phi ~ pi.

Equations of motion (thesis eq. 2.14, appendix C, derived by Lagrange's
equations; tests/model/test_fourlink.py re-derives them with sympy):

    A(q) q'' + b(q, q') - g(q) - Q(q) = Gamma

with, for the serial chain of absolute angles (p_i the centre of mass's offset
perpendicular to link i, ``SegmentTable.com_perp_m``; zero in the thesis),

    C_ii = m_i (s_i^2 + p_i^2) + J_i + l_i^2 sum_{k>i} m_k
    C_ij = l_i (m_j s_j + l_j sum_{k>j} m_k)            (i < j),   C_ji = C_ij
    D_ij = l_i m_j p_j                                   (i < j),   D_ji = -D_ij, D_ii = 0
    A_ij = C_ij cos(phi_i - phi_j) - D_ij sin(phi_i - phi_j)
    b_i  = sum_j [C_ij sin(phi_i - phi_j) + D_ij cos(phi_i - phi_j)] phi_j'^2
    g_i  = -g [G_i sin(phi_i) - H_i cos(phi_i)],   G_i = m_i s_i + l_i sum_{k>i} m_k,
           H_i = m_i p_i
    Q    = J_b^T [F_bx, F_by]                              (eq. 3.2)

Gamma_i is the generalised force conjugate to phi_i (both sides together).
Physical joint torques are cumulative sums from the top (``joint_torques``).

A variant with the foot fixed to the ground (the triple pendulum of thesis
5.1, appendix F) comes from :meth:`FourLinkModel.with_fixed_foot`: the same
code with phi1 held at a constant, coordinates (phi2, phi3, phi4).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from sts_pipeline.model.anthropometry import SegmentTable
from sts_pipeline.model.contact_geometry import ContactGeometry
from sts_pipeline.model.joints import EXTENSION_SIGN

log = logging.getLogger(__name__)

Approach = Literal["one", "two"]

#: Index of the parameters in ``FourLinkModel.params`` (numba kernels).
PARAM_LAYOUT = {
    "m": slice(0, 4),
    "l": slice(4, 8),
    "s": slice(8, 12),
    "J": slice(12, 16),
    "b_x": 16,
    "b_y": 17,
    "g": 18,
    "fixed_foot": 19,
    "phi1_fixed": 20,
    "p": slice(21, 25),
}
N_PARAMS = 25


def _as_float(x) -> np.ndarray:
    return np.asarray(x, dtype=float)


@dataclass(frozen=True, eq=False)
class FourLinkModel:
    """Planar four-link sagittal model (thesis section 3.2, appendix C).

    Build it with :meth:`from_segments` or :meth:`from_json`. Every method
    accepts one state (shape ``(n_dof,)``) or a stack of states
    (``(n, n_dof)``, or any leading shape) and returns arrays with the same
    leading shape. ``n_dof`` is 4, or 3 for the fixed-foot variant.

    Attributes
    ----------
    segments : inertial parameters (SegmentTable)
    b_x_m : distance from the hip along link 3 of the point carrying F_bx [m]
    b_y_m : distance from the hip along link 3 of the point carrying F_by [m]
    g_m_s2 : gravitational acceleration [m/s^2]
    contact_geometry : chair-contact reference lengths, or None
    fixed_phi1_rad : None for the four-link model; the constant foot angle for
        the fixed-foot (triple pendulum) variant [rad]
    """

    segments: SegmentTable
    b_x_m: float
    b_y_m: float
    g_m_s2: float = 9.81
    contact_geometry: ContactGeometry | None = None
    fixed_phi1_rad: float | None = None

    def __post_init__(self) -> None:
        m = self.segments.mass_kg
        l = self.segments.length_m
        s = self.segments.com_m
        p = self.segments.com_perp_m
        J = self.segments.inertia_kg_m2
        above = np.array([m[i + 1 :].sum() for i in range(4)])  # mass above link i
        C = np.empty((4, 4))
        D = np.zeros((4, 4))
        for i in range(4):
            C[i, i] = m[i] * (s[i] ** 2 + p[i] ** 2) + J[i] + l[i] ** 2 * above[i]
            for j in range(i + 1, 4):
                C[i, j] = C[j, i] = l[i] * (m[j] * s[j] + l[j] * above[j])
                D[i, j] = l[i] * m[j] * p[j]
                D[j, i] = -D[i, j]
        G = m * s + l * above
        H = m * p
        for name, arr in (("_C", C), ("_D", D), ("_G", G), ("_H", H)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        free = np.arange(4) if self.fixed_phi1_rad is None else np.arange(1, 4)
        object.__setattr__(self, "_free", free)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_segments(
        cls,
        table: SegmentTable,
        *,
        b_x_m: float,
        b_y_m: float,
        g: float = 9.81,
        fixed_foot: bool | float = False,
        contact_geometry: ContactGeometry | None = None,
    ) -> FourLinkModel:
        """Model from a segment table and the chair-force offsets (thesis 3.2.3).

        Parameters
        ----------
        table : segment inertial parameters (e.g. from ``winter_segments``)
        b_x_m, b_y_m : offsets from the hip along link 3 of the chair-force points [m]
        g : gravitational acceleration [m/s^2]
        fixed_foot : False for the four-link model; a foot angle phi1 [rad] (a float)
            for the fixed-foot variant (``True`` is rejected: the angle is needed)
        contact_geometry : optional chair-contact reference lengths
        """
        model = cls(
            segments=table,
            b_x_m=float(b_x_m),
            b_y_m=float(b_y_m),
            g_m_s2=float(g),
            contact_geometry=contact_geometry,
        )
        if fixed_foot is True:
            raise ValueError("fixed_foot needs the foot angle: pass fixed_foot=<phi1 in rad>")
        if fixed_foot is not False:
            model = model.with_fixed_foot(float(fixed_foot))
        return model

    def to_json_dict(self) -> dict:
        """The model part of ``model/{subject}.json`` (no provenance; ``write_json`` adds it)."""
        out: dict = {}
        if np.isfinite(self.segments.height_m):
            out["height_m"] = float(self.segments.height_m)
        if np.isfinite(self.segments.body_mass_kg):
            out["mass_kg"] = float(self.segments.body_mass_kg)
        out["g_m_s2"] = float(self.g_m_s2)
        out["segments"] = self.segments.to_json_list()
        out["b_x_m"] = float(self.b_x_m)
        out["b_y_m"] = float(self.b_y_m)
        if self.contact_geometry is not None:
            out["contact_geometry"] = self.contact_geometry.to_json_dict()
        return out

    def with_fixed_foot(self, phi1_rad: float) -> FourLinkModel:
        """The triple-pendulum variant: foot held at ``phi1_rad``, coordinates (phi2, phi3, phi4).

        Same code as the four-link model with phi1 = const, phi1' = phi1'' = 0;
        the rows/columns of phi1 are dropped (A is 3x3, task Jacobian "one" is 3x3).
        """
        return replace(self, fixed_phi1_rad=float(phi1_rad))

    def without_fixed_foot(self) -> FourLinkModel:
        """The full four-link model with the same parameters."""
        return replace(self, fixed_phi1_rad=None)

    def with_contact_geometry(self, geometry: ContactGeometry | None) -> FourLinkModel:
        return replace(self, contact_geometry=geometry)

    # ------------------------------------------------------------------ parameters
    @property
    def n_dof(self) -> int:
        """Number of generalised coordinates (4, or 3 with the foot fixed)."""
        return 4 if self.fixed_phi1_rad is None else 3

    @property
    def fixed_foot(self) -> bool:
        return self.fixed_phi1_rad is not None

    @property
    def m(self) -> np.ndarray:
        """Segment masses m_i, (4,) [kg]."""
        return self.segments.mass_kg

    @property
    def l(self) -> np.ndarray:  # noqa: E743 (the thesis symbol)
        """Link lengths l_i, (4,) [m]."""
        return self.segments.length_m

    @property
    def s(self) -> np.ndarray:
        """Centre-of-mass offsets s_i from the lower joint, (4,) [m]."""
        return self.segments.com_m

    @property
    def p(self) -> np.ndarray:
        """Centre-of-mass offsets p_i perpendicular to the link (anterior upright), (4,) [m]."""
        return self.segments.com_perp_m

    @property
    def J(self) -> np.ndarray:
        """Moments of inertia about the centres of mass J_i, (4,) [kg m^2]."""
        return self.segments.inertia_kg_m2

    @property
    def total_mass_kg(self) -> float:
        return self.segments.total_mass_kg

    @property
    def params(self) -> np.ndarray:
        """Float64 parameter vector for ``sts_pipeline.model.kernels`` (layout ``PARAM_LAYOUT``)."""
        p = np.zeros(N_PARAMS)
        p[0:4], p[4:8], p[8:12], p[12:16] = self.m, self.l, self.s, self.J
        p[16], p[17], p[18] = self.b_x_m, self.b_y_m, self.g_m_s2
        p[21:25] = self.p
        if self.fixed_phi1_rad is not None:
            p[19], p[20] = 1.0, self.fixed_phi1_rad
        return p

    # ------------------------------------------------------------------ state handling
    def _check(self, x, what: str) -> np.ndarray:
        x = _as_float(x)
        if x.ndim == 0 or x.shape[-1] != self.n_dof:
            raise ValueError(f"{what} must have last dimension {self.n_dof}, got shape {x.shape}")
        return x

    def full_q(self, q) -> np.ndarray:
        """Four link angles (..., 4) [rad] from the model's coordinates (inserts fixed phi1)."""
        q = self._check(q, "q")
        if self.fixed_phi1_rad is None:
            return q
        phi1 = np.full(q.shape[:-1] + (1,), self.fixed_phi1_rad)
        return np.concatenate([phi1, q], axis=-1)

    def full_dq(self, dq) -> np.ndarray:
        """Four link rates (..., 4) from the model's coordinates (inserts phi1' = 0)."""
        dq = self._check(dq, "dq")
        if self.fixed_phi1_rad is None:
            return dq
        return np.concatenate([np.zeros(dq.shape[:-1] + (1,)), dq], axis=-1)

    def _cols(self, M: np.ndarray) -> np.ndarray:
        return M if self.fixed_phi1_rad is None else M[..., 1:]

    # ------------------------------------------------------------------ dynamics
    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia matrix A(q), (..., n, n) [kg m^2] (appendix C)."""
        qf = self.full_q(q)
        delta = qf[..., :, None] - qf[..., None, :]
        A = self._C * np.cos(delta) - self._D * np.sin(delta)
        if self.fixed_phi1_rad is not None:
            A = A[..., 1:, 1:]
        return A

    def bias_forces(self, q, dq) -> np.ndarray:
        """Coriolis and centrifugal vector b(q, q'), (..., n) [N m] (appendix C)."""
        qf, dqf = self.full_q(q), self.full_dq(dq)
        delta = qf[..., :, None] - qf[..., None, :]
        S = self._C * np.sin(delta) + self._D * np.cos(delta)
        b = np.einsum("...ij,...j->...i", S, dqf**2)
        return self._cols(b)

    def gravity_forces(self, q) -> np.ndarray:
        """g(q) = -dV/dq with the sign of eq. 2.14, (..., n) [N m]."""
        qf = self.full_q(q)
        return self._cols(-self.g_m_s2 * (self._G * np.sin(qf) - self._H * np.cos(qf)))

    def chair_points(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Chair-force application points (P_x, P_y), each (..., 2) in K0 [m] (eq. 3.2)."""
        pos = self.joint_positions(q)
        knee, hip = pos[..., 2, :], pos[..., 3, :]
        u = hip - knee
        u = u / self.l[2]
        return hip - self.b_x_m * u, hip - self.b_y_m * u

    def chair_jacobian(self, q) -> np.ndarray:
        """J_b of eq. 3.2, (..., 2, n): row 0 = d x(P_x)/dq, row 1 = d y(P_y)/dq."""
        qf = self.full_q(q)
        lx = np.array([self.l[0], self.l[1], self.l[2] - self.b_x_m, 0.0])
        ly = np.array([self.l[0], self.l[1], self.l[2] - self.b_y_m, 0.0])
        Jb = np.stack([lx * np.cos(qf), ly * np.sin(qf)], axis=-2)
        return self._cols(Jb)

    def chair_forces(self, q, F_bx, F_by) -> np.ndarray:
        """Q = J_b^T [F_bx, F_by] (eq. 3.2), (..., n) [N m].

        ``F_bx``, ``F_by`` [N]: chair reaction on the body (x forward, y up),
        scalars or arrays broadcastable to the leading shape of ``q``.
        """
        Jb = self.chair_jacobian(q)
        fx, fy = _as_float(F_bx), _as_float(F_by)
        return Jb[..., 0, :] * fx[..., None] + Jb[..., 1, :] * fy[..., None]

    def inverse_dynamics(self, q, dq, ddq, F_bx=0.0, F_by=0.0) -> np.ndarray:
        """Gamma = A q'' + b - g - Q (eq. 2.14), (..., n) [N m], both sides together."""
        ddq = self._check(ddq, "ddq")
        A = self.mass_matrix(q)
        return (
            np.einsum("...ij,...j->...i", A, ddq)
            + self.bias_forces(q, dq)
            - self.gravity_forces(q)
            - self.chair_forces(q, F_bx, F_by)
        )

    def forward_dynamics(self, q, dq, Gamma, F_bx=0.0, F_by=0.0) -> np.ndarray:
        """q'' = A^-1 (Gamma - b + g + Q) (eq. 2.15), (..., n) [rad/s^2]."""
        Gamma = self._check(Gamma, "Gamma")
        rhs = Gamma - self.bias_forces(q, dq) + self.gravity_forces(q)
        rhs = rhs + self.chair_forces(q, F_bx, F_by)
        A = self.mass_matrix(q)
        return np.linalg.solve(A, rhs[..., None])[..., 0]

    # ------------------------------------------------------------------ kinematics
    def joint_positions(self, q) -> np.ndarray:
        """Toe, ankle, knee, hip, head positions in K0, (..., 5, 2) [m]."""
        qf = self.full_q(q)
        seg = self.l[:, None] * np.stack([np.sin(qf), -np.cos(qf)], axis=-1)
        pos = np.cumsum(seg, axis=-2)
        zero = np.zeros(pos.shape[:-2] + (1, 2))
        return np.concatenate([zero, pos], axis=-2)

    def segment_com(self, q) -> np.ndarray:
        """Centres of mass of the four links in K0, (..., 4, 2) [m]."""
        qf = self.full_q(q)
        pos = self.joint_positions(q)
        u = np.stack([np.sin(qf), -np.cos(qf)], axis=-1)
        w = np.stack([-np.cos(qf), -np.sin(qf)], axis=-1)  # u turned clockwise: anterior
        return pos[..., :4, :] + self.s[:, None] * u + self.p[:, None] * w

    def segment_com_velocity(self, q, dq) -> np.ndarray:
        """Velocities of the link centres of mass, (..., 4, 2) [m/s] (segment kinematics)."""
        qf, dqf = self.full_q(q), self.full_dq(dq)
        w = np.stack([np.cos(qf), np.sin(qf)], axis=-1) * dqf[..., None]  # d/dt of (sin, -cos)
        dperp = np.stack([np.sin(qf), -np.cos(qf)], axis=-1) * dqf[..., None]  # of (-cos, -sin)
        joint_v = np.cumsum(self.l[:, None] * w, axis=-2)
        lower_v = np.concatenate([np.zeros(joint_v.shape[:-2] + (1, 2)), joint_v[..., :3, :]], -2)
        return lower_v + self.s[:, None] * w + self.p[:, None] * dperp

    def _unit_accelerations(self, q, dq, ddq) -> tuple[np.ndarray, np.ndarray]:
        """Second time derivatives of u_i = (sin, -cos) and w_i = (-cos, -sin), (..., 4, 2)."""
        qf, dqf = self.full_q(q), self.full_dq(dq)
        ddqf = self.full_dq(self._check(ddq, "ddq"))
        u = np.stack([np.sin(qf), -np.cos(qf)], axis=-1)
        du = np.stack([np.cos(qf), np.sin(qf)], axis=-1)  # d u / d phi = -w
        acc_u = ddqf[..., None] * du - (dqf**2)[..., None] * u
        acc_w = ddqf[..., None] * u + (dqf**2)[..., None] * du
        return acc_u, acc_w

    def joint_accelerations(self, q, dq, ddq) -> np.ndarray:
        """Accelerations of toe, ankle, knee, hip, head, (..., 5, 2) [m/s^2]."""
        acc_u, _ = self._unit_accelerations(q, dq, ddq)
        acc = np.cumsum(self.l[:, None] * acc_u, axis=-2)
        return np.concatenate([np.zeros(acc.shape[:-2] + (1, 2)), acc], axis=-2)

    def segment_com_acceleration(self, q, dq, ddq) -> np.ndarray:
        """Accelerations of the link centres of mass, (..., 4, 2) [m/s^2]."""
        acc_u, acc_w = self._unit_accelerations(q, dq, ddq)
        lower = self.joint_accelerations(q, dq, ddq)[..., :4, :]
        return lower + self.s[:, None] * acc_u + self.p[:, None] * acc_w

    def com(self, q) -> np.ndarray:
        """Whole-body centre of mass in K0, (..., 2) [m]."""
        return np.einsum("k,...kd->...d", self.m, self.segment_com(q)) / self.total_mass_kg

    def com_jacobian(self, q) -> np.ndarray:
        """d com / dq, (..., 2, n) [m/rad]."""
        qf = self.full_q(q)
        k, h = self._G / self.total_mass_kg, self._H / self.total_mass_kg
        c, sn = np.cos(qf), np.sin(qf)
        Jc = np.stack([k * c + h * sn, k * sn - h * c], axis=-2)
        return self._cols(Jc)

    def com_velocity(self, q, dq) -> np.ndarray:
        """Whole-body centre-of-mass velocity, (..., 2) [m/s]."""
        dq = self._check(dq, "dq")
        return np.einsum("...ij,...j->...i", self.com_jacobian(q), dq)

    def com_acceleration(self, q, dq, ddq) -> np.ndarray:
        """Whole-body centre-of-mass acceleration, (..., 2) [m/s^2].

        Whole-body check: total external force on the body = M (a_com - g_vec).
        """
        ddq = self._check(ddq, "ddq")
        qf, dqf = self.full_q(q), self.full_dq(dq)
        k, h = self._G / self.total_mass_kg, self._H / self.total_mass_kg
        c, sn = np.cos(qf), np.sin(qf)
        bias = np.stack(
            [((h * c - k * sn) * dqf**2).sum(-1), ((k * c + h * sn) * dqf**2).sum(-1)], axis=-1
        )
        return np.einsum("...ij,...j->...i", self.com_jacobian(q), ddq) + bias

    def whole_body_external_force(self, q, dq, ddq) -> np.ndarray:
        """Total external force on the body other than gravity, M (a_com - g_vec), (..., 2) [N].

        Equals the toe-joint (floor) reaction plus the chair force; the basis of
        the whole-body residual check of inverse dynamics.
        """
        g_vec = np.array([0.0, -self.g_m_s2])
        return self.total_mass_kg * (self.com_acceleration(q, dq, ddq) - g_vec)

    def head_pose(self, q) -> np.ndarray:
        """End-effector pose (x_head, y_head, phi4), (..., 3) [m, m, rad]."""
        qf = self.full_q(q)
        x = (self.l * np.sin(qf)).sum(-1)
        y = -(self.l * np.cos(qf)).sum(-1)
        return np.stack([x, y, qf[..., 3]], axis=-1)

    def relative_angles(self, q) -> np.ndarray:
        """Joint angles (toe, ankle, knee, hip) = (phi1, phi2-phi1, phi3-phi2, phi4-phi3), (..., 4).

        For display only; the model works in absolute angles.
        """
        qf = self.full_q(q)
        return np.concatenate([qf[..., :1], np.diff(qf, axis=-1)], axis=-1)

    @staticmethod
    def _rows(approach: str) -> list[int]:
        if approach == "one":
            return [0, 1, 2]
        if approach == "two":
            return [1, 2]
        raise ValueError(f"approach must be 'one' or 'two', got {approach!r}")

    def task_jacobian(self, q, approach: Approach = "one") -> np.ndarray:
        """Task Jacobian J_t1 (eq. 5.2, rows x, y, phi4) or J_t2 (eq. 5.3, rows y, phi4).

        Shape (..., 3, n) or (..., 2, n).
        """
        rows = self._rows(approach)
        qf = self.full_q(q)
        e4 = np.broadcast_to(np.array([0.0, 0.0, 0.0, 1.0]), qf.shape)
        Jt = np.stack([self.l * np.cos(qf), self.l * np.sin(qf), e4], axis=-2)
        return self._cols(Jt[..., rows, :])

    def task_jacobian_dot(self, q, dq, approach: Approach = "one") -> np.ndarray:
        """Analytic time derivative of the task Jacobian, same shape as ``task_jacobian``."""
        rows = self._rows(approach)
        qf, dqf = self.full_q(q), self.full_dq(dq)
        z = np.zeros(qf.shape)
        Jd = np.stack([-self.l * np.sin(qf) * dqf, self.l * np.cos(qf) * dqf, z], axis=-2)
        return self._cols(Jd[..., rows, :])

    def task_bias(self, q, dq, approach: Approach = "one") -> np.ndarray:
        """J-dot q-dot (exact), (..., 3) or (..., 2) [m/s^2, rad/s^2]."""
        rows = self._rows(approach)
        qf, dqf = self.full_q(q), self.full_dq(dq)
        w2 = self.l * dqf**2
        full = np.stack(
            [-(w2 * np.sin(qf)).sum(-1), (w2 * np.cos(qf)).sum(-1), np.zeros(qf.shape[:-1])],
            axis=-1,
        )
        return full[..., rows]

    def posture_jacobian(self) -> np.ndarray:
        """Posture Jacobian J_p = [1 0 0 0] (eq. 4.34), shape (1, 4); its J-dot is zero.

        Not defined for the fixed-foot variant (the foot angle is not a coordinate).
        """
        if self.fixed_phi1_rad is not None:
            raise ValueError("the fixed-foot model has no posture coordinate (phi1 is fixed)")
        return np.array([[1.0, 0.0, 0.0, 0.0]])

    # ------------------------------------------------------------------ torques, energy
    def joint_torques(self, Gamma) -> np.ndarray:
        """Physical joint torques (hip, knee, ankle, toe) from Gamma, both sides, (..., 4) [N m].

        ``tau_j`` is the torque the joint exerts on the link above it,
        counter-clockwise positive (x forward, y up); the link below receives
        ``-tau_j``. By virtual work ``Gamma_i = tau_i - tau_{i+1}``, so
        ``tau_hip = Gamma4``, ``tau_knee = Gamma3 + Gamma4``,
        ``tau_ankle = Gamma2 + Gamma3 + Gamma4``, ``tau_toe = sum Gamma``.
        For the fixed-foot model Gamma is (Gamma2, Gamma3, Gamma4) and the
        result is (hip, knee, ankle), shape (..., 3).
        Multiply by ``EXTENSION_SIGN[:n]`` for extension-positive values
        (see :meth:`joint_torques_extension_positive`).
        """
        Gamma = self._check(Gamma, "Gamma")
        return np.cumsum(Gamma[..., ::-1], axis=-1)

    def joint_torques_per_side(self, Gamma) -> np.ndarray:
        """Per-side joint torques (hip, knee, ankle, toe) = joint_torques / 2, [N m].

        Legs and feet are doubled (thesis 3.2.1) and the HAT rests on two hips,
        so each side carries half of every joint torque.
        """
        return 0.5 * self.joint_torques(Gamma)

    def joint_torques_extension_positive(
        self,
        Gamma,
        *,
        per_side: bool = True,
        ankle: Literal["plantarflexion", "dorsiflexion"] = "plantarflexion",
    ) -> np.ndarray:
        """Anatomically signed joint torques (hip, knee, ankle, toe) [N m].

        Signs (x forward, y up, counter-clockwise ``tau`` on the upper link):
        hip extension = +tau_hip, knee extension = -tau_knee, ankle
        plantarflexion = +tau_ankle (``ankle="dorsiflexion"``: -tau_ankle, the
        sign of the thesis's fig. 5.8 labels), toe = +tau_toe (positive presses
        the heel down / lowers the ankle). Per side (``/2``) unless ``per_side=False``.
        For the fixed-foot model the toe column is absent.
        """
        if ankle not in ("plantarflexion", "dorsiflexion"):
            raise ValueError(f"ankle must be 'plantarflexion' or 'dorsiflexion', got {ankle!r}")
        tau = self.joint_torques_per_side(Gamma) if per_side else self.joint_torques(Gamma)
        sign = EXTENSION_SIGN.copy()
        if ankle == "dorsiflexion":
            sign[2] = -1.0
        return tau * sign[: tau.shape[-1]]

    def kinetic_energy(self, q, dq) -> np.ndarray:
        """Kinetic energy from the segment kinematics (not from A), (...) [J]."""
        v = self.segment_com_velocity(q, dq)
        dqf = self.full_dq(dq)
        return 0.5 * (self.m * (v**2).sum(-1)).sum(-1) + 0.5 * (self.J * dqf**2).sum(-1)

    def potential_energy(self, q) -> np.ndarray:
        """Gravitational potential energy sum m_k g y_k (zero at floor level), (...) [J]."""
        return self.g_m_s2 * np.einsum("k,...k->...", self.m, self.segment_com(q)[..., 1])

    def total_energy(self, q, dq) -> np.ndarray:
        return self.kinetic_energy(q, dq) + self.potential_energy(q)
