"""QP operational-space controller, strict task/posture priority (cvxpy definition + fast path).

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
  ``D (q + h dq + h^2/2 ddq)``, stay inside [lo, hi];
* balance: the centre of pressure of the floor reaction on the feet,
  ``COPx = Mz / Fy`` in K0 (``dynamics/ground.py``: ``Mz = sum Gamma`` the toe-joint
  torque, ``Fy = M (a_com,y + g) - F_by``), stays inside [lo, hi]. With ``Fy > 0`` this is
  ``lo Fy <= Mz <= hi Fy``, linear in (ddq, Gamma) (docs/osc.md, "Balance constraint").
  It applies on the steps where the feet carry at least ``cop_min_load_bw`` of body
  weight (the load at the step's state with the previous step's accelerations).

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

Two backends solve the same two problems (``QpSettings.backend``):

* ``cvxpy``: the definition. Both problems are written in cvxpy with Parameters
  (``is_dpp()`` asserted), variables ddq and Gamma, solved by Clarabel; this
  formulation is the documentation and the reference of the tests.
* ``clarabel`` (default): ``control/qp_clarabel.py``, the identical problems with Gamma
  eliminated, a closed-form KKT solve when no inequality is active and Clarabel's
  own API (fixed sparsity, data updated in place) otherwise.

The per-step numbers (A, b - g - Q, J_t, r, the objective and the angle bounds) are
assembled here once for either backend (``StepData``); the status is checked every step.
"""

from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from sts_pipeline.control.osc import SingularConfigurationError
from sts_pipeline.control.qp_data import LevelSolution, QpStructure, StepData
from sts_pipeline.control.qp_kernels import POSTURE_CODE, step_numbers
from sts_pipeline.control.settings import OscSettings, QpSettings
from sts_pipeline.errors import SimulationError

log = logging.getLogger(__name__)

OK = ("optimal",)
OK_INACCURATE = ("optimal_inaccurate",)
INFEASIBLE = ("infeasible", "infeasible_inaccurate")
CLARABEL_OPTIONS = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}


def torque_map(model) -> np.ndarray:
    """T with ``tau_per_side = T @ Gamma`` (rows hip, knee, ankle[, toe]), from the model."""
    n = model.n_dof
    return np.column_stack([model.joint_torques_per_side(e) for e in np.eye(n)])


def joint_angle_map(model) -> np.ndarray:
    """D with ``theta = D @ phi_full`` (toe phi1, ankle, knee, hip relative angles), (4, 4)."""
    full = model.without_fixed_foot() if model.fixed_foot else model
    return np.column_stack([full.relative_angles(e) for e in np.eye(4)])


class CvxpyBackend:
    """The definition: both levels in cvxpy (variables ddq and Gamma), solved by Clarabel."""

    name = "cvxpy"
    solver = "CLARABEL via cvxpy"

    def __init__(self, structure: QpStructure) -> None:
        import cvxpy as cp

        self._cp = cp
        n, m = structure.n, structure.m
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
        if len(structure.limits):
            Tb, lim = structure.T_bounded, structure.limits
            base += [Tb @ self._gam <= lim, Tb @ self._gam >= -lim]
        self._angles_lo = structure.Dh_lo.shape[0] > 0
        self._angles_hi = structure.Dh_hi.shape[0] > 0
        if self._angles_lo:
            self._lo = cp.Parameter(structure.Dh_lo.shape[0], name="angle_lo")
            base += [structure.Dh_lo @ self._ddq >= self._lo]
        if self._angles_hi:
            self._hi = cp.Parameter(structure.Dh_hi.shape[0], name="angle_hi")
            base += [structure.Dh_hi @ self._ddq <= self._hi]
        self._cop = structure.cop_limits is not None
        if self._cop:
            # COPx = Mz / Fy in [lo, hi] with Mz = sum Gamma (toe torque), Fy > 0; on a step
            # without the limits every parameter is 0 and the slack 1 (the rows read 0 <= 1)
            lo, hi = structure.cop_limits
            self._mz_row = cp.Parameter(n, name="Mz_row")  # ones (limits on) or zeros
            self._Fy_row = cp.Parameter(n, name="Fy_row")
            self._Fy0 = cp.Parameter(name="Fy0")
            self._cop_slack = cp.Parameter(name="cop_slack")
            Fy, Mz = self._Fy_row @ self._ddq + self._Fy0, self._mz_row @ self._gam
            base += [Mz - hi * Fy <= self._cop_slack, lo * Fy - Mz <= self._cop_slack]
        task_eq = self._J @ self._ddq == self._r + self._w
        self.level2_problem = cp.Problem(
            cp.Minimize(cp.sum_squares(self._Wsec @ self._ddq - self._c)), [*base, task_eq]
        )
        self.level1_problem = cp.Problem(
            cp.Minimize(cp.sum_squares(self._J @ self._ddq - self._r)), base
        )
        assert self.level2_problem.is_dpp() and self.level1_problem.is_dpp()

    def _set(self, d: StepData, w: np.ndarray) -> None:
        self._A.value, self._bias.value = d.A, d.bias
        self._J.value, self._r.value, self._w.value = d.J, d.r, w
        self._Wsec.value, self._c.value = d.Wsec, d.c
        if self._angles_lo:
            self._lo.value = d.lo
        if self._angles_hi:
            self._hi.value = d.hi
        if self._cop:
            on = float(d.cop_on)
            self._mz_row.value, self._Fy_row.value = np.full(len(d.bias), on), on * d.Fy_row
            self._Fy0.value, self._cop_slack.value = on * d.Fy0, 1.0 - on

    def _solve(self, problem, t: float) -> LevelSolution:
        cp = self._cp
        try:
            with warnings.catch_warnings():
                # "solution may be inaccurate": counted in the statistics instead
                warnings.simplefilter("ignore", UserWarning)
                problem.solve(solver=cp.CLARABEL, **CLARABEL_OPTIONS)
        except cp.error.SolverError as exc:
            raise SimulationError(None, f"QP solver error: {exc}", t) from None
        it = problem.solver_stats.num_iters if problem.solver_stats else 0
        status = str(problem.status)
        ok = status in OK + OK_INACCURATE
        return LevelSolution(
            status,
            self._ddq.value.copy() if ok else None,
            self._gam.value.copy() if ok else None,
            int(it or 0),
        )

    def level2(self, d: StepData, w: np.ndarray, t: float) -> LevelSolution:
        self._set(d, w)
        return self._solve(self.level2_problem, t)

    def level1(self, d: StepData, t: float) -> LevelSolution:
        self._set(d, np.zeros_like(d.r))
        return self._solve(self.level1_problem, t)


