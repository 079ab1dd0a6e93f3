"""Seat-off and body mass from the foot plates (issue 26, items 4-5).

Synthetic: a seat force and a body mass that are known, the feet's load built from them by
``F = M (g + a) - S``; real: the opencap-s4 recording (five rises, a static trial with its
plates), against a reference computed here with scipy, not with the code under test.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from sagittal_factory import G
from scipy.signal import butter, filtfilt
from shared_data import shared_folder

from sts_pipeline import cli
from sts_pipeline.kinematics import body_load
from sts_pipeline.kinematics.events import RiseWindow, plate_seat_off, whole_body_com


def test_mass_regression_recovers_a_known_mass():
    rng = np.random.default_rng(5)
    t = np.arange(0, 6, 0.01)
    a = 2.0 * np.sin(2 * np.pi * 0.7 * t) + 0.5 * np.sin(2 * np.pi * 2.1 * t)
    mass = 63.7
    fy = mass * (G + a) + rng.normal(0, 5.0, t.size)
    est = body_load.regress_body_mass(t, fy, a, windows_s=[(0.5, 2.5), (3.0, 5.5)])
    inside = ((t >= 0.5) & (t <= 2.5)) | ((t >= 3.0) & (t <= 5.5))
    assert est.reason is None and est.n == inside.sum()
    assert est.mass_kg == pytest.approx(mass, rel=2e-3)
    assert 0 < est.se_kg < 0.2
    # a seated span (a seat carrying 40 % of the load) outside the windows does not enter
    fy_seated = fy.copy()
    fy_seated[t < 0.5] *= 0.6
    est2 = body_load.regress_body_mass(t, fy_seated, a, windows_s=[(0.5, 2.5), (3.0, 5.5)])
    assert est2.mass_kg == pytest.approx(est.mass_kg, rel=1e-12)
    few = body_load.regress_body_mass(t, fy, a, windows_s=[(1.0, 1.05)])
    assert few.mass_kg is None and "only 6 frames" in few.reason


def test_static_mass_from_block_means():
    meta = {"forces": {"span_s": [0, 5], "plates": [
        {"index": 1, "block_means_N": [300.0, 302.0, 298.0, 300.0]},
        {"index": 2, "block_means_N": [290.0, 290.0, 290.0, 290.0]},
        {"index": 3, "block_means_N": [0.0, 0.0, 0.0, 0.0]}]}}  # fmt: skip
    est = body_load.static_body_mass(meta, [1, 2])
    assert est.mass_kg == pytest.approx(590.0 / G)
    assert est.se_kg == pytest.approx(np.std([300, 302, 298, 300], ddof=1) / 2 / G)
    assert body_load.static_body_mass(meta, [4]).reason == "static force file has no plate 4"
    assert body_load.static_body_mass(None, [1]).reason == "no static force file"


def _seat_clip(t_zero=1.3, rate=100.0):
    """A seat force falling from 0.9 BW to exactly zero at ``t_zero`` (a smooth cubic)."""
    t = np.arange(0, 3, 1 / rate)
    W = 60.0 * G
    tau = np.clip((t_zero - t) / 0.6, 0.0, 1.0)
    seat = 0.9 * W * (3 * tau**2 - 2 * tau**3)
    hip_v = np.where((t > 1.0) & (t < 2.2), np.sin(np.pi * (t - 1.0) / 1.2), 0.0)
    w = RiseWindow(lo=0, high=int(2.0 * rate), hi=len(t) - 1)
    return t, seat, hip_v, w, W


def test_plate_seat_off_is_the_zero_of_the_seat_force():
    t, seat, hip_v, w, W = _seat_clip()
    so = plate_seat_off(t, seat, hip_v, w, weight_n=W, threshold_bw=0.02)
    assert so.observed and so.reached_zero
    assert abs(so.time_s - 1.3) <= 0.01  # the first sample at zero, 10 ms frames
    assert so.threshold_s < so.time_s
    assert so.seated_load_n == pytest.approx(0.9 * W)
    # a seat force that stays slightly positive: the threshold crossing
    so2 = plate_seat_off(t, seat + 0.01 * W, hip_v, w, weight_n=W, threshold_bw=0.02)
    assert so2.observed and not so2.reached_zero and so2.time_s == so2.threshold_s
    # no seated load (the clip starts after seat-off): not observed
    so3 = plate_seat_off(t, 0 * seat, hip_v, w, weight_n=W, threshold_bw=0.02)
    assert not so3.observed


def test_a_plate_zeroed_under_its_threshold_creates_no_event():
    """After seat-off one foot's plate drops to exactly 0 (its load, under 24 N, zeroed by
    the processing threshold): the inferred seat force steps up by that load, but seat-off
    stays at the seat force's first zero and no second unloading is read."""
    t, seat, hip_v, w, W = _seat_clip()
    ref = plate_seat_off(t, seat, hip_v, w, weight_n=W, threshold_bw=0.02)
    hidden = seat + np.where((t > 1.5) & (t < 1.8), 23.0, 0.0)  # 3.9 % BW hidden
    so = plate_seat_off(t, hidden, hip_v, w, weight_n=W, threshold_bw=0.02)
    assert so.time_s == ref.time_s and so.seated_load_n == ref.seated_load_n


