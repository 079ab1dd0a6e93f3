"""QP operational-space controller (cvxpy + Clarabel), strict task/posture priority.

Each control step solves for the joint accelerations ddq and the generalised
forces Gamma (both sides, conjugate to phi_i) with the equations of motion as
equality constraints, ``A ddq + b - g - Q = Gamma`` (eq. 2.14 with the
modelled chair force), and optional bounds:

* joint torques per side, ``|tau_j| <= limit_j`` for hip, knee, ankle, with
  ``tau = T Gamma`` the cumulative-sum map of ``FourLinkModel.joint_torques_per_side``
  (symmetric bounds: the Schultz et al. strengths of thesis 5.1 are used for
  both directions);
* joint angles (toe phi1, ankle phi2-phi1, knee phi3-phi2, hip phi4-phi3): the
  angles predicted ``horizon`` ahead with the commanded acceleration,
  ``D (q + h dq + h^2/2 ddq)``, stay inside [lo, hi].

Strict priority, hierarchical (two QPs, solved only when needed):

1. level 2 first, assuming the task is feasible: ``min ||ddq - ddq_p*||^2``
   s.t. ``J_t ddq = r + w`` (w = 0), equations of motion, bounds.
   (For posture "none": ``min ||L^T ddq||^2`` with ``W = L L^T`` the task weight,
   the QP form of ``ddq = J_t^+ r``.)
2. if that is infeasible (a bound keeps the task from being met): level 1
   ``min ||J_t ddq - r||^2`` s.t. equations of motion and bounds gives the best
   achievable task residual w*; level 2 is re-solved with ``w = w*``, so the
   posture objective only uses what the task leaves free.

With inactive bounds level 2 equals the analytic controller: the minimiser of
``||ddq - ddq_p*||^2`` on ``{J ddq = r}`` is ``J^# r + (I - J^# J) ddq_p*``
(J^# Moore-Penrose), which is eq. 4.24 with the orthonormal projector
``P = N N^T = I - J^# J`` whatever the task pseudo-inverse (docs/osc.md).

Both problems are built once with cvxpy Parameters (``is_dpp()`` asserted) and
re-solved every step; the status is checked every step.
"""

from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from sts_pipeline.control.osc import (
    OscSettings,
    SingularConfigurationError,
    posture_acceleration,
    posture_pseudo_inverse,
    task_acceleration,
)
from sts_pipeline.errors import SimulationError

log = logging.getLogger(__name__)

_OK = ("optimal",)
_OK_INACCURATE = ("optimal_inaccurate",)
_INFEASIBLE = ("infeasible", "infeasible_inaccurate")
CLARABEL_OPTIONS = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}


@dataclass(frozen=True, kw_only=True)
class QpSettings:
    """QP controller options.

    Attributes
    ----------
    control_rate_hz : zero-order-hold rate [Hz]
    torque_limits_Nm_per_side : (hip, knee, ankle) bounds on |tau| per side [N m], or None;
        a non-finite entry leaves that joint unbounded
    angle_limits_rad : ((lo, hi) for toe phi1, ankle, knee, hip joint angles) [rad], or None;
        a non-finite pair leaves that joint free
    angle_horizon_s : look-ahead of the joint-angle limits [s]
    """

    control_rate_hz: float = 1000.0
    torque_limits_Nm_per_side: tuple[float, float, float] | None = None
    angle_limits_rad: tuple[tuple[float, float], ...] | None = None
    angle_horizon_s: float = 0.05


def torque_map(model) -> np.ndarray:
    """T with ``tau_per_side = T @ Gamma`` (rows hip, knee, ankle[, toe]), from the model."""
    n = model.n_dof
    return np.column_stack([model.joint_torques_per_side(e) for e in np.eye(n)])


def joint_angle_map(model) -> np.ndarray:
    """D with ``theta = D @ phi_full`` (toe phi1, ankle, knee, hip relative angles), (4, 4)."""
    full = model.without_fixed_foot() if model.fixed_foot else model
    return np.column_stack([full.relative_angles(e) for e in np.eye(4)])


