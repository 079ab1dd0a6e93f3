"""One trial's inverse dynamics from its sagittal table and events (the ``invdyn`` stage's core).

``invdyn_trial`` takes the table, the events document, the subject model and the optional
Gaussian contact law (data, no paths) and returns an ``InvdynTrial``: the per-frame
columns of results/invdyn/S/T.parquet and the summary of T.json (``to_json_dict``). Bad
data raises ``DataError`` naming the input at fault ("sagittal", "events" or "contact"),
which the stage turns into one line naming its file. The contract of the outputs is the
stage's docstring (``sts_pipeline.stages.invdyn``) and docs/contracts.md.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.dynamics.ground import foot_support
from sts_pipeline.dynamics.identify import rise_spans, trial_out_of_sample
from sts_pipeline.dynamics.invdyn import (
    FeetReaction,
    InvdynResult,
    chair_moment_about_origin,
    feet_reaction,
    residual_window,
    trial_inverse_dynamics,
    zero_after_seat_off,
)
from sts_pipeline.dynamics.routes import (
    ReportedTorques,
    detect_chair_on_feet,
    flagged_joints,
    reported_torques,
    route_difference,
    seated_frames,
)
from sts_pipeline.dynamics.settings import InvdynSettings
from sts_pipeline.errors import DataError
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import phi_cols
from sts_pipeline.signal import smooth_trial

ANGLES = phi_cols()
RATES = phi_cols(1)
ACCELS = phi_cols(2)
#: The sagittal table's columns the stage reads (the plate columns come when present).
TABLE_COLUMNS = ["time_s", *ANGLES, *RATES, *ACCELS]
#: The plate signals used when the sagittal table has them.
FORCE_COLUMNS = ("chair_Fx_N", "chair_Fy_N", "feet_Fx_N", "feet_Fy_N", "feet_COPx_m", "feet_Mz_Nm")
TORQUE_SIGN = "tau_j on the link above joint j, counter-clockwise positive (x fwd, y up)"


@dataclass(frozen=True)
class InvdynTrial:
    """One trial's inverse dynamics: the parquet's columns and the JSON summary.

    Attributes
    ----------
    result : the torques of both chair-force sources (``invdyn.InvdynResult``)
    reported : the reported torques and their route per frame
    reseated, in_window : (n,) bool, after the selected rise's seat-on; before its
        stand-to-sit onset
    summary : the T.json document without provenance (``to_json_dict``)
    """

    result: InvdynResult
    reported: ReportedTorques
    reseated: np.ndarray
    in_window: np.ndarray
    summary: Mapping[str, Any]

    @property
    def notes(self) -> list[str]:
        return self.summary["notes"]

    def columns(self) -> dict[str, np.ndarray]:
        """The parquet's columns, in the order written."""
        return {
            **self.result.columns(),
            **self.reported.columns(),
            "reseated": self.reseated,
            "in_rise_window": self.in_window,
        }

    def to_json_dict(self) -> dict[str, Any]:
        """The summary (its ``notes`` list is shared, so notes added later land in it)."""
        return dict(self.summary)


def _optional_time(events: Mapping, key: str) -> float | None:
    value = events.get(key)
    if value is None:
        return None
    if not isinstance(value, int | float):
        raise DataError("events", f"{key} {value!r} is not a number")
    return float(value)


def _chair_moment(
    settings: InvdynSettings,
    table: pd.DataFrame,
    events: Mapping,
    signals: dict[str, np.ndarray],
    has_chair: bool,
) -> tuple[str | None, int]:
    """Put ``chair_Mz_Nm`` (moment of the measured chair force about the K0 origin, at its
    seat COP; at the nearest defined COP where it is undefined) into ``signals`` for
    chair_point cop; return (what the measured force is applied at, frames at the COP)."""
    if not has_chair:
        return None, 0
    if settings.chair_point == "model":
        return "model points P_x, P_y (eq. 3.2)", 0
    if "chair_seat_COPx_m" not in table.columns:
        return "model points P_x, P_y (eq. 3.2): the sagittal table has no chair COP", 0
    height = events.get("chair_height_m")
    if not isinstance(height, int | float) or not np.isfinite(height):
        raise DataError(
            "events",
            f"chair_height_m {height!r} is not a number: the seat height the chair COP lies "
            "at (or use --chair-point model)",
        )
    F = np.stack([signals["chair_Fx_N"], signals["chair_Fy_N"]], axis=1)
    cop = table["chair_seat_COPx_m"].to_numpy(float)
    at_cop = np.isfinite(cop)
    if not at_cop.any():
        return "model points P_x, P_y (eq. 3.2): the chair COP is never defined", 0
    # where the COP is undefined (a light or unloaded plate) the force stays at the nearest
    # measured COP, so that its moment goes to 0 with the load instead of jumping
    frames = np.arange(cop.size)
    held = np.interp(frames, frames[at_cop], cop[at_cop])
    signals["chair_Mz_Nm"] = chair_moment_about_origin(held, F, float(height))
    return "measured COP on the seat (chair_seat_COPx_m at chair_height_m)", int(at_cop.sum())


