"""Read a marker-set map (YAML, schema-validated) into a ``MarkerSet``.

A map is named by a path to a YAML file or by the name of a shipped map
(``plug-in-gait``, ``opencap``, ``opensim-medial-lateral``; files in
``sts_pipeline/data/markersets/``). The schema is ``markerset.schema.yaml`` beside them;
docs/real_data.md ("Marker-set maps") explains how to write one.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cache
from pathlib import Path

import jsonschema
import pandas as pd
import yaml

from sts_pipeline.errors import InputError
from sts_pipeline.kinematics.joint_centres import MarkerError
from sts_pipeline.kinematics.markerset import LINKS_AT, MarkerSet, Role, joint_centres_from_map

MAPS_DIR = Path(__file__).resolve().parent.parent / "data" / "markersets"
SCHEMA = MAPS_DIR / "markerset.schema.yaml"


def shipped_marker_sets() -> list[str]:
    """Names of the maps shipped with the package."""
    return sorted(p.stem for p in MAPS_DIR.glob("*.yaml") if p != SCHEMA)


@cache
def _schema() -> dict:
    return yaml.safe_load(SCHEMA.read_text())


def marker_set_path(name_or_path: str | Path) -> Path:
    """The file of a map: a shipped map's name, or a path."""
    p = Path(name_or_path)
    if p.suffix.lower() in (".yaml", ".yml") or p.exists():
        return p
    if str(name_or_path) in shipped_marker_sets():
        return MAPS_DIR / f"{name_or_path}.yaml"
    raise InputError(
        None,
        f"--marker-set {name_or_path!r}: neither a YAML file nor a shipped map "
        f"({', '.join(shipped_marker_sets())})",
    )


def _origin(path: Path) -> str:
    """Where a map was read from, as messages and the events JSON say it: a shipped map by its
    place in the package (``sts_pipeline/data/markersets/opencap.yaml``), so that no output
    depends on where the project is cloned; another map by its path as given."""
    try:
        inside = path.resolve().relative_to(MAPS_DIR)
    except ValueError:
        return str(path)
    return (MAPS_DIR.relative_to(MAPS_DIR.parents[2]) / inside).as_posix()


def read_marker_set(name_or_path: str | Path) -> MarkerSet:
    """Read and validate a marker-set map.

    Raises
    ------
    InputError naming the file and the first schema violation (with its location).
    """
    path = marker_set_path(name_or_path)
    if not path.is_file():
        raise InputError(path, "marker-set map not found")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise InputError(path, f"not a YAML marker-set map ({str(exc).splitlines()[0]})") from None
    try:
        jsonschema.validate(data, _schema())
    except jsonschema.ValidationError as exc:
        where = "/".join(str(k) for k in exc.absolute_path) or "top level"
        raise InputError(path, f"invalid marker-set map at {where}: {exc.message}") from None
    segments = data.get("segments") or {}
    roles = {}
    for name, spec in data["roles"].items():
        spec = dict(spec)
        segment = spec.pop("segment", None)
        prefer = bool(spec.pop("prefer_static", False))
        if len(spec) != 1:
            raise InputError(path, f"role {name}: exactly one source method, got {sorted(spec)}")
        links: dict[str, str] = {}
        if isinstance(segment, Mapping):  # one cluster per link ending at the joint
            links, segment = {str(k): str(v) for k, v in segment.items()}, None
            allowed = LINKS_AT.get(name[2:], ()) if name[:2] in ("L_", "R_") else ()
            wrong = sorted(set(links) - set(allowed))
            if wrong:
                raise InputError(
                    path,
                    f"role {name}: segment per link names {', '.join(wrong)}, but the links "
                    f"ending at it are {', '.join(allowed) or 'none (use one segment name)'}",
                )
        for seg in [segment, *links.values()]:
            if seg is not None and seg not in segments:
                raise InputError(path, f"role {name}: segment {seg!r} is not under segments")
        roles[name] = Role(source=spec, segment=segment, prefer_static=prefer, links=links)
    return MarkerSet(
        name=str(data["name"]),
        origin=_origin(path),
        roles=roles,
        segments={k: tuple(v) for k, v in segments.items()},
        foot_markers=tuple(data.get("foot_markers") or ()),
    )


def first_fitting_map(
    markers: pd.DataFrame,
    *,
    static: pd.DataFrame | None,
    subject_data: Mapping | None = None,
    height_m: float | None = None,
    preferred: str | None = None,
) -> tuple[MarkerSet | None, dict[str, str]]:
    """The first shipped map (``preferred`` first, then by name) that computes every role on
    a trial (``markers``) with its static pose (``static``, or None), and what each map tried
    before it misses (map name -> the MarkerError's line); None when no map fits."""
    names = shipped_marker_sets()
    if preferred in names:
        names.remove(preferred)
        names.insert(0, preferred)
    misses: dict[str, str] = {}
    for name in names:
        ms = read_marker_set(name)
        try:
            joint_centres_from_map(ms, markers, static=static, subject_data=subject_data,
                                   height_m=height_m)  # fmt: skip
        except MarkerError as exc:
            misses[name] = str(exc)
            continue
        return ms, misses
    return None, misses
