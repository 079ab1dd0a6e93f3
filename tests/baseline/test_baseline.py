"""Bezier dynamic-optimisation baseline (thesis chapter 6): IK, costs, optimiser, CLI."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from sts_pipeline import cli
from sts_pipeline.baseline import (
    CONTROL_NAMES,
    BaselineCost,
    BaselineSettings,
    TrialReference,
    build_problem,
    controls_to_states,
    leg_forward_kinematics,
    leg_inverse_kinematics,
    leg_inverse_kinematics_numerical,
    metrics,
    optimise_controls,
    reach_margin_and_jacobian,
    reference_torques,
    result_table,
    run_baseline,
    trapezoid_weights,
)
from sts_pipeline.model import FourLinkModel, winter_segments
from sts_pipeline.model.contact_geometry import calibrate_geometry
from sts_pipeline.model.contact_laws import THESIS_GAUSSIAN

DEG = np.pi / 180


def synthetic_trial(hz: float = 100.0, t_end: float = 4.0, t_start: float = 1.0, t_stand=2.6):
    """Thesis subject (Table 3.1) rising smoothly from its seated pose (contracts: b_x, b_y).

    Quintic blend of the link angles between the thesis's seated configuration and
    a standing one, with a forward lean of the HAT, exact rates and accelerations.
    """
    seg = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=[0.17, 0.3717, 0.3771, 0.7742])
    model = FourLinkModel.from_segments(seg, b_x_m=0.3156, b_y_m=0.0403)
    q_sit = np.array([203.0, 170.47, 254.80, 184.61]) * DEG
    q_stand = np.array([203.0, 176.0, 183.0, 178.0]) * DEG
    t = np.arange(0.0, t_end + 1e-9, 1 / hz)
    D = t_stand - t_start
    s = np.clip((t - t_start) / D, 0, 1)
    w = 10 * s**3 - 15 * s**4 + 6 * s**5
    dw = (30 * s**2 - 60 * s**3 + 30 * s**4) / D
    ddw = (60 * s - 180 * s**2 + 120 * s**3) / D**2
    bump = np.sin(np.pi * s) ** 2
    dbump = np.pi * np.sin(2 * np.pi * s) / D
    ddbump = 2 * np.pi**2 * np.cos(2 * np.pi * s) / D**2
    ddbump[(s <= 0) | (s >= 1)] = 0.0
    dq = q_stand - q_sit
    phi = q_sit + w[:, None] * dq
    dphi = dw[:, None] * dq
    ddphi = ddw[:, None] * dq
    lean = -35.0 * DEG
    phi[:, 3] += lean * bump
    dphi[:, 3] += lean * dbump
    ddphi[:, 3] += lean * ddbump
    t_so = t_start + 0.35 * D
    i_so = int(round(t_so * hz))
    geom = calibrate_geometry(model, phi[:1], phi[i_so : i_so + 1], seat_height_m=0.45)
    model = model.with_contact_geometry(geom)
    ref = TrialReference(
        time_s=t,
        phi=phi,
        dphi=dphi,
        ddphi=ddphi,
        t_rise_start_s=t_start,
        t_standing_s=t_stand,
        t_seat_off_s=t_so,
    )
    return model, ref, THESIS_GAUSSIAN


@pytest.fixture(scope="module")
def trial():
    return synthetic_trial()


# ------------------------------------------------------------------ kinematics
def test_leg_ik_round_trip_closed_form_model_fk_and_numerical(trial):
    model, ref, _ = trial
    l2, l3 = model.l[1], model.l[2]
    rng = np.random.default_rng(0)
    phi2 = rng.uniform(160, 185, 50) * DEG
    flex = rng.uniform(1, 110, 50) * DEG
    phi3 = phi2 + flex
    q = np.column_stack([np.full(50, ref.phi[0, 0]), phi2, phi3, np.full(50, np.pi)])
    pos = model.joint_positions(q)
    X, Y = (pos[:, 3] - pos[:, 1]).T
    assert np.allclose(leg_forward_kinematics(phi2, phi3, l2, l3), (X, Y), atol=1e-14)
    a2, a3, excess = leg_inverse_kinematics(X, Y, l2, l3)
    assert np.all(excess == 0)
    assert np.max(np.abs(a2 - phi2)) < 1e-10 and np.max(np.abs(a3 - phi3)) < 1e-10
    guess = np.column_stack([phi2, phi3]) + 0.05
    num = leg_inverse_kinematics_numerical(model, ref.phi[0, 0], X[:10], Y[:10], guess[:10])
    assert np.max(np.abs(num - np.column_stack([phi2, phi3])[:10])) < 1e-9


def test_leg_ik_reports_the_reach_excess():
    phi2, phi3, excess = leg_inverse_kinematics(np.array([0.0]), np.array([1.0]), 0.4, 0.4)
    assert np.isclose(excess[0], 0.2)
    assert np.isclose(phi2[0], np.pi, atol=1e-5) and np.isclose(phi3[0], np.pi, atol=1e-5)


def test_controls_to_states_rates_match_differentiated_ik(trial):
    model, ref, _ = trial
    l2, l3 = model.l[1], model.l[2]
    t = np.linspace(0, 1, 401)
    X = 0.1 * np.sin(2 * t) - 0.2
    Y = 0.5 + 0.1 * t**2
    P = np.pi + 0.3 * np.cos(3 * t)
    q, dq, ddq, _ = controls_to_states(
        l2=l2,
        l3=l3,
        phi1=3.5,
        X=(X, 0.2 * np.cos(2 * t), -0.4 * np.sin(2 * t)),
        Y=(Y, 0.2 * t, np.full_like(t, 0.2)),
        phi4=(P, -0.9 * np.sin(3 * t), -2.7 * np.cos(3 * t)),
    )
    dt = t[1] - t[0]
    fd1 = np.gradient(q, dt, axis=0)
    fd2 = np.gradient(dq, dt, axis=0)
    assert np.allclose(fd1[2:-2], dq[2:-2], atol=2e-4)
    assert np.allclose(fd2[2:-2], ddq[2:-2], atol=2e-3)
    assert np.all(q[:, 0] == 3.5) and np.all(dq[:, 0] == 0) and np.all(ddq[:, 0] == 0)


def test_full_model_with_phi1_held_equals_the_fixed_foot_model(trial):
    model, ref, _ = trial
    q, dq, ddq = ref.phi.copy(), ref.dphi.copy(), ref.ddphi.copy()
    dq[:, 0] = ddq[:, 0] = 0.0
    phi1 = q[0, 0]
    q[:, 0] = phi1
    full = model.inverse_dynamics(q, dq, ddq)
    fixed = model.with_fixed_foot(phi1).inverse_dynamics(q[:, 1:], dq[:, 1:], ddq[:, 1:])
    assert np.allclose(full[:, 1:], fixed, rtol=1e-12, atol=1e-9)


# ------------------------------------------------------------------ problem set-up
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


def test_chain_gradient_equals_full_finite_difference_gradient(trial):
    from sts_pipeline.baseline import _RoundObjective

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


def test_static_parts_cost_is_gravity_torque_squared(trial):
    model, ref, _ = trial
    prob, phi1, _ = build_problem(model=model, reference=ref, settings=BaselineSettings())
    cost = BaselineCost(model=model, contact=None, phi1=phi1, weights=np.ones(1))
    ctrl = [(np.array([[v]]), np.zeros((1, 1)), np.zeros((1, 1))) for v in prob.initial_values]
    f, parts = cost.integrand(ctrl)
    q = parts["q"][0, 0]
    tau = model.joint_torques(model.inverse_dynamics(q, np.zeros(4), np.zeros(4)))
    assert np.isclose(f[0, 0], np.sum(tau[:3] ** 2), rtol=1e-12)
    # gravity torque only: -g(q) cumulated
    assert np.allclose(parts["Gamma"][0, 0], -model.gravity_forces(q), atol=1e-9)


# ------------------------------------------------------------------ optimiser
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


def test_baseline_lowers_the_cost_monotonically_and_reports_status(trial):
    model, ref, contact = trial
    s = BaselineSettings(max_iterations=3, grid_hz=40.0)
    res = run_baseline(model=model, reference=ref, contact=contact, settings=s)
    opt = res.optimisation
    hist = np.array(opt.cost_history)
    assert len(hist) == len(opt.iterations) + 1
    assert np.all(np.diff(hist) <= 0), hist
    # a real decrease, not "ended where it started"
    assert hist[-1] < 0.8 * hist[0]
    assert all(r.accepted for r in opt.iterations)
    assert opt.iterations[0].success and opt.iterations[0].status == 0
    assert opt.status in (0, 1) and isinstance(opt.message, str) and opt.message
    assert opt.nfev == sum(r.nfev for r in opt.iterations) > 0
    assert [r.degrees[0] for r in opt.iterations] == [3, 4, 5][: len(opt.iterations)]
    # no torque peak hides between the samples of the cost grid
    fine = res.extra["final_cost_fine_grid"]
    assert abs(fine - opt.cost) < 0.05 * opt.cost, (fine, opt.cost)
    # the numerical IK agrees with the closed form on the result
    assert res.ik_crosscheck_max_rad < 1e-8
    # hip-height bound and reach hold along the result
    X, Y = res.controls["hip_x"], res.controls["hip_y"]
    y0, yf = Y[0], Y[-1]
    assert np.all(Y <= max(y0, yf) + 1e-9) and np.all(Y >= min(y0, yf) - 1e-9)
    assert np.all(np.hypot(X, Y) <= model.l[1] + model.l[2] + 1e-9)
    # endpoints are the measured ones and phi1 is held
    assert np.allclose(res.q[0], ref.phi[0], atol=1e-9)
    assert np.allclose(res.q[:, 0], ref.phi[0, 0])
    # torques: per side = half of the both-sides joint torques from Gamma
    assert np.allclose(res.tau_per_side, 0.5 * model.joint_torques(res.Gamma))
    table = result_table(res)
    assert table.shape[0] == ref.time_s.size and "tau_knee_Nm_per_side" in table
    tau_ref = reference_torques(model, contact, ref)
    m = metrics(res, ref, tau_model_ref=(ref.time_s, tau_ref), tau_measured_ref=None)
    assert set(m["angle_err_max_rad"]) == {"phi1", "phi2", "phi3", "phi4"}
    assert set(m["e2_rms_Nm_per_side"]) == {"hip", "knee", "ankle", "toe"}
    assert "e3_skipped" in m


def test_rejects_rise_without_duration(trial):
    model, ref, _ = trial
    bad = replace(ref, t_standing_s=ref.t_rise_start_s)
    with pytest.raises(ValueError):
        build_problem(model=model, reference=bad, settings=BaselineSettings())


# ------------------------------------------------------------------ command line
def _write_inputs(tmp_path, trial):
    model, ref, contact = trial
    sag = tmp_path / "sagittal" / "S" / "T.parquet"
    sag.parent.mkdir(parents=True)
    cols = {"time_s": ref.time_s}
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = ref.phi[:, i]
        cols[f"dphi{i + 1}_rad_s"] = ref.dphi[:, i]
        cols[f"ddphi{i + 1}_rad_s2"] = ref.ddphi[:, i]
    pd.DataFrame(cols).to_parquet(sag, index=False)
    events = {
        "rises": [
            {
                "start_s": ref.t_rise_start_s,
                "seat_off_s": ref.t_seat_off_s,
                "standing_s": ref.t_standing_s,
                "complete": True,
            }
        ],
        "selected_rise": 0,
        "seat_off_s": ref.t_seat_off_s,
    }
    (sag.parent / "T.events.json").write_text(json.dumps(events))
    mpath = tmp_path / "model" / "S.json"
    mpath.parent.mkdir(parents=True)
    mpath.write_text(json.dumps(model.to_json_dict()))
    cpath = tmp_path / "contact" / "gaussian.json"
    cpath.parent.mkdir(parents=True)
    law = {
        "vertical": {
            "variable": "lambda",
            "a_N": list(contact.vertical.a),
            "b": list(contact.vertical.b),
            "c": list(contact.vertical.c),
        },
        "horizontal": {
            "variable": "eta",
            "a_N": list(contact.horizontal.a),
            "b": list(contact.horizontal.b),
            "c": list(contact.horizontal.c),
        },
        "contact_geometry": model.contact_geometry.to_json_dict(),
    }
    cpath.write_text(json.dumps(law, default=float))
    return sag, mpath, cpath


def test_cli_writes_parquet_and_json(tmp_path, trial):
    sag, mpath, cpath = _write_inputs(tmp_path, trial)
    out = tmp_path / "baseline" / "S" / "T.parquet"
    argv = ["baseline", "--sagittal", str(sag), "--model", str(mpath), "--contact", str(cpath)]
    argv += ["--out", str(out), "--max-iterations", "2", "--grid-hz", "30"]
    assert cli.main(argv) == 0
    table = pd.read_parquet(out)
    for col in ("time_s", "hip_x_rel_ankle_m", "hip_y_rel_ankle_m", "hat_phi_rad", "phi2_rad"):
        assert col in table
    for col in ("Gamma1_Nm", "tau_hip_Nm_per_side", "tau_toe_Nm_per_side", "chair_Fby_N"):
        assert col in table
    summary = json.loads(out.with_suffix(".json").read_text())
    for key in ("cost_history", "nit", "nfev", "final_cost", "wall_time_s", "success", "status"):
        assert key in summary
    assert summary["final_cost"] == summary["cost_history"][-1] < summary["cost_history"][0]
    assert len(summary["nfev_per_iteration"]) == len(summary["iterations"])
    m = summary["metrics"]
    assert "angle_err_max_rad" in m and "e2_rms_Nm_per_side" in m and "e3_skipped" in m
    assert summary["provenance"]["inputs"]
    # the chair force acts while seated and vanishes when standing
    assert table["chair_Fby_N"].iloc[0] > 0 and table["chair_Fby_N"].iloc[-1] == 0


def test_cli_bad_events_exit_2_and_no_output(tmp_path, trial, capsys):
    sag, mpath, _ = _write_inputs(tmp_path, trial)
    (sag.parent / "T.events.json").write_text(json.dumps({"rises": []}))
    out = tmp_path / "baseline" / "S" / "T.parquet"
    argv = ["baseline", "--sagittal", str(sag), "--model", str(mpath), "--out", str(out)]
    assert cli.main(argv) == 2
    assert "events.json" in capsys.readouterr().err
    assert not out.exists() and not out.with_suffix(".json").exists()


def test_exhausted_budget_is_reported_not_hidden(trial):
    model, ref, contact = trial
    s = BaselineSettings(max_iterations=3, grid_hz=40.0, maxfev=1)
    opt = run_baseline(model=model, reference=ref, contact=None, settings=s).optimisation
    assert not opt.success and opt.status == 2
    assert all(r.status == -2 and "maxfev" in r.message for r in opt.iterations)
    assert opt.cost_history[0] == opt.cost_history[-1]
