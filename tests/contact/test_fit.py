"""Tests of the contact fitting core (sts_pipeline.contact.fit) and the `contact` stage.

Round trips with known truth: synthetic rises of the thesis subject through the
model core, chair forces from a known gauss5 / Kelvin-Voigt law, fit, compare.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sts_pipeline.cli import main as sts_main
from sts_pipeline.contact import fit as cf
from sts_pipeline.contact import trials as ct
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.model_files import read_gaussian_contact
from sts_pipeline.model import FourLinkModel, winter_segments
from sts_pipeline.model.contact_geometry import calibrate_geometry
from sts_pipeline.model.contact_laws import gauss5, kelvin_voigt
from sts_pipeline.model.contact_ratios import displacement_ratio, ratio_rates, stretch_ratio

MASS = 48.0
W = MASS * 9.81
LENGTHS = [0.17, 0.3717, 0.3771, 0.7742]
SEAT = 0.45

# the true laws of the synthetic subject: smooth, ~0 at ratio 1, seated load ~80 % BW
TRUE_V = dict(
    a=np.array([0.62, 0.30, 0.08, 0.0, 0.0]) * W,
    b=np.array([0.50, 0.66, 0.82, 0.5, 0.5]),
    c=np.array([0.16, 0.12, 0.065, 0.1, 0.1]),
)
TRUE_H = dict(
    a=np.array([0.05, -0.025, 0.0, 0.0, 0.0]) * W,
    b=np.array([0.55, 0.82, 0.5, 0.5, 0.5]),
    c=np.array([0.12, 0.06, 0.1, 0.1, 0.1]),
)


def thesis_model() -> FourLinkModel:
    table = winter_segments(height_m=1.59, mass_kg=MASS, lengths_m=LENGTHS)
    return FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403)


PHI1 = 1.5 * np.pi - np.arcsin(0.067 / 0.17)
Q_SEATED = np.array([PHI1, np.radians(170.4704), np.radians(254.7995), np.radians(184.6103)])
Q_STAND = np.array([PHI1, np.pi, np.pi, np.pi])
LEAN = 0.6  # peak trunk flexion [rad]
SHANK = 0.25  # peak extra forward tilt of the shank [rad]
S_SEAT_OFF = 0.17  # path parameter at seat-off


def path(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rise path q(s) and dq/ds, s in [0, 1]."""
    s = np.asarray(s, dtype=float)[:, None]
    bump = np.array([0.0, SHANK, 0.0, LEAN])  # shank forward tilt, trunk flexion
    q = Q_SEATED + (Q_STAND - Q_SEATED) * s - bump * np.sin(np.pi * s) ** 2
    dq = (Q_STAND - Q_SEATED) - bump * 2 * np.pi * np.sin(np.pi * s) * np.cos(np.pi * s)
    return q, dq


def geometry(model: FourLinkModel):
    q_sit, _ = path(np.array([0.0]))
    q_so, _ = path(np.array([S_SEAT_OFF]))
    return calibrate_geometry(model, q_sit, q_so, SEAT)


def synthetic_trial(
    model, geom, *, t_sit: float, rise_s: float, noise_N: float, seed: int, dt: float = 0.01
):
    """One rise: time, q, dq, ratios, true forces, seat-off time (lambda = 1)."""
    t = np.arange(0.0, t_sit + rise_s + 1.0 + 1e-9, dt)
    tau = np.clip((t - t_sit) / rise_s, 0.0, 1.0)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / rise_s
    q, dq_ds = path(s)
    dq = dq_ds * ds[:, None]
    lam = stretch_ratio(model, q, geom)
    eta = displacement_ratio(model, q, geom)
    dlam, deta = ratio_rates(model, q, dq, geom)
    # seat-off where s = S_SEAT_OFF (lambda = eta = 1): invert the min-jerk blend
    tau_grid = np.linspace(0, 1, 200001)
    s_grid = 10 * tau_grid**3 - 15 * tau_grid**4 + 6 * tau_grid**5
    seat_off = t_sit + rise_s * float(np.interp(S_SEAT_OFF, s_grid, tau_grid))
    rng = np.random.default_rng(seed)
    Fy = gauss5(lam, **TRUE_V) + rng.normal(0.0, noise_N, t.size)
    Fx = gauss5(eta, **TRUE_H) + rng.normal(0.0, noise_N, t.size)
    after = t >= seat_off
    Fy[after] = rng.normal(0.0, noise_N, after.sum())
    Fx[after] = rng.normal(0.0, noise_N, after.sum())
    return dict(
        t=t,
        q=q,
        dq=dq,
        lam=lam,
        eta=eta,
        dlam=dlam,
        deta=deta,
        Fx=Fx,
        Fy=Fy,
        seat_off=seat_off,
        rise_start=t_sit,
    )


