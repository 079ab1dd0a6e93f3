"""Marker gaps: find them, fill the short ones by cubic interpolation, report the rest.

A sample is missing when any coordinate is NaN or when all three are exactly
zero (Vicon writes 0, 0, 0 for an occluded marker). An interior run of missing
samples whose length ``n_missing / rate`` is at most ``max_gap_s`` is filled by
a cubic spline (``scipy.interpolate.CubicSpline``, not-a-knot) through all the
marker's valid samples, evaluated only at the missing ones. Longer runs and
runs touching the first or last frame stay NaN and are reported as spans
``[t_first_missing, t_last_missing]`` on the trial clock.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sts_pipeline.errors import InputError


@dataclass(frozen=True)
class GapReport:
    """Result of :func:`fill_gaps`.

    Parameters
    ----------
    points_m : positions with short gaps filled, missing samples NaN,
        shape (n_frames, n_points, 3) [m]
    filled : marker -> number of frames filled (only markers with fills)
    unfilled : marker -> list of [t0, t1] spans left NaN [s] (first and last
        missing sample of each span)
    long_gaps : marker -> list of [t0, t1] spans left NaN because they are longer
        than the limit (a subset of ``unfilled``)
    """

    points_m: np.ndarray
    filled: dict[str, int]
    unfilled: dict[str, list[list[float]]]
    long_gaps: dict[str, list[list[float]]]


def missing_mask(points: np.ndarray) -> np.ndarray:
    """Missing samples: any NaN coordinate, or all three coordinates exactly 0.

    Parameters
    ----------
    points : shape (n_frames, n_points, 3)

    Returns
    -------
    mask : shape (n_frames, n_points), True where missing
    """
    return np.isnan(points).any(axis=2) | (points == 0.0).all(axis=2)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Runs of True as (start, stop) index pairs, stop exclusive."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True))


def fill_gaps(
    points: np.ndarray,
    *,
    labels: Sequence[str],
    rate_hz: float,
    max_gap_s: float = 0.1,
) -> GapReport:
    """Fill short interior gaps of every marker by cubic interpolation.

    Parameters
    ----------
    points : positions, shape (n_frames, n_points, 3) [m]
    labels : marker names, length n_points
    rate_hz : marker sampling rate [Hz]
    max_gap_s : longest gap that is filled, measured as n_missing / rate_hz [s]

    Returns
    -------
    GapReport
    """
    if max_gap_s < 0:
        raise ValueError("max_gap_s must be >= 0")
    pts = np.array(points, dtype=float, copy=True)
    n_frames = pts.shape[0]
    mask = missing_mask(pts)
    pts[mask] = np.nan
    t = np.arange(n_frames) / rate_hz
    max_n = int(np.floor(max_gap_s * rate_hz + 1e-9))
    filled: dict[str, int] = {}
    unfilled: dict[str, list[list[float]]] = {}
    long_gaps: dict[str, list[list[float]]] = {}
    for j in np.flatnonzero(mask.any(axis=0)):
        name = labels[j]
        valid = ~mask[:, j]
        to_fill = np.zeros(n_frames, dtype=bool)
        for a, b in _runs(mask[:, j]):
            interior = a > 0 and b < n_frames
            if interior and (b - a) <= max_n and valid.sum() >= 4:
                to_fill[a:b] = True
                continue
            span = [float(t[a]), float(t[b - 1])]
            unfilled.setdefault(name, []).append(span)
            if (b - a) > max_n:
                long_gaps.setdefault(name, []).append(span)
        if to_fill.any():
            from scipy.interpolate import CubicSpline  # 0.3 s to import: only when needed

            spline = CubicSpline(t[valid], pts[valid, j, :], axis=0)
            pts[to_fill, j, :] = spline(t[to_fill])
            filled[name] = int(to_fill.sum())
    return GapReport(points_m=pts, filled=filled, unfilled=unfilled, long_gaps=long_gaps)


def check_required(
    report: GapReport,
    *,
    labels: Sequence[str],
    required: Sequence[str],
    source: str | None,
    max_gap_s: float,
) -> None:
    """Raise ``InputError`` when a required marker is absent or has a gap longer than the limit."""
    present = set(labels)
    for name in required:
        if name not in present:
            raise InputError(source, f"required marker {name} is not in the file")
        spans = report.long_gaps.get(name)
        if spans:
            t0, t1 = spans[0]
            more = f" (and {len(spans) - 1} more)" if len(spans) > 1 else ""
            raise InputError(
                source,
                f"required marker {name} has a gap longer than {max_gap_s:g} s "
                f"from t = {t0:.3f} s to {t1:.3f} s{more}",
            )
