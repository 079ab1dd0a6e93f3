"""Tests of the `invdyn` stage: exact identities on a synthetic rise with known forces.

The synthetic trial is built through the model core from an analytic motion
(q, dq, ddq exact) and a known chair law; the foot-plate reaction is what Newton
and the moment balance about the toe joint require. Then the whole-body residual
and the eq. 5.4 toe torque vanish, e1 vanishes with the true law, and e1 for a
perturbed measured force equals the moment of the perturbation about each joint.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sts_pipeline.cli import main as sts_main
from sts_pipeline.dynamics import invdyn
from sts_pipeline.dynamics import routes as invdyn_routes
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.model_files import read_gaussian_contact, read_model
from sts_pipeline.model import FourLinkModel, winter_segments
from sts_pipeline.model.contact_geometry import calibrate_geometry
from sts_pipeline.model.contact_laws import Gauss5, GaussianContact
from sts_pipeline.model.contact_ratios import displacement_ratio as _displacement_ratio
from sts_pipeline.model.contact_ratios import stretch_ratio as _stretch_ratio
from sts_pipeline.model.joints import JOINT_NAMES

MASS = 48.0
ANGLES_ = [f"phi{i}_rad" for i in range(1, 5)]
W = MASS * 9.81
PHI1 = 1.5 * np.pi - np.arcsin(0.067 / 0.17)
Q_SEATED = np.array([PHI1, np.radians(170.4704), np.radians(254.7995), np.radians(184.6103)])
Q_STAND = np.array([PHI1 + 0.02, np.pi, np.pi, np.pi])
BUMP = np.array([0.01, 0.25, 0.0, 0.6])  # foot rocking, shank tilt, trunk flexion [rad]
S_SO = 0.17
LAW = GaussianContact(
    vertical=Gauss5(
        a=np.array([0.62, 0.30, 0.08, 0.0, 0.0]) * W,
        b=[0.50, 0.66, 0.82, 0.5, 0.5],
        c=[0.16, 0.12, 0.065, 0.1, 0.1],
    ),
    horizontal=Gauss5(
        a=np.array([0.05, -0.025, 0.0, 0.0, 0.0]) * W,
        b=[0.55, 0.82, 0.5, 0.5, 0.5],
        c=[0.12, 0.06, 0.1, 0.1, 0.1],
    ),
)


def path(s):
    """q(s), q'(s), q''(s) of the rise path, s in [0, 1]."""
    s = np.asarray(s, dtype=float)[:, None]
    sn, cs = np.sin(np.pi * s), np.cos(np.pi * s)
    q = Q_SEATED + (Q_STAND - Q_SEATED) * s - BUMP * sn**2
    q1 = (Q_STAND - Q_SEATED) - BUMP * np.pi * 2 * sn * cs
    q2 = -BUMP * 2 * np.pi**2 * (cs**2 - sn**2)
    return q, q1, q2


@pytest.fixture(scope="module")
def model():
    table = winter_segments(height_m=1.59, mass_kg=MASS, lengths_m=[0.17, 0.3717, 0.3771, 0.7742])
    m = FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403)
    geom = calibrate_geometry(m, path([0.0])[0], path([S_SO])[0], 0.45)
    return m.with_contact_geometry(geom)


def stretch_ratio(model, q):
    return _stretch_ratio(model, q, model.contact_geometry)


@pytest.fixture(scope="module")
def trial(model):
    """Exact synthetic trial: q, dq, ddq, chair force from LAW, consistent foot plate."""
    dt, t_sit, rise = 0.01, 1.0, 1.6
    t = np.arange(0.0, t_sit + rise + 1.0 + 1e-9, dt)
    tau = np.clip((t - t_sit) / rise, 0.0, 1.0)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / rise
    dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / rise**2
    q, q1, q2 = path(s)
    dq = q1 * ds[:, None]
    ddq = q2 * ds[:, None] ** 2 + q1 * dds[:, None]
    fx, fy = LAW.forces(model, q, dq)
    lam = stretch_ratio(model, q)
    eta = _displacement_ratio(model, q, model.contact_geometry)
    standing_eta_below_1 = (lam >= 1.0) & (eta < 1.0)
    assert standing_eta_below_1.any()  # eta drops below 1 again while standing ...
    assert np.all(fx[lam >= 1.0] == 0.0)  # ... yet the law puts no shear on a standing body
    F_chair = np.stack([fx, fy], axis=1)
    Gamma = model.inverse_dynamics(q, dq, ddq, F_bx=fx, F_by=fy)
    tau_both = model.joint_torques(Gamma)
    a_com = model.com_acceleration(q, dq, ddq)
    F_feet = MASS * (a_com - np.array([0.0, -9.81])) - F_chair
    # the ground's moment about the toe joint is what the virtual toe joint supplies
    Mz = tau_both[:, 3]
    seat_off = float(t[np.argmax(stretch_ratio(model, q) >= 1.0)])
    return dict(
        t=t, q=q, dq=dq, ddq=ddq, F_chair=F_chair, F_feet=F_feet, Mz=Mz, tau=tau_both / 2,
        seat_off=seat_off,
    )  # fmt: skip


