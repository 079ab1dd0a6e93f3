"""Read a c3d recording into SI arrays (the only module that imports ezc3d for reading).

What comes out (:class:`Recording`):

- every 3-D point that is a *position* (raw markers and modelled points such as
  Plug-in Gait's LHJC, LKJC, LAJC, HEDO), in metres, lab frame, NaN where the
  file marks the point invalid (negative residual); all-zero samples are kept
  as they are (gap handling is :mod:`sts_pipeline.io.gaps`' job);
- every force plate through ezc3d's platform extraction: force [N] as the
  file reports it (the sign convention is resolved later, in the ingest core),
  moment [N m] about the centre of the plate's working surface, corners [m];
- events on the trial clock (time 0 = first frame), subject data from
  PROCESSING and SUBJECTS in SI units.

Before ezc3d sees the file, its header and parameter section are checked
against the file size (:func:`check_c3d_structure`): ezc3d silently reads a
truncated data section and can hang on a truncated parameter section.
"""

from __future__ import annotations

import logging
import re
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sts_pipeline.errors import InputError

log = logging.getLogger(__name__)

#: metres per unit of POINT:UNITS (and of moment lengths)
LENGTH_UNITS_M: dict[str, float] = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}

#: POINT parameters whose labels are not positions (c3d / Vicon convention)
NON_POSITION_GROUPS = ("ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS")

#: name suffixes used only when none of the NON_POSITION_GROUPS parameters exist
NON_POSITION_SUFFIXES = ("angles", "angle", "force", "moment", "power", "grf", "scalar")

_PROCESSOR_TYPES = {84: "<", 85: "<", 86: ">"}  # Intel, DEC (integers little-endian), MIPS


@dataclass(frozen=True)
class Event:
    """One c3d event on the trial clock.

    Parameters
    ----------
    label : event name (EVENT:LABELS)
    context : EVENT:CONTEXTS entry (``"General"``, ``"Left"``...)
    time_s : time on the trial clock, 0 at the first frame [s]
    """

    label: str
    context: str
    time_s: float


@dataclass(frozen=True)
class PlateRecord:
    """One force plate as read, before the sign convention is resolved.

    Parameters
    ----------
    index : 1-based plate number in file order
    type : c3d FORCE_PLATFORM:TYPE (or ``"mot"`` for OpenSim ground reactions)
    force_N : force as the file reports it, lab frame, shape (n_analog, 3) [N]
    moment_Nm : moment about ``origin_m``, lab frame, same sign convention as
        ``force_N``, shape (n_analog, 3) [N m]
    origin_m : point the moments are taken about: centre of the working
        surface (mean of the corners) for c3d plates, shape (3,) [m]
    corners_m : plate corners in the lab, shape (4, 3) [m]; NaN when unknown
    normal : unit normal of the plate surface (sign arbitrary), shape (3,), or
        None when unknown
    cop_m : centre of pressure given by the source (OpenSim .mot), shape
        (n_analog, 3) [m], or None to compute it from force and moment
    transducer_offset_m : FORCE_PLATFORM:ORIGIN (surface centre relative to
        the transducer, plate frame) [m], None when not applicable
    """

    index: int
    type: int | str
    force_N: np.ndarray
    moment_Nm: np.ndarray
    origin_m: np.ndarray
    corners_m: np.ndarray
    normal: np.ndarray | None
    cop_m: np.ndarray | None = None
    transducer_offset_m: np.ndarray | None = None