@dataclass(kw_only=True)
class QpController:
    """QP controller bound to a model, a reference and a contact law (see module doc).

    ``torques(t, q, dq)`` is the control function of ``integrate_zoh``.
    """

    model: object
    reference: object
    settings: OscSettings
    contact: object | None
    qp: QpSettings
    _stats: dict = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        n = self.model.n_dof
        m = self.settings.task_dim
        self._n, self._m = n, m
        self._ddq = cp.Variable(n, name="ddq")
        self._gam = cp.Variable(n, name="Gamma")
        self._A = cp.Parameter((n, n), name="A")
        self._bias = cp.Parameter(n, name="b_minus_g_minus_Q")
        self._J = cp.Parameter((m, n), name="J_t")
        self._r = cp.Parameter(m, name="r")
        self._w = cp.Parameter(m, name="w_star")
        self._Wsec = cp.Parameter((n, n), name="L_T")
        self._c = cp.Parameter(n, name="c")
        base = [self._A @ self._ddq + self._bias == self._gam]
        self._T = torque_map(self.model)
        lim = self.qp.torque_limits_Nm_per_side
        self._bounded = np.zeros(0, dtype=int)
        if lim is not None:
            lim = np.asarray(lim, dtype=float)
            bounded = np.flatnonzero(np.isfinite(lim))  # a non-finite limit: unbounded joint
            self._bounded = bounded
            if bounded.size:
                Tb = self._T[bounded]
                base += [Tb @ self._gam <= lim[bounded], Tb @ self._gam >= -lim[bounded]]
        self._angles = False
        if self.qp.angle_limits_rad is not None:
            alim = np.asarray(self.qp.angle_limits_rad, dtype=float).reshape(4, 2)
            D = joint_angle_map(self.model)
            rows = [k for k in range(4) if np.isfinite(alim[k]).any()]
            if self.model.fixed_foot:
                rows = [k for k in rows if k != 0]  # the toe angle is fixed
            if rows:
                self._angles = True
                self._angle_rows = np.asarray(rows)
                self._alim = np.where(
                    np.isfinite(alim[rows]), alim[rows], np.sign(alim[rows]) * 1e3
                )
                self._D = D[rows]
                cols = slice(1, 4) if self.model.fixed_foot else slice(0, 4)
                h = self.qp.angle_horizon_s
                Dh = 0.5 * h**2 * self._D[:, cols]
                self._lo = cp.Parameter(len(rows), name="angle_lo")
                self._hi = cp.Parameter(len(rows), name="angle_hi")
                base += [Dh @ self._ddq >= self._lo, Dh @ self._ddq <= self._hi]
        task_eq = self._J @ self._ddq == self._r + self._w
        self._level2 = cp.Problem(
            cp.Minimize(cp.sum_squares(self._Wsec @ self._ddq - self._c)), [*base, task_eq]
        )
        self._level1 = cp.Problem(cp.Minimize(cp.sum_squares(self._J @ self._ddq - self._r)), base)
        assert self._level2.is_dpp() and self._level1.is_dpp()
        self._stats = {
            "n_steps": 0,
            "n_level1": 0,
            "n_level2_fallback": 0,
            "n_inaccurate": 0,
            "solve_time_s": 0.0,
            "max_iterations": 0,
            "max_task_residual": 0.0,
            "n_torque_bound_active": 0,
        }

    # ------------------------------------------------------------------ per step
    def _set_parameters(self, t: float, q: np.ndarray, dq: np.ndarray) -> None:
        s, mdl = self.settings, self.model
        A = np.asarray(mdl.mass_matrix(q))
        b, g = np.asarray(mdl.bias_forces(q, dq)), np.asarray(mdl.gravity_forces(q))
        if self.contact is None:
            Q = np.zeros(self._n)
        else:
            Q = np.asarray(mdl.chair_forces(q, *self.contact.forces(mdl, q, dq)))
        J = np.asarray(mdl.task_jacobian(q, s.model_approach))
        Jd = np.asarray(mdl.task_bias(q, dq, s.model_approach))
        x = np.asarray(mdl.head_pose(q))[list(s.task_rows)]
        x_des, dx_des, ddx_des = self.reference.task(t)
        K, Xi = np.asarray(s.k_task_1_s2), np.asarray(s.xi_task_1_s)
        sv = np.linalg.svd(J, compute_uv=False)
        if sv[-1] <= 1e-8 * sv[0]:
            raise SingularConfigurationError("singular task Jacobian")
        r = task_acceleration(x_des, dx_des, ddx_des, x, J @ dq, K, Xi) - Jd
        n = self._n
        if s.posture == "none" or mdl.fixed_foot:
            W = A if s.task_inverse == "inertia" else np.diag(s.task_weights or np.ones(n))
            Wsec, c = np.linalg.cholesky(W[:n, :n]).T, np.zeros(n)
        else:
            ddxp = posture_acceleration(q[0], dq[0], s)
            Wsec, c = np.eye(n), posture_pseudo_inverse(A, s) * ddxp
        self._A.value, self._bias.value = A, b - g - Q
        self._J.value, self._r.value = J, r
        self._w.value = np.zeros(self._m)
        self._Wsec.value, self._c.value = Wsec, c
        if self._angles:
            h = self.qp.angle_horizon_s
            pred = self._D @ (mdl.full_q(q) + h * mdl.full_dq(dq))
            self._lo.value = self._alim[:, 0] - pred
            self._hi.value = self._alim[:, 1] - pred

    def _solve(self, problem: cp.Problem, t: float) -> str:
        wall = time.perf_counter()
        try:
            with warnings.catch_warnings():
                # "solution may be inaccurate": counted in the statistics instead
                warnings.simplefilter("ignore", UserWarning)
                problem.solve(solver=cp.CLARABEL, **CLARABEL_OPTIONS)
        except cp.error.SolverError as exc:
            raise SimulationError(None, f"QP solver error: {exc}", t) from None
        self._stats["solve_time_s"] += time.perf_counter() - wall
        it = problem.solver_stats.num_iters if problem.solver_stats else 0
        self._stats["max_iterations"] = max(self._stats["max_iterations"], int(it or 0))
        return str(problem.status)

    def solve_step(self, t: float, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ddq, Gamma) of one control step.

        Raises
        ------
        SimulationError : a non-optimal QP status (with the time)
        SingularConfigurationError : singular task Jacobian
        """
        self._set_parameters(t, q, dq)
        st = self._stats
        st["n_steps"] += 1
        status = self._solve(self._level2, t)
        if status in _INFEASIBLE:
            st["n_level1"] += 1
            s1 = self._solve(self._level1, t)
            if s1 not in _OK + _OK_INACCURATE:
                raise SimulationError(None, f"QP level 1 (task) not solved: status {s1}", t)
            st["n_inaccurate"] += s1 in _OK_INACCURATE
            ddq1, gam1 = self._ddq.value.copy(), self._gam.value.copy()
            self._w.value = self._J.value @ ddq1 - self._r.value
            st["max_task_residual"] = max(
                st["max_task_residual"], float(np.abs(self._w.value).max())
            )
            status = self._solve(self._level2, t)
            if status not in _OK + _OK_INACCURATE:
                # the level-1 optimum is feasible up to solver tolerance: keep it
                st["n_level2_fallback"] += 1
                ddq, gam = ddq1, gam1
                return self._finish(ddq, gam)
        if status not in _OK + _OK_INACCURATE:
            raise SimulationError(None, f"QP not solved: status {status}", t)
        st["n_inaccurate"] += status in _OK_INACCURATE
        return self._finish(self._ddq.value.copy(), self._gam.value.copy())

    def _finish(self, ddq: np.ndarray, gam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lim = self.qp.torque_limits_Nm_per_side
        if lim is not None and self._bounded.size:
            b = self._bounded
            tau = self._T[b] @ gam
            self._stats["n_torque_bound_active"] += bool(
                np.any(np.abs(tau) >= np.asarray(lim, dtype=float)[b] * (1 - 1e-6))
            )
        return ddq, gam

    def accelerations(self, t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        return self.solve_step(t, q, dq)[0]

    def torques(self, t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Gamma of one control step [N m] (the zero-order-hold control function)."""
        return self.solve_step(t, q, dq)[1]

    def statistics(self) -> dict:
        """Solver statistics (counts, total solve time, max iterations, bound activity)."""
        out = dict(self._stats)
        out["solver"] = "CLARABEL via cvxpy"
        out["dpp"] = True
        out["hierarchy"] = "level 2 (task as equality) first; level 1 + level 2 when infeasible"
        return out
