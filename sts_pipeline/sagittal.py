"""Sagittal projection of one trial: joint centres, link angles, chair and foot forces, rises.

Reads the ingest folder of one trial (``markers.parquet``, ``forces.parquet``,
``meta.json``) and writes

- ``--out`` (``results/sagittal/{subject}/{trial}.parquet``): one row per
  marker frame with the L/R-mean toe, ankle, knee, hip and head points in the
  sagittal base frame K0 (x forward, y up, origin at the toe joint on the
  floor), frame-by-frame shank/thigh lengths and ankle height, the link
  angles phi1..phi4 (thesis convention; phi1 from the ankle height by eq. 3.1)
  with quintic-spline rates and accelerations (thesis 3.2.2), and the chair
  and foot-plate reactions on the body in K0 resampled to the marker rate
  (chair COP also moved to the seat surface, thesis 3.2.3);
- ``--events-out`` (default: beside ``--out``, ``{trial}.events.json``): every
  rise found (start, seat-off, standing, complete), the selected rise, how
  seat-off was found, the lab frame, the options used and warnings.

Joint centres come from Plug-in Gait outputs (LHJC/RHJC, LKJC/RKJC,
LAJC/RAJC, HEDO) where present, otherwise from raw markers (Harrington hip
regression, lateral/medial marker midpoints or offsets; see
docs/sagittal.md). HEDO is moved --head-offset-m toward the hip along the
hip->HEDO line. Seat-off comes from the chair plate's vertical force (the
last crossing of --seat-off-threshold-bw x body weight above its unloaded
baseline, refined to where the smoothed force reaches the noise floor or a
parabola fitted to the unloading tail reaches zero, whichever is later) or,
with --chair-plate none, from the hip's vertical velocity (10 % of its peak;
flagged ``kinematic``). Several rises per trial are found from the hip height.

Errors (exit 2, one line, nothing written): missing joint-centre markers, a
forward axis that cannot be resolved or contradicts the feet, no rise, a
chair plate that carries no seated load, an ankle higher than the foot length.
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError, check_options
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json, read_parquet
from sts_pipeline.joint_centres import (
    MARKER_RADIUS_M,
    MarkerError,
    MarkerTable,
    head_point,
    joint_centres,
)
from sts_pipeline.signal import lowpass as _lowpass
from sts_pipeline.signal import quintic_derivatives, resample_to_frames
from sts_pipeline.stages.options import optional_float, plate_index, rise_choice

log = logging.getLogger(__name__)

G = 9.81  # [m/s^2], as in the model core
JOINTS = ("toe", "ankle", "knee", "hip", "head")
EVENT_FILTER_HZ = 6.0  # low-pass for event detection only (not for the angles)
FOOT_MARKERS = ("HEE", "TOE", "_calc", "_toe", "_5meta", "ANK", "_ankle")


class SagittalError(ValueError):
    """The trial cannot be projected or segmented (bad or unsuitable input)."""


# --------------------------------------------------------------------------- lab frame


_AXES = {"x": 0, "y": 1, "z": 2}


def parse_axis(label: str) -> np.ndarray:
    """``"+x"``, ``"-y"``... -> unit 3-vector in lab coordinates."""
    label = label.strip().lower()
    if len(label) == 1:
        label = "+" + label
    if len(label) != 2 or label[0] not in "+-" or label[1] not in _AXES:
        raise SagittalError(f"cannot parse axis {label!r} (expected +x, -x, +y, -y, +z, -z)")
    v = np.zeros(3)
    v[_AXES[label[1]]] = 1.0 if label[0] == "+" else -1.0
    return v


@dataclass(frozen=True)
class SagittalFrame:
    """The sagittal plane of a trial in lab coordinates.

    Attributes
    ----------
    forward, vertical : unit 3-vectors (K0 x and y axes in the lab)
    x0_m : lab coordinate along ``forward`` of the K0 origin (trial-mean toe joint)
    floor_m : lab coordinate along ``vertical`` of the floor (K0 y = 0)
    floor_method : how the floor was found
    """

    forward: np.ndarray
    vertical: np.ndarray
    x0_m: float
    floor_m: float
    floor_method: str

    def project(self, p: np.ndarray) -> np.ndarray:
        """Lab points (..., 3) -> K0 (x, y), (..., 2) [m]."""
        return np.stack([p @ self.forward - self.x0_m, p @ self.vertical - self.floor_m], axis=-1)


def resolve_axes(lab_frame: dict, forward_axis: str = "auto") -> tuple[np.ndarray, np.ndarray]:
    """Vertical and forward unit vectors from meta.json's ``lab_frame`` (or an override).

    Raises
    ------
    SagittalError if the forward axis is missing, not a unit vector or not horizontal.
    """
    lab_frame = lab_frame or {}
    try:
        v = np.asarray(lab_frame["vertical_axis"], dtype=float).reshape(3)
    except (KeyError, TypeError, ValueError):
        raise SagittalError("meta.json lab_frame has no usable vertical_axis") from None
    if forward_axis == "auto":
        f = lab_frame.get("forward_axis")
        if f is None:
            raise SagittalError(
                "forward axis unresolved (meta.json lab_frame.forward_axis is null); "
                "pass --forward-axis"
            )
        f = np.asarray(f, dtype=float).reshape(3)
    else:
        f = parse_axis(forward_axis)
    if not (np.isfinite(v).all() and np.isfinite(f).all()):
        raise SagittalError("lab frame axes are not finite")
    v = v / np.linalg.norm(v)
    f = f - (f @ v) * v if abs(f @ v) < 0.1 else None
    if f is None:
        raise SagittalError(
            f"forward axis {forward_axis} is not horizontal (vertical axis {v.round(3).tolist()})"
        )
    return v, f / np.linalg.norm(f)


def floor_height(
    *,
    markers: MarkerTable,
    vertical: np.ndarray,
    plate: dict | None,
) -> tuple[float, str]:
    """The floor's coordinate along ``vertical`` [m] and how it was found.

    From the foot plate's surface (mean of its corners) when there is one,
    else the lowest foot marker (1st percentile over the trial) minus one
    marker radius (``MARKER_RADIUS_M``).
    """
    if plate is not None and plate.get("corners_m") is not None:
        corners = np.asarray(plate["corners_m"], dtype=float).reshape(-1, 3)
        return float(np.mean(corners @ vertical)), f"surface of plate {plate.get('index')}"
    heights = []
    used = []
    for name in markers.names():
        if any(name.upper().endswith(s.upper()) for s in FOOT_MARKERS):
            h = markers.get(name) @ vertical
            if np.isfinite(h).any():
                heights.append(np.nanpercentile(h, 1))
                used.append(name)
    if not heights:
        raise SagittalError("no foot markers to find the floor (and no foot plate)")
    lowest = int(np.argmin(heights))
    return (
        float(heights[lowest] - MARKER_RADIUS_M),
        f"lowest foot marker {used[lowest]} (1st percentile) minus {MARKER_RADIUS_M} m",
    )


# --------------------------------------------------------------------------- angles


def link_angle(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Absolute link angle from the downward vertical, CCW positive, (n,) [rad].

    phi = atan2(dx, -dy) of the vector from the lower to the upper joint (so that
    upper = lower + l (sin phi, -cos phi)), unwrapped and shifted by 2 pi k so that
    its trial mean lies within pi of pi (standing ~ pi).
    """
    d = upper - lower
    phi = np.unwrap(np.arctan2(d[:, 0], -d[:, 1]))
    k = np.round((np.pi - np.mean(phi)) / (2 * np.pi))
    return phi + 2 * np.pi * k


