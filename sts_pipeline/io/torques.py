"""The e2/e3 reference torques that simulate and baseline compare their torques with.

Reads the per-side joint torques of an ``invdyn/{subject}/{trial}.parquet`` (docs/contracts.md,
"invdyn"): with the modelled chair force (``tau_{joint}_model_Nm_per_side``, the reference of
e2) and, where the trial had a chair plate, with the measured one (``..._measured_...``, e3).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_parquet
from sts_pipeline.model.joints import JOINT_NAMES


@dataclass(frozen=True)
class TorqueReference:
    """Inverse-dynamics joint torques that simulated torques are compared with (thesis 5.1).

    Attributes
    ----------
    model : (time_s, tau) with the modelled chair force, tau shape (n, 4) per side
        (hip, knee, ankle, toe) [s], [N m]: the reference of e2
    measured : the same with the measured chair force, the reference of e3; None without
        a chair plate
    e2_source : where ``model`` came from (for the run's JSON)
    e3_skip_reason : why e3 cannot be computed, None when it can
    """

    model: tuple[np.ndarray, np.ndarray]
    measured: tuple[np.ndarray, np.ndarray] | None
    e2_source: str
    e3_skip_reason: str | None


def read_torque_reference(path: str | Path) -> TorqueReference:
    """Read the e2/e3 reference torques from an ``invdyn/{subject}/{trial}.parquet``."""
    table = read_parquet(path, columns=["time_s"])
    time_s = table["time_s"].to_numpy(float)
    model_cols = [f"tau_{j}_model_Nm_per_side" for j in JOINT_NAMES]
    if not all(c in table.columns for c in model_cols):
        raise InputError(path, f"missing column(s) among {', '.join(model_cols)}")
    measured_cols = [f"tau_{j}_measured_Nm_per_side" for j in JOINT_NAMES]
    if all(c in table.columns for c in measured_cols):
        measured, reason = (time_s, table[measured_cols].to_numpy(float)), None
    else:
        measured, reason = None, "invdyn file has no measured-force torques (no chair plate)"
    return TorqueReference(
        model=(time_s, table[model_cols].to_numpy(float)),
        measured=measured,
        e2_source=f"invdyn file {path}",
        e3_skip_reason=reason,
    )