def test_exact_identities(model, trial):
    feet = invdyn.FeetReaction(
        Fx_N=trial["F_feet"][:, 0], Fy_N=trial["F_feet"][:, 1], Mz_origin_Nm=trial["Mz"]
    )
    res = invdyn.trial_inverse_dynamics(
        model,
        time_s=trial["t"],
        q=trial["q"],
        dq=trial["dq"],
        ddq=trial["ddq"],
        F_measured_N=trial["F_chair"],
        F_model_N=trial["F_chair"],
        feet=feet,
        residual_mask=np.ones(trial["t"].size, bool),
    )
    np.testing.assert_allclose(res.tau_Nm_per_side["measured"], trial["tau"], atol=1e-9)
    np.testing.assert_allclose(res.e1_Nm_per_side, 0.0, atol=1e-9)
    np.testing.assert_allclose(res.tau_toe_post_Nm_per_side, 0.0, atol=1e-9)
    summary = res.residual_summary()
    assert summary["residual_rms_N"] < 1e-9
    # joint torques are cumulative sums of Gamma from the top, halved per side
    G = res.Gamma_Nm["measured"]
    np.testing.assert_allclose(res.tau_Nm_per_side["measured"][:, 0], G[:, 3] / 2, atol=1e-12)
    np.testing.assert_allclose(res.tau_Nm_per_side["measured"][:, 3], G.sum(1) / 2, atol=1e-12)
    # standing at the end: static torques of plausible size (thesis: hip -6, knee -12, ankle 6)
    assert np.all(np.abs(res.tau_Nm_per_side["measured"][-1, :3]) < 30.0)


def test_e1_is_the_moment_of_the_force_difference(model, trial):
    """e1 = -(moment of dF about each joint) / 2; zero at the hip (thesis 5.1: no difference)."""
    n = trial["t"].size
    rng = np.random.default_rng(0)
    dF = rng.normal(0.0, 20.0, (n, 2))
    res = invdyn.trial_inverse_dynamics(
        model,
        time_s=trial["t"],
        q=trial["q"],
        dq=trial["dq"],
        ddq=trial["ddq"],
        F_measured_N=trial["F_chair"] + dF,
        F_model_N=trial["F_chair"],
        feet=None,
        residual_mask=np.ones(n, bool),
    )
    P_x, P_y = model.chair_points(trial["q"])
    joints = model.joint_positions(trial["q"])  # toe, ankle, knee, hip, head
    for j, (name, k) in enumerate((("hip", 3), ("knee", 2), ("ankle", 1), ("toe", 0))):
        O = joints[:, k]
        if name == "hip":
            expected = np.zeros(n)  # both points lie on the thigh, below the hip
        else:
            # F_bx acts at P_x, F_by at P_y: M_z = r_x F_y - r_y F_x
            expected = -((P_y[:, 0] - O[:, 0]) * dF[:, 1] - (P_x[:, 1] - O[:, 1]) * dF[:, 0])
        np.testing.assert_allclose(res.e1_Nm_per_side[:, j], expected / 2, atol=1e-9)
    assert res.residual_summary()["residual_rms_N"] is None  # no foot plate, no check


