"""Bezier dynamic-optimisation baseline (Norman-Gerum's method as adapted in thesis 6.2).

Reads
  --sagittal  results/sagittal/S/T.parquet (reference angles phi1..4, low-passed at
              --lowpass-hz with rates re-derived, as sts simulate's reference) and the
              events JSON beside it (T.events.json: the selected rise's start_s and
              standing_s time the sitting / motion / standing parts)
  --model     results/model/S.json (FourLinkModel.from_json)
  --contact   results/contact/S/gaussian.json (optional): chair force on the thigh
              while seated through the Gaussian contact law (the buttocks model of
              Norman-Gerum's method); included whenever given, --no-chair drops it
  --invdyn    results/invdyn/S/T.parquet (optional): reference torques for the
              e2 (modelled chair force) and e3 (measured chair force) errors

Writes
  --out       results/baseline/S/T.parquet: time_s, the control curves
              hip_x_rel_ankle_m, hip_y_rel_ankle_m, hat_phi_rad (+ their rates and
              accelerations), phi{i}_rad, dphi{i}_rad_s, ddphi{i}_rad_s2, Gamma{i}_Nm,
              tau_{hip,knee,ankle,toe}_Nm_per_side, chair_Fbx_N, chair_Fby_N
  and T.json beside it: the method block, cost history per degree-elevation
  iteration, nit and nfev per iteration and in total, final cost, wall time,
  success / status / message, which round and criterion stopped the rounds (stop),
  the reference's low-pass bandwidth, and the errors
  against the reference angles and torques (same keys and bandwidth as simulate).

Method (thesis 6.1-6.2, eq. 6.1-6.10): the foot is fixed (phi1 held at its
seated value, so the ankle height a = a0 and error_l of eq. 6.10 is zero); the
controls are the hip position X, Y relative to the ankle and the HAT angle phi4,
each a composite Bezier curve of (time, value) control points with a flat
sitting part, a motion part and a flat standing part timed by the measured rise.
phi2, phi3 follow from X, Y by closed-form two-link inverse kinematics; torques
from the model core's vectorised inverse dynamics. SLSQP (or trust-constr)
minimises cost_torque (eq. 6.3) + cost_error (eq. 6.8 with the reach condition
|(X, Y)| <= l2 + l3 for eq. 6.9) over the free control points, with the time
ordering of eq. 6.5 as inequalities, the hip height bounded above by its final
value and below by its seated value; then every motion curve is degree-elevated
(eq. 6.6-6.7) and re-optimised until the cost stops decreasing
(``baseline.solver.STOP_RULE``; a round ending on SLSQP's iteration limit is no
failure, a run fails only without a usable optimum). See docs/baseline.md.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from sts_pipeline.baseline.run import (
    document,
    evaluate,
    result_table,
    run_baseline,
    trial_reference,
)
from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.errors import InputError
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance
from sts_pipeline.io.layout import events_path, summary_path
from sts_pipeline.io.torques import read_torque_reference
from sts_pipeline.io.trial import read_trial
from sts_pipeline.kinematics.windows import chair_force_of
from sts_pipeline.settings import add_options, from_args
from sts_pipeline.signal import add_lowpass_argument
from sts_pipeline.stages.options import add_verdict_arguments, verdict_limits

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sagittal", type=Path, required=True, help="sagittal parquet (+ .events.json beside it)"
    )
    parser.add_argument("--model", type=Path, required=True, help="subject model JSON")
    parser.add_argument("--contact", type=Path, help="gaussian.json: chair force while seated")
    parser.add_argument("--invdyn", type=Path, help="invdyn parquet: reference torques for e2/e3")
    parser.add_argument(
        "--out", type=Path, required=True, help="output parquet (JSON written beside)"
    )
    first = ("max_iterations", "tol", "init", "method", "maxiter", "maxfev", "ftol", "grid_hz")
    add_options(parser, BaselineSettings, only=first)
    parser.add_argument("--no-chair", action="store_true", help="ignore --contact (no chair force)")
    add_options(parser, BaselineSettings, exclude=first)
    add_lowpass_argument(parser, what="the baseline's errors are measured against them")
    add_verdict_arguments(parser)


def _settings(args: argparse.Namespace) -> BaselineSettings:
    return from_args(BaselineSettings, args, use_chair=not args.no_chair)


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.model_files import read_model

    settings = _settings(args)
    limits = verdict_limits(args)
    model = read_model(args.model)
    contact = None
    if args.contact is not None:
        from sts_pipeline.io.model_files import read_gaussian_contact

        contact = read_gaussian_contact(args.contact)
    elif settings.use_chair:
        log.warning("no --contact given: the baseline runs without a chair force")
    chair = chair_force_of(contact if settings.use_chair else None)
    trial = read_trial(args.sagittal)
    reference = trial_reference(trial, chair_force=chair, lowpass_hz=args.lowpass_hz)
    window = reference.window
    log.info("window %.3f..%.3f s (%s): %s", window["start_s"], window["end_s"],
             window["start_reason"], window["reason"])  # fmt: skip
    try:
        result = run_baseline(model=model, reference=reference, contact=contact, settings=settings)
    except ValueError as exc:
        raise InputError(args.sagittal, str(exc)) from None
    torques = read_torque_reference(args.invdyn) if args.invdyn is not None else None
    metric, ground, verdict = evaluate(
        result, model, limits, reference=reference, contact=contact, torques=torques
    )
    data = document(
        result, metric, verdict, limits, reference=reference, with_contact=contact is not None
    )
    inputs = [p for p in (args.sagittal, args.model, args.contact, args.invdyn) if p is not None]
    inputs.append(events_path(args.sagittal))
    data["provenance"] = provenance(inputs)
    out = Path(args.out)
    with AtomicGroup() as group:
        result_table(result, ground).to_parquet(group.path(out), index=False)
        group.path(summary_path(out)).write_text(dumps_json(data))
    log.info("baseline verdict: %s%s", verdict.verdict, "".join(f"; {r}" for r in verdict.reasons))
    opt = result.optimisation
    log.info(
        "baseline: %s; cost %.6g -> %.6g in %d rounds, %.2f s wall, %.2f s CPU -> %s",
        "success" if opt.success else "failed",
        opt.cost_history[0],
        opt.cost,
        len(opt.iterations),
        opt.wall_time_s,
        opt.cpu_time_s,
        out,
    )
