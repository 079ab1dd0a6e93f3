"""A tiny results tree of one synthetic subject with known errors against its truth, for the
measurement, contact, invdyn, opensim-check and moco table kinds (tests/doctables; imported
by name: tests/ is on sys.path).

Subject ``ci``, one trial (``trial01``, 2 s at 100 Hz): the model's shank is
``SHANK_ERR_M`` longer than the truth, the HAT mass ``HAT_MASS_ERR`` heavier, each sagittal
link angle off the truth by a sine of amplitude ``PHI_AMP_RAD`` (RMS ``PHI_RMS_RAD``),
seat-off ``SEAT_OFF_ERR_S`` late, the top-down torques off by ``TAU_OFFSET_NM`` (constant,
so RMS = the offset) and the reported ones by twice that. The raw truth is written where
``sts synth`` writes it (raw/ci/ci/trial01.truth.parquet) and copied into truth/ as ``sts
truth`` does.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

SUBJECT, TRIAL = "ci", "trial01"
SHANK_ERR_M = 0.001
HAT_MASS_ERR = 0.05  # +5 %
PHI_AMP_RAD = 0.01
SEAT_OFF_S, SEAT_OFF_ERR_S = 1.0, 0.004
TAU_OFFSET_NM = 0.5
JOINTS = ("hip", "knee", "ankle", "toe")
TIME_S = np.linspace(0.0, 2.0, 201)
WOBBLE_RAD = PHI_AMP_RAD * np.sin(2 * math.pi * TIME_S)
PHI_RMS_RAD = float(np.sqrt(np.mean(WOBBLE_RAD**2)))
SEGMENTS = {"foot": (1.4, 0.17, 0.009), "shank": (4.5, 0.37, 0.056),
            "thigh": (9.6, 0.38, 0.142), "hat": (32.5, 0.77, 15.9)}  # fmt: skip


def _json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))


def _parquet(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(data).to_parquet(path)


def body(shank_err: float = 0.0, hat_mass_err: float = 0.0) -> dict:
    segs = []
    for name, (mass, length, inertia) in SEGMENTS.items():
        if name == "shank":
            length += shank_err
        if name == "hat":
            mass *= 1 + hat_mass_err
        segs.append({"name": name, "mass_kg": mass, "length_m": length, "inertia_kg_m2": inertia})
    geometry = {"L_m": 0.1388, "R_m": 0.0738}
    return {"segments": segs, "b_x_m": 0.3156, "b_y_m": 0.0403, "contact_geometry": geometry}


def _fit(rmse_pct: float, r2: float, **params: float) -> dict:
    return {"rmse_pct_bw": rmse_pct, "r2": r2, "rmse_N": rmse_pct * 4.7, **params}


def write_truth_tree(root: Path) -> tuple[Path, Path]:
    """(results, raw) under ``root``."""
    res, raw = root / "results", root / "raw"
    t = TIME_S
    true_phi = {f"phi{k}_rad": 0.3 * k * np.sin(t) for k in range(1, 5)}
    true_tau = {f"tau_{j}_Nm_per_side": 10.0 * (i + 1) * np.cos(t) for i, j in enumerate(JOINTS)}
    synth = raw / "ci" / SUBJECT
    _parquet(synth / f"{TRIAL}.truth.parquet", {"time_s": t, **true_phi, **true_tau})
    _json(res / "truth" / f"{SUBJECT}.json",
          {"model": body(), "trials": {TRIAL: {"seat_off_s": SEAT_OFF_S}}})  # fmt: skip
    _parquet(res / "truth" / SUBJECT / f"{TRIAL}.parquet",
             {"time_s": t, **{f"tau_{j}_true_Nm_per_side": true_tau[f"tau_{j}_Nm_per_side"]
                              for j in JOINTS[:3]}})  # fmt: skip
    _json(res / "model" / f"{SUBJECT}.json", body(SHANK_ERR_M, HAT_MASS_ERR))
    sag = {k: v + WOBBLE_RAD for k, v in true_phi.items()}
    _parquet(res / "sagittal" / SUBJECT / f"{TRIAL}.parquet", {"time_s": t, **sag})
    _json(res / "sagittal" / SUBJECT / f"{TRIAL}.events.json",
          {"seat_off_s": SEAT_OFF_S + SEAT_OFF_ERR_S})  # fmt: skip
    inv = {"time_s": t, "reported_route_code": np.full(t.size, 1.0)}
    for j in JOINTS:
        inv[f"tau_{j}_measured_Nm_per_side"] = true_tau[f"tau_{j}_Nm_per_side"] + TAU_OFFSET_NM
        inv[f"tau_{j}_reported_Nm_per_side"] = true_tau[f"tau_{j}_Nm_per_side"] + 2 * TAU_OFFSET_NM
    _parquet(res / "invdyn" / SUBJECT / f"{TRIAL}.parquet", inv)
    _json(res / "invdyn" / SUBJECT / f"{TRIAL}.json",
          {"residual_rms_pct_bw": 0.61,
           "bottom_up": {"difference_rms_Nm_per_side": {"knee": 0.71, "ankle": 1.02}}})  # fmt: skip
    reference = {"reference_thesis": {"vertical": {"rmse_pct_bw": 4.3},
                                      "horizontal": {"rmse_pct_bw": 5.9}}}  # fmt: skip
    cdir = res / "contact" / SUBJECT
    shift = {"seated_median_abs_m": 0.0073}
    _json(cdir / "gaussian.json", {"vertical": _fit(0.065, 0.99998),
          "horizontal": _fit(0.058, 0.99491), "cop_shift": shift, **reference})  # fmt: skip
    kv = _fit(1.1, 0.994, mu1_N=333.0, mu2_N=105.0, c_N_s_m=683.0)
    _json(cdir / "kelvin_voigt.json", {"vertical": kv, "horizontal": _fit(0.47, 0.665),
                                       **reference})  # fmt: skip
    per = {"toe": 0.0019, "ankle": 0.0012, "knee": 0.0010, "hip": 0.0015}
    tool = {"max_abs_diff_Nm": per, "rms_diff_Nm": {k: v / 20 for k, v in per.items()},
            "max_abs_diff_all_frames_Nm": {k: v * 200 for k, v in per.items()}}  # fmt: skip
    solver = {"max_abs_diff_Nm": {k: 3.7e-10 for k in per}}
    _json(res / "opensim" / SUBJECT / f"{TRIAL}_id_check.json",
          {"skipped": False, "chair_source": "measured", "inverse_dynamics_tool": tool,
           "inverse_dynamics_solver": solver})  # fmt: skip
    sim = res / "simulate" / SUBJECT / TRIAL
    e3 = {"toe": 7.96, "ankle": 7.56, "knee": 5.69, "hip": 3.88}
    _json(sim / "moco.json", {
        "success": True, "message": "Ipopt: Solve_Succeeded", "nit": 24, "t_start_s": 0.0,
        "t_end_s": 2.0, "solver": {"n_mesh_intervals": 50},
        "metrics": {"angle_err_max_rad": {"phi1": 1e-4, "phi4": 3.5e-4},
                    "head_pos_err_max_m": 4.1e-4, "e3_max_Nm_per_side": e3,
                    "e3_rms_Nm_per_side": {k: v / 9 for k, v in e3.items()}}})  # fmt: skip
    _json(
        sim / "one_inertia_analytic.json",
        {"metrics": {"angle_err_max_rad": {"phi2": 0.1075}, "head_pos_err_max_m": 1.1e-7}},
    )
    return res, raw
