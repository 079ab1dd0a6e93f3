"""Marker-set maps: which of a lab's markers play which role, and how (docs/real_data.md).

A :class:`MarkerSet` (read from YAML by :mod:`sts_pipeline.io.markerset`) names, for each
role the pipeline needs (``L_hip`` ... ``R_toe``, ``head``; optionally ``L_heel``/``R_heel``
and the arm joints ``L_shoulder``, ``L_elbow``, ``L_wrist``, ``R_...``),
a *source*, one of

- ``marker: NAME`` (a list of names: the first present),
- ``midpoint: [A, B]``, ``centroid: [A, B, ...]``,
- ``harrington: {LASI, RASI, LPSI, RPSI}`` or ``{LASI, RASI, SACR}`` (hip regression,
  :func:`sts_pipeline.kinematics.joint_centres.harrington_hjc`),
- ``medial_shift: {marker: LAT, joint: knee|ankle}`` (lateral marker moved medially by
  half the joint width plus the marker radius along the hip-to-hip axis),
- ``hedo: NAME`` (head only: Plug-in Gait head origin, moved toward the hip by the
  sagittal stage), ``trunk_extension: NAME or [A, B]`` (head only: C7 or the shoulder
  midpoint extended along the hip line),
- ``any: [source, ...]`` (the first that can be computed).

A role may name a ``segment`` (a cluster of at least three tracking markers listed under
``segments``): when its source cannot be computed in the dynamic trial, or with
``prefer_static: true``, it is computed in the static trial's mean pose and carried to
every frame by a least-squares rigid fit of the segment's markers
(:mod:`sts_pipeline.kinematics.rigid`), whose residual is reported.

A joint may instead be carried by one cluster per model link that ends at it
(``segment: {thigh: L_thigh, shank: L_shank}`` for a knee; :data:`LINKS_AT`): each link then
has its own copy of the point, defined in its own cluster's frame (6-DOF segment tracking),
so the sagittal stage measures the thigh from the hip to the thigh's copy and the shank from
the shank's copy to the ankle. The copies may separate by soft-tissue artefact
(:func:`joint_separation`); the chain's single joint point (the table's ``knee_x_m``, the
body centre of mass) is their mean. A link not named uses that mean.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from sts_pipeline.kinematics import joint_centres as jc
from sts_pipeline.kinematics.joint_centres import HeadPoint, JointCentres, MarkerError, MarkerTable
from sts_pipeline.kinematics.rigid import fit_rigid

SIDE_ROLES = ("hip", "knee", "ankle", "toe")
#: the model links (thesis fig. 3.3) that end at each joint a map may carry per link: a
#: role's ``segment: {link: cluster}`` names, per link, the cluster carrying that link's copy
LINKS_AT = {"hip": ("thigh", "trunk"), "knee": ("thigh", "shank"), "ankle": ("shank", "foot")}
REQUIRED_ROLES = tuple(f"{s}_{j}" for s in "LR" for j in SIDE_ROLES) + ("head",)
#: the arm joints (optional roles, read by :mod:`sts_pipeline.kinematics.arms` only)
ARM_JOINTS = ("shoulder", "elbow", "wrist")
ARM_ROLES = tuple(f"{s}_{j}" for s in "LR" for j in ARM_JOINTS)
OPTIONAL_ROLES = ("L_heel", "R_heel", *ARM_ROLES)
METHODS = (
    "marker",
    "midpoint",
    "centroid",
    "harrington",
    "medial_shift",
    "hedo",
    "trunk_extension",
    "any",
)


class MarkerSetError(MarkerError):
    """A role of a marker-set map cannot be computed from the trial's markers."""


@dataclass(frozen=True)
class Role:
    """One role of a map: its source, and optionally the segment carrying it from the static."""

    source: Mapping
    segment: str | None = None
    prefer_static: bool = False
    #: link -> cluster carrying that link's copy of the point (instead of ``segment``)
    links: Mapping[str, str] = field(default_factory=dict)

    def carriers(self) -> list[tuple[str | None, str]]:
        """(link or None for every link, cluster) pairs that carry the point."""
        if self.links:
            return list(self.links.items())
        return [] if self.segment is None else [(None, self.segment)]


