"""Analytic operational-space controller for the sit-to-stand task (thesis 4.4-4.5, 5).

The controller maps the state (q, dq) and the desired task motion to joint
accelerations (eq. 4.24 / 5.1) and generalised forces (eq. 4.25):

* task law (eq. 4.19): ``ddx_t* = ddx_des + Xi (dx_des - dx) + K (x_des - x)``
  with diagonal gains, ``x = (x, y, phi4)`` for approach one (eq. 5.2) or
  ``(y, phi4)`` for approach two (eq. 5.3);
* posture law (eq. 4.30): ``ddphi_p* = -xi_p dphi1 + k_p (phi1_des - phi1)``
  on the foot angle, ``J_p = [1, 0, 0, 0]`` (eq. 4.34), ``dJ_p = 0``;
* task pseudo-inverse inertia-weighted (eq. 4.28) or W-weighted (eq. 4.29);
* posture pseudo-inverse ``none``, ``inertia`` (eq. 4.31), ``moore_penrose``
  (eq. 4.32 with W = I) or a tuned ``general`` vector (eq. 4.33);
* null-space projector ``P = N N^T`` from an orthonormal basis N of the null
  space of J_t (eq. 4.17), in closed form from signed 3x3 minors for the
  four-link tasks (``null_space_basis``; scipy's SVD ``null_space`` otherwise);
* ``ddq = J_t^+ r + P (ddq_p* - J_t^+ r)`` with ``r = ddx_t* - dJ_t dq``
  (eq. 4.24, 5.1), and ``Gamma = A ddq + b - g - Q`` (eq. 4.25).

"none" means no correction term at all: ``ddq = J_t^+ r`` (eq. 4.14 with
ddq_corr = 0), the thesis's "without any posture control".

For the fixed-foot triple pendulum (approach ``triple``) J_t is square, the
null space is empty and the posture term vanishes.

References
----------
Thesis chapter 4 (eq. 4.13-4.34), chapter 5 (eq. 5.1-5.3, Tables 5.1-5.2),
appendix E (dynamic consistency).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.linalg

from sts_pipeline.cache_load import cached_njit
from sts_pipeline.control.settings import OscSettings

# Rank threshold: a task Jacobian whose smallest singular value falls below this
# fraction of its largest is treated as singular.
SINGULAR_RTOL = 1e-8
# Singularity-robust inverse of the square (triple-pendulum) task Jacobian: damped least
# squares J^T (J J^T + lambda^2 I)^-1 with lambda^2 = DLS_LAMBDA_MAX^2 (1 - (s_min/DLS_EPS)^2)
# only while the smallest singular value s_min < DLS_EPS (Nakamura-Hanafusa / Maciejewski);
# exact inverse otherwise. Needed where the measured head path leaves the fixed-foot leg's
# reach (docs/osc.md).
DLS_EPS = 0.01
DLS_LAMBDA_MAX = 0.01


class SingularConfigurationError(ArithmeticError):
    """The task Jacobian (or J A^-1 J^T) lost rank: the task cannot be inverted."""


# --------------------------------------------------------------------------- linear algebra


def weighted_pseudo_inverse(
    J: np.ndarray, W: np.ndarray, *, W_inv: np.ndarray | None = None
) -> np.ndarray:
    """Right pseudo-inverse ``W^-1 J^T (J W^-1 J^T)^-1`` (eq. 4.28 with W = A, 4.29).

    Parameters
    ----------
    J : Jacobian, shape (m, n), full row rank
    W : symmetric positive definite weight, shape (n, n)
    W_inv : W^-1 when the caller has it already (saves a solve), else None

    Returns
    -------
    J^+ : shape (n, m), with ``J J^+ = I``.
    """
    WinvJt = np.linalg.solve(W, J.T) if W_inv is None else W_inv @ J.T
    M_inv, s_min, s_max = _symmetric_inverse(J @ WinvJt)
    _check_rank(s_min, s_max)
    return WinvJt @ M_inv


def task_pseudo_inverse(
    J: np.ndarray, A: np.ndarray, settings: OscSettings, *, A_inv: np.ndarray | None = None
) -> np.ndarray:
    """The task pseudo-inverse of eq. 4.28 (inertia) or eq. 4.29 (weighted).

    ``A_inv``: A^-1 when the caller has it already (eq. 4.28 then needs no solve).
    """
    if J.shape[0] == J.shape[1]:  # triple pendulum: not redundant, J^+ = J^-1
        return square_task_inverse(J)
    if settings.task_inverse == "inertia":
        return weighted_pseudo_inverse(J, A, W_inv=A_inv)
    w = np.ones(J.shape[1]) if settings.task_weights is None else np.asarray(settings.task_weights)
    return weighted_pseudo_inverse(J, np.diag(w), W_inv=np.diag(1.0 / w))


def dls_damping(s_min: float) -> float:
    """lambda^2 of the singularity-robust inverse for the smallest singular value s_min."""
    if s_min >= DLS_EPS:
        return 0.0
    return DLS_LAMBDA_MAX**2 * (1.0 - (s_min / DLS_EPS) ** 2)


def square_task_inverse(J: np.ndarray) -> np.ndarray:
    """J^-1 of the square (triple-pendulum) task Jacobian, damped near a singularity.

    ``J^T (J J^T + lambda^2 I)^-1`` with ``lambda^2 = dls_damping(s_min(J))``: equal
    to J^-1 while s_min >= DLS_EPS.
    """
    s_min = np.linalg.svd(J, compute_uv=False)[-1]
    lam2 = dls_damping(s_min)
    if not np.isfinite(s_min) or (lam2 == 0.0 and s_min <= 0.0):
        raise SingularConfigurationError("singular task Jacobian")
    return J.T @ np.linalg.inv(J @ J.T + lam2 * np.eye(J.shape[0]))


def posture_jacobian(n: int = 4) -> np.ndarray:
    """J_p = [1, 0, 0, 0] (eq. 4.34): the posture task is the foot angle phi1."""
    Jp = np.zeros((1, n))
    Jp[0, 0] = 1.0
    return Jp


def posture_pseudo_inverse(
    A: np.ndarray, settings: OscSettings, *, A_inv: np.ndarray | None = None
) -> np.ndarray:
    """Posture pseudo-inverse J_p^+ as a vector of shape (n,).

    ``inertia``: ``A^-1 J_p^T (J_p A^-1 J_p^T)^-1`` (eq. 4.31), i.e. the first
    column of A^-1 divided by its first entry (``A_inv``: A^-1 if the caller has
    it, else one solve); ``moore_penrose``: ``e_1`` (eq. 4.32 with W = I);
    ``general``: the tuned vector (eq. 4.33); ``none``: 0.
    """
    return _POSTURE_INVERSES[settings.posture](A, settings, A_inv)


def _inertia_inverse(A: np.ndarray, settings: OscSettings, A_inv: np.ndarray | None):
    # A^-1 J_p^T (J_p A^-1 J_p^T)^-1 with J_p = e1: the first column of A^-1 over its top
    u = np.linalg.solve(A, posture_jacobian(A.shape[0])[0]) if A_inv is None else A_inv[:, 0]
    return u / u[0]


#: the dispatch: one J_p^+ per ``control.registry`` posture (a test holds the keys to it)
_POSTURE_INVERSES: dict[str, Callable[..., np.ndarray]] = {
    "none": lambda A, settings, A_inv: np.zeros(A.shape[0]),
    "inertia": _inertia_inverse,
    "moore_penrose": lambda A, settings, A_inv: posture_jacobian(A.shape[0])[0].copy(),
    "general": lambda A, settings, A_inv: np.asarray(settings.general_inverse, dtype=float),
}


@cached_njit  # njit(cache=True), loaded lean (sts_pipeline/cache_load.py)
def _cross4(a, b, c):
    """The vector of R^4 orthogonal to a, b and c (generalised cross product).

    Component j is the cofactor of x_j in det[a; b; c; x], i.e. the signed 3x3
    minor of [a; b; c] without column j, so ``x . cross4(a, b, c) = det[a; b; c; x]``
    vanishes for x = a, b, c; its norm is the 3-volume spanned by a, b, c.
    """
    out = np.empty(4)
    for j in range(4):
        i0 = 1 if j == 0 else 0
        i1 = 2 if j <= 1 else 1
        i2 = 3 if j <= 2 else 2
        minor = (
            a[i0] * (b[i1] * c[i2] - b[i2] * c[i1])
            - a[i1] * (b[i0] * c[i2] - b[i2] * c[i0])
            + a[i2] * (b[i0] * c[i1] - b[i1] * c[i0])
        )
        out[j] = minor if j % 2 == 1 else -minor
    return out


@cached_njit
def _null_space_basis_4(J, rtol):
    """Orthonormal null-space basis of a (3, 4) or (2, 4) J in closed form.

    m = 3: the one null vector is ``cross4(j1, j2, j3)``. m = 2: the first basis
    vector is ``cross4(j1, j2, e_k)`` for the unit axis e_k farthest from the row
    space (the largest such vector), the second ``cross4(j1, j2, n_1)``, orthogonal
    to both rows and to n_1. Returns (N, ok); ok is False when a vector's norm is
    below ``rtol`` times the product of the row norms (J numerically rank-deficient).
    """
    m = J.shape[0]
    N = np.zeros((4, 4 - m))
    scale = 1.0
    for a in range(m):
        scale *= np.sqrt(np.sum(J[a] * J[a]))
    if m == 3:
        v = _cross4(J[0], J[1], J[2])
        norm = np.sqrt(np.sum(v * v))
        if not norm > rtol * scale:
            return N, False
        N[:, 0] = v / norm
        return N, True
    e = np.zeros(4)
    v1 = np.zeros(4)
    best = -1.0
    for k in range(4):
        e[:] = 0.0
        e[k] = 1.0
        v = _cross4(J[0], J[1], e)
        norm = np.sqrt(np.sum(v * v))
        if norm > best:
            best = norm
            v1 = v
    if not best > rtol * scale:
        return N, False
    n1 = v1 / best
    v2 = _cross4(J[0], J[1], n1)
    N[:, 0] = n1
    N[:, 1] = v2 / np.sqrt(np.sum(v2 * v2))  # |v2| = area(j1, j2) >= best
    return N, True


def null_space_basis(J: np.ndarray) -> np.ndarray:
    """Orthonormal basis N of the null space of J, shape (n, n - rank J) (eq. 4.17).

    For the four-link tasks (J of shape (3, 4) or (2, 4), full row rank) in
    closed form from generalised cross products (signed 3x3 minors,
    ``_null_space_basis_4``); otherwise, or when J is numerically rank-deficient,
    from the SVD (``scipy.linalg.null_space``). The basis differs between the
    two (sign, rotation within N(J)); the projector N N^T does not
    (tests/control/test_osc.py compares them).
    """
    if J.ndim == 2 and J.shape[1] == 4 and J.shape[0] in (2, 3):
        N, ok = _null_space_basis_4(np.asarray(J, dtype=float), SINGULAR_RTOL)
        if ok:
            return N
    return scipy.linalg.null_space(J)


def null_space_projector(J: np.ndarray) -> np.ndarray:
    """P = N N^T with N an orthonormal basis of the null space of J (eq. 4.17).

    N from ``null_space_basis``; P is the orthogonal projector
    ``I - J^T (J J^T)^-1 J`` onto N(J). Returns zeros when N(J) = {0}.
    """
    N = null_space_basis(J)
    return N @ N.T


@cached_njit
def _symmetric_inverse(M):
    """(M^-1, smallest, largest eigenvalue) of a small symmetric M.

    LAPACK through numba: one call instead of numpy's eigvalsh + inv, whose
    per-call overhead dominates at this size. All NaN for a non-finite M; M^-1
    NaN when M is not positive definite (the caller raises, ``_check_rank``).
    """
    n = M.shape[0]
    if not np.all(np.isfinite(M)):
        return np.full((n, n), np.nan), np.nan, np.nan
    s = np.linalg.eigvalsh(M)
    if not s[0] > 0.0:
        return np.full((n, n), np.nan), s[0], s[-1]
    return np.linalg.inv(M), s[0], s[-1]


@cached_njit
def _mass_matrix_inverse(A):
    """A^-1 of the (positive definite) mass matrix; NaN for a non-finite A (LAPACK via numba)."""
    if not np.all(np.isfinite(A)):
        return np.full(A.shape, np.nan)
    return np.linalg.inv(A)


def _check_rank(s_min: float, s_max: float) -> None:
    """Raise for a (numerically) singular M = J W^-1 J^T from its eigenvalue range."""
    if not s_min > SINGULAR_RTOL**2 * s_max:  # also true for any NaN or infinite eigenvalue
        raise SingularConfigurationError(
            "singular task Jacobian (condition number of J W^-1 J^T "
            f"{s_max / max(s_min, 1e-300):.3g})"
        )


# --------------------------------------------------------------------------- control laws


def task_acceleration(
    x_des: np.ndarray,
    dx_des: np.ndarray,
    ddx_des: np.ndarray,
    x: np.ndarray,
    dx: np.ndarray,
    K: np.ndarray,
    Xi: np.ndarray,
) -> np.ndarray:
    """Operational-space task law, thesis eq. (4.19) with diagonal gains K, Xi (vectors)."""
    return ddx_des + Xi * (dx_des - dx) + K * (x_des - x)


def posture_acceleration(phi1: float, dphi1: float, settings: OscSettings) -> float:
    """Scalar posture law on the foot angle, thesis eq. (4.30)."""
    return -settings.xi_posture_1_s * dphi1 + settings.k_posture_1_s2 * (
        settings.phi1_des_rad - phi1
    )


@dataclass(frozen=True, kw_only=True)
class OscTerms:
    """One evaluation of the controller at a state.

    Attributes
    ----------
    ddq : commanded joint accelerations (eq. 4.24) [rad/s^2]
    ddq_task : J_t^+ r, the task part [rad/s^2]
    ddq_posture : P (ddq_p* - J_t^+ r), the posture part (eq. 5.1) [rad/s^2]
    ddx_star : task law output ddx_t* (eq. 4.19)
    ddq_p_star : J_p^+ ddx_p* (eq. 4.22) [rad/s^2]
    r : ddx_t* - dJ_t dq, the acceleration the task demands of J ddq
    P : null-space projector N N^T, shape (n, n)
    Jt : task Jacobian
    """

    ddq: np.ndarray
    ddq_task: np.ndarray
    ddq_posture: np.ndarray
    ddx_star: np.ndarray
    ddq_p_star: np.ndarray
    r: np.ndarray
    P: np.ndarray
    Jt: np.ndarray = field(repr=False)


def osc_accelerations(
    *,
    A: np.ndarray,
    Jt: np.ndarray,
    Jt_dot_dq: np.ndarray,
    x: np.ndarray,
    x_des: np.ndarray,
    dx_des: np.ndarray,
    ddx_des: np.ndarray,
    dq: np.ndarray,
    phi1: float,
    settings: OscSettings,
    A_inv: np.ndarray | None = None,
) -> OscTerms:
    """Joint accelerations of the operational-space controller, eq. (4.24) / (5.1).

    Parameters
    ----------
    A : mass matrix at q, shape (n, n)
    Jt : task Jacobian at q, shape (m, n) (eq. 5.2 / 5.3)
    Jt_dot_dq : dJ_t/dt dq, shape (m,)
    x : actual task coordinates, shape (m,)
    x_des, dx_des, ddx_des : desired task motion, shape (m,)
    dq : joint rates, shape (n,) [rad/s]
    phi1 : foot angle (posture coordinate) [rad]; ignored for the triple pendulum
    settings : gains and pseudo-inverse choices
    A_inv : A^-1 when the caller has it already, else None (inverted here when needed)
    """
    dx = Jt @ dq
    ddx_star = task_acceleration(
        x_des, dx_des, ddx_des, x, dx, settings.k_task_vector, settings.xi_task_vector
    )
    r = ddx_star - Jt_dot_dq
    n = A.shape[0]
    redundant = n > Jt.shape[0]
    # A^-1 once for the inertia-weighted task and posture inverses (eq. 4.28, 4.31)
    if A_inv is None and redundant:
        A_inv = _mass_matrix_inverse(A)
    Jt_pinv = task_pseudo_inverse(Jt, A, settings, A_inv=A_inv)
    ddq_task = Jt_pinv @ r
    if settings.posture == "none" or not redundant:
        P = np.zeros((n, n))
        ddq_p_star = np.zeros(n)
        ddq_posture = np.zeros(n)
    else:
        P = null_space_projector(Jt)
        ddx_p_star = posture_acceleration(phi1, dq[0], settings)
        # J_p^+ (ddx_p* - dJ_p dq) with dJ_p = 0 (J_p constant, eq. 4.34)
        ddq_p_star = posture_pseudo_inverse(A, settings, A_inv=A_inv) * ddx_p_star
        ddq_posture = P @ (ddq_p_star - ddq_task)
    return OscTerms(
        ddq=ddq_task + ddq_posture,
        ddq_task=ddq_task,
        ddq_posture=ddq_posture,
        ddx_star=ddx_star,
        ddq_p_star=ddq_p_star,
        r=r,
        P=P,
        Jt=Jt,
    )


def osc_torques(
    *, A: np.ndarray, b: np.ndarray, g: np.ndarray, Q: np.ndarray, ddq: np.ndarray
) -> np.ndarray:
    """Generalised forces of eq. (4.25): ``Gamma = A ddq + b - g - Q``.

    Gamma_task + Gamma_posture of eq. 4.25 sum to this with ddq from eq. 4.24.
    """
    return A @ ddq + b - g - Q


# --------------------------------------------------------------------------- bound controller


@dataclass(frozen=True, kw_only=True)
class AnalyticController:
    """The analytic controller bound to a model, a task reference and a contact law.

    Attributes
    ----------
    model : FourLinkModel, or its fixed-foot variant for approach "triple"
    reference : TaskReference (task rows as ``settings.task_rows``)
    settings : OscSettings
    contact : chair-contact law with ``.forces(model, q, dq) -> (F_bx, F_by)``, or None
    """

    model: object
    reference: object
    settings: OscSettings
    contact: object | None = None

    @cached_property
    def _params(self) -> np.ndarray:
        """The model's numba parameter vector (built once)."""
        return np.asarray(self.model.params, dtype=float)

    @cached_property
    def _rows(self) -> slice:
        """The task rows of head_pose as a slice (``task_rows`` are consecutive)."""
        rows = self.settings.task_rows
        return slice(rows[0], rows[-1] + 1)

    @cached_property
    def _chair_force(self) -> Callable[[np.ndarray, np.ndarray], tuple[float, float]]:
        """(q, dq) -> (F_bx, F_by) at one state [N]: the law's one-state form if it has one."""
        if self.contact is None:
            return lambda q, dq: (0.0, 0.0)
        if hasattr(self.contact, "state_law"):
            return self.contact.state_law(self.model)
        return lambda q, dq: self.contact.forces(self.model, q, dq)

    def _dynamics(self, q: np.ndarray, dq: np.ndarray):
        """A, b, g, J_b and the task rows of J_t, dJ_t dq, head pose at one state.

        From the model core's numba kernel (one call instead of six numpy evaluations).
        """
        from sts_pipeline.model.kernels import dynamics_terms, head_pose  # numba: on first use

        A, b, g, Jb, Jt3, Jd3 = dynamics_terms(self._params, q, dq)
        rows = self._rows
        return A, b, g, Jb, Jt3[rows], Jd3[rows], head_pose(self._params, q)[rows]

    def terms(self, t: float, q: np.ndarray, dq: np.ndarray) -> OscTerms:
        """Controller terms at time t and state (q, dq) (eq. 4.19, 4.24, 4.30)."""
        q, dq = np.asarray(q, float), np.asarray(dq, float)
        A, _, _, _, Jt, Jd, x = self._dynamics(q, dq)
        return self._terms(t, q, dq, A, Jt, Jd, x)

    def _terms(self, t, q, dq, A, Jt, Jd, x, A_inv=None) -> OscTerms:
        x_des, dx_des, ddx_des = self.reference.task(t)
        return osc_accelerations(
            A=A, Jt=Jt, Jt_dot_dq=Jd, x=x, x_des=x_des, dx_des=dx_des, ddx_des=ddx_des,
            dq=dq, phi1=q[0], settings=self.settings, A_inv=A_inv,
        )  # fmt: skip

    def accelerations(self, t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Commanded joint accelerations ddq (eq. 4.24) [rad/s^2]."""
        return self.terms(t, q, dq).ddq

    def _closed_loop(self, t: float, q: np.ndarray, dq: np.ndarray):
        """Gamma of eq. 4.25 and the plant terms A^-1, b, g, Q at one state.

        A (and A^-1), b, g, J_b and the chair force (Q = J_b^T F_b, eq. 3.2) are
        evaluated once and shared by controller and plant.
        """
        q, dq = np.asarray(q, float), np.asarray(dq, float)
        A, b, g, Jb, Jt, Jd, x = self._dynamics(q, dq)
        A_inv = _mass_matrix_inverse(A)
        F_bx, F_by = self._chair_force(q, dq)
        Q = Jb[0] * F_bx + Jb[1] * F_by
        ddq = self._terms(t, q, dq, A, Jt, Jd, x, A_inv).ddq
        return osc_torques(A=A, b=b, g=g, Q=Q, ddq=ddq), A_inv, b, g, Q

    def torques(self, t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Generalised forces Gamma of eq. 4.25 with the modelled chair force [N m]."""
        return self._closed_loop(t, q, dq)[0]

    def closed_loop_accelerations(self, t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """One closed-loop step: Gamma of eq. 4.25, then the plant's forward dynamics.

        ``A^-1 (Gamma - b + g + Q)`` (eq. 2.15) with the chair force of the contact law
        at (q, dq).
        """
        gamma, A_inv, b, g, Q = self._closed_loop(t, q, dq)
        return A_inv @ (gamma - b + g + Q)