TRIAL_TIMING = [(1.0, 1.6), (1.2, 1.5), (0.9, 1.75)]


@pytest.fixture(scope="module")
def model_geom():
    model = thesis_model()
    return model, geometry(model)


def as_trial_contact(name, tr) -> ct.TrialContact:
    return ct.TrialContact(
        name=name,
        time_s=tr["t"],
        seat_off_s=tr["seat_off"],
        Fbx_N=tr["Fx"],
        Fby_N=tr["Fy"],
        lam=tr["lam"],
        eta=tr["eta"],
        dlam=tr["dlam"],
        deta=tr["deta"],
    )


# ---------------------------------------------------------------------------- core


def test_geometry_of_the_synthetic_rise(model_geom):
    model, geom = model_geom
    tr = synthetic_trial(model, geom, t_sit=1.0, rise_s=1.6, noise_N=0.0, seed=0)
    i = np.searchsorted(tr["t"], tr["seat_off"])
    assert tr["lam"][0] == pytest.approx(0.518, abs=0.01)  # thesis: seated lambda near 0.5
    assert tr["eta"][0] == pytest.approx(0.5, abs=1e-9)
    assert tr["lam"][i - 1] < 1.0 <= tr["lam"][i + 1]
    assert gauss5(tr["lam"][0], **TRUE_V) / W == pytest.approx(0.72, abs=0.05)


def test_gauss5_round_trip_recovers_the_law(model_geom):
    model, geom = model_geom
    tr = synthetic_trial(model, geom, t_sit=1.0, rise_s=1.6, noise_N=3.0, seed=1)
    before = tr["t"] <= tr["seat_off"]
    fit = cf.fit_gauss5(
        tr["lam"][before], tr["Fy"][before], variable="lambda", body_weight_N=W, n_starts=4
    )
    assert fit.success and fit.status > 0
    grid = np.linspace(tr["lam"][0], 1.0, 400, endpoint=False)
    err = gauss5(grid, fit.a_N, fit.b, fit.c) - gauss5(grid, **TRUE_V)
    assert np.sqrt(np.mean(err**2)) / W < 0.005  # 0.5 % BW over the seated range
    assert fit.score.rmse_N == pytest.approx(3.0, rel=0.25)  # residual = the added noise
    assert fit.score.r2 > 0.999
    assert abs(fit.F_at_one_N) < 0.005 * W  # continuous at seat-off
    lo, up = fit.bounds.arrays()
    p = np.r_[fit.a_N, fit.b, fit.c]
    assert np.all(p >= lo - 1e-12) and np.all(p <= up + 1e-12)
    assert np.all(np.diff(fit.b) >= 0)  # terms sorted by centre
    # below the seated ratio nothing blows up: bounded by the amplitude bound
    below = gauss5(np.linspace(0.0, grid[0], 100), fit.a_N, fit.b, fit.c)
    assert np.all(np.abs(below) <= 1.2 * W)