@dataclass(frozen=True)
class Recording:
    """A recording in SI units, lab frame of the file, not yet gap-filled.

    Parameters
    ----------
    format : ``"c3d"`` or ``"trc"``
    marker_rate_hz : point sampling rate [Hz]
    first_frame : 1-based number of the first frame in the original capture
    labels : point labels, one per column of ``points_m``
    points_m : positions, shape (n_frames, n_points, 3) [m]; NaN where invalid
    point_units : POINT:UNITS (or the trc ``Units``) as written in the file
    analog_rate_hz : analog (force) sampling rate [Hz], None without analogs
    n_analog : number of analog samples
    plates : force plates in file order
    events : events on the trial clock
    subject_data : body_mass_kg, height_m and whatever else the file holds (SI)
    notes : free-text remarks on how the file was read
    """

    format: str
    marker_rate_hz: float
    first_frame: int
    labels: tuple[str, ...]
    points_m: np.ndarray
    point_units: str
    analog_rate_hz: float | None
    n_analog: int
    plates: tuple[PlateRecord, ...]
    events: tuple[Event, ...]
    subject_data: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @property
    def n_frames(self) -> int:
        return int(self.points_m.shape[0])


# ---------------------------------------------------------------- structure check


def check_c3d_structure(path: str | Path) -> None:
    """Check a c3d file's header and parameter section against its size.

    Raises
    ------
    InputError
        When the file is not a c3d file, or is truncated or corrupted in a way
        that the header and the parameter records reveal.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(path, f"cannot read file ({exc.strerror})") from None
    size = len(data)
    if size < 512:
        raise InputError(path, f"not a c3d file (only {size} bytes, a c3d header is 512)")
    param_block, key = data[0], data[1]
    if key != 0x50:
        raise InputError(path, "not a c3d file (header key byte is not 0x50)")
    if param_block < 2:
        raise InputError(path, f"corrupted c3d header (parameter block number {param_block})")
    p0 = (param_block - 1) * 512
    if p0 + 4 > size:
        raise InputError(path, "truncated c3d file (parameter section missing)")
    n_param_blocks, proc = data[p0 + 2], data[p0 + 3]
    if proc not in _PROCESSOR_TYPES:
        raise InputError(path, f"corrupted c3d parameter section (processor type {proc})")
    end = "<" if proc != 86 else ">"
    p_end = p0 + n_param_blocks * 512
    if n_param_blocks == 0 or p_end > size:
        raise InputError(
            path,
            f"truncated c3d file ({size} bytes; the parameter section alone needs {p_end})",
        )
    _walk_parameters(path, data[p0 + 4 : p_end], end)

    w = struct.unpack(end + "12H", data[:24])
    n_points, n_analog_per_frame, first, last = w[1], w[2], w[3], w[4]
    data_start = w[8]
    float_data = _scale_is_negative(data[12:16], proc)
    if data_start < 2:
        raise InputError(path, f"corrupted c3d header (data start block {data_start})")
    if last >= first:  # 16-bit frame numbers overflow in long captures: skip the size check
        n_frames = last - first + 1
        nbytes = 4 if float_data else 2
        need = (data_start - 1) * 512 + n_frames * (4 * n_points + n_analog_per_frame) * nbytes
        if need > size:
            raise InputError(
                path,
                f"truncated c3d file ({size} bytes; {n_frames} frames need {need})",
            )


def _scale_is_negative(b: bytes, proc: int) -> bool:
    """Sign of the header's POINT scale factor (negative: float data); DEC keeps it in byte 1."""
    return bool((b[1] if proc == 85 else (b[0] if proc == 86 else b[3])) & 0x80)


