"""Tests of the report's summary: metrics with known truth, reductions, the stage JSONs."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from sts_pipeline.report.summary import computed_metrics, json_metrics, reduce_max, reduce_rms


def test_reductions_are_exact():
    assert reduce_max({"phi1": -0.3, "phi2": 0.2, "phi3": None}) == 0.3
    assert reduce_max(None) is not None and math.isnan(reduce_max(None))
    assert reduce_rms([3.0, 4.0]) == pytest.approx(math.sqrt(12.5), rel=1e-15)
    assert reduce_rms(0.25) == 0.25


def test_json_metrics_reads_the_simulate_contract():
    summary = {
        "metrics": {
            "angle_err_max_rad": {"phi1": 0.01, "phi2": 0.04, "phi3": 0.02, "phi4": 0.0},
            "angle_err_rms_rad": {"phi1": 3.0, "phi2": 4.0, "phi3": 0.0, "phi4": 0.0},
            "rate_err_max_rad_s": {"phi1": 0.5},
            "head_pos_err_max_m": 0.003,
            "e2_max_Nm_per_side": {"hip": 5.0, "knee": -17.0, "ankle": 24.0, "toe": 2.4},
            "peak_tau_Nm_per_side": {"hip": 90.0, "knee": -67.0, "ankle": 37.0, "toe": None},
        },
        "wall_time_s": 0.012,
        "cost_history": [10.0, 8.0, 7.5],
        "nit": 2,
    }
    m = json_metrics(summary)
    assert m["angle_err_max_rad"] == 0.04
    assert m["angle_err_rms_rad"] == pytest.approx(math.sqrt(25 / 4), rel=1e-15)
    assert m["rate_err_max_rad_s"] == 0.5
    assert m["e2_max_knee_Nm_per_side"] == 17.0
    assert m["peak_tau_knee_Nm_per_side"] == 67.0
    assert "peak_tau_toe_Nm_per_side" not in m  # null stays absent, never 0
    assert (m["cost_initial"], m["cost_final"], m["n_iterations"]) == (10.0, 7.5, 2.0)
    assert m["compute_time_s"] == 0.012


def test_computed_metrics_known_truth():
    """Simulation = reference + known offsets on the same clock: exact maxima and RMS."""
    t = np.linspace(0.0, 2.0, 201)
    phi = np.stack([np.pi + 0.1 * np.sin(t * (i + 1)) for i in range(4)], axis=1)
    ref = pd.DataFrame({"time_s": t, **{f"phi{i + 1}_rad": phi[:, i] for i in range(4)}})
    offset = np.zeros_like(phi)
    offset[:, 2] = 0.03 * np.sin(np.pi * t / 2.0)  # max 0.03 at t = 1
    sim = pd.DataFrame(
        {"time_s": t, **{f"phi{i + 1}_rad": phi[:, i] + offset[:, i] for i in range(4)}}
    )
    sim["head_x_m"], sim["head_x_m_des"] = 0.3 + 0.0 * t, 0.3 + 0.0 * t
    sim["head_y_m"], sim["head_y_m_des"] = 1.5 + 0.004 * t / 2, 1.5 + 0.0 * t
    tau_ref = 50 * np.sin(t)
    sim["tau_knee_Nm_per_side"] = tau_ref + 2.0
    inv = pd.DataFrame(
        {
            "time_s": t,
            "tau_knee_model_Nm_per_side": tau_ref,
            "tau_knee_measured_Nm_per_side": tau_ref - 1,
        }
    )
    sim["tau_toe_Nm_per_side"] = np.nan  # the triple pendulum has no toe torque
    m = computed_metrics(sim, reference=ref, invdyn=inv)
    assert m["angle_err_max_rad"] == pytest.approx(0.03, rel=1e-12)
    expected_rms = math.sqrt(np.mean(offset**2))
    assert m["angle_err_rms_rad"] == pytest.approx(expected_rms, rel=1e-12)
    assert m["head_pos_err_max_m"] == pytest.approx(0.004, rel=1e-12)
    assert m["head_x_dev_max_m"] == 0.0
    assert m["e2_max_knee_Nm_per_side"] == pytest.approx(2.0, rel=1e-12)
    assert m["e3_max_knee_Nm_per_side"] == pytest.approx(3.0, rel=1e-12)
    assert m["peak_tau_knee_Nm_per_side"] == pytest.approx(np.max(np.abs(tau_ref + 2)), rel=1e-12)
    assert "e2_max_hip_Nm_per_side" not in m
    assert "peak_tau_toe_Nm_per_side" not in m  # all NaN: absent, and no warning


def test_an_unknown_family_is_a_row_by_its_label_with_its_verdict():
    """A method family the report does not know (an OpenSim 'moco' export) is not dropped:
    its row carries the label, the family, its metrics and its verdict."""
    from sts_pipeline.methods import Method
    from sts_pipeline.report.collect import Outcome
    from sts_pipeline.report.html import comparison_table_html
    from sts_pipeline.report.summary import build_summary

    method = Method("moco", "moco", "one", "", "moco", "moco", "OpenSim Moco tracking")
    summary = {
        "method": method.to_json_dict(),
        "success": True,
        "metrics": {"joint_angle_err_max_rad": {"ankle": 0.01, "knee": 0.03, "hip": 0.02}},
        "verdict": "implausible",
        "verdict_reasons": ["knee hyperextended to -9.0 deg (limit -5.0 deg)"],
        "wall_time_s": 2.0,
    }
    o = Outcome("s1", "t1", method, "ok", "", summary, None)
    table = build_summary([], [o])
    row = table[table["status"] == "ok"].iloc[0]
    assert (row["method"], row["variant"], row["verdict"]) == (
        "moco", "OpenSim Moco tracking", "implausible"
    )  # fmt: skip
    assert row["knee_angle_err_max_rad"] == pytest.approx(0.03)
    assert row["verdict_reasons"] == "knee hyperextended to -9.0 deg (limit -5.0 deg)"
    page = comparison_table_html(table)
    assert "OpenSim Moco tracking" in page and 'class="implausible l"' in page


def test_a_failed_run_has_the_verdict_failed():
    from sts_pipeline.methods import simulate_method
    from sts_pipeline.report.collect import Outcome
    from sts_pipeline.report.summary import build_summary

    m = simulate_method("two", "none", "analytic")
    o = Outcome("s1", "t1", m, "failed", "diverged at t = 3.1 s", {"success": False}, None)
    row = build_summary([], [o]).iloc[0]
    assert (row["verdict"], row["verdict_reasons"]) == ("failed", "diverged at t = 3.1 s")
