"""Read OpenSim ``.trc`` markers and an optional ``.mot`` of ground reactions into SI arrays.

``.trc`` (tab separated): line 1 ``PathFileType``, line 2 the header keys
(``DataRate``, ``NumFrames``, ``NumMarkers``, ``Units``, ``OrigDataStartFrame``...),
line 3 their values, line 4 ``Frame#  Time  name  ""  ""  name ...``, line 5
``X1 Y1 Z1 ...``, then one row per frame. Empty cells and NaN are missing samples.

``.mot``/``.sto`` (OpenSim storage): header lines up to ``endheader``, then a row of
column names and the data. Force sets are found by column pattern
(:func:`_force_sets`): ``<head>force[<k>]_v{x,y,z}`` is the force on the body (N),
``..._p{x,y,z}`` its point of application (m), and the moment (N m) is
``<head>torque[<k>]_{x,y,z}``, ``<head>moment[<k>]_{x,y,z}`` or ``..._m{x,y,z}``; the
plate is named by ``head`` and its number ``k`` (written ``force<k>`` or ``force_<k>``).
That covers the OpenSim layouts ``ground_force_vx`` / ``1_ground_force_vx`` /
``r_ground_force_vx`` (one set per prefix, numbered in file order) and
``ground_force1_vx ... ground_torque1_x``, and the AddBiomechanics / OpenCap layout
``ground_force_1_vx ... ground_force_1_px ... ground_force_1_mx`` (docs/ingest.md). The
moment is the free moment about the point (OpenSim's ExternalForce convention; the
AddBiomechanics file has only the vertical component non-zero, which only a moment about
the COP can be); it is written about the lab origin (``M = p x F + T``) and the point
``p`` is the centre of pressure. A sample whose force reads exactly zero is unloaded (a
processing threshold zeroes small loads and writes the point as 0, 0, 0): its point is
NaN and its moment zero.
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
    row_lines = []
    for lineno, line in enumerate(lines[5:], start=6):
        if not line.strip():
            continue
        row_lines.append(lineno)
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
    # the Time column where the file gives one (a blank column is allowed: DataRate is
    # the clock), else Frame#: a repeated or unordered row is an error, not a frame
    for column, clock in (("Time", times), ("Frame#", frames)):
        given = np.flatnonzero(np.isfinite(clock))
        if len(given) < 2:
            continue
        bad = _first_not_increasing(clock[given])
        if bad is not None:
            k, k0 = given[bad], given[bad - 1]
            raise InputError(
                path,
                f"{column} does not increase at line {row_lines[k]} ({clock[k]:g} after "
                f"{clock[k0]:g}): repeated or unordered rows",
            )
        break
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
        # the last marker frame's interval, as a c3d's analog samples cover it
        t_end = t0 + len(data) / rate
        plates, analog_rate, n_analog = read_mot(mot, t0=t0, t_end=t_end)
        notes.append(f"ground reactions from {Path(mot).name}; moments about the lab origin")
        idle = [p.index for p in plates if not np.nan_to_num(p.force_N).any()]
        if idle:
            notes.append(
                "plate(s) " + ", ".join(map(str, idle)) + " read exactly zero throughout: unloaded"
            )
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


def format_trc(
    name: str,
    labels: list[str],
    points_m: np.ndarray,
    *,
    rate_hz: float,
    units: str = "m",
    t0: float = 0.0,
    blank: tuple[tuple[int, int], ...] = (),
) -> str:
    """The text of a ``.trc`` as OpenSim/OpenCap write it (what :func:`read_trc` reads).

    Parameters
    ----------
    name : file name for line 1; labels : marker names
    points_m : (n, k, 3) positions [m], written in ``units`` (``m``, ``cm`` or ``mm``)
    rate_hz : DataRate [Hz]; t0 : time of the first row [s]
    blank : (frame, marker) cells left empty (missing samples)
    """
    scale = 1.0 / LENGTH_UNITS_M[units]
    n = len(points_m)
    lines = [
        f"PathFileType\t4\t(X/Y/Z)\t{name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
        "\tOrigNumFrames",
        f"{rate_hz:g}\t{rate_hz:g}\t{n}\t{len(labels)}\t{units}\t{rate_hz:g}\t1\t{n}",
        "Frame#\tTime\t" + "\t\t\t".join(labels) + "\t\t\t",
        "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(labels))) + "\t",
        "",
    ]
    blank_set = set(blank)
    for k in range(n):
        cells = []
        for j in range(len(labels)):
            if (k, j) in blank_set:
                cells += ["", "", ""]
            else:
                cells += [f"{v * scale:.9g}" for v in points_m[k, j]]
        lines.append(f"{k + 1}\t{t0 + k / rate_hz:.8f}\t" + "\t".join(cells) + "\t")
    return "\n".join(lines) + "\n"


def format_mot(name: str, columns: dict[str, np.ndarray], header: tuple[str, ...] = ()) -> str:
    """The text of an OpenSim ``.mot`` (what :func:`read_mot` reads): ``columns`` maps a
    column name to its values, ``time`` first; ``header`` adds ``key=value`` lines."""
    names = list(columns)
    rows = np.column_stack([np.asarray(columns[c], dtype=float) for c in names])
    head = [name, "version=1", f"nRows={rows.shape[0]}", f"nColumns={len(names)}", *header]
    body = ["\t".join(names)] + ["\t".join(f"{v:.9g}" for v in r) for r in rows]
    return "\n".join([*head, "endheader", *body]) + "\n"


def _first_not_increasing(t: np.ndarray) -> int | None:
    """Index of the first time that is not finite or not larger than the one before it
    (a repeated or unordered row), or None when ``t`` increases strictly."""
    bad = ~np.isfinite(t)
    bad[1:] |= ~(np.diff(t) > 0)
    return int(np.argmax(bad)) if bad.any() else None


def _unique(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n}_{seen[n]}")
    return out


def read_mot(
    path: str | Path, *, t0: float = 0.0, t_end: float | None = None
) -> tuple[tuple[PlateRecord, ...], float, int]:
    """Read an OpenSim ``.mot`` of ground reactions.

    Parameters
    ----------
    path : the .mot file
    t0 : time of the marker file's first frame on the .mot clock [s]
    t_end : end of the markers' span (exclusive), or None (keep the .mot's end)

    Returns
    -------
    plates, rate_hz, n_samples
        Sample ``i`` is at trial time ``i / rate_hz`` (the .mot's own rate): the .mot is
        cut to the markers' span, padded with NaN where it does not cover it, and
        linearly interpolated when its samples fall between that grid's instants. COP
        columns are in metres unless the header says ``units=mm`` (or cm).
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
    header = {}
    for line in lines[:end]:
        if "=" in line:
            k, v = line.split("=", 1)
            header[k.strip().lower()] = v.strip()
    scale = 1.0
    units = header.get("units") or header.get("lengthunits") or header.get("length_units")
    if units is not None:
        if units.lower() not in LENGTH_UNITS_M:
            raise InputError(path, f"unknown length units {units!r} in the header")
        scale = LENGTH_UNITS_M[units.lower()]
    t = data[:, 0]
    # the data rows are lines end + 3 ... of the file (blank lines skipped)
    row_lines = [i + 1 for i, line in enumerate(lines) if i > end + 1 and line.strip()]
    bad = _first_not_increasing(t)
    if bad is not None:
        raise InputError(
            path,
            f"mot time does not increase at line {row_lines[bad]} (time {t[bad]:g} s after "
            f"{t[bad - 1]:g} s): repeated or unordered rows",
        )
    declared = header.get("nrows")
    if declared is not None and declared.isdigit() and int(declared) != data.shape[0]:
        raise InputError(path, f"nRows is {declared} but the file has {data.shape[0]} rows")
    dt = np.diff(t)
    rate = 1.0 / float(np.median(dt))
    if not np.all(dt > 0) or np.max(np.abs(dt - 1.0 / rate)) > 0.01 / rate:
        raise InputError(path, "mot time column is not uniformly sampled")
    if t[-1] < t0 or (t_end is not None and t[0] > t_end):
        raise InputError(path, f"mot ({t[0]:g}..{t[-1]:g} s) does not overlap the markers")
    # the trial clock: sample i at t0 + i / rate (linear interpolation when the .mot's
    # samples are not on that grid; NaN outside the .mot's span)
    n_out = int(np.floor((t[-1] - t0) * rate + 1e-6)) + 1
    if t_end is not None:
        n_out = int(np.ceil((t_end - t0) * rate - 1e-6))
    grid = t0 + np.arange(n_out) / rate
    on_grid = abs((t[0] - t0) * rate - round((t[0] - t0) * rate)) < 1e-3

    def resample(a: np.ndarray) -> np.ndarray:
        if on_grid:
            k0 = int(round((t[0] - t0) * rate))
            out = np.full((n_out,) + a.shape[1:], np.nan)
            lo, hi = max(0, k0), min(n_out, k0 + a.shape[0])
            if hi > lo:
                out[lo:hi] = a[lo - k0 : hi - k0]
            return out
        out = np.stack(
            [np.interp(grid, t, a[:, j], left=np.nan, right=np.nan) for j in range(a.shape[1])],
            axis=1,
        )
        return out

    plates = []
    for base, k, cols_ in _force_sets(cols, path):
        f = data[:, [index[c] for c in cols_["force"]]]
        p = data[:, [index[c] for c in cols_["point"]]] * scale
        tq = (
            data[:, [index[c] for c in cols_["moment"]]]
            if cols_["moment"] is not None
            else np.zeros_like(f)
        )
        f, p, tq = resample(f), resample(p), resample(tq)
        # a plate that reads exactly zero is unloaded (a processing threshold zeroes
        # small loads; the file writes its point as 0, 0, 0): no point, no moment
        zero = np.all(f == 0.0, axis=1)
        p[zero] = np.nan
        plate_no = int(k) if k else len(plates) + 1  # numbered sets keep their number
        if any(p_.index == plate_no for p_ in plates) or plate_no < 1:
            raise InputError(path, f"mot force {base + 'force' + k!r}: plate {plate_no} twice")
        plates.append(
            PlateRecord(
                index=plate_no,
                type="mot",
                force_N=f,
                moment_Nm=np.cross(np.nan_to_num(p), f) + tq,
                origin_m=np.zeros(3),
                corners_m=np.full((4, 3), np.nan),
                normal=None,
                cop_m=p,
            )
        )
    plates.sort(key=lambda p_: p_.index)
    if not plates:
        raise InputError(
            path, "no ground reaction columns (*force_vx, *force<k>_vx, *force_<k>_vx) in the mot"
        )
    return tuple(plates), rate, n_out


#: one column of a force set: <head><force|torque|moment>[<k> or _<k>]_[v|p|m]<axis>
_FORCE_COLUMN = re.compile(
    r"(?P<head>.*?)(?P<word>force|torque|moment)(?P<num>_?\d+)?_(?P<q>[vpm]?)(?P<axis>[xyz])"
)


def _force_sets(cols: list[str], path: Path) -> list[tuple[str, str, dict]]:
    """The force sets of a .mot by column pattern, in file order.

    Each column is read as ``<head><word>[<k>]_<q><axis>``: ``word`` ``force`` with ``q``
    ``v`` (force, N) or ``p`` (point, m), ``force`` with ``m``, or ``torque``/``moment`` with
    no ``q`` (moment, N m); the set is named by ``head`` and the plate number ``k``
    (``ground_force_vx``, ``1_ground_force_vx``, ``ground_force1_vx`` with
    ``ground_torque1_x``, ``ground_force_1_vx`` with ``ground_force_1_mx``). Returns
    (head, k, {"force": 3 columns, "point": 3 columns, "moment": 3 columns or None}).

    Raises
    ------
    InputError if a set has a force but no point (or an incomplete force or point).
    """
    sets: dict[tuple[str, str], dict[str, dict[str, str]]] = {}
    for c in cols:
        m = _FORCE_COLUMN.fullmatch(c)
        if not m:
            continue
        word, q = m.group("word"), m.group("q")
        if word == "force" and q in ("v", "p", "m"):
            kind = {"v": "force", "p": "point", "m": "moment"}[q]
        elif word in ("torque", "moment") and q == "":
            kind = "moment"
        else:
            continue
        key = (m.group("head"), (m.group("num") or "").lstrip("_"))
        sets.setdefault(key, {}).setdefault(kind, {})[m.group("axis")] = c
    out = []
    for (head, k), kinds in sets.items():
        name = f"{head}force{'_' + k if k else ''}"
        if "force" not in kinds:
            continue  # a point or moment without a force is not a force set
        for kind in ("force", "point"):
            missing = [a for a in "xyz" if a not in kinds.get(kind, {})]
            if missing:
                raise InputError(
                    path, f"mot force {name!r}: no {kind} column(s) for {', '.join(missing)}"
                )
        moment = kinds.get("moment")
        if moment is not None and len(moment) < 3:
            moment = None  # an incomplete moment is not used
        out.append(
            (
                head,
                k,
                {
                    "force": [kinds["force"][a] for a in "xyz"],
                    "point": [kinds["point"][a] for a in "xyz"],
                    "moment": None if moment is None else [moment[a] for a in "xyz"],
                },
            )
        )
    return out
