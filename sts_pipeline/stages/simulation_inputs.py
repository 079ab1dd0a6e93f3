"""Options and inputs shared by the stages that simulate a trial (``sts simulate``, ``sts
whatif``); not a stage (no stage imports another stage).

The option groups are added to a caller's argument group; ``osc_settings``,
``integrator_settings`` and ``qp_settings`` turn the parsed options into the frozen settings
of ``control.simulate``; ``read_inputs`` reads (``io.trial``) and smooths the trial and
``simulated_window`` picks the simulated window from its events (docs/osc.md).
"""

from __future__ import annotations

import argparse
import logging
from dataclasses import replace
from pathlib import Path

from sts_pipeline.control import registry
from sts_pipeline.control.integrate import IntegratorSettings
from sts_pipeline.control.osc import OscSettings
from sts_pipeline.control.qp import BACKENDS, QpSettings
from sts_pipeline.errors import InputError
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.trial import Trial, need_rise, read_trial, smoothed, trial_window
from sts_pipeline.kinematics.windows import WINDOW_POST_S, WINDOW_PRE_S, SimulationWindow
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.signal import add_lowpass_argument, joint_samples

log = logging.getLogger(__name__)


def add_trial_arguments(group) -> None:
    """--sagittal, --model, --contact, --lowpass-hz, --events."""
    group.add_argument(
        "--sagittal",
        required=True,
        type=Path,
        help="sagittal/{subject}/{trial}.parquet (phi1..phi4 [+ rates, accelerations])",
    )
    group.add_argument("--model", required=True, type=Path, help="model/{subject}.json")
    group.add_argument(
        "--contact",
        type=Path,
        default=None,
        help="contact/{subject}/gaussian.json; omitted: no chair force (Q = 0)",
    )
    add_lowpass_argument(
        group, what="the task reference is built (as invdyn does, so e2/e3 compare one bandwidth)"
    )
    group.add_argument(
        "--events",
        type=Path,
        default=None,
        help="the trial's events JSON (rises, selected_rise; default: the .events.json beside "
        "--sagittal, the whole trial when absent) for the simulated window",
    )


def add_controller_arguments(group) -> None:
    """Approach, posture pseudo-inverse, gains, posture target, task pseudo-inverse."""
    group.add_argument(
        "--approach",
        choices=registry.names("approach"),
        default="one",
        help="one: x, y, phi4 (eq. 5.2); two: y, phi4 (eq. 5.3); triple: fixed foot",
    )
    group.add_argument(
        "--posture",
        choices=registry.names("posture"),
        default="inertia",
        help="posture pseudo-inverse: none, inertia (4.31), moore_penrose (4.32), general (4.33)",
    )
    group.add_argument(
        "--k",
        type=float,
        nargs="+",
        default=None,
        help="task position gains K_t, one per task coordinate [1/s^2] (default: Table 5.1 "
        "50 50 50 for approaches one and triple, Table 5.2 30 50 for two; workflow: config "
        "simulate.gains.<approach>.k_task_1_s2)",
    )
    group.add_argument(
        "--xi",
        type=float,
        nargs="+",
        default=None,
        help="task velocity gains Xi_t [1/s] (default: Table 5.1 20 20 20, Table 5.2 15 20; "
        "workflow: config simulate.gains.<approach>.xi_task_1_s)",
    )
    group.add_argument(
        "--k-posture",
        type=float,
        default=None,
        help="posture gain k_posture of eq. 4.30 [1/s^2] (default: Table 5.1 100, Table 5.2 "
        "150; 0 for the triple pendulum; workflow: simulate.gains.<approach>.k_posture_1_s2)",
    )
    group.add_argument(
        "--xi-posture",
        type=float,
        default=None,
        help="posture gain xi_posture of eq. 4.30 [1/s] (default: Table 5.1 70, Table 5.2 "
        "140; 0 for the triple pendulum; workflow: simulate.gains.<approach>.xi_posture_1_s)",
    )
    group.add_argument(
        "--general-inverse",
        type=float,
        nargs=4,
        default=None,
        help="general posture pseudo-inverse of eq. 4.33 (default: thesis 1 -0.1 0.1 0 for "
        "approach one, 1 -0.3 0.1 0 for two; workflow: simulate.gains.<approach>."
        "general_inverse)",
    )
    group.add_argument(
        "--phi1-des-rad",
        type=float,
        default=None,
        help="posture target foot angle phi1_des of eq. 4.30 [rad] (default: the last sample "
        "of the simulated window; workflow: simulate.phi1_des_rad)",
    )
    group.add_argument(
        "--task-inverse",
        choices=("inertia", "weighted"),
        default="inertia",
        help="task pseudo-inverse: inertia (4.28) or weighted (4.29)",
    )
    group.add_argument(
        "--task-weights",
        type=float,
        nargs=4,
        default=None,
        help="diagonal of W for --task-inverse weighted (default: identity)",
    )


