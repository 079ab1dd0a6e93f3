"""Sagittal projection of one trial: the plane, the floor, link angles and plate forces in K0.

:func:`sagittal_trial` takes the ingest tables of one trial (lab frame, SI) and
returns the sagittal table and the events document of ``sts sagittal``
(docs/contracts.md "sagittal"):

- the L/R-mean toe, ankle, knee, hip and head points in the sagittal base frame
  K0 (x forward, y up, origin at the toe joint on the floor; thesis 3.2.1),
  frame-by-frame shank/thigh lengths and ankle height;
- the link angles phi1..phi4 (phi1 from the ankle height, eq. 3.1) with
  quintic-spline rates and accelerations (thesis 3.2.2);
- the chair and foot-plate reactions on the body in K0 at the marker rate, the
  chair COP also moved to the seat surface (thesis 3.2.3);
- the rises of :mod:`sts_pipeline.kinematics.events`;
- where the markers give shoulder, elbow and wrist, the arms' angles relative to the HAT
  line (optional columns, :mod:`sts_pipeline.kinematics.arms`).

Joint centres come from :mod:`sts_pipeline.kinematics.joint_centres`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from sts_pipeline.kinematics import SagittalError, body_load
from sts_pipeline.kinematics.arms import arm_columns
from sts_pipeline.kinematics.axes import parse_axis
from sts_pipeline.kinematics.events import (
    detect_rises,
    seat_off_threshold_doc,
    select_rise,
    whole_body_com,
)
from sts_pipeline.kinematics.joint_centres import (
    MARKER_RADIUS_M,
    MarkerError,
    MarkerTable,
    head_point,
    joint_centres,
)
from sts_pipeline.kinematics.markerset import (
    MarkerSet,
    joint_centres_from_map,
    joint_separation,
    static_length_check,
    static_table,
)
from sts_pipeline.kinematics.plates import (
    PlateSagittal,
    cop_off_foot_warnings,
    hidden_load,
    missing_force_warnings,
    plate_sagittal,
    seat_cop,
    static_fit_warnings,
)
from sts_pipeline.kinematics.settings import SagittalOptions
from sts_pipeline.signal import quintic_derivatives
from sts_pipeline.thesis_values import thesis_value_warnings

G = 9.81  # [m/s^2], as in the model core
JOINTS = ("toe", "ankle", "knee", "hip", "head")
FOOT_MARKERS = ("HEE", "TOE", "_calc", "_toe", "_5meta", "ANK", "_ankle")


# --------------------------------------------------------------------------- lab frame


@dataclass(frozen=True)
class SagittalFrame:
    """The sagittal plane of a trial in lab coordinates.

    Attributes
    ----------
    forward, vertical : unit 3-vectors (K0 x and y axes in the lab)
    x0_m : lab coordinate along ``forward`` of the K0 origin (trial-mean toe joint)
    floor_m : lab coordinate along ``vertical`` of the floor (K0 y = 0)
    floor_method : how the floor was found
    """

    forward: np.ndarray
    vertical: np.ndarray
    x0_m: float
    floor_m: float
    floor_method: str

    def project(self, p: np.ndarray) -> np.ndarray:
        """Lab points (..., 3) -> K0 (x, y), (..., 2) [m]."""
        return np.stack([p @ self.forward - self.x0_m, p @ self.vertical - self.floor_m], axis=-1)


def resolve_axes(lab_frame: dict, forward_axis: str = "auto") -> tuple[np.ndarray, np.ndarray]:
    """Vertical and forward unit vectors from meta.json's ``lab_frame`` (or an override).

    Raises
    ------
    SagittalError if the forward axis is missing, not a unit vector or not horizontal.
    """
    lab_frame = lab_frame or {}
    try:
        v = np.asarray(lab_frame["vertical_axis"], dtype=float).reshape(3)
    except (KeyError, TypeError, ValueError):
        raise SagittalError("meta.json lab_frame has no usable vertical_axis") from None
    if forward_axis == "auto":
        f = lab_frame.get("forward_axis")
        if f is None:
            raise SagittalError(
                "forward axis unresolved (meta.json lab_frame.forward_axis is null); "
                "pass --forward-axis"
            )
        f = np.asarray(f, dtype=float).reshape(3)
    else:
        f = parse_axis(forward_axis)
    if not (np.isfinite(v).all() and np.isfinite(f).all()):
        raise SagittalError("lab frame axes are not finite")
    v = v / np.linalg.norm(v)
    f = f - (f @ v) * v if abs(f @ v) < 0.1 else None
    if f is None:
        raise SagittalError(
            f"forward axis {forward_axis} is not horizontal (vertical axis {v.round(3).tolist()})"
        )
    return v, f / np.linalg.norm(f)


def floor_height(
    *,
    markers: MarkerTable,
    vertical: np.ndarray,
    plate: dict | None,
    foot_markers: tuple[str, ...] | None = None,
) -> tuple[float, str]:
    """The floor's coordinate along ``vertical`` [m] and how it was found.

    From the foot plate's surface (mean of its corners) when there is one,
    else the lowest foot marker (1st percentile over the trial) minus one
    marker radius (``MARKER_RADIUS_M``); the foot markers are ``foot_markers`` (a
    marker-set map's) or those whose names end as in ``FOOT_MARKERS``.
    """
    if plate is not None and plate.get("corners_m") is not None:
        corners = np.asarray(plate["corners_m"], dtype=float).reshape(-1, 3)
        return float(np.mean(corners @ vertical)), f"surface of plate {plate.get('index')}"
    heights = []
    used = []
    if foot_markers is not None:
        candidates = [n for f in foot_markers if (n := markers.find(f)) is not None]
    else:
        candidates = [
            n for n in markers.names() if any(n.upper().endswith(s.upper()) for s in FOOT_MARKERS)
        ]
    for name in candidates:
        h = markers.get(name) @ vertical
        if np.isfinite(h).any():
            heights.append(np.nanpercentile(h, 1))
            used.append(name)
    if not heights:
        raise SagittalError("no foot markers to find the floor (and no foot plate)")
    lowest = int(np.argmin(heights))
    return (
        float(heights[lowest] - MARKER_RADIUS_M),
        f"lowest foot marker {used[lowest]} (1st percentile) minus {MARKER_RADIUS_M} m",
    )


# --------------------------------------------------------------------------- angles


def link_angle(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Absolute link angle from the downward vertical, CCW positive, (n,) [rad].

    phi = atan2(dx, -dy) of the vector from the lower to the upper joint (so that
    upper = lower + l (sin phi, -cos phi)), unwrapped and shifted by 2 pi k so that
    its trial mean lies within pi of pi (standing ~ pi).
    """
    d = upper - lower
    phi = np.unwrap(np.arctan2(d[:, 0], -d[:, 1]))
    k = np.round((np.pi - np.mean(phi)) / (2 * np.pi))
    return phi + 2 * np.pi * k


def foot_angle(ankle_height_m: np.ndarray, foot_length_m: float) -> np.ndarray:
    """phi1 from the ankle height, thesis eq. (3.1): 3/2 pi - arcsin(a / l1), [rad].

    Raises
    ------
    SagittalError if the ankle is higher than the foot length (wrong foot length).
    """
    a = np.asarray(ankle_height_m, dtype=float)
    if np.nanmax(a) > foot_length_m:
        raise SagittalError(
            f"ankle height up to {np.nanmax(a):.4f} m exceeds the foot length "
            f"{foot_length_m:.4f} m (eq. 3.1 undefined): check --foot-length-m"
        )
    return 1.5 * np.pi - np.arcsin(np.clip(a / foot_length_m, 0.0, 1.0))


#: The toe-joint to ankle distances l1 of people, small children to tall adults [m]: a value
#: outside is a unit or marker mistake (0.26 m is a whole foot, heel to toe tip).
FOOT_LENGTH_RANGE_M = (0.07, 0.20)


def toe_ankle_distance_m(table: pd.DataFrame) -> float | None:
    """The mean toe-joint to ankle-centre distance of a sagittal table (the measured l1) [m],
    or None when the table lacks the points or they are never finite."""
    cols = ("toe_x_m", "toe_y_m", "ankle_x_m", "ankle_y_m")
    if not set(cols) <= set(table.columns):
        return None
    d = np.hypot(table["ankle_x_m"] - table["toe_x_m"], table["ankle_y_m"] - table["toe_y_m"])
    d = d[np.isfinite(d)]
    return float(np.mean(d)) if len(d) else None


def _plate_body(
    t: np.ndarray,
    *,
    feet: PlateSagittal,
    chair: PlateSagittal | None,
    com_y: np.ndarray,
    rate_hz: float,
    detection,
    forces: pd.DataFrame,
    feet_ids: tuple[int, ...],
    static_meta: dict | None,
    given_kg: float | None,
    rise_args: dict,
    threshold_pct: float,
) -> tuple:
    """Body mass from the plates and, without a chair plate, seat-off from the foot plates.

    Returns (detection, body_mass_check, seat force at the kinematic seat-off per rise or
    None). The mass: the static trial's plates when its force file is given, else the
    regression of the clip's vertical plate load on the centre-of-mass acceleration
    (:mod:`sts_pipeline.kinematics.body_load`) over each rise's span from seat-off + 0.05 s
    to the stand-to-sit onset (or the clip end); the clip's estimate is always reported
    beside it. Seat-off from the plates needs a mass: the static one, else the given one
    (else the standing spans' regression) for a first pass, then the clip's regression.
    """
    a_y = body_load.com_vertical_acceleration(t, com_y, rate_hz)
    fy = feet.fy + (chair.fy if chair is not None else 0.0)
    load = body_load.foot_load(fy, rate_hz)
    valid = np.isfinite(fy) & ~hidden_load(forces, feet_ids, t, rate_hz)

    def windows(det, margin):
        spans = []
        for r in det.rises:
            end = r.sit_down_s if r.sit_down_s is not None else float(t[-1]) - 0.1
            lo = r.seat_off_s + margin if margin is not None else r.standing_s
            if lo is not None:
                spans.append((lo, end))
        return spans

    def regress(det, margin):
        return body_load.regress_body_mass(
            t, load, a_y, windows_s=windows(det, margin), valid=valid
        )

    static = body_load.static_body_mass(static_meta, feet_ids)
    seat_plates = chair is None
    kinematic = detection
    if seat_plates:
        first = static.mass_kg or given_kg or regress(detection, None).mass_kg
        if first is not None:

            def redetect(m):
                seat = body_load.inferred_seat_force(mass_kg=m, a_y=a_y, fy_feet_n=load)
                return detect_rises(t, seat_force_n=seat, weight_n=m * G, **rise_args), seat

            detection, seat = redetect(first)
            clip = regress(detection, body_load.SEAT_OFF_MARGIN_S)
            seat_mass = first
            if static.mass_kg is None and clip.mass_kg is not None:
                seat_mass = clip.mass_kg
                detection, seat = redetect(seat_mass)
                clip = regress(detection, body_load.SEAT_OFF_MARGIN_S)
        else:
            clip = regress(detection, None)
            seat_mass, seat = None, None
    else:
        clip = regress(detection, body_load.SEAT_OFF_MARGIN_S)
        seat_mass, seat = None, None
    chosen = static if static.mass_kg is not None else clip
    plates_kg = chosen.mass_kg
    diff = (
        None if given_kg is None or plates_kg is None else 100.0 * (plates_kg - given_kg) / given_kg
    )
    plates = f"foot plate{'s' if len(feet_ids) > 1 else ''} {', '.join(map(str, feet_ids))}"
    reasons = [f"{plates} present but {clip.reason}"] if clip.reason else []
    if static.reason and static.reason != "no static force file":
        reasons.append(f"static trial: {static.reason}")
    span = [w for w in chosen.windows_s] or [(float("nan"), float("nan"))]
    check = {
        "given_kg": given_kg,
        "plates_kg": plates_kg,
        "plates_se_kg": chosen.se_kg,
        "source": "static_trial" if chosen is static else "clip",
        "difference_pct": diff,
        "threshold_pct": threshold_pct,
        "warning": bool(diff is not None and abs(diff) > threshold_pct),
        "window_s": [float(min(w[0] for w in span)), float(max(w[1] for w in span))],
        "method": chosen.method,
        "clip": clip.to_json(),
        "static": static.to_json() if static.reason != "no static force file" else None,
        "excluded_hidden_load_frames": int((~valid & np.isfinite(fy)).sum()),
        "seat_weight_N": None if seat_mass is None else float(seat_mass * G),
        "reason": None if plates_kg is not None else "; ".join(reasons),
    }
    seat_at = None
    if seat is not None:
        seat_at = []
        for r in kinematic.rises:
            s_k = float(np.interp(r.seat_off_s, t, seat))
            seat_at.append(
                {
                    "seat_off_s": r.seat_off_s,
                    "seat_force_N": s_k,
                    "seat_force_bw": s_k / (seat_mass * G),
                }
            )
    return detection, check, seat_at


def _chair_at_kinematic(
    t: np.ndarray, chair: PlateSagittal, detection, rise_args: dict, weight_n: float
) -> list[dict] | None:
    """The kinematic seat-off of every rise of a chair-plate trial (the rule a trial
    without force plates gets, ``rise_args``' ``kinematic_rule``) and the chair's vertical
    load above its unloaded baseline there, as ``_plate_body`` records it for a foot-plate
    trial (the events' ``seat_off_threshold.kinematic_seat_off``): one seat-off definition
    for comparing trials recorded with and without a chair plate. The recorded seat-off
    stays the chair force's. None when the rises do not pair up (never on the same windows).
    """
    kinematic = detect_rises(t, **rise_args)
    offs = detection.chair_seat_offs
    if len(kinematic.rises) != len(offs):
        return None
    out = []
    for r, so in zip(kinematic.rises, offs, strict=True):
        load = float(np.interp(r.seat_off_s, chair.t_analog, chair.fy_analog)) - so.baseline_n
        out.append(
            {"seat_off_s": r.seat_off_s, "seat_force_N": load, "seat_force_bw": load / weight_n}
        )
    return out


@dataclass(frozen=True)
class SagittalResult:
    """Output of ``sagittal_trial``: the table and the events document (without provenance)."""

    table: pd.DataFrame
    events: dict
    warnings: tuple[str, ...] = field(default_factory=tuple)


def _plate_ids(plate: int | Sequence[int] | None) -> tuple[int, ...]:
    if plate is None:
        return ()
    return (int(plate),) if isinstance(plate, int | np.integer) else tuple(int(p) for p in plate)


def _plate_json(ids: tuple[int, ...]) -> int | list[int] | None:
    """A plate role in the events JSON: null, one index, or the list of summed plates."""
    return None if not ids else (ids[0] if len(ids) == 1 else list(ids))


def _trim_invalid(points: dict[str, np.ndarray], t: np.ndarray) -> tuple[slice, list[str]]:
    """Frames where every joint centre is finite; only leading/trailing frames may drop."""
    ok = np.ones(len(t), dtype=bool)
    for p in points.values():
        ok &= np.isfinite(p).all(axis=-1)
    if not ok.any():
        raise MarkerError("no frame has all joint centres")
    i0, i1 = int(np.argmax(ok)), len(ok) - int(np.argmax(ok[::-1]))
    bad_inside = ~ok[i0:i1]
    if bad_inside.any():
        j = i0 + int(np.argmax(bad_inside))
        names = [n for n, p in points.items() if not np.isfinite(p[j]).all()]
        raise SagittalError(
            f"joint centre(s) {', '.join(names)} missing at t = {t[j]:.3f} s "
            "(an unfilled gap; raise ingest --max-gap-s or fix the markers)"
        )
    warns = []
    if i0 > 0 or i1 < len(ok):
        warns.append(
            f"frames without all joint centres dropped at the clip ends: "
            f"{i0} leading, {len(ok) - i1} trailing"
        )
    return slice(i0, i1), warns


def sagittal_trial(
    *,
    markers: pd.DataFrame,
    forces: pd.DataFrame | None,
    meta: dict,
    options: SagittalOptions,
    marker_set: MarkerSet | None = None,
    static: pd.DataFrame | None = None,
    arm_marker_sets: Sequence[MarkerSet] = (),
) -> SagittalResult:
    """Project one ingested trial onto the sagittal plane and find its rises.

    Parameters
    ----------
    markers, forces : ingest tables (lab frame, SI; docs/contracts.md "ingest")
    meta : ingest meta.json contents
    options : stage options
    marker_set : the lab's marker-set map, or None for the built-in name matching of
        :mod:`~sts_pipeline.kinematics.joint_centres`
    static : the static trial's mean pose (ingest ``static.parquet``), or None
    arm_marker_sets : further maps whose arm roles are tried after ``marker_set``'s for the
        optional arm-angle columns (:mod:`~sts_pipeline.kinematics.arms`)

    Returns
    -------
    SagittalResult

    Raises
    ------
    SagittalError, MarkerError for unsuitable input.
    """
    warnings: list[str] = []
    opt = options
    subject_data = meta.get("subject_data") or {}
    height = opt.height_m if opt.height_m is not None else subject_data.get("height_m")
    file_height = subject_data.get("height_m")
    if opt.height_m is not None and file_height and abs(file_height - opt.height_m) > 0.02 * height:
        warnings.append(
            f"body height {opt.height_m:.3f} m given but the recording says {file_height:.3f} m: "
            "the given height is used"
        )
    warnings += thesis_value_warnings({"chair_height_m": opt.chair_height_m})
    mass = opt.body_mass_kg if opt.body_mass_kg is not None else subject_data.get("body_mass_kg")
    rate_m = float(meta.get("marker_rate_hz") or 1.0 / np.median(np.diff(markers["time_s"])))
    vertical, forward = resolve_axes(meta.get("lab_frame"), opt.forward_axis)

    # --- joint centres, lab frame
    if marker_set is not None:
        jc, head = joint_centres_from_map(
            marker_set, markers, static=static, subject_data=subject_data, height_m=height
        )
        hip3 = jc.mean("hip")
        warnings += static_fit_warnings(jc.static_fit)
    else:
        if static_table(static) is not None:
            warnings.append(
                "a static trial is given without a marker-set map: its pose serves "
                "the arm angles only, not the joint centres (sts sagittal picks the "
                "shipped map that fits it, or names what each map misses)"
            )
        jc = joint_centres(markers, subject_data=subject_data, height_m=height)
        hip3 = jc.mean("hip")
        head = head_point(markers, hip=hip3, height_m=height)
    if head.kind == "hedo":
        head3 = head.position - opt.head_offset_m * (
            (head.position - hip3) / np.linalg.norm(head.position - hip3, axis=-1, keepdims=True)
        )
        head_method = f"{head.method} moved {opt.head_offset_m} m toward the hip"
        warnings += thesis_value_warnings({"head_offset_m": opt.head_offset_m})
    else:
        head3 = head.position
        head_method = head.method
        warnings.append(f"no HEDO: head point = {head.method}; --head-offset-m not applied")
    t_all = markers["time_s"].to_numpy(float)
    points3 = {
        "L toe": jc.left["toe"],
        "R toe": jc.right["toe"],
        "L ankle": jc.left["ankle"],
        "R ankle": jc.right["ankle"],
        "L knee": jc.left["knee"],
        "R knee": jc.right["knee"],
        "L hip": jc.left["hip"],
        "R hip": jc.right["hip"],
        "head": head3,
    }
    keep, w = _trim_invalid(points3, t_all)
    warnings += w
    length_check: dict = {}
    if marker_set is not None:
        length_check, w = static_length_check(
            marker_set, static, jc, keep, subject_data=subject_data, height_m=height
        )
        warnings += w
    separation = joint_separation(jc, keep)
    t = t_all[keep]

    def lr(j):
        return jc.mean(j)[keep]

    toe3, ankle3, knee3, hip3 = lr("toe"), lr("ankle"), lr("knee"), hip3[keep]
    head3 = head3[keep]

    # --- forward axis against the anatomy: toes anterior of the ankles
    fwd_toe = float(np.mean((toe3 - ankle3) @ forward))
    if fwd_toe <= 0:
        raise SagittalError(
            f"forward axis {np.round(forward, 3).tolist()} contradicts the feet "
            f"(toes {abs(fwd_toe):.3f} m behind the ankles): the facing direction "
            "cannot be resolved; pass --forward-axis"
        )

    # --- K0: origin at the trial-mean toe joint, y = 0 at the floor
    plates = {p.get("index"): p for p in meta.get("plates") or []}
    chair_ids = _plate_ids(opt.chair_plate)
    feet_ids = _plate_ids(opt.feet_plate)
    feet_meta = [plates.get(p) for p in feet_ids] if feet_ids else None
    floor, floor_method = floor_height(
        markers=MarkerTable(markers.iloc[keep]),
        vertical=vertical,
        plate=feet_meta[0] if feet_meta else None,
        foot_markers=None if marker_set is None else marker_set.foot_markers or None,
    )
    frame = SagittalFrame(
        forward=forward,
        vertical=vertical,
        x0_m=float(np.mean(toe3 @ forward)),
        floor_m=floor,
        floor_method=floor_method,
    )
    P = {
        "toe": frame.project(toe3),
        "ankle": frame.project(ankle3),
        "knee": frame.project(knee3),
        "hip": frame.project(hip3),
        "head": frame.project(head3),
    }
    # the model's toe joint is the pivot on the floor (thesis fig. 3.3)
    P["toe"][:, 1] = 0.0

    def end(joint: str, link: str) -> np.ndarray:
        """K0 position of a joint as the end of a link: the link's own copy when the map
        carries the joint per link (markerset.LINKS_AT), else the chain's joint point."""
        if not jc.copies:
            return P[joint]
        return frame.project(jc.end_mean(joint, link)[keep])

    # --- lengths (3-D, per side, then L/R mean; each link between its own ends) and ankle height
    def dist(a, b):
        return np.linalg.norm(a[keep] - b[keep], axis=-1)

    shank = 0.5 * sum(dist(jc.end(s, "knee", "shank"), jc.end(s, "ankle", "shank")) for s in "LR")
    thigh = 0.5 * sum(dist(jc.end(s, "hip", "thigh"), jc.end(s, "knee", "thigh")) for s in "LR")
    ankle_h = end("ankle", "foot")[:, 1]
    if np.nanmin(ankle_h) < 0:
        warnings.append(
            f"ankle below the floor (min {np.nanmin(ankle_h):.4f} m): clipped to 0 in eq. 3.1"
        )

    # --- link angles and their quintic-spline derivatives (thesis 3.2.2)
    phi = np.column_stack(
        [
            foot_angle(ankle_h, opt.foot_length_m),
            link_angle(end("ankle", "shank"), end("knee", "shank")),
            link_angle(end("knee", "thigh"), end("hip", "thigh")),
            link_angle(end("hip", "trunk"), P["head"]),
        ]
    )
    dphi = np.empty_like(phi)
    ddphi = np.empty_like(phi)
    for i in range(4):
        dphi[:, i], ddphi[:, i] = quintic_derivatives(t, phi[:, i])

    table = {"time_s": t}
    for j in JOINTS:
        table[f"{j}_x_m"] = P[j][:, 0]
        table[f"{j}_y_m"] = P[j][:, 1]
    table["shank_length_m"] = shank
    table["thigh_length_m"] = thigh
    table["ankle_height_m"] = ankle_h
    for i in range(4):
        table[f"phi{i + 1}_rad"] = phi[:, i]
    for i in range(4):
        table[f"dphi{i + 1}_rad_s"] = dphi[:, i]
    for i in range(4):
        table[f"ddphi{i + 1}_rad_s2"] = ddphi[:, i]
    arm_sets = ([marker_set] if marker_set is not None else []) + list(arm_marker_sets)
    arms, arms_doc = arm_columns(markers, arm_sets, project=frame.project, keep=keep,
                                 hip=P["hip"], head=P["head"], static=static,
                                 subject_data=subject_data, height_m=height)  # fmt: skip
    table.update(arms)

    # --- forces
    chair = feet = None
    has_forces = forces is not None and len(forces.columns) > 1
    if opt.chair_plate is not None:
        if not has_forces:
            raise SagittalError(
                f"--chair-plate {opt.chair_plate} but forces.parquet has no force plates"
            )
        chair = plate_sagittal(
            forces,
            plate=chair_ids,
            frame=frame,
            plate_meta=[plates.get(p) for p in chair_ids],
            t_m=t,
            rate_m=rate_m,
        )
        table["chair_Fx_N"] = chair.fx
        table["chair_Fy_N"] = chair.fy
        table["chair_COPx_m"] = chair.cop_x
        s = opt.chair_height_m - chair.surface_y
        table["chair_seat_COPx_m"] = seat_cop(chair.cop_x, chair.fx, chair.fy, s)
    if opt.feet_plate is not None:
        if not has_forces:
            raise SagittalError(f"--feet-plate {opt.feet_plate} but forces.parquet has no plates")
        feet = plate_sagittal(
            forces,
            plate=feet_ids,
            frame=frame,
            plate_meta=feet_meta,
            t_m=t,
            rate_m=rate_m,
        )
        table["feet_Fx_N"] = feet.fx
        table["feet_Fy_N"] = feet.fy
        table["feet_COPx_m"] = feet.cop_x
        # moment about K0's z axis (x forward cross y up) through the origin, CCW +
        table["feet_Mz_Nm"] = feet.cop_x * feet.fy - feet.surface_y * feet.fx
        side_x = {
            (side, j): frame.project(getattr(jc, side)[j][keep])[:, 0]
            for side in ("left", "right")
            for j in ("toe", "ankle")
        }
        per_plate = [
            feet
            if len(feet_ids) == 1
            else plate_sagittal(forces, plate=p, frame=frame, plate_meta=m, t_m=t, rate_m=rate_m)
            for p, m in zip(feet_ids, feet_meta, strict=True)
        ]
        warnings.extend(
            cop_off_foot_warnings(
                feet_ids,
                per_plate,
                heel_x=np.fmin(side_x["left", "ankle"], side_x["right", "ankle"]),
                toe_x=np.fmax(side_x["left", "toe"], side_x["right", "toe"]),
                weight_n=None if mass is None else float(mass) * G,
            )
        )
    for what, ids, ps in (("chair", chair_ids, chair), ("feet", feet_ids, feet)):
        if ps is not None:
            warnings.extend(missing_force_warnings(what, ids, t, ps.fy))

    # --- rises (seat-off from the chair plate, else the foot plates, else the kinematics)
    weight = float(mass) * G if chair is not None and mass is not None else None
    com = whole_body_com(np.stack([P[j] for j in JOINTS], axis=1))
    rise_args = dict(
        hip_y=P["hip"][:, 1],
        phi4=phi[:, 3],
        rate_hz=rate_m,
        threshold_bw=opt.seat_off_threshold_bw,
        com_x=com[:, 0],
        kinematic_rule=opt.kinematic_seat_off,
    )
    detection = detect_rises(
        t,
        chair_t_s=None if chair is None else chair.t_analog,
        chair_fy_n=None if chair is None else chair.fy_analog,
        weight_n=weight,
        **rise_args,
    )
    mass_check = None
    seat_at_kinematic = None
    if feet is not None:
        body = _plate_body(
            t,
            feet=feet,
            chair=chair,
            com_y=com[:, 1],
            rate_hz=rate_m,
            detection=detection,
            forces=forces,
            feet_ids=feet_ids,
            static_meta=meta.get("static"),
            given_kg=None if mass is None else float(mass),
            rise_args=rise_args,
            threshold_pct=opt.mass_check_pct,
        )
        detection, mass_check, seat_at_kinematic = body
        if mass_check["plates_kg"] is None:
            warnings.append(f"body mass not checked against the plates: {mass_check['reason']}")
        elif mass_check["warning"]:
            warnings.append(
                f"body mass {mass_check['given_kg']:.1f} kg but the plates imply "
                f"{mass_check['plates_kg']:.1f} kg ({mass_check['source']}; "
                f"{mass_check['difference_pct']:+.1f} %, over {opt.mass_check_pct:g} %)"
            )
    rises = detection.rises
    selected, selection_warning = select_rise(rises, opt.rise)
    if selection_warning is not None:
        warnings.append(selection_warning)
    threshold_doc = seat_off_threshold_doc(
        detection,
        threshold_bw=opt.seat_off_threshold_bw,
        weight_n=weight if detection.method != "foot_plates" else mass_check["seat_weight_N"],
    )
    if chair is not None:
        seat_at_kinematic = _chair_at_kinematic(t, chair, detection, rise_args, weight)
    if seat_at_kinematic is not None:
        threshold_doc["kinematic_seat_off"] = seat_at_kinematic

    events = {
        "subject": meta.get("subject"),
        "trial": meta.get("trial"),
        "rises": [r.to_json() for r in rises],
        "selected_rise": selected,
        "seat_off_s": rises[selected].seat_off_s,
        "sit_down_s": rises[selected].sit_down_s,
        "seat_on_s": rises[selected].seat_on_s,
        "seat_off_method": detection.method,
        "seat_off_threshold": threshold_doc,
        "lab_frame": meta.get("lab_frame"),
        "forward_axis_used": forward.tolist(),
        "vertical_axis_used": vertical.tolist(),
        "floor": {"height_along_vertical_m": floor, "method": floor_method},
        "origin_forward_m": frame.x0_m,
        "body_mass_kg": None if mass is None else float(mass),
        "body_mass_check": mass_check,
        "height_m": height,
        "foot_length_m": opt.foot_length_m,
        "head_offset_m": opt.head_offset_m,
        "chair_height_m": opt.chair_height_m,
        "chair_plate": _plate_json(chair_ids),
        "feet_plate": _plate_json(feet_ids),
        "marker_rate_hz": rate_m,
        "joint_centres": {**jc.methods, "head": head_method},
        "static_fit": jc.static_fit,
        **({"static_lengths": length_check} if length_check else {}),
        **({"joint_separation": separation} if separation else {}),
        "arm_angles": arms_doc,
        "warnings": warnings,
    }
    return SagittalResult(table=pd.DataFrame(table), events=events, warnings=tuple(warnings))
