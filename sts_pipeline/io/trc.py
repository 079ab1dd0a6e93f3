"""Read OpenSim ``.trc`` markers and an optional ``.mot`` of ground reactions into SI arrays.

``.trc`` (tab separated): line 1 ``PathFileType``, line 2 the header keys
(``DataRate``, ``NumFrames``, ``NumMarkers``, ``Units``, ``OrigDataStartFrame``...),
line 3 their values, line 4 ``Frame#  Time  name  ""  ""  name ...``, line 5
``X1 Y1 Z1 ...``, then one row per frame. Empty cells and NaN are missing samples.

``.mot`` (OpenSim storage): header lines up to ``endheader``, then a row of
column names and the data. Each force is recognised by its ``<prefix>force_vx``
column, with ``<prefix>force_v{x,y,z}`` (force on the body, N),
``<prefix>force_p{x,y,z}`` (point of application, m) and optionally
``<prefix>torque_{x,y,z}`` (free moment, N m); e.g. ``ground_force_vx``,
``1_ground_force_vx``, ``r_ground_force_vx``. The moment is written about the
lab origin (``M = p x F + T``) and the point ``p`` is the centre of pressure.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from sts_pipeline.errors import InputError
from sts_pipeline.io.c3d import LENGTH_UNITS_M, PlateRecord, Recording


def read_trc(path: str | Path, *, mot: str | Path | None = None) -> Recording:
    """Read a ``.trc`` file (and optionally a ``.mot`` of ground reactions).

    Parameters
    ----------
    path : the .trc file
    mot : an OpenSim .mot file with ground reactions on the same clock, or None

    Returns
    -------
    Recording
        Markers in metres; plates from the .mot (corners unknown: NaN).

    Raises
    ------
    InputError
        Missing or malformed file, no point data, unknown units.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found")
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except UnicodeDecodeError:
        raise InputError(path, "not a trc file (not a text file)") from None
    except OSError as exc:
        raise InputError(path, f"cannot read file ({exc.strerror})") from None
    lines = text.splitlines()
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise InputError(path, "not a trc file (first line is not 'PathFileType ...')")
    keys = lines[1].split("\t")
    values = lines[2].split("\t")
    header = {k.strip(): v.strip() for k, v in zip(keys, values, strict=False) if k.strip()}
    try:
        rate = float(header["DataRate"])
        n_markers_declared = int(header.get("NumMarkers", "-1"))
        units = header["Units"]
    except (KeyError, ValueError) as exc:
        raise InputError(path, f"malformed trc header ({exc})") from None
    if units.strip().lower() not in LENGTH_UNITS_M:
        raise InputError(path, f"unknown point units {units!r} (trc Units; expected mm, cm or m)")
    scale = LENGTH_UNITS_M[units.strip().lower()]
    if not np.isfinite(rate) or rate <= 0:
        raise InputError(path, f"invalid DataRate {rate}")

    names_row = lines[3].split("\t")
    if len(names_row) < 2 or names_row[0].strip() != "Frame#":
        raise InputError(path, "malformed trc header (line 4 does not start with 'Frame#')")
    names = [n.strip() for n in names_row[2:] if n.strip()]
    if n_markers_declared >= 0 and n_markers_declared != len(names):
        raise InputError(
            path, f"NumMarkers is {n_markers_declared} but line 4 names {len(names)} markers"
        )
    if not names:
        raise InputError(path, "no point data (no marker names)")

    ncol = 2 + 3 * len(names)
    rows = []
    for lineno, line in enumerate(lines[5:], start=6):
        if not line.strip():
            continue
        cells = line.split("\t")
        if len(cells) < ncol:
            if len(cells) >= 2 and all(not c.strip() for c in cells[2:]):
                cells = cells + [""] * (ncol - len(cells))
            else:
                raise InputError(path, f"line {lineno}: {len(cells)} fields, expected {ncol}")
        try:
            rows.append([float(c) if c.strip() else np.nan for c in cells[:ncol]])
        except ValueError:
            raise InputError(path, f"line {lineno}: a value is not a number") from None
    if not rows:
        raise InputError(path, "no point data (no frames)")
    data = np.asarray(rows)
    frames, times = data[:, 0], data[:, 1]
    declared = header.get("NumFrames")
    if declared is not None and declared.isdigit() and int(declared) != len(data):
        raise InputError(path, f"NumFrames is {declared} but the file has {len(data)} rows")
    points = data[:, 2:].reshape(len(data), len(names), 3) * scale
    first_frame = int(frames[0]) if np.isfinite(frames[0]) else 1
    t0 = float(times[0]) if np.isfinite(times[0]) else 0.0

    plates: tuple[PlateRecord, ...] = ()
    analog_rate: float | None = None
    n_analog = 0
    notes = ["trc: time 0 = first row's Time"]
    if mot is not None:
        plates, analog_rate, n_analog = read_mot(mot, t0=t0)
        notes.append(f"ground reactions from {Path(mot).name}; moments about the lab origin")
    return Recording(
        format="trc",
        marker_rate_hz=rate,
        first_frame=first_frame,
        labels=tuple(_unique(names)),
        points_m=points,
        point_units=units,
        analog_rate_hz=analog_rate,
        n_analog=n_analog,
        plates=plates,
        events=(),
        subject_data={"body_mass_kg": None, "height_m": None},
        notes=tuple(notes),
    )


