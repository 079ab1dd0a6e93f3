"""Thigh and shank lengths with static-only joint centres carried by clusters (not a test).

``python benchmarks/static_carry.py [MAP ...]`` (default ``opencap``; a shipped map's name
or a YAML file, e.g. main's map saved with ``git show main:sts_pipeline/data/markersets/
opencap.yaml > /tmp/old.yaml``, to compare maps side by side in one run). For the OpenCap
lab mocap of ``../shared/data`` (``STS_SHARED_DATA``; opencap-s4 and opencap-expert1, whose
medial knee and ankle markers are in the static trial only) it ingests each trial with its
static trial (``sts ingest``), computes the joint centres as ``sts sagittal`` does
(``joint_centres_from_map``) and prints per side and segment the dynamic-minus-static length
[mm] (static: the static trial's own midpoints and R/L_HJC): the median over the trial, its
5th-95th percentiles, and the medians over the seated frames (thigh more than 60 deg from
vertical) and the standing ones (less than 20 deg), with the cluster fit residuals.
Then the raw markers alone, no carrying: lateral knee marker to HJC and to the lateral ankle
marker, and the distance between the knee midpoint carried by the thigh cluster and by the
shank cluster (docs/real_data.md, "OpenCap lab: static-only medial markers").
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.cli import main as sts_main
from sts_pipeline.io.markerset import read_marker_set
from sts_pipeline.kinematics.joint_centres import MarkerTable
from sts_pipeline.kinematics.markerset import (
    joint_centres_from_map,
    joint_separation,
    static_length_check,
    static_table,
)
from sts_pipeline.kinematics.rigid import fit_rigid

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from shared_data import shared_data  # noqa: E402

TRIALS = {
    "opencap-s4": ("STSAsym1",),
    "opencap-expert1": ("STS1", "STSAsym1", "STSFast1", "STSweakLegs1"),
}
SEGMENTS = (("thigh", "hip", "knee"), ("shank", "knee", "ankle"))


def ingest(folder: Path, trial: str, out: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    argv = ["-q", "ingest", str(folder / f"{trial}.trc"), "--static", str(folder / "static1.trc")]
    argv += ["--out", str(out), "--subject", folder.name, "--trial", trial]
    if sts_main(argv) != 0:
        raise SystemExit(f"sts ingest failed on {folder / trial}")
    return pd.read_parquet(out / "markers.parquet"), pd.read_parquet(out / "static.parquet")


def phases(hip: np.ndarray, knee: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Seated and standing frames from the thigh's angle to the vertical (ingest: +y up)."""
    v = knee - hip
    incl = np.degrees(np.arccos(np.abs(v[:, 1]) / np.linalg.norm(v, axis=1)))
    return incl > 60.0, incl < 20.0


def fmt(d_mm: np.ndarray, seated: np.ndarray, standing: np.ndarray) -> str:
    p5, med, p95 = np.nanpercentile(d_mm, [5, 50, 95])
    sit = np.nanmedian(d_mm[seated]) if seated.any() else np.nan
    up = np.nanmedian(d_mm[standing]) if standing.any() else np.nan
    return f"{med:+6.1f} [{p5:+6.1f}, {p95:+6.1f}]  seated {sit:+6.1f}  standing {up:+6.1f}"


def carried(markers: MarkerTable, pose: MarkerTable, names: list[str], point) -> np.ndarray:
    names = [n for n in names if markers.has(n) and pose.has(n)]
    ref = np.stack([pose.get(pose.find(n))[0] for n in names])
    obs = np.stack([markers.get(markers.find(n)) for n in names], axis=1)
    return fit_rigid(ref, obs).carry(point)


def raw_markers(markers: pd.DataFrame, static: pd.DataFrame) -> None:
    dyn, pose = MarkerTable(markers), MarkerTable(static.iloc[:1])
    for side in "LR":
        p = "r_" if side == "R" else "L_"

        def live(n):
            return dyn.get(dyn.find(n))

        def stat(n):
            return pose.get(pose.find(n))[0]

        seated, standing = phases(live(f"{side}_HJC"), live(p + "knee"))
        for what, a, b in (("HJC - lateral knee", f"{side}_HJC", p + "knee"),
                           ("lateral knee - lateral ankle", p + "knee", p + "ankle")):  # fmt: skip
            d = 1000 * (
                np.linalg.norm(live(a) - live(b), axis=1) - np.linalg.norm(stat(a) - stat(b))
            )
            print(f"    {side} {what:32s} {fmt(d, seated, standing)}")
        mid = 0.5 * (stat(p + "knee") + stat(p + "mknee"))
        thigh = carried(dyn, pose, [f"{p}thigh{i}" for i in range(1, 6)], mid)
        shank = carried(dyn, pose, [f"{p}sh{i}" for i in range(1, 5)] + [p + "shank_antsup"], mid)
        d = 1000 * np.linalg.norm(thigh - shank, axis=1)
        print(f"    {side} {'knee by thigh - by shank cluster':32s} {fmt(d, seated, standing)}")


def main() -> None:
    maps = sys.argv[1:] or ["opencap"]
    with tempfile.TemporaryDirectory() as tmp:
        for name, trials in TRIALS.items():
            folder = shared_data() / name
            for trial in trials:
                markers, static = ingest(folder, trial, Path(tmp) / name / trial)
                print(f"{name} {trial}: dynamic minus static [mm], median [p5, p95]")
                for m in maps:
                    ms = read_marker_set(m)
                    jc, _ = joint_centres_from_map(ms, markers, static=static)
                    check, _ = static_length_check(ms, static, jc, slice(None))
                    fits = ", ".join(f"{s} {1000 * f['residual_rms_mean_m']:.1f}"
                                     for s, f in jc.static_fit.items())  # fmt: skip
                    print(f"  map {m}: cluster residual RMS [mm] {fits}")
                    for side in "LR":
                        seated, standing = phases(
                            jc.end(side, "hip", "thigh"), jc.end(side, "knee", "thigh")
                        )
                        for seg, a, b in SEGMENTS:  # each segment between its own ends
                            ends = jc.end(side, a, seg), jc.end(side, b, seg)
                            d = np.linalg.norm(ends[0] - ends[1], axis=1)
                            d = 1000 * (d - check[side][seg]["static_m"])
                            ref = 1000 * check[side][seg]["static_m"]
                            print(f"    {side} {seg} (static {ref:.1f}) {fmt(d, seated, standing)}")
                        for joint, sep in joint_separation(jc, slice(None)).get(side, {}).items():
                            print(f"    {side} {joint} copies {'/'.join(sep['links'])} apart: "
                                  f"median {1000 * sep['median_m']:.1f}, "
                                  f"p95 {1000 * sep['p95_m']:.1f} mm")  # fmt: skip
                if static_table(static) is not None:
                    print("  raw markers, no carrying:")
                    raw_markers(markers, static)


if __name__ == "__main__":
    main()
