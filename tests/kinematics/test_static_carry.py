"""Issue 28, last acceptance item: the OpenCap lab mocap's static-only medial knee and ankle
markers, carried into the sit-to-stand trials by the segments' clusters (``opencap`` map).

The sagittal stage's thigh and shank lengths (events ``static_lengths`` per side, the
table's L/R mean) against those the static trial gives directly: its medial-lateral
midpoints and R/L_HJC, read here from the trc text with numpy (median over the frames), not
with the package's reader. Each segment is measured between its own ends (6-DOF segment
tracking): the thigh from the HJC to the knee its thigh cluster carries, the shank from the
knee its shank cluster carries to the ankle. Both hold within 5 mm on every side and trial.
This fails on main (knee and ankle both on a shank cluster holding the non-rigid lateral
markers: thigh -12.0 mm on s4 R) and on branch thigh28 (one knee, carried by the thigh
cluster: shank -4.4 to -20.5 mm on 7 of 10 sides): the two clusters' knees are 14-33 mm
apart (soft tissue; events ``joint_separation``, docs/real_data.md "OpenCap lab: static-only
medial markers").
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from shared_data import shared_folder

from sts_pipeline import cli

pytestmark = pytest.mark.realdata

TRIALS = [
    ("opencap-s4", "STSAsym1"),
    ("opencap-expert1", "STS1"),
    ("opencap-expert1", "STSAsym1"),
    ("opencap-expert1", "STSFast1"),
    ("opencap-expert1", "STSweakLegs1"),
]
TOL_M = 0.005


def static_lengths(path) -> dict[str, dict[str, float]]:
    """Thigh (HJC to the knee midpoint) and shank (knee to ankle midpoint) per side [m] of a
    static trc, from the per-coordinate median over its frames."""
    lines = path.read_text().splitlines()
    names = [n for n in lines[3].split("\t")[2:] if n.strip()]
    rows = [row.split("\t")[2 : 2 + 3 * len(names)] for row in lines[5:] if row.strip()]
    data = np.array([[float(v) if v.strip() else np.nan for v in r] for r in rows])
    pose = np.nanmedian(data, axis=0).reshape(len(names), 3)
    p = {n.lower(): pose[i] for i, n in enumerate(names)}
    scale = {"mm": 1e-3, "m": 1.0}[lines[2].split("\t")[4].strip()]
    out = {}
    for side, pre in (("L", "l_"), ("R", "r_")):
        knee = 0.5 * (p[pre + "knee"] + p[pre + "mknee"])
        ankle = 0.5 * (p[pre + "ankle"] + p[pre + "mankle"])
        out[side] = {
            "thigh": scale * float(np.linalg.norm(p[f"{side.lower()}_hjc"] - knee)),
            "shank": scale * float(np.linalg.norm(knee - ankle)),
        }
    return out


@pytest.fixture(scope="module", params=TRIALS, ids=["/".join(t) for t in TRIALS])
def carried(request, tmp_path_factory):
    folder = shared_folder(request.param[0])
    trial = request.param[1]
    out = tmp_path_factory.mktemp("carry")
    argv = ["-q", "ingest", str(folder / f"{trial}.trc"), "--static", str(folder / "static1.trc")]
    assert cli.main([*argv, "--out", str(out / "in"), "--subject", "s", "--trial", trial]) == 0
    argv = ["-q", "sagittal", "--ingest-dir", str(out / "in"), "--out", str(out / "t.parquet")]
    argv += ["--marker-set", "opencap", "--height-m", "1.7", "--head-offset-m", "0"]
    assert cli.main(argv) == 0
    events = json.loads((out / "t.events.json").read_text())
    return static_lengths(folder / "static1.trc"), events, pd.read_parquet(out / "t.parquet")


def test_the_knee_is_carried_per_segment_and_the_ankle_by_the_shank(carried):
    _, ev, _ = carried
    for side in "LR":
        how = ev["joint_centres"][f"{side} knee"]
        assert f"carried per link by segment {side}_thigh (thigh), {side}_shank (shank)" in how
        assert ev["joint_centres"][f"{side} ankle"].endswith(f"carried by segment {side}_shank")
        sep = ev["joint_separation"][side]["knee"]
        assert sep["links"] == ["thigh", "shank"]
        # the two clusters' knees separate by soft tissue (docs/real_data.md): reported, and
        # of the size measured there (14-33 mm median), not zero and not a misplaced cluster
        assert 0.005 < sep["median_m"] <= sep["p95_m"] < 0.06, sep
        assert "ankle" not in ev["joint_separation"][side]
    # the clusters hold only markers that stay rigid with each other
    assert all(f["residual_rms_mean_m"] < 0.004 for f in ev["static_fit"].values())


def test_the_static_lengths_are_the_static_trials_own(carried):
    ref, ev, _ = carried
    for side in "LR":
        for seg in ("thigh", "shank"):
            got = ev["static_lengths"][side][seg]["static_m"]
            assert got == pytest.approx(ref[side][seg], abs=1e-6)


def test_the_thigh_and_the_shank_agree_within_5_mm_with_the_static_trial(carried):
    ref, ev, table = carried
    # the table's L/R mean (what the model stage averages; in the table before issue 28)
    for seg in ("thigh", "shank"):
        lr = 0.5 * (ref["L"][seg] + ref["R"][seg])
        got = float(np.median(table[f"{seg}_length_m"]))
        assert abs(got - lr) <= TOL_M, (seg, got, lr)
        for side in "LR":
            got = ev["static_lengths"][side][seg]["dynamic_median_m"]
            assert abs(got - ref[side][seg]) <= TOL_M, (side, seg, got, ref[side][seg])
