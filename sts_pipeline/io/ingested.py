"""One ingest folder as ``sts sagittal`` reads it (``results/ingest/{subject}/{trial}/``).

:func:`read_ingested` reads ``meta.json`` (its ``subject_data``, ``lab_frame`` and
``plates`` of the right kind), ``markers.parquet`` and ``forces.parquet`` (ingest always
writes both) and, where there is one, the static trial's ``static.parquet``, and runs every
check of the recording (:func:`sts_pipeline.io.plausibility.check_recording`). A bad file
is an ``InputError`` naming it. The folder's layout is docs/contracts.md, section "ingest".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_json, read_parquet
from sts_pipeline.io.plausibility import check_recording
from sts_pipeline.kinematics.markerset import static_table

#: the kinds of meta.json's optional entries
META_KINDS = (("subject_data", dict), ("lab_frame", dict), ("plates", list))


@dataclass(frozen=True)
class IngestedTrial:
    """One ingest folder's content.

    Attributes
    ----------
    folder : the ingest folder
    meta : meta.json
    markers, forces : the marker and plate tables
    static : the static trial's pose (``static.parquet``), or None without the file
    """

    folder: Path
    meta: dict[str, Any]
    markers: pd.DataFrame
    forces: pd.DataFrame
    static: pd.DataFrame | None

    @property
    def meta_path(self) -> Path:
        return self.folder / "meta.json"

    @property
    def markers_path(self) -> Path:
        return self.folder / "markers.parquet"

    @property
    def forces_path(self) -> Path:
        return self.folder / "forces.parquet"

    @property
    def static_path(self) -> Path:
        return self.folder / "static.parquet"

    def inputs(self) -> list[Path]:
        """The files the trial's outputs derive from (provenance): meta, markers, forces and a
        static pose that is not empty."""
        paths = [p for p in (self.meta_path, self.markers_path, self.forces_path) if p.is_file()]
        if static_table(self.static) is not None:
            paths.append(self.static_path)
        return paths


def read_meta(path: Path) -> dict[str, Any]:
    """meta.json with its optional entries of the kinds ``META_KINDS`` names."""
    meta = read_json(path)
    for key, kind in META_KINDS:
        if meta.get(key) is not None and not isinstance(meta[key], kind):
            raise InputError(path, f"{key} is a {type(meta[key]).__name__}, not a {kind.__name__}")
    return meta


def read_ingested(
    folder: Path,
    *,
    body_mass_kg: float | None,
    chair_plate: int | tuple[int, ...] | None,
    feet_plate: int | tuple[int, ...] | None,
    warn: Callable[[str], None] | None = None,
) -> IngestedTrial:
    """Read and check one ingest folder (module doc); ``warn`` is told when plates were
    recorded and neither ``chair_plate`` nor ``feet_plate`` uses one."""
    ing = IngestedTrial(folder, {}, pd.DataFrame(), pd.DataFrame(), None)
    meta = read_meta(ing.meta_path)
    if chair_plate is None and feet_plate is None and meta.get("plates") and warn is not None:
        warn(f"{ing.meta_path}: {len(meta['plates'])} force plate(s) recorded, none used "
             "(--chair-plate, --feet-plate)")  # fmt: skip
    markers = read_parquet(ing.markers_path, columns=["time_s"])
    forces = read_parquet(ing.forces_path, columns=["time_s"])  # ingest always writes it
    check_recording(folder, meta, markers, forces, body_mass_kg=body_mass_kg,
                    chair_plate=chair_plate, feet_plate=feet_plate)  # fmt: skip
    static = read_parquet(ing.static_path) if ing.static_path.is_file() else None
    return IngestedTrial(folder, meta, markers, forces, static)
