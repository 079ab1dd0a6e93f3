"""sts simulate: exact-model tracking, fast path == scipy path, failures, CLI contract."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from control_factory import contact_json_dict, demo_trial, synthetic_rise

from sts_pipeline.cli import main
from sts_pipeline.control.settings import OscSettings, SimulationSettings
from sts_pipeline.control.simulate import simulate_trial
from sts_pipeline.dynamics.invdyn import modelled_force_torques
from sts_pipeline.errors import SimulationError
from sts_pipeline.io.files import write_json
from sts_pipeline.methods import simulate_method
from sts_pipeline.model.joints import JOINT_NAMES

DEMO = demo_trial(t_end_s=3.0)


def _run(approach, posture, *, fast, contact=DEMO.contact, t_end_s=3.0, **osc_kw):
    osc = OscSettings.thesis_defaults(
        approach=approach, posture=posture, phi1_des_rad=float(DEMO.q[-1, 0]), **osc_kw
    )
    return simulate_trial(
        model=DEMO.model, contact=contact, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq,
        ddq=DEMO.ddq, settings=SimulationSettings(osc=osc, fast=fast, t_end_s=t_end_s),
    )  # fmt: skip


@pytest.mark.parametrize(("approach", "posture"), [("one", "inertia"), ("two", "general"),
                                                   ("triple", "none")])  # fmt: skip
def test_fast_path_equals_scipy_path(approach, posture):
    a = _run(approach, posture, fast=True)
    b = _run(approach, posture, fast=False)
    assert a.path == "fast" and b.path == "scipy"
    assert np.abs(a.q - b.q).max() < 1e-6
    assert np.abs(a.dq - b.dq).max() < 1e-5
    # the same step sequence: scipy's RK45 step control reproduced
    assert a.trajectory.nfev == b.trajectory.nfev
    np.testing.assert_allclose(a.gamma, b.gamma, atol=1e-5)


@pytest.mark.parametrize("approach", ["one", "two", "triple"])
def test_exact_model_zero_initial_error_tracks_the_task_to_integration_accuracy(approach):
    posture = "none" if approach == "triple" else "inertia"
    r = _run(approach, posture, fast=True)
    rows = [1, 2] if approach == "two" else [0, 1, 2]
    err = np.abs(r.head - r.head_des)[:, rows].max()
    assert err < 2e-6  # rtol 1e-5 / atol 1e-9 integration of a ~1 m, ~1 rad task
    if approach == "two":
        assert np.abs(r.head[:, 0] - r.head_des[:, 0]).max() > 1e-4  # x is not commanded
    if approach == "triple":
        assert np.all(r.q[:, 0] == DEMO.q[0, 0]) and np.all(np.isnan(r.gamma[:, 0]))


def test_posture_control_matters():
    """No posture control drifts the redundant joints far more than the inertia posture."""
    none = _run("one", "none", fast=True)
    inert = _run("one", "inertia", fast=True)
    e_none = np.abs(none.q - none.q_ref).max()
    e_inert = np.abs(inert.q - inert.q_ref).max()
    assert e_none > 3 * e_inert


def test_chair_force_changes_torques_not_motion():
    with_chair = _run("one", "inertia", fast=False, t_end_s=1.5)
    without = _run("one", "inertia", fast=False, contact=None, t_end_s=1.5)
    assert np.abs(with_chair.q - without.q).max() < 1e-8
    seated = with_chair.t < 0.5
    assert np.abs(with_chair.tau[seated] - without.tau[seated]).max() > 10.0


@pytest.mark.parametrize("fast", [True, False])
def test_diverging_setup_raises_with_the_time(fast):
    with pytest.raises(SimulationError, match=r"diverged|failed|non-finite") as info:
        _run("one", "inertia", fast=fast, k_task_1_s2=(-400.0, -400.0, -400.0))
    assert info.value.time_s is not None and 0.0 < info.value.time_s < 3.0


# --------------------------------------------------------------------------- CLI


def _write_inputs(tmp_path, *, invdyn: bool):
    d = DEMO
    sag = {"time_s": d.time_s}
    for i in range(4):
        sag[f"phi{i + 1}_rad"] = d.q[:, i]
        sag[f"dphi{i + 1}_rad_s"] = d.dq[:, i]
        sag[f"ddphi{i + 1}_rad_s2"] = d.ddq[:, i]
    paths = {"sagittal": tmp_path / "sag.parquet", "model": tmp_path / "model.json",
             "contact": tmp_path / "gaussian.json"}  # fmt: skip
    pd.DataFrame(sag).to_parquet(paths["sagittal"])
    write_json(paths["model"], d.model.to_json_dict())
    write_json(paths["contact"], contact_json_dict(d.contact))
    if invdyn:
        tau = modelled_force_torques(d.model, d.contact, d.q, d.dq, d.ddq)
        inv = {"time_s": d.time_s}
        for j, name in enumerate(JOINT_NAMES):
            inv[f"tau_{name}_model_Nm_per_side"] = tau[:, j]
            inv[f"tau_{name}_measured_Nm_per_side"] = tau[:, j] + 1.0
        paths["invdyn"] = tmp_path / "invdyn.parquet"
        pd.DataFrame(inv).to_parquet(paths["invdyn"])
    return paths


def _argv(paths, out, *extra):
    argv = ["simulate", "--out", str(out)]
    for k, v in paths.items():
        argv += [f"--{k}", str(v)]
    return argv + ["--t-end-s", "2.5", *extra]


def test_cli_writes_the_contract_parquet_and_json(tmp_path):
    paths = _write_inputs(tmp_path, invdyn=True)
    out = tmp_path / "sim" / "one_inertia_analytic.parquet"
    assert main(_argv(paths, out, "--approach", "one", "--posture", "inertia")) == 0
    table = pd.read_parquet(out)
    expected = ["time_s", "phi1_rad", "dphi4_rad_s", "ddphi2_rad_s2", "head_x_m", "head_x_m_des",
                "head_phi_rad_des", "Gamma1_Nm", "tau_knee_Nm_per_side", "chair_Fby_N",
                "feet_Fx_N", "feet_Fy_N", "feet_Mz_Nm", "feet_COPx_m"]  # fmt: skip
    assert set(expected) <= set(table.columns)
    assert table["time_s"].iloc[-1] == pytest.approx(2.5)
    assert np.diff(table["time_s"]).max() == pytest.approx(1e-3)
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["success"] and summary["controller"] == "analytic"
    m = summary["metrics"]
    assert m["head_pos_err_max_m"] < 1e-5
    assert set(m["e2_rms_Nm_per_side"]) == set(JOINT_NAMES)
    # e3 is e2 shifted by the 1 N m offset of the fake measured torques
    for j in JOINT_NAMES:
        assert m["e3_max_Nm_per_side"][j] <= m["e2_max_Nm_per_side"][j] + 1.0 + 1e-9
    assert summary["solver"]["path"] == "fast" and summary["nfev"] > 0
    # the test rise (control_factory: a minimum-jerk blend from a seated pose whose centre of
    # mass is 0.25 m behind the heel) puts the COP behind the heel after seat-off; the run
    # tracks it exactly, so its COP leaves the foot exactly as often as its reference's
    # does: plausible (the verdict judges what the simulation adds), both fractions recorded
    assert summary["verdict"] == "plausible" and summary["verdict_reasons"] == []
    assert m["feet_cop_outside_fraction"] > 0.2
    assert m["feet_cop_outside_fraction"] == pytest.approx(
        m["feet_cop_outside_fraction_reference"], abs=0.01
    )
    assert summary["verdict_limits"]["knee_min_rad"] == pytest.approx(-np.radians(5.0))
    assert set(m["joint_angle_err_max_rad"]) == {"ankle", "knee", "hip"}
    assert m["feet_cop_outside_fraction"] is not None and len(m["feet_support_m"]) == 2
    assert summary["settings"]["osc"]["k_task_1_s2"] == [50.0, 50.0, 50.0]
    assert "provenance" in summary
    # the run says what it is (methods.simulate_method); no events file beside sag.parquet
    assert summary["method"] == simulate_method("one", "inertia", "analytic").to_json_dict()
    assert summary["method"]["key"] == out.stem and summary["method"]["family"] == "osc"
    assert sorted(summary["provenance"]["inputs"]) == sorted(str(p) for p in paths.values())


def test_cli_without_invdyn_skips_e3_with_a_reason(tmp_path):
    paths = _write_inputs(tmp_path, invdyn=False)
    out = tmp_path / "two_general_analytic.parquet"
    assert main(_argv(paths, out, "--approach", "two", "--posture", "general", "--no-fast")) == 0
    m = json.loads(out.with_suffix(".json").read_text())["metrics"]
    assert "e3_skipped" in m and "e2_max_Nm_per_side" in m
    assert m["head_x_dev_max_m"] > 1e-4


def test_cli_divergence_is_one_line_exit_2_and_no_output(tmp_path, capsys):
    paths = _write_inputs(tmp_path, invdyn=False)
    out = tmp_path / "bad.parquet"
    code = main(_argv(paths, out, "--k", "-400", "-400", "-400"))
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "at t =" in err[0] and "sag.parquet" in err[0]
    assert not out.exists() and not out.with_suffix(".json").exists()
    assert not list(tmp_path.glob(".bad*"))


def test_cli_bad_input_missing_angles(tmp_path, capsys):
    paths = _write_inputs(tmp_path, invdyn=False)
    pd.DataFrame({"time_s": DEMO.time_s}).to_parquet(paths["sagittal"])
    out = tmp_path / "x.parquet"
    assert main(_argv(paths, out)) == 2
    assert "phi1_rad" in capsys.readouterr().err
    assert not out.exists()


def test_cli_qp_weak_knee(tmp_path):
    paths = _write_inputs(tmp_path, invdyn=False)
    out = tmp_path / "one_inertia_qpweak.parquet"
    argv = _argv(paths, out, "--controller", "qp", "--torque-limit-scale", "1", "0.45", "1",
                 "--control-rate-hz", "200")  # fmt: skip
    assert main(argv) == 0
    s = json.loads(out.with_suffix(".json").read_text())
    assert s["controller"] == "qpweak"
    method = s["method"]
    assert (method["key"], method["family"], method["controller"]) == (
        "one_inertia_qpweak", "qp_whatif", "qp")  # fmt: skip
    assert "knee strength 45 %" in method["label"]
    table = pd.read_parquet(out)
    assert table["tau_knee_Nm_per_side"].abs().max() <= 0.45 * 160.0 * (1 + 1e-6)
    assert s["solver"]["qp"]["n_torque_bound_active"] > 0


def test_triple_pendulum_survives_a_head_path_beyond_its_reach():
    """Straight-leg standing with a rocking foot: the fixed-foot leg cannot reach the measured
    hip; the singularity-robust inverse keeps the run finite (fast == scipy)."""
    q_sit, q_stand = DEMO.q[0].copy(), np.array([DEMO.q[0, 0], np.pi, np.pi, np.pi])
    kw = {"q_sit": q_sit, "q_stand": q_stand, "t_start_s": 0.5, "duration_s": 1.5}
    q, dq, ddq = synthetic_rise(DEMO.time_s, foot_rock_rad=-0.035, **kw)
    q[:, 0] -= 0.01 * np.clip(DEMO.time_s - 0.5, 0, 1.5) / 1.5  # the foot ends tilted back
    osc = OscSettings.thesis_defaults(approach="triple", posture="none", phi1_des_rad=q[-1, 0])
    runs = [
        simulate_trial(
            model=DEMO.model,
            contact=DEMO.contact,
            time_s=DEMO.time_s,
            q=q,
            dq=dq,
            ddq=ddq,
            settings=SimulationSettings(osc=osc, fast=fast, t_end_s=3.0),
        )  # fmt: skip
        for fast in (True, False)
    ]
    fixed = DEMO.model.with_fixed_foot(float(q[0, 0]))
    hip = DEMO.model.joint_positions(q)[:, 3]
    reach = np.linalg.norm(hip - fixed.joint_positions(q[0, 1:])[1], axis=1)
    assert reach.max() > DEMO.model.l[1] + DEMO.model.l[2]  # the target is out of reach
    a, b = runs
    # at the stretched-leg singularity the motion is ill-conditioned: round-off differences
    # of the two paths grow to ~1e-3 rad (regular runs agree to 1e-11, test above)
    assert np.abs(a.q - b.q).max() < 1e-2
    assert 1e-4 < np.abs(a.head - a.head_des)[:, :2].max() < 0.05


def test_cli_knee_angle_limit_run_names_its_limit(tmp_path):
    paths = _write_inputs(tmp_path, invdyn=False)
    out = tmp_path / "one_inertia_qplimit.parquet"
    argv = _argv(paths, out, "--controller", "qp", "--angle-limits", "nan", "nan", "nan", "nan",
                 "0.1", "nan", "nan", "nan", "--label", "qplimit", "--control-rate-hz", "100",
                 "--t-end-s", "0.3")  # fmt: skip
    assert main(argv) == 0
    method = json.loads(out.with_suffix(".json").read_text())["method"]
    assert method == simulate_method("one", "inertia", "qplimit", knee_min_rad=0.1).to_json_dict()


# --------------------------------------------------------------------------- gains


def _settings(*argv: str):
    import argparse

    from sts_pipeline.stages import simulate as stage

    parser = argparse.ArgumentParser()
    stage.add_arguments(parser)
    args = parser.parse_args(["--sagittal", "s", "--model", "m", "--out", "o", *argv])
    return stage.settings_from_args(args, phi1_des_rad=3.0)


@pytest.mark.parametrize(
    ("approach", "posture"), [("one", "inertia"), ("two", "general"), ("triple", "none")]
)
def test_config_defaults_are_the_thesis_gains_the_cli_defaults_to(approach, posture):
    """The schema's simulate.gains defaults, passed as options the way common.smk's
    controller_gains does, give the settings of a run without them (identical outputs)."""
    from sts_pipeline.config_schema import config_schema
    from sts_pipeline.control.settings import THESIS_GAINS, THESIS_GENERAL_INVERSE

    schema = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"
    sim = config_schema(schema)["properties"]["simulate"]["properties"]  # + declared options
    assert sim["phi1_des_rad"].get("default") is None  # the trial's last foot angle
    g = {k: v["default"] for k, v in sim["gains"]["properties"][approach]["properties"].items()}
    thesis = THESIS_GAINS[approach]
    assert (g["k_task_1_s2"], g["xi_task_1_s"]) == (list(thesis["k"]), list(thesis["xi"]))
    options = ["--k", *map(str, g["k_task_1_s2"]), "--xi", *map(str, g["xi_task_1_s"])]
    if approach != "triple":
        assert (g["k_posture_1_s2"], g["xi_posture_1_s"]) == (
            thesis["k_posture"], thesis["xi_posture"])  # fmt: skip
        assert tuple(g["general_inverse"]) == THESIS_GENERAL_INVERSE[approach]
        options += ["--k-posture", str(g["k_posture_1_s2"]),
                    "--xi-posture", str(g["xi_posture_1_s"])]  # fmt: skip
    if posture == "general":
        options += ["--general-inverse", *map(str, g["general_inverse"])]
    plain = _settings("--approach", approach, "--posture", posture)
    assert _settings("--approach", approach, "--posture", posture, *options) == plain
    assert plain.osc.k_task_1_s2 == tuple(thesis["k"])


def test_gain_options_override_the_thesis_values():
    s = _settings("--approach", "two", "--posture", "general", "--k", "40", "60",
                  "--xi-posture", "90", "--phi1-des-rad", "3.1")  # fmt: skip
    assert s.osc.k_task_1_s2 == (40.0, 60.0) and s.osc.xi_task_1_s == (15.0, 20.0)
    assert (s.osc.k_posture_1_s2, s.osc.xi_posture_1_s) == (150.0, 90.0)
    assert s.osc.general_inverse == (1.0, -0.3, 0.1, 0.0) and s.osc.phi1_des_rad == 3.1
