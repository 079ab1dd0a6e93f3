"""Figures of the contact fits (Agg backend), like thesis figs. 3.11-3.12 and 3.14-3.17."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sts_pipeline.contact.fit import ContactFits
from sts_pipeline.model.contact_laws import (
    THESIS_GAUSSIAN,
    THESIS_KELVIN_VOIGT,
    gauss5,
    kelvin_voigt,
)


def _model_curves(fits: ContactFits) -> dict[str, dict[str, np.ndarray]]:
    """Model forces on the mean curve over time: ours and the thesis's, per direction."""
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
