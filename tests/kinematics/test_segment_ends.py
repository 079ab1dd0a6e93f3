"""A joint carried per segment (issue 28): each link between its own ends.

A synthetic rigid-body trial (the sagittal fixture's chain) whose knee and ankle exist in the
static pose only. A shank cluster moves rigidly with the true shank; a thigh cluster moves
with the true thigh plus a known soft-tissue offset d(t), so the thigh cluster's copy of the
knee is the true knee + d(t) and the shank cluster's copy the true knee. With the knee
carried per link the shank is exactly its static length and angle, the thigh runs from the
hip marker to the true knee + d(t), and the copies are |d(t)| apart; with one cluster
carrying the knee (the map format before) the thigh ends at the shank's knee.
"""

from __future__ import annotations

import numpy as np
import pytest
from sagittal_factory import FWD, LAT, LENGTHS, ORIGIN, UP, make_trial

from sts_pipeline.errors import InputError
from sts_pipeline.io.markerset import read_marker_set
from sts_pipeline.kinematics.markerset import joint_centres_from_map, joint_separation

WIDTH = 0.08  # the fixture's lateral offset of ankle, knee and hip markers
# cluster markers in a link's frame: along the link, across it (sagittal), lateral offset
CLUSTER = [(0.10, 0.06, 0.02), (0.20, 0.07, -0.03), (0.28, 0.05, 0.04), (0.15, -0.04, 0.05)]

MAP = """name: two-clusters
segments:
  L_thigh: [LTH1, LTH2, LTH3, LTH4]
  R_thigh: [RTH1, RTH2, RTH3, RTH4]
  L_shank: [LSH1, LSH2, LSH3, LSH4]
  R_shank: [RSH1, RSH2, RSH3, RSH4]
roles:
  L_hip: {marker: LHJC}
  R_hip: {marker: RHJC}
  L_knee: {marker: LKJC, segment: KNEE_L}
  R_knee: {marker: RKJC, segment: KNEE_R}
  L_ankle: {marker: LAJC, segment: L_shank}
  R_ankle: {marker: RAJC, segment: R_shank}
  L_toe: {marker: LTOE}
  R_toe: {marker: RTOE}
  head: {hedo: HEDO}
"""


def offset(t):
    """The thigh cluster's soft-tissue offset [m], K0 (forward, up), (n, 2)."""
    return np.column_stack([0.015 + 0.01 * np.sin(2 * np.pi * t / 5.0), 0.006 + 0 * t])


def lab(p2, lateral):
    return p2[..., :1] * FWD + p2[..., 1:2] * UP + lateral[..., None] * LAT


def clusters(markers, truth, d):
    """Cluster marker columns: thigh cluster on the knee->hip link shifted by d, shank
    cluster on the ankle->knee link."""
    P, phi = truth["P"], truth["phi"]
    cols = {}
    for side, sgn in (("L", -1.0), ("R", 1.0)):
        origin = ORIGIN + sgn * WIDTH * LAT  # K0's origin at this side's joint markers
        for name, base, ang, shift in (("TH", 2, phi[:, 2], d), ("SH", 1, phi[:, 1], 0 * d)):
            u = np.column_stack([np.sin(ang), -np.cos(ang)])
            n = np.column_stack([np.cos(ang), np.sin(ang)])
            for k, (a, b, c) in enumerate(CLUSTER, 1):
                p2 = P[:, base] + shift + a * u + b * n
                p = origin + lab(p2, np.full(len(P), sgn * c))
                cols.update({f"{side}{name}{k}_{x}_m": p[:, i] for i, x in enumerate("xyz")})
    return markers.assign(**cols)


def trial(tmp_path, knee):
    markers, forces, meta, truth = make_trial()
    d = offset(truth["t"])
    static = clusters(markers.iloc[:1].reset_index(drop=True), _first(truth), 0 * d[:1])
    static = static.drop(columns="time_s")
    dyn = clusters(markers, truth, d)
    dyn = dyn.drop(columns=[c for c in dyn.columns if c[1:4] in ("KJC", "AJC")])
    path = tmp_path / "map.yaml"
    path.write_text(MAP.replace("KNEE_L", knee.format(s="L")).replace("KNEE_R", knee.format(s="R")))
    ms = read_marker_set(path)
    res = _run_map(dyn, forces, meta, ms, static)
    return res, truth, d, ms, dyn, static, markers


def _first(truth):
    return {"P": truth["P"][:1], "phi": truth["phi"][:1]}


def _run_map(markers, forces, meta, ms, static):
    from sts_pipeline.kinematics.sagittal import SagittalOptions, sagittal_trial

    opts = SagittalOptions(chair_plate=1, feet_plate=2)
    return sagittal_trial(
        markers=markers, forces=forces, meta=meta, options=opts, marker_set=ms, static=static
    )


PER_LINK = "{{thigh: {s}_thigh, shank: {s}_shank}}"