def test_gauss5_fit_is_deterministic(model_geom):
    model, geom = model_geom
    tr = synthetic_trial(model, geom, t_sit=1.0, rise_s=1.6, noise_N=3.0, seed=2)
    before = tr["t"] <= tr["seat_off"]
    args = (tr["eta"][before], tr["Fx"][before])
    f1 = cf.fit_gauss5(*args, variable="eta", body_weight_N=W, n_starts=3)
    f2 = cf.fit_gauss5(*args, variable="eta", body_weight_N=W, n_starts=3)
    assert json.dumps(f1.to_json_dict()) == json.dumps(f2.to_json_dict())


def test_gauss5_bounds_are_enforced():
    # data that an unbounded fit would chase with a huge far-away Gaussian tail
    x = np.linspace(0.5, 0.99, 120)
    F = 2.0 * W * np.exp(8.0 * (0.5 - x))  # steep rise below the range
    bounds = cf.Gauss5Bounds.for_range(0.5, 1.0, body_weight_N=W, amplitude_max_bw=1.0)
    fit = cf.fit_gauss5(x, F, variable="lambda", body_weight_N=W, n_starts=2, bounds=bounds)
    assert np.max(np.abs(fit.a_N)) <= 1.0 * W + 1e-9
    assert fit.b.min() >= bounds.centre_lo - 1e-12 and fit.c.min() >= bounds.width_lo - 1e-12


def test_kelvin_voigt_round_trip_recovers_parameters(model_geom):
    model, geom = model_geom
    tr = synthetic_trial(model, geom, t_sit=1.0, rise_s=1.6, noise_N=0.0, seed=3)
    before = tr["t"] < tr["seat_off"]
    lam, dlam = tr["lam"][before], tr["dlam"][before]
    true = dict(mu1=300.0, mu2=40.0, c=150.0)
    F = kelvin_voigt(lam, dlam, true["mu1"], true["mu2"], true["c"], geom.L_m)
    fit = cf.fit_kelvin_voigt(lam, dlam, F, variable="lambda", length_m=geom.L_m, body_weight_N=W)
    assert fit.success
    assert fit.mu1_N == pytest.approx(true["mu1"], rel=1e-3)
    assert fit.mu2_N == pytest.approx(true["mu2"], rel=1e-3)
    assert fit.c_N_s_m == pytest.approx(true["c"], rel=1e-3)
    assert fit.score.rmse_N < 1e-3
    # non-negativity is a bound, not a hope: data calling for negative mu2 stops at 0
    F_neg = kelvin_voigt(lam, dlam, 300.0, -60.0, 0.0, geom.L_m)
    fit_neg = cf.fit_kelvin_voigt(
        lam, dlam, F_neg, variable="lambda", length_m=geom.L_m, body_weight_N=W
    )
    assert min(fit_neg.mu1_N, fit_neg.mu2_N, fit_neg.c_N_s_m) >= 0.0
    assert fit_neg.mu2_N == pytest.approx(0.0, abs=1e-6)


def test_score_identities():
    F = np.array([1.0, 2.0, 3.0, 4.0])
    s = cf.score(F, F, body_weight_N=W)
    assert s.rmse_N == 0.0 and s.r2 == 1.0
    s = cf.score(F + 2.0, F, body_weight_N=W)
    assert s.rmse_N == pytest.approx(2.0) and s.rmse_pct_bw == pytest.approx(200.0 / W)
    assert s.r2 == pytest.approx(1.0 - 16.0 / 5.0)


# ---------------------------------------------------------------------------- stage


