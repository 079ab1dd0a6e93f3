"""One trial's MocoTrack run as data in, data out (the ``moco`` stage's core).

``track_trial`` stages the model with actuators, the states reference and the chair
load in a temporary folder, solves (``opensim.moco.moco_track``, needs the ``opensim``
package) and returns the ``MocoResult``; ``tracking_outcome`` turns the solution into
simulate's file contract (``TABLE_COLUMNS``), its metrics, the verdict and the summary
JSON (without provenance); ``skipped_outcome`` is the same pair when opensim is absent.
docs/opensim.md, "MocoTrack".
"""

from __future__ import annotations

import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.dynamics.ground import ground_reaction
from sts_pipeline.metrics import head_errors, link_errors, reference_torque_errors
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.opensim.export import OpenSimTrial
from sts_pipeline.opensim.loads import external_loads_document
from sts_pipeline.opensim.mapping import COORDINATES, phi_from_coordinates
from sts_pipeline.opensim.model_xml import coordinate_actuators, osim_document
from sts_pipeline.opensim.storage import write_table
from sts_pipeline.verdict import Judgement, VerdictLimits, ground_metrics, judge

#: The trajectory's columns (simulate's contract plus the chair and floor forces).
TABLE_COLUMNS = (
    "time_s",
    *(f"{k}{i}_{u}" for i in range(1, 5) for k, u in (("phi", "rad"), ("dphi", "rad_s"),
                                                       ("ddphi", "rad_s2"))),
    *(f"phi{i}_ref_rad" for i in range(1, 5)),
    *(f"{n}{d}" for n in ("head_x_m", "head_y_m", "head_phi_rad") for d in ("", "_des")),
    *(f"Gamma{i}_Nm" for i in range(1, 5)),
    *(f"tau_{j}_Nm_per_side" for j in JOINT_NAMES),
    "chair_Fbx_N",
    "chair_Fby_N",
    *("feet_Fx_N", "feet_Fy_N", "feet_Mz_Nm", "feet_COPx_m"),  # GroundReaction.columns
)  # fmt: skip
PROBLEM = (
    "MocoTrack: states tracking of the low-passed coordinates and speeds + control effort; "
    "CoordinateActuators; measured chair force as external load; same model and window as "
    "the OSC run"
)
SKIPPED_REASON = "Moco row not run: opensim not installed (pip install 'sts-pipeline[opensim]')"


@dataclass(frozen=True)
class TrackingOutcome:
    """The moco parquet (``table``, ``TABLE_COLUMNS``) and JSON (``summary``, without
    provenance); ``verdict`` None for a skipped run."""

    table: pd.DataFrame
    summary: dict[str, Any]
    verdict: Judgement | None = None


def skipped_outcome(method: Mapping[str, Any]) -> TrackingOutcome:
    """What the stage writes without opensim: a table with no rows and the reason."""
    table = pd.DataFrame({c: np.zeros(0) for c in TABLE_COLUMNS})
    return TrackingOutcome(table, {"skipped": True, "reason": SKIPPED_REASON, "method": method})


def track_trial(
    model: FourLinkModel, ex: OpenSimTrial, *, t_start_s: float, t_end_s: float, settings
):
    """Solve MocoTrack of the trial ``ex`` on ``model`` over the window [s] with
    ``settings`` (``opensim.moco.MocoSettings``): the state bounds are the reference's range
    in the window +- ``settings.bound_margin_rad``; the files Moco reads are written to a
    temporary folder. Returns the ``opensim.moco.MocoResult``."""
    from sts_pipeline.opensim.moco import moco_track, reference_columns  # opensim: only here

    inside = (ex.time_s >= t_start_s) & (ex.time_s <= t_end_s)
    margin = settings.bound_margin_rad
    bounds = np.stack(
        [ex.coordinates_rad[inside].min(0) - margin, ex.coordinates_rad[inside].max(0) + margin],
        axis=1,
    )
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        doc = osim_document(model, name="moco")
        coordinate_actuators(
            doc, optimal_force_Nm=settings.optimal_force_Nm, max_control=settings.max_control
        ).write(work / "model.osim")
        write_table(
            work / "reference.sto",
            ex.time_s,
            reference_columns(ex.coordinates_rad, ex.speeds_rad_s),
            name="reference",
            in_degrees=False,
        )
        write_table(work / "chair.mot", ex.time_s, ex.loads, name="chair", in_degrees=False)
        external_loads_document("chair.mot", feet=False, chair_torque=True).write(
            work / "chair.xml"
        )
        return moco_track(
            work / "model.osim",
            work / "chair.xml",
            work / "reference.sto",
            t_start_s=t_start_s,
            t_end_s=t_end_s,
            bounds_rad=bounds,
            settings=settings,
            workdir=work,
        )