def write_trial(tmp: Path, model, trial, *, chair: bool, feet: bool, noise: float = 0.0):
    rng = np.random.default_rng(1)
    n = trial["t"].size
    cols = {"time_s": trial["t"]}
    for name, key in (("phi{}_rad", "q"), ("dphi{}_rad_s", "dq"), ("ddphi{}_rad_s2", "ddq")):
        for i in range(4):
            cols[name.format(i + 1)] = trial[key][:, i]
    if chair:
        cols["chair_Fx_N"] = trial["F_chair"][:, 0] + rng.normal(0, noise, n)
        cols["chair_Fy_N"] = trial["F_chair"][:, 1] + rng.normal(0, noise, n)
    if feet:
        cols["feet_Fx_N"] = trial["F_feet"][:, 0] + rng.normal(0, noise, n)
        cols["feet_Fy_N"] = trial["F_feet"][:, 1] + rng.normal(0, noise, n)
        cols["feet_COPx_m"] = trial["Mz"] / trial["F_feet"][:, 1]
        cols["feet_Mz_Nm"] = trial["Mz"]
    sag = tmp / "sagittal" / "S" / "trial01.parquet"
    sag.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(cols).to_parquet(sag, index=False)
    sag.with_name("trial01.events.json").write_text(json.dumps({"seat_off_s": trial["seat_off"]}))
    m = tmp / "model" / "S.json"
    m.parent.mkdir(parents=True, exist_ok=True)
    m.write_text(json.dumps({"subject": "S", "mass_kg": MASS, **model.to_json_dict()}))
    c = tmp / "contact" / "S" / "gaussian.json"
    c.parent.mkdir(parents=True, exist_ok=True)
    law = {
        k: {"a_N": list(v.a), "b": list(v.b), "c": list(v.c)}
        for k, v in (("vertical", LAW.vertical), ("horizontal", LAW.horizontal))
    }
    c.write_text(json.dumps({**law, "contact_geometry": model.contact_geometry.to_json_dict()}))
    return sag, m, c


def test_stage_with_all_plates(tmp_path, model, trial):
    sag, m, c = write_trial(tmp_path, model, trial, chair=True, feet=True, noise=1.5)
    out = tmp_path / "invdyn" / "S" / "trial01.parquet"
    argv = ["invdyn", "--sagittal", str(sag), "--model", str(m), "--contact", str(c)]
    assert sts_main([*argv, "--out", str(out), "--lowpass-hz", "0"]) == 0
    table = pd.read_parquet(out)
    summary = json.loads(out.with_suffix(".json").read_text())
    for src in ("measured", "model"):
        for i in range(1, 5):
            assert f"Gamma{i}_{src}_Nm" in table
        for joint in ("hip", "knee", "ankle", "toe"):
            assert f"tau_{joint}_{src}_Nm_per_side" in table
            assert f"e1_{joint}_Nm_per_side" in table
    assert "tau_toe_post_Nm_per_side" in table
    assert summary["forces_available"] == {
        "chair_measured": True,
        "chair_model": "gaussian",
        "feet": True,
    }
    # the residual is the plate noise: sqrt(2) * 1.5 N per component
    assert summary["residual_rms_N"] == pytest.approx(np.sqrt(2 * 2) * 1.5, rel=0.1)
    assert summary["e1_rms_Nm_per_side"]["hip"] == pytest.approx(0.0, abs=1e-9)
    assert 0.0 < summary["e1_rms_Nm_per_side"]["knee"] < 1.0
    np.testing.assert_allclose(
        table["tau_knee_model_Nm_per_side"], trial["tau"][:, 1], atol=1e-8
    )  # the model law is the true law
    # every file read is hashed in the provenance, the events file beside the table too
    hashed = set(summary["provenance"]["inputs"])
    assert hashed == {str(sag), str(events_path(sag)), str(m), str(c)}


def test_stage_without_chair_plate(tmp_path, model, trial):
    sag, m, _ = write_trial(tmp_path, model, trial, chair=False, feet=True)
    out = tmp_path / "invdyn" / "S" / "trial01.parquet"
    argv = ["invdyn", "--sagittal", str(sag), "--model", str(m), "--out", str(out)]
    assert sts_main([*argv, "--lowpass-hz", "0"]) == 0
    table = pd.read_parquet(out)
    summary = json.loads(out.with_suffix(".json").read_text())
    assert table["Fby_measured_N"].isna().all()  # never invented
    before = table["time_s"] < trial["seat_off"]
    assert table.loc[before, "Fby_model_N"].isna().all()
    assert (table.loc[~before, "Fby_model_N"] == 0.0).all()
    assert summary["forces_available"]["chair_model"] == "zero_after_seat_off"
    assert summary["residual_window"].startswith("after seat-off")
    assert summary["residual_n_samples"] == int((~before).sum())
    assert summary["residual_rms_N"] < 1e-8  # exact data, chair truly zero after seat-off
    assert any("no chair plate" in n for n in summary["notes"])


def test_stage_bad_input_exits_2(tmp_path, model, trial, capsys):
    sag, m, _ = write_trial(tmp_path, model, trial, chair=True, feet=True)
    pd.read_parquet(sag).drop(columns=["ddphi2_rad_s2"]).to_parquet(sag)
    out = tmp_path / "out.parquet"
    rc = sts_main(["invdyn", "--sagittal", str(sag), "--model", str(m), "--out", str(out)])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "ddphi2_rad_s2" in err[0]
    assert not out.exists() and not out.with_suffix(".json").exists()