def write_subject(tmp: Path, model, geom, *, chair: tuple[bool, ...]) -> tuple[Path, list[Path]]:
    """Model JSON and sagittal tables (+ events) of synthetic trials; chair[i]: has a plate."""
    data = model.with_contact_geometry(geom).to_json_dict()
    data["subject"] = "synthetic"
    data["mass_kg"] = MASS
    model_path = tmp / "model" / "synthetic.json"
    model_path.parent.mkdir(parents=True, exist_ok=True)
    model_path.write_text(json.dumps(data))
    paths = []
    for k, ((t_sit, rise_s), has_chair) in enumerate(zip(TRIAL_TIMING, chair, strict=False)):
        tr = synthetic_trial(model, geom, t_sit=t_sit, rise_s=rise_s, noise_N=2.0, seed=10 + k)
        cols = {"time_s": tr["t"]}
        for i in range(4):
            cols[f"phi{i + 1}_rad"] = tr["q"][:, i]
        for i in range(4):
            cols[f"dphi{i + 1}_rad_s"] = tr["dq"][:, i]
        if has_chair:
            cols["chair_Fx_N"] = tr["Fx"]
            cols["chair_Fy_N"] = tr["Fy"]
        p = tmp / "sagittal" / f"trial{k + 1:02d}.parquet"
        p.parent.mkdir(parents=True, exist_ok=True)
        pd.DataFrame(cols).to_parquet(p, index=False)
        events = {
            "rises": [
                {
                    "start_s": tr["rise_start"],
                    "seat_off_s": tr["seat_off"],
                    "standing_s": t_sit + rise_s,
                    "complete": True,
                }
            ],
            "selected_rise": 0,
            "seat_off_s": tr["seat_off"],
            "seat_off_method": "chair_force" if has_chair else "kinematic",
        }
        p.with_name(p.stem + ".events.json").write_text(json.dumps(events))
        paths.append(p)
    return model_path, paths


@pytest.fixture(scope="module")
def stage_run(tmp_path_factory, model_geom):
    model, geom = model_geom
    tmp = tmp_path_factory.mktemp("contact")
    model_path, paths = write_subject(tmp, model, geom, chair=(True, True, True, False))
    # a fourth trial without a chair plate must be skipped, not crash
    tr4 = paths[0].with_name("trial04.parquet")
    pd.read_parquet(paths[0]).drop(columns=["chair_Fx_N", "chair_Fy_N"]).to_parquet(tr4)
    tr4.with_name("trial04.events.json").write_text(
        paths[0].with_name("trial01.events.json").read_text()
    )
    paths = [*paths, tr4]
    outs = []
    for run in ("a", "b"):
        out = tmp / f"out_{run}"
        argv = ["contact", "--model", str(model_path), "--sagittal", *map(str, paths)]
        rc = sts_main([*argv, "--out-dir", str(out), "--starts", "3"])
        assert rc == 0
        outs.append(out)
    return model, geom, outs, paths


def test_stage_writes_the_contract(stage_run):
    _, _, (out, _), paths = stage_run
    g = json.loads((out / "gaussian.json").read_text())
    kv = json.loads((out / "kelvin_voigt.json").read_text())
    for key in ("variable", "a_N", "b", "c", "rmse_N", "rmse_pct_bw", "r2", "fitted_range"):
        assert key in g["vertical"] and key in g["horizontal"]
    assert g["vertical"]["variable"] == "lambda" and g["horizontal"]["variable"] == "eta"
    for key in ("mu1_N", "mu2_N", "c_N_s_m", "rmse_N", "rmse_pct_bw", "r2"):
        assert key in kv["vertical"] and key in kv["horizontal"]
    assert "reference_thesis" in g and "reference_thesis" in kv
    assert g["trials_used"] == ["trial01", "trial02", "trial03"]
    assert [s["trial"] for s in g["trials_skipped"]] == ["trial04"]
    assert "chair" in g["trials_skipped"][0]["reason"]
    hashed = set(g["provenance"]["inputs"])  # model, tables and the events beside them
    assert {str(p) for p in paths} | {str(events_path(p)) for p in paths} < hashed
    mean = pd.read_parquet(out / "mean_forces.parquet")
    assert list(mean.columns) == list(ct.MeanForces.COLUMNS)
    for name in ("vertical_time", "horizontal_time", "vertical_ratio", "horizontal_ratio"):
        png = out / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob(".*.tmp"))


