"""The body's vertical load on the plates: centre-of-mass acceleration, body mass, seat force.

With foot plates, the vertical force on the feet is ``F_y = M (g + a_y) - S`` with ``a_y``
the whole-body centre of mass's vertical acceleration and ``S`` the seat's share (zero
once the buttocks are off the seat, thesis eq. 3.9's whole-body balance). Hence

- the body mass ``M`` is the least-squares slope of ``F_y`` on ``g + a_y`` over frames
  where the feet carry the whole body (:func:`regress_body_mass`), or the mean load of a
  static trial on its plates (:func:`static_body_mass`);
- the seat force is inferred as ``S = M (g + a_y) - F_y`` (:func:`inferred_seat_force`),
  whose fall to zero times seat-off without a chair plate
  (:func:`sts_pipeline.kinematics.events.plate_seat_off`).

The centre of mass is :func:`sts_pipeline.kinematics.events.whole_body_com` (the one place
of the body model for events); signals are low-passed at ``EVENT_FILTER_HZ`` before the
difference, so that ``S`` is the low-passed seat force (docs/sagittal.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from sts_pipeline.kinematics.events import EVENT_FILTER_HZ
from sts_pipeline.signal import lowpass

G = 9.81  # [m/s^2], as in the model core
#: frames this long after a (plate) seat-off start the whole-body-on-the-feet window [s]
SEAT_OFF_MARGIN_S = 0.05
MIN_REGRESSION_FRAMES = 10
JACKKNIFE_BLOCK_S = 0.25  # block length of the regression's jackknife [s]


@dataclass(frozen=True)
class MassEstimate:
    """A body mass from the plates, or why there is none.

    Attributes
    ----------
    mass_kg, se_kg : estimate and standard error [kg], None without one
    n : frames (clip) or blocks (static trial) used
    windows_s : the time spans used [s]
    method : how it was found; reason : why there is no estimate (None with one)
    """

    mass_kg: float | None
    se_kg: float | None
    n: int
    windows_s: tuple[tuple[float, float], ...]
    method: str
    reason: str | None = None

    def to_json(self) -> dict:
        return {
            "mass_kg": self.mass_kg,
            "se_kg": self.se_kg,
            "n": self.n,
            "windows_s": [list(w) for w in self.windows_s],
            "method": self.method,
            "reason": self.reason,
        }


def fill_missing(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NaN samples linearly interpolated (ends held), and the mask of the finite ones."""
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    if ok.all() or not ok.any():
        return np.nan_to_num(y), ok
    i = np.arange(y.size)
    return np.interp(i, i[ok], y[ok]), ok


def com_vertical_acceleration(t: np.ndarray, com_y: np.ndarray, rate_hz: float) -> np.ndarray:
    """Vertical acceleration of the centre of mass, (n,) [m/s^2]: ``EVENT_FILTER_HZ``
    low-pass of its height, then two central differences."""
    y = lowpass(np.asarray(com_y, dtype=float), rate_hz, EVENT_FILTER_HZ)
    return np.gradient(np.gradient(y, t), t)


def foot_load(fy_n: np.ndarray, rate_hz: float) -> np.ndarray:
    """The vertical plate force low-passed like the centre of mass, (n,) [N] (NaN samples
    interpolated first; the caller masks them)."""
    filled, _ = fill_missing(fy_n)
    return lowpass(filled, rate_hz, EVENT_FILTER_HZ)


def inferred_seat_force(*, mass_kg: float, a_y: np.ndarray, fy_feet_n: np.ndarray) -> np.ndarray:
    """The seat's share of the vertical load, ``M (g + a_y) - F_feet,y``, (n,) [N]."""
    return mass_kg * (G + np.asarray(a_y)) - np.asarray(fy_feet_n)


