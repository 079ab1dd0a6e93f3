"""Tests of the sagittal projection: round trips from known joint-centre trajectories.

The fixture (``conftest.py``, from ``sagittal_factory``) builds an ingest-format trial
(markers in a Z-up lab facing -Y, chair and foot plates) from known link angles, lengths
and forces, so every output can be compared with its truth.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from sagittal_factory import (
    FWD,
    LENGTHS,
    SEATED,
    G,
    _run,
    make_trial,
    true_angles,
)
from shared_data import require

from sts_pipeline import cli
from sts_pipeline.kinematics import SagittalError
from sts_pipeline.kinematics.plates import seat_cop
from sts_pipeline.kinematics.sagittal import link_angle
from sts_pipeline.signal import quintic_derivatives, resample_to_frames


def test_joint_centres_round_trip(trial, result):
    tab, P = result.table, trial[3]["P"]
    for k, j in enumerate(("toe", "ankle", "knee", "hip", "head")):
        if j == "toe":
            assert np.allclose(tab["toe_y_m"], 0.0)
            assert np.allclose(tab["toe_x_m"], P[:, 0, 0], atol=1e-12)
            continue
        assert np.allclose(tab[f"{j}_x_m"], P[:, k, 0], atol=1e-9), j
        assert np.allclose(tab[f"{j}_y_m"], P[:, k, 1], atol=1e-9), j
    assert np.allclose(tab["shank_length_m"], LENGTHS[1], atol=1e-9)
    assert np.allclose(tab["thigh_length_m"], LENGTHS[2], atol=1e-9)
    assert np.allclose(tab["ankle_height_m"], P[:, 1, 1], atol=1e-9)


def test_link_angles_and_rates(trial, result):
    tab, phi, t = result.table, trial[3]["phi"], trial[3]["t"]
    for i in range(4):
        assert np.allclose(tab[f"phi{i + 1}_rad"], phi[:, i], atol=1e-9), i
    # standing is near pi, seated thigh near 255 deg: no 2 pi offsets
    assert abs(tab["phi3_rad"].iloc[0] - SEATED[2]) < 1e-9
    # rates against central differences of the truth (interior frames)
    h = 1e-5
    d_true = (true_angles(t + h) - true_angles(t - h)) / (2 * h)
    dd_true = (true_angles(t + h) - 2 * true_angles(t) + true_angles(t - h)) / h**2
    inner = slice(5, -5)
    for i in range(4):
        assert np.max(np.abs(tab[f"dphi{i + 1}_rad_s"].to_numpy()[inner] - d_true[inner, i])) < 1e-3
        err = tab[f"ddphi{i + 1}_rad_s2"].to_numpy()[inner] - dd_true[inner, i]
        assert np.max(np.abs(err)) < 0.05


def test_link_angle_convention():
    lower = np.zeros((3, 2))
    upper = np.array([[0.0, 1.0], [-1.0, 0.0], [0.1, 1.0]])
    phi = link_angle(lower[:1], upper[:1])
    assert phi[0] == pytest.approx(np.pi)
    # thigh pointing backward-horizontal from knee to hip: 3/2 pi
    assert link_angle(lower[:2], upper[:2])[1] == pytest.approx(1.5 * np.pi)
    # leaning forward (upper joint ahead): below pi
    assert link_angle(lower, upper)[2] < np.pi


def test_quintic_derivatives_exact_for_quintics():
    t = np.linspace(0, 1, 40)
    y = 1 + t - 2 * t**3 + t**5
    d1, d2 = quintic_derivatives(t, y)
    assert np.allclose(d1, 1 - 6 * t**2 + 5 * t**4, atol=1e-9)
    assert np.allclose(d2, -12 * t + 20 * t**3, atol=1e-7)


def test_resample_is_centred_mean():
    ta = np.arange(0, 2, 0.001)
    tm = np.arange(0, 2, 0.01)
    assert np.allclose(resample_to_frames(ta, 3.0 + 0 * ta, tm, 100.0), 3.0)
    lin = resample_to_frames(ta, 5 * ta, tm, 100.0)
    assert np.allclose(lin[1:-1], 5 * tm[1:-1], atol=1e-12)  # no half-frame lag
    y = np.where(ta < 1.0, np.nan, 1.0)
    out = resample_to_frames(ta, y, tm, 100.0)
    assert np.isnan(out[:99]).all() and np.allclose(out[101:], 1.0)


def test_forces_in_k0(trial, result):
    tab, ta = result.table, trial[3]["ta"]
    W = 48 * G
    tm = trial[3]["t"]
    tau = np.clip((trial[3]["t_so"] - tm) / (trial[3]["t_so"] - 1.6), 0.0, 1.0)
    fy = 0.89 * W * tau
    ok = np.abs(tm - 1.6) > 0.02  # away from the kink
    ok &= np.abs(tm - trial[3]["t_so"]) > 0.02
    assert np.allclose(tab["chair_Fy_N"][ok], fy[ok], atol=1e-6)
    assert np.allclose(tab["feet_Fy_N"] + tab["chair_Fy_N"], W, atol=1e-6)
    assert np.allclose(tab["feet_Fx_N"] + tab["chair_Fx_N"], 0.0, atol=1e-9)
    # feet COP on the floor in K0 (origin at the toe joint: lab ORIGIN)
    fx = resample_to_frames(ta, -0.06 + 0.01 * np.sin(ta), tm, 100.0)
    assert np.allclose(tab["feet_COPx_m"], fx, atol=1e-12)
    assert np.allclose(tab["feet_Mz_Nm"], tab["feet_COPx_m"] * tab["feet_Fy_N"], atol=1e-9)
    seat = tab["chair_seat_COPx_m"].to_numpy()
    loaded = tab["chair_Fy_N"].to_numpy() > 100
    sx = -0.40 + 0.02 * np.sin(tm)
    assert loaded.sum() > 50
    assert np.allclose(seat[loaded & ok], sx[loaded & ok], atol=2e-4)


def test_seat_cop_sign():
    # body pushed forward by the seat (Fx > 0): the plate COP lies behind the seat COP
    assert seat_cop(np.array([0.0]), np.array([10.0]), np.array([100.0]), 0.45)[0] == (
        pytest.approx(0.045)
    )


def test_forward_axis_contradicting_the_feet():
    m, f, meta, _ = make_trial()
    with pytest.raises(SagittalError, match="contradicts the feet"):
        _run(m, f, meta, forward_axis="+y")
    meta2 = json.loads(json.dumps(meta))
    meta2["lab_frame"]["forward_axis"] = None
    with pytest.raises(SagittalError, match="unresolved"):
        _run(m, f, meta2)
    with pytest.raises(SagittalError, match="not horizontal"):
        _run(m, f, meta, forward_axis="+z")
    # an explicit, correct override works
    assert _run(m, f, meta2, forward_axis="-y").events["seat_off_method"] == "chair_force"


def test_ankle_higher_than_foot():
    m, f, meta, _ = make_trial()
    with pytest.raises(SagittalError, match="exceeds the foot length"):
        _run(m, f, meta, foot_length_m=0.05)


def _ingest(tmp_path, src: Path, name: str) -> Path:
    out = tmp_path / "ingest" / name
    assert cli.main(["-q", "ingest", str(src), "--out", str(out)]) == 0
    return out


def _load(folder: Path):
    meta = json.loads((folder / "meta.json").read_text())
    return (
        pd.read_parquet(folder / "markers.parquet"),
        pd.read_parquet(folder / "forces.parquet"),
        meta,
    )


@pytest.mark.realdata
def test_vaila_child_starts_at_seat_off(tmp_path):
    (src,) = require("vaila-child-pig/C3D_to_CSV_01.c3d")
    m, f, meta = _load(_ingest(tmp_path, src, "vaila"))
    res = _run(m, f, meta, chair_plate=None, feet_plate=3, foot_length_m=0.115)
    ev = res.events
    assert ev["forward_axis_used"] == pytest.approx([0.0, -1.0, 0.0])
    assert len(ev["rises"]) == 1
    r = ev["rises"][0]
    assert r["seat_off_s"] < 0.1 and not r["complete"] and r["standing_s"] < 0.6
    assert ev["joint_centres"]["L hip"] == "virtual point LHJC"
    # PROCESSING LegLength (ASIS to medial malleolus) 0.48 m > thigh + shank
    legs = res.table["shank_length_m"].mean() + res.table["thigh_length_m"].mean()
    assert 0.38 < legs < 0.48


@pytest.mark.realdata
def test_opencap_five_rises_from_markers(tmp_path):
    (src,) = require("opencap-sts1/STS1_markers.trc")
    m, f, meta = _load(_ingest(tmp_path, src, "opencap"))
    res = _run(m, f, meta, chair_plate=None, feet_plate=None, foot_length_m=0.16)
    ev = res.events
    assert len(ev["rises"]) == 5
    assert [r["complete"] for r in ev["rises"]][1:] == [True] * 4
    # the clip starts seated with the trunk already flexing: rise 0's onset is censored,
    # so the first rise whose onset is observed is the one used downstream
    assert [r["onset_observed"] for r in ev["rises"]] == [False] + [True] * 4
    assert ev["selected_rise"] == 1
    assert ev["joint_centres"]["R knee"].startswith("r_knee shifted medially")
    assert any("no HEDO" in w for w in ev["warnings"])
    t, tab = res.table["time_s"], res.table
    means = []
    for r in ev["rises"]:
        w = (t >= r["start_s"]) & (t <= r["standing_s"])
        means.append([tab["shank_length_m"][w].mean(), tab["thigh_length_m"][w].mean()])
    assert np.ptp(np.array(means), axis=0).max() < 0.01  # stable across rises


def test_gaps_trimmed_at_the_ends_error_inside():
    m, f, meta, truth = make_trial()
    m2 = m.copy()
    m2.loc[:4, ["LKJC_x_m", "LKJC_y_m", "LKJC_z_m"]] = np.nan
    res = _run(m2, f, meta)
    assert res.table["time_s"].iloc[0] == pytest.approx(0.05)
    assert any("5 leading" in w for w in res.events["warnings"])
    assert np.allclose(res.table["phi3_rad"], truth["phi"][5:, 2], atol=1e-9)
    m3 = m.copy()
    m3.loc[200:210, ["RAJC_x_m", "RAJC_y_m", "RAJC_z_m"]] = np.nan
    with pytest.raises(SagittalError, match=r"R ankle missing at t = 2\.000 s"):
        _run(m3, f, meta)


def test_feet_on_two_plates_sum_to_one(trial, result):
    """Splitting the foot plate into two (30 % / 70 % of the force, COPs 5 cm behind and
    2.1 cm ahead so that their combined COP is the original) gives the same K0 reaction."""
    import copy

    markers, forces, meta = trial[:3]
    forces = forces.copy()
    meta = copy.deepcopy(meta)
    a, shift = 0.3, 0.05
    cop = forces[[f"fp2_COP{c}_m" for c in "xyz"]].to_numpy()
    for p, frac, dx in ((3, a, -shift), (4, 1 - a, a * shift / (1 - a))):
        for c in "xyz":
            forces[f"fp{p}_F{c}_N"] = frac * forces[f"fp2_F{c}_N"]
            forces[f"fp{p}_M{c}_Nm"] = 0.0
        for i, c in enumerate("xyz"):
            forces[f"fp{p}_COP{c}_m"] = cop[:, i] + dx * FWD[i]
        meta["plates"].append({**meta["plates"][1], "index": p})
    split = _run(markers, forces, meta, feet_plate=(3, 4))
    for col in ("feet_Fx_N", "feet_Fy_N", "feet_COPx_m", "feet_Mz_Nm"):
        np.testing.assert_allclose(split.table[col], result.table[col], atol=1e-9, err_msg=col)
    assert split.events["feet_plate"] == [3, 4]
    # one of the two alone is not the reaction
    single = _run(markers, forces, meta, feet_plate=3)
    assert np.max(np.abs(single.table["feet_Fy_N"] - result.table["feet_Fy_N"])) > 100.0
