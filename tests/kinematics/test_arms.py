"""Arm angles relative to the HAT line (kinematics/arms.py): constructed marker positions
with known angles (exact), the sagittal stage's optional columns, and opencap-s4's arms
against an independent computation from the raw .trc."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from sagittal_factory import LAT, _run, chain, make_trial, to_lab
from shared_data import shared_folder

import sts_pipeline
from sts_pipeline import cli
from sts_pipeline.io.markerset import read_marker_set
from sts_pipeline.kinematics.arms import arm_angles
from sts_pipeline.kinematics.sagittal import SagittalOptions, sagittal_trial
from sts_pipeline.model.bodies import ARM_COLUMNS, mean_posture


def _hat(phi4):
    """Unit vectors along the HAT (hip -> head) and across it (anterior), (n, 2) each."""
    u = np.stack([np.sin(phi4), -np.cos(phi4)], axis=-1)
    w = np.stack([-np.cos(phi4), -np.sin(phi4)], axis=-1)  # the model core's across axis
    return u, w


def _arm(shoulder, u, w, upper, fore, l_ua=0.3, l_fa=0.25):
    """Elbow and wrist from the shoulder and known angles in the HAT frame."""

    def d(a):
        return -np.cos(a)[:, None] * u + np.sin(a)[:, None] * w

    elbow = shoulder + l_ua * d(upper)
    return elbow, elbow + l_fa * d(fore)


def test_known_angles_exact_and_sides_averaged():
    n = 50
    phi4 = np.linspace(np.pi - 0.9, np.pi + 0.2, n)  # trunk leaning forward to slightly back
    hip = np.column_stack([np.linspace(-0.3, 0.1, n), np.linspace(0.45, 0.9, n)])
    u, w = _hat(phi4)
    head = hip + 0.8 * u
    upper, fore = np.linspace(-0.4, 0.9, n), np.linspace(0.2, 2.8, n)
    half = 0.15  # the sides differ by +-half: their circular mean is the middle exactly
    sides = {}
    for s, sign in (("L", 1.0), ("R", -1.0)):
        shoulder = hip + 0.5 * u + 0.02 * sign * w  # off the line: only directions count
        elbow, wrist = _arm(shoulder, u, w, upper + sign * half, fore - sign * half)
        sides[s] = {"shoulder": shoulder, "elbow": elbow, "wrist": wrist}
    a_u, a_f = arm_angles(hip=hip, head=head, sides=sides)
    np.testing.assert_allclose(a_u, upper, atol=1e-12)
    np.testing.assert_allclose(a_f, fore, atol=1e-12)
    # a side missing in some frames leaves the other side's angle there
    gap = dict(sides["R"])
    gap["wrist"] = gap["wrist"].copy()
    gap["wrist"][10:20] = np.nan
    _, a_f2 = arm_angles(hip=hip, head=head, sides={"L": sides["L"], "R": gap})
    np.testing.assert_allclose(a_f2[10:20], fore[10:20] - half, atol=1e-12)  # L: fore - half
    np.testing.assert_allclose(a_f2[:10], fore[:10], atol=1e-12)
    # no side: NaN
    none = {"L": {k: np.full_like(v, np.nan) for k, v in sides["L"].items()}}
    assert np.isnan(arm_angles(hip=hip, head=head, sides=none)[0]).all()


def test_hanging_forward_and_up_and_no_wrap():
    hip, head = np.array([[0.0, 0.5]] * 3), np.array([[0.0, 1.3]] * 3)  # upright
    sh = np.array([[0.0, 1.0]] * 3)
    elbow = sh + np.array([[0.0, -0.3], [0.3, 0.0], [0.0, 0.3]])  # down, forward, up
    wrist = elbow + np.array([[0.0, -0.25], [0.0, 0.25], [-0.001, 0.25]])
    side = {"shoulder": sh, "elbow": elbow, "wrist": wrist}
    a_u, a_f = arm_angles(hip=hip, head=head, sides={"L": side})
    np.testing.assert_allclose(a_u, [0.0, np.pi / 2, np.pi], atol=1e-12)
    np.testing.assert_allclose(a_f[:2], [0.0, np.pi], atol=1e-12)
    assert a_f[2] == pytest.approx(-np.pi + np.arctan(0.001 / 0.25), abs=1e-12)
    # forearms either side of straight up: the circular mean is pi, not 0
    stats = mean_posture(np.array([0.1, 0.1]), np.array([np.pi - 0.05, -np.pi + 0.05]))
    assert abs(stats["forearm_rad"]) == pytest.approx(np.pi, abs=1e-12)
    assert stats["forearm_sd_rad"] == pytest.approx(0.05, rel=1e-3)
    assert stats["upper_arm_sd_rad"] == pytest.approx(0.0, abs=1e-6)


UPPER, FORE = 0.3, 1.9  # the fixture's arm angles relative to the HAT [rad]


def _with_arms(markers, truth, *, sides="LR"):
    """Plug-in Gait arm markers on the factory trial at known angles (3-D: lateral offsets)."""
    P = chain(truth["phi"])
    u, w = _hat(truth["phi"][:, 3])
    n = len(P)
    shoulder = P[:, 3] + 0.55 * u
    elbow, wrist = _arm(shoulder, u, w, np.full(n, UPPER), np.full(n, FORE))
    cols = {}
    for s in sides:
        sign = -1.0 if s == "L" else 1.0
        for name, p, lat in (("SHO", shoulder, 0.18), ("ELB", elbow, 0.22)):
            q = to_lab(p, sign * lat)
            cols.update({f"{s}{name}_{a}_m": q[:, i] for i, a in enumerate("xyz")})
        for name, dz in (("WRA", 0.025), ("WRB", -0.025)):  # the wrist bar, across the wrist
            q = to_lab(wrist, sign * 0.2) + dz * LAT
            cols.update({f"{s}{name}_{a}_m": q[:, i] for i, a in enumerate("xyz")})
    return pd.concat([markers, pd.DataFrame(cols)], axis=1)


def test_sagittal_columns_from_plug_in_gait_arm_markers():
    m, f, meta, truth = make_trial()
    pig = read_marker_set("plug-in-gait")
    res = sagittal_trial(markers=_with_arms(m, truth), forces=f, meta=meta,
                         options=SagittalOptions(chair_plate=1, feet_plate=2),
                         arm_marker_sets=(pig,))  # fmt: skip
    tab, doc = res.table, res.events["arm_angles"]
    assert doc["available"] and doc["sides"] == ["L", "R"]
    assert doc["methods"]["L wrist"] == "midpoint of LWRA, LWRB"
    np.testing.assert_allclose(tab["upper_arm_rel_rad"], UPPER, atol=1e-9)
    np.testing.assert_allclose(tab["forearm_rel_rad"], FORE, atol=1e-9)
    # one side only
    res1 = sagittal_trial(markers=_with_arms(m, truth, sides="R"), forces=f, meta=meta,
                          options=SagittalOptions(chair_plate=1, feet_plate=2),
                          arm_marker_sets=(pig,))  # fmt: skip
    assert res1.events["arm_angles"]["sides"] == ["R"]
    np.testing.assert_allclose(res1.table["forearm_rel_rad"], FORE, atol=1e-9)


def test_no_arm_markers_no_columns():
    m, f, meta, _ = make_trial()
    res = sagittal_trial(markers=m, forces=f, meta=meta,
                         options=SagittalOptions(chair_plate=1, feet_plate=2),
                         arm_marker_sets=(read_marker_set("plug-in-gait"),))  # fmt: skip
    assert not set(ARM_COLUMNS) & set(res.table.columns)
    doc = res.events["arm_angles"]
    assert doc["available"] is False and "plug-in-gait" in doc["message"]
    # the shipped map by its place in the package: the events do not say where it is cloned
    assert "(sts_pipeline/data/markersets/plug-in-gait.yaml)" in doc["message"]
    assert str(Path(sts_pipeline.__file__).resolve().parents[1]) not in json.dumps(res.events)
    # the leg roles of a map with arm roles are unaffected by the arm roles' absence
    assert "L shoulder" not in res.events["joint_centres"]
    assert _run(m, f, meta).events["arm_angles"]["available"] is False


def _trc(path):
    lines = path.read_text().splitlines()
    names = lines[3].split("\t")
    data = np.genfromtxt(lines[5:], delimiter="\t", filling_values=np.nan)
    cols = {"time": data[:, 1]}
    for k, name in enumerate(names):
        if name.strip() and k >= 2:
            cols[name.strip()] = data[:, k : k + 3]
    return cols


@pytest.mark.realdata
def test_opencap_s4_arms_against_the_raw_trc(tmp_path):
    s4 = shared_folder("opencap-s4")
    argv = ["-q", "ingest", str(s4 / "STSAsym1.trc"), "--forces", str(s4 / "STSAsym1_grf.mot")]
    argv += ["--static", str(s4 / "static1.trc"), "--static-forces", str(s4 / "static1_grf.mot")]
    argv += ["--out", str(tmp_path / "ingest"), "--subject", "s4", "--trial", "STSAsym1"]
    assert cli.main(argv) == 0
    argv = ["-q", "sagittal", "--ingest-dir", str(tmp_path / "ingest")]
    argv += ["--out", str(tmp_path / "t.parquet"), "--chair-plate", "none", "--feet-plate", "1,2"]
    argv += ["--body-mass-kg", "60", "--height-m", "1.68", "--marker-set", "opencap"]
    argv += ["--head-offset-m", "0"]
    assert cli.main(argv) == 0
    tab = pd.read_parquet(tmp_path / "t.parquet")
    ev = json.loads((tmp_path / "t.events.json").read_text())
    assert ev["arm_angles"]["available"] and ev["arm_angles"]["sides"] == ["L", "R"]
    assert np.isfinite(tab[list(ARM_COLUMNS)].to_numpy()).all()
    # independent: the raw trc (Y up, +X forward; data README), hip = mean HJC, the HAT line
    # through C7 (no head marker: the head is C7 extended along the hip line)
    raw = _trc(s4 / "STSAsym1.trc")
    t = tab["time_s"].to_numpy()
    idx = np.searchsorted(raw["time"] - raw["time"][0], t - 1e-6)
    xy = {k: v[idx][:, :2] for k, v in raw.items() if k != "time"}
    hip = 0.5 * (xy["L_HJC"] + xy["R_HJC"])
    u = (xy["C7"] - hip) / np.linalg.norm(xy["C7"] - hip, axis=1, keepdims=True)
    w = np.stack([u[:, 1], -u[:, 0]], axis=1)
    ref = {}
    for seg, (a, b) in {"upper": (("Shoulder",), ("elbow_lat", "elbow_med")),
                        "fore": (("elbow_lat", "elbow_med"), ("wrist_radius", "wrist_ulna"))
                        }.items():  # fmt: skip
        vec = 0.0
        for s in "LR":
            pa = np.mean([xy[f"{s}_{n}"] for n in a], axis=0)
            pb = np.mean([xy[f"{s}_{n}"] for n in b], axis=0)
            d = pb - pa
            c, sn = -np.sum(d * u, axis=1), np.sum(d * w, axis=1)
            vec = vec + np.stack([c, sn], axis=1) / np.hypot(c, sn)[:, None]
        ref[seg] = np.arctan2(vec[:, 1], vec[:, 0])
    ok = np.isfinite(ref["upper"]) & np.isfinite(ref["fore"])  # raw gaps (ingest fills them)
    assert ok.mean() > 0.95
    np.testing.assert_allclose(tab["upper_arm_rel_rad"][ok], ref["upper"][ok], atol=1e-6)
    np.testing.assert_allclose(tab["forearm_rel_rad"][ok], ref["fore"][ok], atol=1e-6)