@dataclass(frozen=True)
class MarkerSet:
    """A marker-set map (see the module docstring).

    Attributes
    ----------
    name : the map's name; origin : where it was read from (for messages)
    roles : role name -> Role; segments : segment name -> tracking marker names
    foot_markers : markers that touch the floor (for the floor height without a plate)
    """

    name: str
    origin: str
    roles: Mapping[str, Role]
    segments: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    foot_markers: tuple[str, ...] = ()

    def label(self) -> str:
        return f"marker set {self.name!r} ({self.origin})"


def near_miss(wanted: Sequence[str], present: Sequence[str]) -> str:
    """``" (found L_Acromium)"``: the present marker names closest in spelling to the wanted
    ones (difflib, ratio >= 0.8, the same first letter: a side prefix is no misspelling),
    or ``""`` when none is close."""
    lower = {n.lower(): n for n in present}
    close: list[str] = []
    for w in wanted:
        same_start = [n for n in lower if n[:1] == w[:1].lower()]
        for m in difflib.get_close_matches(w.lower(), same_start, n=2, cutoff=0.8):
            if lower[m] not in close:
                close.append(lower[m])
    return f" (found {', '.join(close)})" if close else ""


class _Missing(Exception):
    def __init__(self, names: list[str]):
        super().__init__(", ".join(names))
        self.names = names


@dataclass
class _Context:
    """What a source is evaluated against: one marker table (dynamic, or the static pose)."""

    table: MarkerTable
    height_m: float | None
    subject_data: Mapping
    hips: dict[str, np.ndarray] = field(default_factory=dict)

    def get(self, names) -> tuple[np.ndarray, str]:
        alts = [names] if isinstance(names, str) else list(names)
        found = self.table.find(*alts)
        if found is None:
            raise _Missing([" or ".join(alts) + near_miss(alts, self.table.names())])
        return self.table.get(found), found


def _positions(ctx: _Context, names) -> tuple[list[np.ndarray], list[str]]:
    got, used, missing = [], [], []
    for n in names:
        try:
            p, f = ctx.get(n)
            got.append(p)
            used.append(f)
        except _Missing as exc:
            missing += exc.names
    if missing:
        raise _Missing(missing)
    return got, used


def _evaluate(source: Mapping, ctx: _Context, *, side: str | None) -> tuple[np.ndarray, str, str]:
    """(positions (n, 3), method text, kind) of a source; raises _Missing."""
    ((method, arg),) = source.items()
    if method == "any":
        missing: list[str] = []
        for alt in arg:
            try:
                return _evaluate(alt, ctx, side=side)
            except _Missing as exc:
                missing.append("/".join(exc.names))
        raise _Missing([" | ".join(missing)])
    if method in ("marker", "hedo"):
        p, f = ctx.get(arg)
        return p, ("Plug-in Gait head origin " if method == "hedo" else "marker ") + f, method
    if method in ("midpoint", "centroid"):
        ps, used = _positions(ctx, arg)
        return np.mean(ps, axis=0), f"{method} of {', '.join(used)}", "point"
    if method == "harrington":
        keys = {k.upper(): v for k, v in arg.items()}
        names = [keys["LASI"], keys["RASI"]] + (
            [keys["SACR"]] if "SACR" in keys else [keys["LPSI"], keys["RPSI"]]
        )
        ps, used = _positions(ctx, names)
        lpsi, rpsi = (ps[2], ps[2]) if "SACR" in keys else (ps[2], ps[3])
        frame = jc.pelvis_frame(lasi=ps[0], rasi=ps[1], lpsi=lpsi, rpsi=rpsi)
        return (
            jc.harrington_hjc(frame, side=side or "R"),
            "Harrington 2007 regression from " + ", ".join(used),
            "point",
        )
    if method == "medial_shift":
        p, f = ctx.get(arg["marker"])
        if "L" not in ctx.hips or "R" not in ctx.hips:
            raise _Missing(["both hip roles (for the lateral axis)"])
        lateral = jc._unit(ctx.hips["R"] - ctx.hips["L"])
        joint = arg.get("joint", "knee")
        width, src = jc._joint_width(ctx.subject_data, side or "R", joint, ctx.height_m)
        shift = 0.5 * width + jc.MARKER_RADIUS_M
        sign = 1.0 if side == "L" else -1.0
        return (
            p + sign * shift * lateral,
            f"{f} shifted medially by {shift:.4f} m (width: {src})",
            "point",
        )
    if method == "trunk_extension":
        names = [arg] if isinstance(arg, str) else list(arg)
        ps, used = _positions(ctx, names)
        base = np.mean(ps, axis=0)
        if "L" not in ctx.hips or "R" not in ctx.hips:
            raise _Missing(["both hip roles (for the trunk line)"])
        hip = 0.5 * (ctx.hips["L"] + ctx.hips["R"])
        # one landmark: a spinal marker at C7; two or more averaged: the shoulders (acromia)
        ext, src = jc.head_extension("c7" if len(ps) == 1 else "acromion", ctx.height_m)
        what = " and ".join(used)
        return (
            base + ext * jc._unit(base - hip),
            f"{what} extended {ext:.4f} m = {src} along the hip line (no head markers)",
            "trunk_substitute",
        )
    raise MarkerSetError(f"unknown source method {method!r}")


