"""Force plates in the sagittal frame: projection and summing at the marker frames, the seat
COP, and the checks of the plate data against the body (missing spans, COP off the feet,
static-trial fit, loads a processing threshold hides).

The geometry of a trial's frame (``SagittalFrame``) comes from :mod:`.sagittal`, which calls
these per plate (docs/sagittal.md, docs/cli_errors.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from sts_pipeline.kinematics import SagittalError
from sts_pipeline.signal import resample_to_frames

if TYPE_CHECKING:
    from sts_pipeline.kinematics.sagittal import SagittalFrame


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
    plate: int | Sequence[int],
    frame: SagittalFrame,
    plate_meta: dict | Sequence[dict | None] | None,
    t_m: np.ndarray,
    rate_m: float,
) -> PlateSagittal:
    """Project plate ``plate`` (1-based), or the sum of several, onto K0 at the marker frames.

    Several plates act as one: forces are summed and the combined COP is the point on
    the mean surface height ``s`` with the same moment about the K0 lateral axis,
    ``COPx = (sum_i (COPx_i Fy_i - s_i Fx_i) + s Fx) / Fy`` (an unloaded plate, whose COP
    is NaN, contributes its force but no moment). A sample where any plate has no force
    data is missing (NaN) in the sum, not zero; the marker-frame means ignore missing
    samples (``signal.resample_to_frames``), so a frame with none is NaN.
    """
    plates = [plate] if isinstance(plate, int | np.integer) else list(plate)
    metas = plate_meta if isinstance(plate_meta, list | tuple) else [plate_meta] * len(plates)
    t_a = forces["time_s"].to_numpy(float)
    fx_a = np.zeros(t_a.size)
    fy_a = np.zeros(t_a.size)
    mz_a = np.zeros(t_a.size)
    surfaces = []
    for p, meta_p in zip(plates, metas, strict=True):
        cols = [f"fp{p}_{c}" for c in ("Fx_N", "Fy_N", "Fz_N", "COPx_m", "COPy_m", "COPz_m")]
        missing = [c for c in cols if c not in forces.columns]
        if missing:
            raise SagittalError(f"plate {p} not in forces.parquet (missing {', '.join(missing)})")
        F = forces[cols[:3]].to_numpy(float)
        cop = forces[cols[3:]].to_numpy(float)
        fx, fy = F @ frame.forward, F @ frame.vertical
        copx = cop @ frame.forward - frame.x0_m
        if meta_p is not None and meta_p.get("corners_m") is not None:
            corners = np.asarray(meta_p["corners_m"], dtype=float).reshape(-1, 3)
            surface = float(np.mean(corners @ frame.vertical)) - frame.floor_m
        else:
            surface = float(np.nanmedian(cop @ frame.vertical)) - frame.floor_m
            if not np.isfinite(surface):
                surface = 0.0
        surfaces.append(surface)
        # a sample without data (NaN force: a gap, a file shorter than the markers) stays
        # missing in the sum, never a measured 0 N; an unloaded plate reads 0 N with no COP
        # and adds its force but no moment
        fx_a += fx
        fy_a += fy
        if len(plates) == 1:
            copx_a = copx
        mz_a += np.where(np.isfinite(copx), copx * fy - surface * fx, 0.0 * fx)
    surface = float(np.mean(surfaces))
    if len(plates) > 1:
        with np.errstate(invalid="ignore", divide="ignore"):
            copx_a = (mz_a + surface * fx_a) / fy_a
        any_cop = np.zeros(t_a.size, dtype=bool)
        for p in plates:
            any_cop |= np.isfinite(forces[f"fp{p}_COPx_m"].to_numpy(float))
        copx_a[~any_cop] = np.nan
    return PlateSagittal(
        fx=resample_to_frames(t_a, fx_a, t_m, rate_m),
        fy=resample_to_frames(t_a, fy_a, t_m, rate_m),
        cop_x=resample_to_frames(t_a, copx_a, t_m, rate_m),
        surface_y=surface,
        fy_analog=fy_a,
        t_analog=t_a,
    )


def missing_force_warnings(what: str, plates, t: np.ndarray, fy: np.ndarray) -> list[str]:
    """One warning per span of marker frames where a plate sum has no force data (NaN):
    later stages treat the span as unmeasured; it is never a measured 0 N."""
    gone = ~np.isfinite(np.asarray(fy, dtype=float))
    if not gone.any():
        return []
    edges = np.flatnonzero(np.diff(np.concatenate([[0], gone.astype(int), [0]])))
    ids = ", ".join(str(p) for p in (plates if isinstance(plates, list | tuple) else [plates]))
    return [
        f"{what} plate(s) {ids}: no force data from {t[a]:.3f} to {t[b - 1]:.3f} s "
        f"({b - a} frame(s)): left missing, not read as 0 N"
        for a, b in zip(edges[::2], edges[1::2], strict=True)
    ]


#: The foot's extent beyond its joint centres on the floor [m]: the heel behind the ankle,
#: the toe tips ahead of the toe joint (the same extent as the verdict's support,
#: ``verdict.VerdictLimits``).
HEEL_BEHIND_ANKLE_M = 0.05
TOES_AHEAD_M = 0.05
#: A plate's COP farther than this outside the feet's extent is off the foot [m]. Choice:
#: 5 cm covers the joint centres' and the COP's own errors (marker placement and soft
#: tissue, about 1-2 cm each; a plate's COP precision under a tenth of body weight, about
#: 1 cm) and shoes longer than the foot; the errors it is for move the COP by decimetres
#: (``units=mm`` over metres: 0.40 m; a plate origin or axis off), and the demo's COP stays
#: inside the extent itself.
COP_OFF_FOOT_TOLERANCE_M = 0.05
#: A plate is loaded at a frame when it carries at least this fraction of body weight (of
#: its own peak without a body mass): lighter loads give a COP of centimetres' precision.
COP_CHECK_MIN_LOAD_BW = 0.10
#: Warn when the COP is off the foot on at least this share of the loaded frames: a short
#: transient (a foot sliding, a step) is not a file error; a wrong unit or origin is on all.
COP_OFF_FOOT_MIN_SHARE = 0.01


#: A static-trial cluster fit whose mean residual RMS exceeds this is a warning [m].
#: Choice: 15 mm lies above the soft-tissue residuals of a good static trial (the demo's
#: pelvis 1.9 mm; the OpenCap S4 shanks, whose clusters hold the knee and ankle markers,
#: 9-12 mm over a rise) and below a static trial of another person (20 % larger: 25 mm on
#: the pelvis). A 10 % mismatch (about 12 mm) is not caught.
STATIC_FIT_MAX_RMS_M = 0.015


def static_fit_warnings(static_fit: dict[str, dict]) -> list[str]:
    """One warning per segment whose static-trial cluster fit leaves a large residual: the
    joint centres carried from the static trial do not fit this trial's markers (a static
    trial of another person, or markers moved between the trials)."""
    out = []
    for segment, fit in static_fit.items():
        rms = fit.get("residual_rms_mean_m")
        if rms is not None and rms > STATIC_FIT_MAX_RMS_M:
            out.append(
                f"static trial: the {segment} cluster fits this trial's markers with a "
                f"residual of {1000 * rms:.1f} mm RMS (mean over frames; more than "
                f"{1000 * STATIC_FIT_MAX_RMS_M:.0f} mm): is the static trial of this subject, "
                "with the same markers?"
            )
    return out


def cop_off_foot_warnings(
    plates: Sequence[int],
    per_plate: Sequence[PlateSagittal],
    *,
    heel_x: np.ndarray,
    toe_x: np.ndarray,
    weight_n: float | None,
) -> list[str]:
    """One warning per feet plate whose loaded COP lies off the feet, in K0.

    Parameters
    ----------
    plates : the feet plates' numbers; per_plate : each one's projection alone
    heel_x, toe_x : back and front of the feet's joint centres per frame (the rearmost
        ankle and the foremost toe joint of the two sides), (n,) [m]
    weight_n : body weight [N], or None

    The support is ``[heel_x - HEEL_BEHIND_ANKLE_M, toe_x + TOES_AHEAD_M]`` (both feet: a
    plate under one foot of a staggered stance lies inside it too); a loaded frame is off
    the foot when its COP lies more than ``COP_OFF_FOOT_TOLERANCE_M`` outside it.
    """
    out = []
    back = np.asarray(heel_x, dtype=float) - HEEL_BEHIND_ANKLE_M
    front = np.asarray(toe_x, dtype=float) + TOES_AHEAD_M
    for p, ps in zip(plates, per_plate, strict=True):
        fy, cop = np.asarray(ps.fy, dtype=float), np.asarray(ps.cop_x, dtype=float)
        with np.errstate(invalid="ignore"):
            peak = float(np.nanmax(fy)) if np.isfinite(fy).any() else 0.0
            load = COP_CHECK_MIN_LOAD_BW * (weight_n if weight_n else peak)
            loaded = np.isfinite(cop) & np.isfinite(back) & np.isfinite(front) & (fy >= load)
        if load <= 0 or not loaded.any():
            continue
        dist = np.maximum(np.maximum(back - cop, cop - front), 0.0)[loaded]
        off = dist > COP_OFF_FOOT_TOLERANCE_M
        share = float(np.mean(off))
        if off.any() and share >= COP_OFF_FOOT_MIN_SHARE:
            out.append(
                f"feet plate {p}: COP off the foot by up to {float(np.max(dist)):.3f} m "
                f"(median {float(np.median(dist[off])):.3f} m) on {100 * share:.1f} % of the "
                f"{dist.size} loaded frame(s) (more than {COP_OFF_FOOT_TOLERANCE_M:g} m "
                "outside heel to toe): check the force file's COP units, origin and axes"
            )
    return out


def seat_cop(cop_x: np.ndarray, fx: np.ndarray, fy: np.ndarray, seat_above_plate_m: float):
    """Chair COP moved from the plate surface to the seat surface (thesis 3.2.3), [m].

    With F the force on the body (x forward, y up) acting at the seat COP
    x_s at height s above the plate, the plate sees -F; equal moments about
    the plate's lateral axis give x_s Fy - s Fx = x_p Fy, so
    x_s = x_p + s Fx / Fy (thesis: Delta r_x = s F_bx / F_by, seat minus plate).
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        return cop_x + seat_above_plate_m * fx / fy


# --------------------------------------------------------------------------- the core


def hidden_load(forces: pd.DataFrame, feet_ids: tuple[int, ...], t: np.ndarray, rate_m: float):
    """Frames where a foot plate that carries load elsewhere in the clip reads exactly zero
    (a processing threshold may hide up to that threshold's load there), (n,) bool."""
    hidden = np.zeros(len(t), dtype=bool)
    t_a = forces["time_s"].to_numpy(float)
    for p in feet_ids:
        f = forces[[f"fp{p}_F{a}_N" for a in "xyz"]].to_numpy(float)
        zero = np.all(f == 0.0, axis=1)
        if zero.any() and not zero.all():
            hidden |= resample_to_frames(t_a, zero.astype(float), t, rate_m) > 0
    return hidden
