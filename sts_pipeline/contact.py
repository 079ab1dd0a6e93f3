"""Stage `contact`: chair-contact laws of one subject (thesis 3.2.3-3.2.4).

Reads the subject's model (results/model/S.json: segments, b_x, b_y and the
contact geometry L, R, x_ref) and the sagittal tables of the trials to average
(results/sagittal/S/T.parquet, each with T.events.json beside it). For every
trial with a chair plate it takes the measured chair reaction on the body
(chair_Fx_N, chair_Fy_N = F_bx, F_by acting at the thigh points b_x, b_y from the
hip), the stretch ratio lambda and displacement ratio eta from the measured link
angles (sts_pipeline.model.contact_geometry) and the COP shift between plate and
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
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.contact_fit import (
    CopShift,
    FitScore,
    Gauss5Fit,
    KelvinVoigtFit,
    MeanForces,
    TrialContact,
    cop_shift,
    evaluate_gauss5,
    evaluate_kelvin_voigt,
    fit_gauss5,
    fit_kelvin_voigt,
    seat_off_mean,
)
from sts_pipeline.errors import InputError, check_options
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance, read_json, read_parquet
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ

log = logging.getLogger(__name__)

ANGLE_COLUMNS = [f"phi{i}_rad" for i in range(1, 5)]
RATE_COLUMNS = [f"dphi{i}_rad_s" for i in range(1, 5)]
CHAIR_COLUMNS = ["chair_Fx_N", "chair_Fy_N"]


# ---------------------------------------------------------------------------
# pure core
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ContactFits:
    """Everything the stage computes for one subject.

    Attributes
    ----------
    mean : seat-off-aligned mean and SD
    gauss_vertical, gauss_horizontal : gauss5 fits of F_by(lambda), F_bx(eta)
    kv_vertical, kv_horizontal : Kelvin-Voigt fits
    thesis_gauss, thesis_kv : scores of the thesis's Tables 3.4-3.5 / 3.2-3.3 on our data,
        keyed "vertical", "horizontal"
    body_weight_N : m g [N]
    """

    mean: MeanForces
    gauss_vertical: Gauss5Fit
    gauss_horizontal: Gauss5Fit
    kv_vertical: KelvinVoigtFit
    kv_horizontal: KelvinVoigtFit
    thesis_gauss: dict[str, FitScore]
    thesis_kv: dict[str, FitScore]
    body_weight_N: float


def fit_contact(
    trials: list[TrialContact],
    *,
    body_weight_N: float,
    L_m: float,
    R_m: float,
    n_starts: int = 8,
) -> ContactFits:
    """Mean over trials, Gaussian and Kelvin-Voigt fits, thesis reference scores.

    Parameters
    ----------
    trials : trials with chair force (at least one)
    body_weight_N : m g [N]
    L_m, R_m : reference lengths of the damper terms F_d = c L dlambda/dt, c R deta/dt [m]
    n_starts : deterministic starts of each gauss5 fit
    """
    from sts_pipeline.model.contact_laws import THESIS_GAUSSIAN, THESIS_KELVIN_VOIGT

    mean = seat_off_mean(trials)
    m = mean.until_seat_off()
    lam, eta = mean.lambda_mean[m], mean.eta_mean[m]
    dlam, deta = mean.dlambda_mean_1_s[m], mean.deta_mean_1_s[m]
    Fx, Fy = mean.Fbx_mean_N[m], mean.Fby_mean_N[m]
    W = body_weight_N
    g_v = fit_gauss5(lam, Fy, variable="lambda", body_weight_N=W, n_starts=n_starts)
    g_h = fit_gauss5(eta, Fx, variable="eta", body_weight_N=W, n_starts=n_starts)
    kv_v = fit_kelvin_voigt(lam, dlam, Fy, variable="lambda", length_m=L_m, body_weight_N=W)
    kv_h = fit_kelvin_voigt(eta, deta, Fx, variable="eta", length_m=R_m, body_weight_N=W)
    tg, tk = THESIS_GAUSSIAN, THESIS_KELVIN_VOIGT
    thesis_gauss = {
        "vertical": evaluate_gauss5(
            lam, Fy, a=tg.vertical.a, b=tg.vertical.b, c=tg.vertical.c, body_weight_N=W
        ),
        "horizontal": evaluate_gauss5(
            eta, Fx, a=tg.horizontal.a, b=tg.horizontal.b, c=tg.horizontal.c, body_weight_N=W
        ),
    }
    thesis_kv = {
        "vertical": evaluate_kelvin_voigt(
            lam,
            dlam,
            Fy,
            mu1_N=tk.vertical.mu1_N,
            mu2_N=tk.vertical.mu2_N,
            c_N_s_m=tk.vertical.c_N_s_m,
            length_m=L_m,
            body_weight_N=W,
        ),
        "horizontal": evaluate_kelvin_voigt(
            eta,
            deta,
            Fx,
            mu1_N=tk.horizontal.mu1_N,
            mu2_N=tk.horizontal.mu2_N,
            c_N_s_m=tk.horizontal.c_N_s_m,
            length_m=R_m,
            body_weight_N=W,
        ),
    }
    return ContactFits(mean, g_v, g_h, kv_v, kv_h, thesis_gauss, thesis_kv, W)


# ---------------------------------------------------------------------------
# figures (thesis 3.11-3.12, 3.14-3.17)
# ---------------------------------------------------------------------------


def _model_curves(fits: ContactFits) -> dict[str, dict[str, np.ndarray]]:
    """Model forces on the mean curve over time: ours and the thesis's, per direction."""
    from sts_pipeline.model.contact_laws import (
        THESIS_GAUSSIAN,
        THESIS_KELVIN_VOIGT,
        gauss5,
        kelvin_voigt,
    )

    mean = fits.mean
    out = {}
    for key, x, dx, gfit, kfit, tg, tk in (
        (
            "vertical",
            mean.lambda_mean,
            mean.dlambda_mean_1_s,
            fits.gauss_vertical,
            fits.kv_vertical,
            THESIS_GAUSSIAN.vertical,
            THESIS_KELVIN_VOIGT.vertical,
        ),
        (
            "horizontal",
            mean.eta_mean,
            mean.deta_mean_1_s,
            fits.gauss_horizontal,
            fits.kv_horizontal,
            THESIS_GAUSSIAN.horizontal,
            THESIS_KELVIN_VOIGT.horizontal,
        ),
    ):
        out[key] = {
            "gauss": gauss5(x, gfit.a_N, gfit.b, gfit.c),
            "kv": kelvin_voigt(x, dx, kfit.mu1_N, kfit.mu2_N, kfit.c_N_s_m, kfit.length_m),
            "thesis_gauss": gauss5(x, tg.a, tg.b, tg.c),
            "thesis_kv": kelvin_voigt(x, dx, tk.mu1_N, tk.mu2_N, tk.c_N_s_m, kfit.length_m),
        }
    # no shear without seat contact (the same gate as invdyn, docs/contact.md)
    off = mean.lambda_mean >= 1.0
    for curve in out["horizontal"].values():
        curve[off] = 0.0
    return out


