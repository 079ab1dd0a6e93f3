"""Small c3d files with known content, written with ezc3d, for the ingest tests.

A standing "subject" is described in body coordinates (forward, left, up) and
placed in any lab frame through ``lab_axes`` (the lab vectors of the body's
forward, left and up directions), so tests can check that the lab frame is
detected rather than assumed. Force plates are AMTI-style (TYPE 2): the
analog channels hold Fx Fy Fz Mx My Mz in the plate frame (plate z pointing
into the floor), moments about the transducer origin, in either sign
convention (force on the plate, the c3d/AMTI standard, or force on the body).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import ezc3d
import numpy as np

#: marker positions of a standing adult in body coordinates (forward, left, up) [m]
STANDING_MARKERS: dict[str, tuple[float, float, float]] = {
    "LTOE": (0.15, 0.10, 0.03),
    "RTOE": (0.15, -0.10, 0.03),
    "LHEE": (-0.06, 0.09, 0.04),
    "RHEE": (-0.06, -0.09, 0.04),
    "LANK": (0.0, 0.12, 0.08),
    "RANK": (0.0, -0.12, 0.08),
    "LKNE": (0.04, 0.12, 0.50),
    "RKNE": (0.04, -0.12, 0.50),
    "LASI": (0.10, 0.12, 0.95),
    "RASI": (0.10, -0.12, 0.95),
    "LPSI": (-0.10, 0.05, 0.98),
    "RPSI": (-0.10, -0.05, 0.98),
    "LHJC": (0.0, 0.09, 0.88),
    "RHJC": (0.0, -0.09, 0.88),
    "C7": (-0.08, 0.0, 1.45),
    "LFHD": (0.08, 0.07, 1.65),
    "RFHD": (0.08, -0.07, 1.65),
    "LBHD": (-0.10, 0.07, 1.63),
    "RBHD": (-0.10, -0.07, 1.63),
    "HEDO": (0.0, 0.0, 1.60),
}

#: Vicon-like lab: Z up, subject facing -y (as in the vaila recording)
VICON_AXES = ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))
#: OpenSim-like lab: Y up, subject facing +x
OPENSIM_AXES = ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0))


def body_to_lab(lab_axes: Sequence[Sequence[float]]) -> np.ndarray:
    """Rotation whose columns are the lab vectors of body forward, left, up."""
    r = np.array(lab_axes, dtype=float).T
    assert np.allclose(r.T @ r, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
    return r


def standing_points(
    n_frames: int,
    *,
    lab_axes: Sequence[Sequence[float]] = VICON_AXES,
    offset_m: Sequence[float] = (0.0, 0.0, 0.0),
    sway_m: float = 0.01,
    rate_hz: float = 100.0,
) -> tuple[list[str], np.ndarray]:
    """Marker labels and smooth positions (n_frames, n_markers, 3) [m] in the lab."""
    r = body_to_lab(lab_axes)
    names = list(STANDING_MARKERS)
    body = np.array([STANDING_MARKERS[n] for n in names])
    t = np.arange(n_frames) / rate_hz
    sway = sway_m * np.column_stack(
        [np.sin(2 * np.pi * 0.7 * t), 0.5 * np.sin(2 * np.pi * 0.4 * t + 1.0), 0 * t]
    )
    # sway scaled by height so the feet barely move
    pos = body[None, :, :] + sway[:, None, :] * (body[None, :, 2:3] / 1.6)
    return names, pos @ r.T + np.asarray(offset_m)


@dataclass(frozen=True)
class Plate:
    """A TYPE 2 force plate and what the body does on it.

    Parameters
    ----------
    centre_m : centre of the working surface in the lab, shape (3,) [m]
    x_axis : lab direction of the plate's x axis (horizontal), shape (3,)
    size_m : (length along x, width along y) [m]
    force_on_body_N : ground reaction on the body, lab frame, shape (n_analog, 3) [N]
    cop_m : centre of pressure in the lab, shape (n_analog, 3) [m]
    free_moment_Nm : free moment about the vertical on the body, shape (n_analog,) [N m]
    transducer_offset_m : FORCE_PLATFORM:ORIGIN, surface centre relative to the
        transducer in the plate frame (z <= 0 for AMTI), shape (3,) [m]
    """

    centre_m: Sequence[float]
    x_axis: Sequence[float]
    size_m: tuple[float, float]
    force_on_body_N: np.ndarray
    cop_m: np.ndarray
    free_moment_Nm: np.ndarray | None = None
    transducer_offset_m: Sequence[float] = (0.0, 0.0, -0.04)


@dataclass(frozen=True)
class PlateGeometry:
    corners_m: np.ndarray  # (4, 3)
    rotation: np.ndarray  # plate -> lab, columns = plate axes


def plate_geometry(plate: Plate, up: np.ndarray) -> PlateGeometry:
    """Corners ordered so that ezc3d's frame (X = c0 - c1, Y = c0 - c3) has z into the floor."""
    a = np.asarray(plate.x_axis, dtype=float)
    a = a / np.linalg.norm(a)
    down = -np.asarray(up, dtype=float)
    b = np.cross(down, a)  # a x b = down
    hx, hy = plate.size_m[0] / 2, plate.size_m[1] / 2
    c = np.asarray(plate.centre_m, dtype=float)
    c0 = c + hx * a + hy * b
    corners = np.array([c0, c0 - 2 * hx * a, c0 - 2 * hx * a - 2 * hy * b, c0 - 2 * hy * b])
    return PlateGeometry(corners_m=corners, rotation=np.column_stack([a, b, down]))


