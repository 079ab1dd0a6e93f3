"""The subject model of the ``model`` stage: the model core's build, checked and identified.

``subject_model`` takes the subject's trials (``model.subject.TrialData``: sagittal table
and events, checked by the stage) and the options (``ModelSettings``) and returns the model
JSON's contents (without provenance) and the per-trial statistics of the figure:

* ``model.subject.build_subject_model``: lengths, the named body, b_x, b_y, the contact
  geometry; the de Leva HAT's arms in their recorded posture where the tables carry arm
  angles (``arms_from_markers`` auto: over every rise's supported stance, ``stance_spans``);
* ``foot_length_check``: the configured l1 beside the markers' toe-to-ankle distance;
* ``identified_entries`` (``--body identified``): every segment identified from the foot
  plates (``dynamics.identify``), kept only where it beats de Leva out of sample.

No I/O; bad data raises ``DataError`` (source "sagittal", the first table, as the stage
reports it). docs/model.md, "The identified body".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from sts_pipeline.dynamics.identify import identify_subject, rise_spans, table_segments
from sts_pipeline.errors import DataError
from sts_pipeline.kinematics.sagittal import FOOT_LENGTH_RANGE_M, toe_ankle_distance_m
from sts_pipeline.model.bodies import BodyCheckError, check_segments
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.subject import (
    ModelInputError,
    TrialData,
    TrialStats,
    build_subject_model,
    recorded_arm_posture,
)

#: A configured foot length this far from the markers' toe-to-ankle distance is warned about.
FOOT_LENGTH_TOLERANCE = 0.10
NO_ARM_ANGLES = "no arm angles in the sagittal tables' rises (no shoulder, elbow and wrist markers)"


@dataclass(frozen=True, kw_only=True)
class ModelSettings:
    """The options of one subject's model (``sts model``).

    Attributes
    ----------
    foot_length_m : l1, measured on the subject [m]
    chair_height_m : seat surface above the floor [m]
    b_x_m, b_y_m : the chair-force points from the hip, used without a chair plate [m]
    eta_seated : displacement ratio of quiet sitting
    body, sex, arms : the named body the model is built with (``model.bodies``)
    identified : None, or the body name under which the identified body is written
        (``sts model --body identified``; the build then uses ``body`` as its prior)
    arms_from_markers : "auto" (the recorded arm posture where there is one) or "off"
    lowpass_hz : the identification's low-pass of the angles and plate forces [Hz]
    """

    foot_length_m: float
    chair_height_m: float
    b_x_m: float
    b_y_m: float
    eta_seated: float
    body: str
    sex: str
    arms: str
    identified: str | None
    arms_from_markers: str
    lowpass_hz: float


@dataclass(frozen=True)
class BuiltModel:
    """The model JSON's contents (without provenance) and the figure's per-trial statistics."""

    document: dict
    stats: tuple[TrialStats, ...]


def stance_spans(trials: Sequence[TrialData]) -> dict[str, list[tuple[float, float]]]:
    """Trial name -> every rise's supported stance (seat-off to stand-to-sit onset) [s]."""
    return {
        tr.name: [
            (lo, hi) for _, lo, hi in rise_spans(tr.events, float(tr.table["time_s"].iloc[-1]))
        ]
        for tr in trials
    }


