"""One baseline run: optimise, sample on the reference grid, tabulate and summarise.

``run_baseline`` is the method of thesis 6.2 on one trial (problem, cost, optimiser);
``metrics`` compares its motion and torques with the reference through
:mod:`sts_pipeline.metrics` (the same keys as ``sts simulate``); ``result_table`` and
``summary`` are the parquet and JSON contents (docs/contracts.md, "baseline");
``trial_reference`` takes the measured trial as ``io.trial.read_trial`` reads it.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.baseline.cost import BaselineCost, trapezoid_weights
from sts_pipeline.baseline.problem import (
    CONTROL_NAMES,
    ControlProblem,
    TrialReference,
    build_problem,
    motion_grid,
)
from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.baseline.solver import OptimisationResult, optimise_controls
from sts_pipeline.dynamics.ground import GroundReaction, ground_reaction
from sts_pipeline.dynamics.invdyn import modelled_force_torques
from sts_pipeline.errors import InputError
from sts_pipeline.io.torques import TorqueReference, reference_routes
from sts_pipeline.io.trial import Trial, cut, need_rise, smoothed, trial_window
from sts_pipeline.methods import baseline_method
from sts_pipeline.metrics import head_errors, link_errors, reference_torque_errors
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.model.leg import leg_inverse_kinematics_numerical
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ
from sts_pipeline.verdict import Judgement, VerdictLimits, ground_metrics, judge

log = logging.getLogger(__name__)


@dataclass(frozen=True, kw_only=True)
class BaselineResult:
    """Trajectories on the reference time grid and the optimisation summary."""

    time_s: np.ndarray
    controls: dict[str, np.ndarray]
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    Gamma: np.ndarray
    tau_per_side: np.ndarray
    F_bx: np.ndarray
    F_by: np.ndarray
    optimisation: OptimisationResult
    initial_controls: dict[str, np.ndarray]
    phi1_rad: float
    cost_torque: float
    cost_error: float
    ik_crosscheck_max_rad: float
    settings: BaselineSettings
    extra: dict[str, Any] = field(default_factory=dict)


def _evaluate_curves(problem: ControlProblem, t: np.ndarray) -> list[tuple[np.ndarray, ...]]:
    return [problem.curve(k).evaluate(t) for k in range(3)]


def run_baseline(
    *,
    model: Any,
    reference: TrialReference,
    contact: Any | None,
    settings: BaselineSettings,
) -> BaselineResult:
    """Run the iterative Bezier dynamic optimisation on one trial (thesis 6.2).

    Parameters
    ----------
    model : FourLinkModel (four links; the foot is held by fixing phi1)
    reference : measured trial
    contact : contact law with ``.forces(model, q, dq)`` (e.g. GaussianContact), or None
    settings : options

    Returns
    -------
    BaselineResult on the reference time grid
    """
    problem, phi1, measured = build_problem(model=model, reference=reference, settings=settings)
    use_contact = contact if settings.use_chair else None
    l_max = float(model.l[1] + model.l[2])
    cost = BaselineCost(
        model=model,
        contact=use_contact,
        phi1=phi1,
        weights=trapezoid_weights(problem.grid_s),
        w_h=settings.w_h,
        w_l=settings.w_l,
    )
    # sitting and standing parts are static: their cost is a constant
    const = 0.0
    for k_t, (a, bnd) in enumerate(
        ((problem.t_start_s, problem.t_rise_start_s), (problem.t_standing_s, problem.t_end_s))
    ):
        vals = problem.initial_values if k_t == 0 else problem.final_values
        if bnd > a:
            ctrl = [(np.array([v]), np.zeros(1), np.zeros(1)) for v in vals]
            f, _ = cost.integrand(ctrl)
            const += float(f[0]) * (bnd - a)
    log.info(
        "baseline: motion %.3f-%.3f s, grid %d points, phi1 fixed at %.4f rad, chair force %s",
        problem.t_rise_start_s,
        problem.t_standing_s,
        problem.grid_s.size,
        phi1,
        "on" if use_contact is not None else "off",
    )
    opt = optimise_controls(problem, cost, settings=settings, constant_cost=const, l_max=l_max)
    final = opt.problem

    t = reference.time_s
    ctrl = _evaluate_curves(final, t)
    init_ctrl = _evaluate_curves(opt.initial_problem, t)
    f, parts = cost.integrand([tuple(c[None] for c in cc) for cc in ctrl])
    q, dq, ddq = parts["q"][0], parts["dq"][0], parts["ddq"][0]
    Gamma = parts["Gamma"][0]
    tau_ps = 0.5 * parts["tau"][0]
    # cost split on the optimisation grid
    fg, pg = cost.integrand(final.evaluate_motion_batch(final.theta()))
    c_err = float((settings.w_h * pg["excess"][0] ** 2) @ cost.weights)
    # numerical IK cross-check at a few samples (thesis used fsolve)
    idx = np.unique(np.linspace(0, t.size - 1, min(25, t.size)).astype(int))
    num = leg_inverse_kinematics_numerical(
        model,
        phi1,
        ctrl[0][0][idx],
        ctrl[1][0][idx],
        q[idx, 1:3] + 0.05,
    )
    ik_err = float(np.max(np.abs(num - q[idx, 1:3])))
    controls = {}
    for k, name in enumerate(CONTROL_NAMES):
        controls[name], controls["d" + name], controls["dd" + name] = ctrl[k]
        controls[name + "_measured"] = measured[name]
    initial = {name: init_ctrl[k][0] for k, name in enumerate(CONTROL_NAMES)}
    # the optimised cost re-evaluated on a 10x finer grid: a check that no torque peak
    # hides between the samples of the cost grid
    fine = replace(
        final, grid_s=motion_grid(final.t_rise_start_s, final.t_standing_s, 10 * settings.grid_hz)
    )
    fine_cost = replace(cost, weights=trapezoid_weights(fine.grid_s))
    cost_fine = const + float(fine_cost(fine.evaluate_motion_batch(final.theta()[None]))[0])
    units = {"hip_x": "hip_x_m", "hip_y": "hip_y_m", "hat_phi": "hat_phi_rad"}
    extra = {
        "final_cost_fine_grid": cost_fine,
        "control_err_max": {
            units[c]: float(np.max(np.abs(controls[c] - measured[c]))) for c in CONTROL_NAMES
        },
        "control_err_rms": {
            units[c]: float(np.sqrt(np.mean((controls[c] - measured[c]) ** 2)))
            for c in CONTROL_NAMES
        },
    }
    return BaselineResult(
        time_s=t,
        controls=controls,
        q=q,
        dq=dq,
        ddq=ddq,
        Gamma=Gamma,
        tau_per_side=tau_ps,
        F_bx=np.broadcast_to(parts["Fbx"][0], t.shape).copy(),
        F_by=np.broadcast_to(parts["Fby"][0], t.shape).copy(),
        optimisation=opt,
        initial_controls=initial,
        phi1_rad=phi1,
        cost_torque=opt.cost - c_err,
        cost_error=c_err,
        ik_crosscheck_max_rad=ik_err,
        settings=settings,
        extra=extra,
    )


def metrics(
    result: BaselineResult,
    reference: TrialReference,
    *,
    tau_model_ref: tuple[np.ndarray, np.ndarray] | None,
    tau_measured_ref: tuple[np.ndarray, np.ndarray] | None,
    e2_source: str = "",
    e3_skip_reason: str | None = None,
) -> dict[str, Any]:
    """Errors against the reference with the same keys as ``sts simulate``.

    Angle, rate and acceleration errors per link (``metrics.link_errors``; rates and
    accelerations when the reference has them), torque errors e2 (against inverse
    dynamics with the modelled chair force) and e3 (with the measured chair force) per
    joint and side, peak and standing torques per side (``metrics.reference_torque_errors``).

    Parameters
    ----------
    result : the baseline trajectories
    reference : the measured trial
    tau_model_ref, tau_measured_ref : (time_s, per-side torques (k, 4) hip, knee,
        ankle, toe) or None
    e2_source, e3_skip_reason : provenance notes stored in the metrics
    """
    m = link_errors(result.q, reference.phi, result.dq, reference.dphi, result.ddq, reference.ddphi)
    m.update(
        reference_torque_errors(
            result.time_s,
            result.tau_per_side,
            tau_model_ref=tau_model_ref,
            tau_measured_ref=tau_measured_ref,
            e2_source=e2_source,
            e3_skip_reason=e3_skip_reason or "no measured-force reference torques",
        )
    )
    return m


def reference_torques(
    model: Any, contact: Any | None, reference: TrialReference
) -> np.ndarray | None:
    """Per-side joint torques (k, 4) of the measured motion with the modelled chair force
    (``dynamics.invdyn.modelled_force_torques``); None when the reference has no rates /
    accelerations."""
    if reference.dphi is None or reference.ddphi is None:
        return None
    return modelled_force_torques(model, contact, reference.phi, reference.dphi, reference.ddphi)


def plausibility(
    result: BaselineResult,
    model: Any,
    metric: dict[str, Any],
    limits: VerdictLimits,
    *,
    reference: TrialReference,
    contact: Any | None,
) -> tuple[GroundReaction, Judgement]:
    """The floor reaction the optimised motion implies and the run's verdict.

    Adds the ground-reaction verdict inputs (``verdict.ground_metrics``: the foot's support,
    the COP's range and its fraction off the foot, for the run and for the measured motion
    with the same chair-force law) and the head errors (``metrics.head_errors``: the model's
    head of the run's angles against the model's head of the measured angles, the report's
    recomputation) to ``metric`` and judges it
    (``verdict.judge``; a baseline that stopped early is judged on the motion it has).
    """
    F = np.column_stack([result.F_bx, result.F_by])
    ground = ground_reaction(model, result.q, result.dq, result.ddq, F)
    ref_ground = None
    if reference.dphi is not None and reference.ddphi is not None:
        F_ref = (
            np.zeros((len(reference.time_s), 2))
            if contact is None
            else np.stack(contact.forces(model, reference.phi, reference.dphi), axis=-1)
        )
        ref_ground = ground_reaction(model, reference.phi, reference.dphi, reference.ddphi, F_ref)
    metric.update(
        ground_metrics(
            ground, model=model, phi1_rad=result.phi1_rad, limits=limits, reference=ref_ground
        )
    )
    # the baseline has no desired head: the model's head of the measured angles is its path
    metric.update(head_errors(model.head_pose(result.q), model.head_pose(reference.phi)))
    return ground, judge(metric, limits=limits, body_mass_kg=model.total_mass_kg)


def evaluate(
    result: BaselineResult,
    model: Any,
    limits: VerdictLimits,
    *,
    reference: TrialReference,
    contact: Any | None,
    torques: TorqueReference | None,
) -> tuple[dict[str, Any], GroundReaction, Judgement]:
    """The run's metrics (``metrics``, their routes, ``plausibility``'s), floor reaction and
    verdict.

    ``torques`` are the invdyn file's reference torques (e2 modelled, e3 measured chair
    force); without them e2 compares with this module's top-down inverse dynamics of the
    reference (``reference_torques``) and e3 is absent.
    """
    if torques is not None:
        tau_model, tau_measured = torques.model, torques.measured
        e2_source, e3_reason = torques.e2_source, torques.e3_skip_reason
    else:
        own = reference_torques(model, contact, reference)
        tau_model = None if own is None else (reference.time_s, own)
        tau_measured, e3_reason = None, "no --invdyn file given"
        e2_source = "inverse dynamics of the reference with the modelled chair force (this stage)"
    metric = metrics(
        result,
        reference,
        tau_model_ref=tau_model,
        tau_measured_ref=tau_measured,
        e2_source=e2_source,
        e3_skip_reason=e3_reason,
    )
    metric.update(reference_routes(torques))
    ground, verdict = plausibility(
        result, model, metric, limits, reference=reference, contact=contact
    )
    return metric, ground, verdict


def document(
    result: BaselineResult,
    metric: dict[str, Any],
    verdict: Judgement,
    limits: VerdictLimits,
    *,
    reference: TrialReference,
    with_contact: bool,
) -> dict[str, Any]:
    """The JSON beside the parquet, without provenance: ``summary``, the verdict, its limits,
    the chair force and the window."""
    window = reference.window
    data = summary(result, metric)
    data.update(verdict.to_json_dict())
    data["verdict_limits"] = limits.to_json_dict()
    data["chair_force"] = "gaussian contact law" if with_contact else "none"
    data["window_s"] = window
    data["t_start_s"], data["t_end_s"] = float(reference.time_s[0]), float(reference.time_s[-1])
    data["window_start_reason"] = window["start_reason"]
    data["window_chair_force"] = window["chair_force"]
    data["reference"] = {"lowpass_hz": reference.lowpass_hz}
    return data


def result_table(result: BaselineResult, ground: GroundReaction | None = None) -> pd.DataFrame:
    """The trajectories parquet (docs/contracts.md, baseline); with ``ground`` the floor
    reaction columns ``feet_Fx_N feet_Fy_N feet_Mz_Nm feet_COPx_m``."""
    c = result.controls
    cols: dict[str, np.ndarray] = {"time_s": result.time_s}
    units = {"hip_x": ("hip_x_rel_ankle", "m"), "hip_y": ("hip_y_rel_ankle", "m")}
    units["hat_phi"] = ("hat_phi", "rad")
    for name in CONTROL_NAMES:
        base, u = units[name]
        cols[f"{base}_{u}"] = c[name]
        cols[f"d{base}_{u}_s"] = c["d" + name]
        cols[f"dd{base}_{u}_s2"] = c["dd" + name]
        cols[f"{base}_initial_{u}"] = result.initial_controls[name]
        cols[f"{base}_measured_{u}"] = c[name + "_measured"]
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = result.q[:, i]
        cols[f"dphi{i + 1}_rad_s"] = result.dq[:, i]
        cols[f"ddphi{i + 1}_rad_s2"] = result.ddq[:, i]
    for i in range(4):
        cols[f"Gamma{i + 1}_Nm"] = result.Gamma[:, i]
    for i, j in enumerate(JOINT_NAMES):
        cols[f"tau_{j}_Nm_per_side"] = result.tau_per_side[:, i]
    cols["chair_Fbx_N"] = result.F_bx
    cols["chair_Fby_N"] = result.F_by
    if ground is not None:
        cols.update(ground.columns())
    return pd.DataFrame(cols)


def summary(result: BaselineResult, metric: dict[str, Any]) -> dict[str, Any]:
    """The JSON beside the parquet."""
    opt = result.optimisation
    s = result.settings
    final = opt.problem
    return {
        "success": opt.success,
        "status": opt.status,
        "message": opt.message,
        "stop": opt.stop.to_json_dict(),
        "final_cost": opt.cost,
        "initial_cost": opt.cost_history[0],
        "cost_torque": result.cost_torque,
        "cost_error": result.cost_error,
        "cost_units": "N^2 m^2 s (both-sides joint torques)",
        "cost_history": list(opt.cost_history),
        "iterations": [r.to_json_dict() for r in opt.iterations],
        "nit": opt.nit,
        "nfev": opt.nfev,
        "nfev_per_iteration": [r.nfev for r in opt.iterations],
        "nit_per_iteration": [r.nit for r in opt.iterations],
        "n_trajectory_evals": opt.n_trajectory_evals,
        "wall_time_s": opt.wall_time_s,
        "cpu_time_s": opt.cpu_time_s,
        "final_cost_fine_grid": result.extra["final_cost_fine_grid"],
        "control_err_max": result.extra["control_err_max"],
        "control_err_rms": result.extra["control_err_rms"],
        "phi1_fixed_rad": result.phi1_rad,
        "ik_crosscheck_max_rad": result.ik_crosscheck_max_rad,
        "control_points": {
            name: {
                "times_s": final.motion[k].times.tolist(),
                "values": final.motion[k].values.tolist(),
            }
            for k, name in enumerate(CONTROL_NAMES)
        },
        "timing_s": {
            "rise_start": final.t_rise_start_s,
            "standing": final.t_standing_s,
            "start": final.t_start_s,
            "end": final.t_end_s,
        },
        "method": baseline_method().to_json_dict(),
        "metrics": metric,
        "settings": {
            "max_iterations": s.max_iterations,
            "tol": s.tol,
            "init": s.init,
            "method": s.method,
            "maxiter": s.maxiter,
            "maxfev": s.maxfev,
            "ftol": s.ftol,
            "grid_hz": s.grid_hz,
            "w_h": s.w_h,
            "w_l": s.w_l,
            "min_dt_du_fraction": s.min_dt_du_fraction,
            "use_chair": s.use_chair,
            "fd_step": s.fd_step,
            "gradient": s.gradient,
            "reach_ks_rho_1_m": s.reach_ks_rho,
            "scale_variables": s.scale_variables,
            "samples_per_gap": s.samples_per_gap,
        },
    }


def trial_reference(
    trial: Trial, *, chair_force: str, lowpass_hz: float = KINEMATICS_LOWPASS_HZ
) -> TrialReference:
    """Reference angles and the rise timing of a read trial (``io.trial.read_trial``).

    With ``lowpass_hz`` > 0 the link angles of the whole trial are low-passed and their
    rates and accelerations re-derived (``io.trial.smoothed``), as ``sts simulate`` and
    ``sts invdyn`` do, so the baseline's reference is simulate's; 0 keeps the sagittal
    table's angles and unsmoothed spline rates (None when the table has none).
    On a multi-rise trial the samples are then cut to the window around the selected rise
    that ``sts simulate`` uses (``kinematics.windows.simulation_window``, no duration cap),
    so the sitting and standing parts are those of that rise; a single-rise trial is kept
    whole. Without a chair force the window starts at the rise's seat-off and ends by its
    seat-on (``kinematics.windows.supported_window``): no force would hold the seated body.

    Parameters
    ----------
    trial : the sagittal table and its events (``io.trial.Trial``, events read)
    chair_force : the chair force the baseline applies (``kinematics.windows.CHAIR_FORCES``)
    lowpass_hz : zero-lag Butterworth cut-off on the link angles [Hz], 0 for none
    """
    rise, events = need_rise(trial), trial.events
    start, standing = float(rise["start_s"]), float(rise["standing_s"])
    try:
        seat_off = float(events.get("seat_off_s", rise.get("seat_off_s", start)))
    except (TypeError, ValueError) as exc:
        raise InputError(trial.events_path, f"no usable seat-off ({exc})") from None
    window = trial_window(trial, chair_force=chair_force)
    # on the whole trial, as simulate, then cut to the window
    ref = cut(smoothed(trial, lowpass_hz), window)
    return TrialReference(
        time_s=ref.time_s,
        phi=ref.phi,
        dphi=ref.dphi,
        ddphi=ref.ddphi,
        t_rise_start_s=start,
        t_standing_s=standing,
        t_seat_off_s=seat_off,
        window=window.to_json_dict(),
        lowpass_hz=float(lowpass_hz) if lowpass_hz > 0 else 0.0,
    )