def _lowpass(y, rate, fc=6.0):
    b, a = butter(2, fc / (0.5 * rate))
    return filtfilt(b, a, y)


@pytest.fixture(scope="module")
def s4(tmp_path_factory):
    s4 = shared_folder("opencap-s4")
    out = tmp_path_factory.mktemp("s4")
    argv = ["-q", "ingest", str(s4 / "STSAsym1.trc"), "--forces", str(s4 / "STSAsym1_grf.mot")]
    argv += ["--static", str(s4 / "static1.trc"), "--static-forces", str(s4 / "static1_grf.mot")]
    argv += ["--out", str(out / "ingest"), "--subject", "s4", "--trial", "STSAsym1"]
    assert cli.main(argv) == 0
    argv = ["-q", "sagittal", "--ingest-dir", str(out / "ingest"), "--out", str(out / "t.parquet")]
    argv += ["--chair-plate", "none", "--feet-plate", "1,2", "--body-mass-kg", "60"]
    argv += ["--height-m", "1.68", "--marker-set", "opencap", "--head-offset-m", "0"]
    assert cli.main(argv) == 0
    tab = pd.read_parquet(out / "t.parquet")
    ev = json.loads((out / "t.events.json").read_text())
    return tab, ev


def _mot(path):
    lines = path.read_text().splitlines()
    end = next(i for i, s in enumerate(lines) if s.strip() == "endheader")
    cols = lines[end + 1].split()
    data = np.loadtxt(lines[end + 2 :])
    return {c: data[:, i] for i, c in enumerate(cols)}


def test_s4_seat_off_from_the_plates_against_an_independent_reference(s4):
    tab, ev = s4
    assert ev["seat_off_method"] == "foot_plates"
    # reference: the static trial's plates give the mass, the raw mot the feet's load
    static = _mot(shared_folder("opencap-s4") / "static1_grf.mot")
    mass = float(np.mean(static["ground_force_1_vy"] + static["ground_force_2_vy"]) / G)
    assert mass == pytest.approx(60.0, abs=0.1)
    mot = _mot(shared_folder("opencap-s4") / "STSAsym1_grf.mot")
    t = tab["time_s"].to_numpy()
    fy = np.interp(t, mot["time"] - mot["time"][0],
                   mot["ground_force_1_vy"] + mot["ground_force_2_vy"])  # fmt: skip
    joints = np.stack([tab[[f"{j}_x_m", f"{j}_y_m"]].to_numpy()
                       for j in ("toe", "ankle", "knee", "hip", "head")], axis=1)  # fmt: skip
    com_y = _lowpass(whole_body_com(joints)[:, 1], 100.0)
    a_y = np.gradient(np.gradient(com_y, t), t)
    seat = mass * (G + a_y) - _lowpass(fy, 100.0)
    assert len(ev["rises"]) == 5
    kin = ev["seat_off_threshold"]["kinematic_seat_off"]
    for r, k in zip(ev["rises"], kin, strict=True):
        # the first zero of the seat force after its seated peak (before standing)
        i0, i1 = np.searchsorted(t, [r["start_s"] - 0.3, r["standing_s"]])
        i_pk = i0 + int(np.argmax(seat[i0:i1]))
        j = i_pk + int(np.nonzero(seat[i_pk:] <= 0)[0][0])
        t_zero = t[j - 1] + seat[j - 1] / (seat[j - 1] - seat[j]) * (t[j] - t[j - 1])
        assert abs(r["seat_off_s"] - t_zero) <= 0.020, (r["seat_off_s"], t_zero)
        # the kinematic seat-off is early: the seat still carries much of the body
        assert k["seat_off_s"] < r["seat_off_s"] and k["seat_force_bw"] > 0.3