def plate_channels(plate: Plate, up: np.ndarray, *, stored: str, length_scale: float) -> np.ndarray:
    """Analog channels (n, 6): F [N] and M [N per length unit] in the plate frame."""
    g = plate_geometry(plate, up)
    rot = g.rotation
    f_body = np.asarray(plate.force_on_body_N, dtype=float)
    n = len(f_body)
    tz = np.zeros(n) if plate.free_moment_Nm is None else np.asarray(plate.free_moment_Nm)
    centre = np.asarray(plate.centre_m, dtype=float)
    # wrench on the body about the surface centre, lab frame
    m_centre_body = np.cross(np.asarray(plate.cop_m) - centre, f_body) + tz[:, None] * up
    sign = -1.0 if stored == "on_plate" else 1.0
    f_loc = sign * f_body @ rot  # rows: R^T f
    m_loc_centre = sign * m_centre_body @ rot
    r = np.asarray(plate.transducer_offset_m, dtype=float)  # centre - transducer, plate frame
    m_loc_sensor = m_loc_centre - np.cross(f_loc, r)  # M_o = M_c - F x r
    return np.column_stack([f_loc, m_loc_sensor / length_scale])


def _int_param(c: ezc3d.c3d, group: str, name: str, values: np.ndarray | Sequence[int]) -> None:
    """ezc3d's add_parameter stores integer lists as floats; the plate reader needs INT."""
    arr = np.atleast_1d(np.asarray(values))
    p = ezc3d.ezc3d.Parameter(name, "")
    p.set(ezc3d.ezc3d.VecInt([int(v) for v in arr.reshape(-1, order="F")]), list(arr.shape))
    c._storage["parameters"].add_parameter(group, p)


@dataclass(frozen=True)
class C3DSpec:
    """What :func:`write_c3d` puts in the file."""

    labels: Sequence[str]
    points_m: np.ndarray  # (n_frames, n_points, 3), NaN = occluded
    rate_hz: float = 100.0
    units: str = "mm"
    first_frame: int = 1  # 1-based
    analog_ratio: int = 10
    plates: Sequence[Plate] = ()
    up: Sequence[float] = (0.0, 0.0, 1.0)
    stored: str = "on_plate"
    moment_units: str | None = None  # "Nmm", "Nm": moment channels' unit; default N + units
    events: Sequence[tuple[str, str, float]] = ()  # label, context, time on the capture clock
    processing: dict[str, float] = field(default_factory=dict)
    subject: str | None = None
    extra_points: dict[str, tuple[str, np.ndarray]] = field(default_factory=dict)
    write_type_groups: bool = True
    zero_corners: bool = False  # FORCE_PLATFORM:CORNERS all zero (seen in some exports)


