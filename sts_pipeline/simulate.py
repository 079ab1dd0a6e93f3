"""OSC forward simulation of one trial (thesis chapter 4-5, appendix F).

Reads the trial's sagittal angles (``--sagittal``), the subject model
(``--model``), the Gaussian chair-contact law (``--contact``) and optionally the
trial's inverse dynamics (``--invdyn``). The desired head trajectory (x, y and
HAT orientation phi4 with rates and accelerations) follows from the measured
angles, low-passed like the invdyn stage (--lowpass-hz, default 3.5 Hz), through the
model's kinematics (thesis 4.5.1). The operational-space
controller (task law eq. 4.19, posture law eq. 4.30 on the foot angle,
joint accelerations eq. 4.24 / 5.1, torques eq. 4.25 with the modelled chair
force) drives the four-link model from the measured initial state; RK45 at
rtol 1e-5 / atol 1e-9 with 1 ms output over 0..min(7 s, trial length)
(thesis 4.5.3). The simulated window comes from the events JSON beside the
sagittal table (--events): the whole trial when its selected rise is the only
rise in that span (the thesis's case); on a multi-rise trial from shortly before
the selected rise's start (--window-pre-s) to shortly after standing
(--window-post-s), capped by the neighbouring rises and sit-downs (docs/osc.md);
output times stay on the trial's clock and the JSON records ``window_s``.

Approaches: ``one`` commands (x, y, phi4) (eq. 5.2), ``two`` commands (y, phi4)
(eq. 5.3), ``triple`` fixes the foot at the measured initial phi1 (triple
pendulum, appendix F; no posture control). Posture pseudo-inverses: ``none``,
``inertia`` (eq. 4.31), ``moore_penrose`` (eq. 4.32), ``general`` (eq. 4.33,
tuned vector). Controllers: ``analytic`` (closed form; numba fast path by
default) or ``qp`` (cvxpy + Clarabel, strict task/posture priority, optional
torque and joint-angle limits, zero-order hold at --control-rate-hz).

Writes ``--out`` (parquet: time_s, phi{i}_rad, dphi{i}_rad_s, ddphi{i}_rad_s2,
phi{i}_ref_rad, head_x_m, head_y_m, head_phi_rad and their ``_des`` columns,
Gamma{i}_Nm, tau_{hip,knee,ankle,toe}_Nm_per_side, chair_Fbx_N, chair_Fby_N) and a
JSON beside it (same name, .json): success/status/message, metrics against the
reference (link angles, rates, accelerations; head position, velocity,
acceleration, orientation), torque errors e2 (vs inverse dynamics with the
modelled chair force) and e3 (vs the measured force; skipped with a reason
without --invdyn), peak and standing torques per side, wall time of the
simulation core, solver statistics and settings. A diverging or singular run
exits with status 2 and one line naming the time; no output is written. With
--record-failure it is a result instead: the JSON says success false, status -1,
"<kind> at t = ... s (...)" and failure_time_s, the parquet holds the trajectory
up to the failure ("partial": true), exit 0.
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.control.integrate import (
    IntegratorSettings,
    Trajectory,
    integrate_continuous,
    integrate_zoh,
)
from sts_pipeline.control.osc import (
    APPROACHES,
    POSTURES,
    THESIS_GAINS,
    AnalyticController,
    OscSettings,
)
from sts_pipeline.control.reference import (
    WINDOW_POST_S,
    WINDOW_PRE_S,
    SimulationWindow,
    TaskReference,
    build_reference,
    joint_samples,
    simulation_window,
)
from sts_pipeline.errors import InputError, SimulationError, check_options
from sts_pipeline.io.torques import read_torque_reference
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ

log = logging.getLogger(__name__)

JOINTS = ("hip", "knee", "ankle", "toe")
#: Joint strengths per side of healthy young women, Schultz et al. as cited in
#: thesis 5.1 (hip extension 126, knee extension 160, ankle 44 N m).
SCHULTZ_STRENGTH_NM_PER_SIDE = {"hip": 126.0, "knee": 160.0, "ankle": 44.0}
STANDING_WINDOW_S = 0.5
#: the rise counts as completed when the final head height is within this of the reference
RISE_TOLERANCE_M = 0.05


@dataclass(frozen=True, kw_only=True)
class SimulationSettings:
    """Everything that defines one run besides the data.

    Attributes
    ----------
    osc : controller gains and choices
    integrator : RK45 tolerances, output grid, divergence limit
    controller : "analytic" or "qp"
    fast : use the numba fast path for the analytic controller (falls back to scipy)
    t_end_s : requested end time; the trial's length caps it [s]
    qp : QP options (``sts_pipeline.control.qp.QpSettings``) for controller "qp"
    """

    osc: OscSettings
    integrator: IntegratorSettings = field(default_factory=IntegratorSettings)
    controller: str = "analytic"
    fast: bool = True
    t_end_s: float = 7.0
    qp: object | None = None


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
    trajectory : integrator statistics
    path : "fast", "scipy" or "scipy-zoh"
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
    trajectory: Trajectory
    path: str
    wall_time_s: float
    qp_stats: dict | None = None


# --------------------------------------------------------------------------- pure core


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
    qp_stats = None
    wall = time.perf_counter()
    if settings.controller == "analytic":
        traj = None
        if settings.fast:
            from sts_pipeline.control import fast

            if fast.supports(osc, contact):
                traj = fast.integrate_fast(
                    model=sim_model, reference=ref, osc=osc, q0=q0, dq0=dq0, t_end_s=t_end,
                    settings=settings.integrator,
                )  # fmt: skip
                path = "fast"
        if traj is None:
            traj = integrate_continuous(
                accel=ctl.closed_loop_accelerations,
                q0=q0,
                dq0=dq0,
                t_end_s=t_end,
                settings=settings.integrator,
            )
            path = "scipy"
    elif settings.controller == "qp":
        from sts_pipeline.control.qp import QpController, QpSettings

        qps = settings.qp if settings.qp is not None else QpSettings()
        qpc = QpController(model=sim_model, reference=ref, settings=osc, contact=contact, qp=qps)
        traj = integrate_zoh(
            control=qpc.torques, plant=plant, q0=q0, dq0=dq0, t_end_s=t_end,
            control_rate_hz=qps.control_rate_hz, settings=settings.integrator,
        )  # fmt: skip
        qp_stats = qpc.statistics()
        path = "scipy-zoh"
    else:
        raise ValueError(f"controller must be 'analytic' or 'qp', got {settings.controller!r}")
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
    return SimulationResult(
        t=t, q=q_full, dq=dq_full, ddq=ddq_full, q_ref=q_ref, dq_ref=dq_ref, ddq_ref=ddq_ref,
        head=head, head_des=head_des, head_vel=head_vel, head_vel_des=head_vel_des,
        head_acc=head_acc, head_acc_des=head_acc_des, gamma=gamma, tau=tau, chair_force=F,
        trajectory=traj, path=path, wall_time_s=wall, qp_stats=qp_stats,
    )  # fmt: skip


def _stats(err: np.ndarray, names) -> tuple[dict, dict]:
    err = np.asarray(err, dtype=float)
    mx, rms = {}, {}
    for i, n in enumerate(names):
        e = err[:, i][np.isfinite(err[:, i])]  # the triple pendulum has no toe torque
        mx[n] = float(np.max(np.abs(e))) if e.size else None
        rms[n] = float(np.sqrt(np.mean(e**2))) if e.size else None
    return mx, rms


def simulation_metrics(
    result: SimulationResult,
    *,
    tau_model_ref: tuple[np.ndarray, np.ndarray] | None,
    tau_measured_ref: tuple[np.ndarray, np.ndarray] | None,
    e2_source: str,
    e3_skip_reason: str | None,
) -> dict:
    """Errors against the reference and torque summaries (contracts "simulate").

    Parameters
    ----------
    result : the simulated run
    tau_model_ref : (time_s, tau (k, 4) per side) of inverse dynamics with the modelled force
    tau_measured_ref : the same with the measured chair force, or None
    e2_source, e3_skip_reason : provenance notes stored in the metrics
    """
    r = result
    links = [f"phi{i + 1}" for i in range(4)]
    m: dict = {}
    m["angle_err_max_rad"], m["angle_err_rms_rad"] = _stats(r.q - r.q_ref, links)
    m["rate_err_max_rad_s"], m["rate_err_rms_rad_s"] = _stats(r.dq - r.dq_ref, links)
    m["acc_err_max_rad_s2"], m["acc_err_rms_rad_s2"] = _stats(r.ddq - r.ddq_ref, links)
    pos = np.hypot(*(r.head[:, :2] - r.head_des[:, :2]).T)
    vel = np.hypot(*(r.head_vel[:, :2] - r.head_vel_des[:, :2]).T)
    acc = np.hypot(*(r.head_acc[:, :2] - r.head_acc_des[:, :2]).T)
    m["head_pos_err_max_m"] = float(pos.max())
    m["head_pos_err_rms_m"] = float(np.sqrt(np.mean(pos**2)))
    m["head_x_dev_max_m"] = float(np.abs(r.head[:, 0] - r.head_des[:, 0]).max())
    m["head_y_err_max_m"] = float(np.abs(r.head[:, 1] - r.head_des[:, 1]).max())
    m["head_vel_err_max_m_s"] = float(vel.max())
    m["head_acc_err_max_m_s2"] = float(acc.max())
    m["head_phi_err_max_rad"] = float(np.abs(r.head[:, 2] - r.head_des[:, 2]).max())
    # did the model stand up? (a torque-limited what-if may fail to rise or fall)
    m["head_y_final_err_m"] = float(r.head[-1, 1] - r.head_des[-1, 1])
    m["rise_completed"] = bool(abs(m["head_y_final_err_m"]) < RISE_TOLERANCE_M)
    m["head_phi_err_rms_rad"] = float(np.sqrt(np.mean((r.head[:, 2] - r.head_des[:, 2]) ** 2)))
    m["head_phi_rate_err_max_rad_s"] = float(np.abs(r.head_vel[:, 2] - r.head_vel_des[:, 2]).max())
    m["head_phi_acc_err_max_rad_s2"] = float(np.abs(r.head_acc[:, 2] - r.head_acc_des[:, 2]).max())

    def torque_err(ref):
        t_ref, tau_ref = ref
        keep = (t_ref >= r.t[0]) & (t_ref <= r.t[-1])
        sim = np.column_stack([np.interp(t_ref[keep], r.t, r.tau[:, j]) for j in range(4)])
        return _stats(sim - tau_ref[keep], JOINTS)

    if tau_model_ref is not None:
        m["e2_max_Nm_per_side"], m["e2_rms_Nm_per_side"] = torque_err(tau_model_ref)
        m["e2_source"] = e2_source
    if tau_measured_ref is not None:
        m["e3_max_Nm_per_side"], m["e3_rms_Nm_per_side"] = torque_err(tau_measured_ref)
    else:
        m["e3_skipped"] = e3_skip_reason
    peak = {}
    for j, name in enumerate(JOINTS):
        col = r.tau[:, j]
        peak[name] = float(col[np.nanargmax(np.abs(col))]) if np.any(np.isfinite(col)) else None
    m["peak_tau_Nm_per_side"] = peak
    stand = r.t >= r.t[-1] - STANDING_WINDOW_S
    m["standing_tau_Nm_per_side"] = {
        name: float(np.mean(r.tau[stand, j])) for j, name in enumerate(JOINTS)
    }
    m["standing_window_s"] = STANDING_WINDOW_S
    return m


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
    for j, name in enumerate(JOINTS):
        cols[f"tau_{name}_Nm_per_side"] = r.tau[:, j]
    cols["chair_Fbx_N"] = r.chair_force[:, 0]
    cols["chair_Fby_N"] = r.chair_force[:, 1]
    return pd.DataFrame(cols)


def reference_torques(model, contact, time_s, q, dq, ddq) -> np.ndarray:
    """Inverse dynamics of the reference with the modelled chair force, per side (k, 4)."""
    F_bx, F_by = (0.0, 0.0) if contact is None else contact.forces(model, q, dq)
    return model.joint_torques_per_side(model.inverse_dynamics(q, dq, ddq, F_bx, F_by))


# --------------------------------------------------------------------------- thin edge


def add_arguments(parser: argparse.ArgumentParser) -> None:
    io = parser.add_argument_group("inputs and output")
    io.add_argument(
        "--sagittal",
        required=True,
        type=Path,
        help="sagittal/{subject}/{trial}.parquet (phi1..phi4 [+ rates, accelerations])",
    )
    io.add_argument("--model", required=True, type=Path, help="model/{subject}.json")
    io.add_argument(
        "--contact",
        type=Path,
        default=None,
        help="contact/{subject}/gaussian.json; omitted: no chair force (Q = 0)",
    )
    io.add_argument(
        "--invdyn",
        type=Path,
        default=None,
        help="invdyn/{subject}/{trial}.parquet for e2/e3 (default: e2 from the "
        "model's inverse dynamics of the reference, e3 skipped)",
    )
    io.add_argument(
        "--lowpass-hz",
        type=float,
        default=KINEMATICS_LOWPASS_HZ,
        help="zero-lag Butterworth cut-off on the measured angles before the reference is "
        "built, the same as the invdyn stage's (default %(default)s Hz); 0 uses the sagittal "
        "table's spline rates unchanged",
    )
    io.add_argument(
        "--events",
        type=Path,
        default=None,
        help="the trial's events JSON (rises, selected_rise; default: the .events.json beside "
        "--sagittal, the whole trial when absent) for the simulated window",
    )
    io.add_argument(
        "--record-failure",
        action="store_true",
        help="a run that diverges (or hits a singular / non-finite state) is a result: write "
        "the JSON with success false, status -1, the message and failure_time_s, and the "
        "parquet with the trajectory up to the failure (JSON 'partial': true), exit 0; "
        "without it such a run exits 2 and writes nothing",
    )
    io.add_argument(
        "--out",
        required=True,
        type=Path,
        help="output parquet; the JSON summary is written beside it (.json)",
    )
    c = parser.add_argument_group("controller (thesis Tables 5.1, 5.2)")
    c.add_argument(
        "--approach",
        choices=APPROACHES,
        default="one",
        help="one: x, y, phi4 (eq. 5.2); two: y, phi4 (eq. 5.3); triple: fixed foot",
    )
    c.add_argument(
        "--posture",
        choices=POSTURES,
        default="inertia",
        help="posture pseudo-inverse: none, inertia (4.31), moore_penrose (4.32), general (4.33)",
    )
    c.add_argument(
        "--controller",
        choices=("analytic", "qp"),
        default="analytic",
        help="analytic: closed form (default); qp: prioritised QP with optional limits",
    )
    c.add_argument(
        "--label",
        default=None,
        help="controller part of the output name (default: controller, or "
        "'qpweak' with --torque-limit-scale); informational",
    )
    c.add_argument(
        "--k",
        type=float,
        nargs="+",
        default=None,
        help="task position gains K_t [1/s^2] (default: Table 5.1 / 5.2)",
    )
    c.add_argument(
        "--xi",
        type=float,
        nargs="+",
        default=None,
        help="task velocity gains Xi_t [1/s] (default: Table 5.1 / 5.2)",
    )
    c.add_argument("--k-posture", type=float, default=None, help="k_posture [1/s^2]")
    c.add_argument("--xi-posture", type=float, default=None, help="xi_posture [1/s]")
    c.add_argument(
        "--general-inverse",
        type=float,
        nargs=4,
        default=None,
        help="general posture pseudo-inverse (default: thesis 1 -0.1 0.1 0 for "
        "approach one, 1 -0.3 0.1 0 for two)",
    )
    c.add_argument(
        "--phi1-des-rad",
        type=float,
        default=None,
        help="posture target foot angle (default: the trial's last sample)",
    )
    c.add_argument(
        "--task-inverse",
        choices=("inertia", "weighted"),
        default="inertia",
        help="task pseudo-inverse: inertia (4.28) or weighted (4.29)",
    )
    c.add_argument(
        "--task-weights",
        type=float,
        nargs=4,
        default=None,
        help="diagonal of W for --task-inverse weighted (default: identity)",
    )
    i = parser.add_argument_group("integration (thesis 4.5.3)")
    i.add_argument(
        "--t-end-s",
        type=float,
        default=7.0,
        help="longest simulated duration from the window start, capped by the trial "
        "(default %(default)s s)",
    )
    i.add_argument(
        "--window",
        choices=("auto", "whole"),
        default="auto",
        help="auto: the whole trial when its selected rise is the only rise in 0..t_end, "
        "else a window around the selected rise (docs/osc.md); whole: always from the "
        "first sample",
    )
    i.add_argument(
        "--window-pre-s",
        type=float,
        default=WINDOW_PRE_S,
        help="window start before the selected rise's start_s (default %(default)s s; also "
        "capped by the trial start and the end of the previous sit-down)",
    )
    i.add_argument(
        "--window-post-s",
        type=float,
        default=WINDOW_POST_S,
        help="window end after the selected rise's standing_s (default %(default)s s; also "
        "capped by --t-end-s, the next rise and the onset of the next sit-down)",
    )
    i.add_argument(
        "--rtol", type=float, default=1e-5, help="RK45 relative tolerance (default %(default)s)"
    )
    i.add_argument(
        "--atol", type=float, default=1e-9, help="RK45 absolute tolerance (default %(default)s)"
    )
    i.add_argument(
        "--dt-out-s", type=float, default=1e-3, help="output grid (default %(default)s s)"
    )
    i.add_argument(
        "--max-rate-rad-s",
        type=float,
        default=50.0,
        help="a link rate beyond this is divergence (default %(default)s rad/s)",
    )
    i.add_argument(
        "--fast",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="numba fast path for the analytic controller",
    )
    q = parser.add_argument_group("QP controller")
    q.add_argument(
        "--control-rate-hz",
        type=float,
        default=1000.0,
        help="zero-order-hold control rate (default %(default)s Hz)",
    )
    q.add_argument(
        "--torque-limit-scale",
        type=float,
        nargs=3,
        default=None,
        metavar=("HIP", "KNEE", "ANKLE"),
        help="bound |tau_j| per side by these fractions of the Schultz et al. "
        "strengths (hip 126, knee 160, ankle 44 N m; symmetric bounds); inf leaves a joint "
        "unbounded; default: no bounds",
    )
    q.add_argument(
        "--angle-limits",
        type=float,
        nargs=8,
        default=None,
        metavar="RAD",
        help="lower/upper joint-angle limits [rad] of toe (phi1), ankle "
        "(phi2-phi1), knee (phi3-phi2), hip (phi4-phi3): lo hi lo hi ...; nan (or inf) "
        "leaves that side unbounded (argparse would read -inf as an option), e.g. "
        "'nan nan nan nan 0 nan nan nan' keeps the knee out of hyperextension",
    )
    q.add_argument(
        "--foot-angle-margin-rad",
        type=float,
        default=0.035,
        help="with torque limits and no --angle-limits, keep the toe angle phi1 within its "
        "measured range +- this margin (the foot stays on the floor; without it a bounded "
        "ankle lets the light foot link spin); negative: off (default %(default)s rad)",
    )
    q.add_argument(
        "--angle-horizon-s",
        type=float,
        default=0.05,
        help="look-ahead of the angle limits (default %(default)s s)",
    )


def settings_from_args(
    args: argparse.Namespace,
    *,
    phi1_des_rad: float,
    phi1_range: tuple[float, float] | None = None,
) -> SimulationSettings:
    """SimulationSettings from the command line (defaults: thesis)."""
    posture = "none" if args.approach == "triple" else args.posture
    if args.approach == "triple" and args.posture != "none":
        log.info("triple pendulum: no posture control (posture 'none')")
    osc = OscSettings.thesis_defaults(
        approach=args.approach,
        posture=posture,
        phi1_des_rad=phi1_des_rad if args.phi1_des_rad is None else args.phi1_des_rad,
        k_task_1_s2=None if args.k is None else tuple(args.k),
        xi_task_1_s=None if args.xi is None else tuple(args.xi),
        k_posture_1_s2=args.k_posture,
        xi_posture_1_s=args.xi_posture,
        general_inverse=None if args.general_inverse is None else tuple(args.general_inverse),
        task_inverse=args.task_inverse,
        task_weights=None if args.task_weights is None else tuple(args.task_weights),
    )
    integ = IntegratorSettings(
        rtol=args.rtol, atol=args.atol, dt_out_s=args.dt_out_s, max_rate_rad_s=args.max_rate_rad_s
    )
    qp = None
    if args.controller == "qp":
        from sts_pipeline.control.qp import QpSettings

        limits = None
        if args.torque_limit_scale is not None:
            limits = tuple(
                s * SCHULTZ_STRENGTH_NM_PER_SIDE[j]
                for s, j in zip(args.torque_limit_scale, ("hip", "knee", "ankle"), strict=True)
            )
        angles = None
        if args.angle_limits is not None:
            a = [float(v) for v in args.angle_limits]
            lo = [-np.inf if np.isnan(a[2 * k]) else a[2 * k] for k in range(4)]
            hi = [np.inf if np.isnan(a[2 * k + 1]) else a[2 * k + 1] for k in range(4)]
            angles = tuple(zip(lo, hi, strict=True))
        elif limits is not None and args.foot_angle_margin_rad >= 0 and phi1_range is not None:
            # foot on the floor: the toe angle stays in its measured range (+- margin)
            m = args.foot_angle_margin_rad
            inf = float("inf")
            angles = ((phi1_range[0] - m, phi1_range[1] + m),) + ((-inf, inf),) * 3
        qp = QpSettings(
            control_rate_hz=args.control_rate_hz,
            torque_limits_Nm_per_side=limits,
            angle_limits_rad=angles,
            angle_horizon_s=args.angle_horizon_s,
        )
    return SimulationSettings(
        osc=osc, integrator=integ, controller=args.controller, fast=args.fast,
        t_end_s=args.t_end_s, qp=qp,
    )  # fmt: skip


def _read_inputs(args):
    from sts_pipeline.io.files import read_parquet
    from sts_pipeline.model import FourLinkModel

    angles = [f"phi{i}_rad" for i in range(1, 5)]
    sag = read_parquet(args.sagittal, columns=["time_s", *angles])
    t = sag["time_s"].to_numpy(float)
    q = sag[angles].to_numpy(float)
    if len(t) < 6 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(q)):
        raise InputError(args.sagittal, "phi1..phi4 must be finite on >= 6 increasing samples")
    rates = [f"dphi{i}_rad_s" for i in range(1, 5)]
    accs = [f"ddphi{i}_rad_s2" for i in range(1, 5)]
    if args.lowpass_hz > 0:
        # the invdyn stage's smoothing, so the reference and e2/e3 share one bandwidth
        from sts_pipeline.signal import smooth_trial

        try:
            q, dq, ddq, _ = smooth_trial(t, q, {}, cutoff_hz=args.lowpass_hz)
        except ValueError as exc:
            raise InputError(args.sagittal, str(exc)) from None
    else:
        have = all(c in sag.columns for c in rates + accs)
        q, dq, ddq = joint_samples(
            t,
            q,
            sag[rates].to_numpy(float) if have else None,
            sag[accs].to_numpy(float) if have else None,
        )
    model = FourLinkModel.from_json(args.model)
    contact = None
    if args.contact is not None:
        from sts_pipeline.model.contact_laws import GaussianContact

        contact = GaussianContact.from_json(args.contact)
        if contact.geometry is None and model.contact_geometry is None:
            raise InputError(args.contact, "no contact_geometry in the contact or model file")
    return sag, t, q, dq, ddq, model, contact


def events_path_for(sagittal: Path) -> Path:
    """The events JSON beside a sagittal table (``T.parquet`` -> ``T.events.json``)."""
    sagittal = Path(sagittal)
    return sagittal.with_name(sagittal.name.removesuffix(".parquet") + ".events.json")


def _window(args, sag: pd.DataFrame, t: np.ndarray) -> SimulationWindow:
    """The simulated window from the events JSON (contracts "sagittal"), or the whole trial."""
    from sts_pipeline.io.files import read_json

    events_file = args.events if args.events is not None else events_path_for(args.sagittal)
    rises = selected = None
    if args.window == "auto":
        if args.events is None and not events_file.is_file():
            log.warning("no events file %s: simulating from the first sample", events_file)
        else:
            events = read_json(events_file)
            rises, selected = events.get("rises"), events.get("selected_rise", 0)
            if not isinstance(rises, list) or not all(
                isinstance(r, dict) and "start_s" in r and "standing_s" in r for r in rises
            ):
                raise InputError(events_file, "'rises' must be a list of {start_s, standing_s}")
    hip_y = sag["hip_y_m"].to_numpy(float) if "hip_y_m" in sag.columns else None
    try:
        window = simulation_window(
            time_s=t, rises=rises, selected=selected, t_end_s=args.t_end_s,
            pre_s=args.window_pre_s, post_s=args.window_post_s, hip_y_m=hip_y,
        )  # fmt: skip
    except ValueError as exc:
        raise InputError(events_file, str(exc)) from None
    if args.window == "whole":
        window = replace(window, mode="whole_trial", caps=(), reason="--window whole")
    return window


def _failure_kind(message: str) -> str:
    for key, kind in (("diverged", "diverged"), ("non-finite", "non-finite state"),
                      ("singular", "singular configuration")):  # fmt: skip
        if key in message:
            return kind
    return "stopped"


def partial_simulation(*, t_fail_s: float, simulate, dt_out_s: float, attempts: int = 6):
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
    z3, z2 = np.empty((0, 3)), np.empty((0, 2))
    r = SimulationResult(
        t=np.empty(0), q=z, dq=z, ddq=z, q_ref=z, dq_ref=z, ddq_ref=z, head=z3, head_des=z3,
        head_vel=z3, head_vel_des=z3, head_acc=z3, head_acc_des=z3, gamma=z, tau=z,
        chair_force=z2, trajectory=None, path="", wall_time_s=0.0,
    )  # fmt: skip
    return result_table(r)


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_parquet

    check_options(
        args,
        positive=("t_end_s", "rtol", "atol", "dt_out_s", "max_rate_rad_s", "control_rate_hz"),
        non_negative=("lowpass_hz", "window_pre_s", "window_post_s", "angle_horizon_s",
                      "torque_limit_scale"),
    )  # fmt: skip
    sag, t_all, q_all, dq_all, ddq_all, model, contact = _read_inputs(args)
    if args.invdyn is not None:  # a missing or unreadable file fails before the simulation
        read_parquet(args.invdyn, columns=["time_s"])
    window = _window(args, sag, t_all)
    keep = (t_all >= window.start_s - 1e-9) & (t_all <= window.end_s + 1e-9)
    t, q, dq, ddq = t_all[keep], q_all[keep], dq_all[keep], ddq_all[keep]
    log.info(
        "window %.3f..%.3f s (%s): %s", window.start_s, window.end_s, window.mode, window.reason
    )
    try:
        settings = settings_from_args(
            args,
            phi1_des_rad=float(q[-1, 0]),
            phi1_range=(float(q[:, 0].min()), float(q[:, 0].max())),
        )
    except ValueError as exc:  # inconsistent controller options (gain counts, weights)
        raise InputError(None, str(exc)) from None
    label = args.label or (
        "qpweak" if args.controller == "qp" and args.torque_limit_scale is not None
        else args.controller
    )  # fmt: skip
    log.info(
        "simulate %s: approach %s, posture %s, controller %s (%s)",
        args.sagittal, settings.osc.approach, settings.osc.posture, args.controller, label,
    )  # fmt: skip

    def simulate(t_end_s: float) -> SimulationResult:
        return simulate_trial(
            model=model, contact=contact, time_s=t, q=q, dq=dq, ddq=ddq,
            settings=replace(settings, t_end_s=t_end_s),
        )  # fmt: skip

    failure = None
    try:
        result = simulate(settings.t_end_s)
    except SimulationError as exc:
        detail = exc.message.split(" (at t =")[0]
        if not args.record_failure:
            raise SimulationError(args.sagittal, detail, exc.time_s) from None
        t_fail = float(t[0] + (exc.time_s if exc.time_s is not None else 0.0))
        kind = _failure_kind(detail)
        detail = detail.removeprefix("simulation stopped: ").removeprefix("diverged: ")
        log.warning("%s at t = %.4f s (%s): recording the failure", kind, t_fail, detail)
        result, t_cut = partial_simulation(
            t_fail_s=t_fail - t[0], simulate=simulate, dt_out_s=settings.integrator.dt_out_s
        )
        failure = {
            "kind": kind,
            "time_s": t_fail,
            "detail": detail,
            "partial_end_s": None if t_cut is None else float(t[0] + t_cut),
        }
    tau_measured = None
    e3_reason = "no --invdyn file given"
    if args.invdyn is not None:
        ref_tau = read_torque_reference(args.invdyn)
        tau_model, tau_measured = ref_tau.model, ref_tau.measured
        e2_source, e3_reason = ref_tau.e2_source, ref_tau.e3_skip_reason
    else:
        tau_model = (t, reference_torques(model, contact, t, q, dq, ddq))
        e2_source = "inverse dynamics of the reference with the modelled chair force (this stage)"
    metrics = None
    if result is not None:
        metrics = simulation_metrics(
            result, tau_model_ref=tau_model, tau_measured_ref=tau_measured,
            e2_source=e2_source, e3_skip_reason=e3_reason,
        )  # fmt: skip
    tr = result.trajectory if result is not None else None
    summary = {
        "success": failure is None,
        "status": 0 if failure is None else -1,
        "message": tr.message
        if failure is None
        else (f"{failure['kind']} at t = {failure['time_s']:.3f} s ({failure['detail']})"),
        "approach": settings.osc.approach,
        "posture": settings.osc.posture,
        "controller": label,
        "metrics": metrics,
        "wall_time_s": None if tr is None else tr.wall_time_s,
        "wall_time_total_s": None if result is None else result.wall_time_s,
        "nfev": None if tr is None else tr.nfev,
        "n_steps": None if tr is None else tr.n_steps,
        "solver": {
            "integrator": "RK45 (Dormand-Prince 5(4))",
            "path": None if result is None else result.path,
            "n_control": None if tr is None else tr.n_control,
            "qp": None if result is None else result.qp_stats,
        },
        "t_start_s": float(t[0]),
        "t_end_s": float(result.t[-1]) if result is not None else float(t[0]),
        "window_s": window.to_json_dict(),
        "settings": _settings_json(settings),
        "reference": {
            "lowpass_hz": args.lowpass_hz,
            "phi1_des_rad": settings.osc.phi1_des_rad,
            "initial_state": {"q_rad": q[0], "dq_rad_s": dq[0]},
        },
    }
    if failure is not None:
        summary["failure_time_s"] = failure["time_s"]
        summary["failure"] = failure
        summary["partial"] = True
    table = result_table(result) if result is not None else empty_table()
    out = Path(args.out)
    inputs = [p for p in (args.sagittal, args.model, args.contact, args.invdyn) if p is not None]
    summary["provenance"] = provenance(inputs)
    with AtomicGroup() as group:
        table.to_parquet(group.path(out), index=False)
        group.path(out.with_suffix(".json")).write_text(dumps_json(summary))
    if failure is not None:
        log.info("wrote %s: %s; partial trajectory of %d samples", out, summary["message"],
                 len(table))  # fmt: skip
        return
    log.info(
        "wrote %s (%d samples, %.3f s wall, head error max %.2f mm, angle error max %.2f deg)",
        out, len(table), tr.wall_time_s, 1e3 * metrics["head_pos_err_max_m"],
        np.rad2deg(max(metrics["angle_err_max_rad"].values())),
    )  # fmt: skip


def _settings_json(settings: SimulationSettings) -> dict:
    out = {
        "osc": asdict(settings.osc),
        "integrator": asdict(settings.integrator),
        "controller": settings.controller,
        "fast": settings.fast,
        "t_end_s": settings.t_end_s,
        "thesis_gains": THESIS_GAINS[settings.osc.approach],
    }
    if settings.qp is not None:
        out["qp"] = asdict(settings.qp)
    return out
