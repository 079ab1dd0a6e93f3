"""A small fake ``results/`` tree with the files and columns of docs/contracts.md.

The report stage is built against the contract, not against the other stages'
code, so its tests use this tree: two subjects, ``ci`` with everything (chair
plate, contact fits, inverse dynamics, every simulation variant, the Bezier
baseline) and ``nochair`` without a chair plate (no contact, its simulations
marked as skipped through a skip file and a ``"skipped": true`` stage JSON).

The time series are smooth, made-up rises of the thesis subject (Table 3.1
lengths, initial configuration of thesis 5.1); the simulated runs are the
reference plus known, variant-specific offsets, so that the report's metrics
have a known truth (``KNOWN_ANGLE_ERR_MAX_RAD``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.methods import baseline_method, simulate_method

LENGTHS_M = (0.17, 0.3717, 0.3771, 0.7742)
SEAT_OFF_S = 1.2
DURATION_S = 3.0
JOINTS = ("hip", "knee", "ankle", "toe")

WHAT_IF_KNEE_STRENGTH = 0.6  # the what-if's knee limit, fraction of 160 N.m per side
# Known maximum link-angle error of each simulated variant [rad] (the offset bump's amplitude).
KNOWN_ANGLE_ERR_MAX_RAD = {
    "one_none_analytic": 0.20,
    "one_inertia_analytic": 0.01,
    "one_moore_penrose_analytic": 0.03,
    "one_general_analytic": 0.02,
    "two_none_analytic": 0.25,
    "two_inertia_analytic": 0.06,
    "two_moore_penrose_analytic": 0.07,
    "two_general_analytic": 0.05,
    "triple_none_analytic": 0.12,
    "one_inertia_qp": 0.01,
    "one_inertia_qpweak": 0.09,
    "one_inertia_qplimit": 0.015,
}


def _provenance(inputs: dict[str, str] | None = None) -> dict:
    return {
        "package": "sts-pipeline",
        "package_version": "0.1.0",
        "inputs": inputs or {"raw/ci/ci/trial02.c3d": "ab" * 32},
    }


def _write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = dict(data)
    payload.setdefault("provenance", _provenance())
    path.write_text(json.dumps(payload, indent=2))


def _smoothstep(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Minimum-jerk blend from 0 at t0 to 1 at t1."""
    s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def _bump(t: np.ndarray, centre: float, width: float) -> np.ndarray:
    return np.exp(-(((t - centre) / width) ** 2))


def joint_positions(phi: np.ndarray) -> np.ndarray:
    """Toe, ankle, knee, hip, head positions (n, 5, 2) by the contract's chain formula."""
    steps = np.stack(
        [np.asarray(LENGTHS_M)[None, :] * np.sin(phi), -np.asarray(LENGTHS_M) * np.cos(phi)],
        axis=-1,
    )
    pts = np.concatenate([np.zeros((phi.shape[0], 1, 2)), np.cumsum(steps, axis=1)], axis=1)
    return pts


def reference_angles(t: np.ndarray) -> np.ndarray:
    """Link angles phi1..phi4 (n, 4) [rad] of a smooth made-up rise."""
    deg = np.deg2rad
    a = 0.067
    phi1_0 = np.pi + np.arccos(a / LENGTHS_M[0])  # foot: ankle behind and above the toe
    rise = _smoothstep(t, 0.8, 2.4)
    phi1 = phi1_0 + deg(1.5) * _bump(t, 1.4, 0.3)
    phi2 = deg(170.4704) + (np.pi - deg(170.4704)) * rise + deg(6.0) * _bump(t, 1.3, 0.25)
    phi3 = deg(254.7995) + (np.pi - deg(254.7995)) * rise
    phi4 = deg(184.6103) + (np.pi - deg(184.6103)) * rise - deg(35.0) * _bump(t, 1.15, 0.35)
    return np.stack([phi1, phi2, phi3, phi4], axis=1)


def _angle_columns(t: np.ndarray, phi: np.ndarray) -> dict[str, np.ndarray]:
    cols: dict[str, np.ndarray] = {}
    dphi = np.gradient(phi, t, axis=0)
    ddphi = np.gradient(dphi, t, axis=0)
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = phi[:, i]
        cols[f"dphi{i + 1}_rad_s"] = dphi[:, i]
        cols[f"ddphi{i + 1}_rad_s2"] = ddphi[:, i]
    return cols


