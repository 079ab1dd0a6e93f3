"""Iterative dynamic optimisation with degree elevation (thesis 6.1, eq. 6.4-6.7).

``optimise_controls`` runs rounds of one scipy optimisation (SLSQP or trust-constr) of
the free control points of a :class:`~sts_pipeline.baseline.problem.ControlProblem`
followed by a degree elevation of every motion curve, until the cost stops decreasing;
``_RoundObjective`` is one round's normalised cost, gradient, constraints and
bookkeeping; ``outer_stop`` and ``outcome`` are the outer loop's stopping rule and
its verdict on the final point (``StopReason``); ``IterationRecord`` and
``OptimisationResult`` report it in scipy's vocabulary (``success``, ``status``,
``message``, ``nit``, ``nfev``).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import optimize

from sts_pipeline.baseline.problem import (
    ControlProblem,
    curve_sensitivities,
    reach_margin_and_jacobian,
)
from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.progress import Progress

log = logging.getLogger(__name__)

#: Outer status codes (``OptimisationResult.status``); 0-2 are usable optima (success).
STATUS_CONVERGED = 0
STATUS_ROUND_BUDGET = 1
STATUS_PLATEAU = 2
STATUS_NO_IMPROVEMENT = 3
STATUS_INFEASIBLE = 4
STATUS_DIVERGED = 5

STOP_RULE = (
    "gain of round k: g_k = (c_(k-1) - c_k) / c_(k-1). After round k >= 2: converged when "
    "g_k < tol and the round's optimiser met its own test or stopped on its iteration "
    "limit; plateau when g_(k-1) < tol and g_k < tol whatever the optimisers said; else "
    "elevate, up to max_iterations rounds (round budget). Success = the final point is a "
    "usable optimum: finite cost, feasible, and at least tol below the initial cost."
)


@dataclass(frozen=True, kw_only=True)
class IterationRecord:
    """One optimise-then-elevate round (scipy vocabulary)."""

    iteration: int
    degrees: tuple[int, int, int]
    n_variables: int
    cost_start: float
    cost_end: float
    nit: int
    nfev: int
    n_trajectory_evals: int
    success: bool
    status: int
    message: str
    wall_time_s: float
    accepted: bool
    answer: str = "feasible"  # the optimiser's point: "feasible" | "infeasible" | "non-finite"
    iteration_limit: bool = False  # the optimiser stopped on maxiter

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "iteration": self.iteration,
            "degrees": list(self.degrees),
            "n_variables": self.n_variables,
            "cost_start": self.cost_start,
            "cost_end": self.cost_end,
            "nit": self.nit,
            "nfev": self.nfev,
            "n_trajectory_evals": self.n_trajectory_evals,
            "success": self.success,
            "status": self.status,
            "message": self.message,
            "wall_time_s": self.wall_time_s,
            "accepted": self.accepted,
            "answer": self.answer,
            "iteration_limit": self.iteration_limit,
        }


def round_gain(record: IterationRecord) -> float:
    """Relative cost gain of one round, (cost_start - cost_end) / |cost_start|."""
    return (record.cost_start - record.cost_end) / max(abs(record.cost_start), 1e-300)


@dataclass(frozen=True, kw_only=True)
class StopReason:
    """Which round and which criterion ended the outer loop (``STOP_RULE``).

    ``criterion``: "converged", "plateau", "max_iterations" (the round budget), or ""
    (go on: elevate and run another round).
    """

    criterion: str
    round: int
    gain: float
    tol: float
    inner_status: int
    inner_message: str
    iteration_limit: bool

    @property
    def stop(self) -> bool:
        return bool(self.criterion)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "criterion": self.criterion,
            "round": self.round,
            "gain": self.gain,
            "tol": self.tol,
            "inner_status": self.inner_status,
            "inner_message": self.inner_message,
            "inner_iteration_limit": self.iteration_limit,
            "rule": STOP_RULE,
        }


def outer_stop(
    records: tuple[IterationRecord, ...] | list[IterationRecord], *, tol: float, max_iterations: int
) -> StopReason:
    """The outer loop's stopping rule after the last of ``records`` (``STOP_RULE``).

    A round that stops on its iteration limit after gaining less than ``tol`` has
    converged: the extra freedom of the elevated curves bought less than ``tol`` in a
    whole round. Round 1 has no elevation to judge, so it never converges alone.

    Parameters
    ----------
    records : the rounds so far, in order (at least one)
    tol : relative gain below which a round counts as converged, [-]
    max_iterations : the round budget

    Returns
    -------
    StopReason of the last round; ``criterion`` "" means run another round.
    """
    rec = records[-1]
    k = len(records)
    gain = round_gain(rec)
    criterion = ""
    if k >= 2 and gain < tol and (rec.success or rec.iteration_limit):
        criterion = "converged"
    elif k >= 2 and gain < tol and round_gain(records[-2]) < tol:
        criterion = "plateau"
    elif k >= max_iterations:
        criterion = "max_iterations"
    return StopReason(
        criterion=criterion,
        round=rec.iteration,
        gain=gain,
        tol=tol,
        inner_status=rec.status,
        inner_message=rec.message,
        iteration_limit=rec.iteration_limit,
    )


def outcome(
    stop: StopReason,
    records: tuple[IterationRecord, ...] | list[IterationRecord],
    *,
    initial_cost: float,
    final_cost: float,
    final_feasible: bool,
) -> tuple[bool, int, str]:
    """``(success, status, message)`` of a finished run (``STOP_RULE``).

    Usable optimum (success): a finite cost, a feasible final point and a cost at least
    ``tol`` below the initial one; status 0 (converged), 2 (plateau) or 1 (round budget
    used up while still gaining: usable, not converged). Otherwise failed, the status
    saying why: 5 diverged (no round's optimiser returned a finite cost), 4 infeasible
    (the final point violates the constraints), 3 no improvement from the start.
    """
    last = records[-1] if records else None
    inner = f"; round {last.iteration}'s optimiser: {last.message}" if last else ""
    degree = f" (degree {last.degrees[0]})" if last else ""
    gain_pct = 100.0 * stop.gain
    if not np.isfinite(final_cost) or (records and all(r.answer == "non-finite" for r in records)):
        return False, STATUS_DIVERGED, f"failed: diverged (no finite cost in any round){inner}"
    if not final_feasible:
        return (
            False,
            STATUS_INFEASIBLE,
            (f"failed: infeasible (no round found a point within the constraints){inner}"),
        )
    if not final_cost < initial_cost * (1.0 - stop.tol):
        return (
            False,
            STATUS_NO_IMPROVEMENT,
            (
                f"failed: no improvement from the start (cost {initial_cost:.6g} -> "
                f"{final_cost:.6g}){inner}"
            ),
        )
    limit = " on its iteration limit" if stop.iteration_limit else ""
    if stop.criterion == "converged":
        return (
            True,
            STATUS_CONVERGED,
            (
                f"converged: round {stop.round}{degree} ended{limit} with a relative cost gain "
                f"of {stop.gain:.3g} < tol {stop.tol:g}{inner}"
            ),
        )
    if stop.criterion == "plateau":
        return (
            True,
            STATUS_PLATEAU,
            (
                f"converged (plateau): rounds {stop.round - 1} and {stop.round} each gained "
                f"< tol {stop.tol:g}{inner}"
            ),
        )
    return (
        True,
        STATUS_ROUND_BUDGET,
        (
            f"round budget ({stop.round} rounds) used up before convergence: round "
            f"{stop.round}{degree} ended{limit} still gaining {gain_pct:.2g} % > tol "
            f"{100.0 * stop.tol:.2g} %; a usable optimum, not converged{inner}"
        ),
    )


@dataclass(frozen=True, kw_only=True)
class OptimisationResult:
    """Result of the iterative dynamic optimisation (scipy vocabulary)."""

    problem: ControlProblem
    initial_problem: ControlProblem
    cost: float
    cost_history: tuple[float, ...]
    iterations: tuple[IterationRecord, ...]
    success: bool
    status: int
    message: str
    nit: int
    nfev: int
    n_trajectory_evals: int
    wall_time_s: float
    cpu_time_s: float
    stop: StopReason


BatchObjective = Callable[[list[tuple[np.ndarray, np.ndarray, np.ndarray]]], np.ndarray]


class _BudgetExhausted(Exception):
    """Raised inside the objective when the evaluation budget (maxfev) is used up."""


class _RoundObjective:
    """Normalised cost and gradient of one optimisation round, with bookkeeping.

    Gradient modes: ``"chain"`` (default) differentiates the per-sample cost
    integrand with respect to the nine sample inputs (X, Y, phi4 and their first
    two time derivatives) by central differences, 19 inverse-dynamics rows per
    sample whatever the number of control points, and chains that with the
    analytic sensitivities of the Bezier curves to their control points
    (``bezier.segment_sensitivities``: exact for values, the curve being linear
    in them, implicit differentiation of t(u) = t for times); ``"fd"`` perturbs
    every control-point coordinate and runs the whole batch of 2 m + 1
    trajectories through inverse dynamics (kept for verification).
    """

    def __init__(self, *, prob, objective, constant_cost, scale, settings, l_max, counter):
        self.prob = prob
        self.objective = objective
        self.constant_cost = constant_cost
        self.scale = scale
        self.settings = settings
        self.l_max = l_max
        self.counter = counter
        self.start_traj = counter["traj"]
        self.A, self.b = prob.time_ordering()
        self.bounds = prob.bounds()
        self.cache: dict[bytes, tuple[float, np.ndarray]] = {}
        self._values: dict[bytes, float] = {}
        self._sens: dict[bytes, list] = {}
        self._curves: dict[bytes, list] = {}
        self.nfev = 0
        self.best_cost = np.inf
        self.best_theta = prob.theta()
        self.progress = Progress(log, "cost evaluation")

    def cost(self, theta: np.ndarray) -> np.ndarray:
        """Unscaled cost of a batch (P, m) of control-point vectors."""
        theta = np.atleast_2d(theta)
        self.counter["traj"] += theta.shape[0]
        return self.constant_cost + self.objective(self.prob.evaluate_motion_batch(theta))

    def sens(self, theta: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Memoised :func:`curve_sensitivities` (SLSQP asks f, g and constraints at one x)."""
        key = theta.tobytes()
        if key not in self._sens:
            if len(self._sens) > 4:
                self._sens.clear()
            self._sens[key] = curve_sensitivities(self.prob, theta)
        return self._sens[key]

    def values(self, theta: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Memoised (v, dv/dt, d2v/dt2) of the three controls, each (1, N)."""
        key = theta.tobytes()
        if key in self._sens:
            return [tuple(y[c][None] for c in range(3)) for y, _, _ in self._sens[key]]
        if key not in self._curves:
            if len(self._curves) > 4:
                self._curves.clear()
            self._curves[key] = self.prob.evaluate_motion_batch(theta[None])
        return self._curves[key]

    def reach(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return reach_margin_and_jacobian(
            self.prob, theta, self.l_max, self.settings.reach_ks_rho, self.sens(theta)
        )

    def reach_margin(self, theta: np.ndarray) -> np.ndarray:
        """Reach constraint value only (no Jacobian), from the memoised curve values."""
        ctrl = self.values(theta)
        d = np.hypot(ctrl[0][0][0], ctrl[1][0][0])
        rho = self.settings.reach_ks_rho
        if rho is None:
            return self.l_max - d
        dmax = d.max()
        return np.array([self.l_max - dmax - np.log(np.exp(rho * (d - dmax)).sum()) / rho])

    def feasible(self, theta: np.ndarray) -> bool:
        ok = bool(np.all(self.A @ theta - self.b >= -1e-9))
        ok &= bool(np.all(theta >= self.bounds.lb - 1e-12))
        ok &= bool(np.all(theta <= self.bounds.ub + 1e-12))
        if ok and self.l_max is not None:
            ok &= bool(np.all(self.reach_margin(theta) >= -1e-9))
        return ok

    def _budget(self, n: int) -> None:
        if self.counter["traj"] - self.start_traj + n > self.settings.maxfev:
            raise _BudgetExhausted

    def _uses_chain(self) -> bool:
        return self.settings.gradient == "chain" and hasattr(
            self.objective, "value_and_sample_gradient"
        )

    def _value(self, theta: np.ndarray) -> float:
        self._budget(1)
        if self._uses_chain():
            self.counter["traj"] += 1
            return self.constant_cost + float(self.objective(self.values(theta))[0])
        return float(self.cost(theta)[0])

    def _value_and_grad(self, theta: np.ndarray) -> tuple[float, np.ndarray]:
        m = theta.size
        if not self._uses_chain():
            h = self.settings.fd_step * np.maximum(1.0, np.abs(theta))
            self._budget(2 * m + 1)
            stack = np.vstack([theta, theta + np.diag(h), theta - np.diag(h)])
            c = self.cost(stack)
            return float(c[0]), (c[1 : m + 1] - c[m + 1 :]) / (2 * h)
        self._budget(19)
        self.counter["traj"] += 19  # one base + 18 sample-input perturbations
        lay = self.prob.layout
        sens = self.sens(theta)
        value, G = self.objective.value_and_sample_gradient(
            [tuple(y[c][None] for c in range(3)) for y, _, _ in sens]
        )
        grad = np.zeros(m)
        for k, (_, dv_free, dt_free) in enumerate(sens):
            st, sv = lay.slices(k)
            for c in range(3):
                grad[st] += G[k][c] @ dt_free[c]
                grad[sv] += G[k][c] @ dv_free[c]
        return self.constant_cost + float(value), grad

    def _record(self, theta: np.ndarray, c: float) -> None:
        self.nfev += 1
        if np.isfinite(c) and c < self.best_cost and self.feasible(theta):
            self.best_cost, self.best_theta = c, theta.copy()
        self.progress(self.nfev, f"best cost {self.best_cost:.6g}")

    def f(self, theta: np.ndarray) -> float:
        """Normalised cost; value only (line searches do not need the gradient)."""
        key = theta.tobytes()
        if key in self.cache:
            return self.cache[key][0]
        if key not in self._values:
            if len(self._values) > 8:
                self._values.clear()
            c = self._value(theta)
            self._values[key] = c / self.scale
            self._record(theta, c)
        return self._values[key]

    def g(self, theta: np.ndarray) -> np.ndarray:
        """Gradient of the normalised cost."""
        key = theta.tobytes()
        if key not in self.cache:
            c, g = self._value_and_grad(theta)
            self.cache.clear()
            self.cache[key] = (c / self.scale, g / self.scale)
            if key not in self._values:
                self._record(theta, c)
        return self.cache[key][1]

    def value_and_grad(self, theta: np.ndarray) -> tuple[float, np.ndarray]:
        return self.f(theta), self.g(theta)

    def diagonal_scaling(self, theta0: np.ndarray) -> np.ndarray:
        """Scale factors D = sqrt(|d2f/dtheta_i^2|) from forward differences of the gradient.

        SLSQP starts with an identity Hessian; in the variables z = D (theta -
        theta0) its first step is a diagonal Newton step instead of a raw gradient
        step, which after a degree elevation is often orders of magnitude too long
        (the line search then backtracks to nothing and the ftol test stops the
        round where it started).
        """
        m = theta0.size
        g0 = self.g(theta0)
        h = 1e-5 * np.maximum(1.0, np.abs(theta0))
        lo, hi = self.bounds.lb, self.bounds.ub
        H = np.empty(m)
        for i in range(m):
            step = h[i] if theta0[i] + h[i] <= hi[i] else -h[i]
            x = theta0.copy()
            x[i] = np.clip(x[i] + step, lo[i], hi[i])
            H[i] = (self._value_and_grad(x)[1][i] / self.scale - g0[i]) / (x[i] - theta0[i])
        H = np.abs(H)
        good = np.isfinite(H) & (H > 0)
        floor = 1e-6 * (H[good].max() if np.any(good) else 1.0)
        return np.sqrt(np.where(good, np.maximum(H, floor), floor if np.any(good) else 1.0))

    def minimize(self, theta0: np.ndarray) -> optimize.OptimizeResult:
        """One scipy optimisation (SLSQP or trust-constr) from ``theta0``.

        Runs in the scaled variables z = D (theta - theta0) (see
        :meth:`diagonal_scaling`); the result's ``x`` is mapped back to theta.
        """
        l_max, A, b, s = self.l_max, self.A, self.b, self.settings
        try:
            D = self.diagonal_scaling(theta0) if s.scale_variables else np.ones(theta0.size)
        except _BudgetExhausted:
            D = np.ones(theta0.size)

        def th(z):
            return theta0 + z / D

        def f(z):
            return self.f(th(z))

        def g(z):
            return self.g(th(z)) / D

        As = A / D
        bs = b - A @ theta0
        lb = (self.bounds.lb - theta0) * D
        ub = (self.bounds.ub - theta0) * D
        bounds = optimize.Bounds(lb, ub)

        def reach_fun(z):
            return self.reach_margin(th(z))

        def reach_jac(z):
            return self.reach(th(z))[1] / D

        z0 = np.zeros(theta0.size)
        try:
            if s.method == "SLSQP":
                cons = [{"type": "ineq", "fun": lambda z: As @ z - bs, "jac": lambda z: As}]
                if l_max is not None:
                    cons.append({"type": "ineq", "fun": reach_fun, "jac": reach_jac})
                res = optimize.minimize(
                    f,
                    z0,
                    jac=g,
                    method="SLSQP",
                    bounds=bounds,
                    constraints=cons,
                    options={"maxiter": s.maxiter, "ftol": s.ftol},
                )
            elif s.method == "trust-constr":
                cons = [optimize.LinearConstraint(As, bs, np.inf)]
                if l_max is not None:
                    cons.append(
                        optimize.NonlinearConstraint(
                            reach_fun, 0.0, np.inf, jac=reach_jac, hess=optimize.BFGS()
                        )
                    )
                res = optimize.minimize(
                    f,
                    z0,
                    jac=g,
                    hess=optimize.BFGS(),
                    method="trust-constr",
                    bounds=bounds,
                    constraints=cons,
                    options={"maxiter": s.maxiter, "gtol": 1e-8, "xtol": 1e-10},
                )
            else:
                raise ValueError(f"unknown method {s.method!r}")
        except _BudgetExhausted:
            return optimize.OptimizeResult(
                x=self.best_theta.copy(),
                nit=-1,
                success=False,
                status=-2,
                message=f"maxfev ({s.maxfev} trajectory evaluations) reached",
            )
        res.x = th(res.x)
        return res


def optimise_controls(
    problem: ControlProblem,
    objective: BatchObjective,
    *,
    settings: BaselineSettings,
    constant_cost: float = 0.0,
    l_max: float | None = None,
) -> OptimisationResult:
    """Iterative dynamic optimisation with degree elevation (thesis 6.1, eq. 6.4-6.7).

    Parameters
    ----------
    problem : the control curves with their initial motion segments
    objective : maps the controls on the motion grid, a list of three
        (v, dv/dt, d2v/dt2) arrays of shape (P, N), to P costs (integral over the
        motion part); optionally with ``value_and_sample_gradient(controls)``
        returning the cost of one trajectory and, per control and derivative
        order, its gradient with respect to the sample values, (3, 3) arrays of
        shape (N,) (used by the "chain" gradient)
    settings : optimiser options
    constant_cost : the cost of the sitting and standing parts (not optimised)
    l_max : reach of the leg (enables the reach constraint), or None

    Returns
    -------
    OptimisationResult; ``cost_history[0]`` is the initial cost and entry k the
    cost after round k. A round keeps the lower of the optimiser's answer and
    the best feasible point it evaluated, and never a point worse than its
    start, so the history never increases. The rounds stop by ``outer_stop``
    (recorded in ``stop``); ``success``, ``status`` and ``message`` come from
    ``outcome`` (``STOP_RULE``): a round that ends on its iteration limit fails
    nothing, only a run without a usable optimum is unsuccessful.
    """
    if settings.max_iterations < 1:
        raise ValueError(f"max_iterations must be at least 1, not {settings.max_iterations}")
    t_wall = time.perf_counter()
    t_cpu = time.process_time()
    counter = {"traj": 0}
    initial = problem
    first = _RoundObjective(
        prob=problem,
        objective=objective,
        constant_cost=constant_cost,
        scale=1.0,
        settings=settings,
        l_max=l_max,
        counter=counter,
    )
    cost0 = float(first.cost(problem.theta())[0])
    if not np.isfinite(cost0):
        raise ValueError("initial cost is not finite")
    scale = max(abs(cost0), 1e-300)
    history = [cost0]
    records: list[IterationRecord] = []
    total_nit = total_nfev = 0
    stop: StopReason

    for it in range(1, settings.max_iterations + 1):
        t_it = time.perf_counter()
        theta0 = problem.theta()
        rnd = _RoundObjective(
            prob=problem,
            objective=objective,
            constant_cost=constant_cost,
            scale=scale,
            settings=settings,
            l_max=l_max,
            counter=counter,
        )
        start_cost = history[-1]
        res = rnd.minimize(theta0)
        nit = int(res.nit)
        # the optimiser's answer, or the best feasible point it evaluated if lower
        theta1 = np.clip(res.x, rnd.bounds.lb, rnd.bounds.ub)
        end_cost = float(rnd.cost(theta1)[0])
        answer = "feasible"
        if not np.isfinite(end_cost):
            answer, end_cost = "non-finite", np.inf
        elif not rnd.feasible(theta1):
            answer, end_cost = "infeasible", np.inf
        if rnd.best_cost < end_cost:
            theta1, end_cost = rnd.best_theta, rnd.best_cost
        accepted = bool(end_cost <= start_cost)
        if accepted:
            problem = problem.with_theta(theta1)
        else:
            end_cost = start_cost
            log.warning("iteration %d: no feasible improvement (%s)", it, res.message)
        total_nit += max(nit, 0)
        total_nfev += rnd.nfev
        rec = IterationRecord(
            iteration=it,
            degrees=problem.layout.degrees,
            n_variables=problem.layout.size,
            cost_start=start_cost,
            cost_end=end_cost,
            nit=nit,
            nfev=rnd.nfev,
            n_trajectory_evals=counter["traj"] - rnd.start_traj,
            success=bool(res.success),
            status=int(res.status),
            message=str(res.message),
            wall_time_s=time.perf_counter() - t_it,
            accepted=accepted,
            answer=answer,
            iteration_limit=nit >= settings.maxiter,
        )
        records.append(rec)
        history.append(end_cost)
        log.info(
            "iteration %d: degrees %s, %d variables, cost %.6g -> %.6g, nit %d, nfev %d, "
            "%.2f s (%s)",
            it,
            rec.degrees,
            rec.n_variables,
            start_cost,
            end_cost,
            nit,
            rec.nfev,
            rec.wall_time_s,
            rec.message,
        )
        stop = outer_stop(records, tol=settings.tol, max_iterations=settings.max_iterations)
        if stop.stop:
            break
        problem = problem.elevated()

    probe = _RoundObjective(
        prob=problem,
        objective=objective,
        constant_cost=constant_cost,
        scale=scale,
        settings=settings,
        l_max=l_max,
        counter={"traj": 0},
    )
    success, status, message = outcome(
        stop,
        records,
        initial_cost=cost0,
        final_cost=history[-1],
        final_feasible=probe.feasible(problem.theta()),
    )
    log.info("stop after round %d (%s): %s", stop.round, stop.criterion, message)

    return OptimisationResult(
        problem=problem,
        initial_problem=initial,
        cost=history[-1],
        cost_history=tuple(history),
        iterations=tuple(records),
        success=success,
        status=status,
        message=message,
        nit=total_nit,
        nfev=total_nfev,
        n_trajectory_evals=counter["traj"],
        wall_time_s=time.perf_counter() - t_wall,
        cpu_time_s=time.process_time() - t_cpu,
        stop=stop,
    )