def _percentiles(times: list[float]) -> dict:
    if not times:
        return {"median": None, "p99": None, "max": None}
    a = np.asarray(times)
    return {
        "median": float(np.median(a)),
        "p99": float(np.percentile(a, 99)),
        "max": float(a.max()),
    }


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
        self._params = np.asarray(self.model.params, dtype=float)
        rows = self.settings.task_rows
        self._rows = slice(rows[0], rows[-1] + 1)
        if self.contact is None:
            self._chair_force = lambda q, dq: (0.0, 0.0)
        elif hasattr(self.contact, "state_law"):
            self._chair_force = self.contact.state_law(self.model)
        else:
            self._chair_force = lambda q, dq: self.contact.forces(self.model, q, dq)
        self._T = torque_map(self.model)
        lim = self.qp.torque_limits_Nm_per_side
        self._bounded = np.zeros(0, dtype=int)
        limits = np.zeros(0)
        if lim is not None:
            lim = np.asarray(lim, dtype=float)
            self._bounded = np.flatnonzero(np.isfinite(lim))  # a non-finite limit: unbounded
            limits = lim[self._bounded]
        self._angles = False
        Dh_lo = Dh_hi = np.zeros((0, n))
        if self.qp.angle_limits_rad is not None:
            alim = np.asarray(self.qp.angle_limits_rad, dtype=float).reshape(4, 2)
            D = joint_angle_map(self.model)
            rows_a = [k for k in range(4) if np.isfinite(alim[k]).any()]
            if self.model.fixed_foot:
                rows_a = [k for k in rows_a if k != 0]  # the toe angle is fixed
            if rows_a:
                # one row per finite side: a vacuous row (a large placeholder bound) stalls
                # Clarabel's interior point (InsufficientProgress on trial05 with COP limits)
                self._angles = True
                lo_rows = [k for k in rows_a if np.isfinite(alim[k, 0])]
                hi_rows = [k for k in rows_a if np.isfinite(alim[k, 1])]
                self._D_lo, self._D_hi = D[lo_rows], D[hi_rows]
                self._alim_lo, self._alim_hi = alim[lo_rows, 0], alim[hi_rows, 1]
                cols = slice(1, 4) if self.model.fixed_foot else slice(0, 4)
                h2 = 0.5 * self.qp.angle_horizon_s**2
                Dh_lo, Dh_hi = h2 * self._D_lo[:, cols], h2 * self._D_hi[:, cols]
        self._cop = self.qp.cop_limits_m
        if self._cop is not None:
            if self.model.fixed_foot:
                raise ValueError("COP limits need the four-link model (the triple pendulum's "
                                 "foot torque is not a QP unknown)")  # fmt: skip
            self._cop = tuple(float(v) for v in self._cop)
            # G_k with m_com,y = -sum G_k cos(phi_k) (so d com_y / d phi_k = G_k sin(phi_k) / M)
            self._G_com = (
                self.model.total_mass_kg * self.model.com_jacobian(np.full(4, np.pi / 2))[1]
            )
            self._weight_N = self.model.total_mass_kg * self.model.g_m_s2
        self._ddq_prev = np.zeros(n)
        self._no_residual = np.zeros(m)  # w = 0: the task as an equality
        self._no_residual.setflags(write=False)
        self._kernel_args = self._pack(Dh_lo, Dh_hi)
        self.structure = QpStructure(
            n=n, m=m, T_bounded=self._T[self._bounded], limits=limits, Dh_lo=Dh_lo, Dh_hi=Dh_hi,
            cop_limits=self._cop,
        )  # fmt: skip
        if self.qp.backend == "cvxpy":
            self.backend = CvxpyBackend(self.structure)
        else:
            # deferred for start-up: scipy.sparse and clarabel load only for this backend
            from sts_pipeline.control.qp_clarabel import ClarabelBackend

            self.backend = ClarabelBackend(self.structure, CLARABEL_OPTIONS)
        self._first_step_s: float | None = None
        self._solve_times: list[float] = []
        self._step_times: list[float] = []
        self._stats = {
            "n_steps": 0,
            "n_level1": 0,
            "n_level2_fallback": 0,
            "n_inaccurate": 0,
            "n_closed_form": 0,
            "solve_time_s": 0.0,
            "max_iterations": 0,
            "max_task_residual": 0.0,
            "n_torque_bound_active": 0,
            "n_cop_limits_on": 0,
            "n_cop_bound_active": 0,
        }

    def _pack(self, Dh_lo: np.ndarray, Dh_hi: np.ndarray) -> tuple:
        """The fixed arguments of ``qp_kernels.step_numbers`` (after the state and time)."""
        s = self.settings
        breaks, table = self.reference._power_table
        n = self._n
        task_w = np.zeros(0)
        if s.task_inverse != "inertia":
            task_w = np.asarray(s.task_weights or np.ones(4), dtype=float)
        gen = np.zeros(4) if s.general_inverse is None else np.asarray(s.general_inverse, float)
        posture = 0 if self.model.fixed_foot else POSTURE_CODE[s.posture]
        D_lo = self._D_lo if self._angles else np.zeros((0, 4))
        D_hi = self._D_hi if self._angles else np.zeros((0, 4))
        a_lo = self._alim_lo if self._angles else np.zeros(0)
        a_hi = self._alim_hi if self._angles else np.zeros(0)
        cop = self._cop is not None
        return (
            np.asarray(breaks, dtype=float), np.ascontiguousarray(table, dtype=float),
            self._rows.start, np.asarray(s.k_task_vector, float),
            np.asarray(s.xi_task_vector, float), posture, float(s.k_posture_1_s2),
            float(s.xi_posture_1_s), float(s.phi1_des_rad), gen, task_w,
            float(self.model.fixed_phi1_rad) if self.model.fixed_foot else 0.0,
            np.ascontiguousarray(D_lo, float), np.asarray(a_lo, float),
            np.ascontiguousarray(D_hi, float), np.asarray(a_hi, float),
            float(self.qp.angle_horizon_s), self._G_com if cop else np.zeros(n),
            self._weight_N if cop else 0.0, float(self.qp.cop_min_load_bw),
        )  # fmt: skip

    # ------------------------------------------------------------------ per step
    def step_data(self, t: float, q: np.ndarray, dq: np.ndarray) -> StepData:
        """The numbers of the control step at (t, q, dq) (module doc; ``qp_kernels``).

        ``r = ddx* - dJ dq`` with the task law (eq. 4.19) at the reference ``task(t)``; the
        level-2 objective ``||ddq - J_p^+ ddx_p*||^2`` (eq. 4.30-4.33) or, for posture
        "none" and the triple pendulum, ``||L^T ddq||^2`` with ``L L^T`` the task weight;
        the angle bounds on ``Dh ddq`` from ``D (q + h dq)``; the feet's vertical force
        ``Fy = Fy_row ddq + Fy0`` and whether the COP limits apply (the load at the state
        with the previous step's accelerations).

        Raises
        ------
        SingularConfigurationError : s_min(J_t) <= 1e-8 s_max(J_t), or a non-finite state
        """
        F_bx, F_by = self._chair_force(q, dq)
        try:
            A, bias, J, r, Wsec, c, lo, hi, Fy_row, Fy0, cop_on, regular = step_numbers(
                self._params, q, dq, float(F_bx), float(F_by), float(t), *self._kernel_args,
                self._ddq_prev, self._cop is not None,
            )  # fmt: skip
        except np.linalg.LinAlgError:  # non-finite numbers inside a LAPACK call
            regular = False
        if not regular:
            raise SingularConfigurationError("singular task Jacobian")
        return StepData(A=A, bias=bias, J=J, r=r, Wsec=Wsec, c=c, lo=lo, hi=hi,
                        Fy_row=Fy_row, Fy0=Fy0, cop_on=cop_on)  # fmt: skip

    def _level(self, solve, *args) -> LevelSolution:
        wall = time.perf_counter()
        sol = solve(*args)
        self._stats["solve_time_s"] += time.perf_counter() - wall
        st = self._stats
        st["max_iterations"] = max(st["max_iterations"], sol.iterations)
        st["n_closed_form"] += sol.closed_form
        return sol

    def solve_step(self, t: float, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ddq, Gamma) of one control step.

        Raises
        ------
        SimulationError : a non-optimal QP status (with the time)
        SingularConfigurationError : singular task Jacobian
        """
        wall = time.perf_counter()
        d = self.step_data(t, q, dq)
        st = self._stats
        st["n_steps"] += 1
        solve0 = st["solve_time_s"]
        sol = self._level(self.backend.level2, d, self._no_residual, t)
        if sol.status in INFEASIBLE:
            st["n_level1"] += 1
            s1 = self._level(self.backend.level1, d, t)
            if s1.status not in OK + OK_INACCURATE:
                raise SimulationError(None, f"QP level 1 (task) not solved: status {s1.status}", t)
            st["n_inaccurate"] += s1.status in OK_INACCURATE
            w = d.J @ s1.ddq - d.r
            st["max_task_residual"] = max(st["max_task_residual"], float(np.abs(w).max()))
            sol = self._level(self.backend.level2, d, w, t)
            if sol.status not in OK + OK_INACCURATE:
                # the level-1 optimum is feasible up to solver tolerance: keep it
                st["n_level2_fallback"] += 1
                sol = LevelSolution("optimal", s1.ddq, s1.gamma)
        if sol.status not in OK + OK_INACCURATE:
            raise SimulationError(None, f"QP not solved: status {sol.status}", t)
        st["n_inaccurate"] += sol.status in OK_INACCURATE
        out = self._finish(sol.ddq, sol.gamma, d)
        if st["n_steps"] == 1:  # numba cache loading, solver set-up: reported on its own
            self._first_step_s = time.perf_counter() - wall
        else:
            self._solve_times.append(st["solve_time_s"] - solve0)
            self._step_times.append(time.perf_counter() - wall)
        return out

    def _finish(
        self, ddq: np.ndarray, gam: np.ndarray, d: StepData
    ) -> tuple[np.ndarray, np.ndarray]:
        if self._bounded.size:
            tau = self.structure.T_bounded @ gam
            self._stats["n_torque_bound_active"] += bool(
                np.any(np.abs(tau) >= self.structure.limits * (1 - 1e-6))
            )
        self._ddq_prev = ddq
        if self._cop is not None:
            if d.cop_on:
                lo, hi = self._cop
                Fy, Mz = float(d.Fy_row @ ddq) + d.Fy0, float(gam.sum())
                tol = 1e-6 * (hi - lo) * abs(Fy)  # the COP within 1e-6 of the range of a bound
                self._stats["n_cop_limits_on"] += 1
                self._stats["n_cop_bound_active"] += bool(
                    Mz - hi * Fy >= -tol or lo * Fy - Mz >= -tol
                )
        return ddq, gam

    def accelerations(self, t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        return self.solve_step(t, q, dq)[0]

    def torques(self, t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Gamma of one control step [N m] (the zero-order-hold control function)."""
        return self.solve_step(t, q, dq)[1]

    def statistics(self) -> dict:
        """Solver statistics: counts, solve time (total; per step median, p99, max), bounds.

        ``solve_time_per_step_s``: the QP levels of one step (closed form or solver);
        ``step_time_per_step_s``: the whole control step, the model terms included; both
        over every step but the first, whose time (numba cache loading, solver set-up) is
        ``first_step_time_s``.
        """
        out = dict(self._stats)
        out["backend"] = self.backend.name
        out["solver"] = self.backend.solver
        out["solve_time_per_step_s"] = _percentiles(self._solve_times)
        out["step_time_per_step_s"] = _percentiles(self._step_times)
        out["first_step_time_s"] = self._first_step_s
        out["dpp"] = self.backend.name == "cvxpy"
        out["hierarchy"] = "level 2 (task as equality) first; level 1 + level 2 when infeasible"
        return out
