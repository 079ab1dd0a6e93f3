"""The iterative optimiser with degree elevation: gradients, a known optimum, the budget,
the outer stopping rule."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from baseline_factory import synthetic_trial

from sts_pipeline.baseline.cost import BaselineCost, trapezoid_weights
from sts_pipeline.baseline.problem import build_problem
from sts_pipeline.baseline.run import run_baseline
from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.baseline.solver import (
    STATUS_CONVERGED,
    STATUS_DIVERGED,
    STATUS_INFEASIBLE,
    STATUS_NO_IMPROVEMENT,
    STATUS_PLATEAU,
    STATUS_ROUND_BUDGET,
    IterationRecord,
    _RoundObjective,
    optimise_controls,
    outcome,
    outer_stop,
)


@pytest.fixture(scope="module")
def trial():
    return synthetic_trial()


def test_chain_gradient_equals_full_finite_difference_gradient(trial):
    model, ref, contact = trial
    s = BaselineSettings()
    prob, phi1, _ = build_problem(model=model, reference=ref, settings=s)
    prob = prob.elevated().elevated()
    rng = np.random.default_rng(1)
    theta = prob.theta() + rng.normal(scale=3e-3, size=prob.theta().size)
    cost = BaselineCost(
        model=model, contact=None, phi1=phi1, weights=trapezoid_weights(prob.grid_s)
    )
    grads = {}
    for mode, step in (("chain", 6e-6), ("fd", 6e-6), ("fd", 2e-6)):
        rnd = _RoundObjective(
            prob=prob,
            objective=cost,
            constant_cost=0.0,
            scale=1.0,
            settings=replace(s, gradient=mode, fd_step=step),
            l_max=None,
            counter={"traj": 0},
        )
        c, g = rnd._value_and_grad(theta)
        grads[(mode, step)] = (c, g)
    c0, g0 = grads[("chain", 6e-6)]
    for key in (("fd", 6e-6), ("fd", 2e-6)):
        c1, g1 = grads[key]
        assert np.isclose(c0, c1, rtol=1e-12)
        assert np.max(np.abs(g1 - g0)) < 2e-5 * np.max(np.abs(g0))


class _Tracking:
    """Pure tracking cost sum_k int (v_k - target_k)^2 dt: its minimiser is the target."""

    def __init__(self, grid, targets):
        self.w = trapezoid_weights(grid)
        self.targets = targets

    def __call__(self, controls):
        return sum(
            ((c[0] - tg) ** 2) @ self.w for c, tg in zip(controls, self.targets, strict=True)
        )

    def value_and_sample_gradient(self, controls):
        value = float(self(controls)[0])
        G = [
            [2 * (c[0][0] - tg) * self.w, np.zeros_like(self.w), np.zeros_like(self.w)]
            for c, tg in zip(controls, self.targets, strict=True)
        ]
        return value, G


def test_known_optimum_tracking_the_measured_bezier_fit_is_recovered(trial):
    model, ref, _ = trial
    s = BaselineSettings(max_iterations=3, tol=1e-12, ftol=1e-14, maxiter=300)
    fit, _, _ = build_problem(
        model=model, reference=replace(ref), settings=replace(s, init="measured")
    )
    # target: the measured curves' Bezier fits (degree 5, fig. 6.8); start: fig. 6.2 (degree 3)
    targets = [fit.evaluate_curve_batch(k, fit.theta()[None])[0][0] for k in range(3)]
    start, _, _ = build_problem(model=model, reference=ref, settings=s)
    # the fit's values may exceed the hip-height bounds only if the data did; keep it feasible
    start = replace(start, value_bounds=((None, None),) * 3)
    obj = _Tracking(start.grid_s, targets)
    res = optimise_controls(start, obj, settings=s)
    hist = np.array(res.cost_history)
    assert np.all(np.diff(hist) <= 0)
    assert hist[0] > 1e-3
    assert res.cost < 1e-7 * hist[0]
    for k in range(3):
        got = res.problem.evaluate_curve_batch(k, res.problem.theta()[None])[0][0]
        assert np.max(np.abs(got - targets[k])) < 2e-4
    assert res.iterations[-1].degrees[0] >= 5


def test_exhausted_budget_is_reported_not_hidden(trial):
    model, ref, contact = trial
    s = BaselineSettings(max_iterations=3, grid_hz=40.0, maxfev=1)
    opt = run_baseline(model=model, reference=ref, contact=None, settings=s).optimisation
    assert not opt.success and opt.status == STATUS_NO_IMPROVEMENT
    assert opt.message.startswith("failed: no improvement") and "maxfev" in opt.message
    assert all(r.status == -2 and "maxfev" in r.message for r in opt.iterations)
    assert opt.cost_history[0] == opt.cost_history[-1]
    # two rounds without a gain: the loop stops on the plateau, not after all 3 rounds
    assert len(opt.iterations) == 2 and opt.stop.criterion == "plateau"


def test_rounds_ending_on_their_iteration_limit_still_give_a_usable_optimum(trial):
    model, ref, _ = trial
    s = BaselineSettings(max_iterations=3, grid_hz=40.0, maxiter=4)
    opt = run_baseline(model=model, reference=ref, contact=None, settings=s).optimisation
    assert all(r.iteration_limit and not r.success and r.status == 9 for r in opt.iterations)
    assert opt.cost < 0.9 * opt.cost_history[0]
    assert opt.success, opt.message
    assert opt.status in (STATUS_CONVERGED, STATUS_ROUND_BUDGET)
    assert opt.stop.round == len(opt.iterations)
    assert opt.stop.iteration_limit and opt.stop.inner_status == 9


def _records(costs, *, success=True, limit=False, answer="feasible", status=None):
    """Rounds with the cost history ``costs`` (initial first); the last round's flags."""
    recs = []
    for k in range(1, len(costs)):
        last = k == len(costs) - 1
        ok = success if last else True
        recs.append(
            IterationRecord(
                iteration=k,
                degrees=(2 + k,) * 3,
                n_variables=6 * k,
                cost_start=costs[k - 1],
                cost_end=costs[k],
                nit=200 if (last and limit) else 20,
                nfev=25,
                n_trajectory_evals=500,
                success=ok,
                status=(9 if limit else (0 if ok else 8)) if status is None else status,
                message="Iteration limit reached" if (last and limit) else "msg",
                wall_time_s=0.1,
                accepted=costs[k] <= costs[k - 1],
                answer=answer if last else "feasible",
                iteration_limit=last and limit,
            )
        )
    return recs


