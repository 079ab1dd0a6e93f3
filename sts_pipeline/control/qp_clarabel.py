"""Fast backend of the QP controller: the problems of ``control/qp.py`` with the fewest layers.

The cvxpy definition has variables ddq and Gamma and the equations of motion
``A ddq + bias = Gamma`` as an equality. Substituting Gamma leaves the identical
problem in ddq alone (the same minimiser; Gamma follows from it):

* level 2: ``min 1/2 ddq^T H ddq + f^T ddq`` with ``H = Wsec^T Wsec``, ``f = -Wsec^T c``
  (the level-2 objective ``||Wsec ddq - c||^2`` halved) s.t. ``J ddq = r + w`` and
  ``G ddq <= h``;
* level 1: ``min 1/2 ddq^T J^T J ddq - (J^T r)^T ddq`` (``||J ddq - r||^2`` halved, less a
  constant) s.t. ``G ddq <= h``;

where ``G ddq <= h`` stacks the torque bounds ``+-T_b (A ddq + bias) <= limit`` and the
angle bounds ``Dh_hi ddq <= hi``, ``-Dh_lo ddq <= -lo`` and the COP bounds ``Mz - hi Fy <= 0``,
``lo Fy - Mz <= 0`` with ``Mz = 1^T (A ddq + bias)`` and ``Fy = Fy_row ddq + Fy0``.

Per step, level 2 is first solved in closed form, the KKT system of the equality-constrained
problem ``[[H, J^T], [J, 0]] [ddq; -lambda] = [-f; r + w]``. If that ddq satisfies every
inequality it is the optimum of the inequality-constrained problem too (convexity: the
minimiser over the larger set lies in the smaller one), exactly, with no solver call. Only
otherwise is Clarabel called, through its own Python API: one solver per level, built once
on the first step that needs it with every matrix entry a structural non-zero (a fixed dense
sparsity pattern), and afterwards only the numbers updated in place (``DefaultSolver.update``;
presolve off, as data updates require). Statuses are mapped to cvxpy's vocabulary as cvxpy
does (``Solved`` -> "optimal", ``AlmostSolved`` -> "optimal_inaccurate", ``PrimalInfeasible``
-> "infeasible", ...), with the same tolerances.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from sts_pipeline.control.qp_data import LevelSolution, QpStructure, StepData
from sts_pipeline.control.qp_kernels import closed_form, inequality_rows

_STATUS = {
    "Solved": "optimal",
    "AlmostSolved": "optimal_inaccurate",
    "PrimalInfeasible": "infeasible",
    "AlmostPrimalInfeasible": "infeasible_inaccurate",
    "DualInfeasible": "unbounded",
    "AlmostDualInfeasible": "unbounded_inaccurate",
    "MaxIterations": "user_limit",
    "MaxTime": "user_limit",
}


def _dense_csc(rows: int, cols: int, upper: bool = False) -> sp.csc_matrix:
    """A CSC matrix whose every entry (every upper-triangle entry) is a structural non-zero."""
    indices, indptr = [], [0]
    for j in range(cols):
        r = range(j + 1) if upper else range(rows)
        indices += list(r)
        indptr.append(len(indices))
    data = np.ones(len(indices))
    return sp.csc_matrix((data, np.asarray(indices), np.asarray(indptr)), shape=(rows, cols))


def _upper_data(M: np.ndarray) -> np.ndarray:
    """The CSC data vector of the upper triangle of M in the pattern of ``_dense_csc(upper)``."""
    n = M.shape[0]
    return np.concatenate([M[: j + 1, j] for j in range(n)])


class _Level:
    """One Clarabel solver on a fixed pattern: P (n x n upper), A (rows x n) dense."""

    def __init__(self, n: int, n_eq: int, n_ineq: int, options: dict) -> None:
        import clarabel

        self._clarabel = clarabel
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.presolve_enable = False  # data updates need the problem as given
        settings.input_sparse_dropzeros = False
        for key, value in options.items():
            setattr(settings, key, value)
        self._settings = settings
        self._n, self._rows = n, n_eq + n_ineq
        cones = []
        if n_eq:
            cones.append(clarabel.ZeroConeT(n_eq))
        if n_ineq:
            cones.append(clarabel.NonnegativeConeT(n_ineq))
        self._cones = cones
        self._solver = None

    def solve(self, P: np.ndarray, q: np.ndarray, A: np.ndarray, b: np.ndarray):
        Pd, Ad = _upper_data(P), A.ravel(order="F")
        if self._solver is None:
            Ps, As = _dense_csc(self._n, self._n, upper=True), _dense_csc(self._rows, self._n)
            Ps.data, As.data = Pd, Ad
            self._solver = self._clarabel.DefaultSolver(Ps, q, As, b, self._cones, self._settings)
            assert self._solver.is_data_update_allowed()
        else:
            self._solver.update(P=Pd, q=q, A=Ad, b=b)
        return self._solver.solve()


class ClarabelBackend:
    """Closed-form KKT solve when no inequality is active, Clarabel's own API otherwise."""

    name = "clarabel"
    solver = "closed-form KKT, else CLARABEL (own API, data updated in place)"

    def __init__(self, structure: QpStructure, options: dict) -> None:
        self.structure = structure
        self._options = dict(options)
        self._k = structure.n_inequalities
        self._level2: _Level | None = None
        self._level1: _Level | None = None
        c = np.ascontiguousarray
        self._T_b, self._limits = c(structure.T_bounded, float), c(structure.limits, float)
        self._Dh_lo, self._Dh_hi = c(structure.Dh_lo, float), c(structure.Dh_hi, float)
        self._no_row = np.zeros(structure.n)
        self._none = (np.zeros((0, structure.n)), np.zeros(0))  # no inequality at all

    def _inequalities(self, d: StepData) -> tuple[np.ndarray, np.ndarray]:
        """G, h of ``G ddq <= h`` (module doc; ``qp_kernels.inequality_rows``)."""
        s = self.structure
        if not self._k:
            return self._none
        cop = s.cop_limits is not None
        lo, hi = s.cop_limits if cop else (0.0, 0.0)
        return inequality_rows(
            d.A, d.bias, self._T_b, self._limits, self._Dh_hi, d.hi, self._Dh_lo, d.lo, cop,
            d.cop_on, lo, hi, d.Fy_row if cop else self._no_row, d.Fy0,
        )  # fmt: skip

    def _objective(self, d: StepData) -> tuple[np.ndarray, np.ndarray]:
        return d.Wsec.T @ d.Wsec, -(d.Wsec.T @ d.c)

    def _result(self, sol, d: StepData) -> LevelSolution:
        status = _STATUS.get(str(sol.status).split(".")[-1], str(sol.status).lower())
        if status not in ("optimal", "optimal_inaccurate"):
            return LevelSolution(status, None, None, int(sol.iterations))
        ddq = np.asarray(sol.x, dtype=float)[: self.structure.n].copy()
        return LevelSolution(status, ddq, d.A @ ddq + d.bias, int(sol.iterations))

    def level2(self, d: StepData, w: np.ndarray, t: float) -> LevelSolution:
        n, m = self.structure.n, self.structure.m
        G, h = self._inequalities(d)
        # closed form: the equality-constrained optimum (KKT), kept when G ddq <= h holds
        ddq, feasible = closed_form(d.Wsec, d.c, d.J, d.r + w, G, h)
        if feasible:
            return LevelSolution("optimal", ddq, d.A @ ddq + d.bias, 0, closed_form=True)
        H, f = self._objective(d)
        if self._level2 is None:
            self._level2 = _Level(n, m, self._k, self._options)
        sol = self._level2.solve(H, f, np.vstack([d.J, G]), np.concatenate([d.r + w, h]))
        return self._result(sol, d)

    def level1(self, d: StepData, t: float) -> LevelSolution:
        n = self.structure.n
        G, h = self._inequalities(d)
        if self._level1 is None:
            self._level1 = _Level(n, 0, self._k, self._options)
        sol = self._level1.solve(d.J.T @ d.J, -(d.J.T @ d.r), G, h)
        return self._result(sol, d)
