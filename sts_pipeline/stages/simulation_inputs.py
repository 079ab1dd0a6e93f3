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

from sts_pipeline.control.settings import (
    IntegratorSettings,
    LimitOptions,
    OscSettings,
    QpSettings,
    SimulationSettings,
    WindowOptions,
)
from sts_pipeline.errors import InputError
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.trial import Trial, need_rise, read_trial, smoothed, trial_window
from sts_pipeline.kinematics.windows import SimulationWindow
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.settings import add_options, from_args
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
    """Approach, posture pseudo-inverse, gains, posture target, task pseudo-inverse
    (``OscSettings``' declared fields)."""
    add_options(group, OscSettings)


def add_integration_arguments(group) -> None:
    """Simulated span and window, RK45 tolerances, output grid, divergence limit, --fast."""
    add_options(group, SimulationSettings, only=("t_end_s",))
    group.add_argument(
        "--window",
        choices=("auto", "whole"),
        default="auto",
        help="auto: the whole trial when its selected rise is the only rise in 0..t_end, "
        "else a window around the selected rise (docs/osc.md); whole: from the first "
        "sample; both start at seat-off (and end by seat-on) without --contact: no force "
        "holds the seated body then",
    )
    add_options(group, WindowOptions)
    add_options(group, IntegratorSettings)
    add_options(group, SimulationSettings, only=("fast",))


def add_qp_arguments(group) -> None:
    """``QpSettings``' declared fields (--qp-backend, --control-rate-hz first) and
    --foot-angle-margin-rad."""
    first = ("backend", "control_rate_hz")
    add_options(group, QpSettings, only=first)
    add_options(group, LimitOptions, only=("foot_angle_margin_rad",))
    add_options(group, QpSettings, exclude=first)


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
    return from_args(IntegratorSettings, args)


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
    return from_args(
        QpSettings, args, torque_limits_Nm_per_side=torque_limits_Nm_per_side,
        angle_limits_rad=angles, cop_limits_m=cop,
    )  # fmt: skip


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
