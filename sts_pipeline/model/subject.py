"""Per-subject four-link model from the sagittal tables of its trials (thesis 3.2.1-3.2.3).

The core of ``sts model`` (its edge is :mod:`sts_pipeline.stages.model`, whose
docstring lists the rules): per-trial statistics (``trial_stats``), the chair-force
offsets b_x, b_y from quiet sitting (``seated_offsets``) and the whole subject model
with its JSON document (``build_subject_model``). Data in, data out: tables and
events dicts, no paths.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from sts_pipeline.model.bodies import (
    ARM_COLUMNS,
    DEFAULT_ARMS,
    DEFAULT_BODY,
    ArmPosture,
    arm_posture,
    checked_segments,
    mean_posture,
)
from sts_pipeline.model.contact_geometry import calibrate_geometry
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import phi_cols
from sts_pipeline.thesis_values import THESIS_B_X_M, THESIS_B_Y_M, thesis_value_warnings

MIN_SEATED_S = 0.2  # shortest quiet-sitting window used for b_x, b_y and the geometry
SEATED_MARGIN_S = 0.05  # quiet sitting ends this long before the rise's start
#: Columns of a sagittal table that ``trial_stats`` reads.
NEEDED = ("time_s", "shank_length_m", "thigh_length_m", "ankle_height_m", "hip_x_m", "hip_y_m")
NEEDED += tuple(phi_cols())


class ModelInputError(ValueError):
    """The trials cannot make a subject model."""


@dataclass(frozen=True)
class TrialData:
    """One trial's sagittal table and events (``sagittal`` stage outputs)."""

    name: str
    table: pd.DataFrame
    events: dict


@dataclass(frozen=True)
class TrialStats:
    """Per-trial means over time [m], SDs over time, and the quiet-sitting / seat-off states."""

    name: str
    shank_m: float
    thigh_m: float
    ankle_height_m: float
    shank_sd_m: float
    thigh_sd_m: float
    ankle_height_sd_m: float
    seat_off_s: float
    seat_off_method: str
    q_seated: np.ndarray | None  # (4,) [rad], mean over quiet sitting
    q_seat_off: np.ndarray  # (4,) [rad]
    seat_cop_x_m: float | None  # mean seat COP over quiet sitting (chair trials)
    per_rise: list[dict] = field(default_factory=list)


def _rise_windows(events: dict) -> list[tuple[float, float]]:
    out = []
    for r in events.get("rises", []):
        if r.get("standing_s") is not None:
            out.append((float(r["start_s"]), float(r["standing_s"])))
    return out


def trial_stats(trial: TrialData) -> TrialStats:
    """Means over time of one trial, its quiet-sitting and seat-off states (thesis 3.2.1)."""
    tab, ev = trial.table, trial.events
    t = tab["time_s"].to_numpy(float)
    phi = tab[phi_cols()].to_numpy(float)
    sel = int(ev.get("selected_rise", 0))
    rise = ev["rises"][sel]
    so = float(ev.get("seat_off_s", rise["seat_off_s"]))
    q_so = np.array([np.interp(so, t, phi[:, i]) for i in range(4)])
    seated = (t <= float(rise["start_s"]) - SEATED_MARGIN_S) & (t >= t[0])
    has_seated = bool(seated.sum() >= MIN_SEATED_S * (len(t) - 1) / max(t[-1] - t[0], 1e-9))
    if not has_seated or "no seated phase before the rise in the clip" in rise.get("notes", []):
        q_sit, cop = None, None
    else:
        q_sit = phi[seated].mean(axis=0)
        cop = None
        if "chair_seat_COPx_m" in tab.columns:
            c = tab["chair_seat_COPx_m"].to_numpy(float)[seated]
            cop = float(np.nanmean(c)) if np.isfinite(c).any() else None
    per_rise = []
    for k, (a, b) in enumerate(_rise_windows(ev)):
        w = (t >= a) & (t <= b)
        if w.any():
            per_rise.append(
                {
                    "rise": k,
                    "shank_m": float(tab["shank_length_m"][w].mean()),
                    "thigh_m": float(tab["thigh_length_m"][w].mean()),
                    "ankle_height_m": float(tab["ankle_height_m"][w].mean()),
                }
            )
    return TrialStats(
        name=trial.name,
        shank_m=float(tab["shank_length_m"].mean()),
        thigh_m=float(tab["thigh_length_m"].mean()),
        ankle_height_m=float(tab["ankle_height_m"].mean()),
        shank_sd_m=float(tab["shank_length_m"].std(ddof=0)),
        thigh_sd_m=float(tab["thigh_length_m"].std(ddof=0)),
        ankle_height_sd_m=float(tab["ankle_height_m"].std(ddof=0)),
        seat_off_s=so,
        seat_off_method=str(ev.get("seat_off_method", "unknown")),
        q_seated=q_sit,
        q_seat_off=q_so,
        seat_cop_x_m=cop,
        per_rise=per_rise,
    )


