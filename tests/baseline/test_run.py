"""One baseline run on the synthetic trial: monotone cost, status, table, metrics."""

from __future__ import annotations

import numpy as np
import pytest
from baseline_factory import synthetic_trial, write_inputs

from sts_pipeline.baseline.run import (
    metrics,
    plausibility,
    reference_torques,
    result_table,
    run_baseline,
    trial_reference,
)
from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.errors import InputError
from sts_pipeline.io.trial import read_trial
from sts_pipeline.signal import smooth_trial
from sts_pipeline.verdict import VerdictLimits


@pytest.fixture(scope="module")
def trial():
    return synthetic_trial()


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
    # the verdicts judge the head path too: the model's head of the result's angles against
    # the model's head of the measured angles (before issue 29 the baseline JSON had none)
    _, verdict = plausibility(res, model, m, VerdictLimits(), reference=ref, contact=contact)
    head = model.head_pose(res.q)[:, :2] - model.head_pose(ref.phi)[:, :2]
    assert m["head_pos_err_max_m"] == pytest.approx(np.hypot(*head.T).max(), rel=1e-12)
    assert m["rise_completed"] is True  # the endpoints are the measured ones
    assert m["joint_angle_min_rad_reference"].keys() == {"knee", "hip"}
    assert m["peak_tau_Nm_per_side_reference"]["knee"] == pytest.approx(
        np.abs(tau_ref[:, 1]).max(), rel=1e-12
    )
    tight = VerdictLimits(head_drift_max_m=0.5 * m["head_pos_err_max_m"])
    _, strict = plausibility(res, model, m, tight, reference=ref, contact=contact)
    assert strict.reproduces.verdict == "deviates" and strict.verdict == "implausible"
    assert any(r.startswith("head up to") for r in strict.reproduces.reasons)
    assert verdict.to_json_dict()["verdict_reproduces"] in ("reproduces", "deviates")


def test_trial_reference_is_low_passed_as_simulate_s_reference(tmp_path, trial):
    """--lowpass-hz > 0: phi low-passed and rates re-derived by signal.smooth_trial on the
    whole trial (simulate's reference); 0: the table's angles and spline rates unchanged."""
    _, ref, _ = trial
    sag, _, _ = write_inputs(tmp_path, trial)
    raw = trial_reference(read_trial(sag), chair_force="gaussian", lowpass_hz=0.0)
    assert raw.lowpass_hz == 0.0
    assert np.array_equal(raw.phi, ref.phi) and np.array_equal(raw.ddphi, ref.ddphi)
    smooth = trial_reference(read_trial(sag), chair_force="gaussian", lowpass_hz=3.5)
    phi, dphi, ddphi, _ = smooth_trial(ref.time_s, ref.phi, {}, cutoff_hz=3.5)
    assert smooth.lowpass_hz == 3.5 and np.array_equal(smooth.time_s, raw.time_s)
    for got, want in ((smooth.phi, phi), (smooth.dphi, dphi), (smooth.ddphi, ddphi)):
        assert np.array_equal(got, want)
    assert not np.array_equal(smooth.ddphi, raw.ddphi)
    with pytest.raises(InputError, match="Nyquist"):
        trial_reference(read_trial(sag), chair_force="gaussian", lowpass_hz=60.0)
