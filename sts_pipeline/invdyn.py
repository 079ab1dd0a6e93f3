"""Stage `invdyn`: inverse dynamics of one trial with measured and modelled chair force.

Reads the sagittal table of one trial (results/sagittal/S/T.parquet: link
angles phi1..4 and their quintic-spline rates and accelerations, chair and
foot-plate reactions when the plates exist; T.events.json beside it for the
seat-off time), the subject model (results/model/S.json) and optionally the
subject's Gaussian contact law (results/contact/S/gaussian.json). It writes

* results/invdyn/S/T.parquet: per frame the chair forces (Fbx/Fby _measured_N
  and _model_N), for each source src in (measured, model) the generalised
  forces Gamma{i}_{src}_Nm (thesis eq. 2.14, both sides, conjugate to the
  absolute angle phi_i) and the physical joint torques
  tau_{hip,knee,ankle,toe}_{src}_Nm_per_side, the post-processed toe torque
  tau_toe_post_Nm_per_side of thesis eq. 5.4 (with a foot plate), the
  difference e1_{joint}_Nm_per_side = measured - model (thesis fig. 5.10) and
  the whole-body residual wholebody_residual_{x,y}_N;
* T.json beside it: which force sources were available, RMS and max of e1 per
  joint, and the whole-body consistency check measured ground reaction (feet
  + chair) against M (a_com - g) from the kinematics, as RMS in N and % of
  body weight.

Before the dynamics the link angles are low-passed (--lowpass-hz, default 3.5 Hz,
4th-order zero-lag Butterworth) and their rates re-derived by quintic spline;
the plate forces get the same filter. The sagittal table's own rates come from
an unsmoothed interpolating spline (thesis 3.2.2), whose accelerations on noisy
markers are dominated by noise; --lowpass-hz 0 uses them unchanged.

Without a chair plate (e.g. the vaila recording) no measured chair force is
invented: the measured-force columns are NaN. The modelled force is the
Gaussian law where --contact is given, otherwise zero after seat-off (NaN
before, where the chair carries an unknown load) and the JSON says so; the
whole-body residual is then computed after seat-off only.

Torque signs: tau_j is the torque the joint exerts on the link above it,
counter-clockwise positive (x forward, y up): see docs/model.md; per side =
half the both-sides torque (legs doubled, thesis 3.2.1).
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError, check_options
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json, read_parquet
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ, smooth_trial

log = logging.getLogger(__name__)

JOINTS = ("hip", "knee", "ankle", "toe")
SOURCES = ("measured", "model")
ANGLES = [f"phi{i}_rad" for i in range(1, 5)]
RATES = [f"dphi{i}_rad_s" for i in range(1, 5)]
ACCELS = [f"ddphi{i}_rad_s2" for i in range(1, 5)]


# ---------------------------------------------------------------------------
# pure core
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class FeetReaction:
    """Foot-plate reaction on the body in K0.

    Attributes
    ----------
    Fx_N, Fy_N : force, shape (n,), [N]
    Mz_origin_Nm : its moment about the K0 origin (the toe joint), counter-clockwise
        positive, shape (n,), [N m]; with the COP on the floor (y = 0) this is
        ``COPx * Fy``
    """

    Fx_N: np.ndarray
    Fy_N: np.ndarray
    Mz_origin_Nm: np.ndarray


@dataclass(frozen=True)
class InvdynResult:
    """Inverse dynamics of one trial (docs/contracts.md, "invdyn").

    Arrays have n rows (frames). Missing sources are NaN arrays, never zeros.

    Attributes
    ----------
    time_s : (n,) [s]
    F_measured_N, F_model_N : chair force (F_bx, F_by) on the body, (n, 2) [N]
    Gamma_Nm : {"measured", "model"} -> (n, 4) generalised forces, both sides [N m]
    tau_Nm_per_side : {"measured", "model"} -> (n, 4) hip, knee, ankle, toe [N m]
    tau_toe_post_Nm_per_side : eq. 5.4 toe torque, (n,) [N m] (NaN without foot plate)
    e1_Nm_per_side : measured - model, (n, 4) [N m]
    residual_N : whole-body residual (feet + chair) - M (a_com - g_vec), (n, 2) [N]
    residual_mask : frames where the residual is meaningful, (n,) bool
    body_weight_N : M g of the model [N]
    """

    time_s: np.ndarray
    F_measured_N: np.ndarray
    F_model_N: np.ndarray
    Gamma_Nm: dict[str, np.ndarray]
    tau_Nm_per_side: dict[str, np.ndarray]
    tau_toe_post_Nm_per_side: np.ndarray
    e1_Nm_per_side: np.ndarray
    residual_N: np.ndarray
    residual_mask: np.ndarray
    body_weight_N: float

    def columns(self) -> dict[str, np.ndarray]:
        """Columns of ``invdyn/{subject}/{trial}.parquet`` in contract order."""
        cols: dict[str, np.ndarray] = {
            "time_s": self.time_s,
            "Fbx_measured_N": self.F_measured_N[:, 0],
            "Fby_measured_N": self.F_measured_N[:, 1],
            "Fbx_model_N": self.F_model_N[:, 0],
            "Fby_model_N": self.F_model_N[:, 1],
        }
        for src in SOURCES:
            for i in range(4):
                cols[f"Gamma{i + 1}_{src}_Nm"] = self.Gamma_Nm[src][:, i]
            for j, joint in enumerate(JOINTS):
                cols[f"tau_{joint}_{src}_Nm_per_side"] = self.tau_Nm_per_side[src][:, j]
        cols["tau_toe_post_Nm_per_side"] = self.tau_toe_post_Nm_per_side
        for j, joint in enumerate(JOINTS):
            cols[f"e1_{joint}_Nm_per_side"] = self.e1_Nm_per_side[:, j]
        cols["wholebody_residual_x_N"] = np.where(self.residual_mask, self.residual_N[:, 0], np.nan)
        cols["wholebody_residual_y_N"] = np.where(self.residual_mask, self.residual_N[:, 1], np.nan)
        return cols

    def residual_summary(self) -> dict[str, float | int | None]:
        """RMS of the whole-body residual over ``residual_mask`` (None if no frame)."""
        r = self.residual_N[self.residual_mask]
        r = r[np.all(np.isfinite(r), axis=1)]
        if r.size == 0:
            return {
                "residual_rms_N": None,
                "residual_rms_pct_bw": None,
                "residual_rms_x_N": None,
                "residual_rms_y_N": None,
                "residual_mean_y_N": None,
                "residual_n_samples": 0,
            }
        rms = float(np.sqrt(np.mean(np.sum(r**2, axis=1))))
        return {
            "residual_rms_N": rms,
            "residual_rms_pct_bw": 100.0 * rms / self.body_weight_N,
            "residual_rms_x_N": float(np.sqrt(np.mean(r[:, 0] ** 2))),
            "residual_rms_y_N": float(np.sqrt(np.mean(r[:, 1] ** 2))),
            "residual_mean_y_N": float(np.mean(r[:, 1])),
            "residual_n_samples": int(r.shape[0]),
        }

    def e1_summary(self) -> dict[str, dict[str, float | None]]:
        """RMS and max |e1| per joint over frames where both sources exist [N m per side]."""
        rms, peak = {}, {}
        for j, joint in enumerate(JOINTS):
            e = self.e1_Nm_per_side[:, j]
            e = e[np.isfinite(e)]
            rms[joint] = float(np.sqrt(np.mean(e**2))) if e.size else None
            peak[joint] = float(np.max(np.abs(e))) if e.size else None
        return {"e1_rms_Nm_per_side": rms, "e1_max_abs_Nm_per_side": peak}


def trial_inverse_dynamics(
    model,
    *,
    time_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    F_measured_N: np.ndarray | None,
    F_model_N: np.ndarray,
    feet: FeetReaction | None,
    residual_mask: np.ndarray,
) -> InvdynResult:
    """Gamma and joint torques with both chair-force sources, eq. 5.4, whole-body check.

    Parameters
    ----------
    model : FourLinkModel (sts_pipeline.model)
    time_s : (n,) [s]
    q, dq, ddq : link angles, rates, accelerations, (n, 4) [rad, rad/s, rad/s^2]
    F_measured_N : measured chair reaction (F_bx, F_by) on the body, (n, 2) [N], or None
        (no chair plate)
    F_model_N : modelled chair force, (n, 2) [N] (NaN where unknown)
    feet : foot-plate reaction, or None (no foot plate)
    residual_mask : frames on which the whole-body check is meaningful, (n,) bool
        (the caller excludes frames with an unmeasured chair load)

    Notes
    -----
    Gamma = A q'' + b - g - J_b^T F_b (eq. 2.14, 3.2); tau = cumulative sums from the
    top, halved per side. Eq. 5.4: ``Gamma_toe = Gamma_virtual + r F_my`` with r the
    distance of the measured COP behind the toe joint, i.e. ``tau_toe_post =
    tau_toe - M_z,feet`` (M_z,feet the foot-plate moment about the toe joint,
    ``COPx * F_my`` for a floor-level COP); computed with the measured chair force
    where it exists, else with the modelled one. Whole-body check (Newton on the
    whole body): ``F_feet + F_chair = M (a_com - g_vec)``, ``g_vec = (0, -g)``.
    """
    n = time_s.size
    nan2 = np.full((n, 2), np.nan)
    F_meas = nan2 if F_measured_N is None else np.asarray(F_measured_N, dtype=float)
    F_mod = np.asarray(F_model_N, dtype=float)
    Gamma, tau = {}, {}
    for src, F in (("measured", F_meas), ("model", F_mod)):
        Gamma[src] = model.inverse_dynamics(q, dq, ddq, F_bx=F[:, 0], F_by=F[:, 1])
        tau[src] = model.joint_torques_per_side(Gamma[src])
    e1 = tau["measured"] - tau["model"]

    M = model.total_mass_kg
    W = M * model.g_m_s2
    if feet is not None:
        tau_virtual = tau["measured"][:, 3] if F_measured_N is not None else tau["model"][:, 3]
        toe_post = tau_virtual - 0.5 * feet.Mz_origin_Nm
        a_com = model.com_acceleration(q, dq, ddq)
        g_vec = np.array([0.0, -model.g_m_s2])
        F_ext = np.stack([feet.Fx_N, feet.Fy_N], axis=1)
        if F_measured_N is not None:
            F_ext = F_ext + F_meas
        residual = F_ext - M * (a_com - g_vec)
        mask = np.asarray(residual_mask, dtype=bool)
    else:
        toe_post = np.full(n, np.nan)
        residual = nan2
        mask = np.zeros(n, dtype=bool)
    return InvdynResult(
        time_s=time_s,
        F_measured_N=F_meas,
        F_model_N=F_mod,
        Gamma_Nm=Gamma,
        tau_Nm_per_side=tau,
        tau_toe_post_Nm_per_side=toe_post,
        e1_Nm_per_side=e1,
        residual_N=residual,
        residual_mask=mask,
        body_weight_N=W,
    )


# ---------------------------------------------------------------------------
# edge
# ---------------------------------------------------------------------------


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sagittal",
        required=True,
        type=Path,
        help="sagittal table of the trial (T.events.json must sit beside it)",
    )
    parser.add_argument("--model", required=True, type=Path, help="subject model JSON")
    parser.add_argument(
        "--contact",
        type=Path,
        default=None,
        help="Gaussian contact law (results/contact/S/gaussian.json); without it the "
        "modelled chair force is zero after seat-off and unknown (NaN) before",
    )
    parser.add_argument("--out", required=True, type=Path, help="output parquet")
    parser.add_argument(
        "--json-out", type=Path, default=None, help="summary JSON (default: beside --out)"
    )
    parser.add_argument(
        "--lowpass-hz",
        type=float,
        default=KINEMATICS_LOWPASS_HZ,
        help="zero-lag Butterworth cut-off applied to the link angles (rates re-derived by "
        "quintic spline) and to the plate forces before inverse dynamics [Hz]; 0 uses the "
        "sagittal table's unsmoothed spline rates as they are (default 3.5)",
    )


def _events_path(sagittal: Path) -> Path:
    return sagittal.with_name(sagittal.stem + ".events.json")


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.model import FourLinkModel
    from sts_pipeline.model.contact_laws import GaussianContact

    t0 = time.perf_counter()
    check_options(args, non_negative=("lowpass_hz",))
    table = read_parquet(args.sagittal, columns=["time_s", *ANGLES, *RATES, *ACCELS])
    ev_path = _events_path(args.sagittal)
    events = read_json(ev_path)
    model_json = read_json(args.model)
    model = FourLinkModel.from_json(args.model)
    contact = GaussianContact.from_json(args.contact) if args.contact else None

    t = table["time_s"].to_numpy(float)
    q = table[ANGLES].to_numpy(float)
    dq = table[RATES].to_numpy(float)
    ddq = table[ACCELS].to_numpy(float)
    if t.size < 2 or not np.isfinite(q).any():
        raise InputError(args.sagittal, "no finite link angles")
    seat_off = events.get("seat_off_s")
    if seat_off is not None and not isinstance(seat_off, int | float):
        raise InputError(ev_path, f"seat_off_s {seat_off!r} is not a number")
    seat_off = float(seat_off) if seat_off is not None else None
    notes: list[str] = []

    force_cols = [
        c
        for c in ("chair_Fx_N", "chair_Fy_N", "feet_Fx_N", "feet_Fy_N", "feet_COPx_m", "feet_Mz_Nm")
        if c in table.columns
    ]
    signals = {c: table[c].to_numpy(float) for c in force_cols}
    if args.lowpass_hz and args.lowpass_hz > 0:
        if not np.isfinite(q).all():
            raise InputError(args.sagittal, "link angles contain NaN: cannot low-pass them")
        # COP is not filtered (it is a ratio); the moment about the origin is
        signals.pop("feet_COPx_m", None)
        try:
            q, dq, ddq, signals = smooth_trial(t, q, signals, cutoff_hz=args.lowpass_hz)
        except ValueError as exc:
            raise InputError(args.sagittal, str(exc)) from None
        if "feet_COPx_m" in table.columns:
            signals["feet_COPx_m"] = table["feet_COPx_m"].to_numpy(float)
        smoothing = f"{args.lowpass_hz:g} Hz zero-lag Butterworth on phi and plate forces"
    else:
        smoothing = "none (sagittal table's quintic-spline rates)"

    has_chair = {"chair_Fx_N", "chair_Fy_N"} <= set(table.columns)
    F_meas = np.stack([signals["chair_Fx_N"], signals["chair_Fy_N"]], axis=1) if has_chair else None
    if not has_chair:
        notes.append("no chair plate: measured chair force unavailable (NaN), not invented")

    if contact is not None:
        geom = contact.geometry or model.contact_geometry
        if geom is None:
            raise InputError(args.contact, "no contact_geometry in the contact or model file")
        # the law itself gives no shear without seat contact (F_bx = 0 where lambda >= 1)
        fx, fy = contact.forces(model.with_contact_geometry(geom), q, dq)
        F_model = np.stack([fx, fy], axis=1)
        model_source = "gaussian"
    else:
        if seat_off is None:
            raise InputError(ev_path, "no seat_off_s: cannot place the zero chair force")
        F_model = np.where((t >= seat_off)[:, None], 0.0, np.nan) * np.ones((1, 2))
        model_source = "zero_after_seat_off"
        notes.append("no contact law given: modelled chair force = 0 after seat-off, NaN before")

    has_feet = {"feet_Fx_N", "feet_Fy_N"} <= set(table.columns)
    feet = None
    if has_feet:
        fx_f, fy_f = signals["feet_Fx_N"], signals["feet_Fy_N"]
        if "feet_Mz_Nm" in signals:
            mz = signals["feet_Mz_Nm"]
        elif "feet_COPx_m" in signals:
            mz = signals["feet_COPx_m"] * fy_f
        else:
            mz = np.full(t.size, np.nan)
            notes.append("foot plate without COP/moment: eq. 5.4 toe torque unavailable")
        feet = FeetReaction(Fx_N=fx_f, Fy_N=fy_f, Mz_origin_Nm=mz)
    else:
        notes.append("no foot plate: no eq. 5.4 toe torque and no whole-body check")

    if has_chair:
        mask = np.ones(t.size, dtype=bool)
        window = "whole trial (feet + measured chair force)"
    elif seat_off is not None:
        mask = t >= seat_off
        window = "after seat-off only (no chair plate; chair force taken as 0)"
    else:
        mask = np.zeros(t.size, dtype=bool)
        window = "none (no chair plate and no seat-off)"

    res = trial_inverse_dynamics(
        model,
        time_s=t,
        q=q,
        dq=dq,
        ddq=ddq,
        F_measured_N=F_meas,
        F_model_N=F_model,
        feet=feet,
        residual_mask=mask,
    )
    trial = args.sagittal.stem
    subject = model_json.get("subject") or args.sagittal.parent.name
    summary = {
        "subject": subject,
        "trial": trial,
        "seat_off_s": seat_off,
        "smoothing": smoothing,
        "forces_available": {
            "chair_measured": has_chair,
            "chair_model": model_source,
            "feet": has_feet,
        },
        "tau_toe_post_source": (
            None if not has_feet else ("measured" if has_chair else f"model ({model_source})")
        ),
        "residual_window": window if has_feet else None,
        **res.residual_summary(),
        "body_weight_N": res.body_weight_N,
        **res.e1_summary(),
        "peak_abs_tau_Nm_per_side": {
            src: {
                joint: (
                    float(np.nanmax(np.abs(res.tau_Nm_per_side[src][:, j])))
                    if np.isfinite(res.tau_Nm_per_side[src][:, j]).any()
                    else None
                )
                for j, joint in enumerate(JOINTS)
            }
            for src in SOURCES
        },
        "torque_sign": "tau_j on the link above joint j, counter-clockwise positive (x fwd, y up)",
        "notes": notes,
    }
    for note in notes:
        log.info("%s: %s", trial, note)
    json_out = args.json_out or args.out.with_suffix(".json")
    inputs = [args.sagittal, ev_path, args.model] + ([args.contact] if args.contact else [])
    with AtomicGroup() as group:
        pd.DataFrame(res.columns()).to_parquet(group.path(args.out), index=False)
        group.path(json_out).write_text(dumps_json({**summary, "provenance": provenance(inputs)}))
    rms = summary["residual_rms_N"]
    log.info(
        "%s: e1 RMS per side %s N m; whole-body residual %s; %.2f s",
        trial,
        {k: None if v is None else round(v, 2) for k, v in summary["e1_rms_Nm_per_side"].items()},
        "n/a" if rms is None else f"{rms:.2f} N ({summary['residual_rms_pct_bw']:.2f} % BW)",
        time.perf_counter() - t0,
    )
