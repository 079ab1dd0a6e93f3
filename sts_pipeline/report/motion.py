"""Motion helpers of the report: columns of a run's table, its own reference, joint positions.

Used by the summary's recomputed metrics and by the sections that draw a run; the
model core (``sts_pipeline.model.FourLinkModel``) gives the joint positions.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.metrics import max_abs, series_error


def column(table: pd.DataFrame | None, name: str) -> np.ndarray | None:
    """A column as floats, or None when the table or the column is absent."""
    if table is None or name not in table.columns:
        return None
    return table[name].to_numpy(dtype=float)


def run_reference(sim: pd.DataFrame) -> pd.DataFrame | None:
    """The run's own reference (``phi{i}_ref_rad``) with rates and accelerations by differences.

    Returns a table in the sagittal contract's column names on the run's clock, or None.
    """
    if not all(f"phi{i}_ref_rad" in sim.columns for i in range(1, 5)):
        return None
    t = sim["time_s"].to_numpy(dtype=float)
    cols: dict[str, np.ndarray] = {"time_s": t}
    for i in range(1, 5):
        q = sim[f"phi{i}_ref_rad"].to_numpy(dtype=float)
        dq = np.gradient(q, t)
        cols[f"phi{i}_rad"], cols[f"dphi{i}_rad_s"] = q, dq
        cols[f"ddphi{i}_rad_s2"] = np.gradient(dq, t)
    return pd.DataFrame(cols)


def model_positions(model_json: Mapping[str, Any] | None, q: np.ndarray) -> np.ndarray:
    """Joint positions (n, 5, 2) [m] of link angles ``q`` (n, 4) [rad] through the model core."""
    from sts_pipeline.io.model_files import model_from_json  # numba: not at import

    model = model_from_json(dict(model_json))
    return np.asarray(model.joint_positions(q))


def has_angles(table: pd.DataFrame, *, phi1_fallback: float | None = None) -> bool:
    """Whether ``angles`` can read the table (phi2..phi4, and phi1 or its fallback)."""
    needed = [f"phi{i}_rad" for i in range(2 if phi1_fallback is not None else 1, 5)]
    return all(c in table.columns for c in needed)


def angles(table: pd.DataFrame, phi1_fallback: float | None = None) -> np.ndarray:
    """Link angles (n, 4) [rad]; a table without phi1 (the triple pendulum's fixed foot)
    takes ``phi1_fallback``. KeyError naming the first absent column otherwise."""
    cols = []
    for i in range(1, 5):
        c = column(table, f"phi{i}_rad")
        if c is None and i == 1 and phi1_fallback is not None:
            c = np.full(len(table), phi1_fallback)
        if c is None:
            raise KeyError(f"phi{i}_rad")
        cols.append(c)
    return np.stack(cols, axis=1)


def initial_foot_angle(sag: pd.DataFrame) -> float | None:
    """Measured initial foot angle (the triple pendulum's fixed phi1) [rad]."""
    return float(sag["phi1_rad"].iloc[0]) if "phi1_rad" in sag.columns else None


def reference_points(sag: pd.DataFrame, times: np.ndarray) -> np.ndarray | None:
    """Measured toe, ankle, knee, hip and head positions (n, 5, 2) [m] at ``times``."""
    names = ("toe", "ankle", "knee", "hip", "head")
    if not all(f"{n}_x_m" in sag.columns for n in names):
        return None
    t = sag["time_s"].to_numpy(dtype=float)
    return np.stack(
        [np.stack([np.interp(times, t, sag[f"{n}_{c}_m"]) for c in "xy"], axis=-1) for n in names],
        axis=1,
    )


def run_points(
    model: Mapping[str, Any],
    table: pd.DataFrame,
    times: np.ndarray,
    phi1_fallback: float | None = None,
) -> np.ndarray:
    """Joint positions of a run at ``times`` (phi1 from the reference when it has none)."""
    tt = table["time_s"].to_numpy(dtype=float)
    q = angles(table, phi1_fallback)
    qi = np.stack([np.interp(times, tt, q[:, i]) for i in range(4)], axis=1)
    return model_positions(model, qi)


def max_angle_diff(a: pd.DataFrame, b: pd.DataFrame) -> float:
    """Largest |phi_i(b) - phi_i(a)| over the links both tables hold, on b's clock [rad]."""
    ta, tb = a["time_s"].to_numpy(dtype=float), b["time_s"].to_numpy(dtype=float)
    worst = 0.0
    for i in range(1, 5):
        ya, yb = column(a, f"phi{i}_rad"), column(b, f"phi{i}_rad")
        if ya is None or yb is None:
            continue
        d = max_abs(series_error(tb, yb, ta, ya))
        if np.isfinite(d):
            worst = max(worst, d)
    return worst


_BASELINE_CURVES = {"hat": "hat_phi{}_rad", "hip_x": "hip_x_rel_ankle{}_m",
                    "hip_y": "hip_y_rel_ankle{}_m"}  # fmt: skip


def control_curves(model: Mapping[str, Any], table: pd.DataFrame, *, variant: str = ""):
    """HAT angle and hip X, Y relative to the ankle [rad, m] of a table.

    ``variant`` "" (the curves themselves), "initial" or "measured" selects the
    baseline's own columns (``hip_x_rel_ankle_initial_m`` ...); without them the
    curves are computed from the table's link angles through the model (only
    for ``variant`` "").
    """
    t = table["time_s"].to_numpy(dtype=float)
    suffix = f"_{variant}" if variant else ""
    own = {k: column(table, c.format(suffix)) for k, c in _BASELINE_CURVES.items()}
    if all(v is not None for v in own.values()):
        return {k: (t, v) for k, v in own.items()}
    cols = [f"phi{i}_rad" for i in (2, 3, 4)]
    if variant or not all(c in table.columns for c in cols):
        return {}
    p1 = column(table, "phi1_rad")
    q = np.stack(
        [
            p1 if p1 is not None else np.zeros_like(t),
            *(table[c].to_numpy(dtype=float) for c in cols),
        ],
        axis=1,
    )
    pts = model_positions(model, q)
    rel = pts[:, 3] - pts[:, 1]
    return {"hat": (t, q[:, 3]), "hip_x": (t, rel[:, 0]), "hip_y": (t, rel[:, 1])}
