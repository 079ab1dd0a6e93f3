"""Stage `moco`: OpenSim MocoTrack of a measured rise, written in simulate's file contract.

Reads the trial's sagittal table (and the events JSON beside it, for the seat-off time
recorded in the output), its ``sts invdyn`` table, the subject model JSON and a
simulate summary JSON (--window-from, e.g. the OSC run one_inertia_analytic.json) whose
``t_start_s``/``t_end_s`` give the window, so that Moco and OSC solve the same measured
rise on the same model. The problem (docs/opensim.md): the exported ``.osim`` with one
CoordinateActuator per coordinate, the measured chair force as a prescribed external
load (it is zero after seat-off), states tracking of the low-passed coordinates and
speeds plus control effort; settings --mesh-interval-s, --tolerance and the others
below, all recorded in the JSON.

Writes --out (results/simulate/S/T/moco.json) and the trajectory beside it (moco.parquet,
on Moco's mesh, trial clock): ``phi{i}_rad dphi{i}_rad_s ddphi{i}_rad_s2`` (ddphi by
differentiating the speeds), ``phi{i}_ref_rad``, ``head_{x,y}_m``, ``head_phi_rad`` and
their ``_des``, ``Gamma{i}_Nm``, ``tau_{joint}_Nm_per_side``, the chair force Moco applied
(``chair_Fbx_N chair_Fby_N``) and the floor reaction it implies (``feet_Fx_N feet_Fy_N
feet_Mz_Nm feet_COPx_m``). The JSON has the method block (family ``moco``), ``success``,
``status``, ``message``, ``nit``, ``metrics`` (simulate's keys, with the ground-reaction
verdict inputs), ``verdict``, ``verdict_reasons`` and ``verdict_limits`` (judged as
``sts simulate`` judges its runs: same reasons, same --verdict-* limits), ``wall_time_s``
and ``solver``. Without the ``opensim`` package it writes ``{"skipped": true, "reason":
...}`` and a trajectory with the columns and no rows (both files are the rule's outputs).
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json, read_parquet
from sts_pipeline.io.model_files import read_model
from sts_pipeline.io.trial import read_trial
from sts_pipeline.methods import moco_method
from sts_pipeline.opensim.export import INVDYN_COLUMNS, opensim_trial
from sts_pipeline.opensim.mapping import opensim_available
from sts_pipeline.opensim.settings import MocoSettings
from sts_pipeline.opensim.storage import window_as_written
from sts_pipeline.opensim.tracking import skipped_outcome, track_trial, tracking_outcome
from sts_pipeline.settings import add_options, from_args
from sts_pipeline.signal import add_lowpass_argument
from sts_pipeline.stages.options import add_verdict_arguments, verdict_limits

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sagittal", required=True, type=Path, help="sagittal table of the trial")
    parser.add_argument("--invdyn", required=True, type=Path, help="sts invdyn table of the trial")
    parser.add_argument("--model", required=True, type=Path, help="subject model JSON")
    parser.add_argument(
        "--window-from",
        required=True,
        type=Path,
        help="a simulate summary JSON whose t_start_s / t_end_s are the window",
    )
    parser.add_argument("--out", required=True, type=Path, help="summary JSON (parquet beside)")
    add_options(parser, MocoSettings)
    add_lowpass_argument(parser, what="the tracked coordinates (the value sts invdyn used)")
    add_verdict_arguments(parser)


def run(args: argparse.Namespace) -> None:
    limits = verdict_limits(args)
    window = read_json(args.window_from)
    try:
        t0, t1 = float(window["t_start_s"]), float(window["t_end_s"])
    except (KeyError, TypeError, ValueError):
        raise InputError(args.window_from, "no numeric t_start_s / t_end_s") from None
    sag = read_trial(args.sagittal)
    seat_off = sag.events.get("seat_off_s")
    inputs = [*sag.files(), args.invdyn, args.model, args.window_from]
    model = read_model(args.model)
    inv = read_parquet(args.invdyn, columns=INVDYN_COLUMNS)  # the reference torques
    ex = opensim_trial(model, sag, inv, lowpass_hz=args.lowpass_hz, invdyn_file=args.invdyn)
    if not (ex.time_s[0] <= t0 < t1 <= ex.time_s[-1]):
        raise InputError(args.window_from, f"window {t0}-{t1} s is not inside the trial")
    t0, t1 = window_as_written(t0, t1, ex.time_s)  # the reference .sto's clock
    method = moco_method().to_json_dict()
    if not opensim_available():
        outcome = skipped_outcome(method)
        log.info("moco skipped: %s", outcome.summary["reason"])
    else:
        settings = from_args(MocoSettings, args)
        log.info("MocoTrack %.3f-%.3f s, mesh %.3g s, tol %.0e ...",
                 t0, t1, settings.mesh_interval_s, settings.tolerance)  # fmt: skip
        res = track_trial(model, ex, t_start_s=t0, t_end_s=t1, settings=settings)
        outcome = tracking_outcome(
            model, ex, inv, res, limits=limits, settings=settings, method=method,
            window=(t0, t1), seat_off_s=seat_off, window_s=window.get("window_s"),
        )  # fmt: skip
    with AtomicGroup() as group:
        outcome.table.to_parquet(group.path(args.out.with_suffix(".parquet")), index=False)
        group.path(args.out).write_text(
            dumps_json({**outcome.summary, "provenance": provenance(inputs)})
        )
    if outcome.verdict is not None:
        v, metrics = outcome.verdict, outcome.summary["metrics"]
        log.info(
            "moco: %s in %.1f s (%d iterations), angle err max %s rad: %s%s",
            res.status,
            res.wall_time_s,
            res.nit,
            metrics["angle_err_max_rad"],
            v.verdict,
            "".join(f"; {r}" for r in v.reasons),
        )