def foot_angle(ankle_height_m: np.ndarray, foot_length_m: float) -> np.ndarray:
    """phi1 from the ankle height, thesis eq. (3.1): 3/2 pi - arcsin(a / l1), [rad].

    Raises
    ------
    SagittalError if the ankle is higher than the foot length (wrong foot length).
    """
    a = np.asarray(ankle_height_m, dtype=float)
    if np.nanmax(a) > foot_length_m:
        raise SagittalError(
            f"ankle height up to {np.nanmax(a):.4f} m exceeds the foot length "
            f"{foot_length_m:.4f} m (eq. 3.1 undefined): check --foot-length-m"
        )
    return 1.5 * np.pi - np.arcsin(np.clip(a / foot_length_m, 0.0, 1.0))


# --------------------------------------------------------------------------- forces


@dataclass(frozen=True)
class PlateSagittal:
    """One plate's reaction on the body in K0 at the marker rate.

    Attributes
    ----------
    fx, fy : force on the body, forward and vertical, (n,) [N]
    cop_x : COP on the plate surface, K0 x, (n,) [m] (NaN where unloaded)
    surface_y : plate surface height in K0 [m]
    fy_analog, t_analog : vertical force at the analog rate (event detection)
    """

    fx: np.ndarray
    fy: np.ndarray
    cop_x: np.ndarray
    surface_y: float
    fy_analog: np.ndarray
    t_analog: np.ndarray


def plate_sagittal(
    forces: pd.DataFrame,
    *,
    plate: int,
    frame: SagittalFrame,
    plate_meta: dict | None,
    t_m: np.ndarray,
    rate_m: float,
) -> PlateSagittal:
    """Project plate ``plate`` (1-based) onto K0 and resample it to the marker frames."""
    cols = [f"fp{plate}_{c}" for c in ("Fx_N", "Fy_N", "Fz_N", "COPx_m", "COPy_m", "COPz_m")]
    missing = [c for c in cols if c not in forces.columns]
    if missing:
        raise SagittalError(f"plate {plate} not in forces.parquet (missing {', '.join(missing)})")
    t_a = forces["time_s"].to_numpy(float)
    F = forces[cols[:3]].to_numpy(float)
    cop = forces[cols[3:]].to_numpy(float)
    fx_a, fy_a = F @ frame.forward, F @ frame.vertical
    copx_a = cop @ frame.forward - frame.x0_m
    if plate_meta is not None and plate_meta.get("corners_m") is not None:
        corners = np.asarray(plate_meta["corners_m"], dtype=float).reshape(-1, 3)
        surface = float(np.mean(corners @ frame.vertical)) - frame.floor_m
    else:
        surface = float(np.nanmedian(cop @ frame.vertical)) - frame.floor_m
        if not np.isfinite(surface):
            surface = 0.0
    return PlateSagittal(
        fx=resample_to_frames(t_a, fx_a, t_m, rate_m),
        fy=resample_to_frames(t_a, fy_a, t_m, rate_m),
        cop_x=resample_to_frames(t_a, copx_a, t_m, rate_m),
        surface_y=surface,
        fy_analog=fy_a,
        t_analog=t_a,
    )