def _reported(
    settings: InvdynSettings,
    model: FourLinkModel,
    res: InvdynResult,
    q: np.ndarray,
    seated: np.ndarray,
    seat_off: float | None,
    stance: np.ndarray,
    has_chair: bool,
    feet: FeetReaction | None,
) -> tuple[ReportedTorques, dict | None]:
    """The reported torques (route per frame) and the headline route difference over
    ``stance`` (None without a foot plate)."""
    source = "measured" if has_chair else "model"
    chair_on_feet = None
    if feet is not None:
        t = res.time_s
        before = seated_frames(t, seat_off_s=seat_off)  # the seat-on part is not "quiet"
        phi1 = float(np.nanmedian(q[before, 0] if before.any() else q[:, 0]))
        heel_x, _ = foot_support(
            model,
            phi1,
            heel_behind_ankle_m=settings.heel_behind_ankle_m,
            toes_ahead_m=settings.toes_ahead_m,
        )
        chair_on_feet = detect_chair_on_feet(
            option=settings.chair_on_foot_plates,
            time_s=t,
            seated=before,
            feet_Fy_N=feet.Fy_N,
            feet_Mz_origin_Nm=feet.Mz_origin_Nm,
            body_weight_N=res.body_weight_N,
            heel_x_m=heel_x,
        )
    reported = reported_torques(
        seated=seated,
        has_chair_plate=has_chair,
        chair_on_feet=chair_on_feet,
        tau_bottom_up=res.tau_bottom_up_Nm_per_side,
        tau_top_down=res.tau_Nm_per_side[source],
        top_down_source=source,
    )
    if feet is None:
        return reported, None
    gap = route_difference(
        res.bottom_up_difference(),
        reported.tau_Nm_per_side,
        frames=~seated & stance,
        threshold_Nm=settings.route_gap_nm,
        threshold_fraction=settings.route_gap_fraction,
        window="after seat-off (before a re-seating and the stand-to-sit onset), every rise",
    )
    return reported, gap


def _gap_note(gap: Mapping) -> str:
    return (
        "bottom-up and top-down differ after seat-off by more than the threshold at "
        + ", ".join(
            f"{j} ({gap['rms_Nm_per_side'][j]:.1f} N m RMS > {gap['threshold_Nm_per_side'][j]:.1f})"
            for j in flagged_joints(gap)
        )
        + ": the body model, the mass or the plates are off"
    )


