"""Display units of the report: torques per kg beside N m per side, clinical joint angles.

* **Torque per kg**: the per-side joint torque divided by the *whole-body* mass of the
  model, [N m/kg] (the normalisation of the sit-to-stand literature, e.g. Yoshioka et al.
  2007, Biomed Eng Online 6:26; docs/report.md). "Per side" is the model's own: every
  joint torque of the sagittal chain / 2 (docs/model.md, ``joint_torques_per_side``), so
  a per-side torque per kg is one leg's moment per kg of the whole body.
* **Clinical joint angles** from the absolute link angles phi_i (``metrics.joint_angles``):
  hip flexion = phi3 - phi4, knee flexion = phi3 - phi2, ankle dorsiflexion =
  (phi1 - phi1_flat) - (phi2 - pi), and the trunk's forward lean pi - phi4 (the HAT from
  the upward vertical, positive with the head ahead of the hip). Flexion (dorsiflexion,
  forward lean) positive; 0 in upright standing with the shank perpendicular to the foot's
  flat orientation ``phi1_flat``. The figures take ``phi1_flat`` as the measured foot
  angle (the median phi1 of the trial: the foot stays flat in a rise), so the ankle's 0
  is the shank perpendicular to the floor.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.metrics import joint_angles
from sts_pipeline.report.motion import column

#: The note under every figure and table that shows N m/kg.
PER_KG_NOTE = (
    "N·m/kg = the torque per side / the whole-body mass of the model (Yoshioka et al. 2007)"
)
#: Clinical angle rows of the angle figures, top to bottom: (key, axis label).
CLINICAL_ROWS: tuple[tuple[str, str], ...] = (
    ("trunk", "trunk forward lean\nπ − φ4 [deg]"),
    ("hip", "hip flexion\nφ3 − φ4 [deg]"),
    ("knee", "knee flexion\nφ3 − φ2 [deg]"),
    ("ankle", "ankle dorsiflexion [deg]"),
)
CLINICAL_NOTE = (
    "Clinical angles (docs/report.md): hip flexion φ3 − φ4, knee flexion φ3 − φ2, ankle "
    "dorsiflexion (φ1 − φ1,flat) − (φ2 − π) with φ1,flat the measured foot angle (0: shank "
    "perpendicular to the floor), trunk forward lean π − φ4; flexion positive."
)


def model_mass_kg(
    model: Mapping[str, Any] | None, settings: Mapping[str, Any] | None = None
) -> float:
    """The model's whole-body mass [kg] (model JSON ``mass_kg``, else the configured
    ``body_mass_kg``); NaN when neither is a positive number."""
    for v in ((model or {}).get("mass_kg"), (settings or {}).get("body_mass_kg")):
        if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and v > 0:
            return float(v)
    return math.nan


def per_kg(value_Nm_per_side: Any, mass_kg: float) -> float:
    """A per-side torque [N m] per kg of whole-body mass [N m/kg]; NaN without both."""
    try:
        v = float(value_Nm_per_side)
    except (TypeError, ValueError):
        return math.nan
    return v / mass_kg if math.isfinite(mass_kg) and mass_kg > 0 else math.nan


def add_per_kg_axis(ax, mass_kg: float | None, *, label: str = "[N·m/kg]") -> None:
    """A secondary y-axis on the right of ``ax`` in N m/kg (the left axis in N m per side
    divided by ``mass_kg``); nothing without a positive finite mass."""
    if mass_kg is None or not math.isfinite(mass_kg) or mass_kg <= 0:
        return
    m = float(mass_kg)
    sec = ax.secondary_yaxis("right", functions=(lambda y: y / m, lambda y: y * m))
    sec.set_ylabel(label, fontsize=8.5, color="0.35")
    sec.tick_params(labelsize=8, colors="0.35")


def foot_flat_angle(table: pd.DataFrame | None) -> float:
    """The measured foot angle phi1_flat [rad]: the median phi1 of ``table`` (3 pi / 2,
    the foot link horizontal, without one)."""
    phi1 = column(table, "phi1_rad")
    if phi1 is None or not np.isfinite(phi1).any():
        return 1.5 * math.pi
    return float(np.nanmedian(phi1))


def clinical_angles(table: pd.DataFrame, phi1_flat_rad: float) -> dict[str, np.ndarray] | None:
    """The ``CLINICAL_ROWS`` angles of a table's link angles [rad], each (n,); a table
    without phi1 (the triple pendulum's fixed foot) uses ``phi1_flat_rad`` for it; None
    without phi2..phi4."""
    cols = [column(table, f"phi{i}_rad") for i in range(1, 5)]
    if any(c is None for c in cols[1:]):
        return None
    if cols[0] is None:
        cols[0] = np.full(len(table), phi1_flat_rad)
    q = np.stack(cols, axis=1)
    ankle, knee, hip = np.moveaxis(joint_angles(q, phi1_flat_rad=phi1_flat_rad), -1, 0)
    return {"trunk": math.pi - q[:, 3], "hip": hip, "knee": knee, "ankle": ankle}


def clinical_reference(run: pd.DataFrame, phi1_flat_rad: float) -> dict[str, np.ndarray] | None:
    """The clinical angles of a run's own reference (``phi{i}_ref_rad``), or None."""
    if not all(f"phi{i}_ref_rad" in run.columns for i in range(1, 5)):
        return None
    own = pd.DataFrame({f"phi{i}_rad": run[f"phi{i}_ref_rad"] for i in range(1, 5)})
    return clinical_angles(own, phi1_flat_rad)
