"""One recording (c3d, or OpenSim trc + optional mot) as the SI tables of ``sts ingest``.

:func:`read_recording` reads a file by its extension (:mod:`sts_pipeline.io.c3d`,
:mod:`sts_pipeline.io.trc`); :func:`ingest_recording` fills marker gaps
(:mod:`sts_pipeline.io.gaps`), detects the lab frame (:mod:`sts_pipeline.io.labframe`),
resolves the sign of the plate forces, computes each plate's centre of pressure
(:func:`plate_cop`) and builds the ``markers`` and ``forces`` tables and the
``meta.json`` content of docs/contracts.md (section "ingest"). The stage edge
(:mod:`sts_pipeline.stages.ingest`) writes them.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.c3d import PlateRecord, Recording, read_c3d
from sts_pipeline.io.gaps import check_required, fill_gaps
from sts_pipeline.io.labframe import LabFrame, detect_lab_frame
from sts_pipeline.io.settings import IngestSettings
from sts_pipeline.io.trc import read_trc

log = logging.getLogger(__name__)

# the declared options' defaults (io.settings.IngestSettings)
DEFAULT_MAX_GAP_S: float = IngestSettings.max_gap_s
DEFAULT_COP_MIN_FORCE_N: float = IngestSettings.cop_min_force_n
DEFAULT_COP_MARGIN_M: float = IngestSettings.cop_margin_m


@dataclass(frozen=True)
class IngestResult:
    """Everything ``sts ingest`` writes, before serialisation.

    Parameters
    ----------
    markers : time_s + NAME_{x,y,z}_m columns, marker rate [s, m]
    forces : time_s + fp{p}_... columns, analog rate [s, N, N m, m]
    lab_frame : detected vertical/forward/lateral axes
    recording : the recording as read (rates, plates, events, subject data)
    gaps_filled : marker -> frames filled
    gaps_unfilled : marker -> [[t0, t1], ...] spans left NaN [s]
    force_sign : +1 when the file stores the force on the body, -1 when it
        stores the force on the plate (negated on output)
    warnings : remarks for the user (also logged)
    """

    markers: pd.DataFrame
    forces: pd.DataFrame
    lab_frame: LabFrame
    recording: Recording
    gaps_filled: dict[str, int]
    gaps_unfilled: dict[str, list[list[float]]]
    force_sign: int
    force_sign_method: str
    warnings: tuple[str, ...] = field(default=())

    def meta(self, *, subject: str, trial: str, source_file: str) -> dict[str, Any]:
        """The ``meta.json`` content (without provenance), docs/contracts.md "ingest"."""
        rec = self.recording
        return {
            "subject": subject,
            "trial": trial,
            "source_file": source_file,
            "format": rec.format,
            "marker_rate_hz": rec.marker_rate_hz,
            "analog_rate_hz": rec.analog_rate_hz,
            "n_frames": rec.n_frames,
            "first_frame": rec.first_frame,
            "duration_s": (rec.n_frames - 1) / rec.marker_rate_hz,
            "point_units": rec.point_units,
            "lab_frame": self.lab_frame.to_json(),
            "plates": [
                {
                    "index": p.index,
                    "corners_m": p.corners_m if np.isfinite(p.corners_m).all() else None,
                    "origin_m": p.origin_m,
                    "type": p.type,
                }
                for p in rec.plates
            ],
            "events": [
                {"label": e.label, "context": e.context, "time_s": e.time_s} for e in rec.events
            ],
            "subject_data": rec.subject_data,
            "gaps": {"filled": self.gaps_filled, "unfilled": self.gaps_unfilled},
            "forces_as_read": {
                "sign": self.force_sign,
                "stored_force": "on the body" if self.force_sign > 0 else "on the plate",
                "method": self.force_sign_method,
            },
            "notes": list(rec.notes),
            "warnings": list(self.warnings),
        }


def plate_cop(
    plate: PlateRecord,
    force: np.ndarray,
    moment: np.ndarray,
    *,
    vertical: np.ndarray,
    min_force_n: float,
    margin_m: float,
) -> np.ndarray:
    """Centre of pressure of one plate in the lab frame, NaN where it is not defined.

    With the moment ``M`` about the surface centre ``o`` and the surface
    normal ``n``, the wrench is ``M = r x F + T_z n`` with ``r`` in the surface,
    so ``n x M = r (n . F)`` and ``COP = o + (n x M) / (n . F)``.

    Parameters
    ----------
    plate : the plate (origin, normal, corners, or a COP given by the source)
    force : force, shape (n, 3) [N]
    moment : moment about ``plate.origin_m`` (same sign convention), shape (n, 3) [N m]
    vertical : unit up vector, shape (3,)
    min_force_n : COP is NaN where |F . vertical| is below this [N]
    margin_m : COP is NaN where it lies farther than this outside the plate [m]

    Returns
    -------
    cop : shape (n, 3) [m]
    """
    fv = force @ vertical
    with np.errstate(divide="ignore", invalid="ignore"):
        if plate.cop_m is not None:
            cop = np.array(plate.cop_m, dtype=float, copy=True)
        else:
            n = plate.normal if plate.normal is not None else vertical
            cop = plate.origin_m + np.cross(n, moment) / (force @ n)[:, None]
    bad = ~(np.abs(fv) >= min_force_n) | ~np.isfinite(cop).all(axis=1)
    corners = plate.corners_m
    if np.isfinite(corners).all() and plate.normal is not None:
        ax = corners[0] - corners[1]
        ax /= np.linalg.norm(ax)
        ay = np.cross(plate.normal, ax)
        rel_c = corners - plate.origin_m
        rel = np.nan_to_num(cop - plate.origin_m)
        for axis in (ax, ay):
            lo, hi = (rel_c @ axis).min() - margin_m, (rel_c @ axis).max() + margin_m
            along = rel @ axis
            bad |= (along < lo) | (along > hi)
    cop[bad] = np.nan
    return cop


def ingest_recording(
    rec: Recording,
    *,
    max_gap_s: float = DEFAULT_MAX_GAP_S,
    cop_min_force_n: float = DEFAULT_COP_MIN_FORCE_N,
    cop_margin_m: float = DEFAULT_COP_MARGIN_M,
    required_markers: Sequence[str] = (),
    source: str | None = None,
) -> IngestResult:
    """Gap-fill, detect the lab frame, resolve the force sign, build the output tables.

    Parameters
    ----------
    rec : the recording as read by :mod:`sts_pipeline.io.c3d` / :mod:`~sts_pipeline.io.trc`
    max_gap_s : longest interior gap filled by cubic interpolation [s]
    cop_min_force_n : vertical-force threshold below which the COP is NaN [N]
    cop_margin_m : COP farther than this outside its plate is NaN [m]
    required_markers : markers that must exist and have no gap longer than ``max_gap_s``
    source : file name for error messages

    Returns
    -------
    IngestResult
    """
    labels = list(rec.labels)
    gaps = fill_gaps(rec.points_m, labels=labels, rate_hz=rec.marker_rate_hz, max_gap_s=max_gap_s)
    check_required(
        gaps, labels=labels, required=required_markers, source=source, max_gap_s=max_gap_s
    )
    lab = detect_lab_frame(
        labels=labels,
        points=gaps.points_m,
        plate_forces=[p.force_N for p in rec.plates],
        plate_normals=[p.normal for p in rec.plates],
        plate_origins=[p.origin_m for p in rec.plates],
        force_threshold_n=cop_min_force_n,
        source=source,
    )
    up = lab.vertical_axis
    warnings: list[str] = []

    # force sign: a plate can only push the body up, so the loaded vertical force is positive
    sign, sign_method = 1, "no loaded plate: forces kept as read"
    if rec.plates:
        total = np.sum([np.nan_to_num(p.force_N) @ up for p in rec.plates], axis=0)
        loaded = np.abs(total) >= cop_min_force_n
        if loaded.any():
            med = float(np.median(total[loaded]))
            sign = 1 if med > 0 else -1
            sign_method = (
                f"median vertical ({lab.vertical_label}) component of the summed plate force over "
                f"{int(loaded.sum())} loaded samples is {med:+.1f} N as read"
                + ("" if sign > 0 else ": the file stores the force on the plate, negated")
            )
    columns: dict[str, np.ndarray] = {}
    n_a = rec.n_analog
    if rec.analog_rate_hz:
        columns["time_s"] = np.arange(n_a) / rec.analog_rate_hz
    else:
        columns["time_s"] = np.zeros(0)  # no analog clock: an empty table
    for p in rec.plates:
        f = sign * np.asarray(p.force_N, dtype=float)
        m = sign * np.asarray(p.moment_Nm, dtype=float)
        cop = plate_cop(p, f, m, vertical=up, min_force_n=cop_min_force_n, margin_m=cop_margin_m)
        fv = f @ up
        if (fv < -cop_min_force_n).sum() > 0.05 * max(1, (np.abs(fv) >= cop_min_force_n).sum()):
            warnings.append(
                f"plate {p.index}: vertical force below -{cop_min_force_n:g} N in "
                f"{int((fv < -cop_min_force_n).sum())} samples (pulling the body down?)"
            )
        for k, a in enumerate("xyz"):
            columns[f"fp{p.index}_F{a}_N"] = f[:, k]
        for k, a in enumerate("xyz"):
            columns[f"fp{p.index}_M{a}_Nm"] = m[:, k]
        for k, a in enumerate("xyz"):
            columns[f"fp{p.index}_COP{a}_m"] = cop[:, k]
    forces = pd.DataFrame(columns)

    n = rec.n_frames
    mcols: dict[str, np.ndarray] = {"time_s": np.arange(n) / rec.marker_rate_hz}
    for j, name in enumerate(labels):
        for k, a in enumerate("xyz"):
            mcols[f"{name}_{a}_m"] = gaps.points_m[:, j, k]
    markers = pd.DataFrame(mcols)
    for w in warnings:
        log.warning("%s: %s", source, w)
    return IngestResult(
        markers=markers,
        forces=forces,
        lab_frame=lab,
        recording=rec,
        gaps_filled=gaps.filled,
        gaps_unfilled=gaps.unfilled,
        force_sign=sign,
        force_sign_method=sign_method,
        warnings=tuple(warnings),
    )


def static_pose(rec: Recording) -> pd.DataFrame:
    """The mean pose of a static (calibration) trial: one row, ``NAME_{x,y,z}_m`` [m].

    Each coordinate is the median over the frames where the marker is visible (robust
    to a few stray frames); a marker never visible is left out.
    """
    cols: dict[str, list[float]] = {}
    with np.errstate(all="ignore"):
        for j, name in enumerate(rec.labels):
            p = np.asarray(rec.points_m[:, j, :], dtype=float)
            ok = np.isfinite(p).all(axis=1)
            if not ok.any():
                continue
            med = np.median(p[ok], axis=0)
            for k, a in enumerate("xyz"):
                cols[f"{name}_{a}_m"] = [float(med[k])]
    return pd.DataFrame(cols)


STATIC_BLOCK_S = 0.5  # block length of the static trial's load means [s]


def static_plate_load(
    rec: Recording, *, vertical: np.ndarray, block_s: float = STATIC_BLOCK_S
) -> dict[str, Any]:
    """The static trial's vertical load on each plate: meta.json ``static.forces``.

    The sign is resolved as for a trial (the summed vertical force is positive: the force
    on the body); each plate's vertical force (along ``vertical``, the trial's up axis,
    NaN samples left out) is averaged over the whole trial and over consecutive
    ``block_s`` blocks (whose spread gives the mean's standard error downstream:
    :func:`sts_pipeline.kinematics.body_load.static_body_mass`).

    Raises
    ------
    InputError if the recording has no plates or no analog clock.
    """
    if not rec.plates or not rec.analog_rate_hz:
        raise InputError(None, "the static force file has no force plates")
    rate = float(rec.analog_rate_hz)
    fy = {p.index: np.asarray(p.force_N, dtype=float) @ vertical for p in rec.plates}
    total = np.sum([np.nan_to_num(v) for v in fy.values()], axis=0)
    sign = 1.0 if np.median(total) >= 0 else -1.0
    n = len(total)
    per_block = max(1, int(round(block_s * rate)))
    n_blocks = n // per_block
    plates = []
    for index, v in fy.items():
        v = sign * v
        blocks = [
            float(np.nanmean(v[k * per_block : (k + 1) * per_block]))
            if np.isfinite(v[k * per_block : (k + 1) * per_block]).any()
            else float("nan")
            for k in range(n_blocks)
        ]
        plates.append(
            {
                "index": int(index),
                "vertical_mean_N": float(np.nanmean(v)) if np.isfinite(v).any() else None,
                "block_means_N": blocks,
            }
        )
    return {
        "rate_hz": rate,
        "n_samples": int(n),
        "span_s": [0.0, float((n - 1) / rate)],
        "block_s": per_block / rate,
        "sign": int(sign),
        "plates": plates,
        "method": (
            "vertical force on the body per plate (the trial's vertical axis), mean over the "
            f"trial and over {per_block / rate:g} s blocks"
        ),
    }


def static_meta(
    rec: Recording,
    pose: pd.DataFrame,
    *,
    vertical: np.ndarray,
    source_file: str,
    forces_file: str | None = None,
) -> dict[str, Any]:
    """The meta.json ``static`` entry of a static trial: its markers and, with a force file,
    its plate loads (:func:`static_plate_load`).

    Raises
    ------
    InputError naming the file when the pose has no visible marker or the force file has
    no plates.
    """
    if pose.shape[1] == 0:
        raise InputError(source_file, "static trial has no visible marker")
    out: dict[str, Any] = {
        "source_file": source_file,
        "n_frames": rec.n_frames,
        "markers": sorted({c[: -len("_x_m")] for c in pose.columns if c.endswith("_x_m")}),
        "pose": "median over the visible frames of each marker",
    }
    if forces_file:
        try:
            load = static_plate_load(rec, vertical=vertical)
        except InputError as exc:
            raise InputError(forces_file, exc.message) from None
        out["forces"] = {"source_file": forces_file, **load}
    return out


def empty_static_pose() -> pd.DataFrame:
    """The ``static.parquet`` of a trial without a static trial: no rows, no markers."""
    return pd.DataFrame({})


def read_recording(
    path: str | Path, *, mot: str | Path | None = None, isolate: bool = False
) -> Recording:
    """Read a .c3d or .trc file (format from the extension).

    ``isolate`` reads a c3d in a child process (see :func:`sts_pipeline.io.c3d.read_c3d`).
    """
    path = Path(path)
    if not path.exists():
        raise InputError(path, "file not found")
    if not path.is_file():
        raise InputError(path, "not a file")
    suffix = path.suffix.lower()
    if suffix == ".c3d":
        if mot is not None:
            raise InputError(mot, "--mot is only for .trc recordings (c3d files carry plates)")
        return read_c3d(path, isolate=isolate)
    if suffix == ".trc":
        return read_trc(path, mot=mot)
    raise InputError(path, f"not a c3d or trc file (extension {path.suffix or 'none'!r})")