def test_s4_body_mass_from_the_clip_within_2_percent_of_the_static_plates(s4):
    _, ev = s4
    check = ev["body_mass_check"]
    static = _mot(shared_folder("opencap-s4") / "static1_grf.mot")
    ref = float(np.mean(static["ground_force_1_vy"] + static["ground_force_2_vy"]) / G)
    assert check["source"] == "static_trial"
    assert check["plates_kg"] == pytest.approx(ref, rel=1e-3)
    assert check["clip"]["mass_kg"] == pytest.approx(ref, rel=0.02)
    assert 0 < check["clip"]["se_kg"] < 0.02 * ref
    assert check["warning"] is False


def test_chair_plate_trials_record_the_kinematic_seat_off_too(tmp_path):
    """A chair-plate trial keeps its chair-force seat-off and also records the kinematic one
    (issue 31 item 3: one definition to compare with recordings without a chair plate),
    where a foot-plate trial records it: the same instant the same trial gets with no plate
    at all, and the chair's load there read back against the generator's truth."""
    out = tmp_path / "synth"
    assert cli.main(["-q", "synth", "--subject", "ci", "--trials", "1", "--seed", "7",
                     "--out", str(out)]) == 0  # fmt: skip
    assert cli.main(["-q", "ingest", str(out / "trial01.c3d"), "--out", str(tmp_path / "ing")]) == 0
    argv = ["-q", "sagittal", "--ingest-dir", str(tmp_path / "ing"), "--height-m", "1.59"]
    argv += ["--foot-length-m", "0.17", "--chair-height-m", "0.45", "--head-offset-m", "0.1536"]
    runs = {}
    for name, plates in (("chair", ["1", "2"]), ("none", ["none", "none"])):
        t = tmp_path / f"{name}.parquet"
        assert cli.main([*argv, "--out", str(t), "--chair-plate", plates[0],
                         "--feet-plate", plates[1], "--body-mass-kg", "48"]) == 0  # fmt: skip
        runs[name] = json.loads((tmp_path / f"{name}.events.json").read_text())
    chair, none = runs["chair"], runs["none"]
    assert chair["seat_off_method"] == "chair_force" and none["seat_off_method"] == "kinematic"
    per = chair["seat_off_threshold"]["per_rise"]
    assert [r["seat_off_s"] for r in chair["rises"]] == [p["seat_off_s"] for p in per]
    kin = chair["seat_off_threshold"]["kinematic_seat_off"]
    assert [k["seat_off_s"] for k in kin] == [r["seat_off_s"] for r in none["rises"]]
    truth = pd.read_parquet(out / "trial01.truth.parquet")
    for k, r in zip(kin, chair["rises"], strict=True):
        # on the synthetic rise the chair still carries load at the kinematic seat-off
        assert k["seat_off_s"] < r["seat_off_s"]
        fy = float(np.interp(k["seat_off_s"], truth["time_s"], truth["chair_Fy_N"]))
        assert k["seat_force_N"] == pytest.approx(fy, abs=10.0)  # plate noise + offset
        assert k["seat_force_bw"] == pytest.approx(k["seat_force_N"] / (48.0 * G))