@dataclass(frozen=True)
class ResolvedMarkerSet:
    """Every role's lab-frame trajectory, how it was obtained, and the static-fit residuals.

    Attributes
    ----------
    points : role -> (n, 3) [m] (for a role carried per link, the mean of its copies);
    methods : role -> text; head_kind : ``hedo``, ``trunk_substitute`` or ``point``;
    static_fit : segment -> residual summary [m]; copies : role -> link -> (n, 3) [m], for
    the roles carried per link only
    """

    points: dict[str, np.ndarray]
    methods: dict[str, str]
    head_kind: str
    static_fit: dict[str, dict]
    copies: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)


def _summary(fit, markers: list[str]) -> dict:
    rms = fit.rms_m[np.isfinite(fit.rms_m)]
    return {
        "tracking_markers": markers,
        "residual_rms_mean_m": float(np.mean(rms)) if rms.size else None,
        "residual_rms_max_m": float(np.max(rms)) if rms.size else None,
        "frames_unfitted": int(np.sum(~np.isfinite(fit.rms_m))),
    }


def resolve_marker_set(
    ms: MarkerSet,
    markers,
    *,
    static=None,
    subject_data: Mapping | None = None,
    height_m: float | None = None,
) -> ResolvedMarkerSet:
    """Evaluate every role of a map on a trial (and its static trial).

    Parameters
    ----------
    ms : the map
    markers : the dynamic trial's ``MarkerTable`` (lab frame, m)
    static : the static trial's mean pose as a one-row ``MarkerTable``, or None
    subject_data, height_m : joint widths and the trunk extension

    Raises
    ------
    MarkerSetError naming every role that cannot be computed, what it needs and the map.
    """
    dyn = _Context(markers, height_m, subject_data or {})
    stat = None if static is None else _Context(static, height_m, subject_data or {})
    points: dict[str, np.ndarray] = {}
    methods: dict[str, str] = {}
    fits: dict[str, dict] = {}
    fit_cache: dict[str, object] = {}
    copies: dict[str, dict[str, np.ndarray]] = {}
    problems: list[str] = []
    head_kind = "point"
    order = [r for r in ("L_hip", "R_hip") if r in ms.roles] + [
        r for r in ms.roles if r not in ("L_hip", "R_hip")
    ]
    for role_name in order:
        role = ms.roles[role_name]
        side = role_name[0] if role_name[:2] in ("L_", "R_") else None
        result = None
        why_dynamic = None
        carriers = role.carriers()
        if not role.prefer_static or stat is None or not carriers:
            try:
                result = _evaluate(role.source, dyn, side=side)
            except _Missing as exc:
                why_dynamic = exc.names
        if result is None and carriers and stat is not None:
            try:
                p_static, how, kind = _evaluate(role.source, stat, side=side)
                carried = {}
                for link, seg in carriers:
                    if seg not in fit_cache:
                        alts = [[n] if isinstance(n, str) else list(n) for n in ms.segments[seg]]
                        names = [
                            markers.find(*a) for a in alts if markers.has(*a) and static.has(*a)
                        ]
                        if len(names) < 3:
                            raise _Missing(
                                [f"3 markers of segment {seg!r} in both trials (have {names})"]
                            )
                        ref = np.stack([static.get(static.find(n))[0] for n in names])
                        obs = np.stack([markers.get(n) for n in names], axis=1)
                        fit_cache[seg] = fit_rigid(ref, obs)
                        fits[seg] = _summary(fit_cache[seg], names)
                    carried[link] = fit_cache[seg].carry(p_static[0])
                if role.links:
                    copies[role_name] = carried
                    by = ", ".join(f"{seg} ({link})" for link, seg in carriers)
                    result = (
                        np.mean(list(carried.values()), axis=0),
                        f"{how} in the static pose, carried per link by segment {by}; "
                        "joint point: the mean of the copies",
                        kind,
                    )
                else:
                    result = (
                        carried[None],
                        f"{how} in the static pose, carried by segment {carriers[0][1]}",
                        kind,
                    )
            except _Missing as exc:
                problems.append(f"{role_name} (static trial: needs {', '.join(exc.names)})")
                continue
        if result is None:
            if why_dynamic is None:  # prefer_static without a static trial or segment
                why_dynamic = ["a static trial"]
            hint = "" if not carriers or stat is not None else "; or give a static trial"
            problems.append(f"{role_name} (needs {', '.join(why_dynamic)}{hint})")
            continue
        points[role_name], methods[role_name], kind = result
        if role_name == "head":
            head_kind = kind
        if role_name in ("L_hip", "R_hip"):
            dyn.hips[side] = points[role_name]
            if stat is not None:
                try:
                    stat.hips[side] = _evaluate(role.source, stat, side=side)[0]
                except _Missing:
                    pass
    optional = [p for p in problems if p.split(" ", 1)[0] in OPTIONAL_ROLES]
    for p in optional:  # an optional role (the heels) that cannot be computed is only noted
        methods[p.split(" ", 1)[0]] = "unavailable: " + p.split(" ", 1)[1]
    problems = [p for p in problems if p not in optional]
    if problems:
        raise MarkerSetError(f"{ms.label()}: cannot compute role " + "; ".join(problems))
    return ResolvedMarkerSet(
        points=points, methods=methods, head_kind=head_kind, static_fit=fits, copies=copies
    )