def test_lowpass_recovers_torques_from_noisy_angles(tmp_path, model, trial):
    """Angle noise of 0.5 mrad ruins unsmoothed spline accelerations; 6 Hz fixes it."""
    from sts_pipeline.signal import quintic_derivatives

    noisy = dict(trial)
    rng = np.random.default_rng(5)
    noisy["q"] = trial["q"] + rng.normal(0.0, 5e-4, trial["q"].shape)
    d = [quintic_derivatives(trial["t"], noisy["q"][:, i]) for i in range(4)]
    noisy["dq"] = np.column_stack([v for v, _ in d])
    noisy["ddq"] = np.column_stack([a for _, a in d])
    sag, m, c = write_trial(tmp_path, model, noisy, chair=True, feet=True, noise=1.5)
    rms = {}
    for hz in ("0", "6"):
        out = tmp_path / f"out{hz}.parquet"
        argv = ["invdyn", "--sagittal", str(sag), "--model", str(m), "--contact", str(c)]
        assert sts_main([*argv, "--out", str(out), "--lowpass-hz", hz]) == 0
        table = pd.read_parquet(out)
        err = [
            table[f"tau_{j}_measured_Nm_per_side"].to_numpy() - trial["tau"][:, k]
            for k, j in enumerate(("hip", "knee", "ankle", "toe"))
        ]
        rms[hz] = np.sqrt(np.mean(np.square(err), axis=1))
        summary = json.loads(out.with_suffix(".json").read_text())
        assert summary["smoothing"].startswith("none" if hz == "0" else "6 Hz")
    assert np.all(rms["0"] > 10.0)  # unsmoothed: tens of N m of noise
    assert np.all(rms["6"] < 2.0)  # the acceptance bound per joint


@pytest.mark.slow
def test_ci_cohort_end_to_end_against_truth(tmp_path):
    """sts synth (ci) -> ingest -> sagittal -> model -> contact -> invdyn vs the truth files.

    Acceptance of issue 6 on the generator's cohort: the Gaussian law predicts the true
    chair force within 2 % BW RMS over the seated phase, torques match the true ones
    within 2 N m RMS per joint, the whole-body residual stays at the noise level.
    """
    from sts_pipeline.signal import smooth_trial

    raw = tmp_path / "raw"
    assert sts_main(["-q", "synth", "--subject", "ci", "--seed", "7", "--out", str(raw)]) == 0
    trials = ["trial01", "trial02"]
    sag = {}
    for tr in trials:
        ing = tmp_path / "ingest" / tr
        assert sts_main(["-q", "ingest", str(raw / f"{tr}.c3d"), "--out", str(ing)]) == 0
        sag[tr] = tmp_path / "sagittal" / f"{tr}.parquet"
        argv = ["-q", "sagittal", "--ingest-dir", str(ing), "--out", str(sag[tr])]
        argv += ["--foot-length-m", "0.17", "--head-offset-m", "0.1536", "--chair-plate", "1"]
        assert sts_main([*argv, "--feet-plate", "2", "--chair-height-m", "0.45"]) == 0
    model_path = tmp_path / "model.json"
    argv = ["-q", "model", "--sagittal", *map(str, sag.values()), "--out", str(model_path)]
    argv += ["--height-m", "1.59", "--mass-kg", "48", "--foot-length-m", "0.17"]
    argv += ["--body", "thesis_table_3_1"]  # the ci subject's truth (config/ci.yaml)
    assert sts_main([*argv, "--chair-height-m", "0.45", "--subject", "ci"]) == 0
    contact = tmp_path / "contact"
    argv = ["-q", "contact", "--model", str(model_path), "--sagittal", *map(str, sag.values())]
    assert sts_main([*argv, "--out-dir", str(contact)]) == 0
    m = read_model(model_path)
    law = read_gaussian_contact(contact / "gaussian.json")
    for tr in trials:
        out = tmp_path / "invdyn" / f"{tr}.parquet"
        argv = ["-q", "invdyn", "--sagittal", str(sag[tr]), "--model", str(model_path)]
        assert (
            sts_main([*argv, "--contact", str(contact / "gaussian.json"), "--out", str(out)]) == 0
        )
        truth = pd.read_parquet(raw / f"{tr}.truth.parquet")
        truth_json = json.loads((raw / f"{tr}.truth.json").read_text())
        table = pd.read_parquet(out)
        summary = json.loads(out.with_suffix(".json").read_text())
        # the fitted law on the measured kinematics vs the true chair force, seated phase
        s = pd.read_parquet(sag[tr])
        assert np.allclose(s["time_s"], truth["time_s"])
        q, _, _, _ = smooth_trial(s["time_s"].to_numpy(), s[ANGLES_].to_numpy(), {}, cutoff_hz=3.5)
        fx, fy = law.forces(m, q)
        seated = truth["time_s"].to_numpy() < truth_json["seat_off_s"]
        for f, col in ((fy, "chair_Fy_N"), (fx, "chair_Fx_N")):
            err = f[seated] - truth[col].to_numpy()[seated]
            assert np.sqrt(np.mean(err**2)) / W < 0.02, (tr, col)
        # The synthetic chair's COP moves on the seat (docs/synth.md, "Seated split"); invdyn
        # applies the measured chair force at that COP (--chair-point cop, the default), so
        # every route matches the truth, top-down knee and ankle while seated included.
        seated_frames = truth["time_s"].to_numpy() < truth_json["seat_off_s"]
        after = ~seated_frames
        assert summary["chair_point"]["frames_at_cop"] > 0.9 * seated_frames.sum()
        for joint, col, frames in (
            ("hip", "measured", slice(None)),
            ("knee", "measured", slice(None)),
            ("ankle", "measured", slice(None)),
            ("knee", "measured", seated_frames),
            ("ankle", "measured", seated_frames),
            ("knee", "bottomup", slice(None)),
            ("ankle", "bottomup", slice(None)),
            ("toe", "measured", after),
        ):
            err = table[f"tau_{joint}_{col}_Nm_per_side"] - truth[f"tau_{joint}_Nm_per_side"]
            assert np.sqrt(np.mean(err[frames] ** 2)) < 2.0, (tr, joint, col)
        assert summary["residual_rms_pct_bw"] < 1.5
        # bottom-up (foot plate upward) vs top-down (measured chair force) on the same body
        bu = summary["bottom_up"]
        print(f"{tr}: bottom-up - top-down RMS per side {bu['difference_rms_Nm_per_side']}")
        assert bu["top_down_source"] == "measured"
        d = table["bottomup_minus_topdown_knee_Nm_per_side"].to_numpy()
        assert np.sqrt(np.nanmean(d**2)) == pytest.approx(bu["difference_rms_Nm_per_side"]["knee"])
        assert np.sqrt(np.nanmean(d[after] ** 2)) < 5.0, tr
        assert max(bu["difference_rms_Nm_per_side"][j] for j in ("hip", "knee", "ankle")) < 2.0


