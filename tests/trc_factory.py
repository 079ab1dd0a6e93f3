"""OpenSim-format writers for the tests: a .trc marker file and a .mot force file."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def write_trc(path: Path, labels, pts_m, *, rate=100.0, units="mm", t0=0.0, blank=()):
    """A trc as OpenSim/OpenCap write it; ``blank`` = (frame, marker) cells left empty."""
    scale = {"mm": 1000.0, "m": 1.0}[units]
    n = len(pts_m)
    lines = [
        f"PathFileType\t4\t(X/Y/Z)\t{path.name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
        "\tOrigNumFrames",
        f"{rate}\t{rate}\t{n}\t{len(labels)}\t{units}\t{rate}\t1\t{n}",
        "Frame#\tTime\t" + "\t\t\t".join(labels) + "\t\t\t",
        "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(labels))) + "\t",
        "",
    ]
    for k in range(n):
        cells = []
        for j in range(len(labels)):
            if (k, j) in blank:
                cells += ["", "", ""]
            else:
                cells += [f"{v * scale:.9f}" for v in pts_m[k, j]]
        lines.append(f"{k + 1}\t{t0 + k / rate:.8f}\t" + "\t".join(cells) + "\t")
    path.write_text("\n".join(lines) + "\n")
    return path


def write_mot(path: Path, t, forces, points, torques, prefixes=("ground_", "1_ground_")):
    cols = ["time"]
    for pre in prefixes:
        cols += [f"{pre}force_v{a}" for a in "xyz"] + [f"{pre}force_p{a}" for a in "xyz"]
    for pre in prefixes:
        cols += [f"{pre}torque_{a}" for a in "xyz"]
    rows = np.column_stack(
        [t] + [np.column_stack([f, p]) for f, p in zip(forces, points, strict=True)] + list(torques)
    )
    head = [
        path.name,
        "version=1",
        f"nRows={len(t)}",
        f"nColumns={len(cols)}",
        "inDegrees=yes",
        "endheader",
    ]
    body = ["\t".join(cols)] + ["\t".join(f"{v:.8f}" for v in r) for r in rows]
    path.write_text("\n".join(head + body) + "\n")
    return path
