"""Forward simulation of one trial under operational-space control: the core of ``sts simulate``.

Data in, data out (no paths, no config): :func:`simulate_trial` drives the four-link model
(or its fixed-foot triple pendulum) from the measured initial state with the analytic
controller (scipy RK45 or the numba fast path) or the QP controller (zero-order hold), and
returns a :class:`SimulationResult` on the output grid; :func:`simulation_metrics` compares
it with the reference (``sts_pipeline.metrics``), :func:`result_table` is the trajectory
parquet's table, :func:`partial_simulation` recovers the run up to a failure.

References
----------
Thesis chapter 4 (4.5: reference, integration), chapter 5 (Tables 5.1, 5.2), appendix F.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from sts_pipeline.control.integrate import Trajectory, integrate_continuous, integrate_zoh
from sts_pipeline.control.osc import AnalyticController
from sts_pipeline.control.reference import TaskReference, build_reference
from sts_pipeline.control.settings import OscSettings, QpSettings, SimulationSettings
from sts_pipeline.dynamics.ground import GroundReaction, ground_reaction
from sts_pipeline.errors import SimulationError
from sts_pipeline.metrics import head_errors, link_errors, reference_torque_errors
from sts_pipeline.model.joints import JOINT_NAMES

if TYPE_CHECKING:  # cvxpy is imported only for a QP run
    pass


@dataclass(frozen=True, kw_only=True)
class SimulationResult:
    """A simulated trial on the output grid (full four-link coordinates).

    Attributes
    ----------
    t : time, shape (k,) [s]
    q, dq, ddq : simulated link angles, rates, accelerations, (k, 4)
    q_ref, dq_ref, ddq_ref : reference (measured) motion on the same grid, (k, 4)
    head, head_des : head pose (x, y, phi4), (k, 3) [m, m, rad]
    head_vel, head_vel_des, head_acc, head_acc_des : their rates, (k, 3)
    gamma : generalised forces (k, 4) [N m]; Gamma1 is NaN for the triple pendulum
    tau : joint torques per side (hip, knee, ankle, toe), (k, 4) [N m]; toe NaN for triple
    chair_force : modelled chair force (F_bx, F_by), (k, 2) [N]
    ground : the floor reaction the simulated motion implies (whole-body Newton-Euler minus
        the chair force; ``sts_pipeline.dynamics.ground``)
    trajectory : integrator statistics
    path : "fast", "scipy", "fast-zoh" (QP, numba hold intervals) or "scipy-zoh"
    wall_time_s : wall time of simulate_trial's integration call, incl. numba cache loading [s];
        the core alone (integrator + controller) is ``trajectory.wall_time_s``
    qp_stats : QP solver statistics (controller "qp"), else None
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    q_ref: np.ndarray
    dq_ref: np.ndarray
    ddq_ref: np.ndarray
    head: np.ndarray
    head_des: np.ndarray
    head_vel: np.ndarray
    head_vel_des: np.ndarray
    head_acc: np.ndarray
    head_acc_des: np.ndarray
    gamma: np.ndarray
    tau: np.ndarray
    chair_force: np.ndarray
    ground: GroundReaction
    trajectory: Trajectory
    path: str
    wall_time_s: float
    qp_stats: dict | None = None


def trial_reference(
    *, model, time_s: np.ndarray, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, osc: OscSettings
) -> TaskReference:
    """Task reference of the run: always from the full model and the measured angles.

    For the triple pendulum the head trajectory is the measured one (thesis
    5.1: "the same head-trajectory as before"), the joint reference keeps phi1.
    """
    return build_reference(
        model=model.without_fixed_foot() if model.fixed_foot else model,
        time_s=time_s,
        q=q,
        dq=dq,
        ddq=ddq,
        approach=osc.model_approach,
        rows=osc.task_rows,
    )


def plant_accelerations(model, contact):
    """The plant: forward dynamics with the chair force of ``contact`` (eq. 2.15)."""

    def plant(q: np.ndarray, dq: np.ndarray, gamma: np.ndarray) -> np.ndarray:
        F_bx, F_by = (0.0, 0.0) if contact is None else contact.forces(model, q, dq)
        return model.forward_dynamics(q, dq, gamma, F_bx, F_by)

    return plant