def test_feet_reaction_and_residual_window_say_what_is_missing():
    t = np.linspace(0.0, 2.0, 5)
    fy = np.full(5, 400.0)
    feet, note = invdyn.feet_reaction({"feet_Fx_N": 0 * fy, "feet_Fy_N": fy}, 5)
    assert np.isnan(feet.Mz_origin_Nm).all() and "toe torque unavailable" in note
    cop = np.full(5, -0.05)
    feet, note = invdyn.feet_reaction({"feet_Fx_N": 0 * fy, "feet_Fy_N": fy, "feet_COPx_m": cop}, 5)
    np.testing.assert_array_equal(feet.Mz_origin_Nm, cop * fy)
    assert note is None
    feet, note = invdyn.feet_reaction({}, 5)
    assert feet is None and note.startswith("no foot plate")
    mask, window = invdyn.residual_window(t, has_chair=False, seat_off_s=1.0)
    np.testing.assert_array_equal(mask, t >= 1.0)
    assert window.startswith("after seat-off")
    assert not invdyn.residual_window(t, has_chair=False, seat_off_s=None)[0].any()
    assert invdyn.residual_window(t, has_chair=True, seat_off_s=None)[0].all()
    F = invdyn.zero_after_seat_off(t, 1.0)
    assert F.shape == (5, 2) and np.isnan(F[t < 1.0]).all() and (F[t >= 1.0] == 0.0).all()


