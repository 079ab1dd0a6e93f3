"""Marker-set maps: the rigid cluster fit, the loader's errors, the shipped maps."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sagittal_factory import make_trial
from scipy.spatial.transform import Rotation

from sts_pipeline.errors import InputError
from sts_pipeline.io.markerset import read_marker_set, shipped_marker_sets
from sts_pipeline.kinematics.joint_centres import head_point, joint_centres
from sts_pipeline.kinematics.markerset import MarkerSetError, joint_centres_from_map
from sts_pipeline.kinematics.rigid import fit_rigid


def test_rigid_fit_recovers_a_known_motion_and_carries_a_point():
    rng = np.random.default_rng(1)
    ref = rng.normal(0.0, 0.1, (4, 3))
    point = np.array([0.05, -0.1, 0.02])
    n = 50
    rot = Rotation.random(n, random_state=2).as_matrix()
    trans = rng.normal(0.0, 1.0, (n, 3))
    obs = np.einsum("nij,kj->nki", rot, ref) + trans[:, None, :]
    fit = fit_rigid(ref, obs)
    np.testing.assert_allclose(fit.carry(point), rot @ point + trans, atol=1e-12)
    np.testing.assert_allclose(fit.rms_m, 0.0, atol=1e-12)
    # a hidden marker in some frames: three are enough; two are not
    obs[:10, 0] = np.nan
    obs[10:12, :2] = np.nan
    fit = fit_rigid(ref, obs)
    np.testing.assert_allclose(fit.carry(point)[:10], (rot @ point + trans)[:10], atol=1e-12)
    assert np.isnan(fit.carry(point)[10:12]).all() and np.isnan(fit.rms_m[10:12]).all()
    assert list(fit.n_markers[:13]) == [3] * 10 + [2, 2, 4]
    # marker noise: the residual measures it
    noisy = np.einsum("nij,kj->nki", rot, ref) + trans[:, None, :]
    noisy = noisy + rng.normal(0.0, 0.001, noisy.shape)
    assert 0.0003 < np.mean(fit_rigid(ref, noisy).rms_m) < 0.0015


def test_shipped_maps_load():
    assert shipped_marker_sets() == ["opencap", "opensim-medial-lateral", "plug-in-gait"]
    for name in shipped_marker_sets():
        ms = read_marker_set(name)
        assert ms.name == name and {"L_hip", "R_toe", "head"} <= set(ms.roles)


ROLES = ["L_hip", "R_hip", "L_knee", "R_knee", "L_ankle", "R_ankle", "L_toe", "R_toe", "head"]
FULL = "name: x\nroles:\n" + "\n".join(f"  {r}: {{marker: M}}" for r in ROLES) + "\n"


@pytest.mark.parametrize(
    ("text", "expect"),
    [
        ("name: x\nroles: {}\n", "invalid marker-set map at roles: 'L_hip' is a required"),
        ("name: x\nroles: [\n", "not a YAML marker-set map"),
        (FULL + "  L_heel: {teleport: A}\n", "invalid marker-set map at roles/L_heel"),
        (FULL + "  L_finger: {marker: A}\n", "invalid marker-set map at roles"),
    ],
)
def test_bad_map_names_the_file_and_the_place(tmp_path, text, expect):
    p = tmp_path / "lab.yaml"
    p.write_text(text)
    with pytest.raises(InputError, match=expect) as exc:
        read_marker_set(p)
    assert str(p) in str(exc.value)
    with pytest.raises(InputError, match="neither a YAML file nor a shipped map"):
        read_marker_set("no-such-map")


def test_undeclared_segment(tmp_path):
    p = tmp_path / "lab.yaml"
    p.write_text(FULL + "  L_heel: {marker: H, segment: foot}\n")
    with pytest.raises(InputError, match="role L_heel: segment 'foot' is not under segments"):
        read_marker_set(p)


def test_plug_in_gait_map_equals_the_name_matching():
    markers, _, meta, _ = make_trial()
    ms = read_marker_set("plug-in-gait")
    jc_map, head_map = joint_centres_from_map(ms, markers, height_m=1.59)
    jc = joint_centres(markers, height_m=1.59)
    head = head_point(markers, hip=jc.mean("hip"), height_m=1.59)
    for j in ("hip", "knee", "ankle", "toe"):
        np.testing.assert_array_equal(jc_map.left[j], jc.left[j])
        np.testing.assert_array_equal(jc_map.right[j], jc.right[j])
    assert head_map.kind == head.kind == "hedo"
    np.testing.assert_array_equal(head_map.position, head.position)
    assert jc_map.methods["L hip"] == "marker LHJC"
    # without the modelled points the map falls back to the medial shift of LKNE
    no_kjc = markers.drop(columns=[c for c in markers.columns if c[1:4] == "KJC"])
    jc_map, _ = joint_centres_from_map(ms, no_kjc, height_m=1.59)
    assert jc_map.methods["L knee"].startswith("LKNE shifted medially by")
    jc_auto = joint_centres(no_kjc, height_m=1.59)
    np.testing.assert_allclose(jc_map.left["knee"], jc_auto.left["knee"], atol=1e-12)


def test_opencap_map_and_a_missing_role():
    rng = np.random.default_rng(0)
    names = ["r_knee_study", "r_mknee_study", "L_knee_study", "L_mknee_study"]
    names += ["r_ankle_study", "r_mankle_study", "L_ankle_study", "L_mankle_study"]
    names += ["r_toe_study", "r_5meta_study", "L_toe_study", "L_5meta_study"]
    names += ["RHJC_study", "LHJC_study", "C7_study"]
    cols = {"time_s": np.arange(5) / 100.0}
    pos = {n: rng.normal(0.0, 0.3, (5, 3)) for n in names}
    for n, p in pos.items():
        cols.update({f"{n}_{a}_m": p[:, i] for i, a in enumerate("xyz")})
    markers = pd.DataFrame(cols)
    ms = read_marker_set("opencap")
    jc, head = joint_centres_from_map(ms, markers, height_m=1.7)
    np.testing.assert_allclose(jc.left["knee"], 0.5 * (pos["L_knee_study"] + pos["L_mknee_study"]))
    np.testing.assert_allclose(jc.right["toe"], 0.5 * (pos["r_toe_study"] + pos["r_5meta_study"]))
    np.testing.assert_array_equal(jc.right["hip"], pos["RHJC_study"])
    assert head.kind == "trunk_substitute"
    with pytest.raises(MarkerSetError, match=r"marker set 'opencap' .*role L_knee \(needs"):
        joint_centres_from_map(
            ms, markers.drop(columns=[f"L_mknee_study_{a}_m" for a in "xyz"]), height_m=1.7
        )


def test_a_missing_role_names_the_near_miss_spelling():
    from sts_pipeline.io.markerset import read_marker_set
    from sts_pipeline.kinematics.joint_centres import MarkerTable
    from sts_pipeline.kinematics.markerset import MarkerSetError, near_miss, resolve_marker_set

    assert near_miss(["L_Acromion"], ["C7", "L_Acromium"]) == " (found L_Acromium)"
    assert near_miss(["L_Acromion"], ["C7", "RASI"]) == ""
    cols = {f"{n}_{a}_m": [0.1 * k] for k, n in enumerate(["L_knie", "r_knee"]) for a in "xyz"}
    with pytest.raises(MarkerSetError, match=r"L_knee \(found L_knie\)"):
        resolve_marker_set(read_marker_set("opencap"), MarkerTable(pd.DataFrame(cols)))


def test_the_opensim_map_accepts_the_acromium_spelling():
    rng = np.random.default_rng(1)
    names = ["V_Sacral", "R_Pelvis", "L_Pelvis", "L_ASIS", "R_ASIS", "L_Heel", "R_Heel"]
    names += [f"{s}_{j}_{m}" for s in "LR" for j in ("Knee", "Ankle") for m in ("Lat", "Med")]
    names += [f"{s}_MTP{k}" for s in "LR" for k in (1, 5)] + ["L_Acromium", "R_Acromium"]
    pos = {n: rng.normal(0.0, 0.3, 3) + [0.0, 0.0, 1.0] for n in names}
    pose = pd.DataFrame({f"{n}_{a}_m": [p[i]] for n, p in pos.items() for i, a in enumerate("xyz")})
    markers = pd.concat([pose, pose], ignore_index=True).assign(time_s=[0.0, 0.01])
    _, head = joint_centres_from_map(read_marker_set("opensim-medial-lateral"), markers,
                                     static=pose, height_m=1.7)  # fmt: skip
    assert "L_Acromium" in head.method and head.kind == "trunk_substitute"
