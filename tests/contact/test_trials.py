"""Tests of the contact trials core (sts_pipeline.contact.trials): per-trial data, mean, COP."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from sts_pipeline.contact import trials as ct

W = 48.0 * 9.81


def test_seat_off_mean_identities():
    t = np.arange(0, 3.0, 0.01)
    base = dict(lam=0.5 + 0.1 * t, eta=0.4 + 0.2 * t, dlam=np.full_like(t, 0.1))
    base["deta"] = np.full_like(t, 0.2)

    def mk(name, shift, dF):
        return ct.TrialContact(
            name=name,
            time_s=t + shift,
            seat_off_s=2.0 + shift,
            Fbx_N=np.sin(t) + dF,
            Fby_N=100 * np.cos(t) - dF,
            **base,
        )

    mean = ct.seat_off_mean([mk("a", 0.0, 3.0), mk("b", 0.37, -3.0)], dt_s=0.01)
    # grid contains 0, spans the common part of [-2, 1) around seat-off
    assert np.any(mean.time_from_seat_off_s == 0.0)
    assert mean.time_from_seat_off_s[0] == pytest.approx(-2.0)
    assert mean.time_from_seat_off_s[-1] == pytest.approx(0.5)
    tt = mean.time_from_seat_off_s + 2.0
    np.testing.assert_allclose(mean.Fbx_mean_N, np.sin(tt), atol=1e-4)
    np.testing.assert_allclose(mean.Fbx_std_N, 3.0 * np.sqrt(2.0), rtol=1e-9)
    np.testing.assert_allclose(mean.Fby_std_N, 3.0 * np.sqrt(2.0), rtol=1e-6)
    np.testing.assert_allclose(mean.lambda_mean, 0.5 + 0.1 * tt, atol=1e-9)
    assert mean.n_trials == 2 and mean.trials == ("a", "b")
    assert set(mean.columns()) == set(ct.MeanForces.COLUMNS)


def test_cop_shift_statistics():
    t = np.arange(0, 3, 0.01)
    Fy = np.where(t < 2.0, 400.0, 0.0)
    dr = np.where(t < 1.0, 0.007, 0.007 + 0.07 * (t - 1.0))
    dr[(t > 1.5) & (t < 1.52)] = -0.09  # a negative excursion counts by magnitude
    s = ct.cop_shift(
        time_s=t, delta_r_m=dr, Fby_N=Fy, seat_off_s=2.0, rise_start_s=1.0, body_weight_N=W
    )
    assert s.seated_m == pytest.approx(0.007)
    assert s.max_before_seat_off_m == pytest.approx(0.09)
    assert s.time_of_max_from_seat_off_s == pytest.approx(-0.49, abs=0.011)


def test_trials_without_a_loaded_chair_are_skipped_with_the_reason():
    t = np.arange(0, 3.0, 0.01)
    table = pd.DataFrame({"time_s": t})
    with pytest.raises(ct.TrialSkipped, match="no chair plate"):
        ct.check_chair_force(table, body_weight_N=W)
    table["chair_Fx_N"] = np.nan
    table["chair_Fy_N"] = np.nan
    with pytest.raises(ct.TrialSkipped, match="no finite value"):
        ct.check_chair_force(table, body_weight_N=W)
    table["chair_Fx_N"] = 0.0
    table["chair_Fy_N"] = 0.04 * W
    with pytest.raises(ct.TrialSkipped, match="5 % of body weight"):
        ct.check_chair_force(table, body_weight_N=W)
    table["chair_Fy_N"] = 0.5 * W
    ct.check_chair_force(table, body_weight_N=W)