def invdyn_trial(
    table: pd.DataFrame,
    events: Mapping[str, Any],
    model: FourLinkModel,
    contact=None,
    *,
    settings: InvdynSettings,
    trial: str,
    subject: str,
    identification: Mapping | None = None,
    body: Any = None,
) -> InvdynTrial:
    """Inverse dynamics of one trial with the measured and the modelled chair force.

    Parameters
    ----------
    table : the sagittal table (``TABLE_COLUMNS`` plus the plate columns it has), whose
        events ``events`` are (checked by the caller: ``io.plausibility.check_events``)
    model : the subject model
    contact : the Gaussian contact law or None (modelled force 0 after seat-off)
    settings : the options
    trial, subject : names written into the summary
    identification, body : the model JSON's ``identification`` and ``body`` entries

    Raises
    ------
    DataError : source "sagittal", "events" or "contact": the input at fault
    """
    t = table["time_s"].to_numpy(float)
    q = table[ANGLES].to_numpy(float)
    dq = table[RATES].to_numpy(float)
    ddq = table[ACCELS].to_numpy(float)
    if t.size < 2 or not np.isfinite(q).any():
        raise DataError("sagittal", "no finite link angles")
    seat_off = events.get("seat_off_s")
    if seat_off is not None and not isinstance(seat_off, int | float):
        raise DataError("events", f"seat_off_s {seat_off!r} is not a number")
    seat_off = float(seat_off) if seat_off is not None else None
    seat_on, sit_down = (_optional_time(events, k) for k in ("seat_on_s", "sit_down_s"))
    notes: list[str] = []
    reseated = t >= seat_on if seat_on is not None else np.zeros(t.size, dtype=bool)
    in_window = t < sit_down if sit_down is not None else np.ones(t.size, dtype=bool)
    if seat_on is not None:
        notes.append(
            f"re-seated from {seat_on:.3f} s (seat-on): frames marked 'reseated'; the "
            f"summaries stop at the stand-to-sit onset {sit_down:.3f} s"
        )

    signals = {c: table[c].to_numpy(float) for c in FORCE_COLUMNS if c in table.columns}
    has_chair = {"chair_Fx_N", "chair_Fy_N"} <= set(table.columns)
    chair_point, cop_frames = _chair_moment(settings, table, events, signals, has_chair)
    if settings.lowpass_hz and settings.lowpass_hz > 0:
        if not np.isfinite(q).all():
            raise DataError("sagittal", "link angles contain NaN: cannot low-pass them")
        # COP is not filtered (it is a ratio); the moment about the origin is
        signals.pop("feet_COPx_m", None)
        try:
            q, dq, ddq, signals = smooth_trial(t, q, signals, cutoff_hz=settings.lowpass_hz)
        except ValueError as exc:
            raise DataError("sagittal", str(exc)) from None
        if "feet_COPx_m" in table.columns:
            signals["feet_COPx_m"] = table["feet_COPx_m"].to_numpy(float)
        smoothing = f"{settings.lowpass_hz:g} Hz zero-lag Butterworth on phi and plate forces"
    else:
        smoothing = "none (sagittal table's quintic-spline rates)"

    F_meas = np.stack([signals["chair_Fx_N"], signals["chair_Fy_N"]], axis=1) if has_chair else None
    if not has_chair:
        notes.append("no chair plate: measured chair force unavailable (left empty), not invented")

    if contact is not None:
        geom = contact.geometry or model.contact_geometry
        if geom is None:
            raise DataError("contact", "no contact_geometry in the contact or model file")
        # the law itself gives no shear without seat contact (F_bx = 0 where lambda >= 1)
        fx, fy = contact.forces(model.with_contact_geometry(geom), q, dq)
        F_model = np.stack([fx, fy], axis=1)
        model_source = "gaussian"
    else:
        if seat_off is None:
            raise DataError("events", "no seat_off_s: cannot place the zero chair force")
        # 0 while off the seat in every rise of the clip (not only the selected one)
        F_model = zero_after_seat_off(t, seat_off, seat_on, rises=events.get("rises"))
        model_source = "zero_after_seat_off"
        notes.append(
            "no contact law given: modelled chair force = 0 after seat-off, NaN while seated"
        )

    feet, feet_note = feet_reaction(signals, t.size)
    has_feet = feet is not None
    if feet_note is not None:
        notes.append(feet_note)
    mask, window = residual_window(t, has_chair=has_chair, seat_off_s=seat_off, seat_on_s=seat_on)
    mask &= in_window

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
        chair_Mz_origin_Nm=signals.get("chair_Mz_Nm"),
    )
    seated = seated_frames(t, seat_off_s=seat_off, seat_on_s=seat_on, rises=events.get("rises"))
    # the headline's frames: every rise's supported stance (seat-off to stand-to-sit onset)
    stance = np.zeros(t.size, dtype=bool)
    for _, lo, hi in rise_spans(events, float(t[-1])):
        stance |= (t >= lo) & (t < hi)
    if not stance.any():
        stance = ~seated & in_window
    reported, gap = _reported(settings, model, res, q, seated, seat_off, stance, has_chair, feet)
    if gap is not None and gap["any_flagged"]:
        notes.append(_gap_note(gap))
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
        "chair_point": {
            "option": settings.chair_point,
            "measured_force_at": chair_point,
            "frames_at_cop": cop_frames,
        },
        "tau_toe_post_source": (
            None if not has_feet else ("measured" if has_chair else f"model ({model_source})")
        ),
        "residual_window": window if has_feet else None,
        **res.residual_summary(),
        "body_weight_N": res.body_weight_N,
        **res.e1_summary(in_window),
        "peak_abs_tau_Nm_per_side": res.peak_torque_summary(in_window),
        "bottom_up": res.bottom_up_summary(in_window) if has_feet else None,
        "reported": reported.summary(frames=in_window, mass_kg=model.total_mass_kg),
        "route_difference": gap,
        "route_difference_out_of_sample": trial_out_of_sample(identification, trial),
        "body": body,
        "seat_on_s": seat_on,
        "body_mass_check": events.get("body_mass_check"),
        "summary_window": {
            "end_s": sit_down,
            "description": "whole trial"
            if sit_down is None
            else "up to the stand-to-sit onset (sit_down_s of the selected rise)",
        },
        "torque_sign": TORQUE_SIGN,
        "notes": notes,
    }
    return InvdynTrial(
        result=res, reported=reported, reseated=reseated, in_window=in_window, summary=summary
    )