def add_integration_arguments(group) -> None:
    """Simulated span and window, RK45 tolerances, output grid, divergence limit, --fast."""
    group.add_argument(
        "--t-end-s",
        type=float,
        default=7.0,
        help="longest simulated duration from the window start, capped by the trial "
        "(default %(default)s s)",
    )
    group.add_argument(
        "--window",
        choices=("auto", "whole"),
        default="auto",
        help="auto: the whole trial when its selected rise is the only rise in 0..t_end, "
        "else a window around the selected rise (docs/osc.md); whole: from the first "
        "sample; both start at seat-off (and end by seat-on) without --contact: no force "
        "holds the seated body then",
    )
    group.add_argument(
        "--window-pre-s",
        type=float,
        default=WINDOW_PRE_S,
        help="window start before the selected rise's start_s (default %(default)s s; also "
        "capped by the trial start and the end of the previous sit-down)",
    )
    group.add_argument(
        "--window-post-s",
        type=float,
        default=WINDOW_POST_S,
        help="window end after the selected rise's standing_s (default %(default)s s; also "
        "capped by --t-end-s, the next rise and the onset of the next sit-down)",
    )
    group.add_argument(
        "--rtol", type=float, default=1e-5, help="RK45 relative tolerance (default %(default)s)"
    )
    group.add_argument(
        "--atol", type=float, default=1e-9, help="RK45 absolute tolerance (default %(default)s)"
    )
    group.add_argument(
        "--dt-out-s", type=float, default=1e-3, help="output grid (default %(default)s s)"
    )
    group.add_argument(
        "--max-rate-rad-s",
        type=float,
        default=50.0,
        help="a link rate beyond this is divergence (default %(default)s rad/s)",
    )
    group.add_argument(
        "--fast",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="numba fast paths: the analytic closed loop, and the plant of the QP's "
        "zero-order-hold intervals (same steps as scipy's RK45)",
    )


def add_qp_arguments(group) -> None:
    """--qp-backend, --control-rate-hz, --foot-angle-margin-rad, --angle-horizon-s,
    --cop-limits-m, --cop-min-load-bw."""
    group.add_argument(
        "--qp-backend",
        choices=BACKENDS,
        default=BACKENDS[0],
        help="how each control step's QP is solved: clarabel = closed-form KKT when no bound "
        "is active, else Clarabel's own API with the data updated in place (default); cvxpy "
        "= the cvxpy definition of the same problem (reference, ~30x slower); same result "
        "to solver tolerance (docs/osc.md)",
    )
    group.add_argument(
        "--control-rate-hz",
        type=float,
        default=1000.0,
        help="zero-order-hold control rate (default %(default)s Hz)",
    )
    group.add_argument(
        "--foot-angle-margin-rad",
        type=float,
        default=0.035,
        help="with torque or COP limits and no --angle-limits, keep the toe angle phi1 within its "
        "measured range +- this margin (the foot stays on the floor; without it a bounded "
        "ankle lets the light foot link spin); negative: off (default %(default)s rad)",
    )
    group.add_argument(
        "--angle-horizon-s",
        type=float,
        default=0.05,
        help="look-ahead of the angle limits (default %(default)s s)",
    )
    group.add_argument(
        "--cop-limits-m",
        type=float,
        nargs=2,
        default=None,
        metavar=("LO", "HI"),
        help="balance constraint: keep the feet's centre of pressure x within [LO, HI] m in "
        "K0 (toe joint at 0, x anterior; the JSON's feet_COPx_m frame), e.g. heel and toe "
        "ends of the foot; approaches one and two; default: none (docs/osc.md)",
    )
    group.add_argument(
        "--cop-min-load-bw",
        type=float,
        default=QpSettings.cop_min_load_bw,
        help="the COP limits apply while the feet carry at least this fraction of body "
        "weight (seated, the chair carries the balance; 0: always; default %(default)s)",
    )


