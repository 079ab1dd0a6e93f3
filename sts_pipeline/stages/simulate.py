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
torque and joint-angle limits, zero-order hold at --control-rate-hz). The gains
(--k, --xi, --k-posture, --xi-posture) and the general pseudo-inverse (--general-inverse)
default to thesis Table 5.1 (approach one, triple pendulum) and Table 5.2 (approach two),
the posture target (--phi1-des-rad) to the trial's last foot angle; the workflow passes
config ``simulate.gains`` and ``simulate.phi1_des_rad`` as these options.

Writes ``--out`` (parquet: time_s, phi{i}_rad, dphi{i}_rad_s, ddphi{i}_rad_s2,
phi{i}_ref_rad, head_x_m, head_y_m, head_phi_rad and their ``_des`` columns,
Gamma{i}_Nm, tau_{hip,knee,ankle,toe}_Nm_per_side, chair_Fbx_N, chair_Fby_N, and the
floor reaction the simulated motion implies: feet_Fx_N, feet_Fy_N, feet_Mz_Nm, feet_COPx_m)
and a JSON beside it (same name, .json): success/status/message, the plausibility
verdict (verdict, verdict_reasons, verdict_limits; --verdict-* options), metrics against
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
import pandas as pd

from sts_pipeline.control.integrate import IntegratorSettings
from sts_pipeline.control.osc import APPROACHES, POSTURES, THESIS_GAINS, OscSettings
from sts_pipeline.control.reference import (
    WINDOW_POST_S,
    WINDOW_PRE_S,
    SimulationWindow,
    joint_samples,
    simulation_window,
)
from sts_pipeline.control.simulate import (
    SimulationResult,
    SimulationSettings,
    empty_table,
    failure_kind,
    partial_simulation,
    reference_ground,
    result_table,
    simulate_trial,
    simulation_metrics,
)
from sts_pipeline.dynamics.invdyn import modelled_force_torques
from sts_pipeline.errors import InputError, SimulationError, check_options
from sts_pipeline.io.layout import events_path, summary_path
from sts_pipeline.io.torques import read_torque_reference
from sts_pipeline.methods import Method, simulate_method
from sts_pipeline.model.joints import JOINT_NAMES, SCHULTZ_STRENGTH_NM_PER_SIDE
from sts_pipeline.signal import add_lowpass_argument
from sts_pipeline.stages.options import add_verdict_arguments, verdict_limits
from sts_pipeline.verdict import ground_metrics, judge

log = logging.getLogger(__name__)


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
    add_lowpass_argument(
        io, what="the task reference is built (as invdyn does, so e2/e3 compare one bandwidth)"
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
        help="task position gains K_t, one per task coordinate [1/s^2] (default: Table 5.1 "
        "50 50 50 for approaches one and triple, Table 5.2 30 50 for two; workflow: config "
        "simulate.gains.<approach>.k_task_1_s2)",
    )
    c.add_argument(
        "--xi",
        type=float,
        nargs="+",
        default=None,
        help="task velocity gains Xi_t [1/s] (default: Table 5.1 20 20 20, Table 5.2 15 20; "
        "workflow: config simulate.gains.<approach>.xi_task_1_s)",
    )
    c.add_argument(
        "--k-posture",
        type=float,
        default=None,
        help="posture gain k_posture of eq. 4.30 [1/s^2] (default: Table 5.1 100, Table 5.2 "
        "150; 0 for the triple pendulum; workflow: simulate.gains.<approach>.k_posture_1_s2)",
    )
    c.add_argument(
        "--xi-posture",
        type=float,
        default=None,
        help="posture gain xi_posture of eq. 4.30 [1/s] (default: Table 5.1 70, Table 5.2 "
        "140; 0 for the triple pendulum; workflow: simulate.gains.<approach>.xi_posture_1_s)",
    )
    c.add_argument(
        "--general-inverse",
        type=float,
        nargs=4,
        default=None,
        help="general posture pseudo-inverse of eq. 4.33 (default: thesis 1 -0.1 0.1 0 for "
        "approach one, 1 -0.3 0.1 0 for two; workflow: simulate.gains.<approach>."
        "general_inverse)",
    )
    c.add_argument(
        "--phi1-des-rad",
        type=float,
        default=None,
        help="posture target foot angle phi1_des of eq. 4.30 [rad] (default: the last sample "
        "of the simulated window; workflow: simulate.phi1_des_rad)",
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
    add_verdict_arguments(parser)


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
                for s, j in zip(args.torque_limit_scale, JOINT_NAMES[:3], strict=True)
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


def _window(args, sag: pd.DataFrame, t: np.ndarray) -> tuple[SimulationWindow, Path | None]:
    """The simulated window from the events JSON (contracts "sagittal"), or the whole trial.

    Returns the window and the events file it was read from (None when none was read).
    """
    from sts_pipeline.io.files import read_json

    events_file = Path(args.events) if args.events is not None else events_path(args.sagittal)
    rises = selected = None
    read = None
    if args.window == "auto":
        if args.events is None and not events_file.is_file():
            log.warning("no events file %s: simulating from the first sample", events_file)
        else:
            events = read_json(events_file)
            read = events_file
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
    return window, read


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_parquet

    check_options(
        args,
        positive=("t_end_s", "rtol", "atol", "dt_out_s", "max_rate_rad_s", "control_rate_hz"),
        non_negative=("lowpass_hz", "window_pre_s", "window_post_s", "angle_horizon_s",
                      "torque_limit_scale"),
    )  # fmt: skip
    limits = verdict_limits(args)
    sag, t_all, q_all, dq_all, ddq_all, model, contact = _read_inputs(args)
    if args.invdyn is not None:  # a missing or unreadable file fails before the simulation
        read_parquet(args.invdyn, columns=["time_s"])
    window, events_file = _window(args, sag, t_all)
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
    if args.invdyn is not None:
        ref_tau = read_torque_reference(args.invdyn)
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