def static_table(static: pd.DataFrame | None):
    """A static pose table (one row, ``NAME_x_m``...) as a ``MarkerTable``, or None if empty."""
    if static is None or len(static) == 0 or static.shape[1] == 0:
        return None
    return MarkerTable(static.iloc[:1].reset_index(drop=True))


#: a carried segment length this far from the static trial's own (median over the trial) warns
STATIC_LENGTH_TOL_M = 0.005


def static_length_check(
    ms: MarkerSet,
    static: pd.DataFrame | None,
    jc: JointCentres,
    keep: slice | np.ndarray,
    *,
    subject_data: Mapping | None = None,
    height_m: float | None = None,
) -> tuple[dict, list[str]]:
    """Thigh (hip to knee) and shank (knee to ankle) lengths per side: those the static trial
    gives directly (its own roles, e.g. the medial-lateral midpoints) against the trial's
    frame-by-frame ones (median, 5th and 95th percentile over the frames ``keep``), for a
    trial whose joint centres are carried from the static trial (``jc.static_fit``). Each
    segment is measured between its own ends (``jc.end``: a joint carried per link counts
    with that link's copy), as the sagittal stage measures it.

    Returns
    -------
    (check, warnings): ``{"tolerance_m", "L": {"thigh": {...}, "shank": {...}}, "R": ...}``
    ({} when nothing is carried or the static pose cannot give the leg roles) and one warning
    per length whose median differs by more than :data:`STATIC_LENGTH_TOL_M`.
    """
    pose = static_table(static)
    if pose is None or not jc.static_fit:
        return {}, []
    legs = {f"{s}_{j}" for s in "LR" for j in ("hip", "knee", "ankle")}
    try:
        direct = resolve_marker_set(
            replace(ms, roles={k: v for k, v in ms.roles.items() if k in legs}),
            pose,
            subject_data=subject_data,
            height_m=height_m,
        ).points
    except MarkerError:
        return {}, []
    check: dict = {"tolerance_m": STATIC_LENGTH_TOL_M}
    warnings: list[str] = []
    for side in "LR":
        check[side] = {}
        for segment, (a, b) in (("thigh", ("hip", "knee")), ("shank", ("knee", "ankle"))):
            ref = float(np.linalg.norm(direct[f"{side}_{a}"][0] - direct[f"{side}_{b}"][0]))
            ends = jc.end(side, a, segment), jc.end(side, b, segment)
            d = np.linalg.norm(ends[0][keep] - ends[1][keep], axis=-1)
            med, p5, p95 = (float(v) for v in np.nanpercentile(d, [50, 5, 95]))
            check[side][segment] = {
                "static_m": ref,
                "dynamic_median_m": med,
                "dynamic_p5_m": p5,
                "dynamic_p95_m": p95,
                "difference_m": med - ref,
            }
            if abs(med - ref) > STATIC_LENGTH_TOL_M:
                warnings.append(
                    f"static trial: the {side} {segment} is {1000 * abs(med - ref):.1f} mm "
                    f"{'longer' if med > ref else 'shorter'} in this trial (median over the "
                    f"frames) than the static trial gives directly ({1000 * ref:.1f} mm; "
                    f"tolerance {1000 * STATIC_LENGTH_TOL_M:.0f} mm): its ends are carried by "
                    "clusters that move against each other (soft tissue, docs/real_data.md)"
                )
    return check, warnings


