"""Error and torque metrics on plain arrays: one definition for simulate, baseline and report.

Every stage that compares a motion with its reference (``sts simulate``, ``sts baseline``)
and the report's cross-check of their tables call these functions, so a column of
``summary.csv`` means the same thing whichever method produced it (docs/contracts.md,
"simulate" metrics).

Conventions: errors are *simulated minus reference*; a statistic over samples ignores
non-finite values (the triple pendulum has no toe torque) and is None (dict forms) or NaN
(scalar forms) when no finite sample is left. Torques are per side, in the joint order
``JOINT_NAMES`` (hip, knee, ankle, toe) of the model core.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.signal import interp_within

LINK_NAMES: tuple[str, str, str, str] = ("phi1", "phi2", "phi3", "phi4")
#: The clinical joint angles of :func:`joint_angles`, in their column order.
JOINT_ANGLE_NAMES: tuple[str, str, str] = ("ankle", "knee", "hip")
STANDING_WINDOW_S = 0.5  # [s] standing torques: mean over the last 0.5 s of a run
RISE_TOLERANCE_M = 0.05  # [m] a run "stood up" if its final head height is this close


def max_abs(x: np.ndarray) -> float:
    """Largest finite magnitude; NaN when there is none (no all-NaN warning)."""
    a = np.abs(np.asarray(x, dtype=float))
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else math.nan


def rms(x: np.ndarray) -> float:
    """Root mean square of the finite values; NaN when there is none."""
    a = np.asarray(x, dtype=float)
    a = a[np.isfinite(a)]
    return float(np.sqrt(np.mean(a**2))) if a.size else math.nan


def _none_if_nan(v: float) -> float | None:
    return None if math.isnan(v) else v


def error_stats(err: np.ndarray, names: Sequence[str]) -> tuple[dict, dict]:
    """Per-column max |error| and RMS error of ``err`` (shape (n, len(names))).

    Returns
    -------
    (max, rms) : dicts name -> float, None for a column with no finite sample
    """
    err = np.asarray(err, dtype=float)
    mx = {n: _none_if_nan(max_abs(err[:, i])) for i, n in enumerate(names)}
    rm = {n: _none_if_nan(rms(err[:, i])) for i, n in enumerate(names)}
    return mx, rm


def foot_flat_angle(foot_length_m: float, ankle_height_m: float) -> float:
    """The foot link's angle phi1 with the foot flat on the floor [rad].

    The foot link runs from the toe joint (on the floor) to the ankle, which sits
    ``ankle_height_m`` above the floor and behind the toe: phi1 = 3 pi/2 - asin(h / l1).
    """
    return 1.5 * math.pi - math.asin(min(1.0, ankle_height_m / foot_length_m))


def joint_angles(q: np.ndarray, *, phi1_flat_rad: float = 1.5 * math.pi) -> np.ndarray:
    """Clinical joint angles (ankle, knee, hip), flexion positive, (..., 3) [rad].

    From the absolute link angles phi1..phi4 (measured from the downward vertical,
    counter-clockwise positive, x anterior; standing upright is phi ~ pi):

    * ankle dorsiflexion = (phi1 - phi1_flat) - (phi2 - pi): the shank's forward tilt
      relative to the foot; 0 with the shank perpendicular to the floor while the foot is
      flat (``phi1 = phi1_flat``, see :func:`foot_flat_angle`), positive in dorsiflexion
      (knee ahead of the ankle), negative in plantarflexion;
    * knee flexion = phi3 - phi2: 0 with shank and thigh in line, 90 deg sitting,
      negative in hyperextension;
    * hip flexion = phi3 - phi4: the angle between the thigh and the HAT (hip to head
      line, the trunk of the four-link model), 0 in line, 90 deg sitting upright,
      negative in extension (thigh behind the trunk line).

    The zero of the ankle depends on the foot geometry (``phi1_flat_rad``); its errors
    (differences of two motions) do not.

    Parameters
    ----------
    q : link angles, shape (..., 4) [rad]
    phi1_flat_rad : the foot link's angle with the foot flat [rad]
    """
    q = np.asarray(q, dtype=float)
    p1, p2, p3, p4 = (q[..., i] for i in range(4))
    ankle = (p1 - phi1_flat_rad) - (p2 - math.pi)
    return np.stack([ankle, p3 - p2, p3 - p4], axis=-1)


def joint_angle_errors(q: np.ndarray, q_ref: np.ndarray) -> dict:
    """Max |error| and RMS error of the clinical joint angles (``JOINT_ANGLE_NAMES``).

    Returns
    -------
    dict with ``joint_angle_err_max_rad`` and ``joint_angle_err_rms_rad`` (dicts per
    joint: ankle, knee, hip), ``joint_angle_min_rad`` / ``joint_angle_max_rad`` of the
    run and ``joint_angle_min_rad_reference`` of the reference (knee and hip only: the
    ankle's zero depends on the foot geometry; the verdict judges the run's least flexion
    against the reference's, ``sts_pipeline.verdict``)
    """
    a, a_ref = joint_angles(q), joint_angles(q_ref)
    mx, rm = error_stats(a - a_ref, JOINT_ANGLE_NAMES)
    return {
        "joint_angle_err_max_rad": mx,
        "joint_angle_err_rms_rad": rm,
        "joint_angle_min_rad": _knee_hip(a, np.nanmin),
        "joint_angle_max_rad": _knee_hip(a, np.nanmax),
        "joint_angle_min_rad_reference": _knee_hip(a_ref, np.nanmin),
    }


def _knee_hip(a: np.ndarray, fn) -> dict:
    """``fn`` (nanmin / nanmax) of the knee and hip columns of joint angles ``a`` (n, 3)."""
    return {
        n: (float(fn(a[:, i])) if np.isfinite(a[:, i]).any() else None)
        for i, n in enumerate(JOINT_ANGLE_NAMES)
        if n != "ankle"
    }


def link_errors(
    q: np.ndarray,
    q_ref: np.ndarray,
    dq: np.ndarray | None = None,
    dq_ref: np.ndarray | None = None,
    ddq: np.ndarray | None = None,
    ddq_ref: np.ndarray | None = None,
) -> dict:
    """Joint-angle errors, and angle, rate and acceleration errors per link (phi1..phi4).

    Parameters
    ----------
    q, q_ref : link angles, shape (n, 4) [rad]
    dq, dq_ref : rates [rad/s], or None to leave the rate errors out
    ddq, ddq_ref : accelerations [rad/s^2], or None to leave them out

    Returns
    -------
    dict with the clinical joint-angle errors of :func:`joint_angle_errors` first, then
    ``angle_err_max_rad``, ``angle_err_rms_rad`` (link angles) and, where given,
    ``rate_err_{max,rms}_rad_s`` and ``acc_err_{max,rms}_rad_s2`` (each a dict per link)
    """
    m: dict = joint_angle_errors(q, q_ref)
    m["angle_err_max_rad"], m["angle_err_rms_rad"] = error_stats(q - q_ref, LINK_NAMES)
    if dq is not None and dq_ref is not None:
        m["rate_err_max_rad_s"], m["rate_err_rms_rad_s"] = error_stats(dq - dq_ref, LINK_NAMES)
    if ddq is not None and ddq_ref is not None:
        m["acc_err_max_rad_s2"], m["acc_err_rms_rad_s2"] = error_stats(ddq - ddq_ref, LINK_NAMES)
    return m


def head_errors(
    head: np.ndarray,
    head_des: np.ndarray,
    head_vel: np.ndarray | None = None,
    head_vel_des: np.ndarray | None = None,
    head_acc: np.ndarray | None = None,
    head_acc_des: np.ndarray | None = None,
) -> dict:
    """Head (end-effector) tracking errors.

    Parameters
    ----------
    head, head_des : (x, y, phi) of the head, shape (n, 3) [m, m, rad]
    head_vel, head_vel_des, head_acc, head_acc_des : their rates, or None

    Returns
    -------
    dict of floats: ``head_pos_err_{max,rms}_m`` (Euclidean x-y distance),
    ``head_x_dev_max_m``, ``head_y_err_max_m``, ``head_phi_err_{max,rms}_rad``,
    ``head_y_final_err_m`` and ``rise_completed`` (|final y error| < RISE_TOLERANCE_M),
    plus the velocity and acceleration errors where given
    """
    pos = np.hypot(*(head[:, :2] - head_des[:, :2]).T)
    dphi = head[:, 2] - head_des[:, 2]
    m: dict = {
        "head_pos_err_max_m": max_abs(pos),
        "head_pos_err_rms_m": rms(pos),
        "head_x_dev_max_m": max_abs(head[:, 0] - head_des[:, 0]),
        "head_y_err_max_m": max_abs(head[:, 1] - head_des[:, 1]),
        "head_phi_err_max_rad": max_abs(dphi),
    }
    if head_vel is not None and head_vel_des is not None:
        m["head_vel_err_max_m_s"] = max_abs(np.hypot(*(head_vel[:, :2] - head_vel_des[:, :2]).T))
    if head_acc is not None and head_acc_des is not None:
        m["head_acc_err_max_m_s2"] = max_abs(np.hypot(*(head_acc[:, :2] - head_acc_des[:, :2]).T))
    # did the model stand up? (a torque-limited what-if may fail to rise or fall)
    m["head_y_final_err_m"] = float(head[-1, 1] - head_des[-1, 1])
    m["rise_completed"] = bool(abs(m["head_y_final_err_m"]) < RISE_TOLERANCE_M)
    m["head_phi_err_rms_rad"] = rms(dphi)
    if head_vel is not None and head_vel_des is not None:
        m["head_phi_rate_err_max_rad_s"] = max_abs(head_vel[:, 2] - head_vel_des[:, 2])
    if head_acc is not None and head_acc_des is not None:
        m["head_phi_acc_err_max_rad_s2"] = max_abs(head_acc[:, 2] - head_acc_des[:, 2])
    return m


def torque_errors(
    time_s: np.ndarray, tau: np.ndarray, ref: tuple[np.ndarray, np.ndarray]
) -> tuple[dict, dict]:
    """Per-joint max and RMS of ``tau`` minus a reference torque on the reference's clock.

    The run's torques are interpolated linearly onto the reference samples that lie
    inside the run's time span (thesis fig. 5.10's e2/e3 errors).

    Parameters
    ----------
    time_s : the run's clock, shape (n,) [s]
    tau : the run's per-side torques, shape (n, 4) hip, knee, ankle, toe [N m]
    ref : (time_s (k,), per-side torques (k, 4)) of the reference
    """
    t_ref, tau_ref = ref
    keep = (t_ref >= time_s[0]) & (t_ref <= time_s[-1])
    ours = np.column_stack([np.interp(t_ref[keep], time_s, tau[:, j]) for j in range(4)])
    return error_stats(ours - tau_ref[keep], JOINT_NAMES)


def reference_peaks(time_s: np.ndarray, ref: tuple[np.ndarray, np.ndarray]) -> dict:
    """Largest per-side torque magnitude of each joint of a reference (time_s (k,), tau
    (k, 4)) over the reference samples inside the run's clock ``time_s`` [N m]; None for a
    joint without a finite sample there (the verdict's reference torques)."""
    t_ref, tau_ref = ref
    keep = (t_ref >= time_s[0]) & (t_ref <= time_s[-1])
    return {
        name: _none_if_nan(max_abs(np.asarray(tau_ref, dtype=float)[keep, j]))
        for j, name in enumerate(JOINT_NAMES)
    }


def torque_summary(time_s: np.ndarray, tau: np.ndarray) -> dict:
    """Peak (signed value at the largest magnitude) and standing (mean over the last
    ``STANDING_WINDOW_S``) per-side torque of each joint [N m]."""
    peak = {}
    for j, name in enumerate(JOINT_NAMES):
        col = tau[:, j]
        peak[name] = float(col[np.nanargmax(np.abs(col))]) if np.any(np.isfinite(col)) else None
    stand = time_s >= time_s[-1] - STANDING_WINDOW_S
    return {
        "peak_tau_Nm_per_side": peak,
        "standing_tau_Nm_per_side": {
            name: float(np.mean(tau[stand, j])) for j, name in enumerate(JOINT_NAMES)
        },
        "standing_window_s": STANDING_WINDOW_S,
    }


def reference_torque_errors(
    time_s: np.ndarray,
    tau: np.ndarray,
    *,
    tau_model_ref: tuple[np.ndarray, np.ndarray] | None,
    tau_measured_ref: tuple[np.ndarray, np.ndarray] | None,
    e2_source: str,
    e3_skip_reason: str | None,
) -> dict:
    """e2 (against inverse dynamics with the modelled chair force) and e3 (with the
    measured one) per joint, with their provenance notes, plus the torque summary and the
    modelled-force reference's own peaks (``peak_tau_Nm_per_side_reference``)."""
    m: dict = {}
    if tau_model_ref is not None:
        m["e2_max_Nm_per_side"], m["e2_rms_Nm_per_side"] = torque_errors(time_s, tau, tau_model_ref)
        m["e2_source"] = e2_source
        m["peak_tau_Nm_per_side_reference"] = reference_peaks(time_s, tau_model_ref)
    if tau_measured_ref is not None:
        m["e3_max_Nm_per_side"], m["e3_rms_Nm_per_side"] = torque_errors(
            time_s, tau, tau_measured_ref
        )
    else:
        m["e3_skipped"] = e3_skip_reason
    m.update(torque_summary(time_s, tau))
    return m


def series_error(t: np.ndarray, y: np.ndarray, t_ref: np.ndarray, y_ref: np.ndarray) -> np.ndarray:
    """``y(t) - y_ref`` interpolated onto ``t``; NaN outside the reference's span."""
    return np.asarray(y, dtype=float) - interp_within(t, t_ref, np.asarray(y_ref, dtype=float))