def _judge(costs, *, max_iterations=6, tol=1e-4, feasible=True, **flags):
    recs = _records(costs, **flags)
    stop = outer_stop(recs, tol=tol, max_iterations=max_iterations)
    return stop, outcome(
        stop, recs, initial_cost=costs[0], final_cost=costs[-1], final_feasible=feasible
    )


def test_the_demo_run_a_round_budget_ending_on_the_iteration_limit_is_not_a_failure():
    # thesis/trial05 of the demo (issue 29): round 6 stopped on SLSQP's limit, gained 0.86 %
    costs = [13160.8, 5771.1, 3120.5, 2430.4, 2121.2, 2005.5, 1988.3]
    stop, (success, status, message) = _judge(costs, success=False, limit=True)
    assert stop.criterion == "max_iterations" and stop.round == 6
    assert np.isclose(stop.gain, (2005.5 - 1988.3) / 2005.5)
    assert success and status == STATUS_ROUND_BUDGET
    assert "not converged" in message and "iteration limit" in message
    # the same history with budget left: go on elevating
    stop, _ = _judge(costs, max_iterations=8, success=False, limit=True)
    assert not stop.stop


def test_a_converged_gain_counts_whether_the_round_met_its_test_or_its_iteration_limit():
    costs = [100.0, 50.0, 40.0, 39.999]
    for flags in ({"success": True}, {"success": False, "limit": True}):
        stop, (success, status, message) = _judge(costs, **flags)
        assert stop.criterion == "converged" and stop.round == 3
        assert success and status == STATUS_CONVERGED and message.startswith("converged")
    # an optimiser failure (line search, status 8) with a small gain: one more round ...
    stop, _ = _judge(costs, success=False)
    assert not stop.stop
    # ... and a second one in a row is a plateau
    stop, (success, status, _) = _judge([*costs, 39.9985], success=False)
    assert stop.criterion == "plateau" and success and status == STATUS_PLATEAU
    # round 1 alone never converges: no elevation has been judged yet
    stop, _ = _judge([100.0, 99.999])
    assert not stop.stop


def test_a_run_fails_only_without_a_usable_optimum_and_says_why():
    stop, (success, status, message) = _judge([100.0, 100.0, 100.0], success=False)
    assert not success and status == STATUS_NO_IMPROVEMENT
    assert message.startswith("failed: no improvement")
    stop, (success, status, message) = _judge(
        [100.0, 100.0, 100.0], success=False, answer="non-finite"
    )
    assert not success and status == STATUS_NO_IMPROVEMENT  # an earlier round was finite
    recs = _records([100.0, 100.0, 100.0], success=False, answer="non-finite")
    recs = [replace(r, answer="non-finite") for r in recs]
    stop = outer_stop(recs, tol=1e-4, max_iterations=6)
    success, status, message = outcome(
        stop, recs, initial_cost=100.0, final_cost=100.0, final_feasible=True
    )
    assert not success and status == STATUS_DIVERGED and "diverged" in message
    stop, (success, status, message) = _judge([100.0, 60.0, 59.0], feasible=False)
    assert not success and status == STATUS_INFEASIBLE and "infeasible" in message