def _walk_parameters(path: Path, block: bytes, end: str) -> None:
    """Follow the parameter records; every record and its content must lie inside the section.

    A parameter record is: name length (int8, negative = locked), group id
    (int8, negative for a group), name, offset to the next record (int16,
    from the offset word), then for a parameter: type (-1 char, 1 byte,
    2 int16, 4 float), number of dimensions, dimensions (uint8 each), data,
    description length, description; for a group: description length and
    description.
    """
    pos, n_records, size = 0, 0, len(block)

    def bad(what: str) -> InputError:
        return InputError(path, f"corrupted c3d parameter section ({what})")

    while True:
        if pos + 2 > size:
            raise bad("record outside the section")
        name_len = abs(struct.unpack("b", block[pos : pos + 1])[0])
        group_id = struct.unpack("b", block[pos + 1 : pos + 2])[0]
        if name_len == 0:
            return
        if pos + 2 + name_len + 2 > size:
            raise bad("record outside the section")
        name = block[pos + 2 : pos + 2 + name_len]
        if not all(32 < c < 127 for c in name):
            raise bad("unreadable parameter name")
        off_pos = pos + 2 + name_len
        offset = struct.unpack(end + "h", block[off_pos : off_pos + 2])[0]
        n_records += 1
        if offset < 0 or off_pos + offset > size:
            raise bad("record outside the section")
        limit = off_pos + offset if offset else size
        q = off_pos + 2
        if group_id > 0:  # a parameter: type, dimensions, data
            if q + 2 > limit:
                raise bad(f"parameter {name.decode()} truncated")
            ptype = struct.unpack("b", block[q : q + 1])[0]
            ndims = block[q + 1]
            if ptype not in (-1, 1, 2, 4):
                raise bad(f"parameter {name.decode()} has type {ptype}")
            if q + 2 + ndims > limit:
                raise bad(f"parameter {name.decode()} dimensions outside its record")
            dims = block[q + 2 : q + 2 + ndims]
            q += 2 + ndims + abs(ptype) * int(np.prod(list(dims), dtype=np.int64))
        elif group_id == 0:
            raise bad(f"record {name.decode()} has group id 0")
        if q + 1 > limit or q + 1 + block[q] > limit:
            raise bad(f"{name.decode()} data outside its record")
        if offset == 0:
            return
        if n_records > 100_000:
            raise bad("too many records")
        pos = off_pos + offset


# ---------------------------------------------------------------- reading

DEFAULT_TIMEOUT_S = 120.0


