"""Sagittal-stage fixture: an ingest-format trial from known link angles, lengths and forces.

Markers in a Z-up lab facing -Y, chair and foot plates; shared by the sagittal and
subject-model tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.kinematics.sagittal import SagittalOptions, sagittal_trial

G = 9.81
LENGTHS = np.array([0.17, 0.3717, 0.3771, 0.7742])
SEATED = np.deg2rad([0.0, 170.4704, 254.7995, 184.6103])
HEAD_OFFSET = 0.1536
DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"


def _minjerk(x):
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10 - 15 * x + 6 * x**2)


def true_angles(t, *, t_rise=1.5, t_stand=3.5, cycles=1, period=4.0, a0=0.075, rock=0.004):
    """Known link angles (n, 4) [rad]: seated -> standing with a forward trunk lean."""
    s = np.zeros_like(t)
    lean = np.zeros_like(t)
    for c in range(cycles):
        t0 = t_rise + c * period
        up = _minjerk((t - t0) / (t_stand - t_rise))
        down = _minjerk((t - t0 - (t_stand - t_rise) - 0.8) / 1.2) if cycles > 1 else 0 * t
        s = s + up - down
        x = np.clip((t - t0 + 0.3) / (t_stand - t_rise), 0, 1)
        lean = lean + (4 * x * (1 - x)) ** 3 * 0.6
    a = a0 + rock * np.sin(2 * np.pi * 0.3 * t)
    phi1 = 1.5 * np.pi - np.arcsin(a / LENGTHS[0])
    phi = np.column_stack([phi1] + [SEATED[i] + s * (np.pi - SEATED[i]) for i in (1, 2, 3)])
    phi[:, 3] -= lean
    return phi


def chain(phi):
    """K0 positions of toe, ankle, knee, hip, head, (n, 5, 2)."""
    seg = LENGTHS[None, :, None] * np.stack([np.sin(phi), -np.cos(phi)], axis=-1)
    return np.concatenate([np.zeros((len(phi), 1, 2)), np.cumsum(seg, axis=1)], axis=1)


FWD = np.array([0.0, -1.0, 0.0])
UP = np.array([0.0, 0.0, 1.0])
LAT = np.cross(FWD, UP)  # subject's right
ORIGIN = np.array([0.1, 0.3, 0.0])


def to_lab(p2, lateral=0.0):
    return ORIGIN + p2[..., :1] * FWD + p2[..., 1:2] * UP + lateral * LAT


def make_trial(
    *,
    duration=5.0,
    rate=100.0,
    analog=1000.0,
    t_so=2.4,
    power=1.0,
    cycles=1,
    hedo=True,
    chair=True,
    drop=(),
    t_start=0.0,
    mass=48.0,
    rock=0.004,
    seat_x=None,
    seat_h=0.45,
):
    """An ingest-format trial with known truth: (markers, forces, meta, truth)."""
    t = np.arange(int(round(duration * rate))) / rate
    tt = t + t_start
    phi = true_angles(tt, cycles=cycles, rock=rock)
    P = chain(phi)
    cols = {"time_s": t}
    widths = {"toe": 0.05, "ankle": 0.08, "knee": 0.08, "hip": 0.08}  # 3-D = sagittal lengths
    jidx = {"toe": 0, "ankle": 1, "knee": 2, "hip": 3}
    pig = {"ankle": "AJC", "knee": "KJC", "hip": "HJC"}
    for side, sgn in (("L", -1.0), ("R", 1.0)):
        for j, k in jidx.items():
            p = to_lab(P[:, k], sgn * widths[j])
            name = f"{side}TOE" if j == "toe" else f"{side}{pig[j]}"
            if j == "toe":
                p = p + 0.015 * UP
            cols.update({f"{name}_{a}_m": p[:, i] for i, a in enumerate("xyz")})
        kne = to_lab(P[:, 2], sgn * (widths["knee"] + 0.012))
        cols.update({f"{side}KNE_{a}_m": kne[:, i] for i, a in enumerate("xyz")})
        hee = to_lab(P[:, 1] + np.array([-0.06, -0.05]), sgn * widths["ankle"])
        cols.update({f"{side}HEE_{a}_m": hee[:, i] for i, a in enumerate("xyz")})
    head = P[:, 4]
    u = (head - P[:, 3]) / np.linalg.norm(head - P[:, 3], axis=1, keepdims=True)
    if hedo:
        h = to_lab(head + HEAD_OFFSET * u)
        cols.update({f"HEDO_{a}_m": h[:, i] for i, a in enumerate("xyz")})
    c7 = to_lab(head - 0.11 * u)
    cols.update({f"C7_{a}_m": c7[:, i] for i, a in enumerate("xyz")})
    markers = pd.DataFrame(cols)
    markers = markers.drop(columns=[c for c in markers.columns if c.split("_")[0] in drop])

    # forces: chair load falls as ((t_so - t)/(t_so - t1))^power; feet carry the rest
    W = mass * G
    ta = np.arange(int(round(duration * analog))) / analog
    tau = np.clip((t_so - ta) / (t_so - 1.6), 0.0, None)
    chair_fy = 0.89 * W * np.minimum(tau, 1.0) ** power
    chair_fx = 0.03 * W * np.minimum(tau, 1.0)
    seat_x = -0.40 + 0.02 * np.sin(ta) if seat_x is None else seat_x + 0 * ta
    s = seat_h
    with np.errstate(invalid="ignore", divide="ignore"):
        plate_x = np.where(chair_fy > 20, seat_x - s * chair_fx / chair_fy, np.nan)
    feet_fy, feet_fx = W - chair_fy, -chair_fx
    feet_x = -0.06 + 0.01 * np.sin(ta)
    fcols = {"time_s": ta}
    for p, (fx, fy, cx) in enumerate(
        ((chair_fx, chair_fy, plate_x), (feet_fx, feet_fy, feet_x)), 1
    ):
        F = fx[:, None] * FWD + fy[:, None] * UP
        C = ORIGIN + cx[:, None] * FWD
        for i, a in enumerate("xyz"):
            fcols[f"fp{p}_F{a}_N"] = F[:, i]
        for a in "xyz":
            fcols[f"fp{p}_M{a}_Nm"] = np.zeros_like(ta)
        for i, a in enumerate("xyz"):
            fcols[f"fp{p}_COP{a}_m"] = C[:, i]
    forces = pd.DataFrame(fcols) if chair else pd.DataFrame({"time_s": ta})

    def corners(cx):
        return [
            (ORIGIN + (cx + dx) * FWD + dz * LAT).tolist()
            for dx, dz in ((0.2, 0.25), (0.2, -0.25), (-0.2, -0.25), (-0.2, 0.25))
        ]

    meta = {
        "subject": "fixture",
        "trial": "t1",
        "marker_rate_hz": rate,
        "analog_rate_hz": analog,
        "lab_frame": {
            "vertical_axis": UP.tolist(),
            "forward_axis": FWD.tolist(),
            "vertical_label": "+z",
            "forward_label": "-y",
        },
        "plates": [
            {"index": 1, "corners_m": corners(-0.4), "origin_m": [0, 0, 0], "type": 2},
            {"index": 2, "corners_m": corners(0.0), "origin_m": [0, 0, 0], "type": 2},
        ]
        if chair
        else [],
        "subject_data": {"body_mass_kg": mass, "height_m": 1.59},
    }
    truth = {"t": t, "phi": phi, "P": P, "t_so": t_so, "seat_x": seat_x, "ta": ta}
    return markers, forces, meta, truth


def _run(markers, forces, meta, **kw):
    opts = {"chair_plate": 1, "feet_plate": 2, **kw}
    return sagittal_trial(
        markers=markers, forces=forces, meta=meta, options=SagittalOptions(**opts)
    )
