"""Stage `contact`: chair-contact laws of one subject (thesis 3.2.3-3.2.4).

Reads the subject's model (results/model/S.json: segments, b_x, b_y and the
contact geometry L, R, x_ref) and the sagittal tables of the trials to average
(results/sagittal/S/T.parquet, each with T.events.json beside it). For every
trial with a chair plate it takes the measured chair reaction on the body
(chair_Fx_N, chair_Fy_N = F_bx, F_by acting at the thigh points b_x, b_y from the
hip), the stretch ratio lambda and displacement ratio eta from the measured link
angles (sts_pipeline.model.contact_ratios) and the COP shift between plate and
seat surface (Delta r_x = s F_x / F_y, thesis 3.2.3). It then

* low-passes the link angles (--lowpass-hz, default 3.5 Hz) before the ratios
  and their rates (the sagittal rates are unsmoothed spline derivatives);
* averages forces and ratios over trials, aligned at seat-off
  (mean_forces.parquet: mean and SD);
* fits the Gaussian sum of eq. 3.7 (MATLAB gauss5 form) to F_by(lambda) and
  F_bx(eta) until seat-off with bounded multi-start least squares
  (gaussian.json);
* fits the Kelvin-Voigt law (Mooney-Rivlin spring, clamped damper, mu1, mu2,
  c >= 0; eq. 3.4, 3.6) (kelvin_voigt.json);
* scores the thesis's own parameters (Tables 3.2-3.5) on the same data
  ("reference_thesis" in both JSONs);
* draws figures like thesis 3.11-3.12 and 3.14-3.17 (figures dir).

Trials without chair force are skipped with the reason logged and listed in
the JSON ("trials_skipped"). A subject with no chair-plate trial is an input
error (exit 2): the stage never fits a fake zero force.

The fit is deterministic: fixed starts, no randomness; the same inputs give
byte-identical JSON and parquet outputs (fit times are logged, not written).
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.contact.figures import draw_figures
from sts_pipeline.contact.settings import ContactSettings
from sts_pipeline.contact.subject import FIGURES, fit_subject, loaded_line
from sts_pipeline.contact.trials import (
    CHAIR_COLUMNS,
    RATE_COLUMNS,
    LoadedTrial,
    TrialSkipped,
    check_chair_force,
    trial_contact,
)
from sts_pipeline.errors import DataError, InputError
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.model_files import read_model
from sts_pipeline.io.trial import read_trial
from sts_pipeline.model import ContactGeometry, FourLinkModel
from sts_pipeline.settings import add_options
from sts_pipeline.signal import add_lowpass_argument

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--model", required=True, type=Path, help="subject model JSON (results/model/S.json)"
    )
    parser.add_argument(
        "--sagittal",
        required=True,
        nargs="+",
        type=Path,
        help="sagittal tables of the trials to average (T.events.json must sit beside each)",
    )
    parser.add_argument(
        "--out-dir",
        required=True,
        type=Path,
        help="writes gaussian.json, kelvin_voigt.json, mean_forces.parquet here",
    )
    parser.add_argument(
        "--figures-dir", type=Path, default=None, help="figures (default: OUT_DIR/figures)"
    )
    add_options(parser, ContactSettings, exclude=("eta_seated",))  # sts model's
    parser.add_argument("--subject", default=None, help="subject name (default: model JSON)")
    add_lowpass_argument(
        parser, what="lambda, eta and their rates are computed (the forces are not filtered)"
    )


def _load_trial(
    path: Path,
    model: FourLinkModel,
    geometry: ContactGeometry,
    *,
    body_weight_N: float,
    lowpass_hz: float,
) -> LoadedTrial:
    """Read one sagittal table and its events; ``TrialSkipped`` if it cannot contribute."""
    trial = read_trial(path, columns=RATE_COLUMNS)
    check_chair_force(trial.table, body_weight_N=body_weight_N)
    seat_off = trial.events.get("seat_off_s")
    if seat_off is None or not np.isfinite(seat_off):
        raise TrialSkipped(f"no seat-off in {trial.events_path.name}")
    start = None if trial.rise is None else float(trial.rise["start_s"])
    try:
        return trial_contact(
            trial.table,
            name=trial.name,
            seat_off_s=float(seat_off),
            rise_start_s=start,
            model=model,
            geometry=geometry,
            body_weight_N=body_weight_N,
            lowpass_hz=lowpass_hz,
        )
    except ValueError as exc:  # the low-pass is impossible on this table
        raise InputError(path, str(exc)) from None


def _has_chair_columns(path: Path) -> bool:
    import pyarrow.parquet as pq

    try:
        names = set(pq.read_schema(path).names)
    except Exception:  # unreadable: load_trial reports it properly later
        return True
    return set(CHAIR_COLUMNS) <= names


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    model_json = read_json(args.model)
    model = read_model(args.model)
    geometry = model.contact_geometry
    subject = args.subject or model_json.get("subject") or args.out_dir.name
    if geometry is None:
        if not any(_has_chair_columns(p) for p in args.sagittal):
            raise InputError(None, f"no trial of subject {subject} has a chair plate")
        raise InputError(args.model, "model has no contact_geometry (needed for lambda, eta)")
    mass = float(model_json.get("mass_kg") or model.total_mass_kg)
    W = mass * model.g_m_s2

    trials: list[LoadedTrial] = []
    skipped: list[dict[str, str]] = []
    for path in args.sagittal:
        try:
            trials.append(
                _load_trial(path, model, geometry, body_weight_N=W, lowpass_hz=args.lowpass_hz)
            )
        except TrialSkipped as exc:
            log.warning("skipping %s: %s", path, exc)
            skipped.append({"trial": path.stem, "file": str(path), "reason": str(exc)})
            continue
        log.info("%s", loaded_line(trials[-1]))
    t_fit = time.perf_counter()
    try:
        result = fit_subject(
            trials, skipped, subject=subject, body_mass_kg=mass, body_weight_N=W,
            geometry=geometry, lowpass_hz=args.lowpass_hz, n_starts=args.starts,
        )  # fmt: skip
    except DataError as exc:
        raise InputError(None, exc.message) from None
    log.info("%s; total %.2f s", result.fit_times_line(), time.perf_counter() - t_fit)

    inputs = [args.model, *args.sagittal, *(events_path(p) for p in args.sagittal)]
    documents = {"gaussian.json": result.gaussian_json(),
                 "kelvin_voigt.json": result.kelvin_voigt_json()}  # fmt: skip
    figures_dir = args.figures_dir or args.out_dir / "figures"
    prov = provenance(inputs)
    with AtomicGroup() as group:
        for name, data in documents.items():
            group.path(args.out_dir / name).write_text(dumps_json({**data, "provenance": prov}))
        pd.DataFrame(result.fits.mean.columns()).to_parquet(
            group.path(args.out_dir / "mean_forces.parquet"), index=False
        )
        fig_paths = {key: group.path(figures_dir / f"{key}.png") for key in FIGURES}
        draw_figures(result.fits, fig_paths, subject=subject)
    log.info("%s; %.2f s", result.summary_line(), time.perf_counter() - t0)