def seated_offsets(
    model: FourLinkModel, q_seated: np.ndarray, seat_cop_x_m: float, seat_height_m: float
) -> tuple[float, float]:
    """b_x, b_y [m] from one quiet-sitting state (docs/contracts.md, thesis 3.2.3).

    b_y: the F_by point lies above the seat COP: b_y = (x_hip - x_COP) / sin(phi3).
    b_x: the F_bx point is where the thigh line crosses the seat height:
    b_x = (y_hip - h_seat) / (-cos(phi3)). Hip from the model's kinematics.
    """
    hip = model.joint_positions(q_seated)[3]
    phi3 = float(q_seated[2])
    b_y = (hip[0] - seat_cop_x_m) / np.sin(phi3)
    b_x = (hip[1] - seat_height_m) / (-np.cos(phi3))
    return float(b_x), float(b_y)


@dataclass(frozen=True)
class RecordedArms:
    """The arms' mean recorded posture over a subject's trials (``recorded_arm_posture``).

    Attributes
    ----------
    posture : the mean posture (``name="recorded"``)
    document : the model JSON's ``arms`` entries beyond the posture's (SDs, frames, window)
    """

    posture: ArmPosture
    document: dict


def recorded_arm_posture(
    trials: Sequence[TrialData], *, spans: Mapping[str, Sequence[tuple[float, float]]]
) -> RecordedArms | None:
    """The circular mean of the sagittal tables' arm angles over the given time spans.

    Parameters
    ----------
    trials : the subject's trials (tables with or without :data:`ARM_COLUMNS`)
    spans : trial name -> (from, to) [s] spans whose frames count (the model stage passes
        each rise's supported stance, seat-off to stand-to-sit onset: the frames the body
        identification and the route difference use)

    Returns
    -------
    RecordedArms, or None where no trial has both columns with a finite value in its spans.
    """
    upper, fore, used = [], [], []
    for tr in trials:
        if not set(ARM_COLUMNS) <= set(tr.table.columns):
            continue
        t = tr.table["time_s"].to_numpy(float)
        sel = np.zeros(t.size, dtype=bool)
        for lo, hi in spans.get(tr.name, ()):
            sel |= (t >= lo) & (t < hi)
        a, b = (tr.table[c].to_numpy(float)[sel] for c in ARM_COLUMNS)
        ok = np.isfinite(a) & np.isfinite(b)
        if ok.any():
            upper.append(a[ok])
            fore.append(b[ok])
            used.append(tr.name)
    if not used:
        return None
    stats = mean_posture(np.concatenate(upper), np.concatenate(fore))
    posture = ArmPosture(name="recorded", upper_arm_rad=stats["upper_arm_rad"],
                         forearm_rad=stats["forearm_rad"])  # fmt: skip
    doc = {
        "upper_arm_sd_rad": stats["upper_arm_sd_rad"],
        "forearm_sd_rad": stats["forearm_sd_rad"],
        "n_frames": int(sum(a.size for a in upper)),
        "trials": used,
        "window": "each rise's supported stance (seat-off to stand-to-sit onset), all rises",
        "mean": "circular mean of the sagittal tables' upper_arm_rel_rad, forearm_rel_rad",
    }
    return RecordedArms(posture=posture, document=doc)


