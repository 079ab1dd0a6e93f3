"""OpenSim-format writers for the tests: a .trc marker file and a .mot force file."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sts_pipeline.io.trc import format_trc


def write_trc(path: Path, labels, pts_m, *, rate=100.0, units="mm", t0=0.0, blank=()):
    """A trc as OpenSim/OpenCap write it; ``blank`` = (frame, marker) cells left empty."""
    text = format_trc(
        path.name, list(labels), np.asarray(pts_m), rate_hz=rate, units=units, t0=t0,
        blank=tuple(blank),
    )  # fmt: skip
    path.write_text(text)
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
