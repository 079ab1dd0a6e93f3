"""Joint centres from marker tables: Plug-in Gait outputs first, raw markers otherwise.

Pure functions over an ingest ``markers`` table (lab frame, metres, columns
``NAME_x_m NAME_y_m NAME_z_m``). For each side the hip, knee, ankle and toe
joint centres are taken, in this order of preference, from

- Plug-in Gait virtual points (``LHJC``/``RHJC``, ``LKJC``/``RKJC``,
  ``LAJC``/``RAJC``) or OpenCap's computed ``L_HJC``/``R_HJC``;
- the midpoint of a lateral and a medial marker (epicondyles, malleoli; the
  ISB recommendation, Wu et al. 2002, J Biomech 35:543; Wu et al. 2005,
  J Biomech 38:981);
- the lateral marker shifted medially by half the joint width plus the marker
  radius along the pelvis' lateral axis (the Plug-in Gait offset of Davis et
  al. 1991, Hum Mov Sci 10:575, without the thigh-wand chord construction);
- for the hip, the Harrington et al. (2007, J Biomech 40:595) regression from
  the ASIS and PSIS markers.

The toe joint (metatarsophalangeal) is the Plug-in Gait ``TOE`` marker (on
the second metatarsal head) or, for OpenCap's marker set, the midpoint of the
``toe`` and ``5meta`` markers. Names are matched case-insensitively, so
OpenCap's mixed ``r_knee``/``L_knee`` spellings work.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

MARKER_RADIUS_M = 0.007  # a 14 mm marker, the common Plug-in Gait size
# Joint widths as fractions of body height when none are measured (adult
# knee ~0.10 m, ankle ~0.07 m at 1.70 m). They only change the 3-D lengths
# at second order (the offset is perpendicular to the sagittal plane).
KNEE_WIDTH_PER_HEIGHT = 0.059
ANKLE_WIDTH_PER_HEIGHT = 0.041

# Harrington et al. (2007), "regression without leg length", in mm, pelvis
# frame with origin at the ASIS midpoint, X anterior, Y superior, Z right:
# HJC = (-0.24 PD - 9.9, -0.30 PW - 10.9, +/-(0.33 PW + 7.3)).
_HARRINGTON = {"x": (-0.24, -0.0099), "y": (-0.30, -0.0109), "z": (0.33, 0.0073)}


class MarkerError(ValueError):
    """A joint centre cannot be computed: the markers it needs are missing."""


@dataclass(frozen=True)
class JointCentres:
    """Lab-frame joint centres of one trial, per side.

    Attributes
    ----------
    left, right : dict joint name (``toe``, ``ankle``, ``knee``, ``hip``) ->
        array shape (n, 3) [m], lab frame
    methods : dict ``"<side> <joint>"`` -> how it was obtained (for events.json)
    static_fit : segment -> rigid-fit residual summary, for points carried from a
        static trial (empty otherwise)
    copies : side (``L``/``R``) -> joint -> link -> (n, 3) [m]: a joint carried per link
        by each link's own cluster (a marker-set map's ``segment: {link: cluster}``,
        :mod:`sts_pipeline.kinematics.markerset`); ``left``/``right`` then hold their mean
    """

    left: dict[str, np.ndarray]
    right: dict[str, np.ndarray]
    methods: dict[str, str] = field(default_factory=dict)
    static_fit: dict[str, dict] = field(default_factory=dict)
    copies: dict[str, dict[str, dict[str, np.ndarray]]] = field(default_factory=dict)

    def mean(self, joint: str) -> np.ndarray:
        """Left/right mean of a joint centre, shape (n, 3) [m] (thesis 3.2.1)."""
        return 0.5 * (self.left[joint] + self.right[joint])

    def end(self, side: str, joint: str, link: str) -> np.ndarray:
        """The joint as the end of ``link`` (``foot``, ``shank``, ``thigh``, ``trunk``) on a
        side (``L``/``R``): the link's own copy when the joint is carried per link, else the
        joint centre itself (the same array)."""
        copy = self.copies.get(side, {}).get(joint, {}).get(link)
        if copy is not None:
            return copy
        return (self.left if side == "L" else self.right)[joint]

    def end_mean(self, joint: str, link: str) -> np.ndarray:
        """Left/right mean of :meth:`end` (:meth:`mean` when nothing is carried per link)."""
        if not self.copies:
            return self.mean(joint)
        return 0.5 * (self.end("L", joint, link) + self.end("R", joint, link))


class MarkerTable:
    """Case-insensitive access to ``NAME_{x,y,z}_m`` columns of an ingest table."""

    def __init__(self, markers: pd.DataFrame) -> None:
        self._df = markers
        self._names: dict[str, str] = {}
        for col in markers.columns:
            if col.endswith("_x_m"):
                name = col[: -len("_x_m")]
                self._names.setdefault(name.lower(), name)

    @property
    def n(self) -> int:
        return len(self._df)

    def names(self) -> list[str]:
        """All marker names, as spelled in the table."""
        return list(self._names.values())

    def find(self, *candidates: str) -> str | None:
        """The first candidate name present (case-insensitive), or None."""
        for c in candidates:
            if c.lower() in self._names:
                return self._names[c.lower()]
        return None

    def get(self, name: str) -> np.ndarray:
        """Positions of marker ``name``, shape (n, 3) [m]."""
        return self._df[[f"{name}_x_m", f"{name}_y_m", f"{name}_z_m"]].to_numpy(float)

    def has(self, *candidates: str) -> bool:
        return self.find(*candidates) is not None


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / n


def _side_names(side: str) -> tuple[str, ...]:
    """Prefixes used for a side: Plug-in Gait ``L``, OpenCap ``L_``/``l_``, ``L.``."""
    return (side, f"{side}_", f"{side}.")


def _cands(side: str, stems: Sequence[str]) -> list[str]:
    return [p + s for s in stems for p in _side_names(side)]


# Marker names per joint: (virtual joint centre, lateral, medial)
_JC = {
    "hip": (["HJC"], [], []),
    "knee": (["KJC"], ["KNE", "knee", "lat_knee"], ["KNM", "MKN", "mknee", "MED_KNEE"]),
    "ankle": (["AJC"], ["ANK", "ankle", "lat_ankle"], ["MED", "MMA", "mankle", "MED_ANKLE"]),
}
_ASIS = ["ASI", "ASIS"]
_PSIS = ["PSI", "PSIS"]


@dataclass(frozen=True)
class PelvisFrame:
    """Pelvis anatomical frame per frame (ISB): origin at the ASIS midpoint.

    Attributes
    ----------
    origin : (n, 3) [m]; x_axis anterior, y_axis superior, z_axis to the right, (n, 3)
    width_m : inter-ASIS distance PW, (n,) [m]; depth_m : ASIS-PSIS midpoint distance PD
    """

    origin: np.ndarray
    x_axis: np.ndarray
    y_axis: np.ndarray
    z_axis: np.ndarray
    width_m: np.ndarray
    depth_m: np.ndarray


def pelvis_frame(
    *, lasi: np.ndarray, rasi: np.ndarray, lpsi: np.ndarray, rpsi: np.ndarray
) -> PelvisFrame:
    """ISB pelvis frame from the four pelvis markers, each (n, 3) [m] (Wu et al. 2002)."""
    z = _unit(rasi - lasi)
    o = 0.5 * (lasi + rasi)
    mid_psis = 0.5 * (lpsi + rpsi)
    ap = o - mid_psis
    x = _unit(ap - np.sum(ap * z, axis=-1, keepdims=True) * z)
    y = np.cross(z, x)
    return PelvisFrame(
        origin=o,
        x_axis=x,
        y_axis=y,
        z_axis=z,
        width_m=np.linalg.norm(rasi - lasi, axis=-1),
        depth_m=np.linalg.norm(ap, axis=-1),
    )


def harrington_hjc(frame: PelvisFrame, *, side: str) -> np.ndarray:
    """Hip joint centre by the Harrington et al. (2007) regression, shape (n, 3) [m].

    Parameters
    ----------
    frame : pelvis frame from ``pelvis_frame``
    side : ``"L"`` or ``"R"``

    References
    ----------
    Harrington ME, Zavatsky AB, Lawson SEM, Yuan Z, Theologis TN (2007).
    Prediction of the hip joint centre in adults, children, and patients with
    cerebral palsy based on magnetic resonance imaging. J Biomech 40:595-602.
    """
    pw, pd_ = frame.width_m[:, None], frame.depth_m[:, None]
    cx = _HARRINGTON["x"][0] * pd_ + _HARRINGTON["x"][1]
    cy = _HARRINGTON["y"][0] * pw + _HARRINGTON["y"][1]
    cz = _HARRINGTON["z"][0] * pw + _HARRINGTON["z"][1]
    sign = 1.0 if side == "R" else -1.0
    return frame.origin + cx * frame.x_axis + cy * frame.y_axis + sign * cz * frame.z_axis


def _lateral_axis(m: MarkerTable) -> np.ndarray | None:
    """Unit left-to-right axis of the pelvis per frame, or None."""
    pairs = [(_cands("L", ["HJC"]), _cands("R", ["HJC"])), (_cands("L", _ASIS), _cands("R", _ASIS))]
    for lc, rc in pairs:
        ln, rn = m.find(*lc), m.find(*rc)
        if ln and rn:
            return _unit(m.get(rn) - m.get(ln))
    return None


def _joint_width(subject_data: dict, side: str, joint: str, height_m: float | None) -> tuple:
    """Joint width [m] from subject data (Plug-in Gait ``LKneeWidth``...) or a height fraction."""
    key = f"{side}{joint.capitalize()}Width".lower()
    for k, v in (subject_data or {}).items():
        if k.lower() in (key, key + "_m") and v is not None:
            v = float(v[0] if isinstance(v, list | tuple) else v)
            # ingest converts to SI; a value > 1 can only be millimetres
            return (v / 1000.0 if v > 1.0 else v), f"subject data {k}"
    frac = KNEE_WIDTH_PER_HEIGHT if joint == "knee" else ANKLE_WIDTH_PER_HEIGHT
    h = height_m if height_m else 1.70
    return frac * h, f"{frac} x height ({h:.3f} m)"


def joint_centres(
    markers: pd.DataFrame,
    *,
    subject_data: dict | None = None,
    height_m: float | None = None,
) -> JointCentres:
    """Hip, knee, ankle and toe joint centres of both sides, lab frame.

    Parameters
    ----------
    markers : ingest markers table (``NAME_x_m``... in the lab frame, metres)
    subject_data : meta.json ``subject_data`` (joint widths are looked up there)
    height_m : body height [m], for default joint widths

    Returns
    -------
    JointCentres

    Raises
    ------
    MarkerError
        naming the markers that were looked for when a joint cannot be computed.
    """
    m = MarkerTable(markers)
    out: dict[str, dict[str, np.ndarray]] = {"L": {}, "R": {}}
    methods: dict[str, str] = {}
    missing: list[str] = []
    lateral = _lateral_axis(m)
    pelvis = None
    names = {s: [m.find(*_cands(s, _ASIS)), m.find(*_cands(s, _PSIS))] for s in "LR"}
    if all(names["L"]) and all(names["R"]):
        pelvis = pelvis_frame(
            lasi=m.get(names["L"][0]),
            rasi=m.get(names["R"][0]),
            lpsi=m.get(names["L"][1]),
            rpsi=m.get(names["R"][1]),
        )
        if lateral is None:
            lateral = pelvis.z_axis
    for side in "LR":
        medial_sign = 1.0 if side == "L" else -1.0  # the lateral axis points left -> right
        for joint, (virtual, lat, med) in _JC.items():
            label = f"{side} {joint}"
            vn = m.find(*_cands(side, virtual))
            if vn:
                out[side][joint] = m.get(vn)
                methods[label] = f"virtual point {vn}"
                continue
            if joint == "hip":
                if pelvis is not None:
                    out[side][joint] = harrington_hjc(pelvis, side=side)
                    methods[label] = "Harrington 2007 regression from " + ", ".join(
                        names["L"] + names["R"]
                    )
                else:
                    missing.append(f"{label} ({side}HJC, {side}_HJC or LASI/RASI/LPSI/RPSI)")
                continue
            ln = m.find(*_cands(side, lat))
            mn = m.find(*_cands(side, med))
            if ln and mn:
                out[side][joint] = 0.5 * (m.get(ln) + m.get(mn))
                methods[label] = f"midpoint of {ln} and {mn}"
            elif ln and lateral is not None:
                width, src = _joint_width(subject_data or {}, side, joint, height_m)
                shift = 0.5 * width + MARKER_RADIUS_M
                out[side][joint] = m.get(ln) + medial_sign * shift * lateral
                methods[label] = f"{ln} shifted medially by {shift:.4f} m (width: {src})"
            elif ln:
                out[side][joint] = m.get(ln)
                methods[label] = f"lateral marker {ln} (no pelvis axis for a medial shift)"
            else:
                missing.append(f"{label} ({side}{virtual[0]} or {side}{lat[0]}/{side}_{lat[1]})")
        tn = m.find(*_cands(side, ["TOE", "toe"]))
        mt5 = m.find(*_cands(side, ["5meta", "MT5", "5MT", "META5"]))
        if tn and mt5 and tn.lower().endswith("_toe"):
            out[side]["toe"] = 0.5 * (m.get(tn) + m.get(mt5))
            methods[f"{side} toe"] = f"midpoint of {tn} and {mt5}"
        elif tn:
            out[side]["toe"] = m.get(tn)
            methods[f"{side} toe"] = f"toe marker {tn}"
        elif mt5:
            out[side]["toe"] = m.get(mt5)
            methods[f"{side} toe"] = f"metatarsal marker {mt5}"
        else:
            missing.append(f"{side} toe ({side}TOE or {side}_toe/{side}_5meta)")
    if missing:
        raise MarkerError("missing joint-centre markers: " + "; ".join(missing))
    return JointCentres(left=out["L"], right=out["R"], methods=methods)


@dataclass(frozen=True)
class HeadPoint:
    """The head end of link 4 in the lab frame, before the head-offset correction.

    Attributes
    ----------
    position : (n, 3) [m]
    kind : ``"hedo"`` (Plug-in Gait head origin, to be shifted toward the hip),
        ``"head_markers"`` (centroid of the four head markers) or
        ``"trunk_substitute"`` (C7/shoulders extended along the trunk)
    method : description for events.json
    """

    position: np.ndarray
    kind: str
    method: str


HEAD_MARKERS = ("LFHD", "RFHD", "LBHD", "RBHD")
# The head stand-in without head markers is the model's head point, the end of link 4:
# l4 = h - a - l2 - l3 (thesis 3.2.1) puts it at stature height in upright standing. Its
# distance from the trunk landmark, as a fraction of body height, from the segment
# heights of Drillis & Contini (1966) in Winter (2009), fig. 4.1: the acromion at 0.818 H,
# the chin / neck (C7) level at 0.870 H, the vertex at 1.000 H (docs/real_data.md).
HEAD_ABOVE_LANDMARK_PER_HEIGHT = {"c7": 1.0 - 0.870, "acromion": 1.0 - 0.818}
REFERENCE_HEIGHT_M = 1.70  # when the body height is unknown (as the joint widths)


def head_extension(landmark: str, height_m: float | None) -> tuple[float, str]:
    """Distance [m] from a trunk landmark (``"c7"`` or ``"acromion"``: the midpoint of two
    shoulder markers) to the head stand-in along the hip -> landmark line, and its source."""
    ratio = HEAD_ABOVE_LANDMARK_PER_HEIGHT[landmark]
    h = height_m if height_m else REFERENCE_HEIGHT_M
    known = "" if height_m else ", height unknown: assumed"
    return ratio * h, f"{ratio:.3f} x height ({h:.3f} m{known}; Drillis-Contini, {landmark})"


def head_point(markers: pd.DataFrame, *, hip: np.ndarray, height_m: float | None) -> HeadPoint:
    """The head point of the trial, lab frame.

    Parameters
    ----------
    markers : ingest markers table
    hip : L/R-mean hip joint centre, (n, 3) [m] (for the trunk substitute)
    height_m : body height [m]; the substitute extends C7 by 0.130 h or the shoulder
        midpoint by 0.182 h to the end of link 4 (``head_extension``; 1.70 m if unknown)

    Raises
    ------
    MarkerError when there is neither HEDO, nor head markers, nor C7/shoulders.
    """
    m = MarkerTable(markers)
    hedo = m.find("HEDO")
    if hedo:
        return HeadPoint(position=m.get(hedo), kind="hedo", method="Plug-in Gait HEDO")
    heads = [m.find(n) for n in HEAD_MARKERS]
    if all(heads):
        pos = np.mean([m.get(n) for n in heads], axis=0)
        return HeadPoint(
            position=pos, kind="head_markers", method="centroid of LFHD RFHD LBHD RBHD"
        )
    c7 = m.find("C7", "CV7")
    sho = [m.find("LSHO", "L_Shoulder", "L.Shoulder"), m.find("RSHO", "R_Shoulder", "R.Shoulder")]
    if c7:
        base, what, landmark = m.get(c7), c7, "c7"
    elif all(sho):
        base = 0.5 * (m.get(sho[0]) + m.get(sho[1]))
        what, landmark = f"midpoint of {sho[0]} and {sho[1]}", "acromion"
    else:
        raise MarkerError("missing head markers: need HEDO, LFHD/RFHD/LBHD/RBHD, C7 or LSHO/RSHO")
    ext, src = head_extension(landmark, height_m)
    pos = base + ext * _unit(base - hip)
    return HeadPoint(
        position=pos,
        kind="trunk_substitute",
        method=f"{what} extended {ext:.4f} m = {src} along the hip->{what} line (no head markers)",
    )
