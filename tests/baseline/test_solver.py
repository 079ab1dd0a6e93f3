"""The iterative optimiser with degree elevation: gradients, a known optimum, the budget."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from baseline_factory import synthetic_trial

from sts_pipeline.baseline.cost import BaselineCost, trapezoid_weights
from sts_pipeline.baseline.problem import BaselineSettings, build_problem
from sts_pipeline.baseline.run import run_baseline
from sts_pipeline.baseline.solver import _RoundObjective, optimise_controls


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
    assert not opt.success and opt.status == 2
    assert all(r.status == -2 and "maxfev" in r.message for r in opt.iterations)
    assert opt.cost_history[0] == opt.cost_history[-1]