def _torques(t: np.ndarray) -> dict[str, np.ndarray]:
    """Per-side physical joint torques [N.m] shaped like thesis fig. 5.8."""
    rise = _smoothstep(t, 0.8, 2.4)
    return {
        "hip": 90.0 * _bump(t, 1.25, 0.3) - 6.0 * rise,
        "knee": -67.0 * _bump(t, 1.35, 0.3) + 12.0 * rise,  # CCW: extension negative
        "ankle": 37.0 * _bump(t, 1.4, 0.35) + 6.0 * rise,
        "toe": 8.0 * _bump(t, 1.4, 0.4),
    }


def _gamma_from_tau(tau: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Generalised forces (both sides) whose cumulative sums from the top are 2 tau."""
    hip, knee, ankle, toe = (2 * tau[j] for j in JOINTS)
    return {"Gamma4": hip, "Gamma3": knee - hip, "Gamma2": ankle - knee, "Gamma1": toe - ankle}


def _sagittal_table(t: np.ndarray, with_chair: bool) -> pd.DataFrame:
    phi = reference_angles(t)
    pts = joint_positions(phi)
    cols: dict[str, np.ndarray] = {"time_s": t}
    for k, name in enumerate(("toe", "ankle", "knee", "hip", "head")):
        cols[f"{name}_x_m"] = pts[:, k, 0]
        cols[f"{name}_y_m"] = pts[:, k, 1]
    rng = np.random.default_rng(3)
    cols["shank_length_m"] = (
        LENGTHS_M[1] + 0.003 * np.sin(2 * t) + 0.0005 * rng.standard_normal(t.size)
    )
    cols["thigh_length_m"] = (
        LENGTHS_M[2] - 0.004 * np.sin(1.5 * t) + 0.0005 * rng.standard_normal(t.size)
    )
    cols["ankle_height_m"] = pts[:, 1, 1]
    cols.update(_angle_columns(t, phi))
    weight = 48.0 * 9.81
    seated = 1.0 - _smoothstep(t, 0.6, SEAT_OFF_S)
    if with_chair:
        cols["chair_Fx_N"] = 0.03 * weight * seated * _bump(t, 0.9, 0.3)
        cols["chair_Fy_N"] = 0.89 * weight * seated
        cols["chair_COPx_m"] = -0.10 + 0.0 * t
        cols["chair_seat_COPx_m"] = -0.10 + 0.007 * seated
    cols["feet_Fx_N"] = 0.0 * t
    cols["feet_Fy_N"] = weight - (cols["chair_Fy_N"] if with_chair else 0.0)
    cols["feet_COPx_m"] = -0.05 + 0.0 * t
    cols["feet_Mz_Nm"] = 0.0 * t
    return pd.DataFrame(cols)


def _invdyn_table(t: np.ndarray, with_chair: bool) -> pd.DataFrame:
    tau = _torques(t)
    weight = 48.0 * 9.81
    seated = 1.0 - _smoothstep(t, 0.6, SEAT_OFF_S)
    cols: dict[str, np.ndarray] = {"time_s": t}
    cols["Fbx_model_N"] = 0.025 * weight * seated
    cols["Fby_model_N"] = 0.88 * weight * seated
    if with_chair:
        cols["Fbx_measured_N"] = 0.03 * weight * seated
        cols["Fby_measured_N"] = 0.89 * weight * seated
    e1 = {
        "hip": 0.0 * t,
        "knee": 8.0 * seated * _bump(t, 1.0, 0.3),
        "ankle": 2.0 * seated,
        "toe": 1.0 * seated,
    }
    sources = ("measured", "model") if with_chair else ("model",)
    for src in sources:
        sign = 1.0 if src == "measured" else 0.0
        tau_src = {j: tau[j] + sign * e1[j] for j in JOINTS}
        for name, g in _gamma_from_tau(tau_src).items():
            cols[f"{name}_{src}_Nm"] = g
        for j in JOINTS:
            cols[f"tau_{j}_{src}_Nm_per_side"] = tau_src[j]
    if with_chair:
        for j in JOINTS:
            cols[f"e1_{j}_Nm_per_side"] = e1[j]
    cols["tau_toe_post_Nm_per_side"] = tau["toe"] + 0.5
    return pd.DataFrame(cols)


def _sim_tables(key: str, t_ref: np.ndarray, invdyn: pd.DataFrame) -> tuple[pd.DataFrame, dict]:
    """A simulated run: reference + a known bump of amplitude KNOWN_ANGLE_ERR_MAX_RAD[key]."""
    t = np.arange(0.0, t_ref[-1] + 1e-9, 0.005)
    amp = KNOWN_ANGLE_ERR_MAX_RAD[key]
    phi_ref = reference_angles(t)
    shape = np.array([0.2, 1.0, -0.6, 0.3])  # link 2 carries the maximum error
    offset = amp * _bump(t, 1.5, 0.4)[:, None] * shape[None, :]
    if key.startswith("triple"):
        offset[:, 0] = 0.0
        phi_ref[:, 0] = phi_ref[0, 0]
    phi = phi_ref + offset
    cols: dict[str, np.ndarray] = {"time_s": t}
    cols.update(_angle_columns(t, phi))
    pts, pts_des = joint_positions(phi), joint_positions(phi_ref)
    cols["head_x_m"], cols["head_y_m"], cols["head_phi_rad"] = pts[:, 4, 0], pts[:, 4, 1], phi[:, 3]
    cols["head_x_m_des"] = pts_des[:, 4, 0]
    cols["head_y_m_des"] = pts_des[:, 4, 1]
    cols["head_phi_rad_des"] = phi_ref[:, 3]
    tau = _torques(t)
    weak = key.endswith("qpweak")
    tau_sim = {j: tau[j] + 20 * amp * _bump(t, 1.5, 0.4) for j in JOINTS}
    if weak:
        tau_sim["knee"] = np.maximum(tau_sim["knee"], -0.6 * 160.0 * 0.4)
    for name, g in _gamma_from_tau(tau_sim).items():
        cols[f"{name}_Nm"] = g
    if key.startswith("triple"):
        tau_sim["toe"] = np.full_like(t, np.nan)  # as simulate writes it: no toe joint
    for j in JOINTS:
        cols[f"tau_{j}_Nm_per_side"] = tau_sim[j]
    # the floor reaction the run implies (sts simulate's feet_* columns)
    on_feet = _smoothstep(t, 0.6, SEAT_OFF_S)
    cols["feet_Fx_N"] = 0.0 * t
    cols["feet_Fy_N"] = 48.0 * 9.81 * (0.11 + 0.89 * on_feet)
    cols["feet_COPx_m"] = -0.12 + 0.04 * on_feet + (amp if amp > 0.15 else 0.0) * _bump(t, 1.5, 0.4)
    cols["feet_Mz_Nm"] = cols["feet_COPx_m"] * cols["feet_Fy_N"]
    table = pd.DataFrame(cols)

    ref = pd.DataFrame({"time_s": t_ref})
    err = phi - phi_ref
    e2 = {
        j: tau_sim[j] - np.interp(t, invdyn["time_s"], invdyn[f"tau_{j}_model_Nm_per_side"])
        for j in JOINTS
    }
    e3 = {
        j: tau_sim[j] - np.interp(t, invdyn["time_s"], invdyn[f"tau_{j}_measured_Nm_per_side"])
        for j in JOINTS
    }
    head_err = np.hypot(pts[:, 4, 0] - pts_des[:, 4, 0], pts[:, 4, 1] - pts_des[:, 4, 1])
    approach, posture, controller = key.split("_", 1)[0], *key.split("_", 1)[1].rsplit("_", 1)
    method = simulate_method(
        approach,
        posture,
        controller,
        knee_strength=WHAT_IF_KNEE_STRENGTH if weak else None,
        knee_min_rad=0.0 if controller == "qplimit" else None,
    )
    settings: dict = {"k": [50, 50, 50], "xi": [20, 20, 20]}
    if weak:  # the what-if's own bounds (hip, knee, ankle), ankle unbounded
        settings["qp"] = {"torque_limits_Nm_per_side": [126.0, WHAT_IF_KNEE_STRENGTH * 160.0, None]}
    summary = {
        "method": method.to_json_dict(),
        "success": True,
        "status": 0,
        "message": "integration finished",
        "approach": approach,
        "posture": posture,
        "controller": controller,
        "metrics": {
            "angle_err_max_rad": {
                f"phi{i + 1}": float(np.max(np.abs(err[:, i]))) for i in range(4)
            },
            "angle_err_rms_rad": {
                f"phi{i + 1}": float(np.sqrt(np.mean(err[:, i] ** 2))) for i in range(4)
            },
            "head_pos_err_max_m": float(np.max(head_err)),
            "head_pos_err_rms_m": float(np.sqrt(np.mean(head_err**2))),
            "head_x_dev_max_m": float(np.max(np.abs(pts[:, 4, 0] - pts_des[:, 4, 0]))),
            "head_phi_err_max_rad": float(np.max(np.abs(err[:, 3]))),
            "e2_max_Nm_per_side": {j: float(np.max(np.abs(e2[j]))) for j in JOINTS},
            "e2_rms_Nm_per_side": {j: float(np.sqrt(np.mean(e2[j] ** 2))) for j in JOINTS},
            "e3_max_Nm_per_side": {j: float(np.max(np.abs(e3[j]))) for j in JOINTS},
            "e3_rms_Nm_per_side": {j: float(np.sqrt(np.mean(e3[j] ** 2))) for j in JOINTS},
            "peak_tau_Nm_per_side": {j: float(np.max(np.abs(tau_sim[j]))) for j in JOINTS},
            "standing_tau_Nm_per_side": {j: float(tau_sim[j][-1]) for j in JOINTS},
            "feet_support_m": [-0.2, 0.05],
            "feet_cop_outside_fraction": 0.3 if amp > 0.15 else 0.0,
        },
        # the verdict sts simulate writes (sts_pipeline.verdict): runs without posture control
        # drift off the foot in this tree
        "verdict": "implausible" if amp > 0.15 else "plausible",
        "verdict_reasons": (
            ["centre of pressure off the foot on 30 % of the loaded samples (limit 20 %)"]
            if amp > 0.15
            else []
        ),
        "wall_time_s": 0.01 + 0.1 * controller.startswith("qp"),
        "nfev": 1234,
        "settings": settings,
    }
    del ref
    return table, summary


def _model_json(subject: str) -> dict:
    from_table = [
        ("foot", 2 * 0.0145 * 48, LENGTHS_M[0], 0.085, 0.08),
        ("shank", 2 * 0.0465 * 48, LENGTHS_M[1], 0.16, 0.11),
        ("thigh", 2 * 0.100 * 48, LENGTHS_M[2], 0.16, 0.12),
        ("hat", 0.678 * 48, LENGTHS_M[3], 0.48, 0.6991),
    ]
    return {
        "subject": subject,
        "height_m": 1.59,
        "mass_kg": 48.0,
        "g_m_s2": 9.81,
        "segments": [
            {
                "name": n,
                "mass_kg": m,
                "length_m": ln,
                "com_m": s,
                "radius_of_gyration_m": r,
                "inertia_kg_m2": m * r**2,
            }
            for n, m, ln, s, r in from_table
        ],
        "b_x_m": 0.3156,
        "b_y_m": 0.0403,
        "contact_geometry": {"seat_height_m": 0.45, "L_m": 0.1388, "R_m": 0.2, "x_ref_m": 0.1},
        "ankle_height_m": 0.067,
        "lengths_std_m": {"shank": 0.002, "thigh": 0.003, "ankle_height": 0.001},
        "trials_used": ["trial01", "trial02"],
    }


def _gauss_params(peak: float, centre: float) -> dict:
    return {
        "a_N": [peak, 0.1 * peak, 0, 0, 0],
        "b": [centre, 0.9, 0.5, 0.5, 0.5],
        "c": [0.25, 0.05, 1, 1, 1],
    }


def write_results_tree(root: str | Path) -> list[Path]:
    """Write the fake tree under ``root/results`` and the workflow's skip file
    ``root/skipped.json``; return the simulate and baseline JSONs written."""
    root = Path(root)
    res = root / "results"
    t = np.round(np.arange(0.0, DURATION_S + 1e-9, 0.01), 10)
    for subject, with_chair, trials in (
        ("ci", True, ("trial01", "trial02")),
        ("nochair", False, ("walk01",)),
    ):
        for k, trial in enumerate(trials):
            table = _sagittal_table(t + 0.0, with_chair)
            if k == 0 and len(trials) > 1:  # a second trial: slightly shifted lengths
                table["shank_length_m"] += 0.001
            path = res / "sagittal" / subject / f"{trial}.parquet"
            path.parent.mkdir(parents=True, exist_ok=True)
            table.to_parquet(path, index=False)
            _write_json(
                res / "sagittal" / subject / f"{trial}.events.json",
                {
                    "rises": [
                        {
                            "start_s": 0.8,
                            "seat_off_s": SEAT_OFF_S,
                            "standing_s": 2.4,
                            "complete": True,
                        }
                    ],
                    "selected_rise": 0,
                    "seat_off_s": SEAT_OFF_S,
                    "seat_off_method": "chair_force" if with_chair else "kinematic",
                    "seat_off_threshold": {"description": "2 % BW", "value": 9.4},
                    "body_mass_kg": 48.0,
                    "height_m": 1.59,
                    "foot_length_m": 0.17,
                    "head_offset_m": 0.1536,
                    "chair_height_m": 0.45,
                    "chair_plate": 1 if with_chair else None,
                    "feet_plate": 2,
                    "warnings": [] if with_chair else ["no chair plate: seat-off from kinematics"],
                },
            )
            _write_json(
                res / "ingest" / subject / trial / "meta.json",
                {
                    "subject": subject,
                    "trial": trial,
                    "source_file": f"raw/{subject}/{trial}.c3d",
                    "format": "c3d",
                    "marker_rate_hz": 100.0,
                    "analog_rate_hz": 1000.0,
                    "n_frames": int(t.size),
                    "duration_s": float(t[-1]),
                    "plates": [{"index": 1}, {"index": 2}] if with_chair else [{"index": 1}],
                },
            )
            inv = _invdyn_table(t, with_chair)
            path = res / "invdyn" / subject / f"{trial}.parquet"
            path.parent.mkdir(parents=True, exist_ok=True)
            inv.to_parquet(path, index=False)
            _write_json(
                path.with_suffix(".json"),
                {
                    "residual_rms_N": 3.2,
                    "residual_rms_pct_bw": 0.68,
                    "e1_rms_Nm_per_side": {"hip": 0.0, "knee": 3.1, "ankle": 1.2, "toe": 0.6}
                    if with_chair
                    else None,
                    "force_sources": ["measured", "model"] if with_chair else ["model"],
                },
            )
        _write_json(res / "model" / f"{subject}.json", _model_json(subject))

    # contact (ci only)
    cdir = res / "contact" / "ci"
    ts = np.round(np.arange(-1.0, 0.3 + 1e-9, 0.01), 10)
    seated = 1.0 - _smoothstep(ts, -0.6, 0.0)
    weight = 48.0 * 9.81
    lam = 0.52 + 0.48 * _smoothstep(ts, -0.6, 0.0)
    eta = 0.5 + 0.5 * _smoothstep(ts, -0.6, 0.0)
    mean = pd.DataFrame(
        {
            "time_from_seat_off_s": ts,
            "Fbx_mean_N": 0.03 * weight * seated,
            "Fbx_std_N": 0.005 * weight * seated,
            "Fby_mean_N": 0.89 * weight * seated,
            "Fby_std_N": 0.03 * weight * seated,
            "lambda_mean": lam,
            "eta_mean": eta,
            "dlambda_mean_1_s": np.gradient(lam, ts),
            "deta_mean_1_s": np.gradient(eta, ts),
        }
    )
    cdir.mkdir(parents=True, exist_ok=True)
    mean.to_parquet(cdir / "mean_forces.parquet", index=False)
    _write_json(
        cdir / "gaussian.json",
        {
            "vertical": {
                "variable": "lambda",
                **_gauss_params(0.89 * weight, 0.52),
                "rmse_N": 6.1,
                "rmse_pct_bw": 1.3,
                "r2": 0.995,
                "fitted_range": [0.52, 1.0],
            },
            "horizontal": {
                "variable": "eta",
                **_gauss_params(0.03 * weight, 0.6),
                "rmse_N": 2.0,
                "rmse_pct_bw": 0.42,
                "r2": 0.95,
                "fitted_range": [0.5, 1.0],
            },
            "reference_thesis": {
                "vertical": {"rmse_N": 30.2, "rmse_pct_bw": 6.4},
                "horizontal": {"rmse_N": 9.0, "rmse_pct_bw": 1.9},
            },
        },
    )
    _write_json(
        cdir / "kelvin_voigt.json",
        {
            "vertical": {
                "mu1_N": 120.0,
                "mu2_N": -30.0,
                "c_N_s_m": 200.0,
                "rmse_N": 25.0,
                "rmse_pct_bw": 5.3,
                "r2": 0.9,
            },
            "horizontal": {
                "mu1_N": 10.0,
                "mu2_N": -1.0,
                "c_N_s_m": 20.0,
                "rmse_N": 4.0,
                "rmse_pct_bw": 0.85,
                "r2": 0.7,
            },
        },
    )

    # simulate (ci/trial02: every variant)
    inv = pd.read_parquet(res / "invdyn" / "ci" / "trial02.parquet")
    for key in KNOWN_ANGLE_ERR_MAX_RAD:
        table, summary = _sim_tables(key, t, inv)
        path = res / "simulate" / "ci" / "trial02" / f"{key}.parquet"
        path.parent.mkdir(parents=True, exist_ok=True)
        table.to_parquet(path, index=False)
        _write_json(path.with_suffix(".json"), summary)
    # nochair: one simulation marked skipped by the stage itself
    _write_json(
        res / "simulate" / "nochair" / "walk01" / "one_inertia_analytic.json",
        {
            "method": simulate_method("one", "inertia", "analytic").to_json_dict(),
            "skipped": True,
            "reason": "no rise in the recording",
        },
    )

    # baseline (ci/trial02)
    tb = np.arange(0.0, DURATION_S + 1e-9, 0.01)
    phi_ref = reference_angles(tb)
    phi_b = phi_ref.copy()
    phi_b[:, 0] = phi_ref[0, 0]
    phi_b[:, 1:] += np.deg2rad(10.0) * _bump(tb, 1.3, 0.5)[:, None]
    pts_b, pts_r = joint_positions(phi_b), joint_positions(phi_ref)
    cols = {"time_s": tb, **_angle_columns(tb, phi_b)}
    # control curves as the baseline stage writes them: optimised, initial, measured
    for suffix, p, phi in (("", pts_b, phi_b), ("_initial", pts_b, phi_b + 0.05),
                           ("_measured", pts_r, phi_ref)):  # fmt: skip
        cols[f"hip_x_rel_ankle{suffix}_m"] = p[:, 3, 0] - p[:, 1, 0]
        cols[f"hip_y_rel_ankle{suffix}_m"] = p[:, 3, 1] - p[:, 1, 1]
        cols[f"hat_phi{suffix}_rad"] = phi[:, 3]
    tau = _torques(tb)
    for j in JOINTS:
        cols[f"tau_{j}_Nm_per_side"] = 0.7 * tau[j]
    for name, g in _gamma_from_tau({j: 0.7 * tau[j] for j in JOINTS}).items():
        cols[f"{name}_Nm"] = g
    bdir = res / "baseline" / "ci"
    bdir.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(cols).to_parquet(bdir / "trial02.parquet", index=False)
    err = phi_b - phi_ref
    head = np.hypot(*(pts_b[:, 4] - pts_r[:, 4]).T)
    _write_json(
        bdir / "trial02.json",
        {
            "method": baseline_method().to_json_dict(),
            "success": True,
            "status": 0,
            "message": "converged",
            "angle_err_max_rad": [float(v) for v in np.max(np.abs(err), axis=0)],
            "angle_err_rms_rad": [float(v) for v in np.sqrt(np.mean(err**2, axis=0))],
            "head_pos_err_max_m": float(head.max()),
            "head_pos_err_rms_m": float(np.sqrt(np.mean(head**2))),
            "head_phi_err_max_rad": float(np.max(np.abs(err[:, 3]))),
            "e2_max_Nm_per_side": {j: float(0.3 * np.max(np.abs(tau[j]))) for j in JOINTS},
            "e3_max_Nm_per_side": {j: float(0.35 * np.max(np.abs(tau[j]))) for j in JOINTS},
            "peak_tau_Nm_per_side": {j: float(0.7 * np.max(np.abs(tau[j]))) for j in JOINTS},
            "cost_history": [8.5e5, 8.1e5, 8.0e5],
            "initial_cost": 8.5e5,
            "iterations": [{"iteration": 1, "nit": 30}, {"iteration": 2, "nit": 12}],
            "nit": 2,
            "nfev": 900,
            "final_cost": 8.0e5,
            "wall_time_s": 4.2,
        },
    )

    (root / "skipped.json").write_text(
        json.dumps(
            [
                {"stage": "contact", "subject": "nochair", "reason": "no chair plate"},
                {
                    "stage": "baseline",
                    "subject": "nochair",
                    "trial": "walk01",
                    "reason": "no chair plate",
                },
            ]
        )
    )
    return sorted([*res.glob("simulate/*/*/*.json"), *res.glob("baseline/*/*.json")])