def _run_analytic(*, settings, sim_model, ctl, plant, ref, contact, q0, dq0, t_end):
    """The analytic controller's closed loop: the numba fast path where it applies, else
    scipy RK45. Returns (trajectory, path, QP statistics: None)."""
    osc = settings.osc
    if settings.fast:
        from sts_pipeline.control import fast  # numba kernels: compiled only for the fast path

        if fast.supports(osc, contact):
            traj = fast.integrate_fast(
                model=sim_model, reference=ref, osc=osc, contact=contact, q0=q0, dq0=dq0,
                t_end_s=t_end, settings=settings.integrator,
            )  # fmt: skip
            return traj, "fast", None
    traj = integrate_continuous(
        accel=ctl.closed_loop_accelerations,
        q0=q0,
        dq0=dq0,
        t_end_s=t_end,
        settings=settings.integrator,
    )
    return traj, "scipy", None


def _run_qp(*, settings, sim_model, ctl, plant, ref, contact, q0, dq0, t_end):
    """The QP controller under a zero-order hold (the numba plant where it applies).
    Returns (trajectory, path, QP statistics)."""
    from sts_pipeline.control.qp import QpController  # cvxpy: only for a QP run

    qps = settings.qp if settings.qp is not None else QpSettings()
    qpc = QpController(model=sim_model, reference=ref, settings=settings.osc, contact=contact,
                       qp=qps)  # fmt: skip
    interval, path = None, "scipy-zoh"
    if settings.fast:
        from sts_pipeline.control import fast  # numba kernels: compiled only for the fast path

        if fast.supports_plant(contact):
            interval = fast.held_interval(sim_model, contact, settings.integrator)
            path = "fast-zoh"
    traj = integrate_zoh(
        control=qpc.torques, plant=plant, q0=q0, dq0=dq0, t_end_s=t_end,
        control_rate_hz=qps.control_rate_hz, settings=settings.integrator,
        interval=interval,
    )  # fmt: skip
    return traj, path, qpc.statistics()


#: the dispatch: one runner per ``control.registry`` controller (a test holds the keys to it)
_CONTROLLERS: dict[str, Callable[..., tuple[Trajectory, str, dict | None]]] = {
    "analytic": _run_analytic,
    "qp": _run_qp,
}


def simulate_trial(
    *,
    model,
    contact,
    time_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    settings: SimulationSettings,
) -> SimulationResult:
    """Forward-simulate one trial under operational-space control.

    Parameters
    ----------
    model : FourLinkModel (four-link; the triple pendulum is derived here)
    contact : chair-contact law (``GaussianContact``) or None (no chair)
    time_s : sample times of the measurement (the simulated window), shape (k,) [s]; the
        integration runs from time_s[0] for min(t_end_s, time_s[-1] - time_s[0]), and the
        result's ``t`` is on the same clock (``trajectory.t`` starts at 0)
    q, dq, ddq : measured link angles, rates, accelerations, shape (k, 4)
    settings : SimulationSettings

    Raises
    ------
    SimulationError : divergence, singular configuration, non-finite state, QP failure
    """
    osc = settings.osc
    t_first = float(time_s[0])
    time_s = np.asarray(time_s, dtype=float) - t_first
    t_end = min(float(settings.t_end_s), float(time_s[-1]))
    ref = trial_reference(model=model, time_s=time_s, q=q, dq=dq, ddq=ddq, osc=osc)
    sim_model = model.with_fixed_foot(float(q[0, 0])) if osc.approach == "triple" else model
    cols = slice(1, 4) if osc.approach == "triple" else slice(0, 4)
    q0, dq0 = np.asarray(q[0, cols], float), np.asarray(dq[0, cols], float)
    ctl = AnalyticController(model=sim_model, reference=ref, settings=osc, contact=contact)
    plant = plant_accelerations(sim_model, contact)
    run = _CONTROLLERS.get(settings.controller)
    if run is None:
        raise ValueError(
            f"controller must be one of {', '.join(_CONTROLLERS)}, got {settings.controller!r}"
        )
    wall = time.perf_counter()
    traj, path, qp_stats = run(
        settings=settings, sim_model=sim_model, ctl=ctl, plant=plant, ref=ref, contact=contact,
        q0=q0, dq0=dq0, t_end=t_end,
    )  # fmt: skip
    wall = time.perf_counter() - wall
    result = _post_process(
        model=model, sim_model=sim_model, contact=contact, ctl=ctl, plant=plant, ref=ref,
        traj=traj, path=path, wall=wall, qp_stats=qp_stats,
    )  # fmt: skip
    return replace(result, t=result.t + t_first) if t_first != 0.0 else result


