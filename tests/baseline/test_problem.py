"""The baseline's control problem: initial curves (fig. 6.2, 6.8), layout, constraints."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from baseline_factory import synthetic_trial

from sts_pipeline.baseline.problem import CONTROL_NAMES, build_problem, reach_margin_and_jacobian
from sts_pipeline.baseline.settings import BaselineSettings


@pytest.fixture(scope="module")
def trial():
    return synthetic_trial()


def test_initial_curves_follow_fig_6_2_and_the_measurement(trial):
    model, ref, _ = trial
    prob, phi1, measured = build_problem(model=model, reference=ref, settings=BaselineSettings())
    assert np.isclose(phi1, ref.phi[0, 0])
    for k, name in enumerate(CONTROL_NAMES):
        seg = prob.motion[k]
        assert seg.degree == 3
        assert np.isclose(seg.values[0], measured[name][0]) and seg.values[0] == seg.values[1]
        assert np.isclose(seg.values[-1], measured[name][-1]) and seg.values[-1] == seg.values[-2]
        assert seg.times[0] == ref.t_rise_start_s and seg.times[-1] == ref.t_standing_s
        curve = prob.curve(k)
        v = curve.evaluate(ref.time_s)[0]
        assert np.allclose(v[ref.time_s <= ref.t_rise_start_s], measured[name][0])
        assert np.allclose(v[ref.time_s >= ref.t_standing_s], measured[name][-1])
    # the measured initialisation (fig. 6.8) fits the motion better than fig. 6.2
    prob_m, _, _ = build_problem(
        model=model, reference=ref, settings=BaselineSettings(init="measured")
    )
    for k, name in enumerate(CONTROL_NAMES):
        err_t = prob.curve(k).evaluate(ref.time_s)[0] - measured[name]
        err_m = prob_m.curve(k).evaluate(ref.time_s)[0] - measured[name]
        assert np.sqrt(np.mean(err_m**2)) < np.sqrt(np.mean(err_t**2))


def test_layout_round_trip_time_ordering_and_bounds(trial):
    model, ref, _ = trial
    prob, _, _ = build_problem(model=model, reference=ref, settings=BaselineSettings())
    prob = prob.elevated().elevated()
    theta = prob.theta()
    assert theta.size == 3 * ((5 - 1) + (5 - 3))
    back = prob.with_theta(theta)
    for a, b in zip(back.motion, prob.motion, strict=True):
        assert np.array_equal(a.times, b.times) and np.array_equal(a.values, b.values)
    A, b = prob.time_ordering()
    gaps = np.concatenate([np.diff(s.times) for s in prob.motion])
    assert np.allclose(A @ theta - b, gaps - prob.min_dt_du_s / 5, atol=1e-12)
    bounds = prob.bounds()
    st, sv = prob.layout.slices(1)
    y0, yf = prob.initial_values[1], prob.final_values[1]
    assert np.all(bounds.lb[sv] == min(y0, yf)) and np.all(bounds.ub[sv] == max(y0, yf))
    assert np.all(bounds.lb[st] == ref.t_rise_start_s)


def test_reach_jacobian_against_finite_differences(trial):
    model, ref, _ = trial
    prob, _, _ = build_problem(model=model, reference=ref, settings=BaselineSettings())
    prob = prob.elevated().elevated()
    rng = np.random.default_rng(2)
    theta = prob.theta() + rng.normal(scale=1e-3, size=prob.theta().size)
    l_max = float(model.l[1] + model.l[2])
    for rho in (None, 2000.0):
        g, J = reach_margin_and_jacobian(prob, theta, l_max, rho)
        h = 1e-7
        fd = np.column_stack(
            [
                (
                    reach_margin_and_jacobian(prob, theta + h * e, l_max, rho)[0]
                    - reach_margin_and_jacobian(prob, theta - h * e, l_max, rho)[0]
                )
                / (2 * h)
                for e in np.eye(theta.size)
            ]
        )
        assert np.allclose(J, fd, atol=1e-6)
    # the aggregate is conservative by at most ln(N) / rho
    g_all, _ = reach_margin_and_jacobian(prob, theta, l_max, None)
    g_ks, _ = reach_margin_and_jacobian(prob, theta, l_max, 2000.0)
    assert g_all.min() - np.log(g_all.size) / 2000.0 - 1e-12 <= g_ks[0] <= g_all.min()


def test_rejects_rise_without_duration(trial):
    model, ref, _ = trial
    bad = replace(ref, t_standing_s=ref.t_rise_start_s)
    with pytest.raises(ValueError):
        build_problem(model=model, reference=bad, settings=BaselineSettings())