def osc_settings(args: argparse.Namespace, *, phi1_des_rad: float) -> OscSettings:
    """OscSettings from the controller options (defaults: thesis Tables 5.1, 5.2).

    ``phi1_des_rad``: the posture target when --phi1-des-rad is not given.
    """
    posture = "none" if args.approach == "triple" else args.posture
    if args.approach == "triple" and args.posture != "none":
        log.info("triple pendulum: no posture control (posture 'none')")
    return OscSettings.thesis_defaults(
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


def integrator_settings(args: argparse.Namespace) -> IntegratorSettings:
    """IntegratorSettings from the integration options."""
    return IntegratorSettings(
        rtol=args.rtol, atol=args.atol, dt_out_s=args.dt_out_s, max_rate_rad_s=args.max_rate_rad_s
    )


def qp_settings(
    args: argparse.Namespace,
    *,
    torque_limits_Nm_per_side: tuple[float, float, float] | None,
    angle_limits_rad: tuple[tuple[float, float], ...] | None,
    phi1_range: tuple[float, float] | None,
) -> QpSettings:
    """QpSettings from the QP options and the bounds the calling stage chose.

    With torque or COP limits and no angle limits the toe angle phi1 is kept within its
    measured range ``phi1_range`` +- --foot-angle-margin-rad (the foot stays on the floor).
    """
    angles = angle_limits_rad
    cop = None if args.cop_limits_m is None else tuple(float(v) for v in args.cop_limits_m)
    if cop is not None and args.approach == "triple":
        raise InputError(None, "--cop-limits-m needs the four-link model (approach one or "
                         "two): the triple pendulum's foot torque is not a QP unknown")  # fmt: skip
    if cop is not None and not cop[0] < cop[1]:
        raise InputError(None, f"--cop-limits-m must be LO < HI, got {cop[0]:g} {cop[1]:g}")
    m = args.foot_angle_margin_rad
    bounded = torque_limits_Nm_per_side is not None or cop is not None
    if angles is None and bounded and m >= 0 and phi1_range:
        inf = float("inf")
        angles = ((phi1_range[0] - m, phi1_range[1] + m),) + ((-inf, inf),) * 3
    return QpSettings(
        control_rate_hz=args.control_rate_hz,
        torque_limits_Nm_per_side=torque_limits_Nm_per_side,
        angle_limits_rad=angles,
        angle_horizon_s=args.angle_horizon_s,
        cop_limits_m=cop,
        cop_min_load_bw=args.cop_min_load_bw,
        backend=args.qp_backend,
    )


def read_inputs(args: argparse.Namespace) -> tuple[Trial, FourLinkModel, object | None]:
    """(trial, model, contact) of --sagittal (+ --events), --model, --contact.

    The trial is ``io.trial.read_trial``'s (its events optional without --events: then the
    whole trial is simulated from its first sample), its angles low-passed like the invdyn
    stage (--lowpass-hz, ``io.trial.smoothed``) with their rates re-derived; 0 keeps the
    sagittal table's own rates and accelerations (splines when absent).
    """
    from sts_pipeline.io.model_files import read_gaussian_contact, read_model

    trial = read_trial(args.sagittal, events=args.events, events_optional=True)
    if trial.events_path is None:
        log.warning("no events file %s: simulating from the first sample",
                    events_path(args.sagittal))  # fmt: skip
    else:
        need_rise(trial)
    # the invdyn stage's smoothing, so the reference and e2/e3 share one bandwidth
    trial = smoothed(trial, args.lowpass_hz)
    _, dq, ddq = joint_samples(trial.time_s, trial.phi, trial.dphi, trial.ddphi)
    trial = replace(trial, dphi=dq, ddphi=ddq)
    model = read_model(args.model)
    contact = None
    if args.contact is not None:
        contact = read_gaussian_contact(args.contact)
        if contact.geometry is None and model.contact_geometry is None:
            raise InputError(args.contact, "no contact_geometry in the contact or model file")
    return trial, model, contact


def simulated_window(
    args: argparse.Namespace, trial: Trial, *, chair_force: str
) -> SimulationWindow:
    """The simulated window from the trial's events (contracts "sagittal"), or the whole
    trial, cut to its supported phase: without a chair force (``chair_force`` "none") from
    the selected rise's seat-off (``kinematics.windows.supported_window``)."""
    window = trial_window(
        trial, chair_force=chair_force, t_end_s=args.t_end_s, pre_s=args.window_pre_s,
        post_s=args.window_post_s, whole=args.window == "whole",
    )  # fmt: skip
    if window.start_reason == "no_seat_off_event_unchecked":
        log.warning("no chair force and no seat-off event: the window %.3f..%.3f s may hold a "
                    "seated phase no force supports", window.start_s, window.end_s)  # fmt: skip
    return window