def _read_isolated(path: Path, timeout_s: float) -> Recording:
    """Run :func:`read_c3d` in a child interpreter and unpickle its result."""
    import pickle
    import subprocess
    import sys
    import tempfile

    with tempfile.TemporaryDirectory(prefix="sts_c3d_") as tmp:
        result = Path(tmp) / "recording.pickle"
        code = "import sys; from sts_pipeline.io.c3d import _child_main; _child_main(sys.argv[1:])"
        cmd = [sys.executable, "-c", code, str(path), str(result)]
        try:
            proc = subprocess.run(cmd, capture_output=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            raise InputError(
                path, f"corrupted c3d file (ezc3d did not finish reading it in {timeout_s:g} s)"
            ) from None
        if proc.returncode < 0:
            raise InputError(
                path, f"corrupted c3d file (ezc3d crashed reading it, signal {-proc.returncode})"
            )
        if proc.returncode != 0 or not result.is_file():
            tail = proc.stderr.decode(errors="replace").strip().splitlines()[-1:] or ["no output"]
            raise RuntimeError(f"c3d reader child process failed: {tail[0]}")
        with open(result, "rb") as f:
            kind, payload = pickle.load(f)
    if kind == "error":
        raise InputError(path, payload)
    return payload


def _child_main(argv: list[str]) -> int:
    """Child side of :func:`_read_isolated`: read FILE, pickle the result (or the error) to OUT."""
    import pickle

    src, out = argv
    try:
        payload: tuple[str, Any] = ("ok", read_c3d(src))
    except InputError as exc:
        payload = ("error", exc.message)
    with open(out, "wb") as f:
        pickle.dump(payload, f, protocol=pickle.HIGHEST_PROTOCOL)
    return 0


def read_c3d(
    path: str | Path, *, isolate: bool = False, timeout_s: float = DEFAULT_TIMEOUT_S
) -> Recording:
    """Read a c3d file into a :class:`Recording` (SI units, lab frame of the file).

    Parameters
    ----------
    path : the c3d file
    isolate : read in a child process, so that a file which crashes ezc3d
        (segmentation fault) or makes it loop is an ``InputError`` rather than
        a dead or hung ``sts`` process (costs ~0.1 s); the CLI uses this
    timeout_s : with ``isolate``, give up after this long [s]

    Raises
    ------
    InputError
        Missing, truncated or corrupted file, no point data, unknown units,
        force-plate types ezc3d cannot extract.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(path, "file not found")
    check_c3d_structure(path)
    if isolate:
        return _read_isolated(path, timeout_s)
    import ezc3d  # imported here so that `sts --help` stays fast

    try:
        c = ezc3d.c3d(str(path), extract_forceplat_data=True)
    except Exception as exc:  # ezc3d raises RuntimeError/IndexError/... for bad files
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(path, f"ezc3d cannot read the file ({msg})") from None
    params = c["parameters"]
    header = c["header"]

    point = params.get("POINT", {})
    rate = float(header["points"]["frame_rate"])
    first_frame = int(header["points"]["first_frame"]) + 1  # ezc3d's header frame is 0-based
    raw = np.asarray(c["data"]["points"], dtype=float)
    if raw.ndim != 3 or raw.shape[1] == 0 or raw.shape[2] == 0:
        raise InputError(path, "no point data")
    if not np.isfinite(rate) or rate <= 0:
        raise InputError(path, f"invalid point rate {rate}")
    units = _string_param(point, "UNITS", default="")
    if units.strip().lower() not in LENGTH_UNITS_M:
        raise InputError(path, f"unknown point units {units!r} (POINT:UNITS; expected mm, cm or m)")
    scale = LENGTH_UNITS_M[units.strip().lower()]

    labels = _labels(point, raw.shape[1], params)
    keep = _position_mask(point, labels)
    if not any(keep):
        raise InputError(path, "no position points (every POINT label is an angle/force/...)")
    residuals = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float)[0]
    xyz = raw[:3].transpose(2, 1, 0) * scale  # (n_frames, n_points, 3)
    xyz[residuals.T < 0] = np.nan
    idx = [i for i, k in enumerate(keep) if k]
    labels_kept = _unique([labels[i] for i in idx])

    analog_rate = float(header["analogs"]["frame_rate"]) if header["analogs"]["size"] else None
    n_analog = int(np.asarray(c["data"]["analogs"]).shape[-1]) if analog_rate else 0
    notes = [
        "event times converted with t_trial = t_event - (first_frame - 1) / marker_rate",
        "force-plate moments about the centre of the working surface (mean of corners)",
    ]
    plates = _plates(path, c, units, notes) if analog_rate else ()

    t0 = (first_frame - 1) / rate  # time of the first frame on the capture clock
    return Recording(
        format="c3d",
        marker_rate_hz=rate,
        first_frame=first_frame,
        labels=tuple(labels_kept),
        points_m=np.ascontiguousarray(xyz[:, idx, :]),
        point_units=units,
        analog_rate_hz=analog_rate,
        n_analog=n_analog,
        plates=plates,
        events=_events(params, t0),
        subject_data=_subject_data(params),
        notes=tuple(notes),
    )


def _text(value: Any) -> str:
    """A c3d string as valid UTF-8 (ezc3d keeps undecodable bytes as surrogates)."""
    return str(value).encode("utf-8", errors="replace").decode("utf-8").strip()


def _string_param(group: dict, name: str, default: str = "") -> str:
    if name not in group:
        return default
    value = group[name]["value"]
    if isinstance(value, list | tuple):
        return _text(value[0]) if value else default
    return _text(value)


def _list_param(group: dict, name: str) -> list[str]:
    """A string-list parameter and its continuations NAME2, NAME3... (>255 entries)."""
    out: list[str] = []
    for i, key in enumerate([name] + [f"{name}{k}" for k in range(2, 20)]):
        if key not in group:
            if i > 0:
                break
            continue
        out.extend(_text(v) for v in group[key]["value"])
    return out


def _labels(point: dict, n: int, params: dict) -> list[str]:
    labels = _list_param(point, "LABELS")[:n]
    labels += [f"point{i + 1}" for i in range(len(labels), n)]
    prefixes = set()
    subjects = params.get("SUBJECTS", {})
    uses_prefixes = np.ravel(subjects.get("USES_PREFIXES", {}).get("value", [0]))
    if "NAMES" in subjects and uses_prefixes.size and int(uses_prefixes[0]):
        prefixes = {f"{s}:" for s in _list_param(subjects, "NAMES") if s}
    out = []
    for lab in labels:
        for p in prefixes:
            if lab.startswith(p):
                lab = lab[len(p) :]
        out.append(lab or "unnamed")
    return out


def _position_mask(point: dict, labels: list[str]) -> list[bool]:
    groups = [g for g in NON_POSITION_GROUPS if g in point]
    extra = [g for g in _list_param(point, "TYPE_GROUPS") if g in point and g != "MODELED_MARKERS"]
    if groups or extra:
        excluded = {s for g in set(groups + extra) for s in _list_param(point, g)}
        return [lab not in excluded for lab in labels]
    return [not lab.lower().endswith(NON_POSITION_SUFFIXES) for lab in labels]


def _unique(labels: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for lab in labels:
        if lab in seen:
            seen[lab] += 1
            out.append(f"{lab}_{seen[lab]}")
        else:
            seen[lab] = 1
            out.append(lab)
    return out


def _unit_length(unit: str) -> float | None:
    """Metres per unit of the length part of a moment unit (``Nmm`` -> 1e-3)."""
    u = re.sub(r"[\s.*·]", "", unit).lower()
    if not u.startswith("n"):
        return None
    return LENGTH_UNITS_M.get(u[1:])


def _plate_frame(corners: np.ndarray) -> np.ndarray | None:
    """Rotation plate -> lab from the corners, columns = plate axes (ezc3d's construction).

    None when the corners do not span a plane (e.g. all zero).
    """
    ax = corners[0] - corners[1]
    ay = corners[0] - corners[3]
    az = np.cross(ax, ay)
    ay = np.cross(az, ax)
    norms = [np.linalg.norm(v) for v in (ax, ay, az)]
    if not np.all(np.isfinite(norms)) or min(norms) < 1e-9 * max(1.0, max(norms)):
        return None
    return np.column_stack([v / n for v, n in zip((ax, ay, az), norms, strict=True)])


def _plates(path: Path, c: Any, point_units: str, notes: list[str]) -> tuple[PlateRecord, ...]:
    params = c["parameters"]
    fp = params.get("FORCE_PLATFORM", {})
    n_used = int(np.ravel(fp.get("USED", {}).get("value", [0]))[0]) if fp else 0
    if n_used == 0:
        return ()
    platforms = c["data"].get("platform", [])
    if len(platforms) != n_used:
        raise InputError(
            path, f"FORCE_PLATFORM:USED is {n_used} but ezc3d extracted {len(platforms)} plates"
        )
    analog = params.get("ANALOG", {})
    analog_units = _list_param(analog, "UNITS")
    channels = np.asarray(fp["CHANNEL"]["value"])
    if channels.ndim == 1:
        channels = channels.reshape(-1, 1)
    types = np.ravel(fp["TYPE"]["value"])
    p_scale = LENGTH_UNITS_M[point_units.strip().lower()]
    out = []
    for i, pl in enumerate(platforms):
        ptype = int(types[i])
        force = np.asarray(pl["force"], dtype=float).T
        moment = np.asarray(pl["moment"], dtype=float).T
        corners_raw = np.asarray(pl["corners"], dtype=float).T  # (4, 3), point units
        force_unit = _channel_unit(analog_units, channels, i, range(0, 3)) or pl["unit_force"]
        if force_unit.strip() not in ("N", ""):
            raise InputError(path, f"plate {i + 1}: unknown force units {force_unit!r}")
        m_unit = _channel_unit(analog_units, channels, i, range(3, 6)) if ptype in (2, 4) else ""
        m_unit = m_unit or pl["unit_moment"]
        m_scale = _unit_length(m_unit)
        if m_scale is None:
            raise InputError(path, f"plate {i + 1}: unknown moment units {m_unit!r}")
        rot = _plate_frame(corners_raw)
        if rot is None:
            notes.append(f"plate {i + 1}: FORCE_PLATFORM:CORNERS degenerate, its forces are NaN")
            log.warning("%s: plate %d has degenerate corners; its forces are NaN", path, i + 1)
            nan = np.full_like(force, np.nan)
            out.append(
                PlateRecord(
                    index=i + 1,
                    type=ptype,
                    force_N=nan,
                    moment_Nm=nan.copy(),
                    origin_m=corners_raw.mean(axis=0) * p_scale,
                    corners_m=corners_raw * p_scale,
                    normal=None,
                )
            )
            continue
        offset_raw = np.asarray(pl["origin"], dtype=float)
        o_lab = rot @ offset_raw  # ezc3d added F x (surface centre - transducer) in point units
        m_sensor = moment - np.cross(force, o_lab)
        m_centre = m_sensor * m_scale + np.cross(force, o_lab * p_scale)
        corners = corners_raw * p_scale
        out.append(
            PlateRecord(
                index=i + 1,
                type=ptype,
                force_N=force,
                moment_Nm=m_centre,
                origin_m=corners.mean(axis=0),
                corners_m=corners,
                normal=rot[:, 2],
                cop_m=None,
                transducer_offset_m=offset_raw * p_scale,
            )
        )
    return tuple(out)


def _channel_unit(units: list[str], channels: np.ndarray, plate: int, rows: range) -> str:
    """The common ANALOG:UNITS entry of a plate's channels (1-based indices), '' if unknown."""
    try:
        found = {units[int(channels[r, plate]) - 1].strip() for r in rows}
    except (IndexError, ValueError):
        return ""
    return found.pop() if len(found) == 1 else ""


def _events(params: dict, t0: float) -> tuple[Event, ...]:
    ev = params.get("EVENT", {})
    if not ev or "TIMES" not in ev:
        return ()
    n = int(np.ravel(ev.get("USED", {}).get("value", [0]))[0])
    times = np.asarray(ev["TIMES"]["value"], dtype=float).reshape(2, -1)
    labels = _list_param(ev, "LABELS")
    contexts = _list_param(ev, "CONTEXTS")
    out = []
    for k in range(min(n, times.shape[1])):
        t = 60.0 * times[0, k] + times[1, k] - t0  # TIMES rows: minutes, seconds
        out.append(
            Event(
                label=labels[k] if k < len(labels) else "",
                context=contexts[k] if k < len(contexts) else "",
                time_s=round(float(t), 6),  # TIMES are float32
            )
        )
    return tuple(sorted(out, key=lambda e: e.time_s))


_LENGTH_WORDS = ("length", "width", "distance", "height", "delta")


def _subject_data(params: dict) -> dict[str, Any]:
    """PROCESSING and SUBJECTS in SI (Vicon writes PROCESSING lengths in mm)."""
    out: dict[str, Any] = {"body_mass_kg": None, "height_m": None}
    proc = params.get("PROCESSING", {})
    raw: dict[str, Any] = {}
    for key, entry in proc.items():
        if key.startswith("__") or not isinstance(entry, dict) or "value" not in entry:
            continue
        value = entry["value"]
        arr = np.ravel(np.asarray(value))
        if arr.size != 1:
            continue
        v = arr[0].item() if hasattr(arr[0], "item") else arr[0]
        raw[key] = _text(v) if isinstance(v, str) else v
        if not isinstance(v, int | float) or not np.isfinite(v):
            continue
        low = key.lower()
        if low == "bodymass":
            out["body_mass_kg"] = float(v)
        elif low == "height":
            out["height_m"] = float(v) / 1000.0 if v > 10 else float(v)
        elif any(w in low for w in _LENGTH_WORDS):
            out[f"{key}_m"] = float(v) / 1000.0  # PiG name + unit suffix: LKneeWidth_m
    if raw:
        out["processing_as_in_file"] = raw
    subj = params.get("SUBJECTS", {})
    if "NAMES" in subj:
        names = [s for s in _list_param(subj, "NAMES") if s]
        if names:
            out["name"] = names[0]
    if "MARKER_SETS" in subj:
        sets = [s for s in _list_param(subj, "MARKER_SETS") if s]
        if sets:
            out["marker_set"] = sets[0]
    return out
