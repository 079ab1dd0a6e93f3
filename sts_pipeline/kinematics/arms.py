"""The arms' sagittal posture relative to the HAT line, from shoulder, elbow and wrist markers.

The de Leva HAT (:mod:`sts_pipeline.model.bodies`) is composed with both arms in an
:class:`~sts_pipeline.model.bodies.ArmPosture`: the upper arm's (shoulder -> elbow) and the
forearm's (elbow -> wrist) directions in the HAT's frame, measured from the trunk's downward
direction (head -> hip), positive anterior: 0 hangs along the trunk, pi/2 points forward.
This module measures those two angles per frame where a trial's markers give the arm joints
(docs/sagittal.md, "Arm angles"):

- the arm joints come from the optional roles ``L_shoulder`` ... ``R_wrist`` of a
  marker-set map (:data:`~sts_pipeline.kinematics.markerset.ARM_ROLES`; the shipped maps
  give Plug-in Gait's LSHO/LELB/LWRA+LWRB and the OpenCap lab and augmented markers);
- points are projected on the sagittal plane (K0), the HAT line is the model's hip -> head
  line in K0, and each side's segment direction is expressed in the HAT frame
  (along the line, across it positive anterior);
- left and right are averaged as unit vectors (a circular mean, so that no angle wraps), a
  side whose markers are missing in a frame leaves the other side alone.

Data in, data out: marker tables and K0 points, no paths.

References
----------
de Leva, P. (1996). J. Biomech. 29(9), 1223-1230 (the arm segments' end points: SJC, EJC,
WJC). Thesis 3.2.1 (left and right averaged into one sagittal chain).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from sts_pipeline.kinematics.joint_centres import MarkerTable
from sts_pipeline.kinematics.markerset import (
    ARM_JOINTS,
    ARM_ROLES,
    MarkerSet,
    resolve_marker_set,
    static_table,
)
from sts_pipeline.model.bodies import ARM_COLUMNS


@dataclass(frozen=True)
class ArmPoints:
    """Lab-frame arm joints of the sides whose three joints a map gives.

    Attributes
    ----------
    sides : side (``L``, ``R``) -> joint (``shoulder``, ``elbow``, ``wrist``) -> (n, 3) [m]
    methods : role -> how it was obtained (``unavailable: ...`` for the missing ones)
    marker_set : the label of the map that gave them
    """

    sides: Mapping[str, Mapping[str, np.ndarray]]
    methods: Mapping[str, str]
    marker_set: str


def arm_points(
    markers,
    marker_sets: Sequence[MarkerSet],
    *,
    static=None,
    subject_data: Mapping | None = None,
    height_m: float | None = None,
) -> ArmPoints | None:
    """The arm joints from the first map whose arm roles give one whole side.

    Parameters
    ----------
    markers : the dynamic trial's ingest marker table (lab frame, m)
    marker_sets : maps to try in turn (those without arm roles are skipped)
    static : the static trial's ingest table (for roles carried by a segment), or None
    subject_data, height_m : as for :func:`~sts_pipeline.kinematics.markerset.resolve_marker_set`

    Returns
    -------
    ArmPoints, or None where no map gives shoulder, elbow and wrist of either side.
    """
    table = MarkerTable(markers)
    for ms in marker_sets:
        roles = {r: ms.roles[r] for r in ARM_ROLES if r in ms.roles}
        if not roles:
            continue
        res = resolve_marker_set(
            replace(ms, roles=roles),
            table,
            static=static_table(static),
            subject_data=subject_data,
            height_m=height_m,
        )
        sides = {
            s: {j: res.points[f"{s}_{j}"] for j in ARM_JOINTS}
            for s in "LR"
            if all(f"{s}_{j}" in res.points for j in ARM_JOINTS)
        }
        if sides:
            return ArmPoints(sides=sides, methods=dict(res.methods), marker_set=ms.label())
    return None


def _hat_frame(hip: np.ndarray, head: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors along the HAT line (hip -> head) and across it (anterior when upright)."""
    d = head - hip
    with np.errstate(invalid="ignore", divide="ignore"):
        u = d / np.linalg.norm(d, axis=-1, keepdims=True)
    # w = (u_y, -u_x): (1, 0) for an upright link, as SegmentTable.com_perp_m
    w = np.stack([u[:, 1], -u[:, 0]], axis=-1)
    return u, w