def seat_cop(cop_x: np.ndarray, fx: np.ndarray, fy: np.ndarray, seat_above_plate_m: float):
    """Chair COP moved from the plate surface to the seat surface (thesis 3.2.3), [m].

    With F the force on the body (x forward, y up) acting at the seat COP
    x_s at height s above the plate, the plate sees -F; equal moments about
    the plate's lateral axis give x_s Fy - s Fx = x_p Fy, so
    x_s = x_p + s Fx / Fy (thesis: Delta r_x = s F_bx / F_by, seat minus plate).
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        return cop_x + seat_above_plate_m * fx / fy


# --------------------------------------------------------------------------- events


def lowpass(y: np.ndarray, rate_hz: float, cutoff_hz: float = EVENT_FILTER_HZ) -> np.ndarray:
    """``signal.lowpass`` at the event-detection cut-off by default."""
    return _lowpass(y, rate_hz, cutoff_hz)


@dataclass(frozen=True)
class Rise:
    """One sit-to-stand transition, times on the trial clock [s].

    Attributes
    ----------
    start_s : movement onset (trunk flexion) or the clip start if not observed
    seat_off_s : the buttocks leave the seat
    standing_s : the hip stops rising (None if the clip ends first)
    complete : seated phase, seat-off and standing all inside the clip
    notes : why a rise is incomplete
    """

    start_s: float
    seat_off_s: float
    standing_s: float | None
    complete: bool
    notes: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {
            "start_s": self.start_s,
            "seat_off_s": self.seat_off_s,
            "standing_s": self.standing_s,
            "complete": self.complete,
            "notes": list(self.notes),
        }


@dataclass(frozen=True)
class RiseWindow:
    """Frame indices bounding one rise (from hip-height hysteresis)."""

    lo: int  # first frame to search (after the previous sit-down)
    high: int  # first frame in the "standing" band
    hi: int  # last frame before the next sit-down (or the clip end)


SMOOTH_S = 0.01  # moving-average window for the chair-force noise floor [s]
NOISE_K = 4.0  # noise-floor level in sigmas of the smoothed unloaded force
MIN_RISE_M = 0.08  # hip must rise at least this much for a rise
RISE_LOW, RISE_HIGH = 0.3, 0.7  # hysteresis bands as fractions of the hip range


def rise_windows(hip_y: np.ndarray) -> list[RiseWindow]:
    """Rises as transitions of the (smoothed) hip height from the low to the high band.

    Raises
    ------
    SagittalError if the hip height range is below ``MIN_RISE_M`` or no rise is found.
    """
    lo_lvl, hi_lvl = np.percentile(hip_y, [5, 95])
    span = hi_lvl - lo_lvl
    if span < MIN_RISE_M:
        raise SagittalError(
            f"no rise found: the hip height varies by only {span:.3f} m "
            f"(< {MIN_RISE_M} m); no kinematic seat-off"
        )
    low = hip_y < lo_lvl + RISE_LOW * span
    high = hip_y > lo_lvl + RISE_HIGH * span
    ups, downs = [], []
    state = "low" if low[0] or not high[0] else "high"
    last_low = 0 if state == "low" else None
    for i in range(len(hip_y)):
        if state == "low" and high[i]:
            ups.append((last_low, i))
            state = "high"
        elif state == "high" and low[i]:
            downs.append(i)
            state = "low"
        if low[i]:
            last_low = i
    windows = []
    for _, i_high in ups:
        prev_down = max([d for d in downs if d < i_high], default=0)
        next_down = min([d for d in downs if d > i_high], default=len(hip_y) - 1)
        windows.append(RiseWindow(lo=prev_down, high=i_high, hi=next_down))
    if not windows:
        raise SagittalError(
            "no rise found: the hip never rises from the seated to the standing band"
        )
    return windows


def kinematic_seat_off(
    t: np.ndarray, vy_hip: np.ndarray, w: RiseWindow, fraction: float = 0.1
) -> tuple[float, bool]:
    """Kinematic seat-off: the last instant before the peak hip vertical velocity at which
    it is below ``fraction`` of that peak (linear interpolation between frames).

    Returns (time [s], observed) where observed is False when the velocity is already
    above the threshold at the window start (the clip starts at or after seat-off).
    """
    seg = slice(w.lo, w.high + 1)
    i_pk = w.lo + int(np.argmax(vy_hip[seg]))
    thr = fraction * vy_hip[i_pk]
    below = np.nonzero(vy_hip[w.lo : i_pk + 1] < thr)[0]
    if below.size == 0:
        return float(t[w.lo]), False
    i = w.lo + int(below[-1])
    v0, v1 = vy_hip[i], vy_hip[i + 1]
    frac = (thr - v0) / (v1 - v0) if v1 != v0 else 0.0
    return float(t[i] + frac * (t[i + 1] - t[i])), True


def _crossing(t: np.ndarray, f: np.ndarray, i: int, level: float) -> float:
    """Time of the last downward crossing of ``level`` at or before sample i+1 (linear)."""
    idx = np.nonzero(f[: i + 1] > level)[0]
    j = int(idx[-1]) if idx.size else i
    f0, f1 = f[j], f[min(j + 1, f.size - 1)]
    if f0 == f1 or j + 1 >= t.size:
        return float(t[j])
    return float(t[j] + (f0 - level) / (f0 - f1) * (t[j + 1] - t[j]))


def _quadratic_zero(t: np.ndarray, f: np.ndarray, i: int, *, lo: float, hi: float) -> float | None:
    """Instant the unloading force reaches zero, from a quadratic fit to its tail.

    A least-squares parabola F(t) is fitted to the samples of the last descent
    from ``hi`` down to ``lo`` (up to sample i+1); seat-off is its first zero
    after the ``lo`` crossing, or its vertex when it touches down without a real
    zero (a tangential unloading), kept within 0.3 s of the crossing. None when
    there are fewer than 8 samples.
    """
    j_hi = np.nonzero(f[: i + 1] > hi)[0]
    j0 = int(j_hi[-1]) + 1 if j_hi.size else 0
    ts, fs = t[j0 : i + 2], f[j0 : i + 2]
    ok = (fs > 0.5 * lo) & (fs < hi)
    ts, fs = ts[ok], fs[ok]
    if ts.size < 8:
        return None
    t_lo = _crossing(t, f, i, lo)
    tc = ts.mean()
    c2, c1, c0 = np.polyfit(ts - tc, fs, 2)
    roots = np.roots([c2, c1, c0]) if abs(c2) > 0 else np.array([-c0 / c1])
    real = np.sort(roots[np.abs(roots.imag) < 1e-12].real) + tc
    after = real[real >= t_lo - 0.05]
    if after.size:
        t0 = float(after[0])
    elif c2 > 0:
        t0 = float(tc - c1 / (2 * c2))
    else:
        return None
    return float(np.clip(t0, t_lo, t_lo + 0.3))


@dataclass(frozen=True)
class ChairSeatOff:
    """Chair-force seat-off of one rise."""

    time_s: float
    threshold_n: float
    baseline_n: float
    seated_load_n: float


def chair_seat_off(
    t_a: np.ndarray,
    fy_a: np.ndarray,
    *,
    t_lo: float,
    t_hi: float,
    weight_n: float,
    threshold_bw: float,
) -> ChairSeatOff:
    """Seat-off from the chair's vertical force on the body, analog rate.

    The unloaded baseline b and the noise sigma (of the 10 ms moving average)
    come from 0.2-0.7 s after the first sample below ``threshold_bw`` x body
    weight. The last crossing t1 of that threshold (above b) is refined to the
    later of (a) the last instant the moving average exceeds b + 4 sigma (the
    noise floor; at least 1e-4 body weight) and (b) the zero of a parabola
    fitted to the unloading tail (``_quadratic_zero``): the buttocks' last
    contact. (a) catches slowly fading (Gaussian-like) tails, (b) extrapolates
    tangential touch-downs that sink into the noise.

    Raises
    ------
    SagittalError if the chair carries no seated load (< 10 % body weight) in the window.
    """
    sel = (t_a >= t_lo) & (t_a <= t_hi) & np.isfinite(fy_a)
    ta, fa = t_a[sel], fy_a[sel]
    if ta.size < 3:
        raise SagittalError("chair plate has no samples in the rise window")
    seated = float(np.max(fa))
    if seated < 0.1 * weight_n:
        raise SagittalError(
            f"chair plate carries no seated load before the rise (max {seated:.1f} N = "
            f"{100 * seated / weight_n:.1f} % body weight): no usable chair seat-off; "
            "wrong --chair-plate? (use --chair-plate none for kinematic seat-off)"
        )
    thr = threshold_bw * weight_n
    rate = 1.0 / np.median(np.diff(ta))
    # unloaded baseline and noise from 0.2-0.7 s after the coarse crossing
    i_max = int(np.argmax(fa))
    after = np.nonzero(fa[i_max:] < thr)[0]
    n_ma = max(1, int(round(SMOOTH_S * rate)) | 1)
    f_s = np.convolve(fa, np.ones(n_ma) / n_ma, mode="same")  # centred moving average
    baseline, noise = 0.0, None
    if after.size:
        i_c = i_max + int(after[0])
        span = slice(i_c + int(0.2 * rate), i_c + int(0.7 * rate))
        if fa[span].size > 10 * n_ma:
            baseline = float(np.median(fa[span]))
            noise = 1.4826 * float(np.median(np.abs(f_s[span] - np.median(f_s[span]))))
    above = np.nonzero(fa - baseline > thr)[0]
    i = int(above[-1])
    if i + 1 >= ta.size:
        raise SagittalError(
            "chair plate stays loaded through the rise: no usable chair seat-off "
            "(wrong --chair-plate? use --chair-plate none for kinematic seat-off)"
        )
    f = fa - baseline
    t1 = _crossing(ta, f, i, thr)
    # (a) the smoothed force reaching the noise floor (4 sigma above the baseline)
    level = max(NOISE_K * noise, 1e-4 * weight_n) if noise is not None else thr
    g = f_s - baseline
    j_end = int(np.searchsorted(ta, t1 + 0.3))
    idx = np.nonzero(g[:j_end] > level)[0]
    t_nf = _crossing(ta, g, int(idx[-1]), level) if idx.size else t1
    # (b) the zero of a parabola through the unloading tail
    t_q = _quadratic_zero(ta, f, i, lo=thr, hi=max(5 * thr, 0.25 * weight_n))
    t_so = max(t_nf, t1 if t_q is None else t_q)
    return ChairSeatOff(time_s=t_so, threshold_n=thr, baseline_n=baseline, seated_load_n=seated)


def standing_time(
    t: np.ndarray, vy_hip: np.ndarray, w: RiseWindow, fraction: float = 0.05
) -> float | None:
    """First instant after the peak hip vertical velocity when it falls below ``fraction``
    of the peak; None when the clip (window) ends first."""
    i_pk = w.lo + int(np.argmax(vy_hip[w.lo : w.high + 1]))
    thr = fraction * vy_hip[i_pk]
    below = np.nonzero(vy_hip[i_pk : w.hi + 1] < thr)[0]
    if below.size == 0:
        return None
    i = i_pk + int(below[0])
    v0, v1 = vy_hip[i - 1], vy_hip[i]
    frac = (v0 - thr) / (v0 - v1) if v0 != v1 else 1.0
    return float(t[i - 1] + frac * (t[i] - t[i - 1]))


def movement_onset(
    t: np.ndarray, dphi4: np.ndarray, w: RiseWindow, seat_off_s: float, fraction: float = 0.05
) -> tuple[float, bool]:
    """Rise start: onset of trunk flexion (phi4 decreasing) before seat-off.

    The last instant before the peak flexion rate (max of -dphi4 between the
    window start and seat-off) at which the rate is below ``fraction`` of it.
    Returns (time, observed); observed is False when the trunk is already
    flexing at the window start.
    """
    i_so = int(np.searchsorted(t, seat_off_s))
    i_so = max(min(i_so, len(t) - 1), w.lo + 1)
    rate = -dphi4
    i_pk = w.lo + int(np.argmax(rate[w.lo : i_so + 1]))
    thr = fraction * rate[i_pk]
    below = np.nonzero(rate[w.lo : i_pk + 1] < thr)[0]
    if below.size == 0 or rate[i_pk] <= 0:
        return float(t[w.lo]), False
    i = w.lo + int(below[-1])
    return float(t[i]), i > w.lo


# --------------------------------------------------------------------------- the core


@dataclass(frozen=True)
class SagittalOptions:
    """Options of the sagittal stage (CLI flags; see ``sts sagittal --help``).

    Attributes
    ----------
    foot_length_m : l1 [m]; head_offset_m : HEDO shift toward the hip [m]
    chair_plate, feet_plate : 1-based plate indices or None
    chair_height_m : seat surface above the floor [m] (COP transfer, thesis 3.2.3)
    body_mass_kg : None -> meta subject_data
    rise : ``"first_complete"`` or a 0-based rise index
    seat_off_threshold_bw : chair-force threshold, fraction of body weight
    forward_axis : ``"auto"`` (meta.json) or ``"+x"``, ``"-y"``...
    """

    foot_length_m: float = 0.17
    head_offset_m: float = 0.1536
    chair_plate: int | None = 1
    feet_plate: int | None = 2
    chair_height_m: float = 0.45
    body_mass_kg: float | None = None
    rise: str | int = "first_complete"
    seat_off_threshold_bw: float = 0.02
    forward_axis: str = "auto"


@dataclass(frozen=True)
class SagittalResult:
    """Output of ``sagittal_trial``: the table and the events document (without provenance)."""

    table: pd.DataFrame
    events: dict
    warnings: tuple[str, ...] = field(default_factory=tuple)


def _trim_invalid(points: dict[str, np.ndarray], t: np.ndarray) -> tuple[slice, list[str]]:
    """Frames where every joint centre is finite; only leading/trailing frames may drop."""
    ok = np.ones(len(t), dtype=bool)
    for p in points.values():
        ok &= np.isfinite(p).all(axis=-1)
    if not ok.any():
        raise MarkerError("no frame has all joint centres")
    i0, i1 = int(np.argmax(ok)), len(ok) - int(np.argmax(ok[::-1]))
    bad_inside = ~ok[i0:i1]
    if bad_inside.any():
        j = i0 + int(np.argmax(bad_inside))
        names = [n for n, p in points.items() if not np.isfinite(p[j]).all()]
        raise SagittalError(
            f"joint centre(s) {', '.join(names)} missing at t = {t[j]:.3f} s "
            "(an unfilled gap; raise ingest --max-gap-s or fix the markers)"
        )
    warns = []
    if i0 > 0 or i1 < len(ok):
        warns.append(
            f"frames without all joint centres dropped at the clip ends: "
            f"{i0} leading, {len(ok) - i1} trailing"
        )
    return slice(i0, i1), warns


def sagittal_trial(
    *,
    markers: pd.DataFrame,
    forces: pd.DataFrame | None,
    meta: dict,
    options: SagittalOptions,
) -> SagittalResult:
    """Project one ingested trial onto the sagittal plane and find its rises.

    Parameters
    ----------
    markers, forces : ingest tables (lab frame, SI; docs/contracts.md "ingest")
    meta : ingest meta.json contents
    options : stage options

    Returns
    -------
    SagittalResult

    Raises
    ------
    SagittalError, MarkerError for unsuitable input.
    """
    warnings: list[str] = []
    opt = options
    subject_data = meta.get("subject_data") or {}
    height = subject_data.get("height_m")
    mass = opt.body_mass_kg if opt.body_mass_kg is not None else subject_data.get("body_mass_kg")
    rate_m = float(meta.get("marker_rate_hz") or 1.0 / np.median(np.diff(markers["time_s"])))
    vertical, forward = resolve_axes(meta.get("lab_frame"), opt.forward_axis)

    # --- joint centres, lab frame
    jc = joint_centres(markers, subject_data=subject_data, height_m=height)
    hip3 = jc.mean("hip")
    head = head_point(markers, hip=hip3, height_m=height)
    if head.kind == "hedo":
        head3 = head.position - opt.head_offset_m * (
            (head.position - hip3) / np.linalg.norm(head.position - hip3, axis=-1, keepdims=True)
        )
        head_method = f"{head.method} moved {opt.head_offset_m} m toward the hip"
    else:
        head3 = head.position
        head_method = head.method
        warnings.append(f"no HEDO: head point = {head.method}; --head-offset-m not applied")
    t_all = markers["time_s"].to_numpy(float)
    points3 = {
        "L toe": jc.left["toe"],
        "R toe": jc.right["toe"],
        "L ankle": jc.left["ankle"],
        "R ankle": jc.right["ankle"],
        "L knee": jc.left["knee"],
        "R knee": jc.right["knee"],
        "L hip": jc.left["hip"],
        "R hip": jc.right["hip"],
        "head": head3,
    }
    keep, w = _trim_invalid(points3, t_all)
    warnings += w
    t = t_all[keep]

    def lr(j):
        return jc.mean(j)[keep]

    toe3, ankle3, knee3, hip3 = lr("toe"), lr("ankle"), lr("knee"), hip3[keep]
    head3 = head3[keep]

    # --- forward axis against the anatomy: toes anterior of the ankles
    fwd_toe = float(np.mean((toe3 - ankle3) @ forward))
    if fwd_toe <= 0:
        raise SagittalError(
            f"forward axis {np.round(forward, 3).tolist()} contradicts the feet "
            f"(toes {abs(fwd_toe):.3f} m behind the ankles): the facing direction "
            "cannot be resolved; pass --forward-axis"
        )

    # --- K0: origin at the trial-mean toe joint, y = 0 at the floor
    plates = {p.get("index"): p for p in meta.get("plates") or []}
    feet_meta = plates.get(opt.feet_plate) if opt.feet_plate else None
    floor, floor_method = floor_height(
        markers=MarkerTable(markers.iloc[keep]), vertical=vertical, plate=feet_meta
    )
    frame = SagittalFrame(
        forward=forward,
        vertical=vertical,
        x0_m=float(np.mean(toe3 @ forward)),
        floor_m=floor,
        floor_method=floor_method,
    )
    P = {
        "toe": frame.project(toe3),
        "ankle": frame.project(ankle3),
        "knee": frame.project(knee3),
        "hip": frame.project(hip3),
        "head": frame.project(head3),
    }
    # the model's toe joint is the pivot on the floor (thesis fig. 3.3)
    P["toe"][:, 1] = 0.0

    # --- lengths (3-D, per side, then L/R mean) and ankle height
    def dist(a, b):
        return np.linalg.norm(a[keep] - b[keep], axis=-1)

    shank = 0.5 * (
        dist(jc.left["knee"], jc.left["ankle"]) + dist(jc.right["knee"], jc.right["ankle"])
    )
    thigh = 0.5 * (dist(jc.left["hip"], jc.left["knee"]) + dist(jc.right["hip"], jc.right["knee"]))
    ankle_h = P["ankle"][:, 1]
    if np.nanmin(ankle_h) < 0:
        warnings.append(
            f"ankle below the floor (min {np.nanmin(ankle_h):.4f} m): clipped to 0 in eq. 3.1"
        )

    # --- link angles and their quintic-spline derivatives (thesis 3.2.2)
    phi = np.column_stack(
        [
            foot_angle(ankle_h, opt.foot_length_m),
            link_angle(P["ankle"], P["knee"]),
            link_angle(P["knee"], P["hip"]),
            link_angle(P["hip"], P["head"]),
        ]
    )
    dphi = np.empty_like(phi)
    ddphi = np.empty_like(phi)
    for i in range(4):
        dphi[:, i], ddphi[:, i] = quintic_derivatives(t, phi[:, i])

    table = {"time_s": t}
    for j in JOINTS:
        table[f"{j}_x_m"] = P[j][:, 0]
        table[f"{j}_y_m"] = P[j][:, 1]
    table["shank_length_m"] = shank
    table["thigh_length_m"] = thigh
    table["ankle_height_m"] = ankle_h
    for i in range(4):
        table[f"phi{i + 1}_rad"] = phi[:, i]
    for i in range(4):
        table[f"dphi{i + 1}_rad_s"] = dphi[:, i]
    for i in range(4):
        table[f"ddphi{i + 1}_rad_s2"] = ddphi[:, i]

    # --- forces
    chair = feet = None
    has_forces = forces is not None and len(forces.columns) > 1
    if opt.chair_plate is not None:
        if not has_forces:
            raise SagittalError(
                f"--chair-plate {opt.chair_plate} but forces.parquet has no force plates"
            )
        chair = plate_sagittal(
            forces,
            plate=opt.chair_plate,
            frame=frame,
            plate_meta=plates.get(opt.chair_plate),
            t_m=t,
            rate_m=rate_m,
        )
        table["chair_Fx_N"] = chair.fx
        table["chair_Fy_N"] = chair.fy
        table["chair_COPx_m"] = chair.cop_x
        s = opt.chair_height_m - chair.surface_y
        table["chair_seat_COPx_m"] = seat_cop(chair.cop_x, chair.fx, chair.fy, s)
    if opt.feet_plate is not None:
        if not has_forces:
            raise SagittalError(f"--feet-plate {opt.feet_plate} but forces.parquet has no plates")
        feet = plate_sagittal(
            forces,
            plate=opt.feet_plate,
            frame=frame,
            plate_meta=feet_meta,
            t_m=t,
            rate_m=rate_m,
        )
        table["feet_Fx_N"] = feet.fx
        table["feet_Fy_N"] = feet.fy
        table["feet_COPx_m"] = feet.cop_x
        # moment about K0's z axis (x forward cross y up) through the origin, CCW +
        table["feet_Mz_Nm"] = feet.cop_x * feet.fy - feet.surface_y * feet.fx

    # --- rises
    hip_y_s = lowpass(P["hip"][:, 1], rate_m)
    vy_hip = np.gradient(hip_y_s, t)
    dphi4_s = np.gradient(lowpass(phi[:, 3], rate_m), t)
    windows = rise_windows(hip_y_s)
    if chair is not None:
        if mass is None:
            raise SagittalError("body mass unknown (no --body-mass-kg, none in meta.json)")
        weight = float(mass) * G
    rises: list[Rise] = []
    so_details = []
    for w_ in windows:
        notes = []
        if chair is not None:
            # search up to the hip reaching the standing band (+0.5 s margin)
            t_hi = min(t[w_.hi], t[w_.high] + 0.5)
            so = chair_seat_off(
                chair.t_analog,
                chair.fy_analog,
                t_lo=t[w_.lo],
                t_hi=t_hi,
                weight_n=weight,
                threshold_bw=opt.seat_off_threshold_bw,
            )
            so_t, so_obs = so.time_s, True
            so_details.append(
                {
                    "seat_off_s": so.time_s,
                    "threshold_N": so.threshold_n,
                    "baseline_N": so.baseline_n,
                    "seated_load_N": so.seated_load_n,
                    "seated_load_bw": so.seated_load_n / weight,
                }
            )
        else:
            so_t, so_obs = kinematic_seat_off(t, vy_hip, w_)
        if not so_obs:
            notes.append("seat-off at or before the clip start")
        start, start_obs = movement_onset(t, dphi4_s, w_, so_t)
        if not start_obs:
            notes.append("no seated phase before the rise in the clip")
        stand = standing_time(t, vy_hip, w_)
        if stand is None:
            notes.append("the clip ends before standing")
        rises.append(
            Rise(
                start_s=min(start, so_t),
                seat_off_s=so_t,
                standing_s=stand,
                complete=bool(so_obs and start_obs and stand is not None),
                notes=tuple(notes),
            )
        )

    if opt.rise == "first_complete":
        complete = [i for i, r in enumerate(rises) if r.complete]
        if complete:
            selected = complete[0]
        else:
            selected = 0
            warnings.append("no complete rise in the clip: selected rise 0 (incomplete)")
    else:
        selected = int(opt.rise)
        if not 0 <= selected < len(rises):
            raise SagittalError(f"--rise {selected}: the trial has {len(rises)} rise(s)")

    method = "chair_force" if chair is not None else "kinematic"
    if chair is not None:
        thr_doc = {
            "description": (
                "last instant the chair's vertical force on the body exceeds value x body "
                "weight above its unloaded baseline, extrapolated linearly (from 3x and 1x "
                "the threshold) down to the baseline"
            ),
            "value": opt.seat_off_threshold_bw,
            "unit": "body weight",
            "per_rise": so_details,
        }
    else:
        thr_doc = {
            "description": (
                "kinematic: last instant before the peak hip vertical velocity (6 Hz "
                "low-pass) at which it is below value x that peak"
            ),
            "value": 0.1,
            "unit": "fraction of peak hip vertical velocity",
        }
    events = {
        "subject": meta.get("subject"),
        "trial": meta.get("trial"),
        "rises": [r.to_json() for r in rises],
        "selected_rise": selected,
        "seat_off_s": rises[selected].seat_off_s,
        "seat_off_method": method,
        "seat_off_threshold": thr_doc,
        "lab_frame": meta.get("lab_frame"),
        "forward_axis_used": forward.tolist(),
        "vertical_axis_used": vertical.tolist(),
        "floor": {"height_along_vertical_m": floor, "method": floor_method},
        "origin_forward_m": frame.x0_m,
        "body_mass_kg": None if mass is None else float(mass),
        "height_m": height,
        "foot_length_m": opt.foot_length_m,
        "head_offset_m": opt.head_offset_m,
        "chair_height_m": opt.chair_height_m,
        "chair_plate": opt.chair_plate,
        "feet_plate": opt.feet_plate,
        "marker_rate_hz": rate_m,
        "joint_centres": {**jc.methods, "head": head_method},
        "warnings": warnings,
    }
    return SagittalResult(table=pd.DataFrame(table), events=events, warnings=tuple(warnings))


# --------------------------------------------------------------------------- the edge


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--ingest-dir",
        required=True,
        type=Path,
        help="ingest folder of one trial (markers.parquet, forces.parquet, meta.json)",
    )
    parser.add_argument("--out", required=True, type=Path, help="output parquet (sagittal table)")
    parser.add_argument(
        "--events-out",
        type=Path,
        default=None,
        help="events JSON (default: beside --out, <stem>.events.json)",
    )
    parser.add_argument("--foot-length-m", type=float, default=0.17, help="l1 [m] (default 0.17)")
    parser.add_argument(
        "--head-offset-m",
        type=float,
        default=0.1536,
        help="shift of HEDO toward the hip [m] (thesis 3.2.2; default 0.1536)",
    )
    parser.add_argument(
        "--chair-plate",
        type=plate_index,
        default=1,
        help="chair plate index (1-based) or 'none' (default 1)",
    )
    parser.add_argument(
        "--feet-plate",
        type=plate_index,
        default=2,
        help="foot plate index (1-based) or 'none' (default 2)",
    )
    parser.add_argument(
        "--chair-height-m",
        type=float,
        default=0.45,
        help="seat surface above the floor [m], for the COP transfer (default 0.45)",
    )
    parser.add_argument(
        "--body-mass-kg",
        type=optional_float,
        default=None,
        help="body mass [kg] (default: meta.json subject_data)",
    )
    parser.add_argument(
        "--rise",
        type=rise_choice,
        default="first_complete",
        help="rise used downstream: 'first_complete' (default) or a 0-based index",
    )
    parser.add_argument(
        "--seat-off-threshold-bw",
        type=float,
        default=0.02,
        help="chair vertical force threshold for seat-off, fraction of body weight (0.02)",
    )
    parser.add_argument(
        "--forward-axis",
        default="auto",
        help="'auto' (meta.json lab_frame) or a lab axis: +x -x +y -y +z -z",
    )


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    check_options(
        args,
        positive=("foot_length_m", "chair_height_m", "body_mass_kg", "seat_off_threshold_bw"),
    )
    d: Path = args.ingest_dir
    meta_path, markers_path, forces_path = (
        d / "meta.json",
        d / "markers.parquet",
        d / "forces.parquet",
    )
    meta = read_json(meta_path)
    for key, kind in (("subject_data", dict), ("lab_frame", dict), ("plates", list)):
        if meta.get(key) is not None and not isinstance(meta[key], kind):
            raise InputError(
                meta_path, f"{key} is a {type(meta[key]).__name__}, not a {kind.__name__}"
            )
    markers = read_parquet(markers_path, columns=["time_s"])
    forces = read_parquet(forces_path, columns=["time_s"])  # ingest always writes it
    if args.forward_axis != "auto":
        try:
            parse_axis(args.forward_axis)
        except SagittalError as exc:
            raise InputError(None, str(exc)) from None
    options = SagittalOptions(
        foot_length_m=args.foot_length_m,
        head_offset_m=args.head_offset_m,
        chair_plate=args.chair_plate,
        feet_plate=args.feet_plate,
        chair_height_m=args.chair_height_m,
        body_mass_kg=args.body_mass_kg,
        rise=args.rise,
        seat_off_threshold_bw=args.seat_off_threshold_bw,
        forward_axis=args.forward_axis,
    )
    try:
        result = sagittal_trial(markers=markers, forces=forces, meta=meta, options=options)
    except MarkerError as exc:
        raise InputError(markers_path, str(exc)) from None
    except SagittalError as exc:
        raise InputError(d, str(exc)) from None
    events_out = args.events_out or args.out.with_name(args.out.stem + ".events.json")
    inputs = [p for p in (meta_path, markers_path, forces_path) if p.is_file()]
    events = dict(result.events)
    events["provenance"] = provenance(inputs)
    with AtomicGroup() as group:
        result.table.to_parquet(group.path(args.out), index=False)
        group.path(events_out).write_text(dumps_json(events))
    for wmsg in result.warnings:
        log.warning(wmsg)
    r = result.events["rises"][result.events["selected_rise"]]
    log.info(
        "%s: %d frames, %d rise(s), selected %d: seat-off %.3f s (%s); %.2f s",
        d,
        len(result.table),
        len(result.events["rises"]),
        result.events["selected_rise"],
        r["seat_off_s"],
        result.events["seat_off_method"],
        time.perf_counter() - t0,
    )