_UNIT = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def write_c3d(path: str | Path, spec: C3DSpec) -> Path:
    """Write ``spec`` as a c3d file; returns the path.

    ``extra_points`` maps a label to (group, values (n_frames, 3)): a non-position
    point (``"ANGLES"``, ``"FORCES"``...) listed in that POINT group.
    """
    path = Path(path)
    pts_m = np.asarray(spec.points_m, dtype=float)
    n_frames = pts_m.shape[0]
    scale = _UNIT[spec.units]
    labels = list(spec.labels) + list(spec.extra_points)
    data = [pts_m / scale] + [v[1][:, None, :] for v in spec.extra_points.values()]
    pts = np.concatenate(data, axis=1)  # (n, m, 3)
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [float(spec.rate_hz)]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["parameters"]["POINT"]["UNITS"]["value"] = [spec.units]
    block = np.ones((4, len(labels), n_frames))
    block[:3] = pts.transpose(2, 1, 0)
    c["data"]["points"] = block
    groups: dict[str, list[str]] = {}
    for lab, (grp, _) in spec.extra_points.items():
        groups.setdefault(grp, []).append(lab)
    if spec.write_type_groups:
        for grp, labs in groups.items():
            c.add_parameter("POINT", grp, labs)
    c["header"]["points"]["first_frame"] = spec.first_frame - 1

    up = np.asarray(spec.up, dtype=float)
    if spec.plates:
        m_unit = spec.moment_units or f"N{spec.units}"
        m_scale = _UNIT[m_unit[1:]]  # moment channels in N x this length unit
        chans = [
            plate_channels(p, up, stored=spec.stored, length_scale=m_scale) for p in spec.plates
        ]
        analogs = np.concatenate(chans, axis=1).T[None, :, :]
        units = ["N", "N", "N", m_unit, m_unit, m_unit] * len(spec.plates)
        names = [f"{q}{i + 1}" for i in range(len(spec.plates)) for q in
                 ("Fx", "Fy", "Fz", "Mx", "My", "Mz")]  # fmt: skip
        c["parameters"]["ANALOG"]["RATE"]["value"] = [float(spec.rate_hz * spec.analog_ratio)]
        c["parameters"]["ANALOG"]["LABELS"]["value"] = tuple(names)
        c["parameters"]["ANALOG"]["UNITS"]["value"] = tuple(units)
        c["data"]["analogs"] = analogs
        k = len(spec.plates)
        corners = np.stack([plate_geometry(p, up).corners_m.T / scale for p in spec.plates], -1)
        if spec.zero_corners:
            corners = np.zeros_like(corners)
        origin = np.stack([np.asarray(p.transducer_offset_m) / scale for p in spec.plates], -1)
        _int_param(c, "FORCE_PLATFORM", "USED", [k])
        _int_param(c, "FORCE_PLATFORM", "TYPE", [2] * k)
        _int_param(c, "FORCE_PLATFORM", "ZERO", [1, 0])
        c.add_parameter("FORCE_PLATFORM", "CORNERS", corners)
        c.add_parameter("FORCE_PLATFORM", "ORIGIN", origin)
        _int_param(c, "FORCE_PLATFORM", "CHANNEL", np.arange(1, 6 * k + 1).reshape(k, 6).T)
    if spec.events:
        _int_param(c, "EVENT", "USED", [len(spec.events)])
        times = np.array([[0.0, t] for _, _, t in spec.events]).T
        c.add_parameter("EVENT", "TIMES", times)
        c.add_parameter("EVENT", "LABELS", [e[0] for e in spec.events])
        c.add_parameter("EVENT", "CONTEXTS", [e[1] for e in spec.events])
    for key, value in spec.processing.items():
        c.add_parameter("PROCESSING", key, [float(value)])
    if spec.subject:
        c.add_parameter("SUBJECTS", "NAMES", [spec.subject])
        _int_param(c, "SUBJECTS", "USES_PREFIXES", [0])
    c.write(str(path))
    return path


def standing_spec(
    *,
    n_frames: int = 100,
    units: str = "mm",
    lab_axes: Sequence[Sequence[float]] = VICON_AXES,
    body_mass_kg: float = 70.0,
    stored: str = "on_plate",
    with_plate: bool = True,
    **kwargs,
) -> C3DSpec:
    """A quiet-standing trial on one foot plate (the whole weight on it)."""
    rate = kwargs.pop("rate_hz", 100.0)
    labels, pts = standing_points(n_frames, lab_axes=lab_axes, rate_hz=rate)
    r = body_to_lab(lab_axes)
    up = r[:, 2]
    plates = []
    if with_plate:
        ratio = kwargs.get("analog_ratio", 10)
        n_a = n_frames * ratio
        t = np.arange(n_a) / (rate * ratio)
        w = body_mass_kg * 9.81
        f = np.outer(w * (1 + 0.02 * np.sin(2 * np.pi * 1.3 * t)), up)
        f += np.outer(5.0 * np.sin(2 * np.pi * 0.5 * t), r[:, 0])  # a little fore-aft shear
        centre = r @ np.array([0.05, 0.0, 0.0])  # plate centre under the feet, on the floor
        cop = centre + np.outer(0.03 * np.sin(2 * np.pi * 0.7 * t), r[:, 0])
        cop += np.outer(0.01 * np.cos(2 * np.pi * 0.4 * t), r[:, 1])
        plates.append(
            Plate(
                centre_m=centre,
                x_axis=r[:, 1],
                size_m=(0.6, 0.4),
                force_on_body_N=f,
                cop_m=cop,
                free_moment_Nm=0.5 * np.sin(2 * np.pi * 0.3 * t),
            )
        )
    return C3DSpec(
        labels=labels,
        points_m=pts,
        rate_hz=rate,
        units=units,
        plates=plates,
        up=tuple(up),
        stored=stored,
        processing={"Bodymass": body_mass_kg, "Height": 1750.0, "LLegLength": 900.0},
        subject="S01",
        **kwargs,
    )


def plate_truth(spec):
    """The first plate's true force on the body, COP and moment about its centre [N, m, N m]."""
    p = spec.plates[0]
    up = np.asarray(spec.up)
    m = np.cross(p.cop_m - np.asarray(p.centre_m), p.force_on_body_N)
    return p.force_on_body_N, p.cop_m, m + p.free_moment_Nm[:, None] * up


def plate_columns(table, prefix, names):
    """Columns ``prefix + name`` of a forces table as an array, shape (n, len(names))."""
    return table[[f"{prefix}{n}" for n in names]].to_numpy()