def _post_process(*, model, sim_model, contact, ctl, plant, ref, traj, path, wall, qp_stats):
    t = traj.t
    if traj.gamma_held is not None:
        gamma_s = traj.gamma_held
    elif traj.gamma is not None:  # the fast path's, from its kernel
        gamma_s = traj.gamma
    else:
        gamma_s = np.array(
            [ctl.torques(tk, qk, dk) for tk, qk, dk in zip(t, traj.q, traj.dq, strict=True)]
        )
    ddq_s = plant(traj.q, traj.dq, gamma_s)
    if contact is None:
        F = np.zeros((len(t), 2))
    else:
        F = np.stack(contact.forces(sim_model, traj.q, traj.dq), axis=-1)
    q_full, dq_full = sim_model.full_q(traj.q), sim_model.full_dq(traj.dq)
    ddq_full = sim_model.full_dq(ddq_s)
    tau_s = sim_model.joint_torques_per_side(gamma_s)
    if sim_model.fixed_foot:
        gamma = np.column_stack([np.full(len(t), np.nan), gamma_s])
        tau = np.column_stack([tau_s, np.full(len(t), np.nan)])
    else:
        gamma, tau = gamma_s, tau_s
    full = model.without_fixed_foot() if model.fixed_foot else model
    q_ref, dq_ref, ddq_ref = ref.joints(t)
    head, head_des = full.head_pose(q_full), full.head_pose(q_ref)
    J, J_ref = full.task_jacobian(q_full, "one"), full.task_jacobian(q_ref, "one")
    head_vel = np.einsum("kmn,kn->km", J, dq_full)
    head_vel_des = np.einsum("kmn,kn->km", J_ref, dq_ref)
    head_acc = np.einsum("kmn,kn->km", J, ddq_full) + full.task_bias(q_full, dq_full, "one")
    head_acc_des = np.einsum("kmn,kn->km", J_ref, ddq_ref) + full.task_bias(q_ref, dq_ref, "one")
    ground = ground_reaction(full, q_full, dq_full, ddq_full, F)
    return SimulationResult(
        t=t, q=q_full, dq=dq_full, ddq=ddq_full, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref,
        head=head, head_des=head_des, head_vel=head_vel, head_vel_des=head_vel_des,
        head_acc=head_acc, head_acc_des=head_acc_des, gamma=gamma, tau=tau, chair_force=F,
        ground=ground, trajectory=traj, path=path, wall_time_s=wall, qp_stats=qp_stats,
    )  # fmt: skip


def reference_ground(model, contact, result: SimulationResult) -> GroundReaction:
    """The floor reaction of the run's reference motion (the measured angles it tracks) with
    the same model and chair-force law: what the verdict compares the run's COP with."""
    full = model.without_fixed_foot() if model.fixed_foot else model
    r = result
    if contact is None:
        F = np.zeros((len(r.t), 2))
    else:
        F = np.stack(contact.forces(full, r.q_ref, r.dq_ref), axis=-1)
    return ground_reaction(full, r.q_ref, r.dq_ref, r.ddq_ref, F)