def test_bottom_up_equals_top_down_on_consistent_data(model, trial):
    """Newton-Euler from the foot plate up reproduces the top-down torques exactly when the
    plates are consistent with the motion; a 10 N vertical plate error shows at every joint
    in proportion to its horizontal distance from the toe joint."""
    feet = invdyn.FeetReaction(
        Fx_N=trial["F_feet"][:, 0], Fy_N=trial["F_feet"][:, 1], Mz_origin_Nm=trial["Mz"]
    )
    q, dq, ddq = trial["q"], trial["dq"], trial["ddq"]
    tau, head = invdyn.bottom_up_torques(model, q, dq, ddq, feet=feet, F_chair_N=trial["F_chair"])
    np.testing.assert_allclose(tau, trial["tau"], atol=1e-8)
    np.testing.assert_allclose(head, 0.0, atol=1e-8)
    # without the chair force the hip (above the chair contact) changes, knee and below do not
    tau0, _ = invdyn.bottom_up_torques(model, q, dq, ddq, feet=feet, F_chair_N=None)
    np.testing.assert_allclose(tau0[:, 1:], trial["tau"][:, 1:], atol=1e-8)
    assert np.max(np.abs(tau0[:, 0] - trial["tau"][:, 0])) > 5.0
    # a vertical force error dF at the toe joint adds -dF * x(joint) / 2 per side
    dF = 10.0
    biased = invdyn.FeetReaction(
        Fx_N=feet.Fx_N, Fy_N=feet.Fy_N + dF, Mz_origin_Nm=feet.Mz_origin_Nm
    )
    tau_b, _ = invdyn.bottom_up_torques(model, q, dq, ddq, feet=biased, F_chair_N=trial["F_chair"])
    x = model.joint_positions(q)[:, [3, 2, 1], 0]  # hip, knee, ankle
    np.testing.assert_allclose(tau_b[:, :3] - trial["tau"][:, :3], -0.5 * dF * x, atol=1e-8)


def test_bottom_up_equals_top_down_with_the_centre_of_mass_off_the_links(model, trial):
    """With every centre of mass off its link line (p != 0: the HAT's trunk ahead of the
    hip-head line), Newton-Euler upward from a consistent plate still equals the top-down
    torques of the equations of motion, and p changes them (so the test sees p)."""
    seg = replace(model.segments, com_perp_m=np.array([0.01, -0.005, 0.01, 0.04]))
    off = FourLinkModel.from_segments(seg, b_x_m=model.b_x_m, b_y_m=model.b_y_m)
    q, dq, ddq, F_chair = trial["q"], trial["dq"], trial["ddq"], trial["F_chair"]
    tau_both = off.joint_torques(off.inverse_dynamics(q, dq, ddq, *F_chair.T))
    F_feet = off.total_mass_kg * (off.com_acceleration(q, dq, ddq) - [0.0, -9.81]) - F_chair
    feet = invdyn.FeetReaction(Fx_N=F_feet[:, 0], Fy_N=F_feet[:, 1], Mz_origin_Nm=tau_both[:, 3])
    tau, head = invdyn.bottom_up_torques(off, q, dq, ddq, feet=feet, F_chair_N=F_chair)
    np.testing.assert_allclose(tau, tau_both / 2, atol=1e-8)
    np.testing.assert_allclose(head, 0.0, atol=1e-8)
    assert np.max(np.abs(tau_both / 2 - trial["tau"])) > 5.0


def _run_stage(tmp_path, model, trial, *extra, chair=True, feet=True, contact=False, edit=None):
    sag, m, c = write_trial(tmp_path, model, trial, chair=chair, feet=feet)
    if edit is not None:
        edit(sag)
    out = tmp_path / "invdyn" / "S" / "trial01.parquet"
    argv = ["invdyn", "--sagittal", str(sag), "--model", str(m), "--out", str(out)]
    argv += ["--contact", str(c)] if contact else []
    assert sts_main([*argv, "--lowpass-hz", "0", *extra]) == 0
    return pd.read_parquet(out), json.loads(out.with_suffix(".json").read_text())


def _route(table):
    return np.array(invdyn_routes.ROUTES, dtype=object)[table["reported_route_code"].to_numpy()]


def _reported(table, joint):
    return table[f"tau_{joint}_reported_Nm_per_side"].to_numpy()


def test_stage_reports_bottom_up_after_seat_off_top_down_seated_with_a_chair_plate(
    tmp_path, model, trial
):
    table, summary = _run_stage(tmp_path, model, trial)
    seated = table["time_s"].to_numpy() < trial["seat_off"]
    route = _route(table)
    assert (route[seated] == "top_down").all() and (route[~seated] == "bottom_up").all()
    for j in JOINT_NAMES:  # exactly the route's value
        rep = _reported(table, j)
        np.testing.assert_array_equal(rep[seated], table[f"tau_{j}_measured_Nm_per_side"][seated])
        np.testing.assert_array_equal(rep[~seated], table[f"tau_{j}_bottomup_Nm_per_side"][~seated])
    block = summary["reported"]
    assert block["route_codes"] == {"0": "none", "1": "top_down", "2": "bottom_up"}
    assert block["frames_per_route"] == {"none": 0, "top_down": int(seated.sum()),
                                         "bottom_up": int((~seated).sum())}  # fmt: skip
    # this fixture's feet COP is not physical (the feet reaction is what the model needs,
    # 9 cm behind the heel while seated), so auto detects a chair on the plates; with a
    # chair plate the seated frames are top-down either way
    assert "behind the heel" in block["chair_on_foot_plates"]["reason"]
    gap = summary["route_difference"]
    assert max(gap["rms_Nm_per_side"].values()) < 1e-6  # consistent data, the same body
    assert gap["any_flagged"] is False


