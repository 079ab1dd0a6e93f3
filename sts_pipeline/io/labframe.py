"""Detect a recording's lab frame from the data: vertical axis and forward direction.

Never assumes a lab convention (Vicon Z-up, OpenSim Y-up...).

Vertical (snapped to the nearest coordinate axis, which a levelled lab has):
the mean vector from the foot markers (toe, heel, ankle, calcaneus,
metatarsal, ankle joint centre) to the upper-body markers (head, C7,
shoulders, sternum, ASIS/PSIS, hip joint centres), over all markers and
frames, divided per axis by the spread of the foot markers along that axis
(feet are long and wide but flat); the best axis must score twice the next
and the upper body be at least 0.2 m above the feet. Without such markers,
the plates decide: the axis of the plate normals, pointing from the plate
surfaces to the marker centroid. When both markers and loaded plates exist,
the axis along which the plate forces act must agree with the marker answer
(cross-check).

Forward (direction the body faces): ``forward = left x up`` where *left* is
the horizontal part of the mean ``L* - R*`` vector over left/right marker
pairs (``LASI``/``RASI``, ``L_knee``/``r_knee``, ``L.ASIS``/``r.ASIS``...), with its
sign fixed by the anatomical cues toe - heel (``TOE``/``HEE``, OpenCap
``toe``/``5meta`` vs ``calc``) and ASIS - PSIS. Without pairs the cues alone
give the direction; without cues the pairs alone do (sign from the L/R labels).
Within 15 deg of a horizontal coordinate axis it is snapped to it. The third
axis is ``lateral = forward x vertical``, which points to the subject's right.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sts_pipeline.errors import InputError

_FOOT = re.compile(r"(toe|hee|heel|calc|meta|mt[1-5]|fm[1-5]|(?<!sh)ank|ajc)", re.I)
_UPPER = re.compile(r"(head|hed|fhd|bhd|c7|shoulder|sho$|clav|strn|stern|asi|psi|hjc|t10)", re.I)
_TOE = re.compile(r"(toe|5meta|meta|mt[1-5]|fm[1-5])$", re.I)
_HEEL = re.compile(r"(hee|heel|calc)$", re.I)
_ASIS = re.compile(r"asis?$", re.I)
_PSIS = re.compile(r"psis?$", re.I)
_SIDE = re.compile(r"^(left|right|l|r)([_.\- ]?)(.+)$", re.I)

AXIS_NAMES = ("x", "y", "z")
SNAP_FORWARD_DEG = 15.0
MIN_SEPARATION_M = 0.2
MAX_CUE_DISAGREEMENT_DEG = 60.0


@dataclass(frozen=True)
class LabFrame:
    """The lab frame of a recording, in the file's own coordinates.

    Parameters
    ----------
    vertical_axis : unit vector pointing up, shape (3,)
    forward_axis : unit horizontal vector in the direction the body faces, shape (3,)
    lateral_axis : forward x vertical (the subject's right), shape (3,)
    vertical_label : e.g. ``"+z"``
    forward_label : e.g. ``"-y"``, or ``"-y~22deg"`` when not snapped
    method : how each axis was found (free text)
    """

    vertical_axis: np.ndarray
    forward_axis: np.ndarray
    lateral_axis: np.ndarray
    vertical_label: str
    forward_label: str
    method: str

    def to_json(self) -> dict[str, object]:
        return {
            "vertical_axis": [float(v) for v in self.vertical_axis],
            "forward_axis": [float(v) for v in self.forward_axis],
            "lateral_axis": [float(v) for v in self.lateral_axis],
            "vertical_label": self.vertical_label,
            "forward_label": self.forward_label,
            "method": self.method,
        }


def _axis_label(v: np.ndarray) -> str:
    k = int(np.argmax(np.abs(v)))
    return ("+" if v[k] > 0 else "-") + AXIS_NAMES[k]


def _unit_axis(k: int, sign: float) -> np.ndarray:
    e = np.zeros(3)
    e[k] = 1.0 if sign > 0 else -1.0
    return e


def _mean_position(points: np.ndarray, idx: list[int]) -> np.ndarray | None:
    if not idx:
        return None
    sub = points[:, idx, :].reshape(-1, 3)
    sub = sub[np.isfinite(sub).all(axis=1)]
    return sub.mean(axis=0) if len(sub) else None


def _strip_side(name: str) -> tuple[str, str] | None:
    """('L'|'R', rest) for a side-prefixed marker name, else None."""
    m = _SIDE.match(name)
    if not m:
        return None
    side = m.group(1)[0].upper()
    rest = m.group(3)
    if len(m.group(1)) == 1 and not m.group(2) and not rest[:1].isupper():
        return None  # "Raw..." / "lateral": an 'L'/'R' prefix must be followed by a capital
    return side, rest.lower()


def side_pairs(labels: Sequence[str]) -> list[tuple[int, int, str]]:
    """Left/right marker pairs as (left index, right index, common name)."""
    left: dict[str, int] = {}
    right: dict[str, int] = {}
    for i, name in enumerate(labels):
        s = _strip_side(name)
        if s is None:
            continue
        (left if s[0] == "L" else right).setdefault(s[1], i)
    return [(left[k], right[k], k) for k in sorted(left) if k in right]


def _spread(points: np.ndarray, idx: list[int]) -> np.ndarray:
    """RMS spread across markers ``idx`` along each axis, averaged over frames, shape (3,) [m]."""
    sub = points[:, idx, :]
    ok = np.isfinite(sub).all(axis=2)  # (n_frames, n_idx)
    n = ok.sum(axis=1)
    use = n >= 2
    if not use.any():
        return np.zeros(3)
    x = np.where(ok[..., None], sub, 0.0)[use]
    cnt = n[use][:, None]
    mean = x.sum(axis=1) / cnt
    var = (np.where(ok[use][..., None], (x - mean[:, None, :]) ** 2, 0.0)).sum(axis=1) / cnt
    return np.sqrt(var.mean(axis=0))


def _vertical_from_markers(
    labels: Sequence[str], points: np.ndarray
) -> tuple[np.ndarray, str] | None:
    """Up = the axis along which the upper body sits far above feet that lie flat.

    Score per axis: separation of the upper-body and foot markers divided by the
    spread of the foot markers along it (feet are long and wide but flat), so a
    seated subject with the feet well forward of the pelvis is still resolved.
    """
    foot = [i for i, n in enumerate(labels) if _FOOT.search(n)]
    upper = [i for i, n in enumerate(labels) if _UPPER.search(n) and i not in foot]
    lo, hi = _mean_position(points, foot), _mean_position(points, upper)
    if lo is None or hi is None:
        return None
    d = hi - lo
    score = np.abs(d) / (_spread(points, foot) + 0.01)
    order = np.argsort(score)[::-1]
    k = int(order[0])
    if abs(d[k]) < MIN_SEPARATION_M or score[k] < 2.0 * score[order[1]]:
        return None
    up = _unit_axis(k, d[k])
    tilt = np.degrees(np.arccos(min(1.0, abs(d[k]) / np.linalg.norm(d))))
    how = (
        f"vertical {_axis_label(up)}: foot markers ({len(foot)}) lowest and flattest, upper-body "
        f"markers ({len(upper)}) {abs(d[k]):.2f} m above them (score {score[k]:.0f} vs "
        f"{score[order[1]]:.0f} for the next axis; foot->upper-body vector {tilt:.0f} deg off)"
    )
    return up, how


def _plate_force_axis(plate_forces: Sequence[np.ndarray], threshold_n: float) -> int | None:
    """Axis along which the summed plate force acts when loaded, or None."""
    if not plate_forces:
        return None
    total = np.sum([np.nan_to_num(f) for f in plate_forces], axis=0)
    mag = np.linalg.norm(total, axis=1)
    loaded = mag > threshold_n
    if loaded.sum() < 3:
        return None
    med = np.median(np.abs(total[loaded]), axis=0)
    k = int(np.argmax(med))
    return k if med[k] >= 0.8 * np.linalg.norm(med) else None


def detect_lab_frame(
    *,
    labels: Sequence[str],
    points: np.ndarray,
    plate_forces: Sequence[np.ndarray] = (),
    plate_normals: Sequence[np.ndarray | None] = (),
    plate_origins: Sequence[np.ndarray] = (),
    force_threshold_n: float = 20.0,
    source: str | None = None,
) -> LabFrame:
    """Find the vertical and forward axes of a recording from its markers (and plates).

    Parameters
    ----------
    labels : marker names, length n_points
    points : positions, shape (n_frames, n_points, 3) [m], NaN where missing
    plate_forces : per plate, force in the lab frame (either sign convention),
        shape (n_analog, 3) [N]
    plate_normals : per plate, unit normal of the surface (either sign) or None
    plate_origins : per plate, a point of the surface, shape (3,) [m]
    force_threshold_n : a plate counts as loaded above this total force [N]
    source : file name for error messages

    Returns
    -------
    LabFrame

    Raises
    ------
    InputError
        When the vertical or the forward direction cannot be resolved, or the
        plate forces contradict the markers.
    """
    methods: list[str] = []
    got = _vertical_from_markers(labels, points)
    force_axis = _plate_force_axis(plate_forces, force_threshold_n)
    if got is not None:
        up, how = got
        methods.append(how)
        k_up = int(np.argmax(np.abs(up)))
        if force_axis is not None:
            if force_axis != k_up:
                raise InputError(
                    source,
                    f"lab frame: markers give vertical {_axis_label(up)} but the plate forces act "
                    f"along {AXIS_NAMES[force_axis]}",
                )
            methods.append("cross-check: loaded plate forces act along the same axis")
    else:
        normals = [n for n in plate_normals if n is not None]
        centroid = _mean_position(points, list(range(len(labels))))
        if not normals or centroid is None or not plate_origins:
            raise InputError(
                source,
                "lab frame: cannot determine the vertical axis (no foot and upper-body markers, "
                "no force plates)",
            )
        n_mean = np.mean([n * np.sign(n[np.argmax(np.abs(n))]) for n in normals], axis=0)
        k_up = int(np.argmax(np.abs(n_mean)))
        sign = centroid[k_up] - np.mean([o[k_up] for o in plate_origins])
        up = _unit_axis(k_up, sign)
        methods.append(
            f"vertical {_axis_label(up)}: axis of the plate normals, pointing from the plate "
            "surfaces to the marker centroid (no foot/upper-body marker names found)"
        )

    def horizontal(v: np.ndarray) -> np.ndarray:
        return v - np.dot(v, up) * up

    # lateral (left) from L/R pairs
    left = None
    pairs = side_pairs(labels)
    if pairs:
        diffs = points[:, [p[0] for p in pairs], :] - points[:, [p[1] for p in pairs], :]
        diffs = diffs.reshape(-1, 3)
        diffs = diffs[np.isfinite(diffs).all(axis=1)]
        if len(diffs):
            v = horizontal(diffs.mean(axis=0))
            if np.linalg.norm(v) > 1e-3:
                left = v / np.linalg.norm(v)

    # anterior cues: toe - heel per side, ASIS - PSIS per side
    cues: list[np.ndarray] = []
    cue_names: list[str] = []
    for front, back, what in ((_TOE, _HEEL, "toe-heel"), (_ASIS, _PSIS, "ASIS-PSIS")):
        for side in ("L", "R"):
            fi = [i for i, n in enumerate(labels) if _side_of(n) == side and front.search(n)]
            bi = [i for i, n in enumerate(labels) if _side_of(n) == side and back.search(n)]
            f, b = _mean_position(points, fi), _mean_position(points, bi)
            if f is None or b is None:
                continue
            v = horizontal(f - b)
            if np.linalg.norm(v) > 1e-3:
                cues.append(v / np.linalg.norm(v))
                cue_names.append(f"{side} {what}")
    cue = None
    if cues:
        c = np.mean(cues, axis=0)
        if np.linalg.norm(c) > 1e-6:
            cue = c / np.linalg.norm(c)

    if left is not None:
        fwd = np.cross(left, up)
        if cue is not None:
            agree = float(np.dot(fwd, cue))
            if agree < 0:
                fwd = -fwd
                methods.append(
                    "forward: left x up from L/R pairs, sign flipped to agree with "
                    f"{', '.join(cue_names)} (L/R labels look mirrored)"
                )
            else:
                methods.append(
                    f"forward: left x up from {len(pairs)} L/R marker pairs, sign confirmed by "
                    f"{', '.join(cue_names)}"
                )
            off = np.degrees(np.arccos(min(1.0, abs(agree))))
            if off > MAX_CUE_DISAGREEMENT_DEG:
                raise InputError(
                    source,
                    f"lab frame: forward from L/R pairs and from {', '.join(cue_names)} differ "
                    f"by {off:.0f} deg",
                )
        else:
            methods.append(
                f"forward: left x up from {len(pairs)} L/R marker pairs (sign from the L/R labels "
                "only: no toe/heel or ASIS/PSIS markers)"
            )
    elif cue is not None:
        fwd = cue
        methods.append(f"forward: mean of {', '.join(cue_names)} (no L/R marker pairs)")
    else:
        raise InputError(
            source,
            "lab frame: cannot determine the forward direction (no L/R marker pairs, "
            "no toe/heel or ASIS/PSIS markers)",
        )
    fwd = fwd / np.linalg.norm(fwd)

    k = int(np.argmax(np.abs(fwd)))
    off_axis = float(np.degrees(np.arccos(min(1.0, abs(fwd[k])))))
    if off_axis <= SNAP_FORWARD_DEG:
        fwd = _unit_axis(k, fwd[k])
        f_label = _axis_label(fwd)
        methods.append(f"forward snapped to {f_label} ({off_axis:.1f} deg away)")
    else:
        f_label = f"{_axis_label(fwd)}~{off_axis:.0f}deg"
        methods.append(f"forward kept as measured ({off_axis:.1f} deg from {_axis_label(fwd)})")
    lateral = np.cross(fwd, up)
    return LabFrame(
        vertical_axis=up,
        forward_axis=fwd,
        lateral_axis=lateral / np.linalg.norm(lateral),
        vertical_label=_axis_label(up),
        forward_label=f_label,
        method="; ".join(methods),
    )


def _side_of(name: str) -> str | None:
    s = _strip_side(name)
    return None if s is None else s[0]
