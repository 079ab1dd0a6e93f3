"""The columns every stage table must hold: docs/contracts.md, machine-readable.

Each ``TableContract`` names the section of docs/contracts.md that describes a table
(``## <section> -> ...``), the results paths it applies to (a pattern on the path's last
folders, so any ``results_dir`` works) and the columns every such table has, written as the
docs write them: ``{i}`` stands for the links 1..4, ``{joint}`` for hip, knee, ankle, toe,
``{src}`` for measured, model. Columns the docs call optional (absent without a chair or a
foot plate, per marker, per plate) are not listed. ``sts check`` reads each existing
output's column names against it; tests/io/test_contracts.py ties both ends: every column
listed here is in its docs section, and the stages' real outputs have them all.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from itertools import product

from sts_pipeline.model.joints import JOINT_NAMES

LINKS = ("1", "2", "3", "4")
SOURCES = ("measured", "model")
_FIELDS = {"i": LINKS, "joint": tuple(JOINT_NAMES), "src": SOURCES}

_ANGLES = ("phi{i}_rad", "dphi{i}_rad_s", "ddphi{i}_rad_s2")
_TORQUES = ("Gamma{i}_Nm", "tau_{joint}_Nm_per_side")
_FEET = ("feet_Fx_N", "feet_Fy_N", "feet_Mz_Nm", "feet_COPx_m")


@dataclass(frozen=True)
class TableContract:
    """The columns of one kind of stage table (the module docstring)."""

    section: str  # docs/contracts.md heading: "## <section> -> ..."
    pattern: str  # regular expression the path's end matches ("/" separators)
    columns: tuple[str, ...]  # templates of the required columns

    def required(self) -> list[str]:
        """Every required column name, the templates expanded, in order."""
        return list(dict.fromkeys(name for t in self.columns for name in expand(t)))


def expand(template: str) -> list[str]:
    """The column names of ``template``: ``phi{i}_rad`` -> ``phi1_rad`` .. ``phi4_rad``."""
    fields = [f for f in _FIELDS if "{" + f + "}" in template]
    return [
        template.format(**dict(zip(fields, values, strict=True)))
        for values in product(*(_FIELDS[f] for f in fields))
    ]


CONTRACTS: tuple[TableContract, ...] = (
    TableContract("ingest", r"ingest/[^/]+/[^/]+/(markers|forces)\.parquet", ("time_s",)),
    TableContract(
        "sagittal",
        r"sagittal/[^/]+/[^/]+\.parquet",
        (
            "time_s",
            *(f"{p}_{a}_m" for p in ("toe", "ankle", "knee", "hip", "head") for a in "xy"),
            "shank_length_m",
            "thigh_length_m",
            "ankle_height_m",
            *_ANGLES,
        ),
    ),  # fmt: skip
    TableContract(
        "contact",
        r"contact/[^/]+/mean_forces\.parquet",
        (
            "time_from_seat_off_s",
            "Fbx_mean_N",
            "Fbx_std_N",
            "Fby_mean_N",
            "Fby_std_N",
            "lambda_mean",
            "eta_mean",
            "dlambda_mean_1_s",
            "deta_mean_1_s",
        ),
    ),  # fmt: skip
    TableContract(
        "invdyn",
        r"invdyn(_true_body)?/[^/]+/[^/]+\.parquet",
        (
            "time_s",
            "Fbx_measured_N",
            "Fby_measured_N",
            "Fbx_model_N",
            "Fby_model_N",
            "Gamma{i}_{src}_Nm",
            "tau_{joint}_{src}_Nm_per_side",
            "e1_{joint}_Nm_per_side",
            "tau_{joint}_bottomup_Nm_per_side",
            "bottomup_minus_topdown_{joint}_Nm_per_side",
            "reseated",
            "in_rise_window",
            "tau_{joint}_reported_Nm_per_side",
            "reported_route_code",
            "chair_couple_measured_Nm",
        ),
    ),  # fmt: skip
    TableContract(
        "simulate",
        r"simulate/[^/]+/[^/]+/[^/]+\.parquet",  # moco.parquet too (simulate's contract)
        (
            "time_s",
            *_ANGLES,
            "head_x_m",
            "head_y_m",
            "head_phi_rad",
            "head_x_m_des",
            "head_y_m_des",
            "head_phi_rad_des",
            *_TORQUES,
            "phi{i}_ref_rad",
            "chair_Fbx_N",
            "chair_Fby_N",
            *_FEET,
        ),
    ),  # fmt: skip
    TableContract(
        "whatif",
        r"whatif/[^/]+/[^/]+_knee\.parquet",
        (
            "knee_strength",
            "knee_limit_Nm_per_side",
            "success",
            "stands",
            "head_lag_max_m",
            "head_height_end_error_m",
            "peak_knee_torque_Nm_per_side",
            "n_bound_active",
            "n_level1",
            "failure_time_s",
            "message",
            "wall_time_s",
        ),
    ),  # fmt: skip
    TableContract(
        "baseline",
        r"baseline/[^/]+/[^/]+\.parquet",
        (
            "time_s",
            "hip_x_rel_ankle_m",
            "hip_y_rel_ankle_m",
            "hat_phi_rad",
            *_ANGLES,
            *_TORQUES,
            "chair_Fbx_N",
            "chair_Fby_N",
        ),
    ),  # fmt: skip
)


def table_contract(section: str) -> TableContract:
    """The contract of docs/contracts.md section ``section`` (KeyError if none)."""
    for contract in CONTRACTS:
        if contract.section == section:
            return contract
    raise KeyError(section)


def contract_for(path: str) -> TableContract | None:
    """The contract of the table at ``path`` (any prefix), or None for a file none covers."""
    tail = str(path).replace("\\", "/")
    for contract in CONTRACTS:
        if re.search(rf"(^|/){contract.pattern}$", tail):
            return contract
    return None


def missing_columns(path: str, columns: list[str]) -> tuple[TableContract | None, list[str]]:
    """The contract of ``path`` and its required columns that ``columns`` lacks."""
    contract = contract_for(path)
    if contract is None:
        return None, []
    present = set(columns)
    return contract, [c for c in contract.required() if c not in present]
