"""Stage `moco`: OpenSim MocoTrack of a measured rise, written in simulate's file contract.

Reads the trial's sagittal table (and the events JSON beside it, for the seat-off time
recorded in the output), its ``sts invdyn`` table, the subject model JSON and a
simulate summary JSON (--window-from, e.g. the OSC run one_inertia_analytic.json) whose
``t_start_s``/``t_end_s`` give the window, so that Moco and OSC solve the same measured
rise on the same model. The problem (docs/opensim.md): the exported ``.osim`` with one
CoordinateActuator per coordinate, the measured chair force as a prescribed external
load (it is zero after seat-off), states tracking of the low-passed coordinates and
speeds plus control effort; settings --mesh-interval-s, --tolerance and the others
below, all recorded in the JSON.

Writes --out (results/simulate/S/T/moco.json) and the trajectory beside it (moco.parquet,
on Moco's mesh, trial clock): ``phi{i}_rad dphi{i}_rad_s ddphi{i}_rad_s2`` (ddphi by
differentiating the speeds), ``phi{i}_ref_rad``, ``head_{x,y}_m``, ``head_phi_rad`` and
their ``_des``, ``Gamma{i}_Nm``, ``tau_{joint}_Nm_per_side``, the chair force Moco applied
(``chair_Fbx_N chair_Fby_N``) and the floor reaction it implies (``feet_Fx_N feet_Fy_N
feet_Mz_Nm feet_COPx_m``). The JSON has the method block (family ``moco``), ``success``,
``status``, ``message``, ``nit``, ``metrics`` (simulate's keys, with the ground-reaction
verdict inputs), ``verdict``, ``verdict_reasons`` and ``verdict_limits`` (judged as
``sts simulate`` judges its runs: same reasons, same --verdict-* limits), ``wall_time_s``
and ``solver``. Without the ``opensim`` package it writes ``{"skipped": true, "reason":
...}`` and a trajectory with the columns and no rows (both files are the rule's outputs).
"""

from __future__ import annotations

import argparse
import logging
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.dynamics.ground import ground_reaction
from sts_pipeline.errors import InputError, check_options
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json, read_parquet
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.model_files import read_model
from sts_pipeline.methods import moco_method
from sts_pipeline.metrics import head_errors, link_errors, reference_torque_errors
from sts_pipeline.model import FourLinkModel
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.opensim.export import INVDYN_COLUMNS, load_trial
from sts_pipeline.opensim.loads import external_loads_document
from sts_pipeline.opensim.mapping import COORDINATES, opensim_available, phi_from_coordinates
from sts_pipeline.opensim.model_xml import coordinate_actuators, osim_document
from sts_pipeline.opensim.storage import window_as_written, write_table
from sts_pipeline.signal import add_lowpass_argument
from sts_pipeline.stages.options import add_verdict_arguments, verdict_limits
from sts_pipeline.verdict import VerdictLimits, ground_metrics, judge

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

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from sts_pipeline.opensim.moco import MocoSettings

    d = MocoSettings()
    parser.add_argument("--sagittal", required=True, type=Path, help="sagittal table of the trial")
    parser.add_argument("--invdyn", required=True, type=Path, help="sts invdyn table of the trial")
    parser.add_argument("--model", required=True, type=Path, help="subject model JSON")
    parser.add_argument(
        "--window-from",
        required=True,
        type=Path,
        help="a simulate summary JSON whose t_start_s / t_end_s are the window",
    )
    parser.add_argument("--out", required=True, type=Path, help="summary JSON (parquet beside)")
    parser.add_argument(
        "--mesh-interval-s",
        type=float,
        default=d.mesh_interval_s,
        help="Moco mesh interval [s] (default %(default)s)",
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=d.tolerance,
        help="Ipopt optimality and constraint tolerance (default %(default)s)",
    )
    parser.add_argument(
        "--tracking-weight",
        type=float,
        default=d.tracking_weight,
        help="global states-tracking weight (default %(default)s)",
    )
    parser.add_argument(
        "--effort-weight",
        type=float,
        default=d.effort_weight,
        help="control-effort weight (default %(default)s)",
    )
    parser.add_argument(
        "--threads", type=int, default=d.threads, help="CasADi threads (default %(default)s)"
    )
    add_lowpass_argument(parser, what="the tracked coordinates (the value sts invdyn used)")
    add_verdict_arguments(parser)


