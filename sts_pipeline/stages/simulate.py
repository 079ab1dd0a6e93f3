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
(--window-post-s), capped by the neighbouring rises and sit-downs (docs/osc.md).
Without --contact no force holds the seated body, so the window then starts at the
selected rise's seat-off and ends by its seat-on (``kinematics.windows.supported_window``).
Output times stay on the trial's clock; the JSON records ``window_s``, ``t_start_s``,
``t_end_s``, ``window_start_reason`` and ``window_chair_force`` (gaussian | none).

Approaches: ``one`` commands (x, y, phi4) (eq. 5.2), ``two`` commands (y, phi4)
(eq. 5.3), ``triple`` fixes the foot at the measured initial phi1 (triple
pendulum, appendix F; no posture control). Posture pseudo-inverses: ``none``,
``inertia`` (eq. 4.31), ``moore_penrose`` (eq. 4.32), ``general`` (eq. 4.33,
tuned vector). Controllers: ``analytic`` (closed form; numba fast path by
default) or ``qp`` (strict task/posture priority, optional torque and joint-angle
limits, zero-order hold at --control-rate-hz; --qp-backend clarabel: closed-form KKT
or Clarabel's own API, default; cvxpy: the cvxpy definition; the hold intervals on
the numba plant unless --no-fast). The gains
(--k, --xi, --k-posture, --xi-posture) and the general pseudo-inverse (--general-inverse)
default to thesis Table 5.1 (approach one, triple pendulum) and Table 5.2 (approach two),
the posture target (--phi1-des-rad) to the trial's last foot angle; the workflow passes
config ``simulate.gains`` and ``simulate.phi1_des_rad`` as these options.