def test_stage_without_chair_plate_bottom_up_while_seated_without_hip(tmp_path, model, trial):
    table, _ = _run_stage(tmp_path, model, trial, "--chair-on-foot-plates", "false", chair=False)
    seated = table["time_s"].to_numpy() < trial["seat_off"]
    assert (_route(table) == "bottom_up").all()
    assert np.isnan(_reported(table, "hip")[seated]).all()  # the chair force is unknown
    np.testing.assert_array_equal(_reported(table, "knee"), table["tau_knee_bottomup_Nm_per_side"])


def test_stage_chair_on_the_foot_plates(tmp_path, model, trial):
    """Given or detected, the chair load on the feet plates leaves no bottom-up while seated."""
    table, summary = _run_stage(tmp_path, model, trial, "--chair-on-foot-plates", "true",
                                chair=False)  # fmt: skip
    seated = table["time_s"].to_numpy() < trial["seat_off"]
    route = _route(table)
    assert (route[seated] == "none").all() and (route[~seated] == "bottom_up").all()
    assert np.isnan(_reported(table, "knee")[seated]).all()
    assert summary["reported"]["chair_on_foot_plates"]["reason"] == "given (true)"

    def chair_on_plates(sag):  # the seat load goes through the foot plates, the chair behind
        df = pd.read_parquet(sag)
        x_chair = -0.45
        df["feet_Fy_N"] = df["feet_Fy_N"] + trial["F_chair"][:, 1]
        df["feet_Mz_Nm"] = df["feet_Mz_Nm"] + x_chair * trial["F_chair"][:, 1]
        df["feet_COPx_m"] = df["feet_Mz_Nm"] / df["feet_Fy_N"]
        df.to_parquet(sag, index=False)

    table, summary = _run_stage(tmp_path, model, trial, chair=False, edit=chair_on_plates)
    decision = summary["reported"]["chair_on_foot_plates"]
    assert decision["option"] == "auto" and decision["value"] is True, decision
    assert "load >= 0.9 BW" in decision["reason"]  # the whole body on the plates while seated
    assert (_route(table)[seated] == "none").all()
    assert (_route(table)[~seated] == "bottom_up").all()


def test_stage_without_foot_plate_reports_top_down(tmp_path, model, trial):
    table, summary = _run_stage(tmp_path, model, trial, feet=False)
    assert (_route(table) == "top_down").all()
    for j in JOINT_NAMES:
        np.testing.assert_array_equal(_reported(table, j), table[f"tau_{j}_measured_Nm_per_side"])
    assert summary["route_difference"] is None
    assert summary["reported"]["top_down_source"] == "measured"


def test_stage_flags_a_route_gap_over_the_threshold(tmp_path, model, trial):
    """A foot-plate moment off by 30 N m (both sides) shifts bottom-up by 15 N m per side at
    every joint: flagged at 10 N m, not at 20."""

    def biased(sag):
        df = pd.read_parquet(sag)
        df["feet_Mz_Nm"] = df["feet_Mz_Nm"] + 30.0
        df.to_parquet(sag, index=False)

    _, summary = _run_stage(tmp_path, model, trial, "--route-gap-fraction", "1", edit=biased)
    gap = summary["route_difference"]
    assert gap["rms_Nm_per_side"] == pytest.approx({"hip": 15.0, "knee": 15.0, "ankle": 15.0})
    assert gap["flagged"] == {"hip": True, "knee": True, "ankle": True}
    assert any("differ after seat-off" in n for n in summary["notes"])
    _, summary = _run_stage(tmp_path, model, trial, "--route-gap-nm", "20",
                            "--route-gap-fraction", "1", edit=biased)  # fmt: skip
    assert summary["route_difference"]["any_flagged"] is False


def _table(trial, *, chair: bool = True, feet: bool = True) -> pd.DataFrame:
    cols = {"time_s": trial["t"]}
    for name, key in (("phi{}_rad", "q"), ("dphi{}_rad_s", "dq"), ("ddphi{}_rad_s2", "ddq")):
        for i in range(4):
            cols[name.format(i + 1)] = trial[key][:, i]
    if chair:
        cols["chair_Fx_N"], cols["chair_Fy_N"] = trial["F_chair"][:, 0], trial["F_chair"][:, 1]
    if feet:
        cols["feet_Fx_N"], cols["feet_Fy_N"] = trial["F_feet"][:, 0], trial["F_feet"][:, 1]
        cols["feet_Mz_Nm"] = trial["Mz"]
    return pd.DataFrame(cols)


