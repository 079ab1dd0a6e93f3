"""Inverse dynamics of one trial with measured and modelled chair force (thesis 5.1, eq. 5.4).

The core of ``sts invdyn`` (edge: :mod:`sts_pipeline.stages.invdyn`, whose docstring
describes the files): generalised forces Gamma (eq. 2.14) and physical joint torques
from the model core for each chair-force source, the post-processed toe torque of
eq. 5.4, the torque difference e1 = measured - model (thesis fig. 5.10) with its
metrics, and the whole-body check ``F_feet + F_chair = M (a_com - g_vec)``.

Torque signs: tau_j is the torque the joint exerts on the link above it,
counter-clockwise positive (x forward, y up), joints in the order ``JOINT_NAMES``;
per side = half the both-sides torque (legs doubled, thesis 3.2.1).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from sts_pipeline.metrics import error_stats
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import JOINT_NAMES

#: The chair-force sources of the torques, as in the column names.
SOURCES = ("measured", "model")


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
            for j, joint in enumerate(JOINT_NAMES):
                cols[f"tau_{joint}_{src}_Nm_per_side"] = self.tau_Nm_per_side[src][:, j]
        cols["tau_toe_post_Nm_per_side"] = self.tau_toe_post_Nm_per_side
        for j, joint in enumerate(JOINT_NAMES):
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
        peak, rms = error_stats(self.e1_Nm_per_side, JOINT_NAMES)
        return {"e1_rms_Nm_per_side": rms, "e1_max_abs_Nm_per_side": peak}

    def peak_torque_summary(self) -> dict[str, dict[str, float | None]]:
        """Max |tau| per source and joint [N m per side] (None for a joint without a value)."""
        return {src: error_stats(self.tau_Nm_per_side[src], JOINT_NAMES)[0] for src in SOURCES}


def trial_inverse_dynamics(
    model: FourLinkModel,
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


def zero_after_seat_off(time_s: np.ndarray, seat_off_s: float) -> np.ndarray:
    """The modelled chair force without a contact law: 0 after seat-off, NaN before, (n, 2) [N].

    Before seat-off the chair carries an unknown load, so nothing is invented there.
    """
    return np.where((time_s >= seat_off_s)[:, None], 0.0, np.nan) * np.ones((1, 2))


def feet_reaction(
    signals: Mapping[str, np.ndarray], n: int
) -> tuple[FeetReaction | None, str | None]:
    """The foot-plate reaction from a sagittal table's plate signals, and a note on what is missing.

    Parameters
    ----------
    signals : plate columns by name: ``feet_Fx_N``, ``feet_Fy_N`` [N] and, for the moment
        about the toe joint, ``feet_Mz_Nm`` [N m] or else ``feet_COPx_m`` [m]
    n : number of frames

    Returns
    -------
    (reaction or None without a foot plate, note or None); without COP and moment the
    moment is NaN (no eq. 5.4 toe torque)
    """
    if not {"feet_Fx_N", "feet_Fy_N"} <= set(signals):
        return None, "no foot plate: no eq. 5.4 toe torque and no whole-body check"
    fx, fy = signals["feet_Fx_N"], signals["feet_Fy_N"]
    note = None
    if "feet_Mz_Nm" in signals:
        mz = signals["feet_Mz_Nm"]
    elif "feet_COPx_m" in signals:
        mz = signals["feet_COPx_m"] * fy
    else:
        mz = np.full(n, np.nan)
        note = "foot plate without COP/moment: eq. 5.4 toe torque unavailable"
    return FeetReaction(Fx_N=fx, Fy_N=fy, Mz_origin_Nm=mz), note


def residual_window(
    time_s: np.ndarray, *, has_chair: bool, seat_off_s: float | None
) -> tuple[np.ndarray, str]:
    """Frames on which the whole-body check is meaningful, and their description.

    With a chair plate: every frame; without one, only after seat-off (the chair load
    before it is unmeasured); without a seat-off either, none.
    """
    if has_chair:
        return np.ones(time_s.size, dtype=bool), "whole trial (feet + measured chair force)"
    if seat_off_s is not None:
        return time_s >= seat_off_s, "after seat-off only (no chair plate; chair force taken as 0)"
    return np.zeros(time_s.size, dtype=bool), "none (no chair plate and no seat-off)"


def modelled_force_torques(model, contact, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray):
    """Per-side joint torques (k, 4) of a motion with the modelled chair force (thesis e2).

    The reference torques of ``sts simulate`` and ``sts baseline`` when no invdyn file is
    given. ``contact`` is a fitted contact law (``forces(model, q, dq)``) or None (no chair).
    """
    F_bx, F_by = (0.0, 0.0) if contact is None else contact.forces(model, q, dq)
    return model.joint_torques_per_side(model.inverse_dynamics(q, dq, ddq, F_bx, F_by))