def draw_figures(fits: ContactFits, paths: dict[str, Path], *, subject: str) -> None:
    """Write the four contact figures to ``paths`` (keys below), Agg backend.

    * ``vertical_time``: F_by mean +- SD, both fitted models and the thesis's
      parameters over time from seat-off; lambda; dlambda/dt (thesis fig. 3.11).
    * ``horizontal_time``: the same for F_bx, eta (fig. 3.14).
    * ``vertical_ratio``: F_by in % BW over lambda (fig. 3.12, 3.16).
    * ``horizontal_ratio``: F_bx in % BW over eta (fig. 3.15, 3.17).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sts_pipeline.model.contact_laws import THESIS_GAUSSIAN, gauss5

    mean = fits.mean
    W = fits.body_weight_N
    t = mean.time_from_seat_off_s
    curves = _model_curves(fits)
    spec = {
        "vertical": (
            "F_by",
            mean.Fby_mean_N,
            mean.Fby_std_N,
            mean.lambda_mean,
            mean.dlambda_mean_1_s,
            "lambda",
        ),
        "horizontal": (
            "F_bx",
            mean.Fbx_mean_N,
            mean.Fbx_std_N,
            mean.eta_mean,
            mean.deta_mean_1_s,
            "eta",
        ),
    }
    styles = (
        ("gauss", "Gaussian fit", dict(color="tab:green", ls="--")),
        ("kv", "Kelvin-Voigt fit", dict(color="tab:red", ls="--")),
        ("thesis_gauss", "thesis Gaussian (Tab. 3.4/3.5)", dict(color="tab:olive", ls=":")),
        ("thesis_kv", "thesis Kelvin-Voigt (Tab. 3.2/3.3)", dict(color="tab:purple", ls=":")),
    )
    before = t <= 1e-12
    for key, (name, Fm, Fs, x, dx, xname) in spec.items():
        fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
        ax = axes[0]
        ax.fill_between(t, Fm - Fs, Fm + Fs, color="0.8", label="measured mean +- SD")
        ax.plot(t, Fm, color="0.3", label="measured mean")
        for ck, label, st in styles:
            ax.plot(t, curves[key][ck], label=label, **st)
        ax.set_ylabel(f"{name} [N]")
        ax.legend(fontsize=7)
        ax.set_title(f"{subject}: {name} over time (n = {mean.n_trials} trials)")
        axes[1].plot(t, x, color="0.3")
        axes[1].axhline(1.0, color="k", lw=0.5)
        axes[1].set_ylabel(f"{xname} [-]")
        axes[2].plot(t, dx, color="0.3")
        axes[2].set_ylabel(f"d{xname}/dt [1/s]")
        axes[2].set_xlabel("time from seat-off [s]")
        for a in axes:
            a.axvline(0.0, color="k", ls="--", lw=0.8)
        fig.tight_layout()
        fig.savefig(paths[f"{key}_time"], format="png", dpi=110, metadata={"Software": None})
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(7, 4.5))
        pct = 100.0 / W
        xb = x[before]
        ax.fill_between(
            xb, pct * (Fm - Fs)[before], pct * (Fm + Fs)[before], color="0.8", label="SD"
        )
        ax.plot(xb, pct * Fm[before], color="0.3", label="measured mean")
        grid = np.linspace(float(xb.min()), 1.0, 300)
        gfit = fits.gauss_vertical if key == "vertical" else fits.gauss_horizontal
        tg = getattr(THESIS_GAUSSIAN, key)
        ax.plot(
            grid[:-1],
            pct * gauss5(grid[:-1], gfit.a_N, gfit.b, gfit.c),
            label=styles[0][1],
            **styles[0][2],
        )
        ax.plot(xb, pct * curves[key]["kv"][before], label=styles[1][1], **styles[1][2])
        ax.plot(
            grid[:-1], pct * gauss5(grid[:-1], tg.a, tg.b, tg.c), label=styles[2][1], **styles[2][2]
        )
        ax.set_xlabel(f"{xname} [-]")
        ax.set_ylabel(f"{name} [% body weight]")
        ax.set_title(f"{subject}: {name} over {xname} until seat-off")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(paths[f"{key}_ratio"], format="png", dpi=110, metadata={"Software": None})
        plt.close(fig)


# ---------------------------------------------------------------------------
# edge
# ---------------------------------------------------------------------------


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
    parser.add_argument(
        "--starts", type=int, default=8, help="deterministic starts per Gaussian fit (default 8)"
    )
    parser.add_argument("--subject", default=None, help="subject name (default: model JSON)")
    parser.add_argument(
        "--lowpass-hz",
        type=float,
        default=KINEMATICS_LOWPASS_HZ,
        help="zero-lag Butterworth cut-off on the link angles before lambda, eta and their "
        "rates are computed (rates re-derived by quintic spline) [Hz]; 0 uses the sagittal "
        "table's angles and unsmoothed spline rates (default 3.5); forces are not filtered",
    )


def events_path(sagittal_path: Path) -> Path:
    """``T.events.json`` beside ``T.parquet``."""
    return sagittal_path.with_name(sagittal_path.stem + ".events.json")


def load_trial(path: Path, model, geometry, *, body_weight_N: float, lowpass_hz: float = 0.0):
    """Read one sagittal table; return (TrialContact, CopShift) or (None, reason)."""
    from sts_pipeline.model.contact_geometry import (
        displacement_ratio,
        ratio_rates,
        stretch_ratio,
    )

    table = read_parquet(path, columns=["time_s", *ANGLE_COLUMNS, *RATE_COLUMNS])
    if not all(c in table.columns for c in CHAIR_COLUMNS):
        return None, "no chair plate (no chair_Fx_N / chair_Fy_N column)"
    Fx = table["chair_Fx_N"].to_numpy(float)
    Fy = table["chair_Fy_N"].to_numpy(float)
    if not (np.isfinite(Fx).any() and np.isfinite(Fy).any()):
        return None, "chair force columns hold no finite value"
    if not (np.nanmax(Fy) > 0.05 * body_weight_N):
        return None, "chair force never exceeds 5 % of body weight (chair not on the plate?)"
    ev_path = events_path(path)
    events = read_json(ev_path)
    seat_off = events.get("seat_off_s")
    if seat_off is None or not np.isfinite(seat_off):
        return None, f"no seat-off in {ev_path.name}"
    rises = events.get("rises") or []
    sel = events.get("selected_rise", 0) or 0
    if rises and not (isinstance(sel, int) and 0 <= sel < len(rises)):
        raise InputError(ev_path, f"selected_rise {sel!r} is not one of the {len(rises)} rise(s)")
    try:
        start = rises[sel].get("start_s") if rises else None
        rise_start = float(start) if start is not None else None
    except (AttributeError, TypeError, ValueError):
        raise InputError(
            ev_path, f"rise {sel} has no numeric start_s: {rises[sel]!r:.60}"
        ) from None
    t = table["time_s"].to_numpy(float)
    if not (t[0] < seat_off <= t[-1]):
        return None, f"seat-off {seat_off:.3f} s outside the table's time span"
    q = table[ANGLE_COLUMNS].to_numpy(float)
    dq = table[RATE_COLUMNS].to_numpy(float)
    if lowpass_hz > 0:
        if not np.isfinite(q).all():
            return None, "link angles contain NaN (cannot low-pass them)"
        from sts_pipeline.signal import smooth_trial

        try:
            q, dq, _, _ = smooth_trial(t, q, {}, cutoff_hz=lowpass_hz)
        except ValueError as exc:
            raise InputError(path, str(exc)) from None
    lam = stretch_ratio(model, q, geometry)
    eta = displacement_ratio(model, q, geometry)
    dlam, deta = ratio_rates(model, q, dq, geometry)
    # missing force samples (NaN) are treated as no information: interpolate over them
    good = np.isfinite(Fx) & np.isfinite(Fy)
    if not good.all():
        Fx = np.interp(t, t[good], Fx[good])
        Fy = np.interp(t, t[good], Fy[good])
    trial = TrialContact(
        name=path.stem,
        time_s=t,
        seat_off_s=float(seat_off),
        Fbx_N=Fx,
        Fby_N=Fy,
        lam=lam,
        eta=eta,
        dlam=dlam,
        deta=deta,
    )
    if "chair_COPx_m" in table.columns and "chair_seat_COPx_m" in table.columns:
        dr = table["chair_seat_COPx_m"].to_numpy(float) - table["chair_COPx_m"].to_numpy(float)
        dr_source = "chair_seat_COPx_m - chair_COPx_m"
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            dr = geometry.seat_height_m * Fx / Fy
        dr_source = "seat_height * Fx / Fy"
    shift = cop_shift(
        time_s=t,
        delta_r_m=dr,
        Fby_N=Fy,
        seat_off_s=float(seat_off),
        rise_start_s=rise_start if rise_start is not None else float(seat_off) - 1.0,
        body_weight_N=body_weight_N,
    )
    return (trial, shift, dr_source), None


def _has_chair_columns(path: Path) -> bool:
    import pyarrow.parquet as pq

    try:
        names = set(pq.read_schema(path).names)
    except Exception:  # unreadable: load_trial reports it properly later
        return True
    return set(CHAIR_COLUMNS) <= names


def _cop_summary(shifts: list[tuple[str, CopShift]], source: str) -> dict:
    seated = np.array([s.seated_m for _, s in shifts])
    peak = np.array([s.max_before_seat_off_m for _, s in shifts])
    return {
        "definition": "Delta r_x = seat COP - plate COP = s F_x / F_y (thesis 3.2.3), "
        f"from {source}; statistics while F_by >= 10 % BW",
        "seated_median_abs_m": float(np.nanmean(seated)),
        "max_abs_before_seat_off_m": float(np.nanmean(peak)),
        "max_abs_before_seat_off_max_m": float(np.nanmax(peak)),
        "thesis_seated_m": 0.007,
        "thesis_max_before_seat_off_m": 0.08,
        "per_trial": [
            {
                "trial": name,
                "seated_m": s.seated_m,
                "max_before_seat_off_m": s.max_before_seat_off_m,
                "time_of_max_from_seat_off_s": s.time_of_max_from_seat_off_s,
            }
            for name, s in shifts
        ],
    }


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.model import FourLinkModel

    t0 = time.perf_counter()
    check_options(args, positive=("starts",), non_negative=("lowpass_hz",))
    model_json = read_json(args.model)
    model = FourLinkModel.from_json(args.model)
    geometry = model.contact_geometry
    subject = args.subject or model_json.get("subject") or args.out_dir.name
    if geometry is None:
        if not any(_has_chair_columns(p) for p in args.sagittal):
            raise InputError(None, f"no trial of subject {subject} has a chair plate")
        raise InputError(args.model, "model has no contact_geometry (needed for lambda, eta)")
    mass = float(model_json.get("mass_kg") or model.total_mass_kg)
    W = mass * model.g_m_s2
    if args.starts < 1:
        raise InputError(None, "--starts must be at least 1")

    trials: list[TrialContact] = []
    shifts: list[tuple[str, CopShift]] = []
    skipped: list[dict[str, str]] = []
    dr_sources = set()
    for path in args.sagittal:
        loaded, reason = load_trial(
            path, model, geometry, body_weight_N=W, lowpass_hz=args.lowpass_hz
        )
        if loaded is None:
            log.warning("skipping %s: %s", path, reason)
            skipped.append({"trial": path.stem, "file": str(path), "reason": reason})
            continue
        trial, shift, source = loaded
        trials.append(trial)
        shifts.append((trial.name, shift))
        dr_sources.add(source)
        log.info(
            "%s: seat-off %.3f s, lambda seated %.3f, eta seated %.3f, COP shift seated %.4f m, "
            "max %.4f m",
            trial.name,
            trial.seat_off_s,
            float(trial.lam[0]),
            float(trial.eta[0]),
            shift.seated_m,
            shift.max_before_seat_off_m,
        )
    if not trials:
        if all(s["reason"].startswith("no chair plate") for s in skipped):
            raise InputError(None, f"no trial of subject {subject} has a chair plate")
        why = "; ".join(f"{s['file']}: {s['reason']}" for s in skipped)
        raise InputError(None, f"no usable trial of subject {subject} ({why})")

    t_fit = time.perf_counter()
    try:
        fits = fit_contact(
            trials, body_weight_N=W, L_m=geometry.L_m, R_m=geometry.R_m, n_starts=args.starts
        )
    except ValueError as exc:
        raise InputError(None, f"subject {subject}: contact fit impossible ({exc})") from None
    fit_time = time.perf_counter() - t_fit
    log.info(
        "fit times: gauss5 vertical %.2f s, horizontal %.2f s; Kelvin-Voigt vertical %.2f s, "
        "horizontal %.2f s; total %.2f s",
        fits.gauss_vertical.wall_time_s,
        fits.gauss_horizontal.wall_time_s,
        fits.kv_vertical.wall_time_s,
        fits.kv_horizontal.wall_time_s,
        fit_time,
    )

    inputs = [args.model, *args.sagittal, *(events_path(p) for p in args.sagittal)]
    common = {
        "subject": subject,
        "body_mass_kg": mass,
        "body_weight_N": W,
        "contact_geometry": geometry.to_json_dict(),
        "trials_used": [t.name for t in trials],
        "lowpass_hz": args.lowpass_hz,
        "trials_skipped": skipped,
        "n_trials": len(trials),
        "cop_shift": _cop_summary(shifts, " / ".join(sorted(dr_sources))),
    }
    gaussian = {
        "law": "F = sum_i a_i exp(-((x - b_i)/c_i)^2) for x < 1, 0 for x >= 1 (gauss5, eq. 3.7)",
        "vertical": fits.gauss_vertical.to_json_dict(),
        "horizontal": fits.gauss_horizontal.to_json_dict(),
        "reference_thesis": {
            "source": "thesis Tables 3.4 (vertical) and 3.5 (horizontal) on our mean data",
            "vertical": fits.thesis_gauss["vertical"].to_json_dict(),
            "horizontal": fits.thesis_gauss["horizontal"].to_json_dict(),
        },
        **common,
    }
    kelvin = {
        "law": "F = -F_spring + clamp(c L dx/dt, |F_spring|), F_spring = mu1 (x - x^-2) + "
        "mu2 (x^-3 - 1), x < 1; 0 for x >= 1 (eq. 3.4, 3.6)",
        "vertical": fits.kv_vertical.to_json_dict(),
        "horizontal": fits.kv_horizontal.to_json_dict(),
        "reference_thesis": {
            "source": "thesis Tables 3.2 (vertical) and 3.3 (horizontal) with our L, R",
            "vertical": fits.thesis_kv["vertical"].to_json_dict(),
            "horizontal": fits.thesis_kv["horizontal"].to_json_dict(),
        },
        **common,
    }
    figures_dir = args.figures_dir or args.out_dir / "figures"
    prov = provenance(inputs)
    with AtomicGroup() as group:
        for name, data in (("gaussian.json", gaussian), ("kelvin_voigt.json", kelvin)):
            group.path(args.out_dir / name).write_text(dumps_json({**data, "provenance": prov}))
        pd.DataFrame(fits.mean.columns()).to_parquet(
            group.path(args.out_dir / "mean_forces.parquet"), index=False
        )
        fig_paths = {
            key: group.path(figures_dir / f"{key}.png")
            for key in ("vertical_time", "horizontal_time", "vertical_ratio", "horizontal_ratio")
        }
        draw_figures(fits, fig_paths, subject=subject)
    log.info(
        "%s: Gaussian RMSE vertical %.2f %% BW, horizontal %.2f %% BW; Kelvin-Voigt vertical "
        "%.2f %% BW, horizontal %.2f %% BW; %d trial(s) used, %d skipped; %.2f s",
        subject,
        fits.gauss_vertical.score.rmse_pct_bw,
        fits.gauss_horizontal.score.rmse_pct_bw,
        fits.kv_vertical.score.rmse_pct_bw,
        fits.kv_horizontal.score.rmse_pct_bw,
        len(trials),
        len(skipped),
        time.perf_counter() - t0,
    )