def run(args: argparse.Namespace) -> None:
    check_options(
        args,
        positive=("mesh_interval_s", "tolerance", "threads"),
        non_negative=("lowpass_hz", "tracking_weight", "effort_weight"),
    )
    limits = verdict_limits(args)
    window = read_json(args.window_from)
    try:
        t0, t1 = float(window["t_start_s"]), float(window["t_end_s"])
    except (KeyError, TypeError, ValueError):
        raise InputError(args.window_from, "no numeric t_start_s / t_end_s") from None
    ev_path = events_path(args.sagittal)
    seat_off = read_json(ev_path).get("seat_off_s")
    inputs = [args.sagittal, ev_path, args.invdyn, args.model, args.window_from]
    model = read_model(args.model)
    ex = load_trial(model, args.sagittal, args.invdyn, lowpass_hz=args.lowpass_hz)
    inv = read_parquet(args.invdyn, columns=INVDYN_COLUMNS)  # the reference torques
    if not (ex.time_s[0] <= t0 < t1 <= ex.time_s[-1]):
        raise InputError(args.window_from, f"window {t0}-{t1} s is not inside the trial")
    t0, t1 = window_as_written(t0, t1, ex.time_s)  # the reference .sto's clock
    method = moco_method().to_json_dict()
    if not opensim_available():
        reason = "Moco row not run: opensim not installed (pip install 'sts-pipeline[opensim]')"
        log.info("moco skipped: %s", reason)
        doc = {"skipped": True, "reason": reason, "method": method}
        with AtomicGroup() as group:
            empty = pd.DataFrame({c: np.zeros(0) for c in TABLE_COLUMNS})
            empty.to_parquet(group.path(args.out.with_suffix(".parquet")), index=False)
            group.path(args.out).write_text(dumps_json({**doc, "provenance": provenance(inputs)}))
        return
    from sts_pipeline.opensim.moco import MocoSettings, moco_track, reference_columns

    settings = MocoSettings(
        mesh_interval_s=args.mesh_interval_s,
        tolerance=args.tolerance,
        tracking_weight=args.tracking_weight,
        effort_weight=args.effort_weight,
        threads=args.threads,
    )
    inside = (ex.time_s >= t0) & (ex.time_s <= t1)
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
        log.info(
            "MocoTrack %.3f-%.3f s, mesh %.3g s, tol %.0e ...",
            t0,
            t1,
            settings.mesh_interval_s,
            settings.tolerance,
        )
        res = moco_track(
            work / "model.osim",
            work / "chair.xml",
            work / "reference.sto",
            t_start_s=t0,
            t_end_s=t1,
            bounds_rad=bounds,
            settings=settings,
            workdir=work,
        )
    table, metrics = _result(model, ex, inv, res, limits)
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
        "t_start_s": t0,
        "t_end_s": t1,
        "seat_off_s": seat_off,
        "window_s": window.get("window_s"),
        "solver": {
            "name": "MocoCasADiSolver (Ipopt, MUMPS)",
            "n_mesh_intervals": res.n_mesh_intervals,
            **settings.to_json_dict(),
        },
        "problem": "MocoTrack: states tracking of the low-passed coordinates and speeds + "
        "control effort; CoordinateActuators; measured chair force as external load; "
        "same model and window as the OSC run",
    }
    with AtomicGroup() as group:
        table.to_parquet(group.path(args.out.with_suffix(".parquet")), index=False)
        group.path(args.out).write_text(dumps_json({**summary, "provenance": provenance(inputs)}))
    log.info(
        "moco: %s in %.1f s (%d iterations), angle err max %s rad: %s%s",
        res.status,
        res.wall_time_s,
        res.nit,
        metrics["angle_err_max_rad"],
        verdict.verdict,
        "".join(f"; {r}" for r in verdict.reasons),
    )


def _result(
    model: FourLinkModel, ex, inv: pd.DataFrame, res, limits: VerdictLimits
) -> tuple[pd.DataFrame, dict]:
    """The simulate-contract table and metrics of a Moco solution, with the verdict's
    ground-reaction inputs: the floor reaction of the solution and of the tracked motion
    under the chair force Moco applied (``verdict.ground_metrics``, as ``sts simulate``)."""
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