def regress_body_mass(
    t: np.ndarray,
    fy_n: np.ndarray,
    a_y: np.ndarray,
    *,
    windows_s: Sequence[tuple[float, float]],
    valid: np.ndarray | None = None,
) -> MassEstimate:
    """Body mass from ``F_y = M (g + a_y)`` over the frames inside ``windows_s``.

    Least squares through the origin, ``M = sum x F / sum x^2`` with ``x = g + a_y``. The
    standard error is the delete-one-block jackknife over consecutive blocks of
    ``JACKKNIFE_BLOCK_S`` (longer than the low-passed residuals' correlation, so the blocks
    are nearly independent; Kuensch 1989, Ann Stat 17:1217).

    Parameters
    ----------
    t : frame times (n,) [s]; fy_n : vertical force on the feet (low-passed) (n,) [N]
    a_y : centre-of-mass vertical acceleration (n,) [m/s^2]
    windows_s : spans where the feet carry the whole body [s]
    valid : frames that may be used (e.g. finite forces, no plate hiding load), or None
    """
    method = "least squares of the vertical plate force on g + a_com,y (feet carry the body)"
    sel = np.zeros(len(t), dtype=bool)
    spans = []
    for lo, hi in windows_s:
        if hi > lo:
            sel |= (t >= lo) & (t <= hi)
            spans.append((float(lo), float(hi)))
    if valid is not None:
        sel &= valid
    sel &= np.isfinite(fy_n) & np.isfinite(a_y)
    n = int(sel.sum())
    if n < MIN_REGRESSION_FRAMES:
        return MassEstimate(None, None, n, tuple(spans), method, reason=_too_few(t, spans, n))
    x, y = G + a_y[sel], fy_n[sel]
    mass = float(x @ y / (x @ x))
    # blocks: consecutive selected frames, split at window gaps and every JACKKNIFE_BLOCK_S
    idx = np.nonzero(sel)[0]
    per_block = max(2, int(round(JACKKNIFE_BLOCK_S / np.median(np.diff(t)))))
    block = np.cumsum(np.r_[0, (np.diff(idx) != 1).astype(int)])
    block = block * (n + 1) + np.arange(n) // per_block
    labels = np.unique(block)
    se = None
    if labels.size >= 3:
        sxy, sxx = x @ y, x @ x
        loo = []
        for b in labels:
            m = block == b
            loo.append((sxy - x[m] @ y[m]) / (sxx - x[m] @ x[m]))
        loo = np.asarray(loo)
        k = loo.size
        se = float(np.sqrt((k - 1) / k * np.sum((loo - loo.mean()) ** 2)))
    return MassEstimate(mass, se, n, tuple(spans), method)


def _too_few(t: np.ndarray, spans: Sequence[tuple[float, float]], n: int) -> str:
    """Why the regression has too few frames: no span (no rise reached seat-off), spans
    beyond the clip, or frames masked (non-finite force, a plate hiding load)."""
    if not spans:
        return "no span where the feet carry the whole body (no rise with a seat-off in the clip)"
    where = ", ".join(f"{lo:.2f}-{hi:.2f} s" for lo, hi in spans)
    inside = int(sum(((t >= lo) & (t <= hi)).sum() for lo, hi in spans))
    masked = f"; {inside - n} of its {inside} frames without a usable plate force" if inside else ""
    return (
        f"only {n} frames with the feet carrying the whole body (need "
        f"{MIN_REGRESSION_FRAMES}) in {where}{masked}"
    )


def static_body_mass(static_meta: Mapping | None, plates: Sequence[int]) -> MassEstimate:
    """Body mass from the static trial's plates (ingest meta.json ``static.forces``).

    The mean of the summed vertical load of ``plates`` over the static trial, / g; the
    standard error from the spread of its block means (ingest's ``block_s`` blocks, long
    against the sway, so nearly independent): sd / sqrt(n_blocks) / g.
    """
    method = "static trial: mean summed vertical load of the foot plates / g"
    forces = (static_meta or {}).get("forces")
    if not forces:
        return MassEstimate(None, None, 0, (), method, reason="no static force file")
    by_index = {int(p["index"]): p for p in forces.get("plates") or []}
    missing = [p for p in plates if p not in by_index]
    if missing:
        return MassEstimate(
            None,
            None,
            0,
            (),
            method,
            reason=f"static force file has no plate {', '.join(map(str, missing))}",
        )
    blocks = np.sum([np.asarray(by_index[p]["block_means_N"], dtype=float) for p in plates], 0)
    blocks = np.atleast_1d(blocks)
    if blocks.size < 2 or not np.isfinite(blocks).all():
        short = "static trial too short"
        return MassEstimate(None, None, int(blocks.size), (), method, reason=short)
    span = forces.get("span_s") or [0.0, 0.0]
    return MassEstimate(
        float(blocks.mean() / G),
        float(blocks.std(ddof=1) / np.sqrt(blocks.size) / G),
        int(blocks.size),
        ((float(span[0]), float(span[1])),),
        method,
    )