def foot_length_check(
    trials: Sequence[TrialData], foot_length_m: float, warnings: list[str]
) -> dict:
    """The toe-joint to ankle-centre distance of the sagittal tables (mean over trials) beside
    the configured l1: a wrong l1 moves every joint above the foot against the plates' COP
    (on opencap-s4, 0.17 m assumed against 0.134 m measured: about 9 N m per side at the
    ankle). Warns above ``FOOT_LENGTH_TOLERANCE``."""
    dists = [toe_ankle_distance_m(tr.table) for tr in trials]
    if not dists or None in dists or not np.isfinite(dists).all():
        return {"foot_length_markers_m": None}
    measured = float(np.mean(dists))
    lo, hi = FOOT_LENGTH_RANGE_M
    if not lo <= foot_length_m <= hi:
        warnings.append(
            f"--foot-length-m {foot_length_m:g} m is outside a person's toe-joint to ankle "
            f"range {lo:g}-{hi:g} m (a whole foot, heel to toe tip?): the markers give "
            f"{measured:.3f} m"
        )
    if abs(measured - foot_length_m) > FOOT_LENGTH_TOLERANCE * measured:
        warnings.append(
            f"--foot-length-m {foot_length_m:g} m differs from the markers' toe-to-ankle "
            f"distance {measured:.3f} m by {100 * (foot_length_m / measured - 1):+.0f} %: the "
            "model's joints above the foot sit off the plates' COP (set it to the measured one)"
        )
    return {"foot_length_markers_m": measured}


def identified_entries(
    table_model: FourLinkModel,
    trials: Sequence[TrialData],
    *,
    cutoff_hz: float,
    doc: dict,
    name: str,
) -> dict:
    """The model JSON entries of the identified body (written as body ``name``): the
    identified body where the plates allow it (segments, mass), else the de Leva table with
    the reason (docs/model.md)."""
    segments = [
        seg
        for tr in trials
        for seg in table_segments(tr.name, tr.table, tr.events, cutoff_hz=cutoff_hz)
    ]
    out: dict = {"body_requested": name, "mass_kg_configured": doc["mass_kg"]}
    if not segments:
        out["identification"] = {"used": False, "message": "no foot-plate data after a "
                                 "seat-off in any trial (no foot plate, or no rise found): "
                                 "the de Leva table is used"}  # fmt: skip
        out["warnings"] = [*doc["warnings"], out["identification"]["message"]]
        return out
    result = identify_subject(table_model, segments, cutoff_hz=cutoff_hz)
    ident = result.document
    if result.used:
        try:
            check_segments(result.model.segments, body=name)
        except BodyCheckError as exc:
            ident = {**ident, "used": False, "message": f"identified body rejected: {exc}"}
    out["identification"] = ident
    if not ident["used"]:
        out["warnings"] = [*doc["warnings"], f"body not identified ({ident['message']}): the "
                           "de Leva table is used"]  # fmt: skip
        return out
    model = replace(table_model, segments=replace(result.model.segments, body=name))
    out.update(model.to_json_dict())
    out["body"] = name
    return out


def subject_model(
    trials: list[TrialData],
    *,
    subject: str,
    height_m: float,
    mass_kg: float,
    settings: ModelSettings,
) -> BuiltModel:
    """The subject's model JSON contents and statistics (module docstring).

    Raises
    ------
    DataError : source "sagittal": the trials cannot make a subject model
    """
    s = settings
    recorded, arms_note = None, "not used: --arms-from-markers off"
    if s.arms_from_markers == "auto":
        recorded = recorded_arm_posture(trials, spans=stance_spans(trials))
        arms_note = NO_ARM_ANGLES
    try:
        result = build_subject_model(
            trials=trials,
            subject=subject,
            height_m=float(height_m),
            mass_kg=float(mass_kg),
            foot_length_m=s.foot_length_m,
            chair_height_m=s.chair_height_m,
            b_x_m=s.b_x_m,
            b_y_m=s.b_y_m,
            eta_seated=s.eta_seated,
            recorded_arms=recorded,
            arms_note=None if recorded is not None else arms_note,
            body=s.body,
            sex=s.sex,
            arms=s.arms,
        )
    except (ModelInputError, ValueError) as exc:
        raise DataError("sagittal", str(exc)) from None
    doc = dict(result.document)
    doc.update(foot_length_check(trials, s.foot_length_m, doc["warnings"]))
    if s.identified is not None:
        doc.update(
            identified_entries(
                result.model, trials, cutoff_hz=s.lowpass_hz, doc=doc, name=s.identified
            )
        )
    return BuiltModel(document=doc, stats=result.stats)