def _settings(**kw):
    from sts_pipeline.dynamics.settings import InvdynSettings
    from sts_pipeline.verdict import VerdictLimits

    limits = VerdictLimits()
    return InvdynSettings(
        heel_behind_ankle_m=limits.heel_behind_ankle_m,
        toes_ahead_m=limits.toes_ahead_m,
        **{"lowpass_hz": 0.0, **kw},
    )


def test_trial_core_on_exact_data_gives_zero_errors(model, trial):
    """``dynamics.trial.invdyn_trial`` (the stage's core, no paths) on the exact trial with the
    true law: e1, the whole-body residual and bottom-up - top-down vanish; the summary says
    which forces it had and where the measured force acted."""
    from sts_pipeline.dynamics.trial import TORQUE_SIGN, invdyn_trial

    out = invdyn_trial(
        _table(trial), {"seat_off_s": trial["seat_off"]}, model, LAW,
        settings=_settings(), trial="trial01", subject="S",
    )  # fmt: skip
    s = out.to_json_dict()
    assert (s["subject"], s["trial"], s["seat_off_s"]) == ("S", "trial01", trial["seat_off"])
    assert s["forces_available"] == {"chair_measured": True, "chair_model": "gaussian",
                                     "feet": True}  # fmt: skip
    assert s["chair_point"]["measured_force_at"].endswith("the sagittal table has no chair COP")
    assert s["smoothing"].startswith("none")
    assert s["residual_rms_N"] < 1e-6
    assert max(s["e1_rms_Nm_per_side"].values()) < 1e-6
    assert max(s["bottom_up"]["difference_rms_Nm_per_side"].values()) < 1e-6
    assert s["route_difference"]["any_flagged"] is False
    assert s["torque_sign"] == TORQUE_SIGN and s["notes"] == []
    cols = out.columns()
    assert not cols["reseated"].any() and cols["in_rise_window"].all()
    np.testing.assert_allclose(cols["tau_knee_measured_Nm_per_side"], trial["tau"][:, 1], atol=1e-9)


def test_trial_core_without_a_law_or_a_plate(model, trial):
    """No law: the modelled force is 0 after seat-off and NaN before; no chair plate: the
    measured columns are NaN and the notes say both."""
    from sts_pipeline.dynamics.trial import invdyn_trial

    out = invdyn_trial(
        _table(trial, chair=False), {"seat_off_s": trial["seat_off"]}, model, None,
        settings=_settings(), trial="trial01", subject="S",
    )  # fmt: skip
    s, cols = out.to_json_dict(), out.columns()
    assert s["forces_available"]["chair_model"] == "zero_after_seat_off"
    after = trial["t"] >= trial["seat_off"]
    assert np.all(cols["Fby_model_N"][after] == 0.0) and np.isnan(cols["Fby_model_N"][~after]).all()
    assert np.isnan(cols["Fby_measured_N"]).all()
    assert s["residual_window"].startswith("after seat-off only")
    assert any(n.startswith("no chair plate") for n in s["notes"])
    assert any(n.startswith("no contact law given") for n in s["notes"])


@pytest.mark.parametrize(
    ("events", "law", "edit", "source", "words"),
    [
        ({"seat_off_s": "soon"}, LAW, None, "events", "seat_off_s 'soon' is not a number"),
        ({"seat_on_s": "later"}, LAW, None, "events", "seat_on_s 'later' is not a number"),
        ({}, None, None, "events", "no seat_off_s: cannot place the zero chair force"),
        ({"seat_off_s": 1.0}, LAW, "nan", "sagittal", "no finite link angles"),
        ({"seat_off_s": 1.0}, "lowpass", "one_nan", "sagittal", "contain NaN"),
    ],
)
def test_trial_core_names_the_input_at_fault(model, trial, events, law, edit, source, words):
    from sts_pipeline.dynamics.trial import invdyn_trial
    from sts_pipeline.errors import DataError

    table = _table(trial)
    if edit == "nan":
        table[ANGLES_] = np.nan
    elif edit == "one_nan":
        table.loc[3, "phi2_rad"] = np.nan
    settings = _settings(**({"lowpass_hz": 3.5} if law == "lowpass" else {}))
    with pytest.raises(DataError) as err:
        invdyn_trial(table, events, model, LAW if law == "lowpass" else law, settings=settings,
                     trial="trial01", subject="S")  # fmt: skip
    assert err.value.source == source and words in err.value.message