@dataclass(frozen=True)
class SubjectModel:
    """Result of ``build_subject_model``.

    Attributes
    ----------
    model : the FourLinkModel (with contact geometry when one could be calibrated)
    document : the model JSON contents (without provenance)
    stats : per-trial statistics
    """

    model: FourLinkModel
    document: dict
    stats: tuple[TrialStats, ...]


def _sd(values: list[float], within: float) -> float:
    return float(np.std(values, ddof=1)) if len(values) > 1 else float(within)


def build_subject_model(
    *,
    trials: list[TrialData],
    subject: str,
    height_m: float,
    mass_kg: float,
    foot_length_m: float,
    chair_height_m: float,
    b_x_m: float = THESIS_B_X_M,
    b_y_m: float = THESIS_B_Y_M,
    eta_seated: float = 0.5,
    body: str = DEFAULT_BODY,
    sex: str = "unspecified",
    arms: str = DEFAULT_ARMS,
    recorded_arms: RecordedArms | None = None,
    arms_note: str | None = None,
) -> SubjectModel:
    """Segment lengths, the body's inertial parameters, b_x, b_y and contact geometry.

    Parameters
    ----------
    trials : the subject's sagittal tables and events
    height_m, mass_kg : body height h [m] and mass [kg]
    foot_length_m : l1 [m]; chair_height_m : seat surface above the floor [m]
    b_x_m, b_y_m : used when no trial has a chair plate [m]
    eta_seated : displacement ratio of quiet sitting (contact geometry)
    body, sex, arms : the named body, its sex and the arm posture (``model.bodies``); the
        body is checked (``check_segments``): a legacy body's failures become warnings
    recorded_arms : the arms' recorded posture (:func:`recorded_arm_posture`): used instead
        of ``arms`` for the de Leva HAT (JSON ``arms.source`` ``recorded``, else ``option``)
    arms_note : why the recorded posture is not used (JSON ``arms.recorded``), or None

    Raises
    ------
    ModelInputError if the HAT length is not positive; ``BodyCheckError`` (a ``ValueError``)
    if the body fails its checks.
    """
    if not trials:
        raise ModelInputError("no trials")
    stats = tuple(trial_stats(tr) for tr in trials)
    warnings: list[str] = []
    l2 = float(np.mean([s.shank_m for s in stats]))
    l3 = float(np.mean([s.thigh_m for s in stats]))
    a = float(np.mean([s.ankle_height_m for s in stats]))
    l4 = height_m - a - l2 - l3  # thesis 3.2.1
    if not l4 > 0:
        raise ModelInputError(
            f"HAT length h - a - l2 - l3 = {l4:.4f} m is not positive (h = {height_m} m)"
        )
    lengths = np.array([foot_length_m, l2, l3, l4])
    posture = arm_posture(arms) if recorded_arms is None else recorded_arms.posture
    table, body_warnings = checked_segments(
        body=body, sex=sex, height_m=height_m, mass_kg=mass_kg, lengths_m=lengths, arms=posture
    )
    arms_doc = None
    if body == "de_leva":
        arms_doc = {"source": "option" if recorded_arms is None else "recorded",
                    **posture.to_json_dict(), "option": arm_posture(arms).name}  # fmt: skip
        if recorded_arms is not None:
            arms_doc.update(recorded_arms.document)
        elif arms_note is not None:
            arms_doc["recorded"] = arms_note
    warnings.extend(body_warnings)
    base = FourLinkModel.from_segments(table, b_x_m=b_x_m, b_y_m=b_y_m)

    chair = [
        s
        for s in stats
        if s.seat_off_method == "chair_force"
        and s.q_seated is not None
        and s.seat_cop_x_m is not None
    ]
    if chair:
        b = np.array(
            [seated_offsets(base, s.q_seated, s.seat_cop_x_m, chair_height_m) for s in chair]
        )
        b_x, b_y = float(b[:, 0].mean()), float(b[:, 1].mean())
        b_sd = b.std(axis=0, ddof=1) if len(b) > 1 else np.zeros(2)
        b_source = f"quiet sitting of {len(chair)} chair-plate trial(s)"
        b_per_trial = {
            s.name: {"b_x_m": float(v[0]), "b_y_m": float(v[1])}
            for s, v in zip(chair, b, strict=True)
        }
    else:
        b_x, b_y, b_sd, b_per_trial = b_x_m, b_y_m, None, {}
        b_source = "configured (no trial with a chair plate and quiet sitting)"
        warnings.append(f"b_x, b_y not measured: using the configured {b_x_m}, {b_y_m} m")
        warnings += thesis_value_warnings({"b_x_m": b_x_m, "b_y_m": b_y_m})
    if b_x >= l3 or b_y >= l3:
        warnings.append(
            f"b_x {b_x:.4f} m or b_y {b_y:.4f} m is not shorter than the thigh {l3:.4f} m "
            "(configured values for another body size? scale them by l3 / 0.3771)"
        )
    model = FourLinkModel.from_segments(table, b_x_m=b_x, b_y_m=b_y)

    geo_trials, geo_source = chair, "chair-force seat-off"
    if not geo_trials:
        geo_trials = [s for s in stats if s.q_seated is not None]
        geo_source = "kinematic seat-off (no chair plate)"
        if geo_trials:
            warnings.append("contact geometry from kinematic seat-off: no chair plate")
    geometry = None
    if geo_trials:
        geometry = calibrate_geometry(
            model,
            np.array([s.q_seated for s in geo_trials]),
            np.array([s.q_seat_off for s in geo_trials]),
            seat_height_m=chair_height_m,
            eta_seated=eta_seated,
        )
        model = model.with_contact_geometry(geometry)
    else:
        geo_source = None
        warnings.append("no contact geometry: no trial has quiet sitting before the rise")

    doc = {"subject": subject}
    doc.update(model.to_json_dict())
    doc.update(
        {
            "height_m": height_m,
            "mass_kg": mass_kg,
            "ankle_height_m": a,
            "lengths_std_m": {
                "shank": _sd([s.shank_m for s in stats], stats[0].shank_sd_m),
                "thigh": _sd([s.thigh_m for s in stats], stats[0].thigh_sd_m),
                "ankle_height": _sd([s.ankle_height_m for s in stats], stats[0].ankle_height_sd_m),
            },
            "lengths_within_trial_std_m": {
                "shank": float(np.mean([s.shank_sd_m for s in stats])),
                "thigh": float(np.mean([s.thigh_sd_m for s in stats])),
                "ankle_height": float(np.mean([s.ankle_height_sd_m for s in stats])),
            },
            "foot_length_m": foot_length_m,
            "chair_height_m": chair_height_m,
            "body": body,
            "sex": sex,
            "arms": arms_doc,
            "hat_convention": table.hat_convention,
            "b_source": b_source,
            "b_std_m": None if b_sd is None else {"b_x": float(b_sd[0]), "b_y": float(b_sd[1])},
            "b_per_trial": b_per_trial,
            "contact_geometry_source": geo_source,
            "eta_seated": eta_seated,
            "trials_used": [s.name for s in stats],
            "per_trial": [
                {
                    "trial": s.name,
                    "shank_m": s.shank_m,
                    "thigh_m": s.thigh_m,
                    "ankle_height_m": s.ankle_height_m,
                    "seat_off_s": s.seat_off_s,
                    "seat_off_method": s.seat_off_method,
                    "per_rise": s.per_rise,
                }
                for s in stats
            ],
            "warnings": warnings,
        }
    )
    return SubjectModel(model=model, document=doc, stats=stats)
