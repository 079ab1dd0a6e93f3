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
from pathlib import Path

import numpy as np

from sts_pipeline.control import registry
from sts_pipeline.control.settings import LimitOptions, SimulationSettings
from sts_pipeline.control.trial import simulate_window
from sts_pipeline.errors import InputError, SimulationError
from sts_pipeline.io.layout import summary_path
from sts_pipeline.io.torques import read_torque_reference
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
    add_options(q, LimitOptions, only=("torque_limit_scale", "angle_limits"))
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
    method = run_method(args, settings)
    log.info(
        "simulate %s: approach %s, posture %s, controller %s (%s)",
        args.sagittal, settings.osc.approach, settings.osc.posture, args.controller, method.variant,
    )  # fmt: skip
    try:
        sim = simulate_window(
            model=model, contact=contact, t=t, q=q, dq=dq, ddq=ddq, settings=settings,
            window=window, method=method.to_json_dict(), limits=limits, ref_tau=ref_tau,
            lowpass_hz=args.lowpass_hz, record_failure=args.record_failure, log=log,
        )  # fmt: skip
    except SimulationError as exc:  # the error names the trial
        raise exc.naming(args.sagittal) from None
    table = sim.table()
    out = Path(args.out)
    inputs = [
        *filter(None, (args.sagittal, trial.events_path, args.model, args.contact, args.invdyn))
    ]
    summary = {**sim.to_json_dict(), "provenance": provenance(inputs)}
    with AtomicGroup() as group:
        table.to_parquet(group.path(out), index=False)
        group.path(summary_path(out)).write_text(dumps_json(summary))
    if sim.failure is not None:
        log.info("wrote %s: %s; partial trajectory of %d samples", out, summary["message"],
                 len(table))  # fmt: skip
        return
    metrics, verdict = sim.metrics, sim.verdict
    log.info(
        "wrote %s (%d samples, %.3f s wall, head error max %.2f mm, joint-angle error max "
        "%.2f deg): %s%s",
        out, len(table), summary["wall_time_s"], 1e3 * metrics["head_pos_err_max_m"],
        np.rad2deg(max(v for v in metrics["joint_angle_err_max_rad"].values() if v is not None)),
        verdict.verdict, "".join(f"; {r}" for r in verdict.reasons),
    )  # fmt: skip


def run_method(args: argparse.Namespace, settings: SimulationSettings) -> Method:
    """What the run is (``methods.simulate_method``): variant = --label (default: the
    controller's variant, torque-limited with --torque-limit-scale); the knee's
    torque-limit scale of a torque-limited QP and the knee's lower angle limit of an
    angle-limited one (None where the knee is not bounded)."""
    label = args.label or registry.default_variant(
        args.controller, torque_limited=args.torque_limit_scale is not None
    )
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