Writes ``--out`` (parquet: time_s, phi{i}_rad, dphi{i}_rad_s, ddphi{i}_rad_s2,
phi{i}_ref_rad, head_x_m, head_y_m, head_phi_rad and their ``_des`` columns,
Gamma{i}_Nm, tau_{hip,knee,ankle,toe}_Nm_per_side, chair_Fbx_N, chair_Fby_N, and the
floor reaction the simulated motion implies: feet_Fx_N, feet_Fy_N, feet_Mz_Nm, feet_COPx_m)
and a JSON beside it (same name, .json): success/status/message, the two verdicts
(verdict_possible, verdict_reproduces, their reasons, the combined verdict and
verdict_reasons, verdict_limits; --verdict-* options; sts_pipeline.verdict), metrics against
the reference (clinical joint angles ankle, knee, hip; link angles, rates, accelerations;
the COP's fraction off the foot; head position, velocity,
acceleration, orientation), torque errors e2 (vs inverse dynamics with the
modelled chair force) and e3 (vs the measured force; skipped with a reason
without --invdyn), peak and standing torques per side, wall time of the
simulation core, solver statistics and settings, the run's identity (``method``: key,
family, approach, posture, controller, variant = --label, label) and the provenance
(package version, hashes of the inputs read, the events JSON included). A diverging or singular run
exits with status 2 and one line naming the time; no output is written. With
--record-failure it is a result instead: the JSON says success false, status -1,
"<kind> at t = ... s (...)" and failure_time_s, the parquet holds the trajectory
up to the failure ("partial": true), exit 0.
"""

from __future__ import annotations

import argparse
import logging
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from sts_pipeline.control import registry
from sts_pipeline.control.settings import THESIS_GAINS, SimulationSettings
from sts_pipeline.control.simulate import (
    SimulationResult,
    empty_table,
    failure_kind,
    partial_simulation,
    reference_ground,
    result_table,
    simulate_trial,
    simulation_metrics,
)
from sts_pipeline.dynamics.invdyn import modelled_force_torques
from sts_pipeline.errors import InputError, SimulationError
from sts_pipeline.io.layout import summary_path
from sts_pipeline.io.torques import read_torque_reference, reference_routes
from sts_pipeline.io.trial import in_window
from sts_pipeline.kinematics.windows import chair_force_of
from sts_pipeline.methods import Method, simulate_method
from sts_pipeline.model.joints import JOINT_NAMES, SCHULTZ_STRENGTH_NM_PER_SIDE
from sts_pipeline.settings import add_options, from_args
from sts_pipeline.stages.options import add_verdict_arguments, verdict_limits
from sts_pipeline.stages.simulation_inputs import (
    add_controller_arguments,
    add_integration_arguments,
    add_qp_arguments,
    add_trial_arguments,
    integrator_settings,
    osc_settings,
    qp_settings,
    read_inputs,
    simulated_window,
)
from sts_pipeline.verdict import ground_metrics, judge

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    io = parser.add_argument_group("inputs and output")
    add_trial_arguments(io)
    io.add_argument(
        "--invdyn",
        type=Path,
        default=None,
        help="invdyn/{subject}/{trial}.parquet for e2/e3 (default: e2 from the "
        "model's inverse dynamics of the reference, e3 skipped)",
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
    add_controller_arguments(c)
    add_options(c, SimulationSettings, only=("controller",))
    c.add_argument(
        "--label",
        default=None,
        help="controller part of the output name, the run's variant (control.registry: "
        "its family and label; default: the controller's variant without limits, or with "
        "--torque-limit-scale the torque-limited one, qpweak); informational",
    )
    add_integration_arguments(parser.add_argument_group("integration (thesis 4.5.3)"))
    q = parser.add_argument_group("QP controller")
    add_qp_arguments(q)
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
    add_verdict_arguments(parser)


def settings_from_args(
    args: argparse.Namespace,
    *,
    phi1_des_rad: float,
    phi1_range: tuple[float, float] | None = None,
) -> SimulationSettings:
    """SimulationSettings from the command line (defaults: thesis)."""
    osc = osc_settings(args, phi1_des_rad=phi1_des_rad)
    qp = None
    if args.controller == "qp":
        limits = None
        if args.torque_limit_scale is not None:
            limits = tuple(
                s * SCHULTZ_STRENGTH_NM_PER_SIDE[j]
                for s, j in zip(args.torque_limit_scale, JOINT_NAMES[:3], strict=True)
            )
        angles = None
        if args.angle_limits is not None:
            a = [float(v) for v in args.angle_limits]
            lo = [-np.inf if np.isnan(a[2 * k]) else a[2 * k] for k in range(4)]
            hi = [np.inf if np.isnan(a[2 * k + 1]) else a[2 * k + 1] for k in range(4)]
            angles = tuple(zip(lo, hi, strict=True))
        qp = qp_settings(
            args, torque_limits_Nm_per_side=limits, angle_limits_rad=angles,
            phi1_range=phi1_range,
        )  # fmt: skip
    return from_args(SimulationSettings, args, osc=osc, integrator=integrator_settings(args), qp=qp)


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance

    limits = verdict_limits(args)
    trial, model, contact = read_inputs(args)
    # read once, before the simulation: a missing or unreadable file fails first
    ref_tau = None if args.invdyn is None else read_torque_reference(args.invdyn)
    window = simulated_window(args, trial, chair_force=chair_force_of(contact))
    t, q, dq, ddq = in_window(window, trial.time_s, trial.phi, trial.dphi, trial.ddphi)
    events_file = trial.events_path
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
    label = args.label or registry.default_variant(
        args.controller, torque_limited=args.torque_limit_scale is not None
    )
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
        kind = failure_kind(detail)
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
    if ref_tau is not None:
        tau_model, tau_measured = ref_tau.model, ref_tau.measured
        e2_source, e3_reason = ref_tau.e2_source, ref_tau.e3_skip_reason
    else:
        tau_model = (t, modelled_force_torques(model, contact, q, dq, ddq))
        e2_source = "inverse dynamics of the reference with the modelled chair force (this stage)"
    metrics = None
    if result is not None:
        metrics = simulation_metrics(
            result, tau_model_ref=tau_model, tau_measured_ref=tau_measured,
            e2_source=e2_source, e3_skip_reason=e3_reason,
        )  # fmt: skip
        metrics.update(reference_routes(ref_tau))
        metrics.update(
            ground_metrics(
                result.ground, model=model, phi1_rad=float(q[0, 0]), limits=limits,
                reference=reference_ground(model, contact, result),
            )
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
        "method": run_method(args, settings, label).to_json_dict(),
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
        "window_start_reason": window.start_reason,
        "window_chair_force": window.chair_force,
        "settings": _settings_json(settings),
        "reference": {
            "lowpass_hz": args.lowpass_hz,
            "phi1_des_rad": settings.osc.phi1_des_rad,
            "initial_state": {"q_rad": q[0], "dq_rad_s": dq[0]},
        },
    }
    verdict = judge(
        metrics, limits=limits, body_mass_kg=model.total_mass_kg,
        failure=None if failure is None else summary["message"],
    )  # fmt: skip
    summary.update(verdict.to_json_dict())
    summary["verdict_limits"] = limits.to_json_dict()
    if failure is not None:
        summary["failure_time_s"] = failure["time_s"]
        summary["failure"] = failure
        summary["partial"] = True
    table = result_table(result) if result is not None else empty_table()
    out = Path(args.out)
    inputs = [
        p
        for p in (args.sagittal, events_file, args.model, args.contact, args.invdyn)
        if p is not None
    ]
    summary["provenance"] = provenance(inputs)
    with AtomicGroup() as group:
        table.to_parquet(group.path(out), index=False)
        group.path(summary_path(out)).write_text(dumps_json(summary))
    if failure is not None:
        log.info("wrote %s: %s; partial trajectory of %d samples", out, summary["message"],
                 len(table))  # fmt: skip
        return
    log.info(
        "wrote %s (%d samples, %.3f s wall, head error max %.2f mm, joint-angle error max "
        "%.2f deg): %s%s",
        out, len(table), tr.wall_time_s, 1e3 * metrics["head_pos_err_max_m"],
        np.rad2deg(max(v for v in metrics["joint_angle_err_max_rad"].values() if v is not None)),
        verdict.verdict, "".join(f"; {r}" for r in verdict.reasons),
    )  # fmt: skip


def run_method(args: argparse.Namespace, settings: SimulationSettings, label: str) -> Method:
    """What the run is (``methods.simulate_method``): variant = the label; the knee's
    torque-limit scale of a torque-limited QP and the knee's lower angle limit of an
    angle-limited one (None where the knee is not bounded)."""
    knee_strength = knee_min_rad = None
    if settings.qp is not None:
        if args.torque_limit_scale is not None and np.isfinite(args.torque_limit_scale[1]):
            knee_strength = float(args.torque_limit_scale[1])
        if settings.qp.angle_limits_rad is not None:
            lo = settings.qp.angle_limits_rad[2][0]  # (toe, ankle, knee, hip) joint angles
            knee_min_rad = float(lo) if np.isfinite(lo) else None
    return simulate_method(
        settings.osc.approach, settings.osc.posture, label, controller=args.controller,
        knee_strength=knee_strength, knee_min_rad=knee_min_rad,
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
