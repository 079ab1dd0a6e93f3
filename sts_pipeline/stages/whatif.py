"""Knee-strength what-if sweep of one trial (thesis 5.1), one QP run per strength.

Reads what ``sts simulate`` reads (``--sagittal``, ``--events``, ``--model``,
``--contact``; the same reference, window, gains and integration options) and runs the
QP controller (strict task/posture priority, approach and posture pseudo-inverse as
given, default one / inertia) once per entry of ``--knee-strengths``: the knee torque
bounded by that fraction of Schultz et al.'s 160 N m per side, the hip by
``--hip-strength`` x 126 N m, the ankle free, the foot kept on the floor as in
``sts simulate`` (--foot-angle-margin-rad); the fast QP backend by default.

Writes ``--out`` (parquet, one row per strength: knee_strength,
knee_limit_Nm_per_side, success, stands, head_lag_max_m, head_height_end_error_m,
peak_knee_torque_Nm_per_side, n_bound_active, n_level1, failure_time_s, message,
wall_time_s) and a JSON beside it (the strengths, the stand tolerance, ``consistency``:
whether the outcomes follow the strength, check by check, each failed check also a warning;
the settings, the trial window, the wall time, provenance). "stands": the run reached its
end and the head ended at most --stand-tolerance-m below its desired final height; a
diverging run, or one with a non-finite outcome, is a row with success false and the reason
in ``message``, not an error (docs/osc.md, "Knee-strength sweep").
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from sts_pipeline.control.qp_whatif import WhatIfOutcome, what_if_sweep
from sts_pipeline.control.settings import SimulationSettings, WhatIfSettings
from sts_pipeline.errors import InputError
from sts_pipeline.io.layout import summary_path
from sts_pipeline.io.trial import in_window
from sts_pipeline.kinematics.windows import chair_force_of
from sts_pipeline.model.joints import SCHULTZ_STRENGTH_NM_PER_SIDE
from sts_pipeline.settings import add_options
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
        "--out",
        required=True,
        type=Path,
        help="output parquet (one row per strength); the JSON summary is written beside it",
    )
    w = parser.add_argument_group("what-if")
    add_options(w, WhatIfSettings)
    add_controller_arguments(parser.add_argument_group("controller (thesis Tables 5.1, 5.2)"))
    add_integration_arguments(parser.add_argument_group("integration (thesis 4.5.3)"))
    add_qp_arguments(parser.add_argument_group("QP controller"))


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance

    trial, model, contact = read_inputs(args)
    window = simulated_window(args, trial, chair_force=chair_force_of(contact))
    t, q, dq, ddq = in_window(window, trial.time_s, trial.phi, trial.dphi, trial.ddphi)
    events_file = trial.events_path
    hip = args.hip_strength * SCHULTZ_STRENGTH_NM_PER_SIDE["hip"]
    try:
        qp = qp_settings(
            args, torque_limits_Nm_per_side=(hip, SCHULTZ_STRENGTH_NM_PER_SIDE["knee"],
                                             float("inf")),
            angle_limits_rad=None, phi1_range=(float(q[:, 0].min()), float(q[:, 0].max())),
        )  # fmt: skip
        settings = SimulationSettings(
            osc=osc_settings(args, phi1_des_rad=float(q[-1, 0])),
            integrator=integrator_settings(args), controller="qp", fast=args.fast,
            t_end_s=args.t_end_s, qp=qp,
        )  # fmt: skip
    except ValueError as exc:  # inconsistent controller options (gain counts, weights)
        raise InputError(None, str(exc)) from None
    n = len(args.knee_strengths)
    log.info("what-if %s: %d knee strengths, QP backend %s, window %.3f..%.3f s",
             args.sagittal, n, qp.backend, window.start_s, window.end_s)  # fmt: skip
    done = []

    def progress(o: WhatIfOutcome) -> None:
        done.append(o)
        state = "stands" if o.stands else ("does not stand" if o.success else o.message)
        lag = "-" if o.head_lag_max_m is None else f"{1e3 * o.head_lag_max_m:.1f} mm"
        log.info("  %d/%d knee %.0f %% (%.1f N m): %s, head lag %s, %.2f s", len(done), n,
                 100 * o.knee_strength, o.knee_limit_Nm_per_side, state, lag,
                 o.wall_time_s)  # fmt: skip

    sweep = what_if_sweep(
        model=model, contact=contact, time_s=t, q=q, dq=dq, ddq=ddq, settings=settings,
        strengths=args.knee_strengths, hip_strength=args.hip_strength,
        stand_tolerance_m=args.stand_tolerance_m, window_s=window.to_json_dict(),
        progress=progress,
    )  # fmt: skip
    table = sweep.table()
    summary = sweep.to_json_dict()
    for name in summary["consistency"]["inconsistent"]:
        log.warning("the outcomes do not follow the knee strength: %s fails", name)
    inputs = [p for p in (args.sagittal, events_file, args.model, args.contact) if p is not None]
    summary["provenance"] = provenance(inputs)
    out = Path(args.out)
    with AtomicGroup() as group:
        table.to_parquet(group.path(out), index=False)
        group.path(summary_path(out)).write_text(dumps_json(summary))
    log.info("wrote %s: %d strengths, %d stand, %.2f s wall", out, n, summary["n_stands"],
             sweep.wall_time_s)  # fmt: skip