def result_table(
    model: FourLinkModel, ex: OpenSimTrial, inv: pd.DataFrame, res, limits: VerdictLimits
) -> tuple[pd.DataFrame, dict]:
    """The simulate-contract table and metrics of a Moco solution, with the verdict's
    ground-reaction inputs: the floor reaction of the solution and of the tracked motion
    under the chair force Moco applied (``verdict.ground_metrics``, as ``sts simulate``).
    ``inv`` is the trial's invdyn table (``opensim.export.INVDYN_COLUMNS``)."""
    t = res.time_s
    phi = phi_from_coordinates(res.coordinates_rad)
    dphi = phi_from_coordinates(res.speeds_rad_s)
    ddphi = np.gradient(dphi, t, axis=0)

    def on_t(x: np.ndarray) -> np.ndarray:
        return np.column_stack([np.interp(t, ex.time_s, x[:, j]) for j in range(x.shape[1])])

    phi_ref = phi_from_coordinates(on_t(ex.coordinates_rad))
    dphi_ref = phi_from_coordinates(on_t(ex.speeds_rad_s))
    ddphi_ref = phi_from_coordinates(on_t(ex.accelerations_rad_s2))
    # actuator torques are OpenSim's generalised forces (toe, ankle, knee, hip), both sides
    F = res.torques_Nm
    gamma = F - np.concatenate([F[:, 1:], np.zeros((len(t), 1))], axis=1)
    tau = 0.5 * F[:, [COORDINATES.index(j) for j in JOINT_NAMES]]
    head, head_des = model.head_pose(phi), model.head_pose(phi_ref)
    cols = {"time_s": t}
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = phi[:, i]
        cols[f"dphi{i + 1}_rad_s"] = dphi[:, i]
        cols[f"ddphi{i + 1}_rad_s2"] = ddphi[:, i]
        cols[f"phi{i + 1}_ref_rad"] = phi_ref[:, i]
    for k, name in enumerate(("head_x_m", "head_y_m", "head_phi_rad")):
        cols[name], cols[f"{name}_des"] = head[:, k], head_des[:, k]
    for i in range(4):
        cols[f"Gamma{i + 1}_Nm"] = gamma[:, i]
    for j, joint in enumerate(JOINT_NAMES):
        cols[f"tau_{joint}_Nm_per_side"] = tau[:, j]
    t_inv = inv["time_s"].to_numpy(float)
    # the chair force in the ExternalLoads (export_trial: unknown frames carry zero)
    chair = inv[[f"Fbx_{ex.chair_source}_N", f"Fby_{ex.chair_source}_N"]].to_numpy(float)
    chair = np.nan_to_num(chair, nan=0.0)
    chair_t = np.column_stack([np.interp(t, t_inv, chair[:, k]) for k in range(2)])
    cols["chair_Fbx_N"], cols["chair_Fby_N"] = chair_t[:, 0], chair_t[:, 1]
    ground = ground_reaction(model, phi, dphi, ddphi, chair_t)
    cols.update(ground.columns())
    m = link_errors(phi, phi_ref, dphi, dphi_ref, ddphi, ddphi_ref)
    m.update(head_errors(head, head_des))
    m.update(
        ground_metrics(
            ground, model=model, phi1_rad=float(phi_ref[0, 0]), limits=limits,
            reference=ground_reaction(model, phi_ref, dphi_ref, ddphi_ref, chair_t),
        )
    )  # fmt: skip

    def ref(src: str):
        return t_inv, inv[[f"tau_{j}_{src}_Nm_per_side" for j in JOINT_NAMES]].to_numpy(float)

    measured = ref("measured")
    m.update(
        reference_torque_errors(
            t,
            tau,
            tau_model_ref=ref("model"),
            tau_measured_ref=measured if np.isfinite(measured[1]).any() else None,
            e2_source="invdyn (modelled chair force)",
            e3_skip_reason="no chair plate",
        )
    )
    return pd.DataFrame(cols)[list(TABLE_COLUMNS)], m


def tracking_outcome(
    model: FourLinkModel,
    ex: OpenSimTrial,
    inv: pd.DataFrame,
    res,
    *,
    limits: VerdictLimits,
    settings,
    method: Mapping[str, Any],
    window: tuple[float, float],
    seat_off_s: float | None,
    window_s: Any,
) -> TrackingOutcome:
    """The table, metrics, verdict and summary of a Moco solution ``res`` over ``window``
    (t_start_s, t_end_s [s]); ``window_s`` is the simulate summary's entry, recorded."""
    table, metrics = result_table(model, ex, inv, res, limits)
    verdict = judge(
        metrics, limits=limits, body_mass_kg=model.total_mass_kg,
        failure=None if res.success else res.message,
    )  # fmt: skip
    summary = {
        "method": method,
        "success": res.success,
        "status": 0 if res.success else 1,
        "message": res.message,
        "nit": res.nit,
        "metrics": metrics,
        **verdict.to_json_dict(),
        "verdict_limits": limits.to_json_dict(),
        "wall_time_s": res.wall_time_s,
        "solver_time_s": res.solver_time_s,
        "t_start_s": window[0],
        "t_end_s": window[1],
        "seat_off_s": seat_off_s,
        "window_s": window_s,
        "solver": {
            "name": "MocoCasADiSolver (Ipopt, MUMPS)",
            "n_mesh_intervals": res.n_mesh_intervals,
            **settings.to_json_dict(),
        },
        "problem": PROBLEM,
    }
    return TrackingOutcome(table, summary, verdict)