def joint_separation(jc: JointCentres, keep: slice | np.ndarray) -> dict:
    """Per side and joint carried per link, the 3-D distance between its two links' copies
    over the frames ``keep``: ``{"L": {"knee": {"links": [...], "median_m", "p95_m",
    "max_m"}}, ...}``; {} when no joint is carried per link. (More than two copies: the
    largest distance between any two, frame by frame.)"""
    out: dict = {}
    for side, joints in sorted(jc.copies.items()):
        for joint, per_link in joints.items():
            links = list(per_link)
            if len(links) < 2:
                continue
            d = np.max(
                [
                    np.linalg.norm(per_link[a][keep] - per_link[b][keep], axis=-1)
                    for i, a in enumerate(links)
                    for b in links[i + 1 :]
                ],
                axis=0,
            )
            med, p95 = (float(v) for v in np.nanpercentile(d, [50, 95]))
            out.setdefault(side, {})[joint] = {
                "links": links,
                "median_m": med,
                "p95_m": p95,
                "max_m": float(np.nanmax(d)),
            }
    return out


def joint_centres_from_map(
    ms: MarkerSet,
    markers: pd.DataFrame,
    *,
    static: pd.DataFrame | None = None,
    subject_data: Mapping | None = None,
    height_m: float | None = None,
):
    """Joint centres and head point of a trial through a marker-set map.

    Returns
    -------
    (JointCentres, HeadPoint) as :func:`~sts_pipeline.kinematics.joint_centres.joint_centres`
    and :func:`~sts_pipeline.kinematics.joint_centres.head_point` return them.

    Raises
    ------
    MarkerSetError naming the roles that cannot be computed and the map.
    """
    legs = replace(ms, roles={k: v for k, v in ms.roles.items() if k not in ARM_ROLES})
    res = resolve_marker_set(
        legs,
        MarkerTable(markers),
        static=static_table(static),
        subject_data=subject_data,
        height_m=height_m,
    )
    side = {s: {j: res.points[f"{s}_{j}"] for j in SIDE_ROLES} for s in "LR"}
    methods = {f"{r[0]} {r[2:]}": m for r, m in res.methods.items() if r != "head"}
    methods["marker_set"] = ms.label()
    kind = {"hedo": "hedo", "trunk_substitute": "trunk_substitute"}.get(
        res.head_kind, "head_markers"
    )
    head = HeadPoint(position=res.points["head"], kind=kind, method=res.methods["head"])
    copies: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    for role, per_link in res.copies.items():
        copies.setdefault(role[0], {})[role[2:]] = per_link
    jc = JointCentres(
        left=side["L"], right=side["R"], methods=methods, static_fit=res.static_fit, copies=copies
    )
    return jc, head