def _direction(u, w, a, b) -> np.ndarray:
    """Unit (cos, sin) of the angle of a -> b from the HAT's downward line, (n, 2)."""
    d = b - a
    c = -np.sum(d * u, axis=-1)
    s = np.sum(d * w, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.hypot(c, s)
        return np.stack([c / n, s / n], axis=-1)


def arm_angles(
    *,
    hip: np.ndarray,
    head: np.ndarray,
    sides: Mapping[str, Mapping[str, np.ndarray]],
) -> tuple[np.ndarray, np.ndarray]:
    """Upper-arm and forearm angles relative to the HAT line, L/R averaged, (n,) each [rad].

    Parameters
    ----------
    hip, head : the HAT line's lower and upper ends in K0, shape (n, 2) [m]
    sides : side -> ``shoulder``, ``elbow``, ``wrist`` in K0, shape (n, 2) each [m]

    Returns
    -------
    (upper_arm_rel_rad, forearm_rel_rad): the angles of shoulder -> elbow and elbow -> wrist
    from the trunk's downward direction, positive anterior (``ArmPosture``'s convention), in
    (-pi, pi]; the circular mean of the sides available in each frame, NaN where none is.
    """
    u, w = _hat_frame(np.asarray(hip, float), np.asarray(head, float))
    out = []
    for a, b in (("shoulder", "elbow"), ("elbow", "wrist")):
        dirs = np.stack([_direction(u, w, np.asarray(p[a], float), np.asarray(p[b], float))
                         for p in sides.values()])  # fmt: skip
        ok = np.all(np.isfinite(dirs), axis=-1)
        total = np.where(ok[..., None], dirs, 0.0).sum(axis=0)
        angle = np.arctan2(total[:, 1], total[:, 0])
        out.append(np.where(ok.any(axis=0), angle, np.nan))
    return out[0], out[1]


def arm_columns(
    markers,
    marker_sets: Sequence[MarkerSet],
    *,
    project,
    keep: slice,
    hip: np.ndarray,
    head: np.ndarray,
    static=None,
    subject_data: Mapping | None = None,
    height_m: float | None = None,
) -> tuple[dict[str, np.ndarray], dict]:
    """The sagittal table's arm columns and the events' ``arm_angles`` entry of one trial.

    Parameters
    ----------
    markers : the dynamic trial's ingest marker table (lab frame, m)
    marker_sets : maps to try in turn (:func:`arm_points`)
    project : lab (..., 3) -> K0 (..., 2) [m] (``SagittalFrame.project``)
    keep : the frames of the sagittal table (rows of ``markers``)
    hip, head : the HAT line's ends in K0 over those frames, shape (n, 2) [m]
    static, subject_data, height_m : as for :func:`arm_points`

    Returns
    -------
    (columns, document): ``{}`` and ``{"available": False, ...}`` without arm markers; else
    :data:`ARM_COLUMNS` -> (n,) [rad] and the sides, methods and map used.
    """
    points = arm_points(markers, marker_sets, static=static, subject_data=subject_data,
                        height_m=height_m)  # fmt: skip
    if points is None:
        tried = [ms.label() for ms in marker_sets if any(r in ms.roles for r in ARM_ROLES)]
        return {}, {
            "available": False,
            "message": "no shoulder, elbow and wrist of either side in "
            + (", ".join(tried) if tried else "any marker-set map with arm roles"),
        }
    sides = {s: {j: project(p[keep]) for j, p in side.items()} for s, side in points.sides.items()}
    upper, fore = arm_angles(hip=hip, head=head, sides=sides)
    doc = {
        "available": True,
        "sides": sorted(points.sides),
        "marker_set": points.marker_set,
        "methods": {r.replace("_", " ", 1): m for r, m in points.methods.items()},
        "frames_without_angles": int(np.sum(~np.isfinite(upper) | ~np.isfinite(fore))),
        "convention": "shoulder -> elbow and elbow -> wrist from the HAT's downward line "
        "(head -> hip), positive anterior, sagittal projection, L/R circular mean",
    }
    return dict(zip(ARM_COLUMNS, (upper, fore), strict=True)), doc