def _unique(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n}_{seen[n]}")
    return out


def read_mot(path: str | Path, *, t0: float = 0.0) -> tuple[tuple[PlateRecord, ...], float, int]:
    """Read an OpenSim ``.mot`` of ground reactions.

    Parameters
    ----------
    path : the .mot file
    t0 : time of the marker file's first frame on the .mot clock [s]

    Returns
    -------
    plates, rate_hz, n_samples
        The .mot must start at ``t0`` (within half a sample) so that sample
        ``i`` is at trial time ``i / rate_hz``.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found")
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (UnicodeDecodeError, OSError):
        raise InputError(path, "not a mot file (not readable text)") from None
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise InputError(path, "not a mot file (no 'endheader' line)") from None
    cols = lines[end + 1].split()
    if not cols or cols[0].lower() != "time":
        raise InputError(path, "malformed mot (first column is not 'time')")
    try:
        body = [line.split() for line in lines[end + 2 :] if line.strip()]
        data = np.array([[float(v) for v in row] for row in body])
    except ValueError:
        raise InputError(path, "malformed mot (a value is not a number)") from None
    if data.ndim != 2 or data.shape[0] < 2 or data.shape[1] != len(cols):
        raise InputError(path, "malformed mot (rows do not match the column names)")
    index = {c: i for i, c in enumerate(cols)}
    t = data[:, 0]
    dt = np.diff(t)
    rate = 1.0 / float(np.median(dt))
    if not np.all(dt > 0) or np.max(np.abs(dt - 1.0 / rate)) > 0.01 / rate:
        raise InputError(path, "mot time column is not uniformly sampled")
    if abs(t[0] - t0) > 0.5 / rate:
        raise InputError(path, f"mot starts at t = {t[0]:g} s but the markers at {t0:g} s")
    plates = []
    for c in cols:
        m = re.fullmatch(r"(.*)force_vx", c)
        if not m:
            continue
        base = m.group(1)
        try:
            f = data[:, [index[f"{base}force_v{a}"] for a in "xyz"]]
            p = data[:, [index[f"{base}force_p{a}"] for a in "xyz"]]
        except KeyError as exc:
            raise InputError(path, f"mot force {base!r}: missing column {exc}") from None
        tq = (
            data[:, [index[f"{base}torque_{a}"] for a in "xyz"]]
            if all(f"{base}torque_{a}" in index for a in "xyz")
            else np.zeros_like(f)
        )
        plates.append(
            PlateRecord(
                index=len(plates) + 1,
                type="mot",
                force_N=f,
                moment_Nm=np.cross(p, f) + tq,
                origin_m=np.zeros(3),
                corners_m=np.full((4, 3), np.nan),
                normal=None,
                cop_m=p,
            )
        )
    if not plates:
        raise InputError(path, "no ground reaction columns (*force_vx) in the mot")
    return tuple(plates), rate, int(data.shape[0])