def test_each_link_between_its_own_ends(tmp_path):
    res, truth, d, ms, dyn, static, markers = trial(tmp_path, PER_LINK)
    tab, ev = res.table, res.events
    P, phi = truth["P"], truth["phi"]
    # the shank: both ends on the rigid shank cluster, its static length and true angle
    np.testing.assert_allclose(tab["shank_length_m"], LENGTHS[1], atol=1e-9)
    np.testing.assert_allclose(tab["phi2_rad"], phi[:, 1], atol=1e-9)
    # the thigh: from the thigh cluster's knee (true knee + d) to the hip marker
    v = P[:, 3] - (P[:, 2] + d)
    np.testing.assert_allclose(tab["thigh_length_m"], np.linalg.norm(v, axis=1), atol=1e-9)
    wrapped = np.angle(np.exp(1j * (tab["phi3_rad"] - np.arctan2(v[:, 0], -v[:, 1]))))
    np.testing.assert_allclose(wrapped, 0.0, atol=1e-9)
    assert np.ptp(tab["thigh_length_m"]) > 0.005  # the offset is felt, not a constant
    # the chain's knee point: the mean of the two copies
    knee = np.column_stack([tab["knee_x_m"], tab["knee_y_m"]])
    ankle = np.column_stack([tab["ankle_x_m"], tab["ankle_y_m"]])
    np.testing.assert_allclose(knee - ankle, P[:, 2] + 0.5 * d - P[:, 1], atol=1e-9)
    # the separation of the copies is |d|, per side
    sep = np.linalg.norm(d, axis=1)
    for side in "LR":
        got = ev["joint_separation"][side]["knee"]
        assert got["links"] == ["thigh", "shank"]
        assert got["median_m"] == pytest.approx(np.median(sep), abs=1e-9)
        assert got["p95_m"] == pytest.approx(np.percentile(sep, 95), abs=1e-9)
        lengths = ev["static_lengths"][side]
        assert lengths["shank"]["difference_m"] == pytest.approx(0.0, abs=1e-9)
        assert lengths["thigh"]["static_m"] == pytest.approx(LENGTHS[2], abs=1e-9)
    how = ev["joint_centres"]["L knee"]
    assert "carried per link by segment L_thigh (thigh), L_shank (shank)" in how
    # the copies themselves, straight from the map
    jc, _ = joint_centres_from_map(ms, dyn, static=static)
    copies = jc.copies["L"]["knee"]
    true_knee = markers[[f"LKJC_{a}_m" for a in "xyz"]].to_numpy()
    np.testing.assert_allclose(copies["shank"], true_knee, atol=1e-9)
    np.testing.assert_allclose(copies["thigh"], true_knee + lab(d, 0 * d[:, 0]), atol=1e-9)
    np.testing.assert_allclose(jc.left["knee"], 0.5 * (copies["thigh"] + copies["shank"]))
    assert joint_separation(jc, slice(None))["L"]["knee"]["max_m"] == pytest.approx(sep.max())


def test_one_cluster_carrying_the_knee_is_the_format_before(tmp_path):
    res, truth, d, *_ = trial(tmp_path, "{s}_shank")
    tab, ev = res.table, res.events
    P, phi = truth["P"], truth["phi"]
    # both the thigh and the shank end at the shank cluster's (true) knee: no separation
    np.testing.assert_allclose(tab["thigh_length_m"], LENGTHS[2], atol=1e-9)
    np.testing.assert_allclose(tab["phi3_rad"], phi[:, 2], atol=1e-9)
    np.testing.assert_allclose(tab["shank_length_m"], LENGTHS[1], atol=1e-9)
    assert "joint_separation" not in ev
    assert ev["joint_centres"]["L knee"].endswith("carried by segment L_shank")
    # and the thigh cluster alone: the thigh ends at true knee + d, the shank too
    res, *_ = trial(tmp_path, "{s}_thigh")
    v = P[:, 3] - (P[:, 2] + d)
    np.testing.assert_allclose(res.table["thigh_length_m"], np.linalg.norm(v, axis=1), atol=1e-9)
    w = P[:, 2] + d - P[:, 1]
    np.testing.assert_allclose(res.table["shank_length_m"], np.linalg.norm(w, axis=1), atol=1e-9)


@pytest.mark.parametrize(
    ("segment", "expect"),
    [
        ("{foot: L_shank}", "segment per link names foot, but the links ending at it are thigh"),
        ("{thigh: L_femur}", "role L_knee: segment 'L_femur' is not under segments"),
        ("{hip: L_thigh}", "invalid marker-set map at roles/L_knee"),
    ],
)
def test_a_bad_per_link_segment_names_the_role(tmp_path, segment, expect):
    path = tmp_path / "map.yaml"
    path.write_text(MAP.replace("KNEE_L", segment).replace("KNEE_R", "R_shank"))
    with pytest.raises(InputError, match=expect):
        read_marker_set(path)


def test_static_pose_fixture_is_consistent():
    """The cluster builder puts the static knee where the fixture's KJC marker is."""
    markers, _, _, truth = make_trial()
    d = offset(truth["t"])
    dyn = clusters(markers, truth, 0 * d)
    k = dyn[[f"LKJC_{a}_m" for a in "xyz"]].to_numpy()
    t1 = dyn[[f"LTH1_{a}_m" for a in "xyz"]].to_numpy()
    s1 = dyn[[f"LSH1_{a}_m" for a in "xyz"]].to_numpy()
    a = dyn[[f"LAJC_{a}_m" for a in "xyz"]].to_numpy()
    h = dyn[[f"LHJC_{a}_m" for a in "xyz"]].to_numpy()
    # each cluster marker stays at fixed distances from its link's two joints
    for m, (j1, j2) in ((t1, (k, h)), (s1, (k, a))):
        for j in (j1, j2):
            assert np.ptp(np.linalg.norm(m - j, axis=1)) < 1e-9
