"""Plausibility of what a recording says, checked before anything is computed from it.

A recording can be well-formed and still wrong: analog values scaled x1000 (a wrong
``ANALOG:SCALE``), a single force sample of 1e30, a plate index that names an empty
plate, a meta file whose rates are not numbers, a trial of three frames. Each gives
garbage downstream (a seated load of 900 body weights, a 68 kN m knee torque) with
exit code 0. The checks here turn them into one ``InputError`` line naming the file,
or, for what may be real but is doubtful, a warning that is logged and written into
the stage's JSON (its ``notes``) so that the report shows it.

What is an error and what a warning, with the bounds and why, is documented in
docs/cli_errors.md ("Plausibility of recordings"). The bounds are module constants.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.kinematics.axes import parse_axis

log = logging.getLogger(__name__)

G = 9.81  # [m/s^2]
MIN_FRAMES = 16  # the low-pass and the smoothing spline of the angles need this many
SPIKE_BW = 10.0  # no sit-to-stand loads a plate with ten body weights [BW]
SPIKE_N = 1e5  # without a body mass: 100 kN is ten heavy people [N]
TOTAL_LOAD_BW = (0.5, 2.0)  # median chair + feet load over a trial [BW]
FEET_MAX_MIN_BW = 0.5  # standing puts the body weight on the feet plate [BW]
RESIDUAL_LARGE_PCT_BW = 50.0  # whole-body residual RMS: a missing or doubled plate [% BW]
RESIDUAL_WARN_PCT_BW = 15.0  # doubtful: marker-force sync, scale or COP errors [% BW]


def check_meta_rates(path: str | Path, meta: Mapping[str, Any]) -> None:
    """``marker_rate_hz`` (and ``analog_rate_hz`` unless absent or null: a trc recording
    has no analog data) are positive finite numbers."""
    for key in ("marker_rate_hz", "analog_rate_hz"):
        if key == "analog_rate_hz" and meta.get(key) is None:
            continue
        value = meta.get(key)
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if not (ok and math.isfinite(value) and value > 0):
            raise InputError(path, f"{key} must be a positive number, got {value!r}")


def check_frames(path: str | Path, table: pd.DataFrame) -> None:
    """A trial table has at least ``MIN_FRAMES`` rows."""
    if len(table) < MIN_FRAMES:
        raise InputError(
            path, f"{len(table)} frame(s): a trial needs at least {MIN_FRAMES} (the angle "
            "smoothing and the low-pass filter need them)",
        )  # fmt: skip


def _load(forces: pd.DataFrame, plates: int | tuple[int, ...]) -> np.ndarray | None:
    """|F| of one plate or of the vector sum of a group of plates (any lab axis convention),
    or None when a plate is not in the table."""
    group = (plates,) if isinstance(plates, int) else tuple(plates)
    columns = [[f"fp{p}_F{a}_N" for a in "xyz"] for p in group]
    if not all(c in forces.columns for cols in columns for c in cols):
        return None
    total = sum(forces[cols].to_numpy(float) for cols in columns)
    return np.linalg.norm(total, axis=1)


def check_forces(
    path: str | Path,
    forces: pd.DataFrame,
    *,
    body_mass_kg: float | None,
    chair_plate: int | tuple[int, ...] | None,
    feet_plate: int | tuple[int, ...] | None,
) -> None:
    """Force-plate plausibility against body weight.

    Errors (``InputError`` naming ``path``): a force or moment sample beyond
    ``SPIKE_BW`` body weights (or ``SPIKE_N``), a median chair + feet load outside
    ``TOTAL_LOAD_BW`` (analog scale, wrong plates), a feet plate that never carries
    ``FEET_MAX_MIN_BW`` (an empty plate).
    """
    bw = None if body_mass_kg is None else body_mass_kg * G
    limit = SPIKE_N if bw is None else SPIKE_BW * bw
    t = forces["time_s"].to_numpy(float) if "time_s" in forces.columns else None
    for column in forces.columns:
        if not str(column).endswith(("_N", "_Nm")):
            continue
        unit = "N" if str(column).endswith("_N") else "N m"  # moments: BW x 1 m
        values = np.abs(forces[column].to_numpy(float))
        finite = np.isfinite(values)
        if finite.any() and values[finite].max() > limit:
            i = int(np.flatnonzero(finite)[np.argmax(values[finite])])
            when = "" if t is None else f" at t = {t[i]:.3f} s"
            raise InputError(
                path, f"{column} reaches {values[i]:.3g} {unit}{when}, beyond {limit:.3g} "
                f"({SPIKE_BW:g} body weights, x 1 m for moments): a spike or a wrong analog scale",
            )  # fmt: skip
    if bw is None:
        return
    roles = {"chair": chair_plate, "feet": feet_plate}
    loads = {r: _load(forces, p) for r, p in roles.items() if p is not None}
    loads = {r: v for r, v in loads.items() if v is not None}
    if "feet" in loads:
        feet = loads["feet"]
        peak = np.nanmax(feet) / bw if np.isfinite(feet).any() else 0
        if not peak >= FEET_MAX_MIN_BW:
            raise InputError(
                path, f"feet plate {feet_plate} carries at most {peak:.2f} body weights "
                f"(standing needs ~1): an empty plate or a wrong --feet-plate?",
            )  # fmt: skip
    if len(loads) == 2:
        total = np.nanmedian(sum(loads.values())) / bw
        lo, hi = TOTAL_LOAD_BW
        if not lo <= total <= hi:
            raise InputError(
                path, f"chair + feet plates carry a median {total:.3g} body weights "
                f"(expected {lo:g}..{hi:g}): a wrong analog scale, body mass or plate?",
            )  # fmt: skip


def check_recording(
    folder: Path,
    meta: Mapping[str, Any],
    markers: pd.DataFrame,
    forces: pd.DataFrame,
    *,
    body_mass_kg: float | None,
    chair_plate: int | tuple[int, ...] | None,
    feet_plate: int | tuple[int, ...] | None,
) -> None:
    """Every check of one ingested trial (``folder``: meta.json, markers/forces.parquet)."""
    check_meta_rates(folder / "meta.json", meta)
    check_frames(folder / "markers.parquet", markers)
    check_forces(folder / "forces.parquet", forces, body_mass_kg=body_mass_kg,
                 chair_plate=chair_plate, feet_plate=feet_plate)  # fmt: skip


def residual_notes(path: str | Path, summary: Mapping[str, Any]) -> list[str]:
    """The whole-body residual of an inverse-dynamics summary against body weight.

    Above ``RESIDUAL_WARN_PCT_BW`` a warning, logged and returned as a note for the
    stage's JSON (the report shows the notes). Never an error: unfiltered noisy angles
    (``--lowpass-hz 0``, the thesis setting) give residuals of a body weight with sound
    forces; the force errors this would catch (scale, spikes, an empty plate) are errors
    of ``check_forces`` already.
    """
    pct = summary.get("residual_rms_pct_bw")
    if pct is None or not math.isfinite(pct):
        return []
    if pct <= RESIDUAL_WARN_PCT_BW:
        return []
    large = "forces and motion disagree: plates, scale, body mass, or unfiltered accelerations"
    why = large if pct > RESIDUAL_LARGE_PCT_BW else "marker-force sync, scale or COP errors?"
    note = (f"plausibility warning: whole-body residual RMS {pct:.3g} % of body weight "
            f"(above {RESIDUAL_WARN_PCT_BW:g} %): {why}")  # fmt: skip
    log.warning("%s: %s", path, note)
    return [note]


EVENT_TIMES = ("seat_off_s", "sit_down_s", "seat_on_s")
RISE_TIMES = ("start_s", "seat_off_s", "standing_s", "sit_down_s", "seat_on_s")


def check_events(
    events_file: str | Path, events: Mapping[str, Any], table_file: str | Path, time_s
) -> None:
    """The events JSON belongs to the sagittal table it is read with.

    Every event time it holds (seat-off, sit-down, seat-on, each rise's start, seat-off,
    standing...) must lie on the table's clock (within one sample of its first and last
    sample): otherwise it is an ``InputError`` naming the events file (events of another,
    longer trial; times in frames or ms). A trial name that differs from the table's file
    stem is logged as a warning only: the file contract names tables by trial, but a table
    written by hand may be named otherwise. Non-numeric times are left to the readers'
    own checks.
    """
    t = np.asarray(time_s, dtype=float)
    if t.size < 2:
        return
    tol = float(np.median(np.diff(t)))
    lo, hi = float(t[0]) - tol, float(t[-1]) + tol
    found = [(key, events.get(key)) for key in EVENT_TIMES]
    rises = events.get("rises")
    for k, rise in enumerate(rises if isinstance(rises, list) else []):
        if isinstance(rise, Mapping):
            found += [(f"rises[{k}].{key}", rise.get(key)) for key in RISE_TIMES]
    for key, value in found:
        if isinstance(value, bool) or not isinstance(value, int | float):
            continue
        if not (math.isfinite(value) and lo <= value <= hi):
            raise InputError(
                events_file,
                f"{key} = {value:g} s is outside the sagittal table {table_file} "
                f"({t[0]:g} .. {t[-1]:g} s): events of another trial?",
            )
    trial, stem = events.get("trial"), Path(table_file).name.removesuffix(".parquet")
    if isinstance(trial, str) and trial != stem:
        log.warning(
            "%s: events of trial %r read with the sagittal table %s (another trial?)",
            events_file,
            trial,
            table_file,
        )


FORWARD_AXIS_MAX_DEG = 45.0  # beyond: another plane (90 deg) or a mirrored trial (180 deg)


def forward_axis_note(
    meta_path: str | Path, lab_frame: Mapping[str, Any] | None, forward_axis: str
) -> str | None:
    """A warning when an explicit ``--forward-axis`` disagrees with the direction of
    progression detected from the markers (meta.json ``lab_frame.forward_axis``) by more
    than FORWARD_AXIS_MAX_DEG, else None.

    A warning, not an error: the option exists to override a detection that is wrong, so
    the user may be right; but a perpendicular axis projects onto the frontal plane and an
    opposite one mirrors the trial, so the note goes into the events JSON (the report
    shows it) and the log.
    """
    detected = (lab_frame or {}).get("forward_axis")
    if forward_axis == "auto" or detected is None:
        return None
    try:
        d = np.asarray(detected, dtype=float).reshape(3)
        g = np.asarray(parse_axis(forward_axis), dtype=float).reshape(3)
    except (TypeError, ValueError):
        return None
    cos = float(d @ g / (np.linalg.norm(d) * np.linalg.norm(g)))
    angle = math.degrees(math.acos(max(-1.0, min(1.0, cos))))
    if not angle > FORWARD_AXIS_MAX_DEG:
        return None
    return (
        f"--forward-axis {forward_axis} is {angle:.0f} deg from the direction of progression "
        f"detected from the markers ({np.round(d, 2).tolist()}, {meta_path}): the sagittal "
        "plane may be the wrong one (90 deg) or the trial mirrored (180 deg)"
    )