def test_stage_fit_reproduces_the_true_law(stage_run):
    model, geom, (out, _), _ = stage_run
    law = read_gaussian_contact(out / "gaussian.json")
    kv = json.loads((out / "kelvin_voigt.json").read_text())
    g = json.loads((out / "gaussian.json").read_text())
    lam = np.linspace(g["vertical"]["fitted_range"][0], 1.0, 300, endpoint=False)
    eta = np.linspace(g["horizontal"]["fitted_range"][0], 1.0, 300, endpoint=False)
    rms_v = np.sqrt(np.mean((law.vertical(lam) - gauss5(lam, **TRUE_V)) ** 2)) / W
    rms_h = np.sqrt(np.mean((law.horizontal(eta) - gauss5(eta, **TRUE_H)) ** 2)) / W
    assert rms_v < 0.02 and rms_h < 0.02  # the acceptance bound: 2 % BW
    # the fit reads back through the model core's evaluation on model states
    tr = synthetic_trial(model, geom, t_sit=1.0, rise_s=1.6, noise_N=0.0, seed=0)
    fx, fy = law.forces(model.with_contact_geometry(geom), tr["q"], tr["dq"])
    assert np.sqrt(np.mean((fy - tr["Fy"]) ** 2)) / W < 0.02
    assert np.all(fy[tr["t"] >= tr["seat_off"] + 0.02] == 0.0)
    # Kelvin-Voigt is reported, and worse than the Gaussian sum on these data
    assert kv["vertical"]["rmse_N"] > g["vertical"]["rmse_N"]


def test_stage_is_deterministic(stage_run):
    _, _, (a, b), _ = stage_run
    for name in ("gaussian.json", "kelvin_voigt.json", "mean_forces.parquet"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_stage_without_any_chair_plate_exits_2(tmp_path, model_geom, capsys):
    model, geom = model_geom
    model_path, paths = write_subject(tmp_path, model, geom, chair=(False, False))
    out = tmp_path / "out"
    argv = ["contact", "--model", str(model_path), "--sagittal", *map(str, paths)]
    rc = sts_main([*argv, "--out-dir", str(out)])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["sts contact: error: no trial of subject synthetic has a chair plate"]
    assert not out.exists() or not any(out.rglob("*"))
    # the model stage writes no contact geometry without a chair plate: same message
    data = json.loads(model_path.read_text())
    del data["contact_geometry"]
    model_path.write_text(json.dumps(data))
    assert sts_main([*argv, "--out-dir", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["sts contact: error: no trial of subject synthetic has a chair plate"]


def test_fit_subject_says_why_no_trial_could_be_fitted():
    """``contact.subject.fit_subject`` (the stage's core): without a usable trial it raises a
    ``DataError`` tied to no one file, naming the subject and each trial's reason."""
    from sts_pipeline.contact.subject import fit_subject
    from sts_pipeline.errors import DataError

    kw = dict(subject="S", body_mass_kg=48.0, body_weight_N=W, geometry=None, lowpass_hz=3.5,
              n_starts=1)  # fmt: skip
    plates = [{"trial": "t1", "file": "a/t1.parquet", "reason": "no chair plate columns"}]
    with pytest.raises(DataError) as err:
        fit_subject([], plates, **kw)
    assert err.value.source is None
    assert err.value.message == "no trial of subject S has a chair plate"
    other = [*plates, {"trial": "t2", "file": "a/t2.parquet", "reason": "no seat-off in x"}]
    with pytest.raises(DataError, match=r"no usable trial of subject S \(a/t1.parquet: no chair"):
        fit_subject([], other, **kw)


def test_subject_documents_share_the_common_block(stage_run):
    """gaussian.json and kelvin_voigt.json carry the same subject block beside their law."""
    _, _, (out, _), _ = stage_run
    docs = [json.loads((out / name).read_text()) for name in ("gaussian.json", "kelvin_voigt.json")]
    common = ("subject", "body_mass_kg", "body_weight_N", "contact_geometry", "trials_used",
              "lowpass_hz", "trials_skipped", "n_trials", "cop_shift")  # fmt: skip
    assert all(docs[0][k] == docs[1][k] for k in common)
    assert docs[0]["law"].startswith("F = sum_i a_i") and docs[0]["n_trials"] == 3
    assert docs[1]["law"].startswith("F = -F_spring")