def simulation_metrics(
    result: SimulationResult,
    *,
    tau_model_ref: tuple[np.ndarray, np.ndarray] | None,
    tau_measured_ref: tuple[np.ndarray, np.ndarray] | None,
    e2_source: str,
    e3_skip_reason: str | None,
) -> dict:
    """Errors against the reference and torque summaries (contracts "simulate").

    Link-angle, rate and acceleration errors (``metrics.link_errors``), head errors
    (``metrics.head_errors``) and the torque errors e2/e3 with the peak and standing
    torques (``metrics.reference_torque_errors``).

    Parameters
    ----------
    result : the simulated run
    tau_model_ref : (time_s, tau (k, 4) per side) of inverse dynamics with the modelled force
    tau_measured_ref : the same with the measured chair force, or None
    e2_source, e3_skip_reason : provenance notes stored in the metrics
    """
    r = result
    return {
        **link_errors(r.q, r.q_ref, r.dq, r.dq_ref, r.ddq, r.ddq_ref),
        **head_errors(r.head, r.head_des, r.head_vel, r.head_vel_des, r.head_acc, r.head_acc_des),
        **reference_torque_errors(
            r.t,
            r.tau,
            tau_model_ref=tau_model_ref,
            tau_measured_ref=tau_measured_ref,
            e2_source=e2_source,
            e3_skip_reason=e3_skip_reason,
        ),  # fmt: skip
    }


def result_table(result: SimulationResult) -> pd.DataFrame:
    """The trajectory parquet (contracts "simulate")."""
    r = result
    cols: dict[str, np.ndarray] = {"time_s": r.t}
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = r.q[:, i]
        cols[f"dphi{i + 1}_rad_s"] = r.dq[:, i]
        cols[f"ddphi{i + 1}_rad_s2"] = r.ddq[:, i]
    for i in range(4):
        cols[f"phi{i + 1}_ref_rad"] = r.q_ref[:, i]
    for k, name in enumerate(("head_x_m", "head_y_m", "head_phi_rad")):
        cols[name] = r.head[:, k]
        cols[f"{name}_des"] = r.head_des[:, k]
    for i in range(4):
        cols[f"Gamma{i + 1}_Nm"] = r.gamma[:, i]
    for j, name in enumerate(JOINT_NAMES):
        cols[f"tau_{name}_Nm_per_side"] = r.tau[:, j]
    cols["chair_Fbx_N"] = r.chair_force[:, 0]
    cols["chair_Fby_N"] = r.chair_force[:, 1]
    cols.update(r.ground.columns())
    return pd.DataFrame(cols)


def failure_kind(message: str) -> str:
    """The kind of a failed run from its ``SimulationError`` message (JSON ``failure.kind``)."""
    for key, kind in (("diverged", "diverged"), ("non-finite", "non-finite state"),
                      ("singular", "singular configuration")):  # fmt: skip
        if key in message:
            return kind
    return "stopped"


def partial_simulation(
    *,
    t_fail_s: float,
    simulate: Callable[[float], SimulationResult],
    dt_out_s: float,
    attempts: int = 6,
) -> tuple[SimulationResult, float] | tuple[None, None]:
    """The run up to just before a failure: re-run to the last output sample before it.

    ``simulate(t_end_s)`` repeats the failed run (deterministic) to ``t_end_s`` on the
    clock that starts at 0. RK45 takes the same steps up to the last accepted one before
    the failure, so the re-run reproduces the failed run's trajectory up to there; should
    the (shortened) last step diverge again, the end moves back by 10 output samples.

    Returns
    -------
    (SimulationResult, t_end_s) or (None, None) when no sample before the failure remains
    """
    t_cut = np.floor(t_fail_s / dt_out_s - 1e-9) * dt_out_s - dt_out_s
    for _ in range(attempts):
        if t_cut < 2 * dt_out_s:
            return None, None
        try:
            return simulate(float(t_cut)), float(t_cut)
        except SimulationError as exc:
            t_next = exc.time_s if exc.time_s is not None else t_cut
            t_cut = min(t_cut, np.floor(t_next / dt_out_s) * dt_out_s) - 10 * dt_out_s
    return None, None


def empty_table() -> pd.DataFrame:
    """The trajectory parquet's columns with no rows (a run that failed at its start)."""
    z = np.empty((0, 4))
    z3, z2, z1 = np.empty((0, 3)), np.empty((0, 2)), np.empty(0)
    r = SimulationResult(
        t=np.empty(0), q=z, dq=z, ddq=z, q_ref=z, dq_ref=z, ddq_ref=z, head=z3, head_des=z3,
        head_vel=z3, head_vel_des=z3, head_acc=z3, head_acc_des=z3, gamma=z, tau=z,
        chair_force=z2, ground=GroundReaction(z1, z1, z1, z1), trajectory=None, path="",
        wall_time_s=0.0,
    )  # fmt: skip
    return result_table(r)
